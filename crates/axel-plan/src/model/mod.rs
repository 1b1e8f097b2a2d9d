//! The planner's results as plain data: the plan, the verdicts on rejected sleeves and the
//! failures. The leaf of axel-plan's stack: nothing here reaches into another stage.
//!
//! May touch: axel-geom's data types (`Side`, `SearchStatus`), serde.

mod failure;
mod plan;
mod verdict;

pub use failure::Failure;
pub use plan::{Plan, PlanAnchor, PlanTimings, ReachRaster, ReachSummary, Waypoint, snag_risk};
pub use verdict::{Infeasibility, SleeveVerdict};
