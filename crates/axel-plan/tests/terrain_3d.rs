//! The planner's 3-D physics against closed-form terrains (issue 21): a plane with a cross
//! slope, two planes meeting at a convex break, a concave break the tether spans, a cone (a
//! crater wall, the anchor on its rim: the tether the chord through the air), and anchors
//! anywhere in a cell on steep planes.
//!
//! Every expected angle is computed here from the geometry the DEM was built with, from
//! scratch: the 3-D chord on one plane, the unfolded planes at a break (the geodesic is
//! straight once they are laid flat), the straight chord through the air over a concave
//! break, and the Coulomb balance by a scan over the tension (not axel-dyn's closed form).
//! A verdict is asserted wherever the analytic margin exceeds one cell's angle at the goal
//! (`atan(cell diagonal / distance to the anchor)`: how much the angle can turn between a
//! point and the centre of its cell).

use axel_plan::{ControllabilityChoice, PlanParams, Planner};
use axel_terrain::Dem;
use proptest::prelude::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn params(mu: f64) -> PlanParams {
    PlanParams {
        controllability: ControllabilityChoice::Coulomb { mu },
        ..PlanParams::default()
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let m = dot(a, a).sqrt();
    [a[0] / m, a[1] / m, a[2] / m]
}

/// On a plane of gradient `g` = (∂z/∂x, ∂z/∂y): the angle (radians) between the in-plane part
/// of the direction `v` and the plane's up-slope line, unsigned, and the elevation of `v` off
/// the plane. Built from scratch: the normal `(−gx, −gy, 1)`, up-slope the steepest ascent
/// `(gx, gy, gx² + gy²)`.
fn angle_on_plane(g: [f64; 2], v: [f64; 3]) -> (f64, f64) {
    let n = unit([-g[0], -g[1], 1.0]);
    let up = unit([g[0], g[1], g[0] * g[0] + g[1] * g[1]]);
    let v = unit(v);
    let elevation = dot(v, n).asin();
    let inplane = unit(sub(
        v,
        [n[0] * dot(v, n), n[1] * dot(v, n), n[2] * dot(v, n)],
    ));
    (dot(inplane, up).clamp(-1.0, 1.0).acos(), elevation)
}

/// Whether a point mass holds on slope `alpha` with a tether at in-plane angle `theta` from
/// up-slope and elevation `eps` off the plane, friction `mu`: a scan of the tension T ≥ 0 (per
/// unit weight, step 1e-4, N ≥ 0) for |tangential gravity + tether| ≤ μ N. Returns the best
/// `μN − |R|` (positive: holds).
fn holds_by_scan(mu: f64, alpha: f64, theta: f64, eps: f64) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for k in 0..=20_000 {
        let t = f64::from(k) * 1e-4;
        let n = alpha.cos() - t * eps.sin();
        if n < 0.0 {
            break;
        }
        let up = t * eps.cos() * theta.cos() - alpha.sin();
        let across = t * eps.cos() * theta.sin();
        best = best.max(mu * n - up.hypot(across));
    }
    best
}

/// One cell's angle at distance `d` (1 m cells): how far the angle may turn inside a cell.
fn cell_angle(d: f64) -> f64 {
    (2f64.sqrt() / d).atan()
}

// --- One plane with a cross slope ----------------------------------------------------------
// z = −y tan 30° + x tan 15°: down the rows at 30°, rising to +x at 15°; the true slope is
// atan(√(tan²30° + tan²15°)) = 32.47°, the fall line 24.9° off the rows, and at μ = 0.3
// θ_max = asin(μ cot 32.47°) = 28.1°. The row-plane model saw 30° and the angle lifted by it.

fn cross_slope_plane() -> (Dem, [f64; 2]) {
    let g = [(15.0 * DEG).tan(), -(30.0 * DEG).tan()];
    let dem = Dem::from_fn(640, 920, 1.0, 1.0, |x, y| 600.0 + g[0] * x + g[1] * y).unwrap();
    (dem, g)
}

#[test]
fn a_cross_sloped_plane_is_judged_on_its_true_slope_and_fall_line() {
    let (dem, g) = cross_slope_plane();
    let mu = 0.3;
    let planner = Planner::new(&dem, params(mu)).unwrap();
    assert_eq!(
        planner.obstacles().len(),
        0,
        "a clean plane has no obstacles"
    );
    let alpha = g[0].hypot(g[1]).atan();
    let theta_max = (mu / alpha.tan()).asin();
    assert!((alpha / DEG - 32.47).abs() < 0.01 && (theta_max / DEG - 28.1).abs() < 0.05);
    let anchor = [340.0, 20.0];
    let z = |p: [f64; 2]| 600.0 + g[0] * p[0] + g[1] * p[1];
    let (mut checked, mut feasible, mut refused) = (0, 0, 0);
    // Goals 880 m and 500 m below the anchor, from its downhill (−x) side to its uphill (+x)
    // side: the unsafe goals are those 120–360 m to the uphill side.
    for down in [500.0, 880.0] {
        for side in [
            -320.0, -250.0, -120.0, 0.0, 60.0, 120.0, 180.0, 240.0, 290.0,
        ] {
            let goal = [anchor[0] + side * (down / 880.0), anchor[1] + down];
            let chord = [
                anchor[0] - goal[0],
                anchor[1] - goal[1],
                z(anchor) - z(goal),
            ];
            let (theta, eps) = angle_on_plane(g, chord);
            assert!(eps.abs() < 1e-12);
            let margin = theta_max - theta;
            let d = (chord[0]).hypot(chord[1]);
            if margin.abs() <= cell_angle(d) {
                continue;
            }
            let verdict = planner.plan(anchor, goal);
            assert_eq!(
                verdict.is_ok(),
                margin > 0.0,
                "goal {goal:?}: analytic angle {:.2} deg vs theta_max {:.2}: {:?}",
                theta / DEG,
                theta_max / DEG,
                verdict.as_ref().err().map(ToString::to_string)
            );
            if let Ok(plan) = &verdict {
                // The report says the same: the local slope and the goal's margin.
                let w = plan.descent.last().unwrap();
                assert!((w.local_slope_deg - alpha / DEG).abs() < 0.01, "{w:?}");
                assert!(
                    (w.margin_deg - margin / DEG).abs() < cell_angle(d) / DEG,
                    "{w:?}"
                );
                assert!(plan.least_margin_deg.unwrap() >= 0.0);
                feasible += 1;
            } else {
                refused += 1;
            }
            checked += 1;
        }
    }
    assert!(
        feasible >= 3 && refused >= 3,
        "{feasible} feasible, {refused} refused"
    );
    eprintln!("cross slope: {checked} goals, {feasible} feasible, {refused} refused");
}

// --- Two planes with a convex break ---------------------------------------------------------
// 22° above y = 300 m, 38° below (the 22°/38° wall): over the break the taut tether
// lies on the surface, straight when the planes are unfolded, so at a rover on the lower plane
// tan θ = |dx| / (Δy₁ / cos 22° + Δy₂ / cos 38°). μ = 0.3: θ_max = asin(0.3 cot 38°) = 22.6°.

const BREAK_Y: f64 = 300.0;

fn convex_break() -> Dem {
    let (t1, t2) = ((22.0 * DEG).tan(), (38.0 * DEG).tan());
    Dem::from_fn(560, 640, 1.0, 1.0, |_, y| {
        if y <= BREAK_Y {
            -y * t1
        } else {
            -BREAK_Y * t1 - (y - BREAK_Y) * t2
        }
    })
    .unwrap()
}

/// The unfolded distance down the convex-break terrain from y = 0.
fn unfolded_y(y: f64) -> f64 {
    if y <= BREAK_Y {
        y / (22.0 * DEG).cos()
    } else {
        BREAK_Y / (22.0 * DEG).cos() + (y - BREAK_Y) / (38.0 * DEG).cos()
    }
}

#[test]
fn over_a_convex_break_the_tether_is_the_unfolded_geodesic() {
    let dem = convex_break();
    let mu = 0.3;
    let planner = Planner::new(&dem, params(mu)).unwrap();
    assert_eq!(planner.obstacles().len(), 0);
    let theta_max = (mu / (38.0 * DEG).tan()).asin();
    let anchor = [280.0, 40.0];
    let (mut feasible, mut refused, mut flipped) = (0, 0, 0);
    // For each row of goals: the side offset where the geodesic reaches θ_max, and where the
    // row-lifted angle does (further out: the upper plane is gentler); goals inside the first
    // (feasible), between the two (refused by the geodesic, feasible by the old model) and
    // beyond the second (refused), on both sides.
    for down in [330.0, 450.0, 520.0] {
        let s = unfolded_y(down) - unfolded_y(anchor[1]);
        let side_geo = theta_max.tan() * s;
        let side_lift = theta_max.tan() * (down - anchor[1]) / (38.0 * DEG).cos();
        for side in [
            side_geo - 10.0,
            0.5 * (side_geo + side_lift),
            side_lift + 10.0,
        ] {
            for sign in [-1.0, 1.0] {
                let side = sign * side;
                let goal = [anchor[0] + side, down];
                let theta = side.abs().atan2(s);
                // The row-lifted angle of the thesis's model, for the record.
                let lifted = (side.abs() * (38.0 * DEG).cos()).atan2(goal[1] - anchor[1]);
                let margin = theta_max - theta;
                let d = side.hypot(goal[1] - anchor[1]);
                assert!(
                    margin.abs() > cell_angle(d),
                    "{goal:?}: margin {}",
                    margin / DEG
                );
                if (lifted <= theta_max) != (theta <= theta_max) {
                    flipped += 1;
                }
                let ok = planner.plan(anchor, goal).is_ok();
                assert_eq!(
                    ok,
                    margin > 0.0,
                    "goal {goal:?}: geodesic {:.2} deg (row-lifted {:.2}) vs theta_max {:.2}",
                    theta / DEG,
                    lifted / DEG,
                    theta_max / DEG
                );
                if ok {
                    feasible += 1;
                } else {
                    refused += 1;
                }
            }
        }
    }
    assert!(
        feasible == 6 && refused == 12 && flipped == 6,
        "{feasible} {refused} {flipped}"
    );
    eprintln!(
        "convex break: {feasible} feasible, {refused} refused, {flipped} flipped from the row-lifted model"
    );
}

// --- A concave break: the tether spans through the air --------------------------------------
// 40° above y = 200 m, 20° below. A rover on the lower plane tied to an anchor up on the
// steep one: the profile is concave between them, so the taut tether is the straight chord
// from the anchor (the upper hull of the profile is that chord), rising off the lower plane
// by ε; its pull lifts the rover (the normal force falls by T sin ε). μ = 0.2 (in the plane
// alone θ_max = asin(0.2 cot 20°) = 33.3°).

fn concave_break() -> (Dem, impl Fn(f64) -> f64) {
    let (t1, t2) = ((40.0 * DEG).tan(), (20.0 * DEG).tan());
    let z = move |y: f64| {
        if y <= 200.0 {
            -y * t1
        } else {
            -200.0 * t1 - (y - 200.0) * t2
        }
    };
    (
        Dem::from_fn(300, 500, 1.0, 1.0, move |_, y| z(y)).unwrap(),
        z,
    )
}

#[test]
fn over_a_concave_break_the_tether_spans_and_lifts_the_rover() {
    let (dem, z) = concave_break();
    let mu = 0.2;
    let planner = Planner::new(&dem, params(mu)).unwrap();
    assert_eq!(planner.obstacles().len(), 0);
    let anchor = [150.0, 100.0];
    let g_low = [0.0, -(20.0 * DEG).tan()];
    let (mut holds, mut slides, mut lifted) = (0, 0, 0);
    for (down, side) in [
        (205.0, 20.0),
        (205.0, 60.0),
        (205.0, 80.0),
        (205.0, 100.0),
        (215.0, 90.0),
        (230.0, 60.0),
        (230.0, 100.0),
        (260.0, 100.0),
        (260.0, 120.0),
        (300.0, 120.0),
        (350.0, 140.0),
        (450.0, 140.0),
        (480.0, 60.0),
    ] {
        let goal = [anchor[0] + side, down];
        let chord = [
            anchor[0] - goal[0],
            anchor[1] - goal[1],
            z(anchor[1]) - z(goal[1]),
        ];
        let (theta, eps) = angle_on_plane(g_low, chord);
        assert!(
            eps > 1.0 * DEG,
            "the chord rises off the lower plane: {}",
            eps / DEG
        );
        let slack = holds_by_scan(mu, 20.0 * DEG, theta, eps);
        // The verdict's margin in angle: how far θ may move before the balance flips, taken
        // as the slack over the residual's largest slope in θ (sin α per unit weight).
        let margin = slack / (20.0 * DEG).sin();
        let d = chord[0].hypot(chord[1]);
        let (set, k) = {
            let set = planner.sleeves(anchor, goal, 1).unwrap();
            (set, 0)
        };
        let grid = planner.reach_grid(&set, k).unwrap();
        let (c, r) = (goal[0] as usize, goal[1] as usize);
        let got_eps = grid.tether_elevation_rad(c, r).unwrap();
        let got_theta = grid.tether_angle_rad(c, r).unwrap().abs();
        // The rest point is the anchor itself: the chord, to f32 heights (1e-5 rad).
        assert!(
            (got_eps - eps).abs() < 1e-4,
            "{goal:?}: eps {got_eps} vs {eps}"
        );
        assert!(
            (got_theta - theta).abs() < 1e-4,
            "{goal:?}: theta {got_theta} vs {theta}"
        );
        let len = grid.tether_length_m(c, r).unwrap();
        let want_len = dot(chord, chord).sqrt();
        assert!((len - want_len).abs() < 1e-2, "{len} vs {want_len}");
        if margin.abs() <= cell_angle(d) {
            continue;
        }
        let controllable = grid.controllable(c, r).unwrap();
        assert_eq!(controllable, margin > 0.0, "{goal:?}: slack {slack}");
        // Eq. 4.41 alone (in the plane, ε ignored) would hold every one of these goals.
        if !controllable && theta <= (mu / (20.0 * DEG).tan()).asin() {
            lifted += 1;
        }
        if controllable {
            holds += 1;
        } else {
            slides += 1;
        }
    }
    assert!(
        holds >= 2 && slides >= 2 && lifted >= 1,
        "{holds} {slides} {lifted}"
    );
    eprintln!("concave break: {holds} hold, {slides} slide ({lifted} only for the tether's lift)");
}

// --- Anchors and goals anywhere in a cell -----------------------------------------------------

/// The case: a plain 30° plane, the anchor at whole-metre coordinates on a grid whose
/// cell centres are at half metres (a cell corner), μ = 0.3: a goal straight below is feasible
/// (the rover docks at the anchor from the cells round it), and so is the same case on a 22°
/// plane at μ = 0.16.
#[test]
fn an_anchor_on_a_cell_corner_of_a_steep_plane_is_reached() {
    for (alpha_deg, mu) in [(30.0, 0.3), (22.0, 0.16)] {
        let t = (alpha_deg * DEG).tan();
        let dem = Dem::from_fn(120, 260, 1.0, 1.0, |_, y| -y * t)
            .unwrap()
            .with_origin([0.5, 0.5]);
        let planner = Planner::new(&dem, params(mu)).unwrap();
        // The four cells round the corner lie at atan(cos α) from it (40.9° on 30°, 42.8° on
        // 22°), past θ_max (31.3°, 23.3°): only docking reaches the anchor.
        let theta_max = (mu / (alpha_deg * DEG).tan()).asin();
        assert!((alpha_deg * DEG).cos().atan() > theta_max);
        let plan = planner.plan([60.0, 30.0], [60.0, 200.0]);
        assert!(
            plan.is_ok(),
            "{alpha_deg} deg: {:?}",
            plan.err().map(|e| e.to_string())
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// On steep planes (down the rows, no cross slope), anchors and goals at random points —
    /// cell corners among them — get the analytic verdict wherever the analytic margin exceeds
    /// one cell's angle: θ = atan(|dx| cos α / dy), θ_max = asin(μ cot α).
    #[test]
    fn anchors_and_goals_anywhere_get_the_analytic_verdict(
        alpha_deg in 20.0..40.0f64,
        ax in 30.0..90.0f64, ay in 5.0..40.0f64,
        gx in 5.0..115.0f64, gy in 90.0..230.0f64,
        corner in 0..4u8,
    ) {
        let mu = 0.3;
        let t = (alpha_deg * DEG).tan();
        let dem = Dem::from_fn(120, 240, 1.0, 1.0, |_, y| -y * t).unwrap();
        let planner = Planner::new(&dem, params(mu)).unwrap();
        // Cell corners (x.5, y.5 here) for the anchor, the goal, both or neither.
        let snap = |v: f64, on: bool| if on { v.floor() + 0.5 } else { v };
        let anchor = [snap(ax, corner & 1 != 0), snap(ay, corner & 1 != 0)];
        let goal = [snap(gx, corner & 2 != 0), snap(gy, corner & 2 != 0)];
        let alpha = alpha_deg * DEG;
        let theta = ((goal[0] - anchor[0]).abs() * alpha.cos()).atan2(goal[1] - anchor[1]);
        let theta_max = (mu / alpha.tan()).asin();
        let d = (goal[0] - anchor[0]).hypot(goal[1] - anchor[1]);
        prop_assume!((theta_max - theta).abs() > cell_angle(d));
        let ok = planner.plan(anchor, goal).is_ok();
        prop_assert_eq!(ok, theta < theta_max, "anchor {:?} goal {:?}", anchor, goal);
    }
}

// --- A cone: a crater wall, the anchor on its rim ---------------------------------------------
// z = tan 30° · |(x, y) − C|: α = 30° everywhere, the fall line radial (up-slope points away
// from the axis), the anchor on the rim 400 m up the wall. The cone's height is a convex
// function of (x, y), so the straight chord between two of its points runs on or above the
// ground: the weightless taut tether from the rim to a rover inside the crater is that chord,
// through the air (its geodesic on the cone is longer and would lift off; only straight down
// the fall line do the two coincide). The chord leaves the rover at an in-plane angle θ from
// up the radial fall line and an elevation ε off the tangent plane; the rover holds where
// θ ≤ θ_lim(ε), the largest angle the Coulomb balance (by the scan over the tension) holds at
// that ε (μ = 0.3: θ_lim(0) = asin(μ cot 30°) = 31.3°).

const CONE_ALPHA_DEG: f64 = 30.0;
const CONE_C: [f64; 2] = [300.0, 420.0];
const CONE_R: f64 = 400.0;

fn cone_z(p: [f64; 2]) -> f64 {
    (CONE_ALPHA_DEG * DEG).tan() * (p[0] - CONE_C[0]).hypot(p[1] - CONE_C[1])
}

/// The chord from the rover at `p` to the anchor `a` in the cone's tangent plane at `p`: (θ, ε).
fn cone_chord(p: [f64; 2], a: [f64; 2]) -> (f64, f64) {
    let t = (CONE_ALPHA_DEG * DEG).tan();
    let r = (p[0] - CONE_C[0]).hypot(p[1] - CONE_C[1]);
    let g = [t * (p[0] - CONE_C[0]) / r, t * (p[1] - CONE_C[1]) / r];
    angle_on_plane(g, [a[0] - p[0], a[1] - p[1], cone_z(a) - cone_z(p)])
}

/// The largest in-plane angle at which the rover holds with the tether at elevation `eps`
/// (bisection on the scan's verdict, which falls with θ).
fn theta_lim(mu: f64, alpha: f64, eps: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
    if holds_by_scan(mu, alpha, hi, eps) > 0.0 {
        return hi;
    }
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if holds_by_scan(mu, alpha, m, eps) > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    lo
}

/// Goals on both sides of the reachable set's analytic edge on the crater wall. The edge: on a
/// circle of radius r round the axis the chord's margin θ_lim(ε) − θ falls with the azimuth
/// off the anchor's fall line (checked along each circle), and straight down the fall line the
/// chord lies on the ground at θ = 0; so the goal is reachable exactly when its own margin is
/// positive (down the fall line, then along its circle). Goals are placed where the analytic
/// margin is ±4° and ±8°, both sides of the fall line, 70–280 m down the wall.
///
/// The planner's tether surface does not carry a cone (a row profile and one cross slope): its
/// margin error against the chord, at each goal's cell centre where the chord is within 50° of
/// up-slope, is measured and bounded by 2.5° (measured 2.20°, 280 m down the wall: the row
/// profile of a cone is concave, so the planner has the tether span off the ground at ε ≈ 4°
/// where the chord rises 0.6° — conservative — and its θ is within 1° of the chord's, as
/// `geodesic_reference.rs` finds within 1.44° of the cone's geodesic); the verdict must be
/// right wherever the analytic margin exceeds that bound plus one cell's angle.
#[test]
fn on_a_crater_wall_goals_either_side_of_the_reachable_edge_get_the_analytic_verdict() {
    let (mu, alpha) = (0.3, CONE_ALPHA_DEG * DEG);
    let dem = Dem::from_fn(600, 440, 1.0, 1.0, |x, y| cone_z([x, y])).unwrap();
    let planner = Planner::new(&dem, params(mu)).unwrap();
    assert_eq!(
        planner.obstacles().len(),
        0,
        "a clean cone has no obstacles"
    );
    let anchor = [CONE_C[0], CONE_C[1] - CONE_R];
    let margin_at = |p: [f64; 2]| {
        let (theta, eps) = cone_chord(p, anchor);
        theta_lim(mu, alpha, eps) - theta
    };
    let on_circle = |r: f64, phi: f64| [CONE_C[0] + r * phi.sin(), CONE_C[1] - r * phi.cos()];
    assert!(((theta_lim(mu, alpha, 0.0) / DEG) - 31.3).abs() < 0.05);
    let bound = 2.5 * DEG;
    let (mut feasible, mut refused, mut worst): (usize, usize, f64) = (0, 0, 0.0);
    for r in [120.0, 220.0, 330.0] {
        // The margin along the circle, every 0.5°, falls with the azimuth.
        let arc: Vec<f64> = (0..=120)
            .map(|k| margin_at(on_circle(r, f64::from(k) * 0.5 * DEG)))
            .collect();
        assert!(arc.windows(2).all(|w| w[1] < w[0]), "r {r}");
        // The azimuth where the margin is `m` (bisection on the falling margin).
        let phi_of = |m: f64| {
            let (mut lo, mut hi) = (0.0, 60.0 * DEG);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if margin_at(on_circle(r, mid)) > m {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        for m in [8.0, 4.0, -4.0, -8.0] {
            let phi = phi_of(m * DEG);
            for sign in [-1.0, 1.0] {
                let goal = on_circle(r, sign * phi);
                let margin = margin_at(goal);
                let d = (goal[0] - anchor[0]).hypot(goal[1] - anchor[1]);
                assert!((margin / DEG - m).abs() < 1e-3 && margin.abs() > bound + cell_angle(d));
                // The planner's tether at the goal's cell against the chord there.
                let set = planner.sleeves(anchor, goal, 1).unwrap();
                let grid = planner.reach_grid(&set, 0).unwrap();
                let (c, row) = (goal[0].round() as usize, goal[1].round() as usize);
                let centre = [c as f64, row as f64];
                let (theta_c, _) = cone_chord(centre, anchor);
                let got = theta_lim(mu, alpha, grid.tether_elevation_rad(c, row).unwrap())
                    - grid.tether_angle_rad(c, row).unwrap().abs();
                if theta_c <= 50.0 * DEG {
                    let err = (got - margin_at(centre)).abs();
                    worst = worst.max(err);
                    assert!(
                        err < bound,
                        "{goal:?}: margin {} vs the chord's {} deg",
                        got / DEG,
                        margin_at(centre) / DEG
                    );
                }
                let verdict = planner.plan(anchor, goal);
                assert_eq!(
                    verdict.is_ok(),
                    margin > 0.0,
                    "goal {goal:?} (r {r}, phi {:.2} deg): analytic margin {:.2} deg: {:?}",
                    sign * phi / DEG,
                    margin / DEG,
                    verdict.as_ref().err().map(ToString::to_string)
                );
                if verdict.is_ok() {
                    feasible += 1;
                } else {
                    refused += 1;
                }
            }
        }
    }
    assert!(feasible == 12 && refused == 12, "{feasible} {refused}");
    eprintln!(
        "crater wall: {feasible} feasible, {refused} refused; the margin's worst error against the chord {:.2} deg",
        worst / DEG
    );
}
