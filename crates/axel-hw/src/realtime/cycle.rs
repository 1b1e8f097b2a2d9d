//! [`Cycler`]: the master's fixed-rate cycle in wall-clock time — between cycles it handles
//! every frame as it arrives, sleeping in the bus's receive until [`SPIN`] before the next
//! start and polling from there; at the start it handles any backlog, lets the caller set
//! the commands, runs the master's cycle, and writes frames and telemetry to the recorder.
//! Each cycle's lateness is kept for the jitter statistics. It runs on any
//! [`BusTransport`]: the wall clock's `RealTime`, or simulated devices in simulated time.
//!
//! May touch: the bus trait, the master, the MCAP writer.

use std::time::Duration;

use crate::canopen::sdo::BusTransport;
use crate::error::Result;
use crate::master::Master;
use crate::mcap_log::{McapLog, TOPIC_SUPERVISOR, TOPIC_TELEMETRY};

/// How long before a cycle's start the loop stops sleeping and polls.
pub const SPIN: Duration = Duration::from_micros(300);

/// The cycle's clock and what it has measured.
#[derive(Debug, Clone)]
pub struct Cycler {
    period: Duration,
    next: Duration,
    logged_events: usize,
    late: Vec<Duration>,
}

impl Cycler {
    /// Cycles of `master`'s period, the first due at `now`; `seconds`: how long it is
    /// expected to run (to size the lateness record). Events the master logged before are
    /// not logged again.
    pub fn new(master: &Master, now: Duration, seconds: f64) -> Self {
        let period = Duration::from_secs_f64(master.config().cycle_ms * 1e-3);
        Self {
            period,
            next: now,
            logged_events: master.events().len(),
            late: Vec::with_capacity((seconds / period.as_secs_f64()) as usize + 1),
        }
    }

    /// When the next cycle is due (master clock).
    pub fn next_start(&self) -> Duration {
        self.next
    }

    /// The cycle's period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Waits for the next cycle's start, handling frames as they come, then runs it:
    /// `before_cycle` may change the master's commands first. Returns when it started
    /// (master clock).
    pub fn cycle<T: BusTransport>(
        &mut self,
        master: &mut Master,
        t: &mut T,
        log: Option<&mut McapLog>,
        before_cycle: &mut dyn FnMut(&mut Master, &mut T::Bus, Duration),
    ) -> Result<Duration> {
        loop {
            let now = t.now();
            if now >= self.next {
                break;
            }
            // Sleep in the receive until SPIN before the deadline, then poll: a wake-up from
            // the OS can be later than the cycle jitter allowed.
            let wait = self.next.saturating_sub(now).saturating_sub(SPIN);
            if let Some(ev) = t.receive(wait)? {
                let now = t.now();
                master.on_event(t.bus_mut(), now, ev);
            }
        }
        // Whatever arrived and is not handled yet (a backlog, when the loop ran late and left
        // the wait at once): all of it, so that the cycle acts on the newest values and no
        // heartbeat waits in a queue until its node looks lost.
        let now = t.now();
        master.poll(t.bus_mut(), now)?;
        let now = t.now();
        self.late.push(now.saturating_sub(self.next));
        before_cycle(master, t.bus_mut(), now);
        master.cycle(t.bus_mut(), now);
        if let Some(log) = log {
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
            for e in &master.events()[self.logged_events..] {
                log.write(TOPIC_SUPERVISOR, now, e)?;
            }
            self.logged_events = master.events().len();
        }
        self.next += self.period;
        Ok(now)
    }

    /// Each cycle's lateness, in the order run.
    pub fn lateness(&self) -> &[Duration] {
        &self.late
    }

    /// Each cycle's lateness, in the order run.
    pub fn into_lateness(self) -> Vec<Duration> {
        self.late
    }
}
