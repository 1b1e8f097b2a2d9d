//! What goes in and out as files: the plan's picture (Fig. 4.20-like) and GeoJSON, the
//! sleeves' mesh, GeoJSON and picture (Fig. 4.19-like), new obstacles read from GeoJSON, and
//! two plans compared by their JSON. The top of axel-plan's stack.
//!
//! May touch: every stage below it (read only), axel-terrain's `MapFrame` and obstacle map,
//! png, font8x8, serde_json, the files named by the caller.

mod canvas;
mod mission_geojson;
mod mission_png;
mod output;
mod plan_files;
mod plan_geojson;
mod plan_json;
mod plan_png;
mod replan_geojson;

pub use mission_geojson::mission_geojson;
pub use mission_png::mission_png;
pub use output::{geojson, png_bytes, sleeve_mesh, write_png};
pub use plan_files::{plan_png, plan_scene, write_plan_png};
pub use plan_geojson::plan_geojson;
pub use plan_png::{PlanScene, scene_png};
pub use replan_geojson::{GeoJsonObstacle, obstacles_from_geojson};
