//! Missions (beyond the thesis, issue 22): one rappel from an anchor visiting several science
//! targets and back, the tether's state part of the search; the independent re-check of a
//! tour; campaigns of rappels when one cannot serve every target.
//!
//! - [`params`]: [`MissionParams`] (order, cost, speed, dwell, retreat allowed, exact limit);
//! - [`legs`]: the mission's region, the tether state at a target, one leg's choices (the
//!   replan's continue and retreat, reused);
//! - [`order`]: [`crate::Planner::mission`] — the order, exact by dynamic programming over
//!   subsets with the tether state, the greedy heuristic beyond, or as given;
//! - `assemble`: the [`Mission`] and its figures from the legs chosen;
//! - [`check`]: [`check_mission`], every tour re-checked from its own data;
//! - [`campaign`]: [`crate::Planner::campaign`], targets grouped into rappels;
//! - [`model`]: the results as data.
//!
//! May touch: [`crate::planner`] (the plan loop, the replan's leg searches), [`crate::world`],
//! [`crate::reach`] (the re-check's grids and walks), [`crate::model`], axel-geom.

mod assemble;
pub mod campaign;
pub mod check;
pub mod legs;
pub mod model;
pub mod order;
pub mod params;

pub use campaign::{Campaign, CampaignBoundary, CampaignParams, Rappel};
pub use check::{MissionCheck, check_mission};
pub use legs::{LegOption, LegOptions, MissionRegion, TetherState};
pub use model::{
    Mission, MissionLeg, MissionSearch, MissionTotals, MissionWarning, MissionWrap, TargetReport,
    Unvisited, UnvisitedReason,
};
pub use order::MAX_TARGETS;
pub use params::{MissionCost, MissionOrder, MissionParams, Retreat};
