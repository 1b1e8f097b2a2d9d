//! The plan executor: what it follows ([`plan_input`]: a leg of a planner's plan, or the
//! executor's own JSON, and the plant set up as the plan has it) and the following itself
//! ([`follow`]: pure pursuit, the tension loop's set-points, wraps and unwraps, the reports).
//!
//! May touch: its submodules only.

pub mod follow;
pub mod plan_input;

pub use follow::{
    ACCEL_MAX, ARRIVAL_M, CROSS_TRACK_BOUND_M, LOOKAHEAD_M, WaypointReport, YAW_RATE_MAX, execute,
    execute_with, rover_to_follow,
};
pub use plan_input::{Leg, MIN_START_TETHER_M, PlanInput, Waypoint, plant_setup};
