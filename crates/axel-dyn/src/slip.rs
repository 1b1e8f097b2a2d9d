//! Coulomb no-slip conditions and the power dissipation principle (thesis §4.2.3–4.2.4):
//! given the constraint-space dynamics of Axel's two wheel contacts, decide which slip state
//! is active and return the wheel forces (Eq. 4.17–4.19, 4.33–4.38).
//!
//! Entry points: [`SlipState`], [`WheelForces`], [`coulomb_holds`] and
//! [`coulomb_holds_per_wheel`] (the three conditions of §4.2.4, equal or per-wheel loads),
//! [`ContactProblem::solve`] (the multiple-model step: enumerate the slip states,
//! keep the consistent ones, pick the least dissipation) and
//! [`ContactProblem::solve_cone_qp`] (the friction-cone programme solved with Clarabel, used
//! for the both-wheels-slip onset and as the oracle the enumeration is tested against).
//!
//! The constraint rows are the body-frame equivalents of Eq. 4.32: `u₁`, `u₂` the
//! longitudinal contact velocities of the wheels and `v` their common lateral velocity
//! (rows 1–3 of Eq. 4.32 are `cos α·u₁ − sin α·v`, `cos α·u₂ − sin α·v`, `sin α·u₁ + cos α·v`).
//! Their multipliers are directly the friction forces `F₁ₓ`, `F₂ₓ`, `F_y` of Eq. 4.33–4.35.
//! In contact space the accelerations are `a = b + A f` with `A = J M⁻¹ Jᵀ` (Eq. 4.13).
//!
//! # What this solver is, beside Eq. 4.36–4.38
//! It computes friction-consistent contact forces: each wheel's force lies in its own cone
//! `‖(Fᵢₓ, Fᵢ_y)‖ ≤ μ nᵢ` (per-wheel normal loads `nᵢ` from the simulator's roll balance), a
//! holding contact does not accelerate, a sliding contact's force is `−μ nᵢ ŝ` against its
//! slip. Among the states that pass those tests it takes the one of least dissipation over the
//! step, `−Σ fᵢ·(sᵢ + h aᵢ)` ([`ContactProblem::solve`]); at a both-wheels onset it solves the
//! cone programme `min ½ fᵀ A f + fᵀ (b + γ s)` subject to the cones
//! ([`ContactProblem::solve_cone_qp`], Gauss's principle with Coulomb cones, whose optimality
//! conditions are the maximum-dissipation principle of Coulomb friction).
//!
//! The thesis (§4.2.4) instead writes the dissipations of the three slip states as
//! `D₁ = μn|ω₁q̇|` (Eq. 4.36), `D₂ = μn|ω₂q̇|` (Eq. 4.37) and
//! `D₃ = F₁ₓ|ω₁q̇| + F₂ₓ|ω₂q̇| + F_y|ω₃q̇|` (Eq. 4.38) and picks the least (Eq. 4.18).
//! Where they differ:
//! - Eq. 4.36–4.38 are evaluated at the current velocities, which are zero at a slip onset
//!   from rest, so every state ties at `D = 0`; here the dissipation is taken over the
//!   look-ahead `h` (the step), and states that violate Coulomb's law (a "holding" wheel
//!   outside its cone, a slide that does not oppose its force) are excluded first, so the
//!   choice is the friction-consistent one, not only the least dissipative.
//! - The thesis uses one normal force `n` for both wheels; here each wheel has its own.
//! - Eq. 4.38 leaves the both-slip forces to "a constrained optimization"; here that is the
//!   cone programme above, solved with Clarabel, which the enumeration is tested against.
//! - The lateral force `F_y` (one multiplier for both wheels, Eq. 4.35) is split between
//!   the wheels in proportion to their remaining cone radii, the split `X` of §4.2.4 that
//!   keeps both within their cones longest.
//!
//! May touch: nalgebra, clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{Matrix2, Matrix3, SMatrix, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Which wheels slide: the models of the multiple-model system (Definition 4.1, §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipState {
    /// No wheel slips: all three no-slip one-forms of Eq. 4.32 hold.
    NoSlip,
    /// The left wheel (1) slips; the right wheel holds (dissipation Eq. 4.36).
    LeftSlips,
    /// The right wheel (2) slips; the left wheel holds (dissipation Eq. 4.37).
    RightSlips,
    /// Both wheels slip (dissipation Eq. 4.38).
    BothSlip,
}

impl SlipState {
    /// All four states, in the order of increasing number of slipping contacts.
    pub const ALL: [Self; 4] = [
        Self::NoSlip,
        Self::LeftSlips,
        Self::RightSlips,
        Self::BothSlip,
    ];

    /// A small integer code (0 no slip, 1 left, 2 right, 3 both) for tables and arrays.
    pub fn code(self) -> u8 {
        match self {
            Self::NoSlip => 0,
            Self::LeftSlips => 1,
            Self::RightSlips => 2,
            Self::BothSlip => 3,
        }
    }

    /// The name used in CSV output.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NoSlip => "no_slip",
            Self::LeftSlips => "left_slips",
            Self::RightSlips => "right_slips",
            Self::BothSlip => "both_slip",
        }
    }
}

/// Friction forces at the two wheel contacts in the body frame \[N\] (Eq. 4.33–4.35):
/// `f1x`, `f2x` along the heading, `f1y`, `f2y` along the axle (`F_y = f1y + f2y`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelForces {
    /// Left-wheel longitudinal force `F₁ₓ` \[N\].
    pub f1x: f64,
    /// Left-wheel lateral share `X F_y` \[N\].
    pub f1y: f64,
    /// Right-wheel longitudinal force `F₂ₓ` \[N\].
    pub f2x: f64,
    /// Right-wheel lateral share `(1 − X) F_y` \[N\].
    pub f2y: f64,
}

impl WheelForces {
    /// The generalized multipliers along the rows `(u₁, u₂, v)`: `(F₁ₓ, F₂ₓ, F_y)`.
    pub fn generalized(&self) -> Vector3<f64> {
        Vector3::new(self.f1x, self.f2x, self.f1y + self.f2y)
    }
}

/// The three Coulomb no-slip conditions of §4.2.4 with the tolerance `tol` \[N\]:
/// `|F₁ₓ| ≤ μn`, `|F₂ₓ| ≤ μn`, and an `X ∈ [0, 1]` splitting `F_y` within both cones
/// (equal normal forces, as the thesis assumes).
pub fn coulomb_holds(f1x: f64, f2x: f64, fy: f64, mu_n: f64, tol: f64) -> bool {
    coulomb_holds_per_wheel(f1x, f2x, fy, [mu_n, mu_n], tol)
}

/// [`coulomb_holds`] with each wheel's own limit `μ nᵢ` (per-wheel normal loads):
/// `|F₁ₓ| ≤ μn₁`, `|F₂ₓ| ≤ μn₂` and `√(μ²n₁² − F₁ₓ²) + √(μ²n₂² − F₂ₓ²) ≥ |F_y|`.
pub fn coulomb_holds_per_wheel(f1x: f64, f2x: f64, fy: f64, mu_n: [f64; 2], tol: f64) -> bool {
    let (l1, l2) = (mu_n[0] + tol, mu_n[1] + tol);
    if f1x.abs() > l1 || f2x.abs() > l2 {
        return false;
    }
    // Condition 3 rearranged.
    let r1 = (l1 * l1 - f1x * f1x).max(0.0).sqrt();
    let r2 = (l2 * l2 - f2x * f2x).max(0.0).sqrt();
    r1 + r2 >= fy.abs()
}

/// The constraint-space problem at one instant: `a = b + A f` for the contact accelerations
/// `a = (u̇₁, u̇₂, v̇)` under the generalized friction forces `f = (F₁ₓ, F₂ₓ, F_y)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactProblem {
    /// `A = J M⁻¹ Jᵀ` (symmetric positive definite).
    pub a: Matrix3<f64>,
    /// `b = J M⁻¹ (T − B − G + Q) + J̇ q̇`: contact accelerations with no friction.
    pub b: Vector3<f64>,
    /// Current contact slip velocities `s = J q̇ = (u₁, u₂, v)` \[m/s\].
    pub slip: Vector3<f64>,
    /// Coulomb limit `μ nᵢ` of each wheel \[N\] (left, right), from its own normal load.
    pub mu_n: [f64; 2],
    /// Baumgarte velocity gain γ \[1/s\] for the holding contacts: `a = −γ s`.
    pub gamma: f64,
    /// Speed below which a contact may stick \[m/s\].
    pub stick_speed: f64,
    /// Look-ahead time for the dissipation of an onset slip \[s\] (the step length).
    pub horizon: f64,
}

/// The outcome of [`ContactProblem::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSolution {
    /// The active slip state.
    pub state: SlipState,
    /// The wheel forces of that state.
    pub forces: WheelForces,
    /// Its dissipation `D` (Eq. 4.36–4.38) over the look-ahead \[W\].
    pub dissipation: f64,
}

/// One candidate of the enumeration (exposed to the tests through [`ContactProblem::candidates`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// The slip state of this candidate.
    pub state: SlipState,
    /// Its wheel forces.
    pub forces: WheelForces,
    /// Its dissipation (Eq. 4.36–4.38).
    pub dissipation: f64,
    /// Whether it satisfies Coulomb's law (holding wheels inside, sliding wheels on and
    /// opposing their slip).
    pub consistent: bool,
}

/// Relative tolerance of the Coulomb tests.
const REL_TOL: f64 = 1e-9;

/// `A⁻¹ r` for a 3×3 matrix by its adjugate (Cramer's rule): the rows of `A⁻¹` are the
/// cross products of `A`'s columns over `det A`. `None` when `A` is singular.
fn solve3(a: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
    let (c0, c1, c2) = (a.column(0), a.column(1), a.column(2));
    let (x0, x1, x2) = (c1.cross(&c2), c2.cross(&c0), c0.cross(&c1));
    let det = c0.dot(&x0);
    (det != 0.0 && det.is_finite()).then(|| Vector3::new(x0.dot(r), x1.dot(r), x2.dot(r)) / det)
}

impl ContactProblem {
    /// Contact accelerations `b + A f` under the generalized forces `f`.
    pub fn accel(&self, f: &Vector3<f64>) -> Vector3<f64> {
        self.b + self.a * f
    }

    /// Stabilised target accelerations of holding contacts, `−γ s`.
    fn target(&self) -> Vector3<f64> {
        -self.gamma * self.slip
    }

    /// Power dissipated by `forces` over the look-ahead: `−Σ fᵢ · (sᵢ + h aᵢ)` (Eq. 4.16).
    fn dissipation_of(&self, forces: &WheelForces) -> f64 {
        let a = self.accel(&forces.generalized());
        let s = self.slip + self.horizon * a;
        -(forces.f1x * s[0] + forces.f1y * s[2] + forces.f2x * s[1] + forces.f2y * s[2])
    }

    /// Whether contact `i` (0 left, 1 right) currently slides faster than `stick_speed`.
    fn sliding(&self, i: usize) -> bool {
        // ‖s‖ > v compared squared (no square root on the fast path).
        let (v, s) = (self.stick_speed, Vector2::new(self.slip[i], self.slip[2]));
        v < 0.0 || s.norm_squared() > v * v
    }

    /// The sliding force `−μn ŝ` of wheel `i` when it slides, else `None`.
    fn kinetic_force(&self, i: usize) -> Option<Vector2<f64>> {
        let s = Vector2::new(self.slip[i], self.slip[2]);
        let n = s.norm();
        (n > self.stick_speed).then(|| -self.mu_n[i] * s / n)
    }

    /// Every slip state with its forces, dissipation and Coulomb consistency.
    pub fn candidates(&self) -> [Candidate; 4] {
        SlipState::ALL.map(|state| self.candidate(state))
    }

    /// One slip state's forces, dissipation and consistency.
    fn candidate(&self, state: SlipState) -> Candidate {
        let tol = REL_TOL * (1.0 + self.mu_n[0].max(self.mu_n[1]));
        let mu_n = self.mu_n;
        match state {
            SlipState::NoSlip => {
                let ok_speed = !self.sliding(0) && !self.sliding(1);
                let f = solve3(&self.a, &(self.target() - self.b)).unwrap_or_else(Vector3::zeros);
                // Split F_y between the wheels in proportion to their remaining cone radii.
                let r1 = (mu_n[0] * mu_n[0] - f[0] * f[0]).max(0.0).sqrt();
                let r2 = (mu_n[1] * mu_n[1] - f[1] * f[1]).max(0.0).sqrt();
                let x = if r1 + r2 > 0.0 { r1 / (r1 + r2) } else { 0.5 };
                let forces = WheelForces {
                    f1x: f[0],
                    f1y: x * f[2],
                    f2x: f[1],
                    f2y: (1.0 - x) * f[2],
                };
                Candidate {
                    state,
                    forces,
                    dissipation: 0.0,
                    consistent: ok_speed && coulomb_holds_per_wheel(f[0], f[1], f[2], mu_n, tol),
                }
            }
            SlipState::LeftSlips | SlipState::RightSlips => {
                let (slider, holder) = if state == SlipState::LeftSlips {
                    (0, 1)
                } else {
                    (1, 0)
                };
                // The holder keeps u_holder = 0 and v = 0; the slider slides along its heading
                // only (v = 0), so its force is ±μn along u_slider (opposing the slip).
                let holder_ok = !self.sliding(holder);
                let lateral_ok = self.slip[2].abs() <= self.stick_speed;
                let idx = [holder, 2];
                let sub = Matrix2::new(
                    self.a[(idx[0], idx[0])],
                    self.a[(idx[0], idx[1])],
                    self.a[(idx[1], idx[0])],
                    self.a[(idx[1], idx[1])],
                );
                let t = self.target();
                let solve_with = |fs: f64| -> Vector3<f64> {
                    let rhs = Vector2::new(
                        t[idx[0]] - self.b[idx[0]] - self.a[(idx[0], slider)] * fs,
                        t[idx[1]] - self.b[idx[1]] - self.a[(idx[1], slider)] * fs,
                    );
                    let x = sub.lu().solve(&rhs).unwrap_or_else(Vector2::zeros);
                    let mut f = Vector3::zeros();
                    f[slider] = fs;
                    f[holder] = x[0];
                    f[2] = x[1];
                    f
                };
                let fs = if self.slip[slider].abs() > self.stick_speed {
                    -mu_n[slider] * self.slip[slider].signum()
                } else {
                    // Onset: the slider saturates in the direction of the force it would need to hold.
                    let stick = self.candidate(SlipState::NoSlip).forces;
                    let need = if slider == 0 { stick.f1x } else { stick.f2x };
                    mu_n[slider] * need.signum()
                };
                let f = solve_with(fs);
                let a_s = self.accel(&f)[slider];
                // The slip (velocity or onset acceleration) must oppose the sliding force.
                let moving = self.slip[slider] + self.horizon * a_s;
                let opposes = fs * moving <= tol * (1.0 + moving.abs());
                let lim = mu_n[holder] + tol;
                let holds = f[holder] * f[holder] + f[2] * f[2] <= lim * lim;
                let mut forces = WheelForces::default();
                if slider == 0 {
                    forces.f1x = f[0];
                    forces.f2x = f[1];
                    forces.f2y = f[2];
                } else {
                    forces.f1x = f[0];
                    forces.f2x = f[1];
                    forces.f1y = f[2];
                }
                Candidate {
                    state,
                    forces,
                    dissipation: self.dissipation_of(&forces),
                    consistent: holder_ok && lateral_ok && holds && opposes,
                }
            }
            SlipState::BothSlip => {
                let k1 = self.kinetic_force(0);
                let k2 = self.kinetic_force(1);
                let forces = match (k1, k2) {
                    // Frictionless contact: no force whatever the slip.
                    _ if mu_n[0] <= 0.0 && mu_n[1] <= 0.0 => WheelForces::default(),
                    (Some(f1), Some(f2)) => WheelForces {
                        f1x: f1[0],
                        f1y: f1[1],
                        f2x: f2[0],
                        f2y: f2[1],
                    },
                    // Onset of at least one wheel: the friction-cone programme.
                    _ => self
                        .solve_cone_qp(k1, k2)
                        .unwrap_or_else(|| self.clipped_stick_forces(k1, k2)),
                };
                Candidate {
                    state,
                    forces,
                    dissipation: self.dissipation_of(&forces),
                    consistent: true,
                }
            }
        }
    }

    /// Fallback if Clarabel ever fails (not observed): each onset wheel's no-slip force clipped
    /// to its cone `‖fᵢ‖ ≤ μn`, sliding wheels at their kinetic force. An approximation of the
    /// cone programme that keeps Coulomb's bound, never a silent zero.
    fn clipped_stick_forces(
        &self,
        k1: Option<Vector2<f64>>,
        k2: Option<Vector2<f64>>,
    ) -> WheelForces {
        let stick = self.candidate(SlipState::NoSlip).forces;
        let clip = |v: Vector2<f64>, lim: f64| {
            let n = v.norm();
            if n > lim && n > 0.0 { v * (lim / n) } else { v }
        };
        let f1 = k1.unwrap_or_else(|| clip(Vector2::new(stick.f1x, stick.f1y), self.mu_n[0]));
        let f2 = k2.unwrap_or_else(|| clip(Vector2::new(stick.f2x, stick.f2y), self.mu_n[1]));
        WheelForces {
            f1x: f1[0],
            f1y: f1[1],
            f2x: f2[0],
            f2y: f2[1],
        }
    }

    /// The multiple-model step: the consistent slip state of least dissipation (the power
    /// dissipation principle, Eq. 4.18), preferring fewer slipping wheels on ties.
    pub fn solve(&self) -> ContactSolution {
        // Fast path: both contacts at rest and no-slip forces inside the cones.
        let stick = self.candidate(SlipState::NoSlip);
        if stick.consistent {
            return ContactSolution {
                state: SlipState::NoSlip,
                forces: stick.forces,
                dissipation: 0.0,
            };
        }
        let mut best: Option<Candidate> = None;
        for state in [
            SlipState::LeftSlips,
            SlipState::RightSlips,
            SlipState::BothSlip,
        ] {
            let c = self.candidate(state);
            if !c.consistent {
                continue;
            }
            let better = best
                .is_none_or(|b| c.dissipation < b.dissipation - 1e-9 * (1.0 + b.dissipation.abs()));
            if better {
                best = Some(c);
            }
        }
        // BothSlip is always consistent, so `best` is set.
        let c = best.unwrap_or(stick);
        ContactSolution {
            state: c.state,
            forces: c.forces,
            dissipation: c.dissipation,
        }
    }

    /// Friction forces from the cone programme
    /// `min ½ fᵀ Gᵀ A G f + fᵀ Gᵀ (b + γ s)` s.t. `‖fᵢ‖ ≤ μn` (second-order cones), with the
    /// forces of already-sliding wheels fixed (`fixed1`, `fixed2`). This is Gauss's principle
    /// with Coulomb cones: its optimum satisfies the Coulomb and maximal-dissipation
    /// conditions, so it agrees with the enumeration. Solved with Clarabel; `None` if it fails.
    pub fn solve_cone_qp(
        &self,
        fixed1: Option<Vector2<f64>>,
        fixed2: Option<Vector2<f64>>,
    ) -> Option<WheelForces> {
        // Variables (f1x, f1y, f2x, f2y); F = G f = (f1x, f2x, f1y + f2y).
        let g = SMatrix::<f64, 3, 4>::new(
            1.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 1.0, 0.0, //
            0.0, 1.0, 0.0, 1.0,
        );
        let scale = self.a.amax().max(1e-300);
        // Tiny ridge: picks the most even lateral split X among equal optima.
        let p = g.transpose() * self.a * g / scale + SMatrix::<f64, 4, 4>::identity() * 1e-9;
        let lin = g.transpose() * (self.b + self.gamma * self.slip) / scale;
        let mut p_rows = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in i..4 {
                p_rows[i][j] = p[(i, j)];
            }
        }
        let p_csc = CscMatrix::from(&p_rows);
        let q: Vec<f64> = lin.iter().copied().collect();
        let mut a_rows: Vec<[f64; 4]> = Vec::new();
        let mut b_vec: Vec<f64> = Vec::new();
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        for (w, fixed) in [(0_usize, fixed1), (1, fixed2)] {
            let (cx, cy) = (2 * w, 2 * w + 1);
            let mu_n = self.mu_n[w].max(0.0);
            if let Some(f) = fixed {
                let mut r = [0.0; 4];
                r[cx] = 1.0;
                a_rows.push(r);
                b_vec.push(f[0]);
                let mut r = [0.0; 4];
                r[cy] = 1.0;
                a_rows.push(r);
                b_vec.push(f[1]);
                cones.push(SupportedConeT::ZeroConeT(2));
            } else if mu_n <= 0.0 {
                let mut r = [0.0; 4];
                r[cx] = 1.0;
                a_rows.push(r);
                b_vec.push(0.0);
                let mut r = [0.0; 4];
                r[cy] = 1.0;
                a_rows.push(r);
                b_vec.push(0.0);
                cones.push(SupportedConeT::ZeroConeT(2));
            } else {
                a_rows.push([0.0; 4]);
                b_vec.push(mu_n);
                let mut r = [0.0; 4];
                r[cx] = -1.0;
                a_rows.push(r);
                b_vec.push(0.0);
                let mut r = [0.0; 4];
                r[cy] = -1.0;
                a_rows.push(r);
                b_vec.push(0.0);
                cones.push(SupportedConeT::SecondOrderConeT(3));
            }
        }
        let a_csc = csc_from_rows(&a_rows);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .build()
            .ok()?;
        let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &b_vec, &cones, settings).ok()?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            _ => return None,
        }
        let x = &solver.solution.x;
        Some(WheelForces {
            f1x: x[0],
            f1y: x[1],
            f2x: x[2],
            f2y: x[3],
        })
    }
}

/// A CSC matrix from dense rows of 4 columns.
fn csc_from_rows(rows: &[[f64; 4]]) -> CscMatrix<f64> {
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    for (i, r) in rows.iter().enumerate() {
        for (j, &v) in r.iter().enumerate() {
            if v != 0.0 {
                ii.push(i);
                jj.push(j);
                vv.push(v);
            }
        }
    }
    CscMatrix::new_from_triplets(rows.len(), 4, ii, jj, vv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random SPD contact matrix from a random factor.
    fn spd(v: &[f64]) -> Matrix3<f64> {
        let l = Matrix3::from_column_slice(&v[..9]);
        l * l.transpose() + Matrix3::identity() * 0.05
    }

    proptest! {
        #[test]
        fn solve3_matches_nalgebra_lu(
            av in proptest::collection::vec(-2.0..2.0_f64, 9),
            r in proptest::collection::vec(-5.0..5.0_f64, 3),
        ) {
            let a = spd(&av);
            let r = Vector3::from_column_slice(&r);
            let oracle = a.lu().solve(&r).unwrap();
            let x = solve3(&a, &r).unwrap();
            prop_assert!((x - oracle).amax() <= 1e-9 * (1.0 + oracle.amax()), "{x} vs {oracle}");
        }
    }

    #[test]
    fn solve3_refuses_a_singular_matrix() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(solve3(&a, &Vector3::new(1.0, 0.0, 0.0)).is_none());
        assert!(solve3(&Matrix3::zeros(), &Vector3::new(1.0, 0.0, 0.0)).is_none());
    }

    fn problem(av: &[f64], b: &[f64], slip: &[f64], mu_n: f64) -> ContactProblem {
        ContactProblem {
            a: spd(av),
            b: Vector3::from_column_slice(b),
            slip: Vector3::from_column_slice(slip),
            mu_n: [mu_n, mu_n],
            gamma: 0.0,
            stick_speed: 1e-6,
            horizon: 1e-3,
        }
    }

    #[test]
    fn coulomb_conditions_match_a_brute_force_split() {
        // Independent truth: search X ∈ [0, 1] on a fine grid.
        let cases = [
            (0.0, 0.0, 1.9, 1.0),
            (0.0, 0.0, 2.1, 1.0),
            (0.6, 0.6, 1.5, 1.0),
            (0.6, 0.6, 1.7, 1.0),
            (1.1, 0.0, 0.0, 1.0),
            (0.3, -0.9, 1.2, 1.0),
        ];
        for (f1x, f2x, fy, mu_n) in cases {
            let brute = (0..=100_000).any(|k| {
                let x = f64::from(k) / 100_000.0;
                let f1 = f1x * f1x + x * x * fy * fy;
                let f2 = f2x * f2x + (1.0 - x) * (1.0 - x) * fy * fy;
                f1 <= mu_n * mu_n + 1e-9 && f2 <= mu_n * mu_n + 1e-9
            });
            assert_eq!(
                coulomb_holds(f1x, f2x, fy, mu_n, 1e-6),
                brute,
                "{f1x} {f2x} {fy}"
            );
        }
    }

    #[test]
    fn each_onset_state_is_reached_and_matches_clarabel() {
        // Diagonal-dominant contact matrix: wheel 1 alone overloaded → left slips; both
        // longitudinally overloaded → both slip; small demand → no slip.
        let a = [1.0, 0.1, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0, 0.6];
        let cases = [
            ([0.3, 0.2, 0.1], SlipState::NoSlip),
            ([3.0, 0.2, 0.1], SlipState::LeftSlips),
            ([0.2, -3.0, 0.1], SlipState::RightSlips),
            ([3.0, 3.0, 0.5], SlipState::BothSlip),
            ([0.0, 0.0, 5.0], SlipState::BothSlip),
        ];
        for (b, expected) in cases {
            let mut p = problem(&a, &b, &[0.0, 0.0, 0.0], 1.0);
            p.a = Matrix3::from_column_slice(&a);
            let sol = p.solve();
            assert_eq!(sol.state, expected, "b = {b:?}");
            let qp = p.solve_cone_qp(None, None).unwrap();
            let d = (sol.forces.generalized() - qp.generalized()).amax();
            assert!(
                d < 1e-6,
                "{expected:?}: enumeration {:?} vs clarabel {qp:?}",
                sol.forces
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn enumeration_agrees_with_clarabel_at_onset(
            av in proptest::collection::vec(-1.0..1.0_f64, 9),
            b in proptest::collection::vec(-5.0..5.0_f64, 3),
            mu_n in 0.1..3.0_f64,
        ) {
            let p = problem(&av, &b, &[0.0, 0.0, 0.0], mu_n);
            let sol = p.solve();
            let qp = p.solve_cone_qp(None, None).unwrap();
            let (fe, fq) = (sol.forces.generalized(), qp.generalized());
            // A state the enumeration solves itself has its forces in their cones (to its
            // Coulomb tolerance); BothSlip's are Clarabel's own.
            if sol.state != SlipState::BothSlip {
                for f in [sol.forces.f1x.hypot(sol.forces.f1y), sol.forces.f2x.hypot(sol.forces.f2y)] {
                    prop_assert!(f <= mu_n + REL_TOL * (1.0 + mu_n), "{:?}: |f| {f} > mu n {mu_n}", sol.state);
                }
            }
            // The programme's objective ½ Fᵀ A F + Fᵀ b (γ s = 0 here) is strongly convex in
            // the generalized forces F (modulus λ_min(A)), so its optimum F* is unique and every
            // feasible F has J(F) − J(F*) ≥ ½ λ_min ‖F − F*‖². Clarabel may stop short of its
            // tolerances (AlmostSolved: a near-degenerate cone, one wheel just inside its cone,
            // left its objective 2.4e-7 above the optimum and its forces 1e-3 off, 2e-4 in the
            // accelerations): it is an oracle to within its own suboptimality. So: the
            // enumeration does at least as well as Clarabel's point, and, being the optimum,
            // lies within √(2 ΔJ / λ_min) of it, ΔJ = J(Clarabel) − J(enumeration).
            // Clarabel's point may lie outside a cone by its feasibility residual v_i; pulled
            // back in, its J rises by at most |∇J| v_i (∇J = A F + b, the accelerations).
            let obj = |f: &Vector3<f64>| 0.5 * f.dot(&(p.a * f)) + f.dot(&p.b);
            let (je, jq) = (obj(&fe), obj(&fq));
            let (ae, aq) = (p.accel(&fe), p.accel(&fq));
            let grad = |i: usize| ae[i].hypot(ae[2]).max(aq[i].hypot(aq[2]));
            let outside = |fx: f64, fy: f64| (fx.hypot(fy) - mu_n).max(0.0);
            let feas = outside(qp.f1x, qp.f1y) * grad(0) + outside(qp.f2x, qp.f2y) * grad(1);
            prop_assert!(je <= jq + feas + 1e-9 * (1.0 + jq.abs()), "{:?}: J {je} vs Clarabel's {jq}", sol.state);
            let lambda_min = p.a.symmetric_eigenvalues().min();
            let slack = (2.0 * (jq + feas - je).max(0.0) / lambda_min).sqrt();
            // The contact accelerations are unique; compare them and the forces.
            let scale = 1.0 + b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let a_norm = p.a.symmetric_eigenvalues().max();
            prop_assert!((ae - aq).amax() < 1e-5 * scale + a_norm * slack, "{:?} {ae} vs {aq}", sol.state);
            prop_assert!((fe - fq).amax() < 1e-4 * (1.0 + mu_n) + slack, "{:?} {fe} vs {fq}", sol.state);
        }

        #[test]
        fn sliding_forces_oppose_the_slip_velocity(
            av in proptest::collection::vec(-1.0..1.0_f64, 9),
            b in proptest::collection::vec(-5.0..5.0_f64, 3),
            slip in proptest::collection::vec(0.01..0.5_f64, 3),
            signs in proptest::collection::vec(proptest::bool::ANY, 3),
            mu_n in 0.1..3.0_f64,
        ) {
            let s: Vec<f64> = slip.iter().zip(&signs).map(|(v, z)| if *z { *v } else { -*v }).collect();
            let p = problem(&av, &b, &s, mu_n);
            let sol = p.solve();
            prop_assert_eq!(sol.state, SlipState::BothSlip);
            let f = sol.forces;
            // Each wheel's force is anti-parallel to its slip velocity, magnitude μn.
            for (fx, fy, sx) in [(f.f1x, f.f1y, s[0]), (f.f2x, f.f2y, s[1])] {
                let (vx, vy) = (sx, s[2]);
                let cross = fx * vy - fy * vx;
                prop_assert!(cross.abs() < 1e-9 * (1.0 + mu_n));
                prop_assert!(fx * vx + fy * vy < 0.0);
                prop_assert!(((fx * fx + fy * fy).sqrt() - mu_n).abs() < 1e-9 * (1.0 + mu_n));
            }
        }
    }
}
