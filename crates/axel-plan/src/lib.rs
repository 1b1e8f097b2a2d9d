//! Tether-aware motion planning for Axel (thesis §4.5): the tether-demand region, its boundary
//! triangulated 2-manifold (BTM), the dual graph, sleeves, shortest homotopic paths (SHP) and
//! intermediate anchors. The anchor reachable-set grids and the ascent/descent planner will
//! live here too; they are not built yet.
//!
//! Entry points: [`Region`] → [`Region::triangulate`] → [`Btm`] → [`Btm::sleeves`] (best first)
//! → [`Sleeve::shp`] → [`Shp`] with its [`Anchor`]s and [`ShpEdge`]s; [`Btm::tether_sleeve`] for
//! a slack tether pulled taut; output helpers [`sleeve_mesh`], [`geojson`], [`png_bytes`],
//! [`write_png`]; [`Region::from_obstacles`] takes the region from axel-terrain's obstacle map.
//!
//! Depends on: axel-terrain, robust (exact predicates), serde_json, png. The design also lets it
//! use axel-dyn, parry2d and rayon (for the reachable-set planner) — no crate above it.

mod btm;
mod btm_update;
mod canvas;
mod corridor;
mod error;
mod free_region;
mod funnel;
mod geom;
mod gridpath;
mod holes;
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
pub use error::{PlanError, Result};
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
