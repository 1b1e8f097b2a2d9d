//! Steering against the tether (issue 22): on a plane the rover cannot stand on at the plan's
//! μ, every planned heading stays within the steering bound of its tether, or the planner
//! says where it does not; on a plane it can stand on there is no bound.
//!
//! The truth here is computed from the output's geometry, not from the planner's fields: on
//! a plane falling with y at α (no cross slope, no obstacle: the tether straight from its
//! anchor), a horizontal DEM offset (dx, dy) lies in the slope plane as across dx, up the
//! fall line −dy / cos α; the heading is the offset to the next waypoint, the tether the
//! offset to the waypoint's anchor, and the bearing between them folded onto the arm's line
//! (|sin b|). The bound is the hand value of the free body (axel-dyn's steering module):
//! sin b ≤ 0.7 μ w_b / ((tan α − μ) L) with Axel 2's L = 0.8 m, w_b = 0.4 m.

use axel_plan::mission::{Retreat, UnvisitedReason};
use axel_plan::{
    ControllabilityChoice, Failure, MissionOrder, MissionParams, PlanParams, Planner, ReplanMode,
    Waypoint,
};
use axel_terrain::Dem;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn params(mu: f64) -> PlanParams {
    PlanParams {
        controllability: ControllabilityChoice::Coulomb { mu },
        ..PlanParams::default()
    }
}

/// A plane falling with y at `alpha_deg`, 120 × 120 cells of 1 m.
fn plane(alpha_deg: f64) -> Dem {
    let t = (alpha_deg * DEG).tan();
    Dem::from_fn(120, 120, 1.0, 1.0, |_, y| -y * t).unwrap()
}

/// The in-plane angle (from up the fall line, toward +x) of a horizontal DEM offset on the
/// plane of slope `alpha`.
fn in_plane(alpha: f64, d: [f64; 2]) -> f64 {
    d[0].atan2(-d[1] / alpha.cos())
}

/// The largest bearing between each waypoint's heading (to the next one) and its tether
/// (to its anchor) along `w`, radians, from the geometry alone; waypoints within 2 m of
/// their anchor are left out (the rover docked or leaving the dock, where a cell's offset is
/// a large angle), and so are repeated points (no heading).
fn worst_bearing(alpha: f64, w: &[Waypoint]) -> (f64, [f64; 2]) {
    let mut worst = (0.0, [0.0, 0.0]);
    for s in w.windows(2) {
        let p = s[0].point;
        let d = [s[1].point[0] - p[0], s[1].point[1] - p[1]];
        let t = [s[0].anchor_point[0] - p[0], s[0].anchor_point[1] - p[1]];
        if d[0].hypot(d[1]) < 1e-9 || t[0].hypot(t[1]) < 2.0 {
            continue;
        }
        let b = (in_plane(alpha, d) - in_plane(alpha, t)).sin().abs().asin();
        if b > worst.0 {
            worst = (b, p);
        }
    }
    worst
}

/// Two targets at the same depth 50 m below and 10 m either side of the anchor: the
/// shortest second leg traverses straight across the slope (the tether about 10° off the
/// fall line, the heading at 90°: the tether some 80° off the heading).
const ANCHOR: [f64; 2] = [60.0, 10.0];
const TARGETS: [[f64; 2]; 2] = [[50.0, 60.0], [70.0, 60.0]];

fn mission(mu: f64, retreat: Retreat) -> axel_plan::Mission {
    let planner = Planner::new(&plane(30.0), params(mu)).unwrap();
    let p = MissionParams {
        order: MissionOrder::Given,
        retreat,
        ..MissionParams::default()
    };
    planner.mission(ANCHOR, &TARGETS, &p).unwrap()
}

/// On 30° at μ 0.3 (tan 30° = 0.577 > μ: the rover hangs on its tether) the bound is
/// asin(0.7 × 0.3 × 0.4 / (0.2774 × 0.8)) = 22.25°. The traverse across is beyond it, so the
/// second leg retreats along the laid tether and comes down the other side: every waypoint
/// of the tour, checked from the geometry, heads within the bound. The tolerance: the
/// planner's tether angle is read at the waypoint and the test's from the same points, so
/// they agree to rounding; the planner samples every quarter cell between waypoints, where
/// the bearing along a straight segment can only be less extreme than at... it is not
/// convex, so the test allows half a degree (a quarter cell, 0.25 m, at 30 m from the anchor
/// turns the tether by 0.5°).
#[test]
fn across_a_slope_the_rover_cannot_stand_on_the_tour_heads_within_the_bound() {
    let alpha = 30.0 * DEG;
    let bound = (0.7 * 0.3 * 0.4 / ((alpha.tan() - 0.3) * 0.8)).asin();
    assert!((bound / DEG - 22.25).abs() < 0.01);
    let m = mission(0.3, Retreat::WhenStuck);
    assert_eq!(m.visits.len(), 2, "{:?}", m.unvisited);
    assert_eq!(m.legs[1].mode, ReplanMode::Retreat, "{:?}", m.legs[1].continue_failures);
    // The continuing leg was refused for its steering, named with the point and bearing.
    assert!(
        m.legs[1]
            .continue_failures
            .iter()
            .any(|f| matches!(f, Failure::NotSteerable { bearing_deg, bound_deg, .. }
                if *bearing_deg > 60.0 && (*bound_deg - 22.25).abs() < 0.05)),
        "{:?}",
        m.legs[1].continue_failures
    );
    for leg in &m.legs {
        for w in [&leg.plan.descent, &leg.plan.ascent] {
            let (b, at) = worst_bearing(alpha, w);
            assert!(b <= bound + 0.5 * DEG, "{} deg at {at:?}", b / DEG);
            // The planner's own fields agree: a bound, and a margin never negative.
            for p in w.iter().filter(|p| p.steer_bound_in_plane_deg.is_some()) {
                assert!((p.steer_bound_in_plane_deg.unwrap() - 22.25).abs() < 0.05);
                assert!(p.steer_margin_deg.unwrap() >= 0.0, "{p:?}");
            }
        }
    }
    let (b, at) = worst_bearing(alpha, &m.ascent);
    assert!(b <= bound + 0.5 * DEG, "{} deg at {at:?}", b / DEG);
}

/// Without retreats the second target cannot be reached: the only leg is the traverse, and
/// the mission says so — not steerable, the bearing (about 80°) beyond the 22.25° bound.
#[test]
fn a_traverse_the_rover_cannot_steer_is_reported() {
    let m = mission(0.3, Retreat::Never);
    assert_eq!(m.visits.len(), 1);
    let u = &m.unvisited[0];
    assert_eq!(u.target, 1);
    let UnvisitedReason::NotAfter { failures, .. } = &u.reason else {
        panic!("{:?}", u.reason);
    };
    let Some(Failure::NotSteerable {
        point,
        bearing_deg,
        bound_deg,
        slope_deg,
        ..
    }) = failures
        .iter()
        .find(|f| matches!(f, Failure::NotSteerable { .. }))
    else {
        panic!("{failures:?}");
    };
    assert!((slope_deg - 30.0).abs() < 0.01, "{slope_deg}");
    assert!((bound_deg - 22.25).abs() < 0.05, "{bound_deg}");
    // The traverse at depth 60: the tether within atan(10 cos 30° / 50) = 9.8° of the fall
    // line, the heading across: the bearing at least 90 − 9.8 − (a cell's turn) > 75°.
    assert!(*bearing_deg > 75.0, "{bearing_deg} at {point:?}");
    assert!((point[1] - 60.0).abs() < 2.0, "{point:?}");
    assert!(u.message.contains("not steerable"), "{}", u.message);
}

/// At μ 0.6 the rover stands on 30° alone (tan 30° = 0.577 < 0.6): no bound, and the second
/// leg continues straight across the slope, far off its tether.
#[test]
fn on_a_slope_the_rover_stands_on_there_is_no_bound() {
    let alpha = 30.0 * DEG;
    let m = mission(0.6, Retreat::WhenStuck);
    assert_eq!(m.visits.len(), 2, "{:?}", m.unvisited);
    assert_eq!(m.legs[1].mode, ReplanMode::Continue);
    let (b, _) = worst_bearing(alpha, &m.legs[1].plan.descent);
    assert!(b > 60.0 * DEG, "{}", b / DEG);
    for leg in &m.legs {
        for w in leg.plan.descent.iter().chain(&leg.plan.ascent) {
            assert_eq!(w.steer_bound_in_plane_deg, None, "{w:?}");
            assert_eq!(w.steer_margin_deg, None);
        }
    }
}

