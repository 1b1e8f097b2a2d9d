//! The Table 5.1 experiment in the full dynamic model: the rover on a slope with every joint
//! held (both wheels and the caster arm by stiff PD holds, the Axel 2 spool not turning),
//! tethered to an anchor along a given tether direction, simulated until it settles.
//!
//! Entry points: [`HeldPose`] (slope, caster and tether angles as in Table 5.1),
//! [`HeldPose::scenario`] (the [`Scenario`] it builds) and [`settle_held_pose`] →
//! [`SettledTension`]. The settled tension is what `axel tension --simulate` reports as
//! `simulated_tension_n`; it is checked against [`crate::static_tension_with_arm_weight`]
//! (the rigid-body moment balance of Fig. 5.1), which it can only meet if the tether's
//! generalized forces (Eq. 4.29 and the winch convention of `constraints.rs`) are right.
//!
//! Frames: the angles are those of §5.1 (`θ_c` from up-slope, positive away from the ground;
//! `θ_t` the tether's elevation above the horizontal); the scenario is built in the thesis's
//! model frame (`x` up the slope, `z` into it) with the rover heading up-slope (α = 0), so the
//! arm's absolute pitch `ψ = β + θ_c` equals §5.1's `θ_c`.
//!
//! May touch: [`Simulator`], [`Scenario`], [`Rover`] (read only), the crate error type.

use crate::error::{DynError, Result};
use crate::lagrangian::{IBETA, ITHETA_C, NQ};
use crate::rover::Rover;
use crate::scenario::{Integrator, MotorMode, OverloadPolicy, Scenario, SpoolDrive};
use crate::simulator::Simulator;
use crate::tension::static_tension_with_arm_weight;

/// A rover pose of the static tension experiment (§5.1, Table 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldPose {
    /// Slope `θ_s` from the horizontal \[rad\].
    pub slope_rad: f64,
    /// Caster angle `θ_c` in the slope frame from up-slope, positive away from the ground \[rad\].
    pub caster_rad: f64,
    /// Tether elevation `θ_t` above the horizontal \[rad\].
    pub tether_rad: f64,
    /// Distance from the caster tip to the anchor \[m\] (1 m in the reproduction).
    pub anchor_distance_m: f64,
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

/// The settled state of a [`HeldPose`] run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettledTension {
    /// Settled tether tension \[N\].
    pub tension_n: f64,
    /// The arm's settled pitch `θ_c` (slope frame, as [`HeldPose::caster_rad`]) \[rad\]; it
    /// differs from the commanded one by the holds' deflection and the tether's stretch.
    pub caster_rad: f64,
    /// The tether's settled elevation above the horizontal \[rad\].
    pub tether_rad: f64,
    /// Simulated time until settled \[s\].
    pub seconds: f64,
    /// Motor torques at the settled state \[N·m\]: left wheel, right wheel, caster.
    pub motor_torque_nm: [f64; 3],
}

impl HeldPose {
    /// A pose with the tether anchored 1 m from the caster tip.
    pub fn new(slope_rad: f64, caster_rad: f64, tether_rad: f64) -> Self {
        Self {
            slope_rad,
            caster_rad,
            tether_rad,
            anchor_distance_m: 1.0,
        }
    }

    /// The scenario of this pose: heading up-slope, arm at `θ_c`, anchor along the tether
    /// direction, the tether pre-stretched by the static tension so that the run starts near
    /// its equilibrium, wheels and arm held by critically damped PD holds (saturating at the
    /// rover's motor limits), spool still. `feedforward` (wheel, caster) \[N·m\] is the
    /// holds' expected load ([`MotorMode::Hold`]).
    pub fn scenario(&self, rover: &Rover, feedforward: [f64; 2]) -> Result<Scenario> {
        rover.validate()?;
        if !(self.anchor_distance_m.is_finite() && self.anchor_distance_m > 0.0) {
            return Err(DynError::InvalidParameter {
                name: "anchor_distance_m",
                value: self.anchor_distance_m,
                reason: "must be finite and > 0",
            });
        }
        let guess = static_tension_with_arm_weight(
            rover,
            self.slope_rad,
            self.caster_rad,
            self.tether_rad,
        )?;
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
        let stretch = guess.tension_n / rover.tether_stiffness_at(d);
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
            tether_length: d - stretch,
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

/// Simulates `pose` (full model, every joint held, RK4 at 1 ms) until it settles and returns
/// the settled tension. Two runs: the first finds the torques the holds carry, the second
/// feeds them forward so that the joints settle at the commanded angles (a PD hold alone
/// deflects by `τ / k_p`, a fraction of a degree here, which moves the pose). Errors if the
/// pose is impossible, a hold saturates at its motor limit, the tether goes slack or a run
/// does not settle within 30 s.
pub fn settle_held_pose(rover: &Rover, pose: &HeldPose) -> Result<SettledTension> {
    let first = settle_once(rover, pose, [0.0; 2])?;
    let [tw, _, tc] = first.motor_torque_nm;
    settle_once(rover, pose, [tw, tc])
}

/// One settling run of [`settle_held_pose`] with the holds' feed-forward torques.
fn settle_once(rover: &Rover, pose: &HeldPose, feedforward: [f64; 2]) -> Result<SettledTension> {
    let scenario = pose.scenario(rover, feedforward)?;
    let mut sim = Simulator::new(rover, &scenario, DT)?;
    let max_steps = (MAX_SECONDS / DT) as usize;
    let mut last_tension = f64::NAN;
    for k in 1..=max_steps {
        let e = sim.step();
        if k % CHECK_EVERY != 0 {
            continue;
        }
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
                seconds: sim.time(),
                motor_torque_nm: e.motor_torque,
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

    /// Settled over static tension for every reproducible pose: `(row, ratio at the nominal
    /// pose, ratio at the settled pose)`; rows whose pose puts the tip below the slope are
    /// skipped (they are reported, not silently dropped: the count is asserted).
    fn ratios(rover: &Rover) -> (Vec<(usize, f64, f64)>, Vec<usize>) {
        let mut out = Vec::new();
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
            let settled = settle_held_pose(rover, &pose).unwrap();
            let at_settled = static_tension_with_arm_weight(
                rover,
                s * DEG,
                settled.caster_rad,
                settled.tether_rad,
            )
            .unwrap()
            .tension_n;
            out.push((
                i,
                settled.tension_n / nominal,
                settled.tension_n / at_settled,
            ));
        }
        (out, skipped)
    }

    #[test]
    fn held_table_5_1_poses_settle_at_the_static_tension() {
        let rover = Rover::axel1();
        let (r, skipped) = ratios(&rover);
        // θ_c = −16.9°, −16.1° (×2), 196.9°, 194.1° put Axel 1's tip below the slope
        // (r_w + L_c sin θ_c < 0): those five rows cannot be posed.
        assert_eq!(skipped, vec![0, 8, 9, 14, 15]);
        for (i, nominal, settled) in r {
            eprintln!("row {i}: settled/static {nominal:.5} (at settled pose {settled:.6})");
            assert!((nominal - 1.0).abs() < 0.01, "row {i}: {nominal}");
            assert!((settled - 1.0).abs() < 1e-3, "row {i}: {settled}");
        }
    }

    #[test]
    fn held_axel2_poses_settle_at_the_static_tension() {
        // Axel 2's spool is its own drum: the pose alone sets the statics, same balance.
        let rover = Rover::axel2();
        let (r, skipped) = ratios(&rover);
        // Axel 2's longer arm reaches below the slope at |θ_c| ≈ 24° past the slope plane.
        assert!(skipped.len() <= 5, "{skipped:?}");
        assert!(r.len() >= 15);
        for (i, nominal, settled) in r {
            assert!((nominal - 1.0).abs() < 0.01, "row {i}: {nominal}");
            assert!((settled - 1.0).abs() < 1e-3, "row {i}: {settled}");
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
