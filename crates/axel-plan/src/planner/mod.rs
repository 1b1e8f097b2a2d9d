//! The extreme-terrain planner (Definition 4.5, the algorithm of Fig. 4.8): from a DEM to a
//! round trip, and replanning on the way down. One entry point for the CLI, Python and the
//! benches.
//!
//! - [`params`]: every parameter and the controllability test they choose;
//! - [`build`]: the planner over one terrain, built once ([`crate::world`]'s parts), and the
//!   checks of the points a user gives;
//! - [`search`]: the region, its BTM and the sleeve search with the planner's filters;
//! - [`goal`]: what an SHP alone proves at the goal;
//! - [`sleeve_loop`]: the loop over sleeves (reachable-set grid, passability walk), `plan`,
//!   `sleeves`;
//! - [`round_trip`]: descent, ascent, waypoints and the [`crate::Plan`] of a sleeve that passed;
//! - [`replan`]: new obstacles seen on the descent;
//! - `memo`: what a planner keeps from its last plan (the region's BTM, the chosen grid).
//!
//! May touch: every stage below it ([`crate::world`], [`crate::reach`], [`crate::paths`],
//! [`crate::model`]), axel-geom, axel-terrain, axel-dyn.

pub mod build;
pub mod goal;
pub(crate) mod memo;
pub mod params;
pub mod replan;
pub mod round_trip;
pub mod search;
pub mod sleeve_loop;

pub use build::{BuildTimings, Planner, check_point_in_dem};
pub use params::{
    ControllabilityChoice, DEFAULT_MIN_DISTINCTNESS_M, DEFAULT_TETHER_LENGTH_M, PlanParams,
};
pub use replan::{BtmUpdate, NewObstacle, Replan, ReplanMode, ReplanTimings};
pub use sleeve_loop::{SleeveSet, Stage};
