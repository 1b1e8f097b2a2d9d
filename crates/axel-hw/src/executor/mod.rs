//! The plan executor: what it follows ([`plan_input`]: a leg of a planner's plan, or the
//! executor's own JSON, and the situation at its start), what it drives ([`rover_io`]: the
//! [`RoverIo`] trait that the simulated rover and the master on a real bus implement) and
//! the following itself ([`follow`]: pure pursuit, the tension loop's set-points, wraps and
//! unwraps, the reports); a planner's mission as the segments to follow one after the other
//! ([`mission_input`]).
//!
//! May touch: its submodules only (nothing of `sim` or `realtime`: they implement
//! [`RoverIo`] and call it).

pub mod follow;
pub mod mission_input;
pub mod plan_input;
pub mod rover_io;

pub use follow::{
    ACCEL_MAX, ARRIVAL_M, CROSS_TRACK_BOUND_M, LOOKAHEAD_M, WaypointReport, YAW_RATE_MAX, execute,
    execute_with,
};
pub use mission_input::{MissionInput, Segment, SegmentKind};
pub use plan_input::{
    ChainAnchor, Leg, MIN_START_TETHER_M, PlanInput, PlantSetup, Selection, Waypoint, plant_setup,
};
pub use rover_io::{AnchorReport, Pose, RoverIo};
