//! The Table 5.1 experiment in the full dynamic model, posed as the board experiment was
//! (§5.1: "balanced statically on an angled board", the anchor fixed): the rover on a slope
//! with its joints held by its motors (both wheels and the caster arm relative to the body,
//! stiff PD holds; the Axel 2 spool not turning), nothing holding the chassis, so the rover
//! as a whole rolls on the board; the tether from the caster tip to an anchor along a given
//! tether direction starts just taut (or slack, or part-stretched: [`HeldPose::start_stretch_m`]),
//! and the rover rolls down into equilibrium on it.
//!
//! Entry points: [`HeldPose`] (slope, caster and tether angles as in Table 5.1),
//! [`HeldPose::scenario`] (the [`Scenario`] it builds) and [`settle_held_pose`] →
//! [`SettledTension`]. The settled tension is what `axel tension --simulate` reports as
//! `simulated_tension_n`; it is checked against [`crate::static_tension_with_arm_weight`]
//! (the rigid-body moment balance of Fig. 5.1) at the settled pose, which it can only meet
//! if the tether's generalized forces (Eq. 4.29 and the winch convention of
//! `constraints.rs`) are right, and the chassis' roll ([`SettledTension::rolled_m`]) against
//! the roll the stiffness and the geometry predict (the tests).
//!
//! Frames: the angles are those of §5.1 (`θ_c` from up-slope, positive away from the ground;
//! `θ_t` the tether's elevation above the horizontal); the scenario is built in the thesis's
//! model frame (`x` up the slope, `z` into it) with the rover heading up-slope (α = 0), so the
//! arm's absolute pitch `ψ = β + θ_c` equals §5.1's `θ_c` at the start; rolling down by `s`
//! turns the held rover by `s / r_w` (no slip, wheels held to the body: `ẋ = −r_w β̇`), so
//! the settled pose differs from the commanded one by that roll.
//!
//! May touch: [`Simulator`], [`Scenario`], [`Rover`] (read only), the crate error type.

use crate::error::{DynError, Result};
use crate::lagrangian::{IBETA, ITHETA_C, IX, NQ};
use crate::rover::Rover;
use crate::scenario::{Integrator, MotorMode, OverloadPolicy, Scenario, SpoolDrive};
use crate::simulator::Simulator;
use crate::tension::static_tension_with_arm_weight;

/// A rover pose of the static tension experiment (§5.1, Table 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldPose {
    /// Slope `θ_s` from the horizontal \[rad\].
    pub slope_rad: f64,
    /// Caster angle `θ_c` in the thesis frame from up-slope, positive away from the ground, at
    /// the start (the rover's roll into equilibrium turns it by `s / r_w`) \[rad\].
    pub caster_rad: f64,
    /// Tether elevation `θ_t` above the horizontal at the start \[rad\].
    pub tether_rad: f64,
    /// Distance from the caster tip to the anchor at the start \[m\] (1 m in the issue's
    /// reproduction).
    pub anchor_distance_m: f64,
    /// The tether's stretch at the start, tip-to-anchor distance less its unstretched length
    /// \[m\]: 0 just taut (the default), negative slack, positive pre-stretched.
    pub start_stretch_m: f64,
}

/// Time step of the held-pose run \[s\].
const DT: f64 = 1e-3;
/// Longest simulated time before giving up on settling \[s\].
const MAX_SECONDS: f64 = 30.0;
/// Settled: every generalized speed below this \[m/s, rad/s\] ...
const SETTLED_SPEED: f64 = 1e-7;
/// ... and the tension changing by less than this fraction over [`CHECK_EVERY`] steps.
const SETTLED_TENSION: f64 = 1e-7;
/// Steps between settling checks.
const CHECK_EVERY: usize = 100;
/// Natural frequency of the PD holds on the joint's own inertia \[rad/s\] (critically
/// damped; `ω dt = 0.1` at 1 ms, well inside RK4's stability region).
const HOLD_OMEGA: f64 = 100.0;
/// Runs of [`settle_held_pose`] at most: each feeds the last one's settled torques forward.
const MAX_RUNS: usize = 5;
/// The feed-forward has converged when the holds' deflection it leaves, `Δτ / k_p`, is below
/// this \[rad\] (a tenth of a micrometre at the wheel's rim, under a micrometre at the tip).
const DEFLECTION_RAD: f64 = 1e-7;

/// The settled state of a [`HeldPose`] run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettledTension {
    /// Settled tether tension \[N\].
    pub tension_n: f64,
    /// The arm's settled pitch `θ_c` (thesis frame, as [`HeldPose::caster_rad`]) \[rad\]; it
    /// differs from the commanded one by the rover's roll (`s / r_w`) and the holds' residual
    /// deflection.
    pub caster_rad: f64,
    /// The tether's settled elevation above the horizontal \[rad\].
    pub tether_rad: f64,
    /// How far the chassis (the axle) rolled down the slope from its start \[m\].
    pub rolled_m: f64,
    /// Simulated time until settled (the last run) \[s\].
    pub seconds: f64,
    /// Motor torques at the settled state \[N·m\]: left wheel, right wheel, caster.
    pub motor_torque_nm: [f64; 3],
    /// Whether a wheel slipped at any checked step of the last run.
    pub slipped: bool,
}

impl HeldPose {
    /// A pose with the tether anchored 1 m from the caster tip, just taut at the start.
    pub fn new(slope_rad: f64, caster_rad: f64, tether_rad: f64) -> Self {
        Self {
            slope_rad,
            caster_rad,
            tether_rad,
            anchor_distance_m: 1.0,
            start_stretch_m: 0.0,
        }
    }

    /// The same pose with the tether's stretch at the start `start_stretch_m` \[m\].
    #[must_use]
    pub fn with_start_stretch(mut self, start_stretch_m: f64) -> Self {
        self.start_stretch_m = start_stretch_m;
        self
    }

    /// The scenario of this pose: heading up-slope, arm at `θ_c`, anchor along the tether
    /// direction at [`HeldPose::anchor_distance_m`] from the tip, the tether's unstretched
    /// length that distance less [`HeldPose::start_stretch_m`] (nothing of the statics goes
    /// into the set-up), wheels and arm held relative to the body by critically damped PD
    /// holds (saturating at the rover's motor limits), spool still, the chassis free.
    /// `feedforward` (wheel, caster) \[N·m\] is the holds' expected load ([`MotorMode::Hold`]).
    pub fn scenario(&self, rover: &Rover, feedforward: [f64; 2]) -> Result<Scenario> {
        rover.validate()?;
        if !(self.anchor_distance_m.is_finite() && self.anchor_distance_m > 0.0) {
            return Err(DynError::InvalidParameter {
                name: "anchor_distance_m",
                value: self.anchor_distance_m,
                reason: "must be finite and > 0",
            });
        }
        let unstretched = self.anchor_distance_m - self.start_stretch_m;
        if !(self.start_stretch_m.is_finite() && unstretched > 0.0) {
            return Err(DynError::InvalidParameter {
                name: "start_stretch_m",
                value: self.start_stretch_m,
                reason: "must be finite and less than the anchor distance",
            });
        }
        // The pose must be one the statics can hold (named errors before any simulation).
        static_tension_with_arm_weight(rover, self.slope_rad, self.caster_rad, self.tether_rad)?;
        let (l, r_w) = (rover.caster_length, rover.wheel_radius);
        let tip_height = r_w + l * self.caster_rad.sin();
        if tip_height < 0.0 {
            return Err(DynError::InvalidParameter {
                name: "caster_rad",
                value: self.caster_rad,
                reason: "the caster tip would be below the slope (r_w + L_c sin θ_c < 0)",
            });
        }
        let mut q0 = [0.0; NQ];
        q0[ITHETA_C] = self.caster_rad;
        // Tip (Eq. 4.28, z into the slope) and the tether direction tip → anchor.
        let tip = [
            l * self.caster_rad.cos(),
            0.0,
            -r_w - l * self.caster_rad.sin(),
        ];
        let rel = self.tether_rad - self.slope_rad;
        let dir = [rel.cos(), 0.0, -rel.sin()];
        let d = self.anchor_distance_m;
        let anchor = [tip[0] + d * dir[0], 0.0, tip[2] + d * dir[2]];
        let j_wheel = rover.wheel_inertia_spin();
        let arm = rover.body_radius + rover.caster_half_length();
        let j_arm = rover.caster_inertia() + rover.caster_mass * arm * arm;
        let hold = |j: f64, feedforward: f64| MotorMode::Hold {
            kp: j * HOLD_OMEGA * HOLD_OMEGA,
            kd: 2.0 * j * HOLD_OMEGA,
            feedforward,
        };
        Ok(Scenario {
            slope: self.slope_rad,
            q0,
            qd0: [0.0; NQ],
            anchor_in_slope: Some(anchor),
            tether_length: unstretched,
            spool: SpoolDrive::default(),
            on_overload: OverloadPolicy::Stop,
            wheels: hold(j_wheel, feedforward[0]),
            caster: hold(j_arm, feedforward[1]),
            tip_stiffness: 2.0e4,
            tip_damping: 2.0e2,
            integrator: Integrator::Rk4,
        })
    }
}

/// Simulates `pose` (full model, joints held, chassis free, RK4 at 1 ms) until the rover has
/// rolled into equilibrium and settled, and returns the settled tension and pose. Several
/// runs from the same start: the first finds the torques the holds carry, each next one
/// feeds the last one's forward, until the deflection a PD hold would still take
/// (`Δτ / k_p`) is below 10⁻⁷ rad, so that the joints settle at their commanded angles and
/// the rover's roll is the rigid rover's. Errors if the pose is impossible, a hold saturates
/// at its motor limit, the tether goes slack or a run does not settle within 30 s.
pub fn settle_held_pose(rover: &Rover, pose: &HeldPose) -> Result<SettledTension> {
    let mut feedforward = [0.0; 2];
    let mut last = settle_once(rover, pose, feedforward)?;
    let j_wheel = rover.wheel_inertia_spin();
    let arm = rover.body_radius + rover.caster_half_length();
    let j_arm = rover.caster_inertia() + rover.caster_mass * arm * arm;
    let kp = [j_wheel, j_arm].map(|j| j * HOLD_OMEGA * HOLD_OMEGA);
    for _ in 1..MAX_RUNS {
        let [tw, _, tc] = last.motor_torque_nm;
        let next = [tw, tc];
        let converged = (0..2).all(|i| (next[i] - feedforward[i]).abs() < DEFLECTION_RAD * kp[i]);
        if converged {
            break;
        }
        feedforward = next;
        last = settle_once(rover, pose, feedforward)?;
    }
    Ok(last)
}

/// One settling run of [`settle_held_pose`] with the holds' feed-forward torques.
fn settle_once(rover: &Rover, pose: &HeldPose, feedforward: [f64; 2]) -> Result<SettledTension> {
    let scenario = pose.scenario(rover, feedforward)?;
    let mut sim = Simulator::new(rover, &scenario, DT)?;
    let max_steps = (MAX_SECONDS / DT) as usize;
    let mut last_tension = f64::NAN;
    let mut slipped = false;
    for k in 1..=max_steps {
        let e = sim.step();
        if k % CHECK_EVERY != 0 {
            continue;
        }
        slipped |= e.slip != crate::SlipState::NoSlip;
        let s = *sim.state();
        let speed = s.qd.amax();
        let change = (e.tension - last_tension).abs();
        last_tension = e.tension;
        if speed < SETTLED_SPEED && change <= SETTLED_TENSION * e.tension.abs() {
            let e = sim.evaluate(&s);
            let limits = [
                rover.wheel_torque_max,
                rover.wheel_torque_max,
                rover.caster_torque_max,
            ];
            if e.motor_torque.iter().zip(limits).any(|(t, m)| t.abs() >= m) {
                return Err(DynError::NoStaticEquilibrium {
                    scenario: "held pose (Table 5.1 in the full model)",
                    reason: "a joint motor saturates: the rover's motors cannot hold this pose",
                });
            }
            if e.tension <= 0.0 {
                return Err(DynError::NoStaticEquilibrium {
                    scenario: "held pose (Table 5.1 in the full model)",
                    reason: "the tether went slack",
                });
            }
            let tip = sim.caster_tip(&s.q);
            let anchor = scenario.anchor_in_slope.unwrap_or_default();
            let up = anchor[0] - tip[0];
            let out = -(anchor[2] - tip[2]);
            return Ok(SettledTension {
                tension_n: e.tension,
                caster_rad: s.q[IBETA] + s.q[ITHETA_C],
                tether_rad: pose.slope_rad + out.atan2(up),
                rolled_m: scenario.q0[IX] - s.q[IX],
                seconds: sim.time(),
                motor_torque_nm: e.motor_torque,
                slipped,
            });
        }
    }
    Err(DynError::NoStaticEquilibrium {
        scenario: "held pose (Table 5.1 in the full model)",
        reason: "the run did not settle within 30 s (the rover slips or tips)",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tension::static_tension_with_arm_weight;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    /// Table 5.1's poses (θ_s, θ_c, θ_t) in degrees.
    const TABLE_5_1_POSES: [(f64, f64, f64); 20] = [
        (30.0, -16.9, 16.0),
        (30.0, -1.6, 9.9),
        (30.0, 20.0, 2.5),
        (30.0, 57.9, 3.3),
        (30.0, 90.0, 1.3),
        (30.0, 115.5, 2.6),
        (30.0, 145.8, 8.8),
        (30.0, 173.0, 30.6),
        (30.0, 196.9, 51.8),
        (35.2, -16.1, 13.4),
        (35.2, 26.6, 0.8),
        (35.2, 62.2, 3.3),
        (35.2, 113.6, 2.3),
        (35.2, 154.8, 17.1),
        (35.2, 194.1, 55.6),
        (40.6, -16.1, 10.2),
        (40.6, 7.1, 2.2),
        (40.6, 39.6, 3.0),
        (40.6, 86.4, 1.2),
        (40.6, 126.6, 6.1),
    ];

    /// The rigid rover's roll into equilibrium, predicted without the simulator from the
    /// stiffness and the geometry alone: rolling down by `s` without slip, wheels and arm
    /// held to the body, turns the whole rover about the wheel contact (`ψ = θ_c + s / r_w`,
    /// axle at `(−s, r_w)` in the slope's (up, out) plane), so the tip moves away from the
    /// fixed anchor; the tether (unstretched `l₀`, stiffness `k = EA / l₀`) pulls
    /// `k (|ρ_a − ρ_c(s)| − l₀)`, and equilibrium is where that equals the statics at the
    /// rolled pose (the moment balance about the contact, `static_tension_with_arm_weight`,
    /// with the tether's elevation from the rolled tip to the anchor). Found by bisection.
    /// Returns `(s, T, ψ, θ_t)`. For a start just taut, to first order `s ≈ r_w T / (k h)`
    /// with `h` the tether's lever about the contact (`s` is T / k carried to the axle).
    fn predicted_roll(rover: &Rover, pose: &HeldPose) -> (f64, f64, f64, f64) {
        let (l, r_w, th_s) = (rover.caster_length, rover.wheel_radius, pose.slope_rad);
        let c = pose.caster_rad;
        let rel = pose.tether_rad - th_s;
        let d = pose.anchor_distance_m;
        let anchor = [
            l * c.cos() + d * rel.cos(),
            r_w + l * c.sin() + d * rel.sin(),
        ];
        let l0 = d - pose.start_stretch_m;
        let k = rover.tether_axial_rigidity / l0;
        let at = |s: f64| {
            let psi = c + s / r_w;
            let tip = [-s + l * psi.cos(), r_w + l * psi.sin()];
            let v = [anchor[0] - tip[0], anchor[1] - tip[1]];
            let theta_t = th_s + v[1].atan2(v[0]);
            let spring = k * (v[0].hypot(v[1]) - l0);
            let statics = static_tension_with_arm_weight(rover, th_s, psi, theta_t)
                .unwrap()
                .tension_n;
            (spring - statics, spring, psi, theta_t)
        };
        let (mut lo, mut hi) = (-1e-4, 1e-4);
        while at(lo).0 > 0.0 {
            lo *= 2.0;
        }
        while at(hi).0 < 0.0 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if at(mid).0 < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        let (_, t, psi, theta_t) = at(s);
        (s, t, psi, theta_t)
    }

    /// Settles `pose` and checks it against the statics and the predicted roll; returns
    /// `(settled, predicted roll)`.
    fn check_pose(rover: &Rover, pose: &HeldPose, what: &str) -> (SettledTension, f64) {
        let settled = settle_held_pose(rover, pose).unwrap();
        let (s, t, psi, theta_t) = predicted_roll(rover, pose);
        let at_settled = static_tension_with_arm_weight(
            rover,
            pose.slope_rad,
            settled.caster_rad,
            settled.tether_rad,
        )
        .unwrap()
        .tension_n;
        eprintln!(
            "{what}: T {:.4} N (statics at the settled pose {at_settled:.4}, predicted {t:.4}); \
             rolled {:.4} mm (predicted {:.4}); ψ {:.5}° (predicted {:.5}°), θ_t {:.5}° \
             (predicted {:.5}°); {:.1} s",
            settled.tension_n,
            settled.rolled_m * 1e3,
            s * 1e3,
            settled.caster_rad.to_degrees(),
            psi.to_degrees(),
            settled.tether_rad.to_degrees(),
            theta_t.to_degrees(),
            settled.seconds,
        );
        assert!(!settled.slipped, "{what}: a wheel slipped");
        // The statics at the pose the run settled at: the model's moment balance, to the
        // settling criterion and the holds' residual deflection (< 1e-7 rad): 1e-3.
        assert!(
            (settled.tension_n / at_settled - 1.0).abs() < 1e-3,
            "{what}: settled {} N vs the statics at the settled pose {at_settled} N",
            settled.tension_n
        );
        // The rigid rover's roll: the chassis moved as far as the stiffness and geometry
        // say. The run's own residuals (the holds' deflection under 1e-7 rad moves the rim
        // by < 0.02 µm and the tip by < 0.1 µm, settled speed < 1e-7 m/s) are far below the
        // tolerance, 0.5 % of the roll + 0.1 µm; a tension right at a wrong pose, or a
        // pose right at a wrong tension, misses it by the tether's stretch, T / k.
        assert!(
            (settled.rolled_m - s).abs() < 5e-3 * s.abs() + 1e-7,
            "{what}: rolled {} m, predicted {s} m",
            settled.rolled_m
        );
        assert!(
            (settled.tension_n / t - 1.0).abs() < 1e-3,
            "{what}: settled {} N vs predicted {t} N",
            settled.tension_n
        );
        assert!(
            (settled.caster_rad - psi).abs() < 1e-5,
            "{what}: settled pitch {} vs predicted {psi}",
            settled.caster_rad
        );
        (settled, s)
    }

    /// Every reproducible Table 5.1 pose of `rover`, started just taut; returns the rows
    /// whose pose puts the tip below the slope (skipped; the caller asserts them).
    fn check_table(rover: &Rover) -> Vec<usize> {
        let mut skipped = Vec::new();
        for (i, &(s, c, t)) in TABLE_5_1_POSES.iter().enumerate() {
            let pose = HeldPose::new(s * DEG, c * DEG, t * DEG);
            if rover.wheel_radius + rover.caster_length * pose.caster_rad.sin() < 0.0 {
                skipped.push(i);
                continue;
            }
            let nominal = static_tension_with_arm_weight(rover, s * DEG, c * DEG, t * DEG)
                .unwrap()
                .tension_n;
            let (settled, rolled) = check_pose(rover, &pose, &format!("row {i}"));
            // Just taut at the start: the rover rolls T / k carried to the axle (micrometres
            // to a fraction of a millimetre), so the settled pose is the commanded one to
            // well under a degree and the statics there within 1 %.
            assert!(rolled > 0.0, "row {i}: it must roll down onto the tether");
            assert!(
                (settled.tension_n / nominal - 1.0).abs() < 0.01,
                "row {i}: {} vs {nominal}",
                settled.tension_n
            );
        }
        skipped
    }

    #[test]
    fn table_5_1_poses_roll_into_the_static_tension() {
        let rover = Rover::axel1();
        // θ_c = −16.9°, −16.1° (×2), 196.9°, 194.1° put Axel 1's tip below the slope
        // (r_w + L_c sin θ_c < 0): those five rows cannot be posed.
        assert_eq!(check_table(&rover), vec![0, 8, 9, 14, 15]);
    }

    #[test]
    fn axel2_poses_roll_into_the_static_tension() {
        // Axel 2's spool is its own drum: the pose alone sets the statics, same balance.
        let rover = Rover::axel2();
        // Axel 2's longer arm reaches below the slope at |θ_c| ≈ 24° past the slope plane.
        let skipped = check_table(&rover);
        assert!(skipped.len() <= 5, "{skipped:?}");
    }

    #[test]
    fn from_slack_and_part_stretched_starts_the_rover_settles_at_the_statics() {
        // The same equilibrium from different starting stretches: slack (it rolls free, snaps
        // taut, rebounds and settles: a different pose, further round the more slack), just
        // taut, and stretched to half the static answer (it rolls about half as far).
        let rover = Rover::axel1();
        for &(s, c, t) in &[(30.0, 20.0, 2.5), (35.2, 113.6, 2.3), (40.6, 126.6, 6.1)] {
            let pose = HeldPose::new(s * DEG, c * DEG, t * DEG);
            let statics = static_tension_with_arm_weight(&rover, s * DEG, c * DEG, t * DEG)
                .unwrap()
                .tension_n;
            let half = 0.5 * statics / rover.tether_stiffness_at(pose.anchor_distance_m);
            let mut rolls = Vec::new();
            for stretch in [-3e-3, -1e-3, 0.0, half] {
                let what = format!(
                    "({s}°, {c}°, {t}°) from a stretch of {:.3} mm",
                    stretch * 1e3
                );
                rolls.push(check_pose(&rover, &pose.with_start_stretch(stretch), &what).1);
            }
            // More slack, further to roll.
            assert!(rolls.windows(2).all(|w| w[0] > w[1]), "{rolls:?}");
        }
    }

    #[test]
    fn impossible_poses_are_named_errors() {
        let rover = Rover::axel1();
        let under = HeldPose::new(30.0 * DEG, -16.9 * DEG, 16.0 * DEG);
        assert!(matches!(
            settle_held_pose(&rover, &under),
            Err(DynError::InvalidParameter {
                name: "caster_rad",
                ..
            })
        ));
        let mut far = HeldPose::new(30.0 * DEG, 20.0 * DEG, 2.5 * DEG);
        far.anchor_distance_m = -1.0;
        assert!(settle_held_pose(&rover, &far).is_err());
        // Motors far too weak for the pose: saturation is reported, not a wrong tension.
        let mut weak = rover.clone();
        weak.wheel_torque_max = 0.5;
        weak.caster_torque_max = 0.5;
        assert!(
            settle_held_pose(&weak, &HeldPose::new(30.0 * DEG, 20.0 * DEG, 2.5 * DEG)).is_err()
        );
    }
}
