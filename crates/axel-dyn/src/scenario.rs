//! The simulation set-up: slope, initial state, anchor, tether, motors and integrator
//! ([`Scenario`], with validation and JSON), and how each motor is driven ([`MotorMode`]).
//!
//! Entry points: [`Scenario`] (presets [`Scenario::tethered_slope`] and
//! [`Scenario::lateral_slope`], [`Scenario::from_json_str`], [`Scenario::validate`]),
//! [`MotorMode`], [`SpoolDrive`], [`OverloadPolicy`], [`Integrator`].
//!
//! Frame: the thesis frame of the model (thesis Eq. 4.26–4.30: `x` up the slope, `y` across,
//! `z` INTO the slope); positions are named `_in_slope` (thesis frame, on the one slope). The
//! DEM frame (`x` across, `y` down-slope, `z` up) is converted in `frames.rs` only.
//!
//! May touch: serde, `serde_json`, [`Rover`] (read only) and the crate error type.

use serde::{Deserialize, Serialize};

use crate::error::{DynError, Result};
use crate::lagrangian::{IALPHA, ITHETA_C, NQ};
use crate::rover::Rover;

/// How a motor is driven during a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotorMode {
    /// No torque: the joint turns freely.
    Free,
    /// PD hold of the joint's initial angle with a feed-forward torque,
    /// `τ = τ_ff − k_p (θ − θ₀) − k_d θ̇`, saturated at the limit.
    Hold {
        /// Proportional gain \[N·m/rad\].
        kp: f64,
        /// Derivative gain \[N·m·s/rad\].
        kd: f64,
        /// Feed-forward torque `τ_ff` \[N·m\] (0 unless given): the load the hold expects, so
        /// that it carries it without deflecting.
        #[serde(default)]
        feedforward: f64,
    },
    /// A constant torque \[N·m\], saturated at the motor limit.
    Torque {
        /// Commanded torque \[N·m\].
        torque: f64,
    },
}

/// The time integrator of a [`Simulator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classic fixed-step RK4 (4 evaluations per step): energy-accurate; the default.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler, 1 evaluation per step: `q̇ += h q̈`, then `q += h q̇`.
    /// Bounded energy error, first order; for long or many runs where speed matters.
    SemiImplicitEuler,
}

/// How the Axel 2 spool motor is driven (ignored by Axel 1's body winch).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpoolDrive {
    /// Rate servo: follow the reel speed `l̇_t` \[m/s\] (positive pays out, clamped to the
    /// spool's `rate_max`) with the tension fed forward, as long as the motor torque allows;
    /// beyond `torque_max / drum_radius` of tension the drum slips and pays out.
    Rate {
        /// Commanded reel speed \[m/s\].
        rate: f64,
    },
    /// Torque at the drum \[N·m\], positive paying out, saturated at `torque_max`.
    Torque {
        /// Commanded drum torque \[N·m\].
        torque: f64,
    },
}

impl Default for SpoolDrive {
    /// The spool held still (rate 0).
    fn default() -> Self {
        Self::Rate { rate: 0.0 }
    }
}

/// What the simulation does when the tether tension exceeds the rover's `tether_rating`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OverloadPolicy {
    /// Record the event and stop: `simulate` returns [`crate::DynError::TetherOverload`].
    #[default]
    Stop,
    /// Record the event and go on with a broken tether (no tension from then on).
    Break,
}

/// A simulation set-up: the slope, the initial state, the anchor and the motors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Slope angle `θ_s` \[rad\] of the plane (Eq. 4.26).
    pub slope: f64,
    /// Initial coordinates `q = [x, y, α, β, φ₁, φ₂, θ_c]` \[m, rad\] (Eq. 4.20).
    pub q0: [f64; NQ],
    /// Initial velocities `q̇` \[m/s, rad/s\].
    pub qd0: [f64; NQ],
    /// Anchor point `ρ_a` \[m\] in the thesis frame (x up-slope, y across, z into the slope),
    /// or no tether. JSON also accepts the older name `anchor`.
    #[serde(alias = "anchor")]
    pub anchor_in_slope: Option<[f64; 3]>,
    /// Unreeled tether length at t = 0, `l_t0` \[m\] (Eq. 4.29).
    pub tether_length: f64,
    /// Axel 2 only: how the spool motor is driven (held still unless stated).
    #[serde(default)]
    pub spool: SpoolDrive,
    /// What happens when the tension exceeds the tether's rating (stop unless stated).
    #[serde(default)]
    pub on_overload: OverloadPolicy,
    /// Both wheel motors (τ₁, τ₂).
    pub wheels: MotorMode,
    /// The caster motor (`τ_c`).
    pub caster: MotorMode,
    /// Stiffness of the caster-tip contact with the plane \[N/m\] (Eq. 4.27 as a penalty).
    pub tip_stiffness: f64,
    /// Damping of the caster-tip contact \[N·s/m\].
    pub tip_damping: f64,
    /// Time integrator (RK4 unless stated).
    #[serde(default)]
    pub integrator: Integrator,
}

impl Scenario {
    /// The static tethered-slope case of chapter 5: the rover heads up-slope (α = 0) with the
    /// caster pointing at an anchor `tether_length` beyond the tip, at axle height, in the
    /// slope plane; caster held; wheels free but viscously damped (`τ = −k_d φ̇`, zero at
    /// rest, so the statics are those of free wheels). It settles hanging on the tether.
    pub fn tethered_slope(rover: &Rover, slope: f64, tether_length: f64) -> Self {
        let kp = rover.caster_torque_max / 0.05;
        let j = rover.caster_inertia()
            + rover.caster_mass * (rover.body_radius + rover.caster_half_length()).powi(2);
        let kd = 2.0 * (kp * j).sqrt();
        Self {
            slope,
            q0: [0.0; NQ],
            qd0: [0.0; NQ],
            anchor_in_slope: Some([
                rover.caster_length + tether_length,
                0.0,
                -rover.wheel_radius,
            ]),
            tether_length,
            spool: SpoolDrive::default(),
            on_overload: OverloadPolicy::Stop,
            wheels: MotorMode::Hold {
                kp: 0.0,
                kd: 0.2 * rover.wheel_torque_max,
                feedforward: 0.0,
            },
            caster: MotorMode::Hold {
                kp,
                kd,
                feedforward: 0.0,
            },
            tip_stiffness: 2.0e4,
            tip_damping: 2.0e2,
            integrator: Integrator::Rk4,
        }
    }

    /// Untethered, unactuated, at rest, heading across the slope (α = π/2) with the caster
    /// pointing straight up (ψ = π/2): gravity acts along the axle only, so the no-slip
    /// condition is exactly `μ ≥ tan θ_s` (the analytic threshold of the slip test).
    pub fn lateral_slope(slope: f64) -> Self {
        let mut q0 = [0.0; NQ];
        q0[IALPHA] = std::f64::consts::FRAC_PI_2;
        q0[ITHETA_C] = std::f64::consts::FRAC_PI_2;
        Self {
            slope,
            q0,
            qd0: [0.0; NQ],
            anchor_in_slope: None,
            tether_length: 0.0,
            spool: SpoolDrive::default(),
            on_overload: OverloadPolicy::Stop,
            wheels: MotorMode::Free,
            caster: MotorMode::Free,
            tip_stiffness: 2.0e4,
            tip_damping: 2.0e2,
            integrator: Integrator::Rk4,
        }
    }

    /// A scenario from JSON text, validated.
    pub fn from_json_str(text: &str) -> Result<Self> {
        let sc: Self = serde_json::from_str(text).map_err(|e| DynError::Parse {
            format: "JSON scenario",
            message: e.to_string(),
        })?;
        sc.validate()?;
        Ok(sc)
    }

    /// This scenario as JSON text.
    pub fn to_json_string(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| DynError::Parse {
            format: "JSON scenario",
            message: e.to_string(),
        })
    }

    /// Checks the scenario's numbers are finite and in range.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(DynError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.slope.is_finite() && self.slope.abs() <= std::f64::consts::FRAC_PI_2) {
            return bad(
                "slope",
                self.slope,
                "must be finite and within +-pi/2 rad (+-90 deg)",
            );
        }
        for v in self.q0.iter().chain(&self.qd0) {
            if !v.is_finite() {
                return bad("q0/qd0", *v, "must be finite");
            }
        }
        if let Some(a) = self.anchor_in_slope {
            for v in a {
                if !v.is_finite() {
                    return bad("anchor_in_slope", v, "must be finite");
                }
            }
            if !(self.tether_length.is_finite() && self.tether_length >= 0.0) {
                return bad(
                    "tether_length",
                    self.tether_length,
                    "must be finite and >= 0",
                );
            }
        }
        match self.spool {
            SpoolDrive::Rate { rate } if !rate.is_finite() => {
                return bad("spool.rate", rate, "must be finite");
            }
            SpoolDrive::Torque { torque } if !torque.is_finite() => {
                return bad("spool.torque", torque, "must be finite");
            }
            _ => {}
        }
        for (name, v) in [
            ("tip_stiffness", self.tip_stiffness),
            ("tip_damping", self.tip_damping),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be finite and >= 0");
            }
        }
        for (name, m) in [("wheels", self.wheels), ("caster", self.caster)] {
            let ok = match m {
                MotorMode::Free => true,
                MotorMode::Hold {
                    kp,
                    kd,
                    feedforward,
                } => {
                    kp.is_finite()
                        && kd.is_finite()
                        && feedforward.is_finite()
                        && kp >= 0.0
                        && kd >= 0.0
                }
                MotorMode::Torque { torque } => torque.is_finite(),
            };
            if !ok {
                return bad(
                    name,
                    f64::NAN,
                    "motor gains must be finite and >= 0, torques finite",
                );
            }
        }
        Ok(())
    }
}
