//! One `axel hw sim` session: run the simulated rover for a time (optionally paced to the
//! wall clock, so tools on an SLCAN gateway see a live bus), record to MCAP, and report
//! tension statistics, bus load and the outcome of every injected fault.
//!
//! May touch: [`SimRover`], the MCAP writer.

use std::time::{Duration, Instant};

use serde::Serialize;

use super::rover::{FaultOutcome, SimRover};
use crate::control::supervisor::Event;
use crate::error::Result;
use crate::mcap_log::{McapLog, TOPIC_SUPERVISOR, TOPIC_TELEMETRY};

/// Tension statistics over a run (plant truth, after the first 0.5 s).
#[derive(Debug, Clone, Serialize)]
pub struct TensionStats {
    /// Smallest \[N\].
    pub min_n: f64,
    /// Largest \[N\].
    pub max_n: f64,
    /// Mean \[N\].
    pub mean_n: f64,
    /// The configured band \[N\].
    pub band_n: (f64, f64),
    /// Fraction of samples inside the band.
    pub in_band: f64,
}

/// Accumulates [`TensionStats`] sample by sample.
#[derive(Debug, Clone)]
pub struct TensionAccumulator {
    band: (f64, f64),
    min: f64,
    max: f64,
    sum: f64,
    n: usize,
    inside: usize,
}

impl TensionAccumulator {
    /// Empty, for the band `band` \[N\].
    pub fn new(band: (f64, f64)) -> Self {
        Self {
            band,
            min: f64::MAX,
            max: f64::MIN,
            sum: 0.0,
            n: 0,
            inside: 0,
        }
    }

    /// Adds one sample \[N\].
    pub fn add(&mut self, t: f64) {
        self.min = self.min.min(t);
        self.max = self.max.max(t);
        self.sum += t;
        self.n += 1;
        self.inside += usize::from(t >= self.band.0 && t <= self.band.1);
    }

    /// Samples so far.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The statistics (NaN where no sample came).
    pub fn stats(&self) -> TensionStats {
        let some = |v: f64| if self.n > 0 { v } else { f64::NAN };
        TensionStats {
            min_n: some(self.min),
            max_n: some(self.max),
            mean_n: some(self.sum / self.n.max(1) as f64),
            band_n: self.band,
            in_band: some(self.inside as f64 / self.n.max(1) as f64),
        }
    }
}

/// The report of a session.
#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    /// Simulated seconds.
    pub seconds: f64,
    /// Tension.
    pub tension: TensionStats,
    /// Distance driven down-slope \[m\].
    pub travel_m: f64,
    /// Frames on the bus.
    pub frames: u64,
    /// Bus load at 1 Mbit/s with worst-case bit stuffing \[%\].
    pub bus_load_percent_1mbit: f64,
    /// Supervisor events.
    pub events: Vec<Event>,
    /// Injected faults and their latencies.
    pub faults: Vec<FaultOutcome>,
}

/// Runs `rover` for `seconds` (paced to the wall clock if `realtime`), recording to `log`.
pub fn run(
    rover: &mut SimRover,
    seconds: f64,
    realtime: bool,
    mut log: Option<&mut McapLog>,
) -> Result<SimReport> {
    if let Some(l) = log.as_deref_mut() {
        l.add_hardware_topics()?;
    }
    let start_sim = rover.now();
    let start_wall = Instant::now();
    let x0 = rover.world.plant.output().x;
    let frames0 = rover.bus().frames_sent();
    let bits0 = rover.bus().bits_sent();
    let band = rover.master.config().tension.band_n;
    let mut tension = TensionAccumulator::new(band);
    let mut logged = 0;
    let steps = (seconds / 0.01).round() as usize;
    for _ in 0..steps {
        for _ in 0..10 {
            rover.run(1e-3)?;
            if rover.now().saturating_sub(start_sim).as_secs_f64() >= 0.5 {
                tension.add(rover.world.plant.output().tension);
            }
        }
        let (telemetry, frames) = rover.drain_records();
        if let Some(l) = log.as_deref_mut() {
            for f in frames {
                l.write_frame(f.t, f.rx, &f.frame)?;
            }
            for s in telemetry {
                l.write(TOPIC_TELEMETRY, Duration::from_secs_f64(s.t), &s)?;
            }
            let now = rover.now();
            for e in &rover.master.events()[logged..] {
                l.write(TOPIC_SUPERVISOR, now, e)?;
            }
            logged = rover.master.events().len();
        }
        if realtime {
            let ahead = rover
                .now()
                .saturating_sub(start_sim)
                .saturating_sub(start_wall.elapsed());
            if !ahead.is_zero() {
                std::thread::sleep(ahead);
            }
        }
    }
    let sim_s = rover.now().saturating_sub(start_sim).as_secs_f64();
    let bits = rover.bus().bits_sent() - bits0;
    Ok(SimReport {
        seconds: sim_s,
        tension: tension.stats(),
        travel_m: x0 - rover.world.plant.output().x,
        frames: rover.bus().frames_sent() - frames0,
        bus_load_percent_1mbit: if sim_s > 0.0 {
            bits as f64 / sim_s / 1e6 * 100.0
        } else {
            0.0
        },
        events: rover.master.events().to_vec(),
        faults: rover.outcomes(),
    })
}
