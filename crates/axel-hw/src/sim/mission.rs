//! `axel hw sim --mission`: a planner's mission ([`MissionInput`]) followed on one simulated
//! rover, segment after segment with no reset between them (the plant's wraps, tether and
//! tension loop carry from each leg into the next), reporting per waypoint as `--plan` does
//! and per target: reached, when, the measured against the predicted tension on arrival, the
//! tether out; and, given a dwell, the rover held at each target for that long (drive
//! stopped, the tension loop on the arrival's predicted set-point): the tension held (mean,
//! least, most) and the drift from where it arrived.
//!
//! May touch: [`SimRover`] (through [`super::follow`]'s set-up and the executor), the
//! executor.

use serde::Serialize;

use super::fault::FaultSpec;
use super::follow::rover_to_follow;
use super::rover::FaultOutcome;
use crate::config::RoverConfig;
use crate::control::supervisor::Event;
use crate::error::Result;
use crate::executor::{self, MissionInput, RoverIo, SegmentKind, WaypointReport};

/// How one segment went.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentReport {
    /// What the segment is.
    #[serde(flatten)]
    pub kind: SegmentKind,
    /// Each waypoint followed (indices along the tour; positions relative to the tour's
    /// start, thesis frame).
    pub waypoints: Vec<WaypointReport>,
    /// The obstacle corners the plant's tether wraps when the segment ends (thesis frame,
    /// slope plane, relative to the plant's origin as the plant keeps them) \[m\]: a retreat
    /// that unwraps ends with fewer than it started with.
    pub wraps_at_end: Vec<[f64; 2]>,
}

/// How one target went.
#[derive(Debug, Clone, Serialize)]
pub struct TargetArrival {
    /// The target (index into the mission's targets).
    pub target: usize,
    /// The leg that drives to it (index into the mission's legs).
    pub leg: usize,
    /// Its position, DEM frame \[m\].
    pub point: [f64; 2],
    /// Reached (the last waypoint of its leg's descent).
    pub reached: bool,
    /// When the rover arrived, or gave up \[s\] (simulated time since the tour's start).
    pub arrival_s: f64,
    /// The plan's tension there \[N\].
    pub predicted_n: f64,
    /// The measured (filtered) tension on arrival \[N\].
    pub measured_n: f64,
    /// The plant's tether out then, from a₀ over the wraps to the arm's tip \[m\].
    pub tether_out_m: f64,
    /// The plan's tether there, to the rover \[m\] (longer than the plant's by about the arm).
    pub predicted_tether_m: f64,
    /// The wraps the plant's tether held then.
    pub wraps: usize,
    /// The dwell there (`None` without one, or where the target was not reached).
    pub dwell: Option<DwellReport>,
}

/// How the rover held at a target for its dwell.
#[derive(Debug, Clone, Serialize)]
pub struct DwellReport {
    /// Simulated time held \[s\].
    pub seconds: f64,
    /// The tension set-point held: the plan's tension at the target \[N\].
    pub setpoint_n: f64,
    /// The measured (filtered) tension over the dwell: mean, least, most \[N\].
    pub mean_n: f64,
    /// Least.
    pub min_n: f64,
    /// Most.
    pub max_n: f64,
    /// The rover's distance in the slope plane from where it arrived, at the dwell's end \[m\].
    pub drift_m: f64,
    /// The largest such distance during the dwell \[m\].
    pub max_drift_m: f64,
    /// The plant's tether paid out (+) or reeled in (−) over the dwell \[m\].
    pub tether_change_m: f64,
}

/// Holds `rover` where it is for `seconds`: drive stopped, the tension loop on `setpoint_n`.
fn dwell(rover: &mut super::rover::SimRover, seconds: f64, setpoint_n: f64) -> Result<DwellReport> {
    rover.set_drive(0.0, 0.0);
    RoverIo::set_setpoint(rover, setpoint_n);
    let start = rover.pose().p_in_slope_m;
    let spool0 = rover.world.plant.output().spool.0;
    let t0 = rover.now_s();
    let (mut sum, mut n) = (0.0, 0_u64);
    let (mut lo, mut hi, mut max_drift) = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
    while rover.now_s() - t0 < seconds {
        RoverIo::step(rover)?;
        let t = rover.tension_n();
        sum += t;
        n += 1;
        lo = lo.min(t);
        hi = hi.max(t);
        let p = rover.pose().p_in_slope_m;
        max_drift = max_drift.max((p[0] - start[0]).hypot(p[1] - start[1]));
    }
    let p = rover.pose().p_in_slope_m;
    Ok(DwellReport {
        seconds: rover.now_s() - t0,
        setpoint_n,
        mean_n: if n > 0 {
            sum / n as f64
        } else {
            rover.tension_n()
        },
        min_n: lo.min(rover.tension_n()),
        max_n: hi.max(rover.tension_n()),
        drift_m: (p[0] - start[0]).hypot(p[1] - start[1]),
        max_drift_m: max_drift,
        tether_change_m: rover.world.plant.output().spool.0 - spool0,
    })
}

/// What following a mission on the simulated rover did.
#[derive(Debug, Clone, Serialize)]
pub struct MissionFollowReport {
    /// Per target, in visit order (only those the tour got to).
    pub targets: Vec<TargetArrival>,
    /// Per segment, in order (only those the tour got to; the last not completed when the
    /// tour stopped).
    pub segments: Vec<SegmentReport>,
    /// Every segment's every waypoint reached.
    pub completed: bool,
    /// Simulated time of the whole tour \[s\].
    pub seconds: f64,
    /// The rover's distance from a₀ in the slope plane at the end \[m\].
    pub end_from_anchor_m: f64,
    /// The plant's tether out at the end \[m\].
    pub end_tether_out_m: f64,
    /// The plan's tether at the end of the ascent home (its last waypoint on at least
    /// `MIN_START_TETHER_M`), to the rover \[m\].
    pub end_predicted_tether_m: f64,
    /// The supervisor's events.
    pub events: Vec<Event>,
    /// The injected faults' outcomes.
    pub faults: Vec<FaultOutcome>,
}

impl MissionFollowReport {
    /// The first segment with a waypoint not reached, and that waypoint.
    pub fn first_miss(&self) -> Option<(&SegmentReport, &WaypointReport)> {
        self.segments
            .iter()
            .find_map(|s| s.waypoints.iter().find(|w| !w.reached).map(|w| (s, w)))
    }
}

/// `axel hw sim --mission`: `input` followed on the simulated rover of [`rover_to_follow`]
/// (`cfg`, the mission's plant, `seed`, `faults`), one segment after the other on the same
/// rover, each waypoint given at most `timeout_s`; it stops at the first waypoint not
/// reached. At each target reached the rover dwells `dwell_s` (0: none; finite and ≥ 0).
pub fn follow_mission(
    cfg: RoverConfig,
    input: &MissionInput,
    seed: u64,
    faults: Vec<FaultSpec>,
    timeout_s: f64,
    dwell_s: f64,
) -> Result<MissionFollowReport> {
    if !(dwell_s.is_finite() && dwell_s >= 0.0) {
        return Err(crate::HwError::InvalidParameter {
            name: "dwell_s",
            value: dwell_s.to_string(),
            reason: "the dwell at each target is finite and >= 0 seconds",
        });
    }
    let first = input
        .segments
        .first()
        .ok_or_else(|| crate::HwError::InvalidParameter {
            name: "mission",
            value: "no segment".into(),
            reason: "a mission to follow visits at least one target",
        })?;
    let slope = input.setup.slope;
    let mut rover = rover_to_follow(
        cfg,
        &first.input,
        Some(input.setup.clone()),
        slope,
        seed,
        faults,
    )?;
    let origin = rover.pose().p_in_slope_m;
    let t0 = rover.now_s();
    let mut segments = Vec::with_capacity(input.segments.len());
    let mut targets = Vec::new();
    let mut completed = true;
    for seg in &input.segments {
        // The segment's waypoints relative to where the rover is now (the executor's
        // frame), from the tour's start: no drift from leg to leg.
        let here = rover.pose().p_in_slope_m;
        let shift = [here[0] - origin[0], here[1] - origin[1]];
        let mut local = seg.input.clone();
        for w in &mut local.waypoints {
            w.p_in_slope_m = [w.p_in_slope_m[0] - shift[0], w.p_in_slope_m[1] - shift[1]];
        }
        let mut reports = executor::execute(&mut rover, &local, timeout_s)?;
        for r in &mut reports {
            r.p_in_slope_m = [r.p_in_slope_m[0] + shift[0], r.p_in_slope_m[1] + shift[1]];
            r.t_s -= t0;
        }
        let done = reports.len() == local.waypoints.len() && reports.iter().all(|r| r.reached);
        if let SegmentKind::Descent { leg, target } = seg.kind {
            let setpoint = local.waypoints.last().map_or(f64::NAN, |w| w.tension_n);
            // On arrival, before any dwell.
            let tether_out_m = rover.world.plant.output().spool.0;
            let wraps = rover.world.plant.wrap_points().count();
            let held = if done && dwell_s > 0.0 {
                Some(dwell(&mut rover, dwell_s, setpoint)?)
            } else {
                None
            };
            let last = reports.last();
            targets.push(TargetArrival {
                target,
                leg,
                point: input.targets.get(target).copied().unwrap_or([f64::NAN; 2]),
                reached: done,
                arrival_s: last.map_or(rover.now_s() - t0, |r| r.t_s),
                predicted_n: local.waypoints.last().map_or(f64::NAN, |w| w.tension_n),
                measured_n: last.map_or(rover.tension_n(), |r| r.measured_n),
                tether_out_m,
                predicted_tether_m: seg.tether_length_m.last().copied().unwrap_or(f64::NAN),
                wraps,
                dwell: held,
            });
        }
        segments.push(SegmentReport {
            kind: seg.kind,
            waypoints: reports,
            wraps_at_end: rover
                .world
                .plant
                .wrap_points()
                .map(|w| [w[0], w[1]])
                .collect(),
        });
        if !done {
            completed = false;
            break;
        }
    }
    let p = rover.pose().p_in_slope_m;
    let a0 = rover.world.plant.anchor0_in_slope().unwrap_or([0.0; 3]);
    Ok(MissionFollowReport {
        targets,
        segments,
        completed,
        seconds: rover.now_s() - t0,
        end_from_anchor_m: (p[0] - a0[0]).hypot(p[1] - a0[1]),
        end_tether_out_m: rover.world.plant.output().spool.0,
        end_predicted_tether_m: input.end_tether_length_m,
        events: rover.master.events().to_vec(),
        faults: rover.outcomes(),
    })
}
