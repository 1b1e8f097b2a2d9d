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
    worst_excess(alpha, w, 0.0)
}

/// How far the tether can turn between a point and its cell's centre at `r` metres from
/// its anchor: atan(half a 1 m cell's diagonal / r).
fn cell_turn(r: f64) -> f64 {
    (0.5f64.hypot(0.5) / r).atan()
}

/// The largest `bearing − bound − cell_turn(r)` along `w` with the bearing from the geometry
/// (as [`worst_bearing`]; with `bound` 0 and no turn allowance, the bearing itself), and where.
fn worst_excess(alpha: f64, w: &[Waypoint], bound: f64) -> (f64, [f64; 2]) {
    let mut worst = (0.0, [0.0, 0.0]);
    for s in w.windows(2) {
        let p = s[0].point;
        let d = [s[1].point[0] - p[0], s[1].point[1] - p[1]];
        let t = [s[0].anchor_point[0] - p[0], s[0].anchor_point[1] - p[1]];
        if d[0].hypot(d[1]) < 1e-9 || t[0].hypot(t[1]) < 2.0 {
            continue;
        }
        let b = (in_plane(alpha, d) - in_plane(alpha, t)).sin().abs().asin();
        let excess = if bound > 0.0 {
            b - bound - cell_turn(t[0].hypot(t[1]))
        } else {
            b
        };
        if excess > worst.0 {
            worst = (excess, p);
        }
    }
    worst
}

/// Two targets at the same depth 50 m below and `dx` either side of the anchor: the
/// shortest second leg traverses straight across the slope (the tether within
/// atan(dx cos α / 50) of the fall line, the heading across it).
const ANCHOR: [f64; 2] = [60.0, 10.0];

fn mission(mu: f64, dx: f64, retreat: Retreat) -> axel_plan::Mission {
    let planner = Planner::new(&plane(30.0), params(mu)).unwrap();
    let p = MissionParams {
        order: MissionOrder::Given,
        retreat,
        ..MissionParams::default()
    };
    let targets = [[ANCHOR[0] - dx, 60.0], [ANCHOR[0] + dx, 60.0]];
    planner.mission(ANCHOR, &targets, &p).unwrap()
}

/// On 30° at μ 0.3 (tan 30° = 0.577 > μ: the rover hangs on its tether) the bound is
/// asin(0.7 × 0.3 × 0.4 / (0.2774 × 0.8)) = 22.25°. The straight traverse between targets
/// 10 m either side of the anchor heads some 80° off the tether (90° less the tether's
/// atan(10 cos 30° / 50) = 9.8°), so the second leg takes a steerable detour: every
/// waypoint of the tour, checked from the geometry, heads within the bound. Tolerance: the
/// planner judges each cell by the tether at its centre (as it judges θ), the test at the
/// waypoint itself, up to half a cell's diagonal (0.71 m) away: the tether turns by at most
/// atan(0.71 / r) between them, `r` the distance to the anchor ([`cell_turn`]). Points within
/// 2 m of their anchor are left out (and the planner leaves a₀'s start out:
/// `paths::steering`).
#[test]
fn across_a_slope_the_rover_cannot_stand_on_the_tour_heads_within_the_bound() {
    let alpha = 30.0 * DEG;
    let bound = (0.7 * 0.3 * 0.4 / ((alpha.tan() - 0.3) * 0.8)).asin();
    assert!((bound / DEG - 22.25).abs() < 0.01);
    let m = mission(0.3, 10.0, Retreat::WhenStuck);
    assert_eq!(m.visits.len(), 2, "{:?}", m.unvisited);
    // The straight traverse from the geometry alone: 80° off its tether at its start.
    let traverse = (in_plane(alpha, [20.0, 0.0]) - in_plane(alpha, [10.0, -50.0]))
        .sin()
        .abs()
        .asin();
    assert!(traverse > bound + 50.0 * DEG, "{}", traverse / DEG);
    // The second leg does not take it: longer than the 20 m across.
    assert!(
        m.legs[1].plan.descent_length_m > 25.0,
        "{}",
        m.legs[1].plan.descent_length_m
    );
    for leg in &m.legs {
        for w in [&leg.plan.descent, &leg.plan.ascent] {
            let (e, at) = worst_excess(alpha, w, bound);
            assert!(e <= 0.0, "{} deg beyond at {at:?}", e / DEG);
            // The planner's own fields agree: a bound, and a margin never negative.
            for p in w.iter().filter(|p| p.steer_bound_in_plane_deg.is_some()) {
                assert!((p.steer_bound_in_plane_deg.unwrap() - 22.25).abs() < 0.05);
                assert!(p.steer_margin_deg.unwrap() >= 0.0, "{p:?}");
            }
        }
    }
    let (e, at) = worst_excess(alpha, &m.ascent, bound);
    assert!(e <= 0.0, "{} deg beyond at {at:?}", e / DEG);
}

/// On 30° at μ 0.1 the bound is asin(0.7 × 0.1 × 0.4 / (0.4774 × 0.8)) = 4.20°, and θ_max
/// asin(0.1 / tan 30°) = 10.0°: targets 8 m either side, at atan(8 cos 30° / 50) = 7.9° off
/// the fall line, are controllable. The planner's steerable search steps between cell
/// centres on 32 headings (offsets up to 3 cells); on this plane the two nearest the fall
/// line are 0° and atan(cos 30° / 3) = 16.1°, so a cell whose tether is at 7.9° has no step
/// within 4.2° of it (computed here): the second leg has no grid path at all, and the
/// mission says why — not steerable, the point, its bearing and bound. (A rover curving
/// continuously might spiral up towards the anchor and back within 4.2°; the planner's
/// headings cannot draw it, and it says so rather than plan what it cannot check.)
#[test]
fn a_traverse_with_no_steerable_path_is_reported() {
    let alpha = 30.0 * DEG;
    let bound = (0.7 * 0.1 * 0.4 / ((alpha.tan() - 0.1) * 0.8)).asin();
    assert!((bound / DEG - 4.20).abs() < 0.01, "{}", bound / DEG);
    let tether = in_plane(alpha, [8.0, -50.0]);
    let mut nearest = f64::INFINITY;
    for dc in -3i32..=3 {
        for dr in -3i32..=3 {
            if (dc, dr) == (0, 0) {
                continue;
            }
            let h = in_plane(alpha, [f64::from(dc), f64::from(dr)]);
            nearest = nearest.min((h - tether).sin().abs().asin());
        }
    }
    assert!(nearest > bound + 2.0 * DEG, "{}", nearest / DEG);
    let m = mission(0.1, 8.0, Retreat::WhenStuck);
    assert_eq!(m.visits.len(), 1, "{:?}", m.unvisited);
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
    assert!((bound_deg - 4.20).abs() < 0.05, "{bound_deg}");
    assert!(*bearing_deg > *bound_deg, "{bearing_deg} at {point:?}");
    assert!(u.message.contains("not steerable"), "{}", u.message);
}

/// At μ 0.6 the rover stands on 30° alone (tan 30° = 0.577 < 0.6): no bound, and the second
/// leg continues straight across the slope, far off its tether.
#[test]
fn on_a_slope_the_rover_stands_on_there_is_no_bound() {
    let alpha = 30.0 * DEG;
    let m = mission(0.6, 10.0, Retreat::WhenStuck);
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
