//! Dynamics of the tethered Axel rover: parameters, the multiple-model Euler–Lagrange system
//! with no-slip constraints and power-dissipation slip, the unilateral tether, the
//! quasi-static model, controllability tests, tension prediction and wheel–terrain models
//! (thesis §4.2, §4.5.5, §4.6, chapter 5, chapter 3).
//!
//! Entry points:
//! - [`Rover`]: parameters in SI with the presets `axel1`, `axel1_ledge`, `axel2` (TOML/JSON).
//! - [`Model`]: M(q), B(q, q̇), G(q) of the Lagrangian (closed form, checked by num-dual);
//!   [`Simulator`] / [`simulate`]: the multiple-model system with slip states chosen by the
//!   power dissipation principle ([`ContactProblem`], clarabel for both wheels slipping) and
//!   the unilateral tether, integrated by RK4 with event splitting.
//!   A [`Scenario`] sets it up; a [`Simulator`] can also be driven step by step (the
//!   hardware plant's use): [`Simulator::set_spool`] ([`SpoolDrive`]: the Axel 2 spool's rate
//!   servo or drum torque), [`Simulator::set_wheels`] / [`Simulator::set_caster`]
//!   ([`MotorMode`]), [`Simulator::set_wheel_modes`] (each wheel its own mode: differential
//!   steering), [`Simulator::set_anchor`] (the tether wraps), [`Simulator::step`] → [`Evaluation`] (tension, wheel loads, motor and
//!   spool torques), [`Simulator::state`] ([`State`]) and [`Simulator::events`] ([`Event`]:
//!   tether overload or break, wheel lift-off, tip-over).
//! - Frames: [`thesis_from_dem`] ([`DemVector`] → [`ThesisVector`]), [`slope_plane_from_dem`]
//!   ([`SlopePlaneOffset`]: a horizontal DEM offset lifted onto a row's slope plane),
//!   [`heading_in_thesis`], [`direction_in_thesis`] (the one place the DEM frame, the slope
//!   plane and the model's thesis frame meet; `_in_slope` names are thesis-frame ones).
//! - [`static_tension`] (Eq. 5.1 as re-derived), [`static_tension_with_arm_weight`] (the same
//!   balance with the arm's weight), [`settle_held_pose`] (Table 5.1's poses in the full
//!   model, every joint held, settled: the simulator's cross-check), [`ledge_climb`] (§5.2).
//! - [`Controllability`]: [`CoulombControllability`] (Eq. 4.41), [`TractionControllability`],
//!   [`QuasiStaticControllability`] (Eq. 4.39–4.40, §4.5.5) for the planner's grid cells.
//! - [`steer_bound_rad`]: the largest bearing of the heading off the tether the wheels' grip
//!   can steer against where the rover cannot stand alone ([`TETHER_COUPLE_SHARE`]).
//! - Chapter 3 wheels: [`largest_surmountable_obstacle_m`], [`steepest_climbable_slope_rad`],
//!   the Bekker grouser model.
//!
//! May depend on: nalgebra, clarabel, serde, num-dual, thiserror — no other axel crate.

mod error;

pub use error::{DynError, FieldValue, Result};

// --- dynamics: rover description, Lagrangian model, constraints, slip, tether, integrator ---
mod rover;
pub use rover::{EARTH_GRAVITY, MIN_TETHER_SPRING_M, MOON_GRAVITY, Rover, TetherSpool};
mod lagrangian;
pub use lagrangian::{Mat7, Model, NQ, Vec7};
mod constraints;
mod frames;
pub use frames::{
    DemVector, SlopePlaneOffset, ThesisVector, direction_in_thesis, heading_in_thesis,
    slope_plane_from_dem, thesis_from_dem,
};
mod held_pose;
mod scenario;
mod simulator;
mod slip;
mod trajectory;
pub use held_pose::{HeldPose, SettledTension, settle_held_pose};
pub use scenario::{Integrator, MotorMode, OverloadPolicy, Scenario, SpoolDrive};
pub use simulator::{
    Evaluation, Event, EventKind, SPOOL_SERVO_S, Simulator, State, TIP_DRAG_SPEED,
};
pub use slip::{
    Candidate, ContactProblem, ContactSolution, SlipState, WheelForces, coulomb_holds,
    coulomb_holds_per_wheel,
};
pub use trajectory::{Trajectory, simulate, simulate_with_progress};

// --- statics: tension prediction, ledge climb, wheels, quasi-static model, controllability ---
mod tension;
pub use tension::{TensionResult, static_tension, static_tension_with_arm_weight};
mod controllability;
pub use controllability::{
    CellQuery, Controllability, CoulombControllability, TractionControllability,
    coulomb_max_tether_angle, coulomb_max_tether_angle_checked,
};
mod coulomb_3d;
pub use coulomb_3d::{
    TetherAtRover, coulomb_3d_holds, coulomb_3d_holds_sin_cos, coulomb_3d_max_tether_angle,
    coulomb_3d_residual, coulomb_3d_residual_sin_cos, coulomb_on_plane_holds,
};
mod steering;
pub use steering::{TETHER_COUPLE_SHARE, bearing_off_line_rad, steer_bound_rad};
mod quasi_static;
pub use quasi_static::{Posture, QuasiStaticControllability, quasi_static_accel};
mod wheel;
pub use wheel::{
    BekkerSoil, WheelGeometry, beta_leave_rad, grouser_force_n, grouser_wheel_climbs,
    largest_surmountable_obstacle_m, smooth_wheel_climbs, static_sinkage_m,
    steepest_climbable_slope_rad,
};
mod ledge;
pub use ledge::{
    LedgeEnd, LedgeParams, LedgePhase, LedgeProfile, LedgeSample, WheelDrive, ledge_climb,
};
