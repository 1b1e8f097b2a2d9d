//! One `axel hw sim` session: run the simulated rover for a time (optionally paced to the
//! wall clock, so tools on an SLCAN gateway see a live bus), record to MCAP, and report
//! tension statistics, bus load and the outcome of every injected fault.
//!
//! May touch: [`SimRover`], the MCAP writer.

use std::time::{Duration, Instant};

use serde::Serialize;

use super::rover::{FaultOutcome, SimRover};
use crate::control::supervisor::Event;
use crate::control::tension_stats::{SETTLE_S, TensionAccumulator, TensionStats};
use crate::error::Result;
use crate::mcap_log::{McapLog, TOPIC_SUPERVISOR, TOPIC_TELEMETRY};

/// The report of a session.
#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    /// Simulated seconds.
    pub seconds: f64,
    /// Tension (plant truth, after the first [`SETTLE_S`] s).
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
            if rover.now().saturating_sub(start_sim).as_secs_f64() >= SETTLE_S {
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
