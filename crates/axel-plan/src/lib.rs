//! Tether-aware motion planning for Axel (thesis §4.5–4.7): the tether holes beside the rover
//! obstacles, the region traced on the grid, its boundary triangulated 2-manifold (BTM), the
//! dual graph, corridors (sleeves best first), shortest homotopic paths (SHP) and intermediate
//! anchors, the anchor reachable-set grids, the passability walk of Fig. 4.8, the descent and
//! ascent with their tensions, and replanning as new obstacles appear.
//!
//! Entry points: [`Planner`] (`new` → `plan` / `sleeves` / `reach_grid` / `replan`) → [`Plan`]
//! or [`PlanError::Infeasible`]; the geometry on its own (axel-geom, re-exported here):
//! [`Region`] → [`Region::triangulate`] → [`Btm`] → [`Btm::sleeves`] → [`Sleeve::shp`] →
//! [`Shp`]; [`Btm::tether_sleeve`] for a slack tether pulled taut; outputs [`plan_png`],
//! [`plan_geojson`], [`sleeve_mesh`], [`geojson`].
//!
//! The modules are a one-way stack of stages, in the order of a planning job (each may use
//! the ones above it in this list, never one below):
//! - [`model`]: the results as data (plan, verdicts, failures) — the leaf;
//! - `error` ([`PlanError`], and axel-geom's errors converted into it);
//! - [`world`]: built once per terrain (terrain, angle limits, tether holes) and the region
//!   traced from it;
//! - [`reach`]: one sleeve's reachable-set grid, the passability walk, deferral;
//! - [`paths`]: grid paths (A*, jump point search), waypoints with the tether's tension;
//! - [`planner`]: parameters, the planner, the loop over sleeves, the round trip, replanning;
//! - [`mission`]: several targets on one rappel (the tether state in the search), campaigns;
//! - [`io`]: pictures, GeoJSON, plan comparison.
//!
//! Depends on: axel-geom (planar geometry and topology), axel-terrain, axel-dyn, rayon, png,
//! tiny-skia, ab_glyph, dejavu, base64, serde, serde_json — no crate above it (a test checks the workspace's dependency
//! directions).

mod error;
mod geom_error;
pub mod io;
pub mod mission;
pub mod model;
pub mod paths;
pub mod planner;
pub mod reach;
#[cfg(test)]
mod test_rng;
pub mod world;

pub use axel_geom::{
    Anchor, Btm, Corridor, Corridors, GeomError, HoleInsertion, LastVertexFilter, NO_TRIANGLE,
    Region, RegionOptions, RegionReport, SearchStatus, SegmentFilter, Shp, ShpEdge, Side, Sleeve,
    SleeveSearch, SleeveSearchOptions,
};
pub use error::{FieldValue, PlanError, Result};
pub use io::{DemProvenance, PROVENANCE_KEY, Provenance, file_sha256, heights_sha256};
pub use io::{
    FiguresWritten, GeoJsonObstacle, PlanFigureBase, PlanScene, ReportInput, detection_png,
    detection_svg, geojson, mission_geojson, mission_png, mission_svg, obstacles_from_geojson,
    plan_geojson, plan_html, plan_png, plan_scene, plan_scene_named, png_bytes, profile_png,
    profile_svg, scene_png, scene_svg, sleeve_mesh, svg_string, write_detection_figure,
    write_mission_figures, write_plan_figures, write_plan_png, write_png,
};
pub use mission::{
    Campaign, CampaignParams, Mission, MissionCheck, MissionCost, MissionOrder, MissionParams,
    check_mission,
};
pub use model::{
    Failure, Infeasibility, Plan, PlanAnchor, PlanTimings, ReachRaster, ReachSummary,
    SleeveVerdict, Waypoint, snag_risk,
};
pub use paths::{PathCost, capstan_factor, predicted_tension, tether_turning_rad};
pub use planner::{
    BtmUpdate, BuildTimings, ControllabilityChoice, DEFAULT_MIN_DISTINCTNESS_M,
    DEFAULT_TETHER_LENGTH_M, NewObstacle, PlanParams, Planner, Replan, ReplanMode, ReplanTimings,
    SleeveSet, Stage, check_point_in_dem,
};
pub use reach::ReachGrid;
pub use world::{
    AngleLimits, DEFAULT_SNAG_HEIGHT_M, HoleCounts, HoleGrid, NODATA_HOLE, RegionFromObstacles,
    Terrain, TetherHoles, traced_region, traced_region_on,
};
