//! `axel hw run --plan`: a plan followed on a real bus by the executor's own code — the
//! master as a [`BusRover`] (its pose from wheel odometry), on a thread of its own
//! scheduled as asked — then the drives shut down. Reports each waypoint as the simulated
//! rover's run does, the pose the odometry ended on, the cycle jitter and the supervisor's
//! events.
//!
//! May touch: the bus trait, the master (through [`BusRover`]), the executor, control
//! (statistics), the MCAP writer, the run thread's scheduling.

use serde::Serialize;

use super::bus_rover::BusRover;
use crate::bus::CanBus;
use crate::config::RoverConfig;
use crate::control::percentile::percentile_us;
use crate::control::supervisor::Event;
use crate::error::Result;
use crate::executor::{self, PlanInput, PlantSetup, RoverIo, WaypointReport};
use crate::master::DriveView;
use crate::mcap_log::McapLog;
use crate::scheduling::{Scheduling, schedule_current_thread};

/// What following a plan on a bus did.
#[derive(Debug, Clone, Serialize)]
pub struct PlanRunReport {
    /// How the cycle's thread was scheduled (what the OS granted).
    pub scheduling: Scheduling,
    /// Cycles run (enabling, following, shutting down).
    pub cycles: usize,
    /// Cycle-start lateness p50 \[µs\].
    pub jitter_p50_us: f64,
    /// Cycle-start lateness p99 \[µs\].
    pub jitter_p99_us: f64,
    /// When all four drives first reported operation enabled (master clock, from the end
    /// of configuration) \[s\].
    pub enabled_at_s: f64,
    /// Each waypoint followed (positions by wheel odometry; the anchor points the plan's
    /// word, `anchor_measured: false`).
    pub waypoints: Vec<WaypointReport>,
    /// Where the odometry put the rover at the end, thesis frame relative to its start
    /// (x up-slope, y across) \[m\].
    pub end_in_slope_m: [f64; 2],
    /// The odometry's heading at the end \[rad\].
    pub end_heading_rad: f64,
    /// Drives after the shutdown.
    pub drives: [DriveView; 4],
    /// The supervisor's events.
    pub events: Vec<Event>,
}

/// Follows `input` with `cfg`'s rover on `bus`, each waypoint given at most `timeout_s`:
/// configure, enable, follow, shut down, on a thread of its own scheduled at
/// `rt_priority` (0: normal scheduling; the OS's refusal is reported). `start`: the plan's
/// situation at the start (a₀ and the immediate anchor relative to the rover; a planner's
/// plan has it, the executor's own JSON not) — then the tension set-point starts at the
/// first waypoint's prediction, as on the simulated rover.
pub fn run_plan_hardware(
    bus: Box<dyn CanBus>,
    mut cfg: RoverConfig,
    input: &PlanInput,
    start: Option<&PlantSetup>,
    timeout_s: f64,
    rt_priority: u8,
    log: Option<&mut McapLog>,
) -> Result<PlanRunReport> {
    if start.is_some()
        && let Some(first) = input.waypoints.first()
    {
        cfg.tension.setpoint_n = first.tension_n;
    }
    std::thread::scope(|s| {
        let run = s.spawn(move || {
            let scheduling = schedule_current_thread(rt_priority)?;
            let mut rover = BusRover::on_bus(bus, cfg, start, log)?;
            let enabled_at_s = rover.enabled_at_s();
            let waypoints = executor::execute(&mut rover, input, timeout_s)?;
            let end = rover.pose();
            let (master, mut late) = rover.shut_down()?;
            late.sort();
            Ok(PlanRunReport {
                scheduling,
                cycles: late.len(),
                jitter_p50_us: percentile_us(&late, 50.0),
                jitter_p99_us: percentile_us(&late, 99.0),
                enabled_at_s,
                waypoints,
                end_in_slope_m: end.p_in_slope_m,
                end_heading_rad: end.heading_rad,
                drives: master.drives,
                events: master.events().to_vec(),
            })
        });
        run.join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}
