//! The constraints of the Axel model shared by the dynamics and the statics (thesis §4.2.4):
//! the caster tip `ρ_c` (Eq. 4.28), the body-frame no-slip one-forms (Eq. 4.32) with their
//! time derivative, and the gradient of the tip-to-anchor distance in the tether stretch
//! (Eq. 4.29).
//!
//! Entry points (crate-internal, used by `simulate.rs` and `quasi_static.rs`):
//! [`caster_tip`], [`no_slip_one_forms`], [`no_slip_times`], [`no_slip_jdot_qd`],
//! [`tip_distance_gradient`], [`winch_reeled`], [`winch_reel_gradient`].
//!
//! # Where the winch reels (Axel 1), beside the thesis's remark under Eq. 4.29
//! The thesis writes `l_t = l_t0 − β r_b` ("since Axel's body is the winch, l_t is a function
//! of the body pitch angle"). Taken literally, turning the whole rover rigidly (β and the
//! arm's pitch ψ together, θ_c fixed) would reel tether, and the winch's reaction `T r_b`
//! would reach the ground through the wheels. But the tether is routed "through the caster
//! arm and wrapping it around a central cylinder" (§2.2): it leaves the drum where the arm
//! guides it, so what reels is the drum turning RELATIVE TO THE ARM. The body's angle
//! relative to the arm is `β − ψ = −θ_c`, hence (same winding sense as the printed remark,
//! which it equals when the arm does not turn)
//!
//! `l_t = l_t0 − r_b [(β − ψ) − (β − ψ)₀] = l_t0 + r_b (θ_c − θ_c0)`,
//!
//! and the tether's generalized force `−T ∂(‖ρ_c − ρ_a‖ − l_t)/∂q` puts `+T r_b` on `θ_c`
//! only: the caster motor holds the drum torque (§5.2's `τ_c = T r_b` for an arm along the
//! tether) and a rigid rotation of the rover reels nothing. Axel 2's spool (§6.1) turns on
//! its own motor and its reeled length is an independent coordinate.
//!
//! May touch: nalgebra and [`crate::lagrangian`] (read only).

use std::ops::Index;

use nalgebra::{SMatrix, Vector3};

use crate::lagrangian::{IALPHA, IBETA, IPHI1, IPHI2, ITHETA_C, IX, IY, Model, NQ, Trig, Vec7};

/// Caster tip position `ρ_c` (Eq. 4.28, z into the slope) for the body axis at `(x, y)`.
pub(crate) fn caster_tip(model: &Model, x: f64, y: f64, t: &Trig) -> Vector3<f64> {
    let l = model.tip_distance();
    Vector3::new(
        x + l * t.cp * t.ca,
        y + l * t.cp * t.sa,
        -model.r_w - l * t.sp,
    )
}

/// The body-frame no-slip one-forms of Eq. 4.32 (rows: left wheel longitudinal, right wheel
/// longitudinal, lateral); their multipliers are the wheel forces `F₁ₓ, F₂ₓ, F_y`.
pub(crate) fn no_slip_one_forms(model: &Model, t: &Trig) -> SMatrix<f64, 3, NQ> {
    let (sa, ca) = (t.sa, t.ca);
    let (w, r) = (model.w_b, model.r_w);
    SMatrix::<f64, 3, NQ>::from_row_slice(&[
        ca, sa, w, r, r, 0.0, 0.0, //
        ca, sa, -w, r, 0.0, r, 0.0, //
        -sa, ca, 0.0, 0.0, 0.0, 0.0, 0.0,
    ])
}

/// `J v` for the one-forms of [`no_slip_one_forms`], skipping their zeros (the fast path).
pub(crate) fn no_slip_times<V: Index<usize, Output = f64>>(
    model: &Model,
    t: &Trig,
    v: &V,
) -> Vector3<f64> {
    let (sa, ca) = (t.sa, t.ca);
    let (w, r) = (model.w_b, model.r_w);
    let common = ca * v[IX] + sa * v[IY];
    Vector3::new(
        common + w * v[IALPHA] + r * v[IBETA] + r * v[IPHI1],
        common - w * v[IALPHA] + r * v[IBETA] + r * v[IPHI2],
        -sa * v[IX] + ca * v[IY],
    )
}

/// `J̇ q̇` of the one-forms of [`no_slip_one_forms`] at velocities `qd`.
pub(crate) fn no_slip_jdot_qd(t: &Trig, qd: &Vec7) -> Vector3<f64> {
    let (sa, ca) = (t.sa, t.ca);
    let lat = -sa * qd[IX] + ca * qd[IY];
    qd[IALPHA] * Vector3::new(lat, lat, -ca * qd[IX] - sa * qd[IY])
}

/// Tether reeled in by Axel 1's body winch since the start, `−r_b (θ_c − θ_c0)` \[m\]
/// (module doc: the drum turns relative to the arm that guides the tether off it).
pub(crate) fn winch_reeled(model: &Model, theta_c: f64, theta_c0: f64) -> f64 {
    -model.r_b * (theta_c - theta_c0)
}

/// `∂l_t/∂q` of Axel 1's body winch, `l_t = l_t0 + r_b (θ_c − θ_c0)`: `r_b` on `θ_c` only.
pub(crate) fn winch_reel_gradient(model: &Model) -> Vec7 {
    let mut g = Vec7::zeros();
    g[ITHETA_C] = model.r_b;
    g
}

/// Gradient of the tip-to-anchor distance `‖ρ_c − ρ_a‖` of the tether stretch (Eq. 4.29),
/// `n̂ · ∂ρ_c/∂q` for the unit vector `n` from the anchor to the tip. The reeling term of
/// `l_t` ([`winch_reel_gradient`]) is the caller's.
pub(crate) fn tip_distance_gradient(model: &Model, t: &Trig, n: &[f64; 3]) -> Vec7 {
    let l = model.tip_distance();
    let Trig { sa, ca, sp, cp } = *t;
    let mut de = Vec7::zeros();
    de[IX] = n[0];
    de[IY] = n[1];
    de[IALPHA] = l * cp * (-n[0] * sa + n[1] * ca);
    let dpsi = -l * sp * (n[0] * ca + n[1] * sa) - l * cp * n[2];
    de[IBETA] = dpsi;
    de[ITHETA_C] = dpsi;
    de
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rover::Rover;

    fn at(q: &[f64; NQ]) -> Vec7 {
        Vec7::from_column_slice(q)
    }

    #[test]
    fn tip_distance_gradient_matches_central_differences() {
        let model = Model::new(&Rover::axel2(), 0.3);
        let anchor = Vector3::new(4.0, -1.5, -0.7);
        let q = at(&[0.2, -0.4, 0.8, -0.3, 1.1, 0.4, 0.9]);
        let dist = |q: &Vec7| (caster_tip(&model, q[IX], q[IY], &Trig::of(q)) - anchor).norm();
        let d = caster_tip(&model, q[IX], q[IY], &Trig::of(&q)) - anchor;
        let n = d / d.norm();
        let grad = tip_distance_gradient(&model, &Trig::of(&q), &[n[0], n[1], n[2]]);
        let h = 1e-6;
        for i in 0..NQ {
            let (mut up, mut dn) = (q, q);
            up[i] += h;
            dn[i] -= h;
            let fd = (dist(&up) - dist(&dn)) / (2.0 * h);
            assert!(
                (grad[i] - fd).abs() < 1e-8,
                "∂/∂q[{i}]: {} vs {fd}",
                grad[i]
            );
        }
    }

    #[test]
    fn jdot_qd_is_the_time_derivative_of_the_one_forms_along_the_motion() {
        let model = Model::new(&Rover::axel1(), 0.5);
        let q = at(&[0.1, 0.3, -0.7, 0.2, 0.0, 0.5, -0.4]);
        let qd = at(&[0.4, -0.2, 1.3, -0.6, 2.0, -1.0, 0.7]);
        let h = 1e-6;
        let j = |q: &Vec7| no_slip_one_forms(&model, &Trig::of(q));
        let fd = (j(&(q + qd * h)) - j(&(q - qd * h))) * qd / (2.0 * h);
        let exact = no_slip_jdot_qd(&Trig::of(&q), &qd);
        assert!((fd - exact).amax() < 1e-8, "{fd} vs {exact}");
    }

    #[test]
    fn one_forms_are_the_wheel_contact_velocities() {
        // Independent truth: the left wheel centre sits at +w_b along the axle, (x + w_b sin α,
        // y − w_b cos α); its contact slides along the heading at the centre's heading speed
        // plus the rolling speed r_w (β̇ + φ̇₁); the lateral slip is the body's axle speed.
        let model = Model::new(&Rover::axel1(), 0.0);
        let q = at(&[0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0.0]);
        let qd = at(&[0.3, -0.5, 0.9, 0.2, -1.1, 0.8, 0.4]);
        let (sa, ca) = q[IALPHA].sin_cos();
        let (w, r) = (model.w_b, model.r_w);
        let heading = [ca, sa];
        let axle = [-sa, ca];
        let centre = |sign: f64| {
            [
                qd[IX] + sign * w * ca * qd[IALPHA],
                qd[IY] + sign * w * sa * qd[IALPHA],
            ]
        };
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let u1 = dot(heading, centre(1.0)) + r * (qd[IBETA] + qd[IPHI1]);
        let u2 = dot(heading, centre(-1.0)) + r * (qd[IBETA] + qd[IPHI2]);
        let v = dot(axle, [qd[IX], qd[IY]]);
        let s = no_slip_one_forms(&model, &Trig::of(&q)) * qd;
        assert!((s - Vector3::new(u1, u2, v)).amax() < 1e-12, "{s}");
        let fast = no_slip_times(&model, &Trig::of(&q), &qd);
        assert!((fast - Vector3::new(u1, u2, v)).amax() < 1e-12, "{fast}");
    }
}
