//! The simulated rover as the executor's [`RoverIo`] — its pose the plant's truth, its
//! plant asked to wrap where the plan's tether wraps — and `axel hw sim --plan`: the
//! rover set up as the plan has it ([`rover_to_follow`]) and the plan followed on it
//! ([`follow_plan`]), with the supervisor's events and the faults' outcomes.
//!
//! May touch: [`SimRover`] and its plant (wrap requests), the executor.

use serde::Serialize;

use super::fault::FaultSpec;
use super::rover::{FaultOutcome, SimOptions, SimRover};
use crate::config::RoverConfig;
use crate::control::supervisor::Event;
use crate::error::Result;
use crate::executor::{self, AnchorReport, PlanInput, PlantSetup, Pose, RoverIo, WaypointReport};

/// Anchor points closer than this are the same \[m\] (a plan's anchor placed relative to
/// the plant's a₀ and read back differs from itself by rounding only).
const SAME_POINT_M: f64 = 1e-9;

/// The simulated rover's control step \[s\] (the plant's).
const STEP_S: f64 = 1e-3;

/// Whether `a` and `b` are the same anchor point (within [`SAME_POINT_M`]).
fn same_point(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).hypot(a[1] - b[1]) < SAME_POINT_M
}

/// Where the plant's tether stands against a waypoint's anchor.
#[derive(Debug, Clone, Copy, PartialEq)]
enum AnchorState {
    /// The plant pulls from the waypoint's anchor.
    Held,
    /// The plant's tether wraps the waypoint's anchor on its way to a later wrap it pulls
    /// from: the plan's tether has unwrapped the later ones.
    UnwrapPending,
    /// The plant's tether does not wrap the waypoint's anchor: a new wrap.
    New,
}

/// The waypoint's anchor (`None`: a₀) against the plant's anchor points (a₀, then the wraps
/// it holds), all relative to a₀.
fn anchor_state(rover: &SimRover, want: Option<[f64; 2]>) -> AnchorState {
    let plant = &rover.world.plant;
    let a0 = plant.anchor0_in_slope().unwrap_or([0.0; 3]);
    let want = want.unwrap_or([0.0, 0.0]);
    let held: Vec<[f64; 2]> = std::iter::once([0.0, 0.0])
        .chain(plant.wrap_points().map(|p| [p[0] - a0[0], p[1] - a0[1]]))
        .collect();
    match held.iter().rposition(|&p| same_point(p, want)) {
        Some(k) if k + 1 == held.len() => AnchorState::Held,
        Some(_) => AnchorState::UnwrapPending,
        None => AnchorState::New,
    }
}

/// The plant's anchor point now (a₀ or its last wrap), thesis frame relative to a₀ \[m\].
fn anchor_from_a0(rover: &SimRover) -> [f64; 2] {
    let plant = &rover.world.plant;
    match (plant.anchor_in_slope(), plant.anchor0_in_slope()) {
        (Some(a), Some(a0)) => [a[0] - a0[0], a[1] - a0[1]],
        _ => [0.0, 0.0],
    }
}

impl RoverIo for SimRover {
    fn now_s(&self) -> f64 {
        self.now().as_secs_f64()
    }

    /// The plant's state (in the simulation the rover's localisation is the truth).
    fn pose(&self) -> Pose {
        let o = self.world.plant.output();
        Pose {
            p_in_slope_m: o.p_in_slope(),
            heading_rad: o.heading,
        }
    }

    fn half_wheel_base_m(&self) -> f64 {
        self.world.plant.rover().half_wheel_base()
    }

    fn caster_length_m(&self) -> f64 {
        self.master.config().caster_length_m
    }

    fn set_drive(&mut self, v: f64, steer: f64) {
        SimRover::set_drive(self, v, steer);
    }

    fn set_setpoint(&mut self, tension_n: f64) {
        SimRover::set_setpoint(self, tension_n);
    }

    fn set_tether_bearing(&mut self, bearing_rad: f64) {
        self.master.tether_bearing_rad = bearing_rad;
    }

    #[allow(
        clippy::misnamed_getters,
        reason = "the measured tension the executor compares is the filtered one"
    )]
    fn tension_n(&self) -> f64 {
        self.master.tension_filtered_n
    }

    fn tripped(&self) -> bool {
        self.master.supervisor.tripped().is_some()
    }

    fn all_stopped(&self) -> bool {
        self.master.all_stopped_at().is_some()
    }

    /// One millisecond of simulated time (the plant's step, half the master's cycle).
    fn step(&mut self) -> Result<f64> {
        self.run(STEP_S)?;
        Ok(STEP_S)
    }

    fn anchor_in_slope(&self) -> Option<[f64; 2]> {
        self.world.plant.anchor_in_slope().map(|a| [a[0], a[1]])
    }

    /// A wrap where the plant's tether does not wrap `want` (unless that wrap is pending
    /// already), when its line sweeps over the point ([`Plant::wrap_when_reached`]); none
    /// where it does — and then a wrap still pending from an earlier waypoint is dropped
    /// (the plan's tether went back to an anchor the plant holds: the path crossed back
    /// over the line, or the plant unwrapped a little before the plan). Where `want` is one
    /// the plant's tether wraps on the way to a later one (the ascent), the plant unwraps
    /// the later ones by itself when its tether straightens there. Where the plant pulls
    /// from a₀ or from one of `before` (the plan's anchors before `want`), the new wrap is
    /// the chain of those after it, then `want` ([`Plant::wrap_chain_when_reached`]: a
    /// corner the waypoints skip is still wrapped, in its place); from elsewhere, `want`
    /// alone. `start` stands in for a₀ on an untethered plant.
    ///
    /// [`Plant::wrap_when_reached`]: crate::sim::plant::Plant::wrap_when_reached
    /// [`Plant::wrap_chain_when_reached`]: crate::sim::plant::Plant::wrap_chain_when_reached
    fn expect_anchor(
        &mut self,
        want: Option<[f64; 2]>,
        turn_ccw: Option<bool>,
        before: &[crate::executor::ChainAnchor],
        start: [f64; 2],
    ) -> Result<()> {
        let a0 = self
            .world
            .plant
            .anchor0_in_slope()
            .unwrap_or([start[0], start[1], 0.0]);
        match (want, anchor_state(self, want)) {
            (Some(a), AnchorState::New) => {
                let point = [a0[0] + a[0], a0[1] + a[1]];
                let now = anchor_from_a0(self);
                let plant = &mut self.world.plant;
                if !plant
                    .pending_wrap_point()
                    .is_some_and(|q| same_point(q, point))
                {
                    // The chain on from the anchor point the plant pulls from now.
                    let from = if same_point(now, [0.0, 0.0]) {
                        Some(0)
                    } else {
                        before
                            .iter()
                            .position(|b| same_point(b.anchor_in_slope_m, now))
                            .map(|k| k + 1)
                    };
                    let mut chain: Vec<([f64; 2], Option<bool>)> = from
                        .map(|k| {
                            before[k..]
                                .iter()
                                .map(|b| {
                                    let p = b.anchor_in_slope_m;
                                    ([a0[0] + p[0], a0[1] + p[1]], b.turn_ccw)
                                })
                                .collect()
                        })
                        .unwrap_or_default();
                    chain.push((point, turn_ccw));
                    plant.wrap_chain_when_reached(&chain)?;
                }
            }
            _ => self.world.plant.cancel_wrap(),
        }
        Ok(())
    }

    fn anchor_report(&self, want: Option<[f64; 2]>) -> AnchorReport {
        AnchorReport {
            anchor_in_slope_m: anchor_from_a0(self),
            wrap_pending: self.world.plant.wrap_pending(),
            unwrap_pending: anchor_state(self, want) == AnchorState::UnwrapPending,
            measured: true,
        }
    }
}

/// The simulated rover to follow `input` on, parked (no driving speed of its own): on the
/// plant of `setup` (a plan's, [`crate::executor::plant_setup`]) with the tension loop's
/// set-point at the first waypoint's prediction, or without one on the default plant of
/// slope `slope` \[rad\] with `cfg`'s set-point; `seed` for its noise and latencies, and
/// `faults` to inject. What `axel hw sim --plan` and Python's `follow_plan` run
/// [`executor::execute`] on.
pub fn rover_to_follow(
    mut cfg: RoverConfig,
    input: &PlanInput,
    setup: Option<PlantSetup>,
    slope: f64,
    seed: u64,
    faults: Vec<FaultSpec>,
) -> Result<SimRover> {
    if setup.is_some()
        && let Some(first) = input.waypoints.first()
    {
        cfg.tension.setpoint_n = first.tension_n;
    }
    let opts = SimOptions {
        seed,
        slope,
        drive_speed: 0.0,
        plant: setup,
        ..SimOptions::default()
    };
    let mut rover = SimRover::new(cfg, opts)?;
    for f in faults {
        rover.add_fault(f);
    }
    Ok(rover)
}

/// What following a plan on the simulated rover did (`axel hw sim --plan`).
#[derive(Debug, Clone, Serialize)]
pub struct FollowReport {
    /// The supervisor's events.
    pub events: Vec<Event>,
    /// The injected faults' outcomes.
    pub faults: Vec<FaultOutcome>,
    /// Each waypoint followed.
    pub waypoints: Vec<WaypointReport>,
}

/// `axel hw sim --plan`: `input` followed on the simulated rover of [`rover_to_follow`]
/// (`cfg`, the plan's `setup` or the default plant of slope `slope` \[rad\], `seed`,
/// `faults`), each waypoint given at most `timeout_s`.
pub fn follow_plan(
    cfg: RoverConfig,
    input: &PlanInput,
    setup: Option<PlantSetup>,
    slope: f64,
    seed: u64,
    faults: Vec<FaultSpec>,
    timeout_s: f64,
) -> Result<FollowReport> {
    let mut rover = rover_to_follow(cfg, input, setup, slope, seed, faults)?;
    let waypoints = executor::execute(&mut rover, input, timeout_s)?;
    Ok(FollowReport {
        events: rover.master.events().to_vec(),
        faults: rover.outcomes(),
        waypoints,
    })
}
