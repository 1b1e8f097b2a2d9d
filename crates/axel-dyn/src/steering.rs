//! Steering against the tether: how far the rover's heading may turn off its tether's line on
//! a slope before the tether's yaw couple on the caster arm takes more of the wheels'
//! differential grip than the rover can spare ([`steer_bound_rad`], [`TETHER_COUPLE_SHARE`]).
//!
//! # The free body (in the rover's local tangent plane, the slope frame)
//! The tether pulls the caster arm's tip, `L` from the axle (`Rover::caster_length`), with
//! tension `T` at the bearing `b` between the arm's line (the heading, forward or backing)
//! and the tether. Its component across the arm is a yaw couple `T L |sin b|` about the slope
//! normal through the axle centre. Only the wheels hold it: each wheel's Coulomb force is at
//! most `μ N / 2` (`N` the normal force, the wheels sharing it equally), and the two wheels,
//! at ±`w_b` from the axle centre (`w_b` = half of `Rover::wheel_base`, Eq. 4.23's `w_b`),
//! make a couple of at most `μ N w_b` (one pushing forward, one back, their whole grip).
//!
//! On a slope the rover can stand on (`tan α ≤ μ`) the wheels alone hold it: the tether may go
//! slack (`T → 0`) and there is no couple to steer against — no bound. On a steeper one the
//! tether must hold what the wheels cannot: with every wheel's grip spent up the fall line
//! and the tether along it, `T ≥ m g (sin α − μ cos α)` — the least tension over every tether
//! direction (a tether off the fall line needs more). The couple at bearing `b` is then at
//! least `m g (sin α − μ cos α) L |sin b|`, against the grip's `μ m g cos α w_b` (`N = m g
//! cos α`): with at most the share `k` = [`TETHER_COUPLE_SHARE`] of the grip's couple given to
//! the tether, the rest left to drive and steer,
//!
//! `|sin b| ≤ k μ w_b / ((tan α − μ) L)`,
//!
//! independent of the mass and of gravity. It is a necessary condition, not a sufficient one:
//! it credits the wheels' grip both to holding the weight and to the couple, and takes the
//! least tension; a rover beyond it surely cannot steer, one within it may still slip (the
//! reserve `1 − k` is the margin for that). The normal force is `m g cos α` (the tether's
//! own normal component, lifting the rover over a concave stretch, left out) and the lever
//! is the whole arm (its pitch off the plane shortens it): the first makes the grip smaller,
//! the second the couple larger than this bound credits, so where they matter it errs
//! towards the rover steering, never towards refusing a path it could drive.
//!
//! Axel 2 (`L` = 0.8 m, `w_b` = 0.4 m, `Rover::axel2`) on 30° at μ = 0.3: `μ w_b / ((tan α −
//! μ) L)` = 0.12 / 0.2219 = 0.541 (32.7° with the whole grip), 0.379 with `k` = 0.7: 22.3°.
//! On 20° at μ = 0.3 the ratio is 0.7 × 2.34 > 1: every bearing.
//!
//! May touch: [`Rover`] (read only), the crate error type.

use crate::error::{DynError, Result};
use crate::rover::Rover;

/// The largest share of the rover's yaw authority the tether's couple may take, the rest
/// (0.3) left to drive and steer \[1\]. The planner ([`steer_bound_rad`]) gives the tether at
/// most this share of the wheels' differential grip `μ N w_b` at the least tension that holds
/// the rover; axel-hw's executor (`executor::follow::OFF_TETHER_COUPLE`, this constant)
/// caps the couple of the tension it commands at this share of the plan's tension's couple
/// at right angles, `T L` (it knows the tension and the bearing, not the ground's μ). One
/// number: the executor's was chosen first (on 20° at μ 0.8 it keeps the couple at 0.64 of
/// the grip, about a third left to drive and steer), the planner keeps the same reserve.
pub const TETHER_COUPLE_SHARE: f64 = 0.7;

/// The largest bearing |b| between the rover's heading and its tether's line at the rover
/// (both in the rover's local tangent plane: the slope frame), radians, on a slope
/// `slope_rad` (its magnitude is used) with wheel–ground friction `mu`: `None` where the
/// rover can stand on the slope alone (`tan α ≤ μ`: no bound), else `asin(min(1, k μ w_b /
/// ((tan α − μ) L)))` with `k` = [`TETHER_COUPLE_SHARE`] (the module's free body; π/2 where
/// every bearing is within it). An error naming the input for a slope that is not finite or
/// not below 90°, or a μ that is not finite or negative (μ = 0: only along the tether, b = 0,
/// on any slope).
pub fn steer_bound_rad(rover: &Rover, slope_rad: f64, mu: f64) -> Result<Option<f64>> {
    let alpha = slope_rad.abs();
    if !alpha.is_finite() || alpha >= std::f64::consts::FRAC_PI_2 {
        return Err(DynError::InvalidParameter {
            name: "slope_rad",
            value: slope_rad,
            reason: "slope must be finite and below pi/2 in magnitude",
        });
    }
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(DynError::InvalidParameter {
            name: "mu",
            value: mu,
            reason: "friction coefficient must be finite and not negative",
        });
    }
    let (l, w_b) = (rover.caster_length, 0.5 * rover.wheel_base);
    if !(l > 0.0 && w_b > 0.0) {
        return Err(DynError::InvalidParameter {
            name: if l > 0.0 {
                "wheel_base"
            } else {
                "caster_length"
            },
            value: if l > 0.0 { rover.wheel_base } else { l },
            reason: "the rover's arm and wheel base must be positive",
        });
    }
    let excess = alpha.tan() - mu;
    if excess <= 0.0 {
        return Ok(None);
    }
    let s = TETHER_COUPLE_SHARE * mu * w_b / (excess * l);
    Ok(Some(s.min(1.0).asin()))
}

/// The bearing between a heading and a tether direction, both angles in one plane
/// (radians, any origin), folded onto the arm's line: `[0, π/2]` (the rover backs down with
/// its arm up the tether, or drives up towards it: the couple is `T L |sin b|` either way).
pub fn bearing_off_line_rad(heading_rad: f64, tether_rad: f64) -> f64 {
    (heading_rad - tether_rad).sin().abs().asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound against the free body worked by hand (module docs): Axel 2's arm 0.8 m and
    /// half wheel base 0.4 m, on 30° at μ 0.3: at the bound the least holding tension's couple
    /// is exactly the share k of the grip's, and both sides computed from m g apart.
    #[test]
    fn the_bound_balances_the_couple_against_the_grip() {
        let rover = Rover::axel2();
        assert_eq!((rover.caster_length, rover.wheel_base), (0.8, 0.8));
        let (alpha, mu) = (30f64.to_radians(), 0.3);
        let b = steer_bound_rad(&rover, alpha, mu).unwrap().unwrap();
        // By hand: tan 30° = 0.57735; 0.7 × 0.3 × 0.4 / (0.27735 × 0.8) = 0.084 / 0.22188
        // = 0.37858 → 22.25°.
        assert!((b.sin() - 0.378_58).abs() < 1e-4, "{}", b.sin());
        assert!((b.to_degrees() - 22.25).abs() < 0.01, "{}", b.to_degrees());
        // Free body at the bound: T_min L sin b = k μ N w_b, for any mass and gravity.
        let mg = rover.total_mass() * rover.gravity;
        let t_min = mg * (alpha.sin() - mu * alpha.cos());
        let couple = t_min * rover.caster_length * b.sin();
        let grip = mu * mg * alpha.cos() * 0.5 * rover.wheel_base;
        assert!(
            (couple - TETHER_COUPLE_SHARE * grip).abs() < 1e-9 * grip,
            "{couple} {grip}"
        );
        // With the whole grip (k = 1) the brief's 32.7°: asin(0.541).
        let whole = (0.3 * 0.4 / ((alpha.tan() - 0.3) * 0.8)).asin();
        assert!((whole.to_degrees() - 32.74).abs() < 0.01);
    }

    /// A slope the rover stands on has no bound; a steeper μ-limited one does, shrinking
    /// with the slope; every bearing where the ratio passes 1.
    #[test]
    fn standing_slopes_have_no_bound_and_steeper_ones_shrink_it() {
        let rover = Rover::axel2();
        assert_eq!(
            steer_bound_rad(&rover, 20f64.to_radians(), 0.8).unwrap(),
            None
        );
        // tan 16.7° = 0.3000: just standing.
        assert_eq!(steer_bound_rad(&rover, 0.3f64.atan(), 0.3).unwrap(), None);
        // 20° at 0.3: 0.7 × 0.12 / (0.0640 × 0.8) = 1.64 > 1: every bearing.
        let b20 = steer_bound_rad(&rover, 20f64.to_radians(), 0.3)
            .unwrap()
            .unwrap();
        assert!((b20 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let b30 = steer_bound_rad(&rover, 30f64.to_radians(), 0.3)
            .unwrap()
            .unwrap();
        let b45 = steer_bound_rad(&rover, 45f64.to_radians(), 0.3)
            .unwrap()
            .unwrap();
        // 45°: 0.084 / (0.7 × 0.8) = 0.15 → 8.63°.
        assert!((b45.sin() - 0.15).abs() < 1e-12, "{}", b45.sin());
        assert!(b45 < b30 && b30 < b20);
        // The sign of the slope (the DEM's falling rows) does not matter.
        assert_eq!(
            steer_bound_rad(&rover, -30f64.to_radians(), 0.3).unwrap(),
            Some(b30)
        );
    }

    #[test]
    fn without_friction_only_the_tethers_line_is_steerable() {
        let rover = Rover::axel2();
        assert_eq!(steer_bound_rad(&rover, 0.2, 0.0).unwrap(), Some(0.0));
        assert_eq!(steer_bound_rad(&rover, 0.0, 0.0).unwrap(), None);
    }

    #[test]
    fn bad_inputs_are_named() {
        let rover = Rover::axel2();
        for (s, mu, name) in [
            (f64::NAN, 0.3, "slope_rad"),
            (2.0, 0.3, "slope_rad"),
            (0.5, -0.1, "mu"),
            (0.5, f64::INFINITY, "mu"),
        ] {
            match steer_bound_rad(&rover, s, mu) {
                Err(DynError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{s} {mu}: {other:?}"),
            }
        }
        let mut bad = Rover::axel2();
        bad.wheel_base = 0.0;
        assert!(matches!(
            steer_bound_rad(&bad, 0.5, 0.3),
            Err(DynError::InvalidParameter {
                name: "wheel_base",
                ..
            })
        ));
    }

    #[test]
    fn the_bearing_is_folded_onto_the_arms_line() {
        let d = f64::to_radians;
        // Backing straight down the tether's line or driving up it: 0.
        assert!(bearing_off_line_rad(d(180.0), 0.0).abs() < 1e-12);
        assert!((bearing_off_line_rad(d(100.0), d(10.0)) - d(90.0)).abs() < 1e-9);
        assert!((bearing_off_line_rad(d(-150.0), d(10.0)) - d(20.0)).abs() < 1e-9);
        assert!((bearing_off_line_rad(d(40.0), d(10.0)) - d(30.0)).abs() < 1e-9);
    }
}
