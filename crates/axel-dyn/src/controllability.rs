//! Local controllability toward the SHP edge (thesis §4.5.5) and its point-mass limit (Eq. 4.41).
//!
//! Entry points: the [`Controllability`] trait the planner calls once per grid cell with a
//! [`CellQuery`]; [`CoulombControllability`] (Eq. 4.41, closed form, a few ns per call),
//! [`TractionControllability`] (the planar reduction of the quasi-static model: the rover as
//! one body with two wheel friction cones and motor-torque limits, a 6-variable SOCP solved
//! with clarabel) and [`coulomb_max_tether_angle`] (`|θ_max| = asin(μ cot α)`). The full
//! seven-coordinate test (Eq. 4.39–4.40 with `M(q)`) is `QuasiStaticControllability` in
//! `quasi_static.rs`. Release-build cost per query: Coulomb ≈ 0.05 µs, traction ≈ 65 µs
//! (clarabel; a Coulomb "no" returns at once).
//!
//! # Frames
//! In the slope plane: `x` across the slope, `y` DOWN the slope (the DEM frame's axes), so
//! the in-plane gravity is `+y · m g sin α` and "the vertical" of Eq. 4.41 is the up-slope
//! direction `−y`. Angles in the plane (`tether_angle_rad`, `heading_rad`) are measured from
//! up-slope, positive toward `+x`: a direction `θ` is the unit vector `(sin θ, −cos θ)`.
//!
//! # The planar traction test
//! With `q̇ ≈ q̈ Δt` (§4.5.5) and the planar part of `M` diagonal (`m I`), the rover's small-time
//! displacement points along the net in-plane force. The rover can move toward the SHP edge
//! (taken along the tether, toward the anchor: reeling in) if there are wheel forces `F₁, F₂`
//! and a tether tension `T` such that
//!
//! * `F₁ + F₂ + T e_t + G = ε e_t` with `ε > 0` (net force along the tether, no sideways part);
//! * each wheel force lies in its friction cone, `‖F_i‖ ≤ μ n_i`, `n_i = m g cos α / 2`
//!   (Coulomb, §4.2.4; the caster's share of the normal load is neglected);
//! * each wheel's drive component is within its motor's torque, `|F_i · h| ≤ τ_max / r_w`
//!   (`h` the heading; the sideways component is the no-slip constraint force, limited by
//!   friction only);
//! * `0 ≤ T ≤ T_rating` (the tether only pulls, and within its rating).
//!
//! Maximising `ε` is a 6-variable SOCP (two 3-D second-order cones, 7 linear inequalities,
//! 2 equalities). Without torque limits the wheel forces fill a disc of radius `μ m g cos α`
//! and the test reduces to Eq. 4.41; the tests check that limit.
//!
//! May touch: [`Rover`] (read only), clarabel, the crate error type.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::error::{DynError, Result};
use crate::rover::Rover;

/// One grid cell's question to a controllability test (§4.5.5): can the rover move toward the SHP edge here?
///
/// `Copy` and 24 bytes so the planner can build millions cheaply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellQuery {
    /// Slope α of the terrain plane from the horizontal \[rad\], a MAGNITUDE in `[0, π/2]`
    /// (the plane's fall line fixes the in-plane frame, so no sign is needed).
    pub slope_rad: f64,
    /// θ of Eq. 4.41: angle in the slope plane from the up-slope direction to the tether
    /// (the line from the rover toward its nearest anchor / the SHP edge direction) \[rad\],
    /// signed, positive toward `+x`; `0` means the anchor is straight up the fall line.
    pub tether_angle_rad: f64,
    /// Rover heading in the slope plane from up-slope \[rad\] (direction its wheels drive).
    /// A tethered Axel faces its tether: [`CellQuery::facing_tether`] sets it to θ.
    pub heading_rad: f64,
}

impl CellQuery {
    /// A query for a rover that faces its tether (heading = tether angle), the usual Axel posture.
    pub fn facing_tether(slope_rad: f64, tether_angle_rad: f64) -> Self {
        Self {
            slope_rad,
            tether_angle_rad,
            heading_rad: tether_angle_rad,
        }
    }

    /// The slope magnitude α \[rad\] after checking that α lies in `[0, π/2]` and the tether
    /// angle and heading are finite (the input check of the SOCP tests).
    pub(crate) fn checked_slope(&self) -> Result<f64> {
        let alpha = self.slope_rad.abs();
        if !(alpha.is_finite() && alpha <= std::f64::consts::FRAC_PI_2) {
            return Err(DynError::InvalidParameter {
                name: "slope_rad",
                value: self.slope_rad,
                reason: "slope magnitude must lie in [0, pi/2]",
            });
        }
        check_finite_angles([
            ("tether_angle_rad", self.tether_angle_rad),
            ("heading_rad", self.heading_rad),
        ])?;
        Ok(alpha)
    }
}

/// Checks that every named angle \[rad\] is finite.
pub(crate) fn check_finite_angles<const N: usize>(angles: [(&'static str, f64); N]) -> Result<()> {
    match angles.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((name, value)) => Err(DynError::InvalidParameter {
            name,
            value,
            reason: "angle must be finite",
        }),
        None => Ok(()),
    }
}

/// Solves the 6-variable linear-objective cone programme `min qᵀx` s.t. `A x + s = b`,
/// `s ∈ cones` with clarabel: the optimum `(x, qᵀx)`, or `None` when it is infeasible.
/// `problem` names the programme in a [`DynError::Solver`].
pub(crate) fn solve_socp6(
    problem: &'static str,
    q: &[f64; 6],
    a: &[[f64; 6]],
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> Result<Option<(Vec<f64>, f64)>> {
    let p = CscMatrix::<f64>::zeros((6, 6));
    let a = CscMatrix::from(a);
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver =
        DefaultSolver::new(&p, q, &a, b, cones, settings).map_err(|e| DynError::Solver {
            problem,
            status: format!("{e:?}"),
        })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(Some((solver.solution.x.clone(), solver.solution.obj_val)))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(None),
        other => Err(DynError::Solver {
            problem,
            status: format!("{other:?}"),
        }),
    }
}

/// Local controllability in the direction of the SHP edge (§4.5.5), asked once per grid cell.
pub trait Controllability: Sync {
    /// Whether the rover at this cell can move toward the SHP edge.
    fn is_controllable(&self, cell: &CellQuery) -> bool;
}

/// Maximum tether angle from the vertical of the anchor, `|θ_max| = asin(μ cot α)` (Eq. 4.41).
///
/// Returns `π` (every tether direction is controllable) when `μ cot α ≥ 1`, including flat
/// ground; `slope_rad` is the magnitude α.
pub fn coulomb_max_tether_angle(mu: f64, slope_rad: f64) -> f64 {
    let alpha = slope_rad.abs();
    // μ cot α ≥ 1  ⇔  μ cos α ≥ sin α (written without dividing by sin α).
    if mu * alpha.cos() >= alpha.sin() {
        std::f64::consts::PI
    } else {
        (mu * alpha.cos() / alpha.sin()).asin()
    }
}

/// [`coulomb_max_tether_angle`] with its inputs checked: `mu` finite and ≥ 0, `slope_rad`
/// within ±π/2 (the unchecked form returns NaN or π for NaN inputs, and a negative angle past
/// the vertical, where cos α < 0).
///
/// # Errors
/// [`DynError::InvalidParameter`] naming `mu` or `slope_rad`.
pub fn coulomb_max_tether_angle_checked(mu: f64, slope_rad: f64) -> crate::Result<f64> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(crate::DynError::InvalidParameter {
            name: "mu",
            value: mu,
            reason: "friction coefficient must be finite and >= 0",
        });
    }
    if !(slope_rad.is_finite() && slope_rad.abs() <= std::f64::consts::FRAC_PI_2) {
        return Err(crate::DynError::InvalidParameter {
            name: "slope_rad",
            value: slope_rad,
            reason: "slope must lie within +-pi/2 (a wall past the vertical is an overhang)",
        });
    }
    Ok(coulomb_max_tether_angle(mu, slope_rad))
}

/// The point-mass Coulomb test of Eq. 4.41: controllable iff `|θ| ≤ asin(μ cot α)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombControllability {
    /// Coulomb friction coefficient μ between robot and terrain.
    pub mu: f64,
}

impl CoulombControllability {
    /// The Eq. 4.41 test with friction coefficient μ (finite, `≥ 0`).
    pub fn new(mu: f64) -> Result<Self> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(DynError::InvalidParameter {
                name: "mu",
                value: mu,
                reason: "friction coefficient must be finite and >= 0",
            });
        }
        Ok(Self { mu })
    }
}

impl Controllability for CoulombControllability {
    fn is_controllable(&self, cell: &CellQuery) -> bool {
        let theta = wrap_angle(cell.tether_angle_rad).abs();
        let alpha = cell.slope_rad.abs();
        // The point mass balances if some tension T ≥ 0 leaves a residual force that friction
        // can hold: min over T ≥ 0 of |G + T e_t| ≤ μ m g cos α.
        // * Tether up-slope (|θ| ≤ π/2): the best T cancels gravity along the tether and the
        //   residual is the part across it, m g sin α sin|θ| — Eq. 4.41, sin|θ| ≤ μ cot α.
        // * Tether sideways-down or down (|θ| > π/2): any tension adds to gravity's pull, so
        //   the best is T = 0 and friction alone must hold the whole m g sin α: tan α ≤ μ.
        //   Eq. 4.41 has no "always controllable" case here (sin|θ| falls again past π/2,
        //   which would wrongly admit an anchor straight below on any slope).
        let across = if theta <= std::f64::consts::FRAC_PI_2 {
            theta.sin()
        } else {
            1.0
        };
        alpha.sin() * across <= self.mu * alpha.cos() + 1e-12
    }
}

/// Planar quasi-static test of §4.5.5: two wheel friction cones, motor-torque limits, a unilateral tether (clarabel SOCP).
#[derive(Debug, Clone, PartialEq)]
pub struct TractionControllability {
    /// Rover weight `m g` \[N\].
    weight: f64,
    /// Wheel–terrain friction coefficient μ.
    mu: f64,
    /// Largest drive force of one wheel, `τ_max / r_w` \[N\] (infinite: no torque limit).
    drive_force_max: f64,
    /// Tether rating \[N\].
    tension_max: f64,
}

impl TractionControllability {
    /// The test for a rover: its weight, wheel friction μ, wheel torque limit and tether rating.
    pub fn new(rover: &Rover) -> Result<Self> {
        rover.validate()?;
        Ok(Self {
            weight: rover.weight(),
            mu: rover.wheel_friction,
            drive_force_max: rover.wheel_torque_max / rover.wheel_radius,
            tension_max: rover.tether_rating,
        })
    }

    /// The same test with the motor-torque limits removed (the Coulomb limit of the model).
    #[must_use]
    pub fn without_torque_limits(mut self) -> Self {
        self.drive_force_max = f64::INFINITY;
        self
    }

    /// The same test with another friction coefficient μ.
    #[must_use]
    pub fn with_friction(mut self, mu: f64) -> Self {
        self.mu = mu;
        self
    }

    /// The largest net force toward the SHP edge `ε` \[N\], or `None` when no feasible wheel
    /// forces hold the rover against sliding sideways off the tether line.
    pub fn ascent_margin(&self, cell: &CellQuery) -> Result<Option<f64>> {
        let alpha = cell.checked_slope()?;
        let (st, ct) = cell.tether_angle_rad.sin_cos();
        let e_t = [st, -ct];
        let (sh, ch) = cell.heading_rad.sin_cos();
        let h = [sh, -ch];
        let g = [0.0, self.weight * alpha.sin()];
        let cone_radius = 0.5 * self.mu * self.weight * alpha.cos();
        // A huge but finite bound keeps the interior-point problem well scaled.
        let drive = self
            .drive_force_max
            .min(4.0 * self.weight + self.tension_max);
        let eps_cap = self.weight + self.tension_max;

        // x = [F1x, F1y, F2x, F2y, T, ε];  A x + s = b,  s ∈ K.
        let a: [[f64; 6]; 15] = [
            // Zero cone: F1 + F2 + T e_t − ε e_t = −G.
            [1.0, 0.0, 1.0, 0.0, e_t[0], -e_t[0]],
            [0.0, 1.0, 0.0, 1.0, e_t[1], -e_t[1]],
            // Non-negative cone: drive limits, tether bounds, ε cap.
            [h[0], h[1], 0.0, 0.0, 0.0, 0.0],
            [-h[0], -h[1], 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, h[0], h[1], 0.0, 0.0],
            [0.0, 0.0, -h[0], -h[1], 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            // Second-order cones: (μ n, F1) and (μ n, F2).
            [0.0; 6],
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, -1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0; 6],
            [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, -1.0, 0.0, 0.0],
        ];
        let b = [
            -g[0],
            -g[1],
            drive,
            drive,
            drive,
            drive,
            0.0,
            self.tension_max,
            eps_cap,
            cone_radius,
            0.0,
            0.0,
            cone_radius,
            0.0,
            0.0,
        ];
        let cones = [
            SupportedConeT::ZeroConeT(2),
            SupportedConeT::NonnegativeConeT(7),
            SupportedConeT::SecondOrderConeT(3),
            SupportedConeT::SecondOrderConeT(3),
        ];
        let q = [0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
        let sol = solve_socp6("quasi-static controllability SOCP", &q, &a, &b, &cones)?;
        Ok(sol.and_then(|(x, _)| x.get(5).copied()))
    }
}

impl Controllability for TractionControllability {
    /// Controllable iff the Coulomb balance holds (for a tether leaving the rover downward,
    /// friction alone must hold it: see [`CoulombControllability`]) and the SOCP finds
    /// `ε > 0`; solver failures count as not controllable (the safe answer for a planner).
    fn is_controllable(&self, cell: &CellQuery) -> bool {
        // The quasi-static feasible set lies inside the Coulomb one (same cones, extra torque
        // limits), so a Coulomb "no" is final and skips the solver.
        let coulomb = CoulombControllability { mu: self.mu };
        if !coulomb.is_controllable(cell) {
            return false;
        }
        let tol = 1e-7 * self.weight;
        matches!(self.ascent_margin(cell), Ok(Some(eps)) if eps > tol)
    }
}

/// The angle wrapped into `(−π, π]`.
fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a.rem_euclid(tau);
    if w > std::f64::consts::PI { w - tau } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn the_checked_form_names_a_nan_or_negative_input_and_agrees_elsewhere() {
        for (mu, slope, name) in [
            (f64::NAN, 0.5, "mu"),
            (-0.1, 0.5, "mu"),
            (f64::INFINITY, 0.5, "mu"),
            (0.3, f64::NAN, "slope_rad"),
            (0.3, f64::NEG_INFINITY, "slope_rad"),
        ] {
            let err = coulomb_max_tether_angle_checked(mu, slope).unwrap_err();
            assert!(
                matches!(err, crate::DynError::InvalidParameter { name: n, .. } if n == name),
                "{err}"
            );
        }
        let got = coulomb_max_tether_angle_checked(0.3, 35.0 * DEG).unwrap();
        assert!((got - (0.3 / (35.0 * DEG).tan()).asin()).abs() < 1e-15);
    }

    #[test]
    fn eq_4_41_closed_form_and_edge_cases() {
        // μ cot α ≥ 1: every direction.
        assert_eq!(
            coulomb_max_tether_angle(1.0, 30.0 * DEG),
            std::f64::consts::PI
        );
        assert_eq!(coulomb_max_tether_angle(0.5, 0.0), std::f64::consts::PI);
        // μ = 0.5, α = 60°: asin(0.5 / √3).
        let t = coulomb_max_tether_angle(0.5, 60.0 * DEG);
        assert!((t - (0.5 / 3f64.sqrt()).asin()).abs() < 1e-12);
        // α → 90°: only the straight-up tether remains.
        assert!(coulomb_max_tether_angle(0.8, 90.0 * DEG) < 1e-12);
        let c = CoulombControllability::new(0.8).unwrap();
        assert!(c.is_controllable(&CellQuery::facing_tether(90.0 * DEG, 0.0)));
        assert!(!c.is_controllable(&CellQuery::facing_tether(90.0 * DEG, 1.0 * DEG)));
        assert!(CoulombControllability::new(-1.0).is_err());
    }

    #[test]
    fn coulomb_boundary_is_eq_4_41() {
        let c = CoulombControllability::new(0.4).unwrap();
        let alpha = 50.0 * DEG;
        let tmax = coulomb_max_tether_angle(0.4, alpha);
        for sign in [-1.0, 1.0] {
            assert!(c.is_controllable(&CellQuery::facing_tether(alpha, sign * (tmax - 1e-6))));
            assert!(!c.is_controllable(&CellQuery::facing_tether(alpha, sign * (tmax + 1e-6))));
        }
    }

    /// A tether leaving the rover sideways-down or down (|θ| > 90°) can only add to gravity's
    /// pull: the point mass holds only where friction alone holds it (tan α ≤ μ), whatever
    /// θ — the brute-force minimum over T ≥ 0 of |G + T e_t| decides, not Eq. 4.41's sine.
    #[test]
    fn coulomb_tether_below_the_rover_needs_friction_alone() {
        let mu = 0.3;
        let c = CoulombControllability::new(mu).unwrap();
        for alpha_deg in [5.0, 10.0, 16.0, 17.0, 20.0, 30.0, 45.0] {
            let alpha: f64 = alpha_deg * DEG;
            for theta_deg in [95.0, 120.0, 150.0, 179.0, 180.0, -100.0, -170.0] {
                let theta: f64 = theta_deg * DEG;
                // Brute force: the in-plane gravity (0, m g sin α) with m g = 1, the tether
                // direction (sin θ, −cos θ); scan T ≥ 0 for the smallest residual.
                let g = [0.0, alpha.sin()];
                let e = [theta.sin(), -theta.cos()];
                let best = (0..=2000)
                    .map(|k| {
                        let t = f64::from(k) * 1e-3;
                        (g[0] + t * e[0]).hypot(g[1] + t * e[1])
                    })
                    .fold(f64::INFINITY, f64::min);
                let holds = best <= mu * alpha.cos();
                assert_eq!(
                    c.is_controllable(&CellQuery::facing_tether(alpha, theta)),
                    holds,
                    "alpha {alpha_deg} deg, theta {theta_deg} deg"
                );
            }
        }
    }

    #[test]
    fn traction_reduces_to_coulomb_without_torque_limits() {
        let rover = Rover::axel1();
        let qs = TractionControllability::new(&rover)
            .unwrap()
            .without_torque_limits();
        let c = CoulombControllability::new(rover.wheel_friction).unwrap();
        for alpha_deg in [20.0, 45.0, 60.0, 75.0, 89.0] {
            let alpha = alpha_deg * DEG;
            let tmax = coulomb_max_tether_angle(rover.wheel_friction, alpha);
            for theta_deg in [-170.0, -60.0, -20.0, 0.0, 5.0, 30.0, 80.0, 120.0] {
                let theta = theta_deg * DEG;
                // Skip cells within 0.5° of the boundary (the solver's tolerance band).
                if (theta.abs() - tmax).abs() < 0.5 * DEG {
                    continue;
                }
                for heading in [theta, theta + 0.7] {
                    let cell = CellQuery {
                        slope_rad: alpha,
                        tether_angle_rad: theta,
                        heading_rad: heading,
                    };
                    let margin = qs.ascent_margin(&cell).unwrap();
                    if theta.abs() <= std::f64::consts::FRAC_PI_2 {
                        // Anchor up-slope: the SOCP's "net force toward the anchor" is Eq. 4.41.
                        assert_eq!(
                            margin.is_some_and(|e| e > 1e-6),
                            c.is_controllable(&cell),
                            "α={alpha_deg} θ={theta_deg} heading={heading}"
                        );
                    } else {
                        // Anchor below: gravity alone moves the rover toward it (the SOCP's
                        // margin exists), but holding still needs tan α ≤ μ; the test as a
                        // whole answers with the Coulomb pre-check, the safe side.
                        assert_eq!(
                            qs.is_controllable(&cell),
                            c.is_controllable(&cell) && margin.is_some_and(|e| e > 1e-6),
                            "α={alpha_deg} θ={theta_deg} heading={heading}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn traction_boundary_matches_eq_4_41() {
        let rover = Rover::axel1();
        let qs = TractionControllability::new(&rover).unwrap();
        let alpha = 60.0 * DEG;
        let tmax = coulomb_max_tether_angle(rover.wheel_friction, alpha);
        assert!(qs.is_controllable(&CellQuery::facing_tether(alpha, tmax - 0.2 * DEG)));
        assert!(!qs.is_controllable(&CellQuery::facing_tether(alpha, tmax + 0.2 * DEG)));
    }

    /// Brute force: can two wheels, each with force in {‖F‖ ≤ r, |F·h| ≤ d}, cancel the
    /// sideways (perpendicular-to-tether) gravity? Samples the sum set's boundary densely.
    fn brute_force_sideways_ok(w: f64, mu: f64, d: f64, alpha: f64, theta: f64, h: f64) -> bool {
        let r = 0.5 * mu * w * alpha.cos();
        let p = [theta.cos(), theta.sin()]; // ⊥ to e_t = (sin θ, −cos θ)
        let need = (w * alpha.sin() * p[1]).abs();
        let hv = [h.sin(), -h.cos()];
        let lv = [h.cos(), h.sin()];
        let mut best = 0.0_f64;
        let n = 20_000;
        for k in 0..n {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            // Point of the set {‖F‖ ≤ r, |F·h| ≤ d} furthest along (cos φ, sin φ) in (h, l) axes.
            let (c, s) = (phi.cos(), phi.sin());
            let along = (r * c).clamp(-d, d);
            let side = (r * r - along * along).max(0.0).sqrt() * s.signum();
            let f = [along * hv[0] + side * lv[0], along * hv[1] + side * lv[1]];
            best = best.max(2.0 * (f[0] * p[0] + f[1] * p[1]));
        }
        best >= need
    }

    #[test]
    fn torque_limits_shrink_the_controllable_set_as_brute_force_says() {
        let mut rover = Rover::axel1();
        rover.wheel_torque_max = 1.0; // weak motors: ~6 N of drive per wheel
        let qs = TractionControllability::new(&rover).unwrap();
        let w = rover.weight();
        let d = rover.wheel_torque_max / rover.wheel_radius;
        let alpha = 50.0 * DEG;
        let theta = 35.0 * DEG; // inside the Coulomb set (θ_max ≈ 42° for μ = 0.8)
        for heading_deg in [35.0, 60.0, 90.0, 125.0] {
            let cell = CellQuery {
                slope_rad: alpha,
                tether_angle_rad: theta,
                heading_rad: heading_deg * DEG,
            };
            let oracle = brute_force_sideways_ok(
                w,
                rover.wheel_friction,
                d,
                alpha,
                theta,
                heading_deg * DEG,
            );
            assert_eq!(qs.is_controllable(&cell), oracle, "heading {heading_deg}");
        }
        // Facing the tether, the sideways load is pure no-slip reaction: controllable.
        assert!(qs.is_controllable(&CellQuery::facing_tether(alpha, theta)));
        // Broadside to the tether, the drive limit caps the sideways force: not controllable.
        let broadside = CellQuery {
            slope_rad: alpha,
            tether_angle_rad: theta,
            heading_rad: theta + 90.0 * DEG,
        };
        assert!(!qs.is_controllable(&broadside));
    }

    #[test]
    fn bad_queries_are_errors() {
        let qs = TractionControllability::new(&Rover::axel1()).unwrap();
        let bad = CellQuery::facing_tether(f64::NAN, 0.0);
        assert!(qs.ascent_margin(&bad).is_err());
        assert!(!qs.is_controllable(&bad));
    }

    proptest! {
        #[test]
        fn coulomb_is_monotone_in_mu(alpha in 0.0..1.57f64, theta in -3.1..3.1f64, mu in 0.0..2.0f64) {
            let cell = CellQuery::facing_tether(alpha, theta);
            let lo = CoulombControllability { mu };
            let hi = CoulombControllability { mu: mu + 0.1 };
            prop_assert!(!lo.is_controllable(&cell) || hi.is_controllable(&cell));
        }
    }
}
