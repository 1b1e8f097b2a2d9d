//! Wheel–terrain models of thesis chapter 3: obstacle traversal (§3.3.1) and grouser sinkage (§3.3.2).
//!
//! Entry points: [`WheelGeometry`] (smooth or grouser wheel), [`smooth_wheel_climbs`]
//! (Eq. 3.4–3.5), [`grouser_wheel_climbs`] (Eq. 3.9–3.10, with the slipping case Eq. 3.12),
//! [`largest_surmountable_obstacle_m`] and [`steepest_climbable_slope_rad`] (what obstacle
//! detection derives its `H_min` and `θ_max` from), and the Bekker model: [`BekkerSoil`],
//! [`grouser_force_n`] (Eq. 3.14), [`beta_leave_rad`] (Eq. 3.15), [`static_sinkage_m`].
//!
//! Conventions: `θ` is the contact angle on the rim measured at the wheel centre from the
//! downward vertical (Fig. 3.3–3.4); an obstacle (or step) of height `H` is met at
//! `θ = acos(1 − H / R)` with `R = r + l` the radius to the contact (rim or grouser tip).
//! The load on one wheel is half the rover's weight. The chapter's analysis holds for
//! `0 ≤ θ < π/2`; for a grouser hooking a step above its axle (`θ > π/2`) Eq. 3.9–3.10 are
//! used as written (the μ bound turns negative, the torque bound falls) and the limit is
//! geometric: the rim must clear the step face, `(r + l) sin θ ≥ r`.
//!
//! May touch: [`Rover`] (read only), the crate error type.

use crate::error::{DynError, Result};
use crate::rover::Rover;

/// A wheel's rim radius and grouser (paddle) length (Fig. 3.4); `grouser_length_m = 0` is a smooth wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelGeometry {
    /// Rim radius `r` \[m\].
    pub radius_m: f64,
    /// Grouser length `l` beyond the rim \[m\] (0 for a smooth wheel).
    pub grouser_length_m: f64,
}

impl WheelGeometry {
    /// The smooth wheel of a rover (rim radius `r_w`, no grousers).
    pub fn smooth(rover: &Rover) -> Self {
        Self {
            radius_m: rover.wheel_radius,
            grouser_length_m: 0.0,
        }
    }

    /// A rover's wheel with grousers of length `l` \[m\].
    pub fn grouser(rover: &Rover, grouser_length_m: f64) -> Self {
        Self {
            radius_m: rover.wheel_radius,
            grouser_length_m,
        }
    }

    fn validate(&self) -> Result<()> {
        if !(self.radius_m.is_finite() && self.radius_m > 0.0) {
            return Err(DynError::InvalidParameter {
                name: "radius_m",
                value: self.radius_m,
                reason: "wheel radius must be finite and > 0",
            });
        }
        if !(self.grouser_length_m.is_finite() && self.grouser_length_m >= 0.0) {
            return Err(DynError::InvalidParameter {
                name: "grouser_length_m",
                value: self.grouser_length_m,
                reason: "grouser length must be finite and >= 0",
            });
        }
        Ok(())
    }
}

/// Smooth wheel over an obstacle, Eq. 3.4–3.5: `τ < m g r sin θ` and `μ > tan θ`.
///
/// `torque_nm` is the magnitude of the drive torque in the sign convention of Fig. 3.3, where
/// the motor torque enters Eq. 3.3 as `−τ`; `weight_n` is the wheel's load `m g`.
pub fn smooth_wheel_climbs(
    theta_rad: f64,
    mu: f64,
    torque_nm: f64,
    weight_n: f64,
    r_m: f64,
) -> bool {
    (0.0..std::f64::consts::FRAC_PI_2).contains(&theta_rad)
        && torque_nm < weight_n * r_m * theta_rad.sin()
        && mu > theta_rad.tan()
}

/// Grouser wheel over an obstacle, Eq. 3.9–3.10 (no slip) or Eq. 3.12 (slipping along the paddle).
///
/// `inertia_kgm2` is the wheel's spin inertia `I`, `mass_kg` its load `m`, `reach_m = r + l`,
/// `g` the gravitational acceleration.
pub fn grouser_wheel_climbs(
    theta_rad: f64,
    mu: f64,
    torque_nm: f64,
    mass_kg: f64,
    inertia_kgm2: f64,
    reach_m: f64,
    g: f64,
) -> bool {
    let (s, c) = theta_rad.sin_cos();
    let torque_ok = torque_nm > mass_kg * g * reach_m * s; // Eq. 3.9
    let mu_bound = (inertia_kgm2 + mass_kg * reach_m * reach_m) * c
        / (inertia_kgm2 * s + reach_m * torque_nm / g); // Eq. 3.10
    let no_slip = mu > mu_bound;
    let slipping_forward = theta_rad < std::f64::consts::FRAC_PI_2 && mu < c / s; // Eq. 3.12
    torque_ok && (no_slip || slipping_forward)
}

/// Largest obstacle height \[m\] the rover's wheel surmounts without the tether (§3.3.1).
///
/// Smooth wheel: the largest `θ` with `μ > tan θ` (Eq. 3.5) — `H = r (1 − 1/√(1+μ²))`, which
/// tends to half the wheel diameter as `μ → ∞`, as the thesis states. Grouser wheel: the
/// largest `θ` such that Eq. 3.9–3.10 (or 3.12) hold at every contact angle up to it, with the
/// rover's wheel torque limit and half its weight per wheel, capped by the rim clearing the
/// step face; `H = (r + l)(1 − cos θ)`.
pub fn largest_surmountable_obstacle_m(rover: &Rover, wheel: &WheelGeometry) -> Result<f64> {
    rover.validate()?;
    wheel.validate()?;
    let mu = rover.wheel_friction;
    let r = wheel.radius_m;
    if wheel.grouser_length_m == 0.0 {
        return Ok(r * (1.0 - 1.0 / mu.mul_add(mu, 1.0).sqrt()));
    }
    let reach = r + wheel.grouser_length_m;
    let mass = 0.5 * rover.total_mass();
    let inertia = rover.wheel_inertia_spin();
    let theta_geom = std::f64::consts::PI - (r / reach).asin();
    let steps = 2000;
    let mut theta_ok = 0.0;
    for k in 1..=steps {
        let theta = theta_geom * f64::from(k) / f64::from(steps);
        if !grouser_wheel_climbs(
            theta,
            mu,
            rover.wheel_torque_max,
            mass,
            inertia,
            reach,
            rover.gravity,
        ) {
            break;
        }
        theta_ok = theta;
    }
    Ok(reach * (1.0 - f64::cos(theta_ok)))
}

/// Steepest slope \[rad\] the rover climbs without the tether: no slip, `μ ≥ tan θ`, and each
/// wheel's torque holds half the weight's down-slope moment, `τ_max ≥ (m g / 2)(r + l) sin θ`.
pub fn steepest_climbable_slope_rad(rover: &Rover, wheel: &WheelGeometry) -> Result<f64> {
    rover.validate()?;
    wheel.validate()?;
    let friction_limit = rover.wheel_friction.atan();
    let lever = wheel.radius_m + wheel.grouser_length_m;
    let ratio = rover.wheel_torque_max / (0.5 * rover.weight() * lever);
    let torque_limit = ratio.min(1.0).asin();
    Ok(friction_limit.min(torque_limit))
}

/// Bekker pressure–sinkage parameters of a soil, Eq. 3.13 `p = (k_c / b + k_φ) hⁿ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BekkerSoil {
    /// Cohesive modulus `k_c` \[N/m^(n+1)\].
    pub k_c: f64,
    /// Frictional modulus `k_φ` \[N/m^(n+2)\].
    pub k_phi: f64,
    /// Sinkage exponent `n` (Eq. 3.14 approximates it by 1).
    pub n: f64,
}

impl BekkerSoil {
    /// Dry sand (Wong, *Theory of Ground Vehicles*: `n = 1.1`, `k_c = 0.99 kN/m^2.1`,
    /// `k_φ = 1528.43 kN/m^3.1`), the soil of Axel's mobility tests (§3.3.2).
    pub fn dry_sand() -> Self {
        Self {
            k_c: 0.99e3,
            k_phi: 1528.43e3,
            n: 1.1,
        }
    }
}

/// Vertical force on one grouser plate of width `b` sunk to depth `h` at angle `α` from the vertical, Eq. 3.14.
pub fn grouser_force_n(soil: &BekkerSoil, width_m: f64, depth_m: f64, alpha_rad: f64) -> f64 {
    if depth_m <= 0.0 {
        return 0.0;
    }
    width_m * depth_m * depth_m / (2.0 * alpha_rad.cos()) * (soil.k_c / width_m + soil.k_phi)
}

/// Angle at which a grouser leaves the ground, Eq. 3.15: `acos((r + d)/(r + l_small)) − θ_sep`.
///
/// `None` when the small grouser does not reach the ground (`r + d > r + l_small`).
pub fn beta_leave_rad(r_m: f64, d_m: f64, l_small_m: f64, theta_sep_rad: f64) -> Option<f64> {
    let ratio = (r_m + d_m) / (r_m + l_small_m);
    (ratio.abs() <= 1.0).then(|| ratio.acos() - theta_sep_rad)
}

/// Static sinkage: the rim height `d` above the soil \[m\] at which grousers balance the load (§3.3.2).
///
/// `grousers` lists each grouser as (angle from the downward vertical \[rad\], length \[m\]);
/// a grouser at angle `β` with length `l` reaches depth `h = (r + l) cos β − (r + d)` and is
/// pressed with Eq. 3.14 at plate angle `α = β`. Solved by bisection on `d ∈ [−r, max l]`.
pub fn static_sinkage_m(
    soil: &BekkerSoil,
    r_m: f64,
    width_m: f64,
    grousers: &[(f64, f64)],
    load_n: f64,
) -> Result<f64> {
    if !(load_n.is_finite() && load_n > 0.0) {
        return Err(DynError::InvalidParameter {
            name: "load_n",
            value: load_n,
            reason: "load must be finite and > 0",
        });
    }
    let force = |d: f64| -> f64 {
        grousers
            .iter()
            .filter(|(beta, _)| beta.abs() < std::f64::consts::FRAC_PI_2)
            .map(|&(beta, l)| {
                let h = (r_m + l) * beta.cos() - (r_m + d);
                grouser_force_n(soil, width_m, h, beta)
            })
            .sum()
    };
    let mut hi = grousers.iter().map(|g| g.1).fold(0.0, f64::max);
    let mut lo = -r_m;
    if force(lo) < load_n {
        return Err(DynError::NoStaticEquilibrium {
            scenario: "grouser sinkage (Eq. 3.14)",
            reason: "the grousers cannot carry the load even sunk to the axle",
        });
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > load_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn smooth_wheel_limit_is_half_the_diameter() {
        let mut rover = Rover::axel1();
        let wheel = WheelGeometry::smooth(&rover);
        let d = 2.0 * rover.wheel_radius;
        rover.wheel_friction = 1e6;
        let h = largest_surmountable_obstacle_m(&rover, &wheel).unwrap();
        assert!(h < 0.5 * d && h > 0.499 * d, "{h}");
        // μ = 1: θ = 45°, H = r (1 − cos 45°).
        rover.wheel_friction = 1.0;
        let h = largest_surmountable_obstacle_m(&rover, &wheel).unwrap();
        assert!((h - rover.wheel_radius * (1.0 - 0.5f64.sqrt())).abs() < 1e-12);
        // Eq. 3.5 at the same angle.
        assert!(smooth_wheel_climbs(44.9 * DEG, 1.0, 0.0, 100.0, 0.1));
        assert!(!smooth_wheel_climbs(45.1 * DEG, 1.0, 0.0, 100.0, 0.1));
    }

    #[test]
    fn grouser_wheel_reaches_about_ninety_percent_of_its_diameter() {
        // §3.2's 5-grouser prototype: 12-in rim, ~3-in grousers; "rocks up to 90% of the
        // wheel diameter" (abstract), "70%-80% ... including the length of the grousers" (§3.2).
        let mut rover = Rover::axel1();
        rover.wheel_radius = 6.0 * 0.0254;
        rover.wheel_torque_max = 100.0; // ample torque: the geometric limit decides
        let wheel = WheelGeometry::grouser(&rover, 3.0 * 0.0254);
        let h = largest_surmountable_obstacle_m(&rover, &wheel).unwrap();
        let diameter = 2.0 * (6.0 + 3.0) * 0.0254;
        let frac = h / diameter;
        // Analytic: (1 + √(1 − (r/(r+l))²)) / 2 = (1 + √5/3) / 2.
        let analytic = 0.5 * (1.0 + 5f64.sqrt() / 3.0);
        assert!((frac - analytic).abs() < 2e-3, "{frac} vs {analytic}");
        assert!((0.7..=0.9).contains(&frac), "{frac}");
        // Far better than the same wheel without grousers (< 50 %).
        let smooth =
            largest_surmountable_obstacle_m(&rover, &WheelGeometry::smooth(&rover)).unwrap();
        assert!(smooth < 0.5 * 2.0 * rover.wheel_radius);
        assert!(h > 2.0 * smooth);
    }

    #[test]
    fn weak_motors_limit_the_grouser_wheel_by_eq_3_9() {
        let mut rover = Rover::axel1();
        let reach = rover.wheel_radius + 0.05;
        let m = 0.5 * rover.total_mass();
        // Torque for sin θ = 0.5 exactly: the climb must stop at θ = 30°.
        rover.wheel_torque_max = m * rover.gravity * reach * 0.5;
        rover.wheel_friction = 0.01; // small μ: Eq. 3.12 (slipping forward) carries low angles
        let h =
            largest_surmountable_obstacle_m(&rover, &WheelGeometry::grouser(&rover, 0.05)).unwrap();
        let analytic = reach * (1.0 - (30.0 * DEG).cos());
        assert!((h - analytic).abs() < 2e-3 * reach, "{h} vs {analytic}");
    }

    #[test]
    fn eq_3_10_bound_vanishes_at_ninety_degrees() {
        // μ just above 0 suffices at θ → π/2 (the text after Eq. 3.10).
        assert!(grouser_wheel_climbs(
            89.99 * DEG,
            1e-3,
            50.0,
            10.0,
            0.05,
            0.3,
            9.81
        ));
    }

    #[test]
    fn steepest_slope_is_atan_mu_with_ample_torque() {
        let mut rover = Rover::axel1();
        rover.wheel_torque_max = 1e4;
        let s = steepest_climbable_slope_rad(&rover, &WheelGeometry::smooth(&rover)).unwrap();
        assert!((s - rover.wheel_friction.atan()).abs() < 1e-12);
        rover.wheel_torque_max = 0.25 * rover.weight() * rover.wheel_radius; // sin θ = 0.5
        let s = steepest_climbable_slope_rad(&rover, &WheelGeometry::smooth(&rover)).unwrap();
        assert!((s - 30.0 * DEG).abs() < 1e-12);
    }

    #[test]
    fn bekker_single_vertical_grouser_is_analytic() {
        let soil = BekkerSoil::dry_sand();
        let (r, b, l, w) = (0.15, 0.1, 0.075, 50.0);
        let d = static_sinkage_m(&soil, r, b, &[(0.0, l)], w).unwrap();
        let h = (2.0 * w / (b * (soil.k_c / b + soil.k_phi))).sqrt();
        assert!((d - (l - h)).abs() < 1e-9, "{d} vs {}", l - h);
        // A heavier load sinks deeper; two grousers sink less than one.
        let d2 = static_sinkage_m(&soil, r, b, &[(0.0, l)], 4.0 * w).unwrap();
        assert!(d2 < d);
        let sep = 36.8 * DEG;
        let two = static_sinkage_m(&soil, r, b, &[(0.5 * sep, l), (-0.5 * sep, l)], w).unwrap();
        let one = static_sinkage_m(&soil, r, b, &[(0.5 * sep, l)], w).unwrap();
        assert!(two > one);
        assert!(static_sinkage_m(&soil, r, b, &[(0.0, l)], -1.0).is_err());
    }

    #[test]
    fn beta_leave_eq_3_15() {
        let b = beta_leave_rad(0.15, 0.0, 0.05, 36.8 * DEG).unwrap();
        assert!((b - ((0.15f64 / 0.2).acos() - 36.8 * DEG)).abs() < 1e-12);
        assert!(beta_leave_rad(0.15, 0.1, 0.05, 0.0).is_none());
    }
}
