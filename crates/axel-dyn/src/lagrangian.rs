//! The Euler–Lagrange model of Axel on a plane inclined at `θ_s` (thesis §4.2.4): generalized
//! coordinates (Eq. 4.20), kinetic and potential energy (Eq. 4.21–4.26), and the mass matrix
//! `M(q)`, Coriolis/centrifugal vector `B(q, q̇)` and gravity vector `G(q)` of Eq. 4.10.
//!
//! Entry points: [`Model`] (built from a [`Rover`] and a slope) with [`Model::mass_matrix`],
//! [`Model::coriolis`], [`Model::gravity_vector`] (closed forms, the fast path), the literal
//! energies [`Model::kinetic_energy`], [`Model::potential_energy`] (generic over dual numbers)
//! and [`Model::dynamics_autodiff`], which obtains `M`, `B`, `G` by differentiating the
//! Lagrangian with hyper-dual numbers (`num-dual`) — the oracle the closed form is tested against.
//!
//! Frame (the thesis's, Eq. 4.26–4.30): `x` up the slope (gravity `g sin θ_s` along −x), `y`
//! across it, `z` INTO the slope (gravity `g cos θ_s` along +z), so heights are `−z`. The
//! body axis is at `z = −r_w`; the caster's absolute pitch is `ψ = β + θ_c`, its centre of
//! mass at distance `r_b + l_c` and its tip at `L_c = r_b + 2 l_c` from the axis.
//!
//! May touch: nalgebra, num-dual and [`Rover`].

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual2Vec, DualNum, hessian};

use crate::rover::Rover;

/// Number of generalized coordinates, `q = [x, y, α, β, φ₁, φ₂, θ_c]` (Eq. 4.20).
pub const NQ: usize = 7;
/// A vector of generalized coordinates, velocities or forces.
pub type Vec7 = SVector<f64, NQ>;
/// A 7×7 matrix over the generalized coordinates.
pub type Mat7 = SMatrix<f64, NQ, NQ>;

/// Index of `x` in `q`.
pub const IX: usize = 0;
/// Index of `y` in `q`.
pub const IY: usize = 1;
/// Index of the heading `α` in `q`.
pub const IALPHA: usize = 2;
/// Index of the body pitch `β` in `q`.
pub const IBETA: usize = 3;
/// Index of the left wheel angle `φ₁` in `q`.
pub const IPHI1: usize = 4;
/// Index of the right wheel angle `φ₂` in `q`.
pub const IPHI2: usize = 5;
/// Index of the caster angle `θ_c` (relative to the body) in `q`.
pub const ITHETA_C: usize = 6;

/// Sines and cosines of the heading α and the caster pitch ψ = β + θ_c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Trig {
    /// sin α.
    pub sa: f64,
    /// cos α.
    pub ca: f64,
    /// sin ψ.
    pub sp: f64,
    /// cos ψ.
    pub cp: f64,
}

impl Trig {
    /// The trigonometry of `q`.
    pub(crate) fn of(q: &Vec7) -> Self {
        let (sa, ca) = q[IALPHA].sin_cos();
        let (sp, cp) = (q[IBETA] + q[ITHETA_C]).sin_cos();
        Self { sa, ca, sp, cp }
    }
}

/// The constants of the Axel Lagrangian on one slope (Eq. 4.21–4.26), precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Body mass `m_b` \[kg\].
    pub m_b: f64,
    /// One wheel's mass `m_w` \[kg\].
    pub m_w: f64,
    /// Caster mass `m_c` \[kg\].
    pub m_c: f64,
    /// Body inertia about the vertical `I_bz` \[kg·m²\].
    pub i_bz: f64,
    /// Body inertia about its axis `I_by` \[kg·m²\].
    pub i_by: f64,
    /// Wheel inertia about the vertical `I_1z = I_2z` \[kg·m²\].
    pub i_wz: f64,
    /// Wheel inertia about its axle `I_1y = I_2y` \[kg·m²\].
    pub i_wy: f64,
    /// Caster inertia about the vertical `I_cz` \[kg·m²\].
    pub i_cz: f64,
    /// Caster inertia about its pivot axis through its centre `I_cy` \[kg·m²\].
    pub i_cy: f64,
    /// Body radius `r_b` \[m\].
    pub r_b: f64,
    /// Wheel radius `r_w` \[m\].
    pub r_w: f64,
    /// Half wheel separation `w_b` \[m\].
    pub w_b: f64,
    /// The thesis's caster half length `l_c` \[m\] (tip at `r_b + 2 l_c`).
    pub l_c: f64,
    /// Gravity `g` \[m/s²\].
    pub g: f64,
    /// Slope angle `θ_s` \[rad\].
    pub slope: f64,
}

impl Model {
    /// The model of `rover` on a plane inclined at `slope` \[rad\] (Eq. 4.26).
    pub fn new(rover: &Rover, slope: f64) -> Self {
        let ic = rover.caster_inertia();
        Self {
            m_b: rover.body_mass,
            m_w: rover.wheel_mass,
            m_c: rover.caster_mass,
            i_bz: rover.body_inertia_yaw(),
            i_by: rover.body_inertia_pitch(),
            i_wz: rover.wheel_inertia_yaw(),
            i_wy: rover.wheel_inertia_spin(),
            i_cz: ic,
            i_cy: ic,
            r_b: rover.body_radius,
            r_w: rover.wheel_radius,
            w_b: rover.half_wheel_base(),
            l_c: rover.caster_half_length(),
            g: rover.gravity,
            slope,
        }
    }

    /// Total mass `m_b + 2 m_w + m_c` \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.m_b + 2.0 * self.m_w + self.m_c
    }

    /// Distance from the body axis to the caster tip, `r_b + 2 l_c` \[m\].
    pub fn tip_distance(&self) -> f64 {
        self.r_b + 2.0 * self.l_c
    }

    /// Kinetic energy `K = K_b + K_1 + K_2 + K_c`, Eq. 4.21–4.25 as printed.
    pub fn kinetic_energy<D: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[D; NQ],
        qd: &[D; NQ],
    ) -> D {
        let [_, _, a, b, _, _, tc] = *q;
        let [xd, yd, ad, bd, p1d, p2d, tcd] = *qd;
        let (sa, ca) = a.sin_cos();
        let psi = b + tc;
        let psid = bd + tcd;
        let (sp, cp) = psi.sin_cos();
        let half = 0.5;
        // Eq. 4.21.
        let kb = (xd * xd + yd * yd) * self.m_b + ad * ad * self.i_bz + bd * bd * self.i_by;
        let kb = kb * half;
        // Eq. 4.23 and 4.24.
        let wheel = |sign: f64, pd: D| {
            let vx = xd + ad * ca * (sign * self.w_b);
            let vy = yd + ad * sa * (sign * self.w_b);
            (ad * ad * self.i_wz
                + (bd + pd) * (bd + pd) * self.i_wy
                + (vx * vx + vy * vy) * self.m_w)
                * half
        };
        let k1 = wheel(1.0, p1d);
        let k2 = wheel(-1.0, p2d);
        // Eq. 4.25.
        let d = self.l_c + self.r_b;
        let kc1 = (ad * ad * self.i_cz + psid * psid * self.i_cy) * half;
        let kc2 = ((xd * xd + yd * yd) * 2.0 + (ad * ad + psid * psid * 2.0) * (d * d))
            * (0.25 * self.m_c);
        let kc3 = (ad * ((ad * d) * (psi * 2.0).cos() + cp * 4.0 * (yd * ca - xd * sa))
            - psid * 4.0 * (xd * ca + yd * sa) * sp)
            * (0.25 * self.m_c * d);
        kb + k1 + k2 + kc1 + kc2 + kc3
    }

    /// Potential energy `V(q)` on the plane inclined at `θ_s`, Eq. 4.26.
    pub fn potential_energy<D: DualNum<Primitive = f64> + Copy>(&self, q: &[D; NQ]) -> D {
        let [x, _, a, b, _, _, tc] = *q;
        let psi = b + tc;
        let (ss, cs) = self.slope.sin_cos();
        let d = self.r_b + self.l_c;
        x * (self.total_mass() * self.g * ss)
            + D::from((self.m_b + 2.0 * self.m_w) * self.r_w * self.g * cs)
            + a.cos() * psi.cos() * (self.m_c * d * self.g * ss)
            + (psi.sin() * d + self.r_w) * (self.m_c * self.g * cs)
    }

    /// Total energy `K + V` \[J\] at `(q, q̇)`.
    pub fn energy(&self, q: &Vec7, qd: &Vec7) -> f64 {
        let qa: [f64; NQ] = (*q).into();
        let qda: [f64; NQ] = (*qd).into();
        self.kinetic_energy(&qa, &qda) + self.potential_energy(&qa)
    }

    /// Mass matrix `M(q)` of Eq. 4.10 (closed form: `K = ½ q̇ᵀ M q̇` of Eq. 4.21–4.25).
    pub fn mass_matrix(&self, q: &Vec7) -> Mat7 {
        self.mass_matrix_at(&Trig::of(q))
    }

    /// [`Model::mass_matrix`] from precomputed trigonometry.
    pub(crate) fn mass_matrix_at(&self, t: &Trig) -> Mat7 {
        let Trig { sa, ca, sp, cp } = *t;
        let d = self.r_b + self.l_c;
        let mcd = self.m_c * d;
        let mt = self.total_mass();
        let jc = self.i_cy + self.m_c * d * d;
        let mut m = Mat7::zeros();
        m[(IX, IX)] = mt;
        m[(IY, IY)] = mt;
        m[(IALPHA, IALPHA)] = self.i_bz
            + 2.0 * self.i_wz
            + self.i_cz
            + 2.0 * self.m_w * self.w_b * self.w_b
            + mcd * d * cp * cp;
        m[(IBETA, IBETA)] = self.i_by + 2.0 * self.i_wy + jc;
        m[(IPHI1, IPHI1)] = self.i_wy;
        m[(IPHI2, IPHI2)] = self.i_wy;
        m[(ITHETA_C, ITHETA_C)] = jc;
        let pairs = [
            (IX, IALPHA, -mcd * cp * sa),
            (IY, IALPHA, mcd * cp * ca),
            (IX, IBETA, -mcd * sp * ca),
            (IX, ITHETA_C, -mcd * sp * ca),
            (IY, IBETA, -mcd * sp * sa),
            (IY, ITHETA_C, -mcd * sp * sa),
            (IBETA, IPHI1, self.i_wy),
            (IBETA, IPHI2, self.i_wy),
            (IBETA, ITHETA_C, jc),
        ];
        for (i, j, v) in pairs {
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
        m
    }

    /// Coriolis and centrifugal vector `B(q, q̇) = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q` of Eq. 4.10 (closed form).
    pub fn coriolis(&self, q: &Vec7, qd: &Vec7) -> Vec7 {
        self.coriolis_at(&Trig::of(q), qd)
    }

    /// [`Model::coriolis`] from precomputed trigonometry.
    pub(crate) fn coriolis_at(&self, t: &Trig, qd: &Vec7) -> Vec7 {
        // M depends on q only through α and ψ = β + θ_c; write ∂M/∂α and ∂M/∂ψ explicitly.
        let Trig { sa, ca, sp, cp } = *t;
        let d = self.r_b + self.l_c;
        let mcd = self.m_c * d;
        let ad = qd[IALPHA];
        let pd = qd[IBETA] + qd[ITHETA_C];
        let (xd, yd) = (qd[IX], qd[IY]);
        // Non-zero entries of ∂M/∂α: (x,α) = −mcd cψ cα, (y,α) = −mcd cψ sα,
        // (x,ψ·) = mcd sψ sα, (y,ψ·) = −mcd sψ cα, where ψ· stands for β and θ_c.
        // Non-zero entries of ∂M/∂ψ: (α,α) = −2 mcd d sψ cψ, (x,α) = mcd sψ sα,
        // (y,α) = −mcd sψ cα, (x,ψ·) = −mcd cψ cα, (y,ψ·) = −mcd cψ sα.
        let mut b = Vec7::zeros();
        // Ṁ q̇, row by row.
        // Row x: (∂M_xα α̇ + ...)·α̇ + (∂M_xψ·)·ψ̇ terms.
        let dm_xa = -mcd * cp * ca * ad + mcd * sp * sa * pd; // d/dt M_{xα}
        let dm_ya = -mcd * cp * sa * ad - mcd * sp * ca * pd; // d/dt M_{yα}
        let dm_xp = mcd * sp * sa * ad - mcd * cp * ca * pd; // d/dt M_{xβ} = d/dt M_{xθc}
        let dm_yp = -mcd * sp * ca * ad - mcd * cp * sa * pd; // d/dt M_{yβ} = d/dt M_{yθc}
        let dm_aa = -2.0 * mcd * d * sp * cp * pd; // d/dt M_{αα}
        b[IX] = dm_xa * ad + dm_xp * pd;
        b[IY] = dm_ya * ad + dm_yp * pd;
        b[IALPHA] = dm_xa * xd + dm_ya * yd + dm_aa * ad;
        b[IBETA] = dm_xp * xd + dm_yp * yd;
        b[ITHETA_C] = b[IBETA];
        // − ½ ∂(q̇ᵀ M q̇)/∂α and ∂/∂ψ.
        let dk_da = 2.0 * (-mcd * cp * ca * xd * ad - mcd * cp * sa * yd * ad)
            + 2.0 * (mcd * sp * sa * xd * pd - mcd * sp * ca * yd * pd);
        let dk_dp = -2.0 * mcd * d * sp * cp * ad * ad
            + 2.0 * (mcd * sp * sa * xd * ad - mcd * sp * ca * yd * ad)
            + 2.0 * (-mcd * cp * ca * xd * pd - mcd * cp * sa * yd * pd);
        b[IALPHA] -= 0.5 * dk_da;
        b[IBETA] -= 0.5 * dk_dp;
        b[ITHETA_C] -= 0.5 * dk_dp;
        b
    }

    /// Gravity vector `G(q) = ∂V/∂q` of Eq. 4.10 (closed form of Eq. 4.26).
    pub fn gravity_vector(&self, q: &Vec7) -> Vec7 {
        self.gravity_vector_at(&Trig::of(q), self.slope.sin_cos())
    }

    /// [`Model::gravity_vector`] from precomputed trigonometry, `slope_sin_cos` being
    /// `(sin θ_s, cos θ_s)`.
    pub(crate) fn gravity_vector_at(&self, t: &Trig, slope_sin_cos: (f64, f64)) -> Vec7 {
        let Trig { sa, ca, sp, cp } = *t;
        let (ss, cs) = slope_sin_cos;
        let mcdg = self.m_c * (self.r_b + self.l_c) * self.g;
        let mut gv = Vec7::zeros();
        gv[IX] = self.total_mass() * self.g * ss;
        gv[IALPHA] = -mcdg * sa * cp * ss;
        let gp = -mcdg * ca * sp * ss + mcdg * cp * cs;
        gv[IBETA] = gp;
        gv[ITHETA_C] = gp;
        gv
    }

    /// `(M, B, G)` obtained by differentiating the Lagrangian `L = K − V` (Eq. 4.9–4.10) with
    /// hyper-dual numbers: `M = ∂²L/∂q̇²`, `B = (∂²L/∂q̇∂q) q̇ − ∂K/∂q`, `G = ∂V/∂q`.
    pub fn dynamics_autodiff(&self, q: &Vec7, qd: &Vec7) -> (Mat7, Vec7, Vec7) {
        let mut z = SVector::<f64, 14>::zeros();
        z.fixed_rows_mut::<NQ>(0).copy_from(q);
        z.fixed_rows_mut::<NQ>(NQ).copy_from(qd);
        let kin = |v: SVector<Dual2Vec<f64, nalgebra::Const<14>>, 14>| {
            let qq: [_; NQ] = std::array::from_fn(|i| v[i]);
            let qqd: [_; NQ] = std::array::from_fn(|i| v[NQ + i]);
            self.kinetic_energy(&qq, &qqd)
        };
        let (_, grad_k, hess_k) = hessian(kin, &z);
        let pot = |v: SVector<Dual2Vec<f64, nalgebra::Const<14>>, 14>| {
            let qq: [_; NQ] = std::array::from_fn(|i| v[i]);
            self.potential_energy(&qq)
        };
        let (_, grad_v, _) = hessian(pot, &z);
        let m: Mat7 = hess_k.fixed_view::<NQ, NQ>(NQ, NQ).into_owned();
        let mixed: Mat7 = hess_k.fixed_view::<NQ, NQ>(NQ, 0).into_owned();
        let dk_dq: Vec7 = grad_k.fixed_rows::<NQ>(0).into_owned();
        let b = mixed * qd - dk_dq;
        let g: Vec7 = grad_v.fixed_rows::<NQ>(0).into_owned();
        (m, b, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn vec7(v: &[f64]) -> Vec7 {
        Vec7::from_column_slice(v)
    }

    fn max_abs_mat(a: &Mat7) -> f64 {
        a.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    proptest! {
        #[test]
        fn closed_form_matches_autodiff(
            q in proptest::collection::vec(-4.0..4.0_f64, 7),
            qd in proptest::collection::vec(-3.0..3.0_f64, 7),
            slope in 0.0..1.5_f64,
            preset in 0..3_usize,
        ) {
            let rover = [Rover::axel1(), Rover::axel1_ledge(), Rover::axel2()][preset].clone();
            let model = Model::new(&rover, slope);
            let (q, qd) = (vec7(&q), vec7(&qd));
            let (m_ad, b_ad, g_ad) = model.dynamics_autodiff(&q, &qd);
            let m = model.mass_matrix(&q);
            prop_assert!(max_abs_mat(&(m - m_ad)) < 1e-10, "M differs: {}", m - m_ad);
            let b = model.coriolis(&q, &qd);
            prop_assert!((b - b_ad).amax() < 1e-10, "B differs: {}", b - b_ad);
            let g = model.gravity_vector(&q);
            prop_assert!((g - g_ad).amax() < 1e-10, "G differs: {}", g - g_ad);
            // K = ½ q̇ᵀ M q̇ exactly.
            let qa: [f64; NQ] = q.into();
            let qda: [f64; NQ] = qd.into();
            let k = model.kinetic_energy(&qa, &qda);
            prop_assert!((k - 0.5 * qd.dot(&(m * qd))).abs() < 1e-10);
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        let model = Model::new(&Rover::axel1(), 0.5);
        let q = vec7(&[0.3, -1.0, 0.7, 1.1, 0.2, -0.4, 0.9]);
        let m = model.mass_matrix(&q);
        assert!(max_abs_mat(&(m - m.transpose())) == 0.0);
        assert!(m.cholesky().is_some());
    }

    #[test]
    fn gravity_pulls_down_the_slope_with_the_whole_weight() {
        // Independent check of Eq. 4.26's x term: the along-slope weight component.
        let rover = Rover::axel1();
        let slope = 30_f64.to_radians();
        let model = Model::new(&rover, slope);
        let g = model.gravity_vector(&Vec7::zeros());
        assert!((g[IX] - rover.weight() * slope.sin()).abs() < 1e-12);
    }
}
