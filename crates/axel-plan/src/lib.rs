//! Tether-aware motion planning for Axel (thesis §4.5–4.7): the tether holes beside the rover
//! obstacles, the region traced on the grid, its boundary triangulated 2-manifold (BTM), the
//! dual graph, corridors (sleeves best first), shortest homotopic paths (SHP) and intermediate
//! anchors, the anchor reachable-set grids, the passability walk of Fig. 4.8, the descent and
//! ascent with their tensions, and replanning as new obstacles appear.
//!
//! Entry points: [`Planner`] (`new` → `plan` / `sleeves` / `reach_grid` / `replan`) → [`Plan`]
//! or [`PlanError::Infeasible`]; the geometry on its own: [`Region`] → [`Region::triangulate`]
//! → [`Btm`] → [`Btm::sleeves`] → [`Sleeve::shp`] → [`Shp`]; [`Btm::tether_sleeve`] for a slack
//! tether pulled taut; outputs [`plan_png`], [`plan_geojson`], [`sleeve_mesh`], [`geojson`].
//!
//! Depends on: axel-terrain, axel-dyn, robust (exact predicates), rayon, png, font8x8,
//! serde_json — no crate above it.

mod btm;
mod btm_update;
mod canvas;
mod corridor;
mod deferral;
mod error;
mod free_region;
mod funnel;
mod geom;
mod gridpath;
mod holes;
mod jump_point;
mod obstacles;
mod output;
mod passability;
mod plan;
mod plan_geojson;
mod plan_png;
mod planner;
mod reach;
mod region;
mod replan;
mod replan_geojson;
mod sleeve;
mod spmap;
mod tension;

pub use btm::{Btm, NO_TRIANGLE};
pub use btm_update::HoleInsertion;
pub use corridor::{Corridor, Corridors};
pub use error::{FieldValue, PlanError, Result};
pub use free_region::{HoleGrid, traced_region, traced_region_on};
pub use gridpath::PathCost;
pub use holes::{DEFAULT_SNAG_HEIGHT_M, HoleCounts, NODATA_HOLE, TetherHoles};
pub use output::{geojson, png_bytes, sleeve_mesh, write_png};
pub use passability::Failure;
pub use plan::{
    Infeasibility, Plan, PlanAnchor, PlanTimings, ReachRaster, ReachSummary, SleeveVerdict,
    Waypoint, snag_risk,
};
pub use plan_geojson::plan_geojson;
pub use plan_png::{plan_png, write_plan_png};
pub use planner::{
    ControllabilityChoice, DEFAULT_MIN_DISTINCTNESS_M, DEFAULT_TETHER_LENGTH_M, PlanParams,
    Planner, SleeveSet, Stage, check_point_in_dem,
};
pub use reach::{AngleLimits, ReachGrid, Terrain};
pub use region::{Region, RegionOptions, RegionReport};
pub use replan::{BtmUpdate, NewObstacle, Replan, ReplanMode, ReplanTimings};
pub use replan_geojson::{GeoJsonObstacle, obstacles_from_geojson};
pub use sleeve::{
    Anchor, LastVertexFilter, SearchStatus, SegmentFilter, Shp, ShpEdge, Side, Sleeve,
    SleeveSearch, SleeveSearchOptions,
};
pub use tension::{capstan_factor, predicted_tension, tether_turning_rad};
