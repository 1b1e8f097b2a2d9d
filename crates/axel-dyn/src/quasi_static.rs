//! The quasi-static model of thesis §4.5.5 (Eq. 4.39–4.40) and the local controllability test built on it.
//!
//! Entry points: [`quasi_static_accel`] (Eq. 4.39–4.40 on the full seven-coordinate model of
//! §4.2.4: `q̈ = M⁻¹(T − G − Cᵀ Λ)`, `Λ = [C M⁻¹ Cᵀ]⁻¹ C M⁻¹ (T − G)`), [`Posture`] and
//! [`QuasiStaticControllability`], the [`Controllability`] implementation that asks whether
//! feasible motor torques move the rover toward the SHP edge (an SOCP solved with clarabel).
//!
//! # The controllability SOCP
//! At rest (`q̇ = 0`, so `B(q, q̇) = 0`) the accelerations and the constraint forces are affine
//! in the motor torques `u = (τ₁, τ₂, τ_c)` (and, with a motorised spool, the tether tension).
//! The constraints `C` are the three no-slip one-forms (Eq. 4.32, written in the body frame so
//! that the multipliers are the wheel forces `F₁ₓ, F₂ₓ, F_y` of Eq. 4.33–4.35) and, for Axel 1's
//! body winch, the taut tether (the gradient of Eq. 4.29 with the drum reeling relative to the
//! arm, `l_t = l_t0 + r_b (θ_c − θ_c0)` as documented in `constraints.rs`; its multiplier is
//! the tension `T_t`). Over
//! `x = (τ₁, τ₂, τ_c, T_spool, y₁, y₂)` the program maximises the displacement rate toward the
//! SHP edge, `d · (ẍ, ÿ)`, subject to
//!
//! * torque limits `|τ_i| ≤ τ_max` (box), `0 ≤ T_t ≤ T_rating` (the tether only pulls);
//! * the Coulomb no-slip conditions of §4.2.4 as cones: `F_y = y₁ + y₂` split between the
//!   wheels and `‖(F₁ₓ, y₁)‖ ≤ μ n`, `‖(F₂ₓ, y₂)‖ ≤ μ n` with `n = m g cos θ_s / 2`.
//!
//! The rover is controllable at the cell iff the optimum is positive. This is §4.5.5's
//! notion — some no-slip motion has a positive component toward the SHP edge — and it is
//! weaker than Eq. 4.41's static hold when the heading differs from the tether: the rover may
//! then drive off along its heading. For a rover facing its tether the two agree (tested).
//! Cost: about 175 µs per query (release build, clarabel dominates) against about 0.05 µs
//! for [`crate::CoulombControllability`]. Frames: the thesis frame of the model (`x` up the
//! slope, `y` across, `z` into the slope); a [`CellQuery`]'s DEM-frame angles (from up-slope,
//! positive toward the DEM's `+x`, which is the thesis frame's `−y`) are converted by
//! `frames.rs`.
//!
//! May touch: [`Model`] (mass matrix and gravity vector of the dynamics half), the shared
//! constraint rows of `constraints.rs`, [`Rover`]
//! (read only), nalgebra, clarabel and the crate error type.

use clarabel::solver::SupportedConeT;
use nalgebra::{Cholesky, Const, DMatrix, DVector};

use crate::constraints::{no_slip_one_forms, tip_distance_gradient, winch_reel_gradient};
use crate::controllability::{CellQuery, Controllability, check_finite_angles, solve_socp6};
use crate::error::{DynError, Result};
use crate::frames::{direction_in_thesis, heading_in_thesis};
use crate::lagrangian::{
    IALPHA, IBETA, IPHI1, IPHI2, ITHETA_C, IX, IY, Mat7, Model, NQ, Trig, Vec7,
};
use crate::rover::{Rover, TetherSpool};

/// Quasi-static accelerations and no-slip forces, Eq. 4.39–4.40, at rest in configuration `q`.
///
/// `generalized_force` is `T` of Eq. 4.39 (motor torques, and any tether force) — gravity is
/// added here. Returns `(q̈, Λ)` where `Λ = (F₁ₓ, F₂ₓ, F_y)` is written with the sign of
/// Eq. 4.39 (`M q̈ = T − G − Cᵀ Λ`).
pub fn quasi_static_accel(
    model: &Model,
    q: &Vec7,
    generalized_force: &Vec7,
) -> Result<(Vec7, [f64; 3])> {
    let c = no_slip_one_forms(model, &Trig::of(q));
    let rhs = generalized_force - model.gravity_vector(q);
    let c = DMatrix::from_fn(3, NQ, |i, j| c[(i, j)]);
    let (qdd, lambda) = constrained(&model.mass_matrix(q), &c, &rhs)?;
    Ok((qdd, [lambda[0], lambda[1], lambda[2]]))
}

/// `q̈ = M⁻¹(rhs − Cᵀ Λ)`, `Λ = [C M⁻¹ Cᵀ]⁻¹ C M⁻¹ rhs` (Eq. 4.39–4.40) for the rows of `c`.
fn constrained(mass: &Mat7, c: &DMatrix<f64>, rhs: &Vec7) -> Result<(Vec7, DVector<f64>)> {
    let singular = || DynError::NoStaticEquilibrium {
        scenario: "quasi-static model (Eq. 4.39-4.40)",
        reason: "singular mass or constraint matrix",
    };
    let chol = Cholesky::<f64, Const<NQ>>::new(*mass).ok_or_else(singular)?;
    let minv_rhs = chol.solve(rhs);
    let ct = c.transpose();
    let mut minv_ct = DMatrix::<f64>::zeros(NQ, c.nrows());
    for k in 0..c.nrows() {
        let col = Vec7::from_iterator(ct.column(k).iter().copied());
        minv_ct.set_column(k, &chol.solve(&col));
    }
    let schur = c * &minv_ct;
    let lambda = schur
        .lu()
        .solve(&(c * DVector::from_column_slice(minv_rhs.as_slice())))
        .ok_or_else(singular)?;
    let corr = &minv_ct * &lambda;
    let qdd = minv_rhs - Vec7::from_iterator(corr.iter().copied());
    Ok((qdd, lambda))
}

/// A quasi-static response: `(q̈, (F₁ₓ, F₂ₓ, F_y), T_t)`.
type Response = (Vec7, [f64; 3], f64);

/// The rover's body pitch and caster angle during a controllability query (the other
/// coordinates come from the cell: heading, and position, which does not matter on a plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture {
    /// Body pitch β \[rad\] (Eq. 4.20).
    pub body_pitch_rad: f64,
    /// Caster angle `θ_c` relative to the body \[rad\] (Eq. 4.20); the arm's absolute pitch is
    /// `β + θ_c`, with `0` along the heading in the slope plane and positive away from it.
    pub caster_rad: f64,
}

impl Default for Posture {
    /// Body pitch 0 and the caster arm in the slope plane along the heading, i.e. trailing
    /// the tether (a raised arm makes the caster motor hold `T L_c sin(β + θ_c)`).
    fn default() -> Self {
        Self {
            body_pitch_rad: 0.0,
            caster_rad: 0.0,
        }
    }
}

/// Local controllability toward the SHP edge on the full quasi-static model (§4.5.5, Eq. 4.39–4.40; clarabel SOCP).
#[derive(Debug, Clone)]
pub struct QuasiStaticControllability {
    /// The model on a level plane (the slope is set per query).
    rover: Rover,
    posture: Posture,
    wheel_torque_max: f64,
    caster_torque_max: f64,
}

impl QuasiStaticControllability {
    /// The test for a rover held in `posture`, with the rover's motor limits and tether rating.
    pub fn new(rover: &Rover, posture: Posture) -> Result<Self> {
        rover.validate()?;
        check_finite_angles([
            ("body_pitch_rad", posture.body_pitch_rad),
            ("caster_rad", posture.caster_rad),
        ])?;
        Ok(Self {
            rover: rover.clone(),
            posture,
            wheel_torque_max: rover.wheel_torque_max,
            caster_torque_max: rover.caster_torque_max,
        })
    }

    /// The same test with other motor limits \[N·m\] (wheel, caster).
    #[must_use]
    pub fn with_torque_limits(mut self, wheel_nm: f64, caster_nm: f64) -> Self {
        self.wheel_torque_max = wheel_nm;
        self.caster_torque_max = caster_nm;
        self
    }

    /// The largest displacement rate toward the SHP edge, `max d · (ẍ, ÿ)` \[m/s²\], over
    /// feasible torques; `None` when no torques keep the wheels from slipping with the tether
    /// taut and within its rating.
    ///
    /// Long (about 140 lines) on purpose: Eq. 4.39–4.40 as one second-order cone program —
    /// the pose, the affine response of (q̈, F, T_t) to the four inputs, then the program's
    /// rows, cones and objective built from those columns; each block reads the closures of
    /// the one before (the response columns), which a split would pass around for one caller.
    pub fn progress(&self, cell: &CellQuery) -> Result<Option<f64>> {
        let slope = cell.checked_slope()?;
        let model = Model::new(&self.rover, slope);
        let mut q = Vec7::zeros();
        // DEM-frame angles (toward DEM +x = thesis −y) to the thesis frame, frames.rs.
        q[IALPHA] = heading_in_thesis(cell.heading_rad);
        q[IBETA] = self.posture.body_pitch_rad;
        q[ITHETA_C] = self.posture.caster_rad;
        let toward = direction_in_thesis(cell.tether_angle_rad); // tip → anchor, thesis frame

        // Gradient of the tether stretch ‖ρ_c − ρ_a‖ − l_t for a far anchor along `toward`.
        let trig = Trig::of(&q);
        let n = [-toward[0], -toward[1], 0.0]; // anchor → tip
        let de = tip_distance_gradient(&model, &trig, &n);

        let mass = model.mass_matrix_at(&trig);
        let grav = model.gravity_vector_at(&trig, model.slope.sin_cos());
        let ns = no_slip_one_forms(&model, &trig);
        // Affine maps u ↦ (q̈, F, T_t) with u = (τ₁, τ₂, τ_c, T_spool): evaluate at 0 and unit u.
        let (spool_max, winch) = match self.rover.spool {
            TetherSpool::BodyWinch => (0.0, true),
            TetherSpool::Motorized {
                drum_radius,
                torque_max,
                ..
            } => (
                (torque_max / drum_radius).min(self.rover.tether_rating),
                false,
            ),
        };
        let respond = |u: [f64; 4]| -> Result<Response> {
            let mut force = -grav;
            force[IPHI1] += u[0];
            force[IPHI2] += u[1];
            force[ITHETA_C] += u[2];
            force -= de * u[3];
            if winch {
                let row = de - winch_reel_gradient(&model);
                let c = DMatrix::from_fn(4, NQ, |i, j| if i < 3 { ns[(i, j)] } else { row[j] });
                let (qdd, lam) = constrained(&mass, &c, &force)?;
                // M q̈ = rhs − Cᵀ Λ: the tether force is −Λ₄ · ∇stretch, so T_t = Λ₄.
                Ok((qdd, [lam[0], lam[1], lam[2]], lam[3]))
            } else {
                let c = DMatrix::from_fn(3, NQ, |i, j| ns[(i, j)]);
                let (qdd, lam) = constrained(&mass, &c, &force)?;
                Ok((qdd, [lam[0], lam[1], lam[2]], u[3]))
            }
        };
        let base = respond([0.0; 4])?;
        let mut cols = [base; 4];
        for (k, col) in cols.iter_mut().enumerate() {
            let mut u = [0.0; 4];
            u[k] = 1.0;
            *col = respond(u)?;
        }
        let lin = |k: usize, pick: &dyn Fn(&Response) -> f64| pick(&cols[k]) - pick(&base);
        let progress = |r: &Response| toward[0] * r.0[IX] + toward[1] * r.0[IY];
        let f1 = |r: &Response| r.1[0];
        let f2 = |r: &Response| r.1[1];
        let fy = |r: &Response| r.1[2];
        let tt = |r: &Response| r.2;
        let row = |pick: &dyn Fn(&Response) -> f64| -> [f64; 4] {
            [lin(0, pick), lin(1, pick), lin(2, pick), lin(3, pick)]
        };
        let (p_row, f1_row, f2_row, fy_row, t_row) =
            (row(&progress), row(&f1), row(&f2), row(&fy), row(&tt));
        let (f1_0, f2_0, fy_0, t_0) = (f1(&base), f2(&base), fy(&base), tt(&base));

        let mu_n = 0.5 * self.rover.wheel_friction * model.total_mass() * model.g * slope.cos();
        let (tw, tc, rating) = (
            self.wheel_torque_max,
            self.caster_torque_max,
            self.rover.tether_rating,
        );
        // x = [τ₁, τ₂, τ_c, T_spool, y₁, y₂];  A x + s = b.
        let ext = |r: [f64; 4], y1: f64, y2: f64| [r[0], r[1], r[2], r[3], y1, y2];
        let neg = |r: [f64; 4]| [-r[0], -r[1], -r[2], -r[3]];
        let unit = |k: usize, v: f64| {
            let mut a = [0.0; 6];
            a[k] = v;
            a
        };
        let a: [[f64; 6]; 17] = [
            // Zero cone: y₁ + y₂ − F_y(u) = F_y(0).
            ext(neg(fy_row), 1.0, 1.0),
            // Non-negative: torque boxes, spool bounds, tether tension bounds.
            unit(0, 1.0),
            unit(0, -1.0),
            unit(1, 1.0),
            unit(1, -1.0),
            unit(2, 1.0),
            unit(2, -1.0),
            unit(3, 1.0),
            unit(3, -1.0),
            ext(neg(t_row), 0.0, 0.0),
            ext(t_row, 0.0, 0.0),
            // Cone 1: (μn, F₁ₓ, y₁).
            [0.0; 6],
            ext(neg(f1_row), 0.0, 0.0),
            unit(4, -1.0),
            // Cone 2: (μn, F₂ₓ, y₂).
            [0.0; 6],
            ext(neg(f2_row), 0.0, 0.0),
            unit(5, -1.0),
        ];
        let b = [
            fy_0,
            tw,
            tw,
            tw,
            tw,
            tc,
            tc,
            spool_max,
            0.0,
            t_0,
            rating - t_0,
            mu_n,
            f1_0,
            0.0,
            mu_n,
            f2_0,
            0.0,
        ];
        let cones = [
            SupportedConeT::ZeroConeT(1),
            SupportedConeT::NonnegativeConeT(10),
            SupportedConeT::SecondOrderConeT(3),
            SupportedConeT::SecondOrderConeT(3),
        ];
        let objective = [-p_row[0], -p_row[1], -p_row[2], -p_row[3], 0.0, 0.0];
        let sol = solve_socp6(
            "quasi-static controllability SOCP (Eq. 4.39-4.40)",
            &objective,
            &a,
            &b,
            &cones,
        )?;
        Ok(sol.map(|(_, obj)| progress(&base) - obj))
    }
}

impl Controllability for QuasiStaticControllability {
    /// Controllable iff some feasible torques give a positive displacement rate toward the
    /// SHP edge; solver failures count as not controllable (the safe answer for a planner).
    fn is_controllable(&self, cell: &CellQuery) -> bool {
        matches!(self.progress(cell), Ok(Some(rate)) if rate > 1e-9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllability::{CoulombControllability, coulomb_max_tether_angle};

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn eq_4_40_matches_a_direct_kkt_solve() {
        // Oracle: the 10×10 saddle-point system [M Cᵀ; C 0][q̈; Λ] = [T − G; 0] by LU.
        let rover = Rover::axel1();
        let model = Model::new(&rover, 35.0 * DEG);
        let q = Vec7::from_column_slice(&[0.3, -0.2, 0.7, 0.4, 1.0, -2.0, -0.6]);
        let mut t = Vec7::zeros();
        t[IPHI1] = 3.0;
        t[IPHI2] = -1.5;
        t[ITHETA_C] = 2.0;
        let (qdd, lam) = quasi_static_accel(&model, &q, &t).unwrap();
        let c = no_slip_one_forms(&model, &Trig::of(&q));
        let mut kkt = nalgebra::DMatrix::<f64>::zeros(10, 10);
        let m = model.mass_matrix(&q);
        for i in 0..7 {
            for j in 0..7 {
                kkt[(i, j)] = m[(i, j)];
            }
            for k in 0..3 {
                kkt[(i, 7 + k)] = c[(k, i)];
                kkt[(7 + k, i)] = c[(k, i)];
            }
        }
        let g = model.gravity_vector(&q);
        let mut rhs = nalgebra::DVector::<f64>::zeros(10);
        for i in 0..7 {
            rhs[i] = t[i] - g[i];
        }
        let sol = kkt.lu().solve(&rhs).unwrap();
        for i in 0..7 {
            assert!((sol[i] - qdd[i]).abs() < 1e-9, "q̈[{i}]");
        }
        for k in 0..3 {
            assert!((sol[7 + k] - lam[k]).abs() < 1e-8, "Λ[{k}]");
        }
        // And the accelerations respect the no-slip constraints.
        assert!((c * qdd).norm() < 1e-9);
    }

    #[test]
    fn quasi_static_test_agrees_with_coulomb_away_from_the_boundary() {
        let mut rover = Rover::axel1();
        rover.wheel_torque_max = 1e3;
        rover.caster_torque_max = 1e3;
        let qs = QuasiStaticControllability::new(&rover, Posture::default()).unwrap();
        let c = CoulombControllability::new(rover.wheel_friction).unwrap();
        let mut seen = [0usize; 2];
        for alpha_deg in [30.0, 50.0, 65.0, 80.0] {
            let alpha = alpha_deg * DEG;
            let tmax = coulomb_max_tether_angle(rover.wheel_friction, alpha);
            for theta_deg in [-75.0, -40.0, -10.0, 0.0, 15.0, 35.0, 60.0] {
                let theta = theta_deg * DEG;
                if (theta.abs() - tmax).abs() < 4.0 * DEG {
                    continue;
                }
                let cell = CellQuery::facing_tether(alpha, theta);
                let expect = c.is_controllable(&cell);
                seen[usize::from(expect)] += 1;
                assert_eq!(
                    qs.is_controllable(&cell),
                    expect,
                    "α={alpha_deg} θ={theta_deg} progress={:?}",
                    qs.progress(&cell)
                );
            }
        }
        assert!(seen[0] > 3 && seen[1] > 3, "{seen:?}");
    }

    #[test]
    fn mu_cot_alpha_at_least_one_controls_every_direction_and_vertical_walls_none_sideways() {
        let mut rover = Rover::axel1();
        rover.wheel_friction = 1.0;
        rover.wheel_torque_max = 1e3;
        rover.caster_torque_max = 1e3;
        let qs = QuasiStaticControllability::new(&rover, Posture::default()).unwrap();
        for theta_deg in [-80.0, -30.0, 0.0, 45.0, 80.0] {
            assert!(qs.is_controllable(&CellQuery::facing_tether(40.0 * DEG, theta_deg * DEG)));
        }
        // α = 90°: no normal force, so only a tether straight up can hold the rover.
        assert!(!qs.is_controllable(&CellQuery::facing_tether(90.0 * DEG, 10.0 * DEG)));
    }

    #[test]
    fn the_winch_reaction_loads_the_caster_motor_not_the_wheels() {
        // Axel 1's drum reels relative to the arm (constraints.rs), so the drum torque T r_b
        // (about 19 N·m at 60°, T ≈ m g sin 60° ≈ 193 N, r_b = 0.1 m) is held by the caster
        // motor between body and arm (§5.2's τ_c = T r_b), not by the wheels against the
        // ground (the old `l_t = l_t0 − β r_b` reading needed the wheels to hold it, and
        // 1 N·m wheel motors failed here). Now 1 N·m wheels still hold; what the caster
        // motor can give bounds the progress, and with both motors weak nothing holds.
        let rover = Rover::axel1();
        let strong = QuasiStaticControllability::new(&rover, Posture::default()).unwrap();
        let cell = CellQuery::facing_tether(60.0 * DEG, 0.0);
        assert!(strong.is_controllable(&cell));
        let weak_wheels = strong
            .clone()
            .with_torque_limits(1.0, rover.caster_torque_max);
        assert!(weak_wheels.is_controllable(&cell));
        let progress = |w: f64, c: f64| {
            strong
                .clone()
                .with_torque_limits(w, c)
                .progress(&cell)
                .unwrap()
                .unwrap()
        };
        assert!(progress(rover.wheel_torque_max, 10.0) < progress(rover.wheel_torque_max, 60.0));
        assert!(progress(1.0, 1.0) < 0.0);
        let cell30 = CellQuery::facing_tether(30.0 * DEG, 0.0);
        // A raised arm (30°) adds T L_c sin 30° ≈ 0.35 m × T to the caster motor: Axel 1's
        // 60 N·m drive can no longer hold it on 60°, but manages on 30°.
        let raised = Posture {
            body_pitch_rad: 0.0,
            caster_rad: 30.0 * DEG,
        };
        let raised = QuasiStaticControllability::new(&rover, raised).unwrap();
        assert!(!raised.is_controllable(&cell));
        assert!(raised.is_controllable(&cell30));
    }

    #[test]
    fn bad_queries_are_errors() {
        let qs = QuasiStaticControllability::new(&Rover::axel1(), Posture::default()).unwrap();
        assert!(
            qs.progress(&CellQuery::facing_tether(f64::NAN, 0.0))
                .is_err()
        );
        assert!(!qs.is_controllable(&CellQuery::facing_tether(2.0, 0.0)));
        let bad = Posture {
            body_pitch_rad: f64::INFINITY,
            caster_rad: 0.0,
        };
        assert!(QuasiStaticControllability::new(&Rover::axel1(), bad).is_err());
    }
}
