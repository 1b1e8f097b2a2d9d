//! The tether tension predicted at a waypoint (thesis chapter 5 applied along a plan): the
//! static model of axel-dyn (Eq. 5.1 as re-derived) in the vertical plane of the rover's
//! heading, the rover facing its most immediate anchor.
//!
//! Entry points: [`predicted_tension`] (at the rover), [`tether_turning_rad`] and
//! [`capstan_factor`] (the tension at the anchor side of the wraps). May touch: axel-dyn's
//! `static_tension` and `Rover`.
//!
//! # Capstan friction at the wraps
//! The thesis assumes a frictionless tether (§4.5.3). With a tether–rock friction coefficient
//! μ_t, each intermediate anchor is a capstan: the tension on its anchor side is the rover
//! side's times e^(μ_t φ), φ the tether's turning angle there (the Euler–Eytelwein relation,
//! the tether about to slip toward the rover). Over the whole tether the factor is
//! e^(μ_t Σφ); μ_t = 0 gives back the thesis's tensions.
//!
//! # The reduction
//! On a plane of slope α, a rover facing its tether at the in-plane angle θ from up-slope
//! (|θ| < 90°) climbs, along its heading, an effective slope α_h with sin α_h = sin α cos θ; the
//! part of gravity across the heading, m g sin α sin θ, is held by the wheels' lateral
//! friction (that is what Eq. 4.41 checks). Eq. 5.1 then applies in the heading's vertical
//! plane with θ_s = α_h. The tether's elevation θ_t is that of the straight chord from the
//! rover to its most immediate anchor, but never below the surface along the heading (a taut
//! tether lying on the ground leaves the rover along it): θ_t = max(chord, α_h). The caster arm
//! trails the tether (θ_c = θ_t − θ_s, the quasi-static model's default posture), so the tether
//! passes through the caster tip with no moment on the arm and Eq. 5.1 gives
//! T = m g sin α_h / cos(θ_t − α_h): the familiar m g sin α for a tether along the fall line.
//! Where the tether points down-slope (|θ| ≥ 90°, α_h ≤ 0) the rover needs no tension: T = 0.

use axel_dyn::{Rover, static_tension};

/// Predicted tension at the rover, newtons, or `None` where the static model has no
/// equilibrium (e.g. the wheels would lift off under a steep tether).
///
/// `slope_rad` is the row plane's slope (either sign), `tether_angle_rad` the in-plane angle
/// θ from up-slope, `chord_elevation_rad` the elevation of the straight line from the rover to
/// its most immediate anchor above the horizontal.
pub fn predicted_tension(
    rover: &Rover,
    slope_rad: f64,
    tether_angle_rad: f64,
    chord_elevation_rad: f64,
) -> Option<f64> {
    let sin_h = slope_rad.abs().sin() * tether_angle_rad.cos();
    if sin_h <= 0.0 {
        return Some(0.0);
    }
    let slope_h = sin_h.min(1.0).asin();
    let tether = chord_elevation_rad.max(slope_h);
    let caster = tether - slope_h;
    static_tension(rover, slope_h, caster, tether)
        .ok()
        .map(|t| t.tension_n)
}

/// The total turning angle of a polyline (the taut tether, a₀ first), radians: the sum over
/// its interior vertices of the angle between the incoming and the outgoing direction.
pub fn tether_turning_rad(points: &[[f64; 2]]) -> f64 {
    points
        .windows(3)
        .map(|w| {
            let a = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
            let b = [w[2][0] - w[1][0], w[2][1] - w[1][1]];
            let cross = a[0] * b[1] - a[1] * b[0];
            let dot = a[0] * b[0] + a[1] * b[1];
            cross.atan2(dot).abs()
        })
        .sum()
}

/// The capstan factor e^(μ_t φ): anchor-side tension over rover-side tension across wraps of
/// total turning `turning_rad` with tether–rock friction `mu_t`.
pub fn capstan_factor(mu_t: f64, turning_rad: f64) -> f64 {
    (mu_t * turning_rad).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_wrap_of_known_angle_gives_the_capstan_factor_exactly() {
        // A right-angle wrap: a₀ → corner → rover turning by 90°.
        let tether = [[0.0, 0.0], [10.0, 0.0], [10.0, 7.0]];
        let phi = tether_turning_rad(&tether);
        assert!((phi - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!(
            (capstan_factor(0.3, phi) - (0.3 * std::f64::consts::FRAC_PI_2).exp()).abs() < 1e-15
        );
        // Two wraps add their angles; a straight tether has none; no friction, no gain.
        let two = [[0.0, 0.0], [10.0, 0.0], [10.0, 7.0], [0.0, 7.0]];
        assert!((tether_turning_rad(&two) - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(
            tether_turning_rad(&[[0.0, 0.0], [5.0, 5.0], [9.0, 9.0]]),
            0.0
        );
        assert_eq!(capstan_factor(0.0, 2.0), 1.0);
    }

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn along_the_fall_line_it_is_the_weight_component() {
        let rover = Rover::axel2().with_gravity(axel_dyn::MOON_GRAVITY);
        for a in [10.0, 20.0, 30.0, 45.0] {
            let t = predicted_tension(&rover, -a * DEG, 0.0, a * DEG).unwrap();
            let want = rover.weight() * (a * DEG).sin();
            assert!((t - want).abs() < 1e-9 * want, "{a}: {t} vs {want}");
        }
    }

    #[test]
    fn a_sideways_tether_carries_the_heading_component_only() {
        // θ = 60° on a 30° plane: the heading climbs asin(sin 30° cos 60°) = asin(0.25).
        let rover = Rover::axel1();
        let t = predicted_tension(&rover, 30.0 * DEG, 60.0 * DEG, 0.0).unwrap();
        assert!((t - rover.weight() * 0.25).abs() < 1e-9 * t);
        // Anchor below: no tension.
        assert_eq!(
            predicted_tension(&rover, 30.0 * DEG, 120.0 * DEG, 0.0),
            Some(0.0)
        );
    }

    #[test]
    fn a_tether_rising_off_the_ground_pulls_harder() {
        // Chord 10° above the surface: T = m g sin α / cos 10°, free-body check by hand.
        let rover = Rover::axel2();
        let a = 30.0 * DEG;
        let t = predicted_tension(&rover, a, 0.0, a + 10.0 * DEG).unwrap();
        let want = rover.weight() * a.sin() / (10.0 * DEG).cos();
        assert!((t - want).abs() < 1e-9 * want, "{t} vs {want}");
    }
}
