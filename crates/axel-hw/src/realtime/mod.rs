//! The master on a real bus in wall-clock time (`axel hw run`): configure, enable, then a
//! fixed-rate cycle that handles every frame as it arrives between cycles, drives at the
//! commanded speed, presses the operator stop if asked, and at the end shuts the drives
//! down; cycle-start jitter, the time to operation enabled, the tension and any quick stop
//! are measured; frames and telemetry go to the recorder. The run has a thread of its own,
//! put on SCHED_FIFO when asked ([`RunOptions::rt_priority`], [`crate::scheduling`]); the
//! report says what the OS granted. The cycle itself is [`Cycler`]'s.
//!
//! `axel hw run --plan` ([`run_plan_hardware`]) follows a plan on the bus instead: the
//! master as the executor's `RoverIo` ([`BusRover`]), its pose from wheel odometry.
//!
//! May touch: the bus trait, the master, control (statistics, odometry), the executor (as
//! its `RoverIo`), the MCAP writer, the run thread's scheduling.

use std::time::Duration;

use serde::Serialize;

use crate::bus::CanBus;
use crate::canopen::cia402::State;
use crate::canopen::sdo::{RealTime, Transport};
use crate::config::RoverConfig;
use crate::control::percentile::percentile_us;
use crate::control::supervisor::Event;
use crate::control::tension_stats::{SETTLE_S, TensionAccumulator, TensionStats};
use crate::error::Result;
use crate::master::{DriveView, Master};
use crate::mcap_log::McapLog;
use crate::scheduling::{Scheduling, schedule_current_thread};

mod bus_rover;
mod cycle;
mod follow;

pub use bus_rover::{BusRover, ENABLE_TIMEOUT};
pub use cycle::{Cycler, SPIN};
pub use follow::{PlanRunReport, run_plan_hardware};

/// What a hardware run did.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// How the cycle's thread was scheduled (what the OS granted).
    pub scheduling: Scheduling,
    /// Cycles run.
    pub cycles: usize,
    /// Cycle-start lateness p50 \[µs\].
    pub jitter_p50_us: f64,
    /// Cycle-start lateness p99 \[µs\].
    pub jitter_p99_us: f64,
    /// Largest lateness \[µs\].
    pub jitter_max_us: f64,
    /// When all four drives first reported operation enabled (master clock, from the end
    /// of configuration) \[s\].
    pub enabled_at_s: Option<f64>,
    /// Drives at the end of the run, before the shutdown.
    pub drives_at_end: [DriveView; 4],
    /// Drives after the shutdown.
    pub drives: [DriveView; 4],
    /// Tension at the end \[N\].
    pub tension_n: f64,
    /// Measured (filtered) tension while enabled and not tripped, after the first
    /// [`SETTLE_S`] s.
    pub tension: TensionStats,
    /// The supervisor's trip, if it tripped.
    pub trip: Option<Event>,
    /// Trip → last drive's quick-stop acknowledgement \[ms\].
    pub quick_stop_latency_ms: Option<f64>,
    /// Supervisor events.
    pub events: Vec<Event>,
}

/// Runs `master` cycles on `t` for `seconds`; `before_cycle` is called at the start of
/// each cycle (master clock) and may change the master's commands; returns each cycle's
/// lateness.
pub fn cycle_loop<B: CanBus>(
    master: &mut Master,
    t: &mut RealTime<B>,
    seconds: f64,
    mut log: Option<&mut McapLog>,
    before_cycle: &mut dyn FnMut(&mut Master, &mut B, Duration),
) -> Result<Vec<Duration>> {
    let end = t.now() + Duration::from_secs_f64(seconds);
    let mut cycler = Cycler::new(master, t.now(), seconds);
    while cycler.next_start() < end {
        cycler.cycle(master, t, log.as_deref_mut(), before_cycle)?;
    }
    Ok(cycler.into_lateness())
}

/// What `axel hw run` does after start-up; times are seconds after all four drives first
/// report operation enabled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Seconds to run the cycle (after configuration).
    pub seconds: f64,
    /// Down-slope speed commanded from `drive_from_s` on \[m/s\].
    pub drive_speed: f64,
    /// When driving starts \[s\].
    pub drive_from_s: f64,
    /// The speed ramps up to `drive_speed` at this acceleration \[m/s²\] (a step would
    /// jerk the tether: the tension loop has to follow the wheels' pay-out).
    pub accel_m_s2: f64,
    /// When the operator stop is pressed, if at all \[s\].
    pub operator_stop_s: Option<f64>,
    /// SCHED_FIFO priority of the run's thread, 1–99 (0: normal scheduling); when the OS
    /// refuses, the run goes on with normal scheduling and the report says why.
    pub rt_priority: u8,
}

/// Cycles run at the end with the drives commanded to shut down, so that they end disabled
/// rather than enabled with nobody commanding them.
pub const SHUTDOWN_CYCLES: usize = 25;

/// `axel hw run`: configure the rover on `bus`, enable, drive as `opts` says, record, then
/// shut the drives down — on a thread of its own, scheduled as `opts.rt_priority` asks.
pub fn run_hardware(
    bus: Box<dyn CanBus>,
    cfg: RoverConfig,
    opts: RunOptions,
    log: Option<&mut McapLog>,
) -> Result<RunReport> {
    crate::master::check_drive_speed("drive_speed", opts.drive_speed)?;
    std::thread::scope(|s| {
        let run = s.spawn(move || {
            let scheduling = schedule_current_thread(opts.rt_priority)?;
            run_on_this_thread(bus, cfg, opts, log, scheduling)
        });
        run.join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}

/// [`run_hardware`]'s body, on the calling thread (scheduled as `scheduling` says).
fn run_on_this_thread(
    bus: Box<dyn CanBus>,
    cfg: RoverConfig,
    opts: RunOptions,
    mut log: Option<&mut McapLog>,
    scheduling: Scheduling,
) -> Result<RunReport> {
    let band = cfg.tension.band_n;
    let mut t = RealTime::new(bus);
    let mut master = Master::new(cfg, log.is_some());
    master.configure(&mut t)?;
    master.enable();
    let mut enabled_at: Option<Duration> = None;
    let mut tension = TensionAccumulator::new(band);
    let mut hook = |m: &mut Master, bus: &mut Box<dyn CanBus>, now: Duration| {
        if enabled_at.is_none() && m.drives.iter().all(|d| d.state == State::OperationEnabled) {
            enabled_at = Some(now);
        }
        let Some(t0) = enabled_at else { return };
        let since = now.saturating_sub(t0).as_secs_f64();
        let tripped = m.supervisor.tripped().is_some();
        if since >= opts.drive_from_s && !tripped {
            let ramp = opts.accel_m_s2 * (since - opts.drive_from_s);
            m.drive_speed = opts.drive_speed.signum() * opts.drive_speed.abs().min(ramp);
        }
        if opts.operator_stop_s.is_some_and(|s| since >= s) && !tripped {
            m.operator_stop(bus, now);
        }
        if since >= SETTLE_S
            && m.supervisor.tripped().is_none()
            && m.drives.iter().all(|d| d.state == State::OperationEnabled)
        {
            tension.add(m.tension_filtered_n);
        }
    };
    let mut late = cycle_loop(
        &mut master,
        &mut t,
        opts.seconds,
        log.as_deref_mut(),
        &mut hook,
    )?;
    let at = |d: Option<Duration>| d.map(|d| d.as_secs_f64());
    let enabled_at_s = at(enabled_at);
    let tripped = master.supervisor.tripped().copied();
    let stopped_at_s = master.all_stopped_at();
    let drives_at_end = master.drives;
    master.disable();
    let cycle_s = master.config().cycle_ms * 1e-3;
    cycle_loop(
        &mut master,
        &mut t,
        SHUTDOWN_CYCLES as f64 * cycle_s,
        log,
        &mut |_, _, _| {},
    )?;
    late.sort();
    Ok(RunReport {
        scheduling,
        cycles: late.len(),
        jitter_p50_us: percentile_us(&late, 50.0),
        jitter_p99_us: percentile_us(&late, 99.0),
        jitter_max_us: late.last().map_or(f64::NAN, |d| d.as_secs_f64() * 1e6),
        enabled_at_s,
        drives_at_end,
        drives: master.drives,
        tension_n: master.tension_n,
        tension: tension.stats(),
        trip: tripped,
        quick_stop_latency_ms: tripped.zip(stopped_at_s).map(|(e, s)| (s - e.t_s) * 1e3),
        events: master.events().to_vec(),
    })
}
