//! The planner against analytic truth: the §4.6 simple example built as a DEM (Fig. 4.13–4.15),
//! Eq. 4.41's reachable-set edges on one plane, infeasible cases with their analytic reasons,
//! and the μ sweep of Fig. 4.21 on a synthetic wall.
//!
//! Every expected angle here is computed in the test from the geometry the DEM was built
//! with (Eq. 4.41 `|θ_max| = asin(μ cot α)`; the taut tether's angle at the rover from the
//! exact geodesic of the row planes, unfolded: `tan θ = dx / Σ dy_i / cos α_i`, which on one
//! plane is the in-plane angle `tan θ = dx cos α / dy`), not read from the planner.

use axel_plan::{ControllabilityChoice, Failure, PlanError, PlanParams, Planner};
use axel_terrain::{Dem, PlaneParams, TerrainModel, WallParams, detect_obstacles, synthetic_wall};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Eq. 4.41, degrees.
fn theta_max_deg(mu: f64, alpha_deg: f64) -> f64 {
    let v = mu / (alpha_deg * DEG).tan();
    if v >= 1.0 { 180.0 } else { v.asin() / DEG }
}

/// The §4.6 terrain's distance along the surface from y = 0 down to `y` (the planes unfolded:
/// `ds = dy / cos α`), metres.
fn developed_y(y: f64) -> f64 {
    let (c1, c2) = ((A1_DEG * DEG).cos(), (A2_DEG * DEG).cos());
    if y <= 20.0 {
        y
    } else if y <= 120.0 {
        20.0 + (y - 20.0) / c1
    } else {
        20.0 + 100.0 / c1 + (y - 120.0) / c2
    }
}

/// The taut tether's angle at `p` from up-slope toward `a` up the §4.6 terrain, degrees: the
/// exact geodesic of its row planes (straight once they are unfolded).
fn geodesic_angle_deg(p: [f64; 2], a: [f64; 2]) -> f64 {
    let dx = (a[0] - p[0]).abs();
    dx.atan2(developed_y(p[1]) - developed_y(a[1])) / DEG
}

/// μ of the §4.6 plans: the thesis's 0.3. The continuous physics holds the thesis's route
/// there with 3.5° to spare (see `simple_example_at_the_thesis_mu_holds_on_the_geodesic`); a
/// grid that left out the cells the geodesic itself crosses refused it (until the reachable-set
/// grid added them, the tests ran at 0.31).
const MU_SIMPLE: f64 = 0.3;

// --- The §4.6 simple example -------------------------------------------------------------
// A horizontal plane (y ≤ 20 m), an inclined plane α₁ = 20° (20 < y ≤ 120 m) and a steeper
// one α₂ = 35° (y > 120 m); two 2 m high boxes: B1 (x 104–130, y 100–110) on α₁ and B2
// (x 158–168, y 180–190) on α₂ (2 m: Definition 4.4 measures a step's height from the
// sloped plane, so a 1 m box's downhill edge would not count on α₁ and B1 would stay open).
// Anchor a₀ = (30, 10) on the horizontal plane near its border, goal g = (180, 230) on α₂. With μ = 0.3: θ_max = 55.5° on α₁, 25.4° on α₂.
//
// The naïve shortest path a₀ → g passes left of both boxes and reaches the goal at 29.2° on
// α₂: not controllable. The tether wrapped round B1's and B2's upper-right corners
// (≈ (131.5, 98.5) and (168.5, 178.5): the boxes grow by their one-cell ring when detected)
// runs at 47° on α₁, 20.8° and 10.4° on α₂: the only feasible ascent uses a₁ and a₂.

const A1_DEG: f64 = 20.0;
const A2_DEG: f64 = 35.0;
const ANCHOR: [f64; 2] = [30.0, 10.0];
const GOAL: [f64; 2] = [180.0, 230.0];
const B1: [f64; 4] = [104.0, 130.0, 100.0, 110.0];
const B2: [f64; 4] = [158.0, 168.0, 180.0, 190.0];
const C1: [f64; 2] = [131.5, 98.5];
const C2: [f64; 2] = [168.5, 178.5];

fn alpha_deg_at(y: f64) -> f64 {
    if y <= 20.0 {
        0.0
    } else if y <= 120.0 {
        A1_DEG
    } else {
        A2_DEG
    }
}

fn simple_example_dem() -> Dem {
    let (t1, t2) = ((A1_DEG * DEG).tan(), (A2_DEG * DEG).tan());
    Dem::from_fn(240, 250, 1.0, 1.0, |x, y| {
        let base = if y <= 20.0 {
            0.0
        } else if y <= 120.0 {
            -(y - 20.0) * t1
        } else {
            -100.0 * t1 - (y - 120.0) * t2
        };
        let in_box = |b: [f64; 4]| x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3];
        base + if in_box(B1) || in_box(B2) { 2.0 } else { 0.0 }
    })
    .unwrap()
}

/// The DEM's height at `p`, bilinear between the four cell centres round it (cells 1 m, cell
/// (0, 0) at the origin).
fn bilinear(dem: &Dem, p: [f64; 2]) -> f64 {
    let (c, r) = (p[0].floor() as usize, p[1].floor() as usize);
    let (tx, ty) = (p[0] - c as f64, p[1] - r as f64);
    let z = |c: usize, r: usize| dem.get(c, r).unwrap();
    (1.0 - ty) * ((1.0 - tx) * z(c, r) + tx * z(c + 1, r))
        + ty * ((1.0 - tx) * z(c, r + 1) + tx * z(c + 1, r + 1))
}

fn params(mu: f64) -> PlanParams {
    PlanParams {
        controllability: ControllabilityChoice::Coulomb { mu },
        ..PlanParams::default()
    }
}

#[test]
fn simple_example_rejects_the_naive_path_and_passes_both_anchors() {
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let plan = planner.plan(ANCHOR, GOAL).unwrap();

    // The naïve shortest sleeve fails at the goal, by Eq. 4.41; the search drops it (and every
    // sleeve whose last tether vertex cannot hold the goal) before the loop sees it.
    let set = planner.sleeves(ANCHOR, GOAL, 1).unwrap();
    assert!(set.shps[0].anchors.is_empty(), "{:?}", set.shps[0]);
    let failure = planner.goal_failure(&set.shps[0], GOAL).unwrap();
    assert!(plan.search.expect("counts").goal_unreachable >= 1);
    let angle = geodesic_angle_deg(GOAL, ANCHOR);
    let limit = theta_max_deg(MU_SIMPLE, A2_DEG);
    match &failure.expect("the naive sleeve fails") {
        Failure::GoalNotControllable {
            anchor_index,
            tether_angle_deg,
            theta_max_deg,
            miss_deg,
        } => {
            assert_eq!(*anchor_index, 0);
            assert!(
                (tether_angle_deg.abs() - angle).abs() < 0.05,
                "{tether_angle_deg} vs {angle}"
            );
            assert!(
                (theta_max_deg - limit).abs() < 0.05,
                "{theta_max_deg} vs {limit}"
            );
            assert!((miss_deg - (angle - limit)).abs() < 0.1, "{miss_deg}");
        }
        other => panic!("naive sleeve failed for another reason: {other:?}"),
    }

    // The feasible ascent wraps B1 then B2 (Fig. 4.14–4.15).
    let label_at = |p: [f64; 2]| {
        planner
            .obstacles()
            .label(p[0] as usize, p[1] as usize)
            .unwrap()
    };
    // Ids from the boxes' upper edges (on α₂ even a 2 m box's lower edge is no obstacle by
    // Definition 4.4's angle test, so B2 is detected as a U open down-slope).
    let (id1, id2) = (label_at([117.0, 100.0]), label_at([163.0, 180.0]));
    assert!(id1 > 0 && id2 > 0 && id1 != id2);
    // The tether may touch two vertices of one obstacle's stair-stepped corner: the obstacles
    // it wraps, in order, are what Fig. 4.14 names a₁ and a₂.
    let mut ids: Vec<_> = plan
        .intermediate_anchors
        .iter()
        .map(|a| a.obstacle_id)
        .collect();
    ids.dedup();
    assert_eq!(
        ids,
        vec![Some(id1), Some(id2)],
        "{:?}",
        plan.intermediate_anchors
    );
    for a in &plan.intermediate_anchors {
        let corner = if a.obstacle_id == Some(id1) { C1 } else { C2 };
        let d = (a.point[0] - corner[0]).hypot(a.point[1] - corner[1]);
        assert!(
            d <= 2.0,
            "anchor {:?} is {d} m from the corner {corner:?}",
            a.point
        );
        assert!(a.reachable_cells > 0);
    }

    // Round trip: descent a₀ → g, ascent g → a₀, every waypoint controllable by Eq. 4.41
    // recomputed here from the waypoint, its anchor and the plane it lies on.
    let first = plan.descent.first().unwrap().point;
    let last = plan.descent.last().unwrap().point;
    assert_eq!((first, last), (ANCHOR, GOAL));
    assert_eq!(plan.ascent.first().unwrap().point, GOAL);
    assert_eq!(plan.ascent.last().unwrap().point, ANCHOR);
    let rover = PlanParams::default().rover;
    let mg = rover.total_mass() * rover.gravity;
    let mut checked = 0;
    for w in plan.descent.iter().chain(&plan.ascent) {
        let alpha = alpha_deg_at(w.point[1]);
        let at_anchor = (w.point[0] - ANCHOR[0]).hypot(w.point[1] - ANCHOR[1]) < 0.5;
        // Within a cell or two of a corner the angle turns fast across one cell, and the grid
        // answers per cell: a one-cell resolution the check allows.
        let near_corner =
            (w.point[0] - w.anchor_point[0]).hypot(w.point[1] - w.anchor_point[1]) < 2.0;
        if alpha == 0.0
            || at_anchor
            || near_corner
            || (w.point[1] - 20.0).abs() < 1.5
            || (w.point[1] - 120.0).abs() < 1.5
        {
            continue; // flat, at an anchor, or on a kink row whose fitted plane is in between
        }
        let th = geodesic_angle_deg(w.point, w.anchor_point);
        assert!(
            th <= theta_max_deg(MU_SIMPLE, alpha) + 1e-6,
            "waypoint {:?} at {th} deg to {:?} on {alpha} deg",
            w.point,
            w.anchor_point
        );
        // The static tension, closed form on one plane (Eq. 5.1 with the whole mass at the
        // axle, as the thesis takes it, and the caster arm trailing the tether): the heading
        // climbs α_h, sin α_h = sin α cos θ (θ the in-plane tether angle from up-slope), and
        // T = m g sin α_h / cos ψ, ψ the tether's elevation above the surface along the
        // heading: that of the chord to the anchor (heights of the DEM as built, read
        // bilinearly) less α_h, or 0 where the chord dips into the ground (the convex kinks
        // here: the tether then lies on the surface).
        let t = w.tension_n.unwrap();
        assert!(t > 0.0 && t < plan.tether_rating_n, "{t}");
        // Rows through a box are not one plane: their fitted slope (§4.3, the row's mean
        // ∂z/∂y) takes in the box's 2 m steps.
        let box_row = |b: [f64; 4]| w.point[1] >= b[2] - 1.5 && w.point[1] <= b[3] + 1.5;
        if box_row(B1) || box_row(B2) {
            continue;
        }
        let sin_h = (alpha * DEG).sin() * (th * DEG).cos();
        let chord = (bilinear(&dem, w.anchor_point) - bilinear(&dem, w.point))
            .atan2((w.point[0] - w.anchor_point[0]).hypot(w.point[1] - w.anchor_point[1]));
        let psi = (chord - sin_h.asin()).max(0.0);
        let want = mg * sin_h / psi.cos();
        // Heights are f32 (≈ 1e-5 m at 100 m): the angles they give are good to ~1e-5 rad.
        assert!(
            (t - want).abs() <= 1e-4 * mg,
            "waypoint {:?}: tension {t} N vs m g sin α_h / cos ψ = {want} N (ψ = {} deg)",
            w.point,
            psi / DEG
        );
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} waypoints checked");
    eprintln!("{checked} waypoint tensions against the closed form");
    // The paths are no shorter than the taut tether (the SHP is the shortest path in the sleeve).
    assert!(plan.descent_length_m >= plan.shp_length_m - 1.5);
    assert!(plan.ascent_length_m >= plan.shp_length_m - 1.5);
}

#[test]
fn simple_example_with_little_friction_is_infeasible_with_the_analytic_reason() {
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(0.05)).unwrap();
    let err = planner.plan(ANCHOR, GOAL).unwrap_err();
    let PlanError::Infeasible(why) = err else {
        panic!("expected infeasible, got {err}");
    };
    assert!(
        why.search_exhausted,
        "every homotopy class is tried: {why:?}"
    );
    // No tether vertex of the region holds the goal at μ = 0.05: the search drops every
    // sleeve, and the naive one's failure is the analytic one.
    let search = why.search.expect("the search's counts");
    assert!(why.verdicts.is_empty(), "{:?}", why.verdicts);
    assert!(search.goal_unreachable >= 1, "{search:?}");
    let set = planner.sleeves(ANCHOR, GOAL, 1).unwrap();
    let failure = planner.goal_failure(&set.shps[0], GOAL).unwrap();
    let Some(Failure::GoalNotControllable { miss_deg, .. }) = failure else {
        panic!("{failure:?}");
    };
    // The infeasibility says the same of its shortest sleeve.
    let shortest = why
        .shortest
        .as_ref()
        .expect("the shortest sleeve's failure");
    assert_eq!(shortest.failure, failure.clone().unwrap());
    let want = geodesic_angle_deg(GOAL, ANCHOR) - theta_max_deg(0.05, A2_DEG);
    assert!((miss_deg - want).abs() < 0.1, "{miss_deg} vs {want}");
    // And the message says so.
    let text = PlanError::Infeasible(why).to_string();
    assert!(text.contains("no feasible round trip"), "{text}");
    assert!(text.contains("goal cannot be held"), "{text}");
}

/// Where the taut tether from `a` to `b` lying on the §4.6 terrain (straight once its planes
/// are unfolded) crosses the row line `y` (a < y < b down the slope): closed form, the
/// unfolded line's x at the developed distance of `y`.
fn geodesic_x(a: [f64; 2], b: [f64; 2], y: f64) -> f64 {
    let t = (developed_y(y) - developed_y(a[1])) / (developed_y(b[1]) - developed_y(a[1]));
    a[0] + t * (b[0] - a[0])
}

/// The thesis's μ = 0.3 on the §4.6 terrain, decided by the continuous physics. The route
/// round B1 and B2 ties the rover to B1's corner a₂ from there down to B2's corner a₃, over
/// the 20°/35° break. The taut tether a₂ → a₃ is straight on the unfolded planes, so along it
/// the angle from the fall line is one number, atan(Δx / Δs): with the thesis's boxes (corners
/// (130, 100) and (168, 180)) 21.90°, with the detected boxes' corners (grown by their
/// one-cell ring: (132.5, 98.5) and (169.5, 177.5)) 21.68°, against θ_max = 55.5° on α₁ and
/// 25.37° on α₂. The rover driving down its own tether line holds with 3.5° to spare: the
/// route is feasible. The other legs hold by more (a₀ → B1's corner 46.4° against 55.5° on
/// α₁; a₃ → goal 11.1° against 25.4°).
///
/// The grid once refused it: a sleeve's triangles are straight in the map, and here its side
/// is the straight segment a₂a₃, while the geodesic bends off it toward −x by up to 1 m near
/// the break (at y = 121: x = 142.08 against 143.04). Inside the sleeve only the cells right
/// of the segment were left, and at y = 121 the first of them, (144, 121), is at 25.51° (past
/// θ_max): a strip without one usable cell cut the walk. The cells the geodesic crosses
/// belong to the rover's reachable set (it stands on its own tether line), and the plan holds.
#[test]
fn simple_example_at_the_thesis_mu_holds_on_the_geodesic() {
    // The continuous answer, closed form.
    let leg_angle = |a: [f64; 2], b: [f64; 2]| {
        (b[0] - a[0])
            .abs()
            .atan2(developed_y(b[1]) - developed_y(a[1]))
            / DEG
    };
    let (lim1, lim2) = (theta_max_deg(0.3, A1_DEG), theta_max_deg(0.3, A2_DEG));
    let thesis = leg_angle([130.0, 100.0], [168.0, 180.0]);
    let (a2, a3) = ([132.5, 98.5], [169.5, 177.5]);
    let detected = leg_angle(a2, a3);
    assert!((thesis - 21.90).abs() < 0.01 && (detected - 21.68).abs() < 0.01);
    assert!((lim2 - 25.37).abs() < 0.01 && (lim1 - 55.5).abs() < 0.1);
    assert!(lim2 - thesis > 3.4 && lim2 - detected > 3.6);
    assert!(leg_angle(ANCHOR, [130.0, 100.0]) < lim1 - 9.0);
    assert!(leg_angle([168.0, 180.0], GOAL) < lim2 - 14.0);

    // The planner agrees.
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(0.3)).unwrap();
    let plan = planner.plan(ANCHOR, GOAL);
    assert!(plan.is_ok(), "{:?}", plan.err().map(|e| e.to_string()));
    // And the grid of the route round B1's corner and B2 holds the geodesic's cells: on every
    // row of α₂ above the box rows the cell under the geodesic a₂ → a₃ is tied to a₂, usable,
    // at its closed-form angle; at y = 121 the sleeve's first cell right of the straight
    // segment is still past θ_max.
    let set = planner.sleeves(ANCHOR, GOAL, 3).unwrap();
    let k = set
        .shps
        .iter()
        .position(|s| s.path.contains(&a2) && s.path.contains(&a3))
        .expect("the sleeve round B1's corner and B2");
    let grid = planner.reach_grid(&set, k).unwrap();
    let straight_x_121 = a2[0] + (a3[0] - a2[0]) * (121.0 - a2[1]) / (a3[1] - a2[1]);
    assert!(
        (geodesic_x(a2, a3, 121.0) - 142.08).abs() < 0.01 && (straight_x_121 - 143.04).abs() < 0.01
    );
    assert!(!grid.usable(144, 121));
    for row in 122..=175usize {
        let y = row as f64;
        let col = geodesic_x(a2, a3, y).round() as usize;
        assert_eq!(grid.immediate_anchor(col, row), Some(a2), "({col}, {row})");
        assert!(grid.usable(col, row), "({col}, {row})");
        let got = grid.tether_angle_rad(col, row).unwrap().abs() / DEG;
        let want = geodesic_angle_deg([col as f64, y], a2);
        // f32 heights over 1 m cells: the angle is good to ~1e-5 rad, 6e-4°.
        assert!((got - want).abs() < 2e-3, "({col}, {row}): {got} vs {want}");
    }
    let got = grid.tether_angle_rad(142, 121).unwrap().abs() / DEG;
    let want = geodesic_angle_deg([142.0, 121.0], a2);
    assert!((got - want).abs() < 2e-3 && want < lim2, "{got} vs {want}");
    assert!(grid.usable(142, 121));
}

#[test]
fn goal_beyond_the_tether_is_infeasible() {
    let dem = simple_example_dem();
    let planner = Planner::new(
        &dem,
        PlanParams {
            tether_length_m: 150.0,
            ..params(MU_SIMPLE)
        },
    )
    .unwrap();
    let PlanError::Infeasible(why) = planner.plan(ANCHOR, GOAL).unwrap_err() else {
        panic!("expected infeasible");
    };
    // The straight tether to the goal is ≥ the horizontal distance (266 m): far beyond 150 m,
    // so the search never completes a sleeve.
    assert!(why.verdicts.is_empty(), "{:?}", why.verdicts);
    let search = why.search.expect("the search's counts");
    assert!(search.exhausted && search.too_long >= 1, "{search:?}");
    let text = PlanError::Infeasible(why).to_string();
    assert!(text.contains("longer than the tether"), "{text}");
    // A tether just longer than the horizontal distance passes the search, and the grid's 3-D
    // length (on the 20–35° planes) is what rejects it.
    let horizontal = (GOAL[0] - ANCHOR[0]).hypot(GOAL[1] - ANCHOR[1]);
    let planner = Planner::new(
        &dem,
        PlanParams {
            tether_length_m: horizontal + 5.0,
            ..params(MU_SIMPLE)
        },
    )
    .unwrap();
    let set = planner.sleeves(ANCHOR, GOAL, 1).unwrap();
    let failure = planner.goal_failure(&set.shps[0], GOAL).unwrap();
    let Some(Failure::TetherTooShort { needed_m, limit_m }) = failure else {
        panic!("{failure:?}");
    };
    assert!(
        needed_m > limit_m && limit_m == horizontal + 5.0,
        "{needed_m}"
    );
    assert!(matches!(
        planner.plan(ANCHOR, GOAL),
        Err(PlanError::Infeasible(_))
    ));
}

#[test]
fn bad_points_are_named() {
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let off = planner.plan([-50.0, 10.0], GOAL).unwrap_err();
    assert!(
        matches!(off, PlanError::PointOffDem { what: "anchor", .. }),
        "{off}"
    );
    let on_box = planner.plan(ANCHOR, [117.0, 105.0]).unwrap_err();
    assert!(
        matches!(on_box, PlanError::PointBlocked { what: "goal", .. }),
        "{on_box}"
    );
    assert!(on_box.to_string().contains("obstacle"), "{on_box}");
    let nan = planner.plan([f64::NAN, 10.0], GOAL).unwrap_err();
    assert!(matches!(nan, PlanError::PointOffDem { .. }), "{nan}");
}

// --- Eq. 4.41 edges on one inclined plane ------------------------------------------------

#[test]
fn reachable_edges_on_one_plane_are_at_the_analytic_angle() {
    // A 30° plane falling with y; anchor at the top centre; one 2 m box below-left.
    let alpha = 30.0;
    let t = (alpha * DEG).tan();
    let bx = [120.0, 140.0, 120.0, 126.0];
    let dem = Dem::from_fn(401, 260, 1.0, 1.0, |x, y| {
        let b = x >= bx[0] && x <= bx[1] && y >= bx[2] && y <= bx[3];
        -y * t + if b { 2.0 } else { 0.0 }
    })
    .unwrap();
    let mu = 0.3;
    let planner = Planner::new(&dem, params(mu)).unwrap();
    let (anchor, goal) = ([200.0, 5.0], [200.0, 250.0]);
    let set = planner.sleeves(anchor, goal, 4).unwrap();
    let limit = theta_max_deg(mu, alpha) * DEG;
    // Half-width of the controllable cone in the DEM frame at depth d: d tan θmax / cos α.
    let spread = limit.tan() / (alpha * DEG).cos();
    let mut checked_rows = 0;
    for k in 0..set.sleeves.len() {
        let grid = planner.reach_grid(&set, k).unwrap();
        for row in 20..250usize {
            let y = row as f64;
            if (112..=134).contains(&row) {
                continue; // rows crossing the box: their fitted plane includes its step
            }
            // The boundary between a controllable and an uncontrollable cell, both in the
            // sleeve and free, both tied to the same anchor: where Eq. 4.41's edge crosses.
            for col in 1..400usize {
                let (Some(a), Some(c), Some(b), Some(d)) = (
                    grid.immediate_anchor(col, row),
                    grid.controllable(col, row),
                    grid.immediate_anchor(col + 1, row),
                    grid.controllable(col + 1, row),
                ) else {
                    continue;
                };
                if a != b || c == d || y < a[1] + 5.0 {
                    continue;
                }
                let edge = col as f64 + 0.5;
                // The cone from the anchor: x = a_x ± (y − a_y) · spread.
                let want = if edge > a[0] {
                    a[0] + (y - a[1]) * spread
                } else {
                    a[0] - (y - a[1]) * spread
                };
                assert!(
                    (edge - want).abs() <= 1.0,
                    "row {row}: edge {edge} vs {want} (anchor {a:?})"
                );
                checked_rows += 1;
            }
        }
    }
    assert!(checked_rows > 300, "only {checked_rows} rows checked");
}

// --- Fig. 4.21: the reachable set grows with μ --------------------------------------------

#[test]
fn reachable_set_grows_monotonically_with_mu() {
    let dem = synthetic_wall(&WallParams {
        width_m: 300.0,
        length_m: 900.0,
        crest_y_m: 100.0,
        ..WallParams::default()
    })
    .unwrap();
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let map = detect_obstacles(&dem, &model, &PlanParams::default().detection).unwrap();
    let (anchor, goal) = ([150.0, 120.0], [140.0, 850.0]);
    let mut previous: Option<Vec<bool>> = None;
    let mut counts = Vec::new();
    for mu in [0.15, 0.2, 0.3, 0.4, 0.6] {
        let planner = Planner::from_parts(&dem, &model, map.clone(), params(mu)).unwrap();
        let set = planner.sleeves(anchor, goal, 1).unwrap();
        let grid = planner.reach_grid(&set, 0).unwrap();
        let cells: Vec<bool> = (0..dem.height())
            .flat_map(|r| (0..dem.width()).map(move |c| (c, r)))
            .map(|(c, r)| grid.usable(c, r))
            .collect();
        if let Some(prev) = &previous {
            let lost = prev.iter().zip(&cells).filter(|(a, b)| **a && !**b).count();
            assert_eq!(
                lost, 0,
                "mu {mu}: {lost} cells reachable at the smaller mu are not now"
            );
        }
        counts.push(cells.iter().filter(|&&b| b).count());
        previous = Some(cells);
    }
    // And it really grows over this range (the wall is 30°: θ_max goes 17° → 90°+).
    assert!(
        counts.windows(2).all(|w| w[1] >= w[0]) && counts[4] > counts[0],
        "{counts:?}"
    );
}

// --- The plan's certificate, determinism, no-data, the quasi-static choice ----------------

#[test]
fn the_sleeve_certificate_checks_out() {
    let dem = simple_example_dem();
    let plan = Planner::new(&dem, params(MU_SIMPLE))
        .unwrap()
        .plan(ANCHOR, GOAL)
        .unwrap();
    let tris = &plan.sleeve_triangles;
    let inside = |t: &[[f64; 2]; 3], p: [f64; 2]| {
        let o = |a: [f64; 2], b: [f64; 2]| {
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        let s = [o(t[0], t[1]), o(t[1], t[2]), o(t[2], t[0])];
        s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
    };
    assert!(inside(&tris[0], ANCHOR) && inside(tris.last().unwrap(), GOAL));
    for w in tris.windows(2) {
        let shared = w[0].iter().filter(|p| w[1].contains(p)).count();
        assert_eq!(shared, 2, "consecutive sleeve triangles share an edge");
    }
    // A simple dual path: no triangle twice.
    for (i, t) in tris.iter().enumerate() {
        assert!(!tris[i + 1..].contains(t));
    }
    // And every waypoint lies in the sleeve, or on the cells between one of the tether's
    // straight segments and its geodesic (the rover on its own tether line, which over the
    // 20°/35° break bends off the straight segment a₂a₃, a side of the sleeve): within the
    // geodesic's largest offset from that segment (at the break, closed form) plus half a
    // cell's diagonal of a triangle.
    let (a2, a3) = ([132.5, 98.5], [169.5, 177.5]);
    let offset = (99..177)
        .map(|r| {
            let y = f64::from(r);
            (a2[0] + (a3[0] - a2[0]) * (y - a2[1]) / (a3[1] - a2[1]) - geodesic_x(a2, a3, y)).abs()
        })
        .fold(0.0, f64::max);
    assert!(offset > 0.9 && offset < 1.0, "{offset}");
    let seg_dist = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    };
    let mut outside = 0;
    for w in plan.descent.iter().chain(&plan.ascent) {
        if tris.iter().any(|t| inside(t, w.point)) {
            continue;
        }
        outside += 1;
        let d = tris
            .iter()
            .flat_map(|t| (0..3).map(move |i| seg_dist(w.point, t[i], t[(i + 1) % 3])))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= offset + 0.5f64.hypot(0.5),
            "{:?} is {d} m off the sleeve",
            w.point
        );
    }
    eprintln!("{outside} waypoints on the geodesic's cells outside the sleeve's triangles");
}

#[test]
fn reach_grids_do_not_depend_on_the_thread_count() {
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let set = planner.sleeves(ANCHOR, GOAL, 3).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            (0..set.sleeves.len())
                .map(|k| {
                    let g = planner.reach_grid(&set, k).unwrap();
                    let [c0, r0, cols, rows] = g.window();
                    (r0..r0 + rows)
                        .flat_map(|r| (c0..c0 + cols).map(move |c| (c, r)))
                        .map(|(c, r)| {
                            (
                                g.immediate_anchor(c, r),
                                g.controllable(c, r),
                                g.usable(c, r),
                                g.tether_length_m(c, r).map(f64::to_bits),
                            )
                        })
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        })
    };
    assert!(run(1) == run(3));
}

#[test]
fn no_data_is_unreachable_ground() {
    let (w, h) = (240, 250);
    let base = simple_example_dem();
    // A no-data hole of 20 × 20 m on the α₂ plane, away from the boxes.
    let nodata: Vec<bool> = (0..w * h)
        .map(|i| (60..80).contains(&(i % w)) && (200..220).contains(&(i / w)))
        .collect();
    let dem = Dem::with_nodata(w, h, 1.0, 1.0, base.heights().to_vec(), Some(nodata)).unwrap();
    let planner = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let err = planner.plan(ANCHOR, [70.0, 210.0]).unwrap_err();
    assert!(
        matches!(&err, PlanError::PointBlocked { by, .. } if by.contains("no-data")),
        "{err}"
    );
    let set = planner.sleeves(ANCHOR, [40.0, 230.0], 2).unwrap();
    for k in 0..set.sleeves.len() {
        let grid = planner.reach_grid(&set, k).unwrap();
        for r in 200..220 {
            for c in 60..80 {
                assert!(!grid.usable(c, r), "no-data cell ({c}, {r}) usable");
            }
        }
    }
}

#[test]
fn quasi_static_angle_limits_match_per_angle_queries() {
    use axel_dyn::{CellQuery, Controllability, Posture, QuasiStaticControllability};
    // The table's interval assumption, checked against the test itself on a 25° and a 35°
    // plane at angles spread over the half-turn (away from the bisected limit by 0.2°).
    let alpha_deg = [25.0, 35.0];
    let t = |a: f64| (a * DEG).tan();
    let dem = Dem::from_fn(40, 60, 1.0, 1.0, |_, y| {
        if y < 30.0 {
            -y * t(alpha_deg[0])
        } else {
            -30.0 * t(alpha_deg[0]) - (y - 30.0) * t(alpha_deg[1])
        }
    })
    .unwrap();
    let p = PlanParams {
        controllability: ControllabilityChoice::QuasiStatic { mu: 0.5 },
        ..PlanParams::default()
    };
    let planner = Planner::new(&dem, p.clone()).unwrap();
    let mut rover = p.rover.clone();
    rover.wheel_friction = 0.5;
    let test = QuasiStaticControllability::new(&rover, Posture::default()).unwrap();
    let limits = planner.angle_limits();
    let mut both = [0usize; 2];
    for (row, alpha) in [(10usize, alpha_deg[0]), (50, alpha_deg[1])] {
        let slope = planner.terrain().slope_rad(row).abs();
        assert!((slope - alpha * DEG).abs() < 1e-3);
        for sign in [-1.0, 1.0] {
            let lim = limits.limit_toward(row, sign);
            // Inside the interval the test accepts every angle; just past its end it refuses.
            for k in 0..=40 {
                let theta = sign * f64::from(k) / 40.0 * (lim - 0.2 * DEG).max(0.0);
                let direct = test.is_controllable(&CellQuery::facing_tether(slope, theta));
                assert!(
                    direct && limits.allows(row, theta),
                    "row {row}, theta {theta}"
                );
                both[1] += 1;
            }
            if lim < std::f64::consts::PI {
                let theta = sign * (lim + 0.2 * DEG);
                assert!(!test.is_controllable(&CellQuery::facing_tether(slope, theta)));
                assert!(!limits.allows(row, theta));
                both[0] += 1;
            }
        }
    }
    assert!(
        both[0] > 0 && both[1] > 0,
        "the check saw both answers: {both:?}"
    );
}

// --- Tether friction at the wraps (capstan) and the rating ---------------------------------

#[test]
fn capstan_friction_multiplies_the_tension_by_the_wraps() {
    let dem = simple_example_dem();
    let frictionless = Planner::new(&dem, params(MU_SIMPLE))
        .unwrap()
        .plan(ANCHOR, GOAL)
        .unwrap();
    for w in frictionless.descent.iter().chain(&frictionless.ascent) {
        assert_eq!(
            w.anchor_tension_n, w.tension_n,
            "no friction, no capstan gain"
        );
    }
    let mu_t = 0.2;
    let rough = Planner::new(
        &dem,
        PlanParams {
            tether_friction: mu_t,
            ..params(MU_SIMPLE)
        },
    )
    .unwrap()
    .plan(ANCHOR, GOAL)
    .unwrap();
    // Same paths and rover-side tensions; at the goal the tether wraps both boxes: the turning
    // angle on the surface, recomputed here from a₀, the anchors and the goal, gives the factor.
    assert_eq!(rough.descent.len(), frictionless.descent.len());
    let goal = rough.descent.last().unwrap();
    assert_eq!(
        goal.tension_n,
        frictionless.descent.last().unwrap().tension_n
    );
    // On the surface: the planes unfolded (x, developed y), where the tether is straight.
    let mut pts = vec![ANCHOR];
    pts.extend(rough.intermediate_anchors.iter().map(|a| a.point));
    pts.push(GOAL);
    let pts: Vec<[f64; 2]> = pts.iter().map(|p| [p[0], developed_y(p[1])]).collect();
    let turning: f64 = pts
        .windows(3)
        .map(|w| {
            let a = (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]);
            let b = (w[2][1] - w[1][1]).atan2(w[2][0] - w[1][0]);
            let mut d = (b - a).abs();
            if d > std::f64::consts::PI {
                d = 2.0 * std::f64::consts::PI - d;
            }
            d
        })
        .sum();
    let want = goal.tension_n.unwrap() * (mu_t * turning).exp();
    // The planner unfolds the DEM's f32 heights (≈ 4e-6 m at 100 m), this test the planes
    // themselves: the turning agrees to ~1e-6 rad (well inside 1e-4°), the factor to μ_t·1e-6.
    assert!(
        (goal.anchor_tension_n.unwrap() - want).abs() < 1e-6 * want,
        "{goal:?} vs {want}"
    );
    assert!((goal.tether_turning_deg - turning.to_degrees()).abs() < 1e-4);
    assert!(rough.max_anchor_tension_n > rough.max_tension_n);
    let wraps: f64 = rough.intermediate_anchors.iter().map(|a| a.wrap_deg).sum();
    assert!((wraps - turning.to_degrees()).abs() < 1e-4);
    // The 2 m boxes rise above their planes, by no more than 2 m.
    for a in &rough.intermediate_anchors {
        let h = a.height_above_plane_m.unwrap();
        assert!(h > 0.0 && h <= 2.0 + 1e-6, "{h}");
    }
}

#[test]
fn a_tension_above_the_rating_rejects_the_sleeve() {
    let dem = simple_example_dem();
    let mut p = params(MU_SIMPLE);
    p.rover.tether_rating = 10.0; // below m g sin 20° for Axel 2 on the Moon
    let PlanError::Infeasible(why) = Planner::new(&dem, p)
        .unwrap()
        .plan(ANCHOR, GOAL)
        .unwrap_err()
    else {
        panic!("expected infeasible");
    };
    assert!(
        why.verdicts.iter().any(|v| matches!(
            v.failure,
            Failure::OverRating { max_tension_n, rating_n } if max_tension_n > rating_n && rating_n == 10.0
        )),
        "{why:?}"
    );
}

#[test]
fn a_plan_read_back_from_json_is_the_same_plan_and_a_changed_one_is_named() {
    // A plan through JSON and back, and a second run of the same planning (other wall-clock
    // timings), are the same plan; a plan from another goal, or with one waypoint's tension
    // changed by a newton, is not, and the field that differs is named.
    let dem = simple_example_dem();
    let planner = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let plan = planner.plan(ANCHOR, GOAL).unwrap();
    let read: axel_plan::Plan =
        serde_json::from_str(&serde_json::to_string(&plan).unwrap()).unwrap();
    assert_eq!(plan.first_difference(&read).unwrap(), None);
    let again = planner.plan(ANCHOR, GOAL).unwrap();
    assert_eq!(plan.first_difference(&again).unwrap(), None);
    let mut changed = read.clone();
    let t = changed.descent[3].tension_n.as_mut().unwrap();
    *t += 1.0;
    assert_eq!(
        plan.first_difference(&changed).unwrap().as_deref(),
        Some("descent")
    );
    let mut moved = read.clone();
    moved.goal[0] += 0.5;
    assert_eq!(
        plan.first_difference(&moved).unwrap().as_deref(),
        Some("goal")
    );
    let elsewhere = planner.plan(ANCHOR, [GOAL[0] - 5.0, GOAL[1]]).unwrap();
    assert!(plan.first_difference(&elsewhere).unwrap().is_some());
}

#[test]
fn a_planner_derived_with_other_options_plans_as_one_built_anew() {
    // `with_params` shares the terrain, obstacles and (same snag height) tether holes of the
    // planner it comes from and recomputes the controllable angles: every variation below must
    // plan (or fail) exactly as a planner built from the DEM with the same options.
    let dem = simple_example_dem();
    let base = Planner::new(&dem, params(MU_SIMPLE)).unwrap();
    let quasi_static = PlanParams {
        controllability: ControllabilityChoice::QuasiStatic { mu: 0.6 },
        ..params(MU_SIMPLE)
    };
    let variations = [
        ("mu 0.6", params(0.6), true),
        ("mu 0.05 (infeasible)", params(0.05), true),
        ("quasi-static", quasi_static, true),
        (
            "shorter tether",
            PlanParams {
                tether_length_m: 150.0,
                ..params(MU_SIMPLE)
            },
            true,
        ),
        (
            "higher snag height",
            PlanParams {
                snag_height_m: 1.5,
                ..params(MU_SIMPLE)
            },
            true,
        ),
        (
            "other detection",
            PlanParams {
                detection: axel_terrain::DetectionParams {
                    h_min_m: 2.5,
                    ..PlanParams::default().detection
                },
                ..params(MU_SIMPLE)
            },
            false,
        ),
    ];
    for (what, p, shares) in variations {
        let derived = base.with_params(p.clone()).unwrap();
        let fresh = Planner::new(&dem, p).unwrap();
        assert_eq!(
            std::ptr::eq(derived.obstacles(), base.obstacles()),
            shares,
            "{what}: obstacles shared"
        );
        match (derived.plan(ANCHOR, GOAL), fresh.plan(ANCHOR, GOAL)) {
            (Ok(a), Ok(b)) => assert_eq!(a.first_difference(&b).unwrap(), None, "{what}"),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
            (a, b) => panic!("{what}: derived {:?}, fresh {:?}", a.is_ok(), b.is_ok()),
        }
    }
    // The variations really vary: μ = 0.05 is infeasible where μ = 0.3 is not.
    assert!(base.plan(ANCHOR, GOAL).is_ok());
    assert!(
        base.with_params(params(0.05))
            .unwrap()
            .plan(ANCHOR, GOAL)
            .is_err()
    );
    // Bad options are refused as `Planner::new` refuses them.
    assert!(base.with_params(params(-1.0)).is_err());
}
