//! The master on a real bus in wall-clock time (`axel hw run`): configure, enable, then a
//! fixed-rate cycle that handles every frame as it arrives between cycles; cycle-start
//! jitter is measured; frames and telemetry go to the recorder.
//!
//! May touch: the bus trait, the master, the MCAP writer.

use std::time::Duration;

use serde::Serialize;

use crate::bus::CanBus;
use crate::canopen::sdo::{RealTime, Transport};
use crate::config::RoverConfig;
use crate::control::supervisor::Event;
use crate::error::Result;
use crate::master::{DriveView, Master};
use crate::mcap_log::{McapLog, TOPIC_SUPERVISOR, TOPIC_TELEMETRY};

/// How long before a cycle's start the loop stops sleeping and polls.
pub const SPIN: Duration = Duration::from_micros(300);

/// What a hardware run did.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Cycles run.
    pub cycles: usize,
    /// Cycle-start lateness p50 \[µs\].
    pub jitter_p50_us: f64,
    /// Cycle-start lateness p99 \[µs\].
    pub jitter_p99_us: f64,
    /// Largest lateness \[µs\].
    pub jitter_max_us: f64,
    /// Drives at the end.
    pub drives: [DriveView; 4],
    /// Tension at the end \[N\].
    pub tension_n: f64,
    /// Supervisor events.
    pub events: Vec<Event>,
}

/// Runs `master` cycles on `t` for `seconds`; returns each cycle's lateness.
pub fn cycle_loop<B: CanBus>(
    master: &mut Master,
    t: &mut RealTime<B>,
    seconds: f64,
    mut log: Option<&mut McapLog>,
) -> Result<Vec<Duration>> {
    let period = Duration::from_secs_f64(master.config().cycle_ms * 1e-3);
    let end = t.now() + Duration::from_secs_f64(seconds);
    let mut next = t.now();
    let mut late = Vec::with_capacity((seconds / period.as_secs_f64()) as usize + 1);
    let mut logged_events = 0;
    while next < end {
        loop {
            let now = t.now();
            if now >= next {
                break;
            }
            // Sleep in the receive until SPIN before the deadline, then poll: a wake-up from
            // the OS can be later than the cycle jitter allowed.
            let wait = next.saturating_sub(now).saturating_sub(SPIN);
            if let Some(ev) = t.receive(wait)? {
                let now = t.now();
                master.on_event(&mut t.bus, now, ev);
            }
        }
        let now = t.now();
        late.push(now.saturating_sub(next));
        master.cycle(&mut t.bus, now);
        if let Some(log) = log.as_deref_mut() {
            for f in master.drain_frames() {
                log.write_frame(f.t, f.rx, &f.frame)?;
            }
            let m = &*master;
            let sample = serde_json::json!({
                "t": now.as_secs_f64(),
                "drive_states": m.drives.map(|d| d.state),
                "drive_velocities": m.drives.map(|d| d.velocity),
                "drive_targets": m.drives.map(|d| d.target),
                "tension_n": m.tension_filtered_n,
                "setpoint_n": m.setpoint_n,
                "spool_rate": m.spool_rate,
                "tripped": m.supervisor.tripped().is_some(),
            });
            log.write(TOPIC_TELEMETRY, now, &sample)?;
            for e in &master.events()[logged_events..] {
                log.write(TOPIC_SUPERVISOR, now, e)?;
            }
            logged_events = master.events().len();
        }
        next += period;
    }
    Ok(late)
}

/// Nearest-rank percentile of durations in µs.
fn pct_us(sorted: &[Duration], p: f64) -> f64 {
    crate::sim::campaign::percentile(
        &sorted
            .iter()
            .map(|d| d.as_secs_f64() * 1e6)
            .collect::<Vec<_>>(),
        p,
    )
}

/// `axel hw run`: configure the rover on `bus`, enable, run for `seconds`.
pub fn run_hardware(
    bus: Box<dyn CanBus>,
    cfg: RoverConfig,
    seconds: f64,
    log: Option<&mut McapLog>,
) -> Result<RunReport> {
    let mut t = RealTime::new(bus);
    let mut master = Master::new(cfg, log.is_some());
    master.configure(&mut t)?;
    master.enable();
    let mut late = cycle_loop(&mut master, &mut t, seconds, log)?;
    late.sort();
    Ok(RunReport {
        cycles: late.len(),
        jitter_p50_us: pct_us(&late, 50.0),
        jitter_p99_us: pct_us(&late, 99.0),
        jitter_max_us: late.last().map_or(f64::NAN, |d| d.as_secs_f64() * 1e6),
        drives: master.drives,
        tension_n: master.tension_n,
        events: master.events().to_vec(),
    })
}
