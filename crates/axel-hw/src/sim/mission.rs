//! `axel hw sim --mission`: a planner's mission ([`MissionInput`]) followed on one simulated
//! rover, segment after segment with no reset between them (the plant's wraps, tether and
//! tension loop carry from each leg into the next), reporting per waypoint as `--plan` does
//! and per target: reached, when, the measured against the predicted tension on arrival, the
//! tether out.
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
/// reached.
pub fn follow_mission(
    cfg: RoverConfig,
    input: &MissionInput,
    seed: u64,
    faults: Vec<FaultSpec>,
    timeout_s: f64,
) -> Result<MissionFollowReport> {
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
            let last = reports.last();
            let plant = &rover.world.plant;
            targets.push(TargetArrival {
                target,
                leg,
                point: input.targets.get(target).copied().unwrap_or([f64::NAN; 2]),
                reached: done,
                arrival_s: last.map_or(rover.now_s() - t0, |r| r.t_s),
                predicted_n: local.waypoints.last().map_or(f64::NAN, |w| w.tension_n),
                measured_n: last.map_or(rover.tension_n(), |r| r.measured_n),
                tether_out_m: plant.output().spool.0,
                predicted_tether_m: seg.tether_length_m.last().copied().unwrap_or(f64::NAN),
                wraps: plant.wrap_points().count(),
            });
        }
        segments.push(SegmentReport {
            kind: seg.kind,
            waypoints: reports,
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
