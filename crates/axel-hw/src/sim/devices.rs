//! The simulated rover without a master (`axel hw devices`): the drives, the load cell, the
//! DuAxel node and the plant ([`World`]) on a virtual bus paced to the wall clock, for an
//! external master — `axel hw run` over the SLCAN gateway, the same code that drives real
//! drives — to configure, enable and drive. Faults are injected a given time after the
//! drives first reach operation enabled (the moment an external master takes control is not
//! known in advance). Reports what the devices and the plant saw (their own states, not the
//! master's view).
//!
//! Pacing: the world runs in 1 ms steps and sleeps until the wall clock catches up. When the
//! process falls behind by more than [`MAX_LAG`] (a loaded machine), simulated time does not
//! race to catch up — that would starve the drives of RPDOs in simulated time — it slips,
//! and the slip is reported.
//!
//! May touch: [`World`], faults, the wall clock.

use std::time::{Duration, Instant};

use serde::Serialize;

use super::fault::{FaultKind, FaultSpec};
use super::rover::{TICK, World};
use crate::canopen::cia402::State;
use crate::control::tension_stats::{SETTLE_S, TensionAccumulator, TensionStats};
use crate::error::{HwError, Result};

/// Largest lag behind the wall clock that the world catches up on.
pub const MAX_LAG: Duration = Duration::from_millis(5);

/// One injected fault.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct InjectedFault {
    /// The fault.
    pub kind: FaultKind,
    /// When, on the devices' clock \[s\].
    pub t_s: f64,
}

/// What the devices saw.
#[derive(Debug, Clone, Serialize)]
pub struct DevicesReport {
    /// Simulated seconds run.
    pub seconds: f64,
    /// Simulated time given up because the process fell behind the wall clock \[ms\].
    pub slipped_ms: f64,
    /// When all four drives first were in operation enabled (devices' clock) \[s\].
    pub enabled_at_s: Option<f64>,
    /// When, after that, the first drive left operation enabled \[s\].
    pub first_stop_s: Option<f64>,
    /// When all four had left it \[s\].
    pub all_stopped_s: Option<f64>,
    /// The drives' own states at the end (wheel left, wheel right, caster, spool).
    pub drive_states: [State; 4],
    /// Plant tension (truth) while all drives were enabled, after [`SETTLE_S`].
    pub tension: TensionStats,
    /// Distance driven down-slope \[m\].
    pub travel_m: f64,
    /// Where the rover stood at the end (the plant's truth), thesis frame relative to where
    /// it stood at the start (x up-slope, y across) \[m\]: what an external master's
    /// odometry is checked against.
    pub end_in_slope_m: [f64; 2],
    /// The plant's heading at the end \[rad\].
    pub end_heading_rad: f64,
    /// Frames on the bus.
    pub frames: u64,
    /// The faults injected.
    pub faults: Vec<InjectedFault>,
}

/// Refuses faults the devices cannot inject (bus-off is the master's controller's).
pub fn check_faults(faults: &[FaultSpec]) -> Result<()> {
    match faults.iter().find(|f| f.kind == FaultKind::BusOff) {
        Some(f) => Err(HwError::InvalidParameter {
            name: "fault",
            value: format!("{}@{}", f.kind, f.at_s),
            reason: "bus-off is a fault of the master's controller; the devices cannot inject it",
        }),
        None => Ok(()),
    }
}

/// Runs `world` paced to the wall clock for `seconds`, injecting each of `faults` its
/// `at_s` after the drives first reach operation enabled; `band` is the tension band the
/// statistics count against \[N\].
pub fn run(
    world: &mut World,
    seconds: f64,
    faults: &[FaultSpec],
    band: (f64, f64),
    seed: u64,
) -> Result<DevicesReport> {
    check_faults(faults)?;
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut pending: Vec<FaultSpec> = faults.to_vec();
    let mut injected = Vec::new();
    let start_sim = world.now();
    let frames0 = world.bus().frames_sent();
    let p0 = world.plant.output().p_in_slope();
    let mut tension = TensionAccumulator::new(band);
    let (mut enabled_at, mut first_stop, mut all_stopped) = (None, None, None);
    let per_ms = (Duration::from_millis(1).as_nanos() / TICK.as_nanos()) as usize;
    let start_wall = Instant::now();
    let mut slipped = Duration::ZERO;
    let steps = (seconds * 1e3).round() as usize;
    for _ in 0..steps {
        for _ in 0..per_ms {
            world.tick()?;
        }
        let t = world.now().saturating_sub(start_sim).as_secs_f64();
        let enabled = world
            .drives
            .iter()
            .filter(|d| d.state() == State::OperationEnabled)
            .count();
        match (enabled_at, first_stop) {
            (None, _) if enabled == 4 => enabled_at = Some(t),
            (Some(_), None) if enabled < 4 => first_stop = Some(t),
            _ => {}
        }
        if first_stop.is_some() && all_stopped.is_none() && enabled == 0 {
            all_stopped = Some(t);
        }
        if let Some(t0) = enabled_at {
            if enabled == 4 && t - t0 >= SETTLE_S {
                tension.add(world.plant.output().tension);
            }
            pending.retain(|f| {
                if t - t0 < f.at_s {
                    return true;
                }
                world.inject_device_fault(f.kind, &mut rng);
                injected.push(InjectedFault {
                    kind: f.kind,
                    t_s: t,
                });
                false
            });
        }
        // Pace: sleep until the wall clock reaches simulated time (plus what slipped).
        let due = start_wall + world.now().saturating_sub(start_sim) + slipped;
        let now = Instant::now();
        if now < due {
            std::thread::sleep(due - now);
        } else if now - due > MAX_LAG {
            slipped += now - due;
        }
    }
    let end = world.plant.output();
    Ok(DevicesReport {
        seconds: world.now().saturating_sub(start_sim).as_secs_f64(),
        slipped_ms: slipped.as_secs_f64() * 1e3,
        enabled_at_s: enabled_at,
        first_stop_s: first_stop,
        all_stopped_s: all_stopped,
        drive_states: world.drives.each_ref().map(super::drive::SimDrive::state),
        tension: tension.stats(),
        travel_m: p0[0] - end.x,
        end_in_slope_m: [end.x - p0[0], end.y - p0[1]],
        end_heading_rad: end.heading,
        frames: world.bus().frames_sent() - frames0,
        faults: injected,
    })
}
