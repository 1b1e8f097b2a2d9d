//! Static tether tension of Axel balanced on a slope (thesis §5.1, Eq. 5.1, Fig. 5.1, Table 5.1).
//!
//! Entry points: [`static_tension`] (Eq. 5.1: a [`Rover`] on a slope, the caster's weight
//! neglected as in the thesis), [`static_tension_with_arm_weight`] (the same rigid-body balance
//! with the arm's own weight at its centre: the statics of the full model of §4.2.4, which the
//! simulator's held-pose check is compared against) and [`TensionResult`].
//!
//! # The moment balance, derived from the free-body diagram (Fig. 5.1)
//! Work in the slope plane's 2-D section: `u` points up the slope, `n` out of the slope.
//! The rover is one rigid body (the motors hold the wheel and caster angles), its weight `mg`
//! acts at the wheel axis (the caster is light), the ground acts at the wheel contact `P`
//! (normal `N`, friction `f`, both unknown) and the tether pulls with `T` at the caster tip.
//! Taking moments about `P` eliminates `N` and `f`:
//!
//! * weight at `r_w n`: moment `m g r_w sin θ_s`;
//! * tether at `r_w n + L_c (cos θ_c u + sin θ_c n)`, direction `cos(θ_t − θ_s) u + sin(θ_t − θ_s) n`:
//!   moment `−T [r_w cos(θ_s − θ_t) + L_c sin(θ_c + θ_s − θ_t)]`,
//!
//! so
//! `T = m g r_w sin θ_s / (L_c sin(θ_c + θ_s − θ_t) + r_w cos(θ_s − θ_t))`.
//!
//! Angle convention (the one that reproduces Table 5.1): `θ_s` is the slope from the
//! horizontal; `θ_c` is the caster angle measured in the slope's frame from the up-slope
//! direction, positive away from the ground (`θ_c = 90°` is the arm perpendicular to the wall
//! face, as in the §5.1 text); `θ_t` is the tether's elevation above the HORIZONTAL (what a
//! digital inclinometer on the tether reads). The printed Eq. 5.1 has `+θ_t` inside the sine;
//! with that sign only the rows near `θ_t ≈ 0` match the table, with `−θ_t` (the physics
//! above) 16 of the 20 "theoretical" values do — see the tests for the row-by-row account.
//!
//! # The arm's weight
//! Eq. 5.1 puts the whole weight at the wheel axis ("the caster is light"). The Lagrangian
//! model (Eq. 4.26) puts the arm's mass `m_c` at its centre, `d = r_b + l_c` from the axis, at
//! the angle `θ_c + θ_s` above the horizontal. Moving `m_c g` from the axis to there adds the
//! moment `−m_c g d cos(θ_c + θ_s)` about `P` (the arm's weight times its horizontal offset
//! from the axis), so
//! `T = [m g r_w sin θ_s − m_c g d cos(θ_c + θ_s)] / (L_c sin(θ_c + θ_s − θ_t) + r_w cos(θ_s − θ_t))`,
//! which is Eq. 5.1 for `m_c = 0`. For Axel 1 (1.2 kg arm of 22.7 kg) the term is up to a
//! quarter of the gravity moment at small caster angles.
//!
//! Force balance then gives the ground reaction: `N = m g cos θ_s − T sin(θ_t − θ_s)` and the
//! up-slope friction the wheels must hold, `f = m g sin θ_s − T cos(θ_t − θ_s)`.
//!
//! May touch: [`Rover`] (read only) and the crate error type.

use crate::error::{DynError, Result};
use crate::rover::Rover;

/// Static tether tension and ground reaction of a rover balanced on a slope (§5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionResult {
    /// Tether tension `T` of Eq. 5.1 \[N\].
    pub tension_n: f64,
    /// Normal force of the slope on the wheels (both together) \[N\].
    pub normal_force_n: f64,
    /// Friction force of the slope on the wheels, positive up the slope \[N\].
    pub friction_force_n: f64,
    /// Smallest wheel–ground friction coefficient that holds the balance, `|f| / N`.
    pub required_friction: f64,
}

impl TensionResult {
    /// The tension in pounds-force (Table 5.1's unit).
    pub fn tension_lbf(&self) -> f64 {
        self.tension_n / POUND_FORCE
    }
}

/// One pound-force in newtons.
pub(crate) const POUND_FORCE: f64 = 4.4482216152605;

/// The inputs of both static balances: finite angles, the slope within `[0, π/2]`, the caster
/// within `[−π, 2π]`, the tether within `[−π/2, π/2]`.
fn check_pose(slope_rad: f64, caster_rad: f64, tether_rad: f64) -> Result<()> {
    use std::f64::consts::{FRAC_PI_2, PI};
    check_angle("slope_rad", slope_rad)?;
    check_angle("caster_rad", caster_rad)?;
    check_angle("tether_rad", tether_rad)?;
    if !(0.0..=FRAC_PI_2).contains(&slope_rad) {
        return Err(DynError::InvalidParameter {
            name: "slope_rad",
            value: slope_rad,
            reason: "slope must lie in [0, pi/2]",
        });
    }
    // The arm's pitch signed or counted on past a half turn (Table 5.1 runs from −16.9° to
    // 196.9°), not more than that (a caster of 400° is a typing slip, not 40°); an elevation
    // from straight down to straight up.
    if !(-PI..=2.0 * PI).contains(&caster_rad) {
        return Err(DynError::InvalidParameter {
            name: "caster_rad",
            value: caster_rad,
            reason: "caster angle must lie in [-pi, 2 pi]",
        });
    }
    if !(-FRAC_PI_2..=FRAC_PI_2).contains(&tether_rad) {
        return Err(DynError::InvalidParameter {
            name: "tether_rad",
            value: tether_rad,
            reason: "tether elevation must lie in [-pi/2, pi/2]",
        });
    }
    Ok(())
}

/// Static tether tension on a slope, Eq. 5.1 with the sign convention derived in the module doc.
///
/// `slope_rad` is `θ_s` in `[0, π/2]`, `caster_rad` is `θ_c` (thesis frame, from up-slope,
/// positive away from the ground), `tether_rad` is `θ_t` (tether elevation above the
/// horizontal). Errors when an angle is not finite, the slope is outside `[0, π/2]`, the
/// caster outside `[−π, 2π]` or the tether outside `[−π/2, π/2]`, and
/// [`DynError::NoStaticEquilibrium`] when the tether's moment about the wheel contact has the
/// wrong sign (the tether would have to push) or the wheels would lift off the slope.
pub fn static_tension(
    rover: &Rover,
    slope_rad: f64,
    caster_rad: f64,
    tether_rad: f64,
) -> Result<TensionResult> {
    check_pose(slope_rad, caster_rad, tether_rad)?;
    slope_tension(
        rover.weight(),
        rover.wheel_radius,
        rover.caster_length,
        slope_rad,
        caster_rad,
        tether_rad,
        0.0,
    )
}

/// Static tether tension on a slope with the caster arm's own weight at its centre (module
/// doc, "The arm's weight"): the statics of the full Lagrangian model with every joint held.
/// Same angles and errors as [`static_tension`]; equal to it for a massless arm.
pub fn static_tension_with_arm_weight(
    rover: &Rover,
    slope_rad: f64,
    caster_rad: f64,
    tether_rad: f64,
) -> Result<TensionResult> {
    check_pose(slope_rad, caster_rad, tether_rad)?;
    let arm_offset = rover.body_radius + rover.caster_half_length();
    let arm_moment =
        -rover.caster_mass * rover.gravity * arm_offset * (caster_rad + slope_rad).cos();
    slope_tension(
        rover.weight(),
        rover.wheel_radius,
        rover.caster_length,
        slope_rad,
        caster_rad,
        tether_rad,
        arm_moment,
    )
}

/// Eq. 5.1 (corrected sign, see module doc) on plain numbers: weight `mg` \[N\], `r_w`, `L_c`
/// \[m\], plus `arm_moment` \[N·m\], the moment about the wheel contact of moving the arm's
/// weight from the axis to its centre (zero in Eq. 5.1).
fn slope_tension(
    weight: f64,
    r_w: f64,
    l_c: f64,
    slope: f64,
    caster: f64,
    tether: f64,
    arm_moment: f64,
) -> Result<TensionResult> {
    // Tether direction relative to the up-slope axis.
    let psi = tether - slope;
    let lever = r_w * psi.cos() + l_c * (caster - psi).sin();
    let gravity_moment = weight * r_w * slope.sin() + arm_moment;
    // With no moment to hold (flat ground, light arm) the tether is slack: T = 0 is the balance.
    if gravity_moment == 0.0 {
        return Ok(TensionResult {
            tension_n: 0.0,
            normal_force_n: weight,
            friction_force_n: 0.0,
            required_friction: 0.0,
        });
    }
    if lever <= 1e-9 * (r_w + l_c) {
        return Err(DynError::NoStaticEquilibrium {
            scenario: "tether on a slope (Eq. 5.1)",
            reason: "the tether's moment about the wheel contact does not oppose gravity; \
                     a taut tether cannot hold the rover in this configuration",
        });
    }
    let tension = gravity_moment / lever;
    if tension < 0.0 {
        return Err(DynError::NoStaticEquilibrium {
            scenario: "tether on a slope (Eq. 5.1)",
            reason: "the arm's weight turns the rover up-slope; a tether cannot push it back",
        });
    }
    let normal = weight * slope.cos() - tension * psi.sin();
    let friction = weight * slope.sin() - tension * psi.cos();
    if normal <= 0.0 {
        return Err(DynError::NoStaticEquilibrium {
            scenario: "tether on a slope (Eq. 5.1)",
            reason: "the tether lifts the wheels off the slope (normal force <= 0)",
        });
    }
    Ok(TensionResult {
        tension_n: tension,
        normal_force_n: normal,
        friction_force_n: friction,
        required_friction: friction.abs() / normal,
    })
}

fn check_angle(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            name,
            value,
            reason: "angle must be finite",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 5.1: (`θ_s`, `θ_c`, `θ_t`) in degrees, measured and theoretical tension in lb.
    const TABLE_5_1: [(f64, f64, f64, f64, f64); 20] = [
        (30.0, -16.9, 16.0, 22.28, 33.06),
        (30.0, -1.6, 9.9, 12.46, 10.94),
        (30.0, 20.0, 2.5, 8.99, 6.23),
        (30.0, 57.9, 3.3, 6.60, 4.88),
        (30.0, 90.0, 1.3, 8.75, 5.43),
        (30.0, 115.5, 2.6, 10.07, 7.24),
        (30.0, 145.8, 8.8, 15.26, 13.20),
        (30.0, 173.0, 30.6, 19.47, 15.94),
        (30.0, 196.9, 51.8, 18.98, 19.26),
        (35.2, -16.1, 13.4, 21.58, 21.34),
        (35.2, 26.6, 0.8, 8.50, 6.35),
        (35.2, 62.2, 3.3, 8.09, 5.67),
        (35.2, 113.6, 2.3, 12.54, 9.04),
        (35.2, 154.8, 17.1, 22.57, 19.45),
        (35.2, 194.1, 55.6, 22.40, 20.44),
        (40.6, -16.1, 10.2, 19.55, 21.84),
        (40.6, 7.1, 2.2, 11.39, 9.61),
        (40.6, 39.6, 3.0, 9.03, 6.59),
        (40.6, 86.4, 1.2, 12.46, 7.56),
        (40.6, 126.6, 6.1, 21.25, 17.45),
    ];

    /// Rows of Table 5.1 whose "theoretical" value no single convention reproduces.
    ///
    /// All four are on the 40.6° slope. Row 19 (`θ_c` = 86.4°) is reproduced exactly (7.56 lb)
    /// with `θ_t` = 3.0°, the previous row's tether angle: a copy slip when the table was made.
    /// Rows 16, 17 and 20 (`θ_c` = −16.1°, 7.1°, 126.6°) are off by 4.8, 1.1 and 2.6 lb; no
    /// slope, caster or tether angle from the table's own columns reproduces them, so we read
    /// them as transcription errors in the table's inputs.
    const NOT_REPRODUCED: [usize; 4] = [15, 16, 18, 19];

    fn tension_lbf_in(deg_to_rad: f64, s: f64, c: f64, t: f64) -> f64 {
        let lbf = 4.4482216152605;
        let r = slope_tension(
            50.0 * lbf,
            6.5 * 0.0254,
            27.5 * 0.0254,
            s * deg_to_rad,
            c * deg_to_rad,
            t * deg_to_rad,
            0.0,
        )
        .unwrap();
        r.tension_n / lbf
    }

    #[test]
    fn table_5_1_theoretical_column_to_a_tenth_of_a_pound() {
        // With the exact degree conversion 13 rows land within 0.1 lb and three more
        // (θ_c = 196.9°, 154.8°, 194.1°) within 0.13 lb.
        let exact = std::f64::consts::PI / 180.0;
        let mut within = 0;
        for (i, &(s, c, t, _, theory)) in TABLE_5_1.iter().enumerate() {
            if NOT_REPRODUCED.contains(&i) {
                continue;
            }
            let err = (tension_lbf_in(exact, s, c, t) - theory).abs();
            assert!(err < 0.13, "row {i}: {err}");
            if err < 0.1 {
                within += 1;
            }
        }
        assert_eq!(within, 13);
    }

    #[test]
    #[expect(
        clippy::approx_constant,
        reason = "replicates the thesis's own degree conversion with pi = 3.14"
    )]
    fn table_5_1_is_matched_to_two_hundredths_with_pi_rounded_to_3_14() {
        // The residual bias of the exact conversion grows with the angles; converting degrees
        // with π ≈ 3.14 (as the thesis's Matlab evidently did) reproduces all 16 rows to 0.02 lb.
        for (i, &(s, c, t, _, theory)) in TABLE_5_1.iter().enumerate() {
            if NOT_REPRODUCED.contains(&i) {
                continue;
            }
            let err = (tension_lbf_in(3.14 / 180.0, s, c, t) - theory).abs();
            assert!(err < 0.025, "row {i}: {err}");
        }
    }

    #[test]
    #[expect(
        clippy::approx_constant,
        reason = "replicates the thesis's own degree conversion with pi = 3.14"
    )]
    fn the_copy_slip_row_is_reproduced_with_the_previous_tether_angle() {
        let exact = std::f64::consts::PI / 180.0;
        let t = tension_lbf_in(3.14 / 180.0, 40.6, 86.4, 3.0);
        assert!((t - 7.56).abs() < 0.01, "{t}");
        let off = tension_lbf_in(exact, 40.6, 86.4, 1.2);
        assert!((off - 7.56).abs() > 0.1);
    }

    #[test]
    fn the_printed_sign_fails_the_table() {
        // Eq. 5.1 as printed (+θ_t in the sine) misses most rows by more than 1 lb.
        let d = std::f64::consts::PI / 180.0;
        let misses = TABLE_5_1
            .iter()
            .filter(|&&(s, c, t, _, theory)| {
                let printed = 50.0 * 6.5 * (s * d).sin()
                    / (27.5 * ((c + s + t) * d).sin() + 6.5 * ((s - t) * d).cos());
                (printed - theory).abs() > 1.0
            })
            .count();
        assert!(misses >= 10, "{misses}");
    }

    #[test]
    fn measured_column_within_eleven_pounds() {
        // §5.1: "The data ... never deviates by more than 11 lb" — for all 20 rows.
        let d = std::f64::consts::PI / 180.0;
        for &(s, c, t, measured, _) in &TABLE_5_1 {
            let model = tension_lbf_in(d, s, c, t);
            assert!(
                (model - measured).abs() <= 11.0,
                "{s} {c} {t}: {model} vs {measured}"
            );
        }
    }

    #[test]
    fn reference_cli_case_and_units() {
        let rover = Rover::axel1();
        let d = std::f64::consts::PI / 180.0;
        let r = static_tension(&rover, 30.0 * d, 57.9 * d, 3.3 * d).unwrap();
        assert!((r.tension_lbf() - 4.88).abs() < 0.03, "{}", r.tension_lbf());
        assert!((r.tension_n - r.tension_lbf() * POUND_FORCE).abs() < 1e-12);
    }

    #[test]
    fn free_body_balances_forces_and_moments() {
        // Independent check: rebuild the three forces in world coordinates and sum them.
        let rover = Rover::axel1();
        let (s, c, t) = (0.6_f64, 1.1_f64, 0.2_f64);
        let r = static_tension(&rover, s, c, t).unwrap();
        let w = rover.weight();
        let (u, n) = ([s.cos(), s.sin()], [-s.sin(), s.cos()]);
        let tether = [r.tension_n * t.cos(), r.tension_n * t.sin()];
        let ground = [
            r.friction_force_n * u[0] + r.normal_force_n * n[0],
            r.friction_force_n * u[1] + r.normal_force_n * n[1],
        ];
        assert!((tether[0] + ground[0]).abs() < 1e-9);
        assert!((tether[1] + ground[1] - w).abs() < 1e-9);
        // Moments about the wheel contact (origin).
        let rw = rover.wheel_radius;
        let lc = rover.caster_length;
        let centre = [rw * n[0], rw * n[1]];
        let tip = [
            centre[0] + lc * ((s + c).cos()),
            centre[1] + lc * ((s + c).sin()),
        ];
        let m = centre[0] * (-w) + (tip[0] * tether[1] - tip[1] * tether[0]);
        assert!(m.abs() < 1e-9 * w, "{m}");
    }

    #[test]
    fn arm_weight_balance_is_a_free_body_of_two_masses() {
        // Independent check: weight (m − m_c) g at the axle, m_c g at the arm's centre, tether
        // at the tip; moments about the wheel contact sum to zero. And m_c = 0 is Eq. 5.1.
        let rover = Rover::axel1();
        let (s, c, t) = (0.6_f64, 0.4_f64, 0.2_f64);
        let r = static_tension_with_arm_weight(&rover, s, c, t).unwrap();
        let g = rover.gravity;
        let n = [-s.sin(), s.cos()];
        let at = |along: f64, angle: f64| {
            [
                rover.wheel_radius * n[0] + along * (s + angle).cos(),
                rover.wheel_radius * n[1] + along * (s + angle).sin(),
            ]
        };
        let axle = at(0.0, 0.0);
        let arm = at(rover.body_radius + rover.caster_half_length(), c);
        let tip = at(rover.caster_length, c);
        let tether = [r.tension_n * t.cos(), r.tension_n * t.sin()];
        let moment = |p: [f64; 2], f: [f64; 2]| p[0] * f[1] - p[1] * f[0];
        let m = moment(axle, [0.0, -(rover.total_mass() - rover.caster_mass) * g])
            + moment(arm, [0.0, -rover.caster_mass * g])
            + moment(tip, tether);
        assert!(m.abs() < 1e-9 * rover.weight(), "{m}");
        let mut light = rover.clone();
        light.caster_mass = 0.0;
        let a = static_tension_with_arm_weight(&light, s, c, t).unwrap();
        let b = static_tension(&light, s, c, t).unwrap();
        assert!((a.tension_n - b.tension_n).abs() < 1e-12);
    }

    #[test]
    fn flat_ground_is_slack_and_bad_inputs_are_errors() {
        let rover = Rover::axel1();
        let flat = static_tension(&rover, 0.0, 1.0, 0.1).unwrap();
        assert!(
            flat.tension_n.abs() < 1e-12 && (flat.normal_force_n - rover.weight()).abs() < 1e-9
        );
        assert!(static_tension(&rover, f64::NAN, 1.0, 0.1).is_err());
        assert!(static_tension(&rover, 2.0, 1.0, 0.1).is_err());
        // Arm pointing down-slope with the tether dragging it round: no taut balance.
        assert!(matches!(
            static_tension(&rover, 0.5, -2.0, 0.0),
            Err(DynError::NoStaticEquilibrium { .. })
        ));
    }
}
