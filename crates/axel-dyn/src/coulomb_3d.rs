//! The static Coulomb test with a tether in three dimensions: the rover (a point mass on its
//! local plane) holds where some tension `T ≥ 0` brings the tangential part of gravity plus
//! tether within μ times the normal force, the tether's own normal component included. Eq. 4.41
//! (`|θ| ≤ asin(μ cot α)`, [`crate::CoulombControllability`]) is its in-plane special case.
//!
//! Entry points: [`TetherAtRover`], [`coulomb_3d_residual`], [`coulomb_3d_holds`],
//! [`coulomb_3d_max_tether_angle`]; the same test from sines and cosines for the callers that
//! have vectors, not angles ([`coulomb_3d_residual_sin_cos`], [`coulomb_3d_holds_sin_cos`],
//! [`coulomb_on_plane_holds`]).
//!
//! # The test
//! On a plane of slope α, per unit weight (`m g = 1`), in the plane's frame (up the fall line,
//! across it, the upward normal): gravity's tangential part is `sin α` down the fall line, its
//! normal part presses with `cos α`. The tether leaves the rover toward its anchor at the
//! in-plane angle θ from up-slope and the elevation ε off the tangent plane (positive: away
//! from the ground, as a tether spanning a concave break through the air). With tension T:
//!
//! * tangential residual `R(T) = sin α · d + T cos ε · (sin θ, cos θ)` (`d` the downhill unit),
//!   `|R|² = T² cos²ε − 2 T cos ε sin α cos θ + sin²α`;
//! * normal force `N(T) = cos α − T sin ε`, which must stay `≥ 0` (the rover on the ground);
//! * the rover holds iff `min_{T ∈ [0, T_lift]} f(T) ≤ 0`, `f(T) = |R(T)| − μ N(T)`,
//!   `T_lift = cos α / sin ε` for ε > 0 (else unbounded).
//!
//! `f` is convex in T (a norm of an affine map plus a linear term), so its minimum on the
//! interval is the clamped stationary point: with `a = T cos ε − sin α cos θ`,
//! `b = sin α sin θ`, `f'(T) = cos ε · a / √(a² + b²) + μ sin ε`, zero where
//! `a / √(a² + b²) = −k`, `k = μ tan ε`; for `|k| < 1`, `a* = −k |b| / √(1 − k²)`. For ε = 0
//! (k = 0): `T* = max(0, sin α cos θ)`, the residual `sin α sin|θ|` for `|θ| ≤ 90°` and
//! `sin α` beyond — Eq. 4.41 and the "tether below the rover" case of
//! [`crate::CoulombControllability`] exactly.
//!
//! May touch: nothing but std and the crate error type.

use crate::error::{DynError, Result};

/// The tether where it leaves the rover, on the rover's local plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherAtRover {
    /// Slope α of the rover's local plane from the horizontal \[rad\], a magnitude in `[0, π/2]`.
    pub slope_rad: f64,
    /// θ: the tether's direction projected on the tangent plane, from up the fall line,
    /// signed \[rad\] (as [`crate::CellQuery::tether_angle_rad`]).
    pub tether_angle_rad: f64,
    /// ε: the tether's elevation off the tangent plane \[rad\], positive away from the ground
    /// (0: the tether lies on the ground at the rover).
    pub elevation_rad: f64,
}

impl TetherAtRover {
    /// A tether lying in the tangent plane (ε = 0), Eq. 4.41's case.
    pub fn in_plane(slope_rad: f64, tether_angle_rad: f64) -> Self {
        Self {
            slope_rad,
            tether_angle_rad,
            elevation_rad: 0.0,
        }
    }

    /// The inputs checked: α in `[0, π/2]` (as a magnitude), θ finite, ε in `[−π/2, π/2]`.
    ///
    /// # Errors
    /// [`DynError::InvalidParameter`] naming the field.
    pub fn checked(self) -> Result<Self> {
        let bad = |name, value, reason| {
            Err(DynError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        let half = std::f64::consts::FRAC_PI_2;
        if !(self.slope_rad.is_finite() && self.slope_rad.abs() <= half) {
            return bad(
                "slope_rad",
                self.slope_rad,
                "slope magnitude must lie in [0, pi/2]",
            );
        }
        if !self.tether_angle_rad.is_finite() {
            return bad(
                "tether_angle_rad",
                self.tether_angle_rad,
                "angle must be finite",
            );
        }
        if !(self.elevation_rad.is_finite() && self.elevation_rad.abs() <= half) {
            return bad(
                "elevation_rad",
                self.elevation_rad,
                "elevation must lie in [-pi/2, pi/2]",
            );
        }
        Ok(self)
    }
}

/// `min_T f(T)` of the module doc per unit weight: `≤ 0` where the rover holds, the smaller
/// the firmer. Unchecked inputs (see [`TetherAtRover::checked`]).
pub fn coulomb_3d_residual(mu: f64, t: &TetherAtRover) -> f64 {
    let (sa, ca) = t.slope_rad.abs().sin_cos();
    let (st, ct) = t.tether_angle_rad.sin_cos();
    let (se, ce) = t.elevation_rad.sin_cos();
    coulomb_3d_residual_sin_cos(mu, [sa, ca], [st, ct], [se, ce])
}

/// [`coulomb_3d_residual`] from the sines and cosines of the slope α (`sin α ≥ 0`), of the
/// tether's angle θ and of its elevation ε: the reachable-set grid has them from vectors and
/// asks at every cell (no trigonometry). The same arithmetic, term for term.
pub fn coulomb_3d_residual_sin_cos(
    mu: f64,
    alpha_sin_cos: [f64; 2],
    theta_sin_cos: [f64; 2],
    elevation_sin_cos: [f64; 2],
) -> f64 {
    let ([sa, ca], [st, ct], [se, ce]) = (alpha_sin_cos, theta_sin_cos, elevation_sin_cos);
    let sa = sa.abs();
    let b = sa * st;
    // √(a² + b²) by a plain square root: unit-scale terms, far from overflow (hypot's care
    // costs several times as much, at every cell).
    let f = |tension: f64| {
        let a = tension * ce - sa * ct;
        (a * a + b * b).sqrt() - mu * (ca - tension * se)
    };
    // T_lift: the tension at which the tether lifts the rover off the ground.
    let t_lift = if se > 0.0 { ca / se } else { f64::INFINITY };
    if ce <= 0.0 {
        // A tether normal to the plane: no tangential pull, only a change of load.
        // Pulling off the ground: no help, T = 0. Pressing on: any friction grows without bound.
        return if se > 0.0 || mu == 0.0 {
            f(0.0)
        } else {
            f64::NEG_INFINITY
        };
    }
    let k = mu * se / ce;
    let t_star = if k >= 1.0 {
        0.0 // f only grows with T
    } else if k <= -1.0 {
        t_lift // f only falls with T (ε < 0: the tether presses the rover on)
    } else {
        let a_star = -k * b.abs() / (1.0 - k * k).sqrt();
        (a_star + sa * ct) / ce
    };
    let t_star = t_star.clamp(0.0, t_lift);
    if t_star.is_finite() {
        f(t_star)
    } else {
        f64::NEG_INFINITY
    }
}

/// Whether the rover holds with friction coefficient `mu` and the tether `t` (the residual
/// `≤ 1e-12`, the same tolerance as [`crate::CoulombControllability`]).
pub fn coulomb_3d_holds(mu: f64, t: &TetherAtRover) -> bool {
    coulomb_3d_residual(mu, t) <= 1e-12
}

/// [`coulomb_3d_holds`] from sines and cosines ([`coulomb_3d_residual_sin_cos`]).
pub fn coulomb_3d_holds_sin_cos(
    mu: f64,
    alpha_sin_cos: [f64; 2],
    theta_sin_cos: [f64; 2],
    elevation_sin_cos: [f64; 2],
) -> bool {
    coulomb_3d_residual_sin_cos(mu, alpha_sin_cos, theta_sin_cos, elevation_sin_cos) <= 1e-12
}

/// [`coulomb_3d_holds`] for a tether lying on the plane (ε = 0), from the sine and cosine of
/// the slope α and of the tether's angle θ: no trigonometry (the reachable-set grid asks it
/// at every cell). At ε = 0 the least residual over T ≥ 0 is `sin α·|sin θ| − μ cos α` (at
/// T = sin α cos θ) where cos θ > 0, else `sin α − μ cos α` (at T = 0): Eq. 4.41, with the
/// same 1e-12 tolerance.
pub fn coulomb_on_plane_holds(mu: f64, alpha_sin_cos: [f64; 2], theta_sin_cos: [f64; 2]) -> bool {
    let ([sa, ca], [st, ct]) = (alpha_sin_cos, theta_sin_cos);
    let sa = sa.abs();
    let pull = if ct > 0.0 { sa * st.abs() } else { sa };
    pull - mu * ca <= 1e-12
}

/// The largest |θ| at which the rover holds on a plane of slope `slope_rad` with a tether at
/// elevation `elevation_rad`, radians in `[0, π]`; negative (−1) where not even θ = 0 holds.
/// For ε = 0 it is Eq. 4.41's `asin(μ cot α)` (π where `μ cot α ≥ 1`): closed form. Else by
/// bisection to 1e-12 rad, the residual rising with |θ| on `[0, π]` (the tether's pull swings
/// away from up-slope).
pub fn coulomb_3d_max_tether_angle(mu: f64, slope_rad: f64, elevation_rad: f64) -> f64 {
    if elevation_rad == 0.0 {
        return crate::coulomb_max_tether_angle(mu, slope_rad);
    }
    let holds = |theta: f64| {
        coulomb_3d_holds(
            mu,
            &TetherAtRover {
                slope_rad,
                tether_angle_rad: theta,
                elevation_rad,
            },
        )
    };
    if !holds(0.0) {
        return -1.0;
    }
    if holds(std::f64::consts::PI) {
        return std::f64::consts::PI;
    }
    let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trigonometry-free in-plane test is the general one at ε = 0, on a grid of slopes
    /// and angles dense enough to straddle every edge (θ_max and the tan α = μ slope).
    #[test]
    fn the_in_plane_test_is_the_general_one_lying_on_the_ground() {
        let mut disagree = Vec::new();
        for mu in [0.0, 0.16, 0.3, 0.8] {
            for ia in 0..=180 {
                let alpha = f64::from(ia) * 0.5f64.to_radians();
                for it in -360..=360 {
                    let theta = f64::from(it) * 0.5f64.to_radians();
                    let t = TetherAtRover {
                        slope_rad: alpha,
                        tether_angle_rad: theta,
                        elevation_rad: 0.0,
                    };
                    let (sa, ca) = alpha.sin_cos();
                    let (st, ct) = theta.sin_cos();
                    let general = coulomb_3d_residual(mu, &t);
                    // Within rounding of the edge either answer is right.
                    if general.abs() > 1e-9
                        && coulomb_3d_holds(mu, &t)
                            != coulomb_on_plane_holds(mu, [sa, ca], [st, ct])
                    {
                        disagree.push((mu, alpha.to_degrees(), theta.to_degrees()));
                    }
                }
            }
        }
        assert!(
            disagree.is_empty(),
            "{} disagreements, e.g. {:?}",
            disagree.len(),
            &disagree[..disagree.len().min(5)]
        );
    }
    use crate::{CellQuery, Controllability, CoulombControllability, coulomb_max_tether_angle};

    const DEG: f64 = std::f64::consts::PI / 180.0;

    /// Brute force from the definition: scan T ≥ 0 (with N ≥ 0) for the smallest
    /// |R(T)| − μ N(T), the 3-D vectors built from scratch (no shared algebra).
    fn brute(mu: f64, alpha: f64, theta: f64, eps: f64) -> f64 {
        // Plane frame: e1 up the fall line, e2 across, n the normal.
        let g_t = [-alpha.sin(), 0.0]; // gravity's tangential part, down the fall line
        let g_n = -alpha.cos(); // gravity's normal part (into the ground)
        let e = [eps.cos() * theta.cos(), eps.cos() * theta.sin(), eps.sin()];
        let mut best = f64::INFINITY;
        for k in 0..=80_000 {
            let tension = f64::from(k) * 5.0e-5;
            let n = -(g_n + tension * e[2]); // the ground's reaction
            if n < 0.0 {
                break;
            }
            let r = (g_t[0] + tension * e[0]).hypot(g_t[1] + tension * e[1]);
            best = best.min(r - mu * n);
        }
        best
    }

    /// For a tether in the tangent plane the general test is Eq. 4.41 exactly: the same verdict
    /// as [`CoulombControllability`] on a dense grid of slopes, angles and μ, the angles taken
    /// on both sides of θ_max at ±1e-9 rad as well.
    #[test]
    fn in_plane_it_is_eq_4_41_exactly() {
        let mut checked = 0;
        for mu in [0.0, 0.16, 0.3, 0.8, 1.5] {
            let c = CoulombControllability::new(mu).unwrap();
            for ai in 0..=90 {
                let alpha = f64::from(ai) * DEG;
                let tmax = coulomb_max_tether_angle(mu, alpha);
                let mut thetas: Vec<f64> = (-180..=180).map(|t| f64::from(t) * DEG).collect();
                if tmax < std::f64::consts::PI {
                    thetas.extend([tmax - 1e-9, tmax + 1e-9, -tmax - 1e-9, -tmax + 1e-9]);
                }
                for theta in thetas {
                    let general = coulomb_3d_holds(mu, &TetherAtRover::in_plane(alpha, theta));
                    let eq441 = c.is_controllable(&CellQuery::facing_tether(alpha, theta));
                    assert_eq!(general, eq441, "mu {mu} alpha {ai} theta {theta}");
                    checked += 1;
                }
                assert_eq!(coulomb_3d_max_tether_angle(mu, alpha, 0.0), tmax);
            }
        }
        assert!(checked > 150_000);
    }

    /// Out of the plane: the closed-form minimum equals the brute-force scan of the
    /// definition to the scan's step (ΔT = 5e-5 of the weight moves |R| by at most ΔT, and μN
    /// by μ ΔT ≤ 0.8 ΔT: 1e-4 covers both).
    #[test]
    fn out_of_plane_matches_the_definition() {
        for mu in [0.16, 0.3, 0.8] {
            for alpha_deg in [10.0, 22.0, 30.0, 38.0, 60.0] {
                for theta_deg in [-150.0, -20.0, 0.0, 15.0, 40.0, 90.0] {
                    for eps_deg in [-20.0, 2.0, 8.0, 25.0] {
                        let (a, t, e) = (alpha_deg * DEG, theta_deg * DEG, eps_deg * DEG);
                        let got = coulomb_3d_residual(
                            mu,
                            &TetherAtRover {
                                slope_rad: a,
                                tether_angle_rad: t,
                                elevation_rad: e,
                            },
                        );
                        let want = brute(mu, a, t, e);
                        if want.is_finite() && want > -3.5 {
                            assert!(
                                (got - want).abs() < 1e-4 || (got <= want && want < 0.0),
                                "mu {mu} a {alpha_deg} t {theta_deg} e {eps_deg}: {got} vs {want}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// A closed form out of the plane: a tether straight up the fall line (θ = 0) at
    /// elevation ε holds gravity's `sin α` with `T cos ε = sin α` and no residual, leaving the
    /// load `cos α − sin α tan ε`: it holds iff that is ≥ 0 for μ = 0, i.e. α + ε ≤ 90°.
    /// And a lifting tether shrinks θ_max below Eq. 4.41's.
    #[test]
    fn a_lifting_tether_costs_normal_load() {
        for (alpha_deg, eps_deg, holds) in [
            (60.0, 29.0, true),
            (60.0, 31.0, false),
            (30.0, 59.0, true),
            (30.0, 61.0, false),
        ] {
            let t = TetherAtRover {
                slope_rad: alpha_deg * DEG,
                tether_angle_rad: 0.0,
                elevation_rad: eps_deg * DEG,
            };
            assert_eq!(coulomb_3d_holds(0.0, &t), holds, "{alpha_deg} {eps_deg}");
        }
        let flat = coulomb_max_tether_angle(0.3, 30.0 * DEG);
        let lifted = coulomb_3d_max_tether_angle(0.3, 30.0 * DEG, 10.0 * DEG);
        assert!(lifted < flat - 0.5 * DEG && lifted > 0.0, "{lifted} {flat}");
        // θ_max with ε is where the residual crosses zero.
        let at = |th: f64| {
            coulomb_3d_residual(
                0.3,
                &TetherAtRover {
                    slope_rad: 30.0 * DEG,
                    tether_angle_rad: th,
                    elevation_rad: 10.0 * DEG,
                },
            )
        };
        assert!(at(lifted - 1e-6) <= 1e-12 && at(lifted + 1e-6) > 0.0);
    }

    #[test]
    fn bad_inputs_are_named() {
        let t = TetherAtRover {
            slope_rad: 0.3,
            tether_angle_rad: 0.0,
            elevation_rad: f64::NAN,
        };
        assert!(matches!(
            t.checked(),
            Err(DynError::InvalidParameter {
                name: "elevation_rad",
                ..
            })
        ));
        let t = TetherAtRover::in_plane(2.0, 0.0);
        assert!(matches!(
            t.checked(),
            Err(DynError::InvalidParameter {
                name: "slope_rad",
                ..
            })
        ));
    }
}
