//! The taut tether's direction at the rover against references from outside the planner:
//! an independent minimisation of the tether's length over its crossing points on random
//! polyhedral terrains of the class the method is exact for (planes meeting along rows,
//! convex, with one cross slope), and the exact geodesic of a cone (a crater wall, the anchor
//! on its rim) unrolled, outside that class, where the method's error is measured and bounded.

use axel_plan::{PlanParams, Planner};
use axel_terrain::Dem;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// A small deterministic generator (SplitMix64) for the random terrains.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A terrain of planes meeting along rows `breaks` (whole metres: row centres, where the
/// DEM's samples meet them exactly), each steeper than the one above (a convex profile, so
/// the taut tether lies on it), with the cross slope `k`: z = A(y) + k x.
struct Polyhedral {
    breaks: Vec<f64>,
    slopes: Vec<f64>,
    k: f64,
}

impl Polyhedral {
    fn profile(&self, y: f64) -> f64 {
        let (mut z, mut y0) = (0.0, 0.0);
        for (i, &s) in self.slopes.iter().enumerate() {
            let end = self.breaks.get(i).copied().unwrap_or(f64::INFINITY);
            let seg = y.min(end) - y0;
            if seg <= 0.0 {
                break;
            }
            z -= seg * s.tan();
            y0 = end;
        }
        z
    }
    fn point(&self, x: f64, y: f64) -> [f64; 3] {
        [x, y, self.profile(y) + self.k * x]
    }
    /// The slope ∂z/∂y at `y` (on the plane holding it; below its break row).
    fn gy(&self, y: f64) -> f64 {
        let i = self.breaks.iter().filter(|&&b| b <= y).count();
        -self.slopes[i].tan()
    }
}

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The shortest tether from `a` to `p` over `t`: its crossing x at every break between them,
/// found by coordinate descent (golden section per crossing; the length is a sum of norms of
/// affine maps of the crossings, convex, so the descent reaches the minimum), and its
/// direction at `p`.
fn reference_direction(t: &Polyhedral, a: [f64; 2], p: [f64; 2]) -> [f64; 3] {
    let ys: Vec<f64> = t
        .breaks
        .iter()
        .copied()
        .filter(|&b| b > a[1] && b < p[1])
        .collect();
    let mut xs: Vec<f64> = ys
        .iter()
        .map(|&y| a[0] + (p[0] - a[0]) * (y - a[1]) / (p[1] - a[1]))
        .collect();
    let pts = |xs: &[f64]| {
        let mut v = vec![t.point(a[0], a[1])];
        v.extend(xs.iter().zip(&ys).map(|(&x, &y)| t.point(x, y)));
        v.push(t.point(p[0], p[1]));
        v
    };
    for _ in 0..200 {
        for i in 0..xs.len() {
            let len_at = |x: f64, xs: &mut Vec<f64>| {
                xs[i] = x;
                let v = pts(xs);
                dist3(v[i], v[i + 1]) + dist3(v[i + 1], v[i + 2])
            };
            let (mut lo, mut hi) = (xs[i] - 500.0, xs[i] + 500.0);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let mut scratch = xs.clone();
            while hi - lo > 1e-10 {
                let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if len_at(m1, &mut scratch) < len_at(m2, &mut scratch) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            xs[i] = 0.5 * (lo + hi);
        }
    }
    let v = pts(&xs);
    let (q, pp) = (v[v.len() - 2], v[v.len() - 1]);
    let d = [q[0] - pp[0], q[1] - pp[1], q[2] - pp[2]];
    let m = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    [d[0] / m, d[1] / m, d[2] / m]
}

/// The angle (unsigned) of the direction `e` from up-slope on the plane of gradient `g`.
fn angle_from_up(g: [f64; 2], e: [f64; 3]) -> f64 {
    let m = (1.0 + g[0] * g[0] + g[1] * g[1]).sqrt();
    let n = [-g[0] / m, -g[1] / m, 1.0 / m];
    let s = g[0].hypot(g[1]);
    let up = [g[0] / (s * m), g[1] / (s * m), s / m];
    let en = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
    let ip = [e[0] - en * n[0], e[1] - en * n[1], e[2] - en * n[2]];
    let ipm = (ip[0] * ip[0] + ip[1] * ip[1] + ip[2] * ip[2]).sqrt();
    ((ip[0] * up[0] + ip[1] * up[1] + ip[2] * up[2]) / ipm)
        .clamp(-1.0, 1.0)
        .acos()
}

/// On random convex polyhedral terrains with a cross slope (2–5 breaks, slopes 5°–45°, cross
/// slope ±15°) the unfolded tether's angle at the rover equals the length-minimising
/// tether's. Tolerance: the DEM holds f32 heights (≤ 3e-5 m at a few hundred metres), so each
/// 1 m row's slope carries up to 3e-5 and the unfolded distance over a few hundred rows, in
/// the worst case of one sign, ~1e-4 relative: ≲ 1e-4 rad (0.006°) on the angle; 0.01°.
#[test]
fn the_unfolded_tether_is_the_shortest_on_random_polyhedral_terrains() {
    let mut rng = Rng(21);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for _ in 0..12 {
        let nb = 2 + (rng.next() * 4.0) as usize;
        let mut breaks: Vec<f64> = (0..nb).map(|_| rng.range(40.0, 360.0).round()).collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let mut slopes: Vec<f64> = (0..=breaks.len())
            .map(|_| rng.range(5.0, 45.0) * DEG)
            .collect();
        slopes.sort_by(f64::total_cmp);
        let t = Polyhedral {
            breaks,
            slopes,
            k: rng.range(-15.0, 15.0) * DEG,
        };
        let t = Polyhedral { k: t.k.tan(), ..t };
        let dem = Dem::from_fn(300, 400, 1.0, 1.0, |x, y| 300.0 + t.profile(y) + t.k * x).unwrap();
        let planner = Planner::new(&dem, PlanParams::default()).unwrap();
        let terrain = planner.terrain();
        let surface = terrain.tether_surface();
        for _ in 0..8 {
            let a = [rng.range(40.0, 260.0), rng.range(5.0, 60.0)];
            let (c, r) = (
                rng.range(10.0, 290.0) as usize,
                rng.range(120.0, 390.0) as usize,
            );
            let p = terrain.cell_centre(c, r);
            if t.breaks.contains(&p[1]) || t.breaks.iter().any(|b| (b - p[1]).abs() < 1.5) {
                continue; // on a break row, the rover's fitted plane straddles two planes
            }
            let frame = terrain.local_frame(c, r);
            let got = surface.direction_at(p, a, None, &frame);
            let want = angle_from_up([t.k, t.gy(p[1])], reference_direction(&t, a, p));
            worst = worst.max((got.theta_rad.abs() - want).abs());
            assert!(
                (got.theta_rad.abs() - want).abs() < 0.01 * DEG,
                "rover {p:?} anchor {a:?}: {} vs {} deg",
                got.theta_rad.abs() / DEG,
                want / DEG
            );
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
    eprintln!(
        "polyhedral: {checked} rovers, worst {:.2e} deg",
        worst / DEG
    );
}

/// A cone (a crater wall, slope 30°, the fall line radial) lies outside the class: the row
/// profile and one cross slope do not carry its curvature. Against its exact geodesic (the
/// cone unrolled: radius ρ = r / cos α, azimuth ψ = φ cos α, the tether straight), from an
/// anchor on the rim to rovers 30–250 m below it within 40° of azimuth, the method's error is
/// at most 2° where the tether is within 50° of up-slope (the angles a controllability test
/// asks about at μ ≤ 0.6 on 30°) and 5° beyond; measured 1.44° and 4.78°.
#[test]
fn on_a_cone_the_error_is_bounded() {
    let alpha = 30.0 * DEG;
    let (xc, yc, big_r) = (300.0, 420.0, 400.0);
    let dem = Dem::from_fn(600, 440, 1.0, 1.0, |x, y| {
        alpha.tan() * (x - xc).hypot(y - yc)
    })
    .unwrap();
    let planner = Planner::new(&dem, PlanParams::default()).unwrap();
    let t = planner.terrain();
    let s = t.tether_surface();
    let anchor = [xc, yc - big_r];
    let (mut worst_near, mut worst_far): (f64, f64) = (0.0, 0.0);
    for r in [150.0, 250.0, 330.0, 370.0] {
        for phi_deg in [-40.0, -20.0, -5.0, 5.0, 20.0, 40.0] {
            let phi: f64 = phi_deg * DEG;
            let (c, row) = t.cell_of([xc + r * phi.sin(), yc - r * phi.cos()]).unwrap();
            let p = t.cell_centre(c, row);
            let (r, phi) = ((p[0] - xc).hypot(p[1] - yc), (p[0] - xc).atan2(yc - p[1]));
            let got = s
                .direction_at(p, anchor, None, &t.local_frame(c, row))
                .theta_rad
                .abs();
            let (rho_a, rho_p, psi) = (big_r / alpha.cos(), r / alpha.cos(), phi * alpha.cos());
            let e = [psi.cos(), psi.sin()];
            let d = [rho_a - rho_p * psi.cos(), -rho_p * psi.sin()];
            let want = (e[0] * d[1] - e[1] * d[0])
                .atan2(e[0] * d[0] + e[1] * d[1])
                .abs();
            let err = (got - want).abs();
            if want <= 50.0 * DEG {
                worst_near = worst_near.max(err);
            } else {
                worst_far = worst_far.max(err);
            }
        }
    }
    eprintln!(
        "cone: worst {:.2} deg within 50 deg of up-slope, {:.2} deg beyond",
        worst_near / DEG,
        worst_far / DEG
    );
    assert!(worst_near < 2.0 * DEG && worst_far < 5.0 * DEG);
}
