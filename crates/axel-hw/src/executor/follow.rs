//! Following a [`PlanInput`] on a [`RoverIo`] in x and y — pure pursuit on each segment of
//! the waypoint polyline, the heading turned by the difference of the two wheels' speeds
//! (differential steering), caster held, spool by the tension loop with the plan's predicted
//! tension as its set-point (less where the rover heads far off its tether, so that the
//! tether's yaw couple stays within the wheels' grip: [`setpoint_off_tether`]) — comparing the measured tension with the prediction along the
//! way, the path with the plan's (cross-track error, max and RMS, per segment; bound
//! [`CROSS_TRACK_BOUND_M`]), and the anchor point the tether pulls from with the plan's
//! (wraps asked for on the descent, unwraps on the ascent).
//!
//! The same code follows a plan on the simulated rover (its pose the plant's truth; its
//! plant asked to wrap where the plan's tether does) and on the real master over a bus (its
//! pose from wheel odometry; it takes the plan's word for the anchor point). The rover backs
//! down (arm up the tether) and drives up forwards: the pursuit takes the direction of the
//! target.
//!
//! Commands are ramped ([`ACCEL_MAX`]) so that the arm tip's motion along the tether stays
//! within what the spool can follow; each step the executor gives the master the tether's
//! bearing from the arm, for the feed-forward of the tip's swing when turning.
//!
//! May touch: the [`RoverIo`] it is given, serde.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::plan_input::PlanInput;
use super::rover_io::RoverIo;
use crate::error::Result;

/// How one waypoint went.
#[allow(
    clippy::struct_excessive_bools,
    reason = "a report: each flag answers its own question"
)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointReport {
    /// Index along the plan's leg (from the input's `first_index`).
    pub index: usize,
    /// Reached (the axle centre within [`ARRIVAL_M`] of it in the slope plane).
    pub reached: bool,
    /// When \[s\].
    pub t_s: f64,
    /// Where the rover was then, thesis frame relative to its start (x up-slope, y across)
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
    /// An unwrap the plan asked for that had not happened then: the waypoint's anchor is
    /// one the plant's tether wraps on its way to a later one it still pulls from (the
    /// tether had not yet straightened at the later wraps).
    pub unwrap_pending: bool,
    /// Whether `anchor_in_slope_m`, `wrap_pending` and `unwrap_pending` are measured (the
    /// simulated plant's truth); on a real rover, which does not sense where its tether
    /// wraps, they are the plan's word. JSON key `anchor_measured`, left out when true.
    #[serde(default = "measured", skip_serializing_if = "is_measured")]
    pub anchor_measured: bool,
}

/// `anchor_measured`'s default (serde).
fn measured() -> bool {
    true
}

/// Whether `anchor_measured` is true (serde's skip test).
#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde passes a reference"
)]
fn is_measured(b: &bool) -> bool {
    *b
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

/// How long the executor waits after a trip for every drive's quick-stop acknowledgement
/// \[s\] (five times the supervisor's 20 ms bound).
const STOP_WAIT_S: f64 = 0.1;

/// The largest yaw couple the executor lets the tether put on the rover, as a fraction of
/// the couple `T L` the plan's tension `T` makes pulling at right angles to the arm (of
/// length `L`) \[1\]: where the rover heads at `b` off its tether the set-point is the plan's
/// tension times `min(1, OFF_TETHER_COUPLE / |sin b|)` ([`setpoint_off_tether`]).
///
/// The plan's statics (Eq. 5.1) have the rover along its tether, which then pulls the arm's
/// tip straight along the arm. A path across the tether (a traverse passing below the anchor)
/// has the rover head up to 90° off it: the same tension then pulls the tip sideways, a yaw
/// couple `T L sin b` about the axle that only the wheels' differential traction holds, at
/// most `μ N w_b` (`N` the rover's normal force, shared by the wheels at ±`w_b` from the axle
/// centre: half the wheel base). With the plan's tension the rover's hanging weight, `T ≈ m
/// g sin α`, the couple at 90° is `tan α L / (μ w_b)` of that: for Axel 2 (L = 0.8 m, w_b =
/// 0.4 m, μ = 0.8) 0.91 on a 20° slope — the wheels' whole grip, none left to drive or
/// steer. Followed at the plan's tension, the 20° mission's traverse below a₀ saturated the
/// steering, the wheels slipped (the odometry's yaw rate, and with it the spool's
/// feed-forward, 0.3 m/s wrong), the tether turned the rover towards itself and the
/// tension reached 67 N (the prediction 22 N), tripping the anchor's margin. 0.7 of it
/// keeps the couple within 0.64 of the grip there, a third left to drive and steer, and
/// leaves the set-point alone while the rover heads within asin 0.7 = 44° of its tether
/// (the plan's own headings, and the executor's 30° corners, where the rover turns ahead of
/// its tether). Across the tether, the wheels' side grip holds the weight the tether no
/// longer does (`μ N` ≫ `m g sin α` on a slope the rover can stand on). On 30° the couple at
/// 90° is still the whole grip (0.7 × 1.44): a path square across the tether there is
/// beyond the rover at any tension that holds it (see the L-shaped plan's test).
///
/// The same number as the planner's share of the wheels' grip for the tether's couple
/// (axel-dyn's `TETHER_COUPLE_SHARE`, the one place it is set): the planner keeps a plan's
/// headings within `steer_bound_rad` of its tether where the rover cannot stand alone
/// (tan α > μ), so the executor's cap is the second line, for what the plan's statics leave
/// out.
pub const OFF_TETHER_COUPLE: f64 = axel_dyn::TETHER_COUPLE_SHARE;

/// The tension set-point for the plan's `tension_n` with the rover heading `bearing_rad` off
/// its tether (the tether's direction from the arm's, [`tether_bearing`]): the plan's
/// tension, less where the rover heads more than 44° off its tether so that the tether's
/// yaw couple stays within [`OFF_TETHER_COUPLE`] of the plan's tension's at right angles.
pub fn setpoint_off_tether(tension_n: f64, bearing_rad: f64) -> f64 {
    let s = bearing_rad.sin().abs();
    if s > OFF_TETHER_COUPLE {
        tension_n * OFF_TETHER_COUPLE / s
    } else {
        tension_n
    }
}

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

/// The largest turn of the path at a waypoint that the rover drives through without
/// slowing \[rad\] (20°): there it keeps its speed and takes the next segment on arrival;
/// at a sharper turn (a corner, the reversal at the bottom of a round trip) and at the
/// last waypoint it brakes to a stop there (see [`pursue`]) and turns in place. A plan's waypoints lie
/// every few metres along smooth paths: stopping at each would cost a deceleration and an
/// acceleration per waypoint, and the tension the rover's inertia puts on the tether
/// (`m a`) each time.
pub const PASS_TURN_MAX_RAD: f64 = 0.35;

/// Whether the path from `from` through `goal` to `next` turns at `goal` by at most
/// [`PASS_TURN_MAX_RAD`] (a zero-length segment on either side: no).
fn passes_through(from: [f64; 2], goal: [f64; 2], next: Option<[f64; 2]>) -> bool {
    let Some(next) = next else {
        return false;
    };
    let (a, b) = (
        [goal[0] - from[0], goal[1] - from[1]],
        [next[0] - goal[0], next[1] - goal[1]],
    );
    let (la, lb) = (a[0].hypot(a[1]), b[0].hypot(b[1]));
    if la < ARRIVAL_M || lb < ARRIVAL_M {
        return false;
    }
    let turn = (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
    turn.abs() <= PASS_TURN_MAX_RAD
}

/// The pure-pursuit command towards `goal` along the segment from `from`, for the rover at
/// `p` with heading `alpha` (thesis frame), at `speed`: `(v, yaw_rate)` with `v` the
/// down-slope-positive (backwards) speed of [`RoverIo::set_drive`]. The rover drives
/// backwards (arm up the tether) unless the target lies ahead of its heading; it slows to
/// stop at `goal` when `stop`, else keeps its speed through it.
fn pursue(
    p: [f64; 2],
    alpha: f64,
    from: [f64; 2],
    goal: [f64; 2],
    speed: f64,
    stop: bool,
) -> (f64, f64) {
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
    // Towards a goal to stop at, no faster than stops there at 80 % of the speed ramp's
    // deceleration (v² / 2a before the middle of the arrival disc: at 0.3 m/s that is
    // 0.28 m; slowing within a fixed 5 cm, the ramp had the rover overshoot a reversal by
    // 0.2 m) and slowing within 5 cm; turn first where the target is far off the travel.
    let slow = if stop {
        let brake = 0.8 * ACCEL_MAX.0;
        let v_stop = (2.0 * brake * (to_goal - 0.5 * ARRIVAL_M).max(0.0)).sqrt();
        (to_goal / 0.05).min(1.0).min(v_stop / speed)
    } else {
        1.0
    };
    // Pure pursuit: curvature 2 sin(bearing) / distance, the yaw rate at the nominal speed.
    // Where that yaw rate is clamped at YAW_RATE_MAX, the speed comes down with it, so that
    // the rover still drives the pursuit's arc (at 0.3 m/s an arc of the clamped yaw rate
    // alone is 0.6 m in radius, and left a segment by 0.22 m after the reversal at the
    // bottom of a round trip).
    let curvature = 2.0 * bearing.sin() / dist.max(LOOKAHEAD_M);
    let yaw = (speed * curvature).clamp(-YAW_RATE_MAX, YAW_RATE_MAX);
    let s = (speed * slow * bearing.cos().max(0.0)).min(YAW_RATE_MAX / curvature.abs());
    (-sigma * s, yaw)
}

/// The tether's direction from the arm's in the slope plane (tip → anchor point, CCW from
/// the heading) \[rad\], for the master's feed-forward ([`Master::tether_bearing_rad`]):
/// from the rover's pose and its anchor point (0, straight on along the arm, where the
/// anchor point is not known). The arm's tip is taken along the heading at the arm's
/// length.
///
/// [`Master::tether_bearing_rad`]: crate::master::Master::tether_bearing_rad
fn tether_bearing<R: RoverIo + ?Sized>(rover: &R) -> f64 {
    let Some(a) = rover.anchor_in_slope() else {
        return 0.0;
    };
    let o = rover.pose();
    let l = rover.caster_length_m();
    let (s, c) = o.heading_rad.sin_cos();
    let p = o.p_in_slope_m;
    let u = [a[0] - (p[0] + l * c), a[1] - (p[1] + l * s)];
    // The angle of u from the heading h = (c, s).
    (c * u[1] - s * u[0]).atan2(c * u[0] + s * u[1])
}

/// Follows `plan` on `rover` in x and y, giving each waypoint at most `timeout_s`: pure
/// pursuit on each segment (from the previous waypoint, or the start, to the next), the
/// heading turned by the difference of the wheels' speeds, the spool by the tension loop
/// with the waypoint's predicted tension as its set-point. Each waypoint's anchor, with the
/// plan's anchors before it, is asked of the rover ([`RoverIo::expect_anchor`]: a simulated
/// plant wraps where the plan's tether does, and unwraps by itself where its tether
/// straightens; a real rover takes the plan's word) and reported on arrival
/// ([`RoverIo::anchor_report`]).
pub fn execute<R: RoverIo + ?Sized>(
    rover: &mut R,
    plan: &PlanInput,
    timeout_s: f64,
) -> Result<Vec<WaypointReport>> {
    execute_with(rover, plan, timeout_s, &|_, _| ControlFlow::Continue(()))
}

/// As [`execute`], calling `hook(waypoints done, waypoints in all)` after each waypoint: a
/// progress report, and a way to stop — on `Break` the rover stops at the executor's ramp
/// and the reports so far are returned.
pub fn execute_with<R: RoverIo + ?Sized>(
    rover: &mut R,
    plan: &PlanInput,
    timeout_s: f64,
    hook: &dyn Fn(usize, usize) -> ControlFlow<()>,
) -> Result<Vec<WaypointReport>> {
    if !(timeout_s.is_finite() && timeout_s > 0.0) {
        return Err(crate::HwError::InvalidParameter {
            name: "timeout per waypoint",
            value: format!("{timeout_s} s"),
            reason: "must be finite and > 0",
        });
    }
    let p0 = rover.pose().p_in_slope_m;
    let half_base = rover.half_wheel_base_m();
    let rel = |p: [f64; 2]| [p[0] - p0[0], p[1] - p0[1]];
    let mut out = Vec::with_capacity(plan.waypoints.len());
    let mut from = [0.0, 0.0];
    // The command (speed, yaw rate), ramped across waypoints.
    let mut cmd = (0.0, 0.0);
    // The length of the last control step (the ramp takes the next to be as long).
    let mut dt = 0.0;
    for (index, w) in plan.waypoints.iter().enumerate() {
        rover.expect_anchor(
            w.anchor_in_slope_m,
            w.anchor_turn_ccw,
            &w.anchors_before,
            p0,
        )?;
        let goal = w.p_in_slope_m;
        let next = plan.waypoints.get(index + 1).map(|n| n.p_in_slope_m);
        let stop = !passes_through(from, goal, next);
        rover.set_setpoint(setpoint_off_tether(w.tension_n, tether_bearing(rover)));
        let start = rover.now_s();
        let (mut max_error, mut max_xt, mut sum_xt2, mut n) = (0.0_f64, 0.0_f64, 0.0, 0_u32);
        let mut reached = false;
        while rover.now_s() - start < timeout_s && !rover.tripped() {
            let o = rover.pose();
            let p = rel(o.p_in_slope_m);
            if (goal[0] - p[0]).hypot(goal[1] - p[1]) < ARRIVAL_M {
                reached = true;
                break;
            }
            let want = pursue(p, o.heading_rad, from, goal, plan.speed_m_s, stop);
            cmd = ramp(cmd, want, ramp_step_s(dt));
            let bearing = tether_bearing(rover);
            rover.set_tether_bearing(bearing);
            rover.set_setpoint(setpoint_off_tether(w.tension_n, bearing));
            // α̇ = −steer / w_b (RoverIo::set_drive).
            rover.set_drive(cmd.0, -cmd.1 * half_base);
            dt = rover.step()?;
            let xt = to_segment(rel(rover.pose().p_in_slope_m), from, goal).0;
            max_xt = max_xt.max(xt);
            sum_xt2 += xt * xt;
            n += 1;
            max_error = max_error.max((rover.tension_n() - w.tension_n).abs());
        }
        if !reached {
            cmd = (0.0, 0.0);
            rover.set_drive(0.0, 0.0);
        }
        let anchor = rover.anchor_report(w.anchor_in_slope_m);
        out.push(WaypointReport {
            index: plan.first_index + index,
            reached,
            t_s: rover.now_s(),
            p_in_slope_m: rel(rover.pose().p_in_slope_m),
            predicted_n: w.tension_n,
            measured_n: rover.tension_n(),
            max_error_n: max_error,
            max_cross_track_m: max_xt,
            rms_cross_track_m: if n > 0 {
                (sum_xt2 / f64::from(n)).sqrt()
            } else {
                0.0
            },
            anchor_in_slope_m: anchor.anchor_in_slope_m,
            wrap_pending: anchor.wrap_pending,
            unwrap_pending: anchor.unwrap_pending,
            anchor_measured: anchor.measured,
        });
        if !reached || hook(index + 1, plan.waypoints.len()).is_break() {
            break;
        }
        from = goal;
    }
    // At the end, stop at the same ramp (the tension loop following).
    while cmd != (0.0, 0.0) && !rover.tripped() {
        cmd = ramp(cmd, (0.0, 0.0), ramp_step_s(dt));
        rover.set_drive(cmd.0, -cmd.1 * half_base);
        dt = rover.step()?;
    }
    rover.set_drive(0.0, 0.0);
    // After a trip, until every drive has acknowledged the quick stop (the supervisor's
    // bound is 20 ms; at most STOP_WAIT_S), so that what follows reads a stopped rover.
    if rover.tripped() {
        let until = rover.now_s() + STOP_WAIT_S;
        while !rover.all_stopped() && rover.now_s() < until {
            rover.step()?;
        }
    }
    Ok(out)
}

/// The step the ramp takes towards the next command \[s\]: the last control step's length
/// (the simulated rover's 1 ms, a real bus's cycle), at most [`MAX_RAMP_STEP_S`] (a late
/// cycle must not let the command jump), and [`FIRST_RAMP_STEP_S`] before any step ran.
fn ramp_step_s(last: f64) -> f64 {
    if last > 0.0 {
        last.min(MAX_RAMP_STEP_S)
    } else {
        FIRST_RAMP_STEP_S
    }
}

/// The ramp's step before the first control step \[s\] (the simulated rover's 1 ms).
const FIRST_RAMP_STEP_S: f64 = 1e-3;

/// The longest step the ramp takes at once \[s\] (five 2 ms cycles).
const MAX_RAMP_STEP_S: f64 = 0.01;

#[cfg(test)]
mod tests {

    use std::f64::consts::FRAC_PI_2;

    use super::*;

    #[test]
    fn pursuit_backs_down_the_tether_and_turns_the_heading_away_from_the_target_side() {
        // The rover at the origin heading up-slope (α = 0, arm towards the anchor). A goal
        // straight below: back down (v > 0 is down-slope, backwards), no turn. A goal ahead:
        // drive forwards (v < 0). A goal below and to +y: backing towards +y needs the
        // heading to point to −y, so α must fall (yaw < 0); to −y, the mirror image.
        let speed = 0.1;
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, 0.0], speed, true);
        assert!((v - speed).abs() < 1e-12 && yaw.abs() < 1e-12, "{v} {yaw}");
        let (v, _) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [1.0, 0.0], speed, true);
        assert!((v + speed).abs() < 1e-12, "{v}");
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, 0.5], speed, true);
        assert!(v > 0.0 && yaw < 0.0, "{v} {yaw}");
        let (v2, yaw2) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [-1.0, -0.5], speed, true);
        assert!(
            (v2 - v).abs() < 1e-12 && (yaw2 + yaw).abs() < 1e-12,
            "{v2} {yaw2}"
        );
        // Pure pursuit's curvature: 2 sin(bearing) / distance to the target, the target
        // LOOKAHEAD_M along the segment. Abeam of a segment running down at y = 0.1: the
        // target is at (−0.15, 0.1), bearing atan2(0.1, 0.15) from the travel direction −x.
        // (At 0.05 m/s, under the YAW_RATE_MAX clamp.)
        let (_, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.1], [-2.0, 0.1], 0.05, true);
        let (d, b) = (0.15_f64.hypot(0.1), 0.1_f64.atan2(0.15));
        assert!((yaw - (-0.05 * 2.0 * b.sin() / d)).abs() < 1e-12, "{yaw}");
        // At 0.1 m/s the yaw rate is clamped, and the speed comes down so that the rover
        // still drives that curvature: yaw / v = 2 sin(bearing) / distance.
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.1], [-2.0, 0.1], speed, true);
        assert!((yaw + YAW_RATE_MAX).abs() < 1e-12, "{yaw}");
        assert!(v > 0.0 && v < speed * b.cos(), "{v}");
        assert!((yaw / v + 2.0 * b.sin() / d).abs() < 1e-9, "{v} {yaw}");
        // A target abeam (bearing 90°): turn in place first.
        let (v, yaw) = pursue([0.0, 0.0], 0.0, [0.0, 0.0], [0.0, 1.0], speed, true);
        assert!(v.abs() < 1e-12 && yaw.abs() > 0.0, "{v} {yaw}");
        // Short of a goal straight below, to stop there: no faster than stops at 80 % of
        // the ramp's deceleration before the middle of the arrival disc, √(2 · 0.16 · (d −
        // 0.01)), and slowing within 5 cm (d / 0.05 of the speed). At 4 cm: 0.098 m/s, and
        // 0.8 of 0.1 m/s; at 20 cm, 0.25 m/s: under 0.3 m/s, above 0.1 m/s. Driving through
        // it: all of the speed.
        let v_at = |d: f64, speed: f64, stop: bool| {
            pursue([0.0, 0.0], 0.0, [1.0, 0.0], [-d, 0.0], speed, stop).0
        };
        assert!((v_at(0.04, 0.1, true) - 0.08).abs() < 1e-12);
        let brake = |d: f64| (2.0 * 0.16 * (d - 0.01_f64)).sqrt();
        assert!((v_at(0.2, 0.3, true) - brake(0.2)).abs() < 1e-12);
        assert!((v_at(0.2, 0.1, true) - 0.1).abs() < 1e-12);
        assert!(v_at(0.01, 0.1, true).abs() < 1e-12);
        assert!((v_at(0.01, speed, false) - speed).abs() < 1e-12);
    }

    #[test]
    fn the_set_point_caps_the_tethers_yaw_couple_off_the_tether() {
        // Along its tether (b = 0) and up to asin(OFF_TETHER_COUPLE) = 44° off: the plan's
        // tension. Beyond, the couple T L |sin b| stays OFF_TETHER_COUPLE of the plan's
        // tension's at right angles: at 90° 0.7 of the tension, at 60° 0.7 / sin 60° of it;
        // either side, and with the tether behind the arm (180° − b) the same.
        let t = 24.0;
        for b_deg in [0.0_f64, 10.0, 30.0, -30.0, 150.0, 180.0] {
            let b = b_deg.to_radians();
            assert!((setpoint_off_tether(t, b) - t).abs() < 1e-9, "{b_deg}");
        }
        assert!((setpoint_off_tether(t, FRAC_PI_2) - 0.7 * t).abs() < 1e-12);
        assert!((setpoint_off_tether(t, -FRAC_PI_2) - 0.7 * t).abs() < 1e-12);
        for b_deg in [45.0_f64, 60.0, 90.0, 119.0, -75.0] {
            let b = b_deg.to_radians();
            let sp = setpoint_off_tether(t, b);
            assert!(sp < t, "{b_deg}");
            assert!(
                (sp * b.sin().abs() - OFF_TETHER_COUPLE * t).abs() < 1e-9,
                "{b_deg}: couple {}",
                sp * b.sin().abs()
            );
        }
        // Continuous where the cap starts (44°).
        let at = OFF_TETHER_COUPLE.asin();
        assert!((setpoint_off_tether(t, at + 1e-9) - t).abs() < 1e-6);
    }

    #[test]
    fn the_rover_drives_through_gentle_turns_and_stops_at_sharp_ones() {
        let (from, goal) = ([0.0, 0.0], [-1.0, 0.0]);
        // Straight on, and 15° off: through. 30°, a right angle, back the way it came,
        // the last waypoint, a zero-length next segment: stop.
        let at = |deg: f64| {
            let a = deg.to_radians();
            Some([goal[0] - a.cos(), goal[1] + a.sin()])
        };
        assert!(passes_through(from, goal, at(0.0)));
        assert!(passes_through(from, goal, at(15.0)));
        assert!(passes_through(from, goal, at(-15.0)));
        assert!(!passes_through(from, goal, at(30.0)));
        assert!(!passes_through(from, goal, at(90.0)));
        assert!(!passes_through(from, goal, at(180.0)));
        assert!(!passes_through(from, goal, None));
        assert!(!passes_through(from, goal, Some(goal)));
    }
}
