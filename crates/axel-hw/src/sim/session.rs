//! One `axel hw sim` session: run the simulated rover for a time (optionally paced to the
//! wall clock, so tools on an SLCAN gateway see a live bus), record to MCAP, and report
//! tension statistics, bus load and the outcome of every injected fault; [`Session`] runs it
//! in steps, for a caller that acts between them (the hardware soak).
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

/// A session in progress: what [`run`] does, in steps, so that a caller can act between
/// them (inject and repair faults, reset, check the drives) on the same recording and pacing.
#[derive(Debug)]
pub struct Session {
    start_sim: Duration,
    start_wall: Instant,
    x0: f64,
    frames0: u64,
    bits0: u64,
    tension: TensionAccumulator,
    logged: usize,
}

impl Session {
    /// Starts a session of `rover` now (adding the hardware topics to `log`); wall-clock
    /// pacing counts from here.
    pub fn start(rover: &SimRover, log: Option<&mut McapLog>) -> Result<Self> {
        if let Some(l) = log {
            l.add_hardware_topics()?;
        }
        Ok(Self {
            start_sim: rover.now(),
            start_wall: Instant::now(),
            x0: rover.world.plant.output().x,
            frames0: rover.bus().frames_sent(),
            bits0: rover.bus().bits_sent(),
            tension: TensionAccumulator::new(rover.master.config().tension.band_n),
            logged: 0,
        })
    }

    /// Runs `rover` for `seconds` more in 10 ms steps (paced so that simulated time since
    /// the start does not run ahead of wall time, if `realtime`), recording each step's
    /// frames, telemetry and new supervisor events to `log`.
    pub fn advance(
        &mut self,
        rover: &mut SimRover,
        seconds: f64,
        realtime: bool,
        mut log: Option<&mut McapLog>,
    ) -> Result<()> {
        let steps = (seconds / 0.01).round() as usize;
        for _ in 0..steps {
            for _ in 0..10 {
                rover.run(1e-3)?;
                if rover.now().saturating_sub(self.start_sim).as_secs_f64() >= SETTLE_S {
                    self.tension.add(rover.world.plant.output().tension);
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
                for e in &rover.master.events()[self.logged..] {
                    l.write(TOPIC_SUPERVISOR, now, e)?;
                }
                self.logged = rover.master.events().len();
            }
            if realtime {
                let ahead = rover
                    .now()
                    .saturating_sub(self.start_sim)
                    .saturating_sub(self.start_wall.elapsed());
                if !ahead.is_zero() {
                    std::thread::sleep(ahead);
                }
            }
        }
        Ok(())
    }

    /// Simulated seconds since the start.
    pub fn elapsed_s(&self, rover: &SimRover) -> f64 {
        rover.now().saturating_sub(self.start_sim).as_secs_f64()
    }

    /// The report of the session so far.
    pub fn report(&self, rover: &SimRover) -> SimReport {
        let sim_s = self.elapsed_s(rover);
        let bits = rover.bus().bits_sent() - self.bits0;
        SimReport {
            seconds: sim_s,
            tension: self.tension.stats(),
            travel_m: self.x0 - rover.world.plant.output().x,
            frames: rover.bus().frames_sent() - self.frames0,
            bus_load_percent_1mbit: if sim_s > 0.0 {
                bits as f64 / sim_s / 1e6 * 100.0
            } else {
                0.0
            },
            events: rover.master.events().to_vec(),
            faults: rover.outcomes(),
        }
    }
}

/// Runs `rover` for `seconds` (paced to the wall clock if `realtime`), recording to `log`.
pub fn run(
    rover: &mut SimRover,
    seconds: f64,
    realtime: bool,
    mut log: Option<&mut McapLog>,
) -> Result<SimReport> {
    let mut session = Session::start(rover, log.as_deref_mut())?;
    session.advance(rover, seconds, realtime, log)?;
    Ok(session.report(rover))
}
