//! The plan executor: follows a list of waypoints with predicted tensions in the simulated
//! plant in x and y — pure pursuit on each segment of the waypoint polyline, the heading
//! turned by the difference of the two wheels' speeds (differential steering), caster held,
//! spool by the tension loop with the plan's predicted tension as its set-point — and
//! compares the measured tension with the prediction along the way, and the path with the
//! plan's (cross-track error, max and RMS, per segment; bound [`CROSS_TRACK_BOUND_M`]).
//!
//! Input: [`PlanInput`] (waypoints in metres in the thesis slope frame — x up-slope, y
//! across — and the tension predicted at each, optionally the intermediate anchor the
//! tether wraps there), built from the Planner's `Plan` by [`PlanInput::from_plan`] or read
//! from its own JSON:
//! `{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [x, y], "tension_n": T,
//! "anchor_in_slope_m": [x, y]}, …]}` (`anchor_in_slope_m` optional, relative to a₀; the
//! waypoints relative to the rover's start). The plant is a plane slope
//! ([`crate::sim::plant`]); a planner's wrap points are placed relative to its a₀. Set up by
//! [`plant_setup`] (`SimOptions::plant`) it is the plan's at a waypoint: the plan's rover
//! and gravity, that row's slope, a₀ where the plan has it, the wrap it starts on — then
//! the comparison measured-vs-predicted is against the plan's own statics; otherwise a₀ is
//! the default simulated rover's, `caster_length + tether_length` up-slope of the start.
//!
//! Commands are ramped ([`ACCEL_MAX`]) so that the arm tip's motion along the tether stays
//! within what the spool can follow; each cycle the executor gives the master the tether's
//! bearing from the arm, for the feed-forward of the tip's swing when turning.
//!
//! May touch: [`SimRover`], the plant's set-up, axel-plan's `Plan` (read only), serde.

use serde::{Deserialize, Serialize};

use crate::error::{HwError, Result};
use crate::sim::plant::PlantSetup;
use crate::sim::rover::SimRover;

/// One waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Position in the slope plane, thesis frame (x up-slope, y across) \[m\], relative to
    /// the rover's start.
    pub p_in_slope_m: [f64; 2],
    /// Tension the plan predicts there \[N\].
    pub tension_n: f64,
    /// The intermediate anchor the tether wraps there, if any (its most immediate anchor
    /// when that is not a₀), slope frame relative to the first anchor a₀ \[m\] (the
    /// executor places it relative to the plant's a₀). JSON key `anchor_in_slope_m`,
    /// optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor_in_slope_m: Option<[f64; 2]>,
}

/// What the executor follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanInput {
    /// Waypoints in order.
    pub waypoints: Vec<Waypoint>,
    /// Driving speed \[m/s\].
    pub speed_m_s: f64,
}

impl PlanInput {
    /// The descent of a planner's [`axel_plan::Plan`] (DEM frame: x across, y down the rows,
    /// horizontal metres) as the executor's input: each waypoint relative to the first,
    /// lifted onto the slope plane (a step down the rows of Δy horizontal is Δy / cos α
    /// along its row's plane), turned into the thesis slope frame by axel-dyn's
    /// `slope_from_map`, with the plan's predicted tension at the rover.
    pub fn from_plan(plan: &axel_plan::Plan, speed_m_s: f64) -> Result<Self> {
        Self::from_plan_at(plan, 0, speed_m_s)
    }

    /// As [`PlanInput::from_plan`], the descent from its waypoint `start` on (relative to
    /// that one): what a rover set up there by [`plant_setup`] follows.
    pub fn from_plan_at(plan: &axel_plan::Plan, start: usize, speed_m_s: f64) -> Result<Self> {
        let first = start_waypoint(plan, start)?;
        let mut waypoints = Vec::with_capacity(plan.descent.len() - start);
        let (mut down_m, mut prev_y) = (0.0, first.point[1]);
        for w in &plan.descent[start..] {
            let Some(tension_n) = w.tension_n else {
                return Err(HwError::InvalidParameter {
                    name: "plan",
                    value: format!("waypoint {:?} has no predicted tension", w.point),
                    reason: "every waypoint to follow needs its predicted tension",
                });
            };
            down_m += down_rows(w.point[1] - prev_y, w.slope_deg);
            prev_y = w.point[1];
            let s = axel_dyn::slope_from_map([w.point[0] - first.point[0], down_m, 0.0]);
            waypoints.push(Waypoint {
                p_in_slope_m: [s[0], s[1]],
                tension_n,
                anchor_in_slope_m: immediate_from_a0(plan, w),
            });
        }
        let input = Self {
            waypoints,
            speed_m_s,
        };
        input.check()?;
        Ok(input)
    }

    /// Parses JSON — the executor's own form, or a `plan.json` of `axel plan` (its descent,
    /// at `speed_m_s`) — and checks the numbers.
    pub fn from_json_or_plan(text: &str, speed_m_s: f64) -> Result<Self> {
        match serde_json::from_str::<axel_plan::Plan>(text) {
            Ok(plan) => Self::from_plan(&plan, speed_m_s),
            Err(_) => Self::from_json(text),
        }
    }

    /// Parses JSON as [`PlanInput::from_json_or_plan`] does, with the plant to follow it
    /// on: for a `plan.json` of `axel plan`, its descent from waypoint `start` on (by
    /// default the first whose tether from a₀ is at least [`MIN_START_TETHER_M`] long) and
    /// the plant set up there by [`plant_setup`] for `rover` (the plan does not carry its
    /// rover: the planner's `PlanParams::rover` by default); for the executor's own JSON,
    /// no set-up (the default plant), and `start` must be `None`.
    pub fn with_plant(
        text: &str,
        speed_m_s: f64,
        start: Option<usize>,
        rover: &axel_dyn::Rover,
    ) -> Result<(Self, Option<PlantSetup>)> {
        if let Ok(plan) = serde_json::from_str::<axel_plan::Plan>(text) {
            let start = match start {
                Some(k) => k,
                None => plan
                    .descent
                    .iter()
                    .position(|w| w.tether_length_m >= MIN_START_TETHER_M)
                    .ok_or_else(|| HwError::InvalidParameter {
                        name: "plan",
                        value: format!("longest tether {} m", plan.max_tether_length_m),
                        reason: "no descent waypoint with a tether long enough to start on",
                    })?,
            };
            let input = Self::from_plan_at(&plan, start, speed_m_s)?;
            return Ok((input, Some(plant_setup(&plan, start, rover)?)));
        }
        if let Some(k) = start {
            return Err(HwError::InvalidParameter {
                name: "plan start",
                value: k.to_string(),
                reason: "a start waypoint applies to a plan.json of `axel plan` only",
            });
        }
        Ok((Self::from_json(text)?, None))
    }

    /// Parses JSON and checks the numbers.
    pub fn from_json(text: &str) -> Result<Self> {
        let p: Self = serde_json::from_str(text).map_err(|e| HwError::Parse {
            what: "plan (JSON)".into(),
            message: e.to_string(),
        })?;
        p.check()?;
        Ok(p)
    }

    /// Checks the numbers: finite waypoints, tensions ≥ 0, 0 < speed ≤ 0.5 m/s.
    fn check(&self) -> Result<()> {
        let p = self;
        let bad = |v: String| HwError::InvalidParameter {
            name: "plan",
            value: v,
            reason: "finite waypoints, tensions ≥ 0, 0 < speed ≤ 0.5 m/s",
        };
        if !(p.speed_m_s > 0.0 && p.speed_m_s <= 0.5) {
            return Err(bad(format!("speed_m_s = {}", p.speed_m_s)));
        }
        for w in &p.waypoints {
            if !(w.p_in_slope_m.iter().all(|v| v.is_finite())
                && w.anchor_in_slope_m.iter().flatten().all(|v| v.is_finite())
                && w.tension_n.is_finite()
                && w.tension_n >= 0.0)
            {
                return Err(bad(format!("{w:?}")));
            }
        }
        Ok(())
    }
}

/// The shortest tether a plant set up from a plan starts on by default \[m\]: the length the
/// tension loop was tuned on (a shorter free tether is stiffer, `EA / l`, and raises the
/// loop's gain; the plan's first waypoints sit at a₀ itself).
pub const MIN_START_TETHER_M: f64 = 3.0;

/// The plan's descent waypoint `start`, or an error naming it.
fn start_waypoint(plan: &axel_plan::Plan, start: usize) -> Result<&axel_plan::Waypoint> {
    plan.descent
        .get(start)
        .ok_or_else(|| HwError::InvalidParameter {
            name: "plan",
            value: format!(
                "start waypoint {start} of {} descent waypoints",
                plan.descent.len()
            ),
            reason: "a plan to follow needs waypoints from where it starts",
        })
}

/// A step of `dy` horizontal metres down the DEM's rows, along a row plane of signed slope
/// `slope_deg` (negative: the terrain falls with y, so +y is down): `dy / cos α` in the
/// plane, positive down-slope.
fn down_rows(dy: f64, slope_deg: f64) -> f64 {
    let alpha = slope_deg.to_radians();
    (if alpha <= 0.0 { dy } else { -dy }) / alpha.cos()
}

/// The DEM-frame offset `d` (x across, y down the rows, horizontal) lifted onto the plane of
/// slope `slope_deg` in the thesis slope frame (x up-slope, y across) \[m\].
fn lift(d: [f64; 2], slope_deg: f64) -> [f64; 2] {
    let s = axel_dyn::slope_from_map([d[0], down_rows(d[1], slope_deg), 0.0]);
    [s[0], s[1]]
}

/// The waypoint's most immediate anchor when it is not a₀ (the plan's `anchor_point` off
/// a₀: an intermediate anchor or a corner the tether wraps on the way), relative to a₀ on
/// the waypoint's plane, slope frame.
fn immediate_from_a0(plan: &axel_plan::Plan, w: &axel_plan::Waypoint) -> Option<[f64; 2]> {
    let d = [
        w.anchor_point[0] - plan.anchor[0],
        w.anchor_point[1] - plan.anchor[1],
    ];
    (d[0].hypot(d[1]) > 1e-9).then(|| lift(d, w.slope_deg))
}

/// The plant as the plan has it at its descent waypoint `start`, for `rover` (the plan's:
/// the planner's `PlanParams::rover`, which the plan does not carry): the plane of that
/// waypoint's row (`slope_deg`), a₀ where the plan's anchor lies from the waypoint (lifted
/// onto that plane as [`PlanInput::from_plan`] lifts the path), and the immediate anchor
/// there when it is not a₀. The plant's tether out is then the plan's `tether_length_m`
/// less the arm (the plan measures to the rover, the plant's tether ends at the arm's tip).
pub fn plant_setup(
    plan: &axel_plan::Plan,
    start: usize,
    rover: &axel_dyn::Rover,
) -> Result<PlantSetup> {
    let w = start_waypoint(plan, start)?;
    let a0 = lift(
        [plan.anchor[0] - w.point[0], plan.anchor[1] - w.point[1]],
        w.slope_deg,
    );
    Ok(PlantSetup {
        rover: rover.clone(),
        slope: w.slope_deg.abs().to_radians(),
        anchor0_in_slope_m: a0,
        immediate_in_slope_m: immediate_from_a0(plan, w).map(|a| [a0[0] + a[0], a0[1] + a[1]]),
    })
}

/// How one waypoint went.
#[derive(Debug, Clone, Serialize)]
pub struct WaypointReport {
    /// Index in the plan.
    pub index: usize,
    /// Reached (the axle centre within [`ARRIVAL_M`] of it in the slope plane).
    pub reached: bool,
    /// When \[s\].
    pub t_s: f64,
    /// Where the rover was then, slope frame relative to its start (x up-slope, y across)
    /// \[m\].
    pub p_in_slope_m: [f64; 2],
    /// Predicted tension \[N\].
    pub predicted_n: f64,
    /// Measured (filtered) tension on arrival \[N\].
    pub measured_n: f64,
    /// Largest |measured − predicted| on the way there \[N\].
    pub max_error_n: f64,
    /// Largest distance of the axle centre from the segment to this waypoint (from the
    /// previous one; from the start for the first) on the way \[m\].
    pub max_cross_track_m: f64,
    /// RMS of that distance over the control cycles on the way \[m\].
    pub rms_cross_track_m: f64,
    /// The anchor point the plant's tether pulled from then (a₀ or the wrap it took), slope
    /// frame relative to a₀ \[m\] (`[0, 0]` for a₀; compare the waypoint's
    /// `anchor_in_slope_m`).
    pub anchor_in_slope_m: [f64; 2],
    /// A wrap the plan asked for whose point the tether's line had not yet swept over then
    /// (the plant still pulls from the previous anchor point).
    pub wrap_pending: bool,
}

/// Tolerance on arrival in the slope plane \[m\].
pub const ARRIVAL_M: f64 = 0.02;

/// Pure-pursuit look-ahead distance along the segment \[m\].
pub const LOOKAHEAD_M: f64 = 0.15;

/// Largest commanded yaw rate \[rad/s\].
pub const YAW_RATE_MAX: f64 = 0.5;

/// Largest change of the commanded speed \[m/s²\] and of the commanded yaw rate
/// \[rad/s²\]. The spool's rate may change by at most its slew limit (2 m/s² for Axel 2,
/// `TensionLoopParams::slew_max`), and the arm's tip moves along the tether at
/// `v cos b − L α̇ sin b` (`L` = 0.8 m the arm, `b` the tether's bearing from it): ramped
/// at these rates the tip accelerates along the tether by at most 0.2 + 0.8 × 2 = 1.8 m/s²,
/// within the spool's 2 m/s². The speed's ramp also bounds what the tether takes up of the
/// rover's acceleration before the spool catches up, about `m a` = 45 kg × 0.2 m/s² = 9 N
/// (at 0.5 m/s² the tension of a lunar plan, ≈ 36 N, swung by 26 N). Unramped, a corner's
/// jump of the yaw rate from −0.2 to +0.5 rad/s moved the tip by ≈ 0.3 m/s along the tether
/// within the wheel drives' 0.1 s lag (3 m/s²) and the stiff tether went slack in 25 ms; a
/// yaw ramp of 0.6 rad/s² lagged the pure pursuit enough that it circled the last waypoint
/// of the L-shaped plan.
pub const ACCEL_MAX: (f64, f64) = (0.2, 2.0);

/// The executor's control step \[s\] (the plant's).
const DT: f64 = 1e-3;

/// Moves `cmd` (speed, yaw rate) towards `want` by at most [`ACCEL_MAX`] × `dt`.
fn ramp(cmd: (f64, f64), want: (f64, f64), dt: f64) -> (f64, f64) {
    let (a_v, a_yaw) = ACCEL_MAX;
    (
        cmd.0 + (want.0 - cmd.0).clamp(-a_v * dt, a_v * dt),
        cmd.1 + (want.1 - cmd.1).clamp(-a_yaw * dt, a_yaw * dt),
    )
}

/// The cross-track bound the path-following law keeps on a segment (up to the drives'
/// lag): the rover starts within [`ARRIVAL_M`] of the segment's start and drives on the
/// pure-pursuit arc, a circle tangent to its heading through a target on the segment at
/// most [`LOOKAHEAD_M`] away; such an arc leaves its chord by at most half the chord (a
/// semicircle, the case of a target straight abeam), so the axle centre stays within
/// `ARRIVAL_M + LOOKAHEAD_M / 2` of the segment's line. The half wheel base does not enter:
/// the rover turns in place (speed ∝ cos of the bearing error), it has no turning radius.
pub const CROSS_TRACK_BOUND_M: f64 = ARRIVAL_M + 0.5 * LOOKAHEAD_M;

/// Distance from `p` to the segment `a`–`b` and the parameter of the nearest point.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * d[0], a[1] + t * d[1]];
    ((p[0] - q[0]).hypot(p[1] - q[1]), t)
}

/// The pure-pursuit command towards `goal` along the segment from `from`, for the rover at
/// `p` with heading `alpha` (slope frame), at `speed`: `(v, yaw_rate)` with `v` the
/// down-slope-positive (backwards) speed of [`SimRover::set_drive`]. The rover drives
/// backwards (arm up the tether) unless the target lies ahead of its heading.
fn pursue(p: [f64; 2], alpha: f64, from: [f64; 2], goal: [f64; 2], speed: f64) -> (f64, f64) {
    let (_, t) = to_segment(p, from, goal);
    let seg = [goal[0] - from[0], goal[1] - from[1]];
    let len = seg[0].hypot(seg[1]);
    let to_goal = (goal[0] - p[0]).hypot(goal[1] - p[1]);
    // Target: LOOKAHEAD_M further along the segment than the nearest point, or the goal.
    let target = if to_goal <= LOOKAHEAD_M || len == 0.0 {
        goal
    } else {
        let s = (t + LOOKAHEAD_M / len).min(1.0);
        [from[0] + s * seg[0], from[1] + s * seg[1]]
    };
    let e = [target[0] - p[0], target[1] - p[1]];
    let dist = e[0].hypot(e[1]);
    if dist < 1e-9 {
        return (0.0, 0.0);
    }
    let h = [alpha.cos(), alpha.sin()];
    // Backwards (σ = −1) unless the target is ahead of the heading.
    let sigma = if e[0] * h[0] + e[1] * h[1] > 0.0 {
        1.0
    } else {
        -1.0
    };
    let tr = [sigma * h[0], sigma * h[1]];
    // Bearing error of the target from the direction of travel (CCW positive).
    let bearing = (tr[0] * e[1] - tr[1] * e[0]).atan2(tr[0] * e[0] + tr[1] * e[1]);
    // Slow within 5 cm of the goal; turn first where the target is far off the travel.
    let s = speed * (to_goal / 0.05).min(1.0) * bearing.cos().max(0.0);
    // Pure pursuit: curvature 2 sin(bearing) / distance at the nominal speed.
    let yaw =
        (speed * 2.0 * bearing.sin() / dist.max(LOOKAHEAD_M)).clamp(-YAW_RATE_MAX, YAW_RATE_MAX);
    (-sigma * s, yaw)
}

/// The plant's anchor point now (a₀ or its last wrap), slope frame relative to a₀ \[m\].
fn anchor_from_a0(rover: &SimRover) -> [f64; 2] {
    let plant = &rover.world.plant;
    match (plant.anchor_in_slope(), plant.anchor0_in_slope()) {
        (Some(a), Some(a0)) => [a[0] - a0[0], a[1] - a0[1]],
        _ => [0.0, 0.0],
    }
}

/// The tether's direction from the arm's in the slope plane (tip → anchor point, CCW from
/// the heading) \[rad\], for the master's feed-forward ([`Master::tether_bearing_rad`]):
/// from the rover's pose and its anchor point (in the simulation its localisation is the
/// plant's state, as for the path). The arm's tip is taken along the heading at the
/// configured arm length.
///
/// [`Master::tether_bearing_rad`]: crate::master::Master::tether_bearing_rad
fn tether_bearing(rover: &SimRover) -> f64 {
    let o = rover.world.plant.output();
    let Some(a) = rover.world.plant.anchor_in_slope() else {
        return 0.0;
    };
    let l = rover.master.config().caster_length_m;
    let (s, c) = o.heading.sin_cos();
    let u = [a[0] - (o.x + l * c), a[1] - (o.y + l * s)];
    // The angle of u from the heading h = (c, s).
    (c * u[1] - s * u[0]).atan2(c * u[0] + s * u[1])
}

/// Follows `plan` on `rover` in x and y, giving each waypoint at most `timeout_s`: pure
/// pursuit on each segment (from the previous waypoint, or the start, to the next), the
/// heading turned by the difference of the wheels' speeds, the spool by the tension loop
/// with the waypoint's predicted tension as its set-point. Where a waypoint's tether wraps
/// an intermediate anchor, the plant's tether wraps it on the way there, when its line
/// sweeps over it ([`Plant::wrap_when_swept`]).
///
/// [`Plant::wrap_when_swept`]: crate::sim::plant::Plant::wrap_when_swept
pub fn execute(
    rover: &mut SimRover,
    plan: &PlanInput,
    timeout_s: f64,
) -> Result<Vec<WaypointReport>> {
    let p0 = rover.world.plant.output().p_in_slope();
    let half_base = rover.world.plant.rover().half_wheel_base();
    let rel = |p: [f64; 2]| [p[0] - p0[0], p[1] - p0[1]];
    let mut out = Vec::with_capacity(plan.waypoints.len());
    let mut from = [0.0, 0.0];
    let mut wrapped: Option<[f64; 2]> = None;
    // The command (speed, yaw rate), ramped across waypoints.
    let mut cmd = (0.0, 0.0);
    for (index, w) in plan.waypoints.iter().enumerate() {
        if let Some(a) = w.anchor_in_slope_m.filter(|a| Some(*a) != wrapped) {
            let a0 = rover
                .world
                .plant
                .anchor0_in_slope()
                .unwrap_or([p0[0], p0[1], 0.0]);
            rover
                .world
                .plant
                .wrap_when_swept([a0[0] + a[0], a0[1] + a[1]])?;
            wrapped = Some(a);
        }
        let goal = w.p_in_slope_m;
        rover.set_setpoint(w.tension_n);
        let start = rover.now().as_secs_f64();
        let (mut max_error, mut max_xt, mut sum_xt2, mut n) = (0.0_f64, 0.0_f64, 0.0, 0_u32);
        let mut reached = false;
        while rover.now().as_secs_f64() - start < timeout_s
            && rover.master.supervisor.tripped().is_none()
        {
            let o = rover.world.plant.output();
            let p = rel(o.p_in_slope());
            if (goal[0] - p[0]).hypot(goal[1] - p[1]) < ARRIVAL_M {
                reached = true;
                break;
            }
            cmd = ramp(cmd, pursue(p, o.heading, from, goal, plan.speed_m_s), DT);
            rover.master.tether_bearing_rad = tether_bearing(rover);
            // α̇ = −steer / w_b (SimRover::set_drive).
            rover.set_drive(cmd.0, -cmd.1 * half_base);
            rover.run(DT)?;
            let xt = to_segment(rel(rover.world.plant.output().p_in_slope()), from, goal).0;
            max_xt = max_xt.max(xt);
            sum_xt2 += xt * xt;
            n += 1;
            max_error = max_error.max((rover.master.tension_filtered_n - w.tension_n).abs());
        }
        if !reached {
            cmd = (0.0, 0.0);
            rover.set_drive(0.0, 0.0);
        }
        out.push(WaypointReport {
            index,
            reached,
            t_s: rover.now().as_secs_f64(),
            p_in_slope_m: rel(rover.world.plant.output().p_in_slope()),
            predicted_n: w.tension_n,
            measured_n: rover.master.tension_filtered_n,
            max_error_n: max_error,
            max_cross_track_m: max_xt,
            rms_cross_track_m: if n > 0 {
                (sum_xt2 / f64::from(n)).sqrt()
            } else {
                0.0
            },
            anchor_in_slope_m: anchor_from_a0(rover),
            wrap_pending: rover.world.plant.wrap_pending(),
        });
        if !reached {
            break;
        }
        from = goal;
    }
    // At the end, stop at the same ramp (the tension loop following).
    while cmd != (0.0, 0.0) && rover.master.supervisor.tripped().is_none() {
        cmd = ramp(cmd, (0.0, 0.0), DT);
        rover.set_drive(cmd.0, -cmd.1 * half_base);
        rover.run(DT)?;
    }
    rover.set_drive(0.0, 0.0);
    Ok(out)
}

#[cfg(test)]
mod tests {

    /// A planner's plan on a plain 30° plane: the descent, 55 m down the rows and 10 m
    /// across, arrives in the slope frame at x = −55 / cos 30° (down-slope), y = −10 (map +x
    /// is the slope frame's −y), with the plan's tension.
    #[test]
    fn a_planner_plan_is_lifted_onto_the_slope() {
        let t = 30f64.to_radians().tan();
        let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
        let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
        let plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
        let input = PlanInput::from_plan(&plan, 0.1).unwrap();
        assert_eq!(input.waypoints.len(), plan.descent.len());
        let last = input.waypoints.last().unwrap();
        let want = [-55.0 / 30f64.to_radians().cos(), -10.0];
        assert!((last.p_in_slope_m[0] - want[0]).abs() < 1e-3, "{last:?}");
        assert!((last.p_in_slope_m[1] - want[1]).abs() < 1e-9, "{last:?}");
        assert_eq!(Some(last.tension_n), plan.descent.last().unwrap().tension_n);
        assert!(
            input
                .waypoints
                .iter()
                .all(|w| w.anchor_in_slope_m.is_none())
        );
        // And through the JSON a user would pass to `axel hw sim --plan`.
        let text = serde_json::to_string(&plan).unwrap();
        assert_eq!(PlanInput::from_json_or_plan(&text, 0.1).unwrap(), input);
        // A waypoint whose tether wraps an intermediate anchor (a₁, 25 m down the rows and
        // 10 m across from a₀) carries it in the slope frame relative to a₀: lifted onto
        // the 30° plane, x = −25 / cos 30°, y = −10.
        let mut wrapped = plan.clone();
        let w = wrapped.descent.last_mut().unwrap();
        w.anchor_index = Some(1);
        w.anchor_point = [wrapped.anchor[0] + 10.0, wrapped.anchor[1] + 25.0];
        let input = PlanInput::from_plan(&wrapped, 0.1).unwrap();
        let a = input.waypoints.last().unwrap().anchor_in_slope_m.unwrap();
        // (The plane's slope from f32 heights: within 1e-3 m over 29 m, as above.)
        assert!(
            (a[0] + 25.0 / 30f64.to_radians().cos()).abs() < 1e-3,
            "{a:?}"
        );
        assert!((a[1] + 10.0).abs() < 1e-9, "{a:?}");
        assert!(input.waypoints[0].anchor_in_slope_m.is_none());
    }

    use super::*;

    #[test]
    fn pursuit_backs_down_the_tether_and_turns_the_heading_away_from_the_target_side() {
        // The rover at the origin heading up-slope (α = 0, arm towards the anchor). A goal
        // straight below: back down (v > 0 is down-slope, backwards), no turn. A goal ahead:
        // drive forwards (v < 0). A goal below and to +y: backing towards +y needs the
        // heading to point to −y, so α must fall (yaw < 0); to −y, the mirror image.
        let speed = 0.1;
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, 0.0], speed);
        assert!((v - speed).abs() < 1e-12 && yaw.abs() < 1e-12, "{v} {yaw}");
        let (v, _) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [1.0, 0.0], speed);
        assert!((v + speed).abs() < 1e-12, "{v}");
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, 0.5], speed);
        assert!(v > 0.0 && yaw < 0.0, "{v} {yaw}");
        let (v2, yaw2) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, -0.5], speed);
        assert!(
            (v2 - v).abs() < 1e-12 && (yaw2 + yaw).abs() < 1e-12,
            "{v2} {yaw2}"
        );
        // Pure pursuit's curvature: 2 sin(bearing) / distance to the target, the target
        // LOOKAHEAD_M along the segment. Abeam of a segment running down at y = 0.1: the
        // target is at (−0.15, 0.1), bearing atan2(0.1, 0.15) from the travel direction −x.
        // (At 0.05 m/s, under the YAW_RATE_MAX clamp.)
        let (_, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.1], [-2.0, 0.1], 0.05);
        let (d, b) = (0.15_f64.hypot(0.1), 0.1_f64.atan2(0.15));
        assert!((yaw - (-0.05 * 2.0 * b.sin() / d)).abs() < 1e-12, "{yaw}");
        let (_, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.1], [-2.0, 0.1], speed);
        assert!((yaw + YAW_RATE_MAX).abs() < 1e-12, "{yaw}");
        // A target abeam (bearing 90°): turn in place first.
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [0.0, 1.0], speed);
        assert!(v.abs() < 1e-12 && yaw.abs() > 0.0, "{v} {yaw}");
    }

    #[test]
    fn parse_refuses_bad_plans() {
        assert!(PlanInput::from_json(r#"{"waypoints": [], "speed_m_s": 0.1}"#).is_ok());
        let e = PlanInput::from_json(r#"{"waypoints": [], "speed_m_s": 3}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed_m_s = 3"), "{e}");
        let e = PlanInput::from_json(
            r#"{"waypoints": [{"p_in_slope_m": [0, 0], "tension_n": -1}], "speed_m_s": 0.1}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("tension_n: -1"), "{e}");
        assert!(
            PlanInput::from_json("{")
                .unwrap_err()
                .to_string()
                .contains("plan (JSON)")
        );
    }
}
