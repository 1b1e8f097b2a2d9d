//! What goes in and out as files: the plan's pictures (Fig. 4.20-like map, the profile along
//! the path) as PNG and SVG, the plan report (`plan.html`), the plan's GeoJSON, the sleeves'
//! mesh, GeoJSON and picture (Fig. 4.19-like), a mission's picture, the detection picture
//! (Fig. 4.16-like), new obstacles read from GeoJSON, two plans compared by their JSON, and
//! what made a plan (`provenance`). The top of axel-plan's stack. Every picture takes its
//! colours from [`palette`].
//!
//! May touch: every stage below it (read only), axel-terrain's `MapFrame` and obstacle map,
//! tiny-skia, ab_glyph, dejavu, png, base64, serde_json, the files named by the caller.

mod chart;
mod detect_png;
mod figure;
mod mission_geojson;
mod mission_png;
mod output;
pub mod palette;
mod pixel_cells;
mod plan_files;
mod plan_geojson;
mod plan_json;
mod plan_png;
mod profile;
mod provenance;
mod rank_select;
mod replan_geojson;
mod report_data;
mod report_html;
mod shown_frame;
mod union;

pub use detect_png::{detection_png, detection_svg, write_detection_figure};
pub use mission_geojson::mission_geojson;
pub use mission_png::{mission_png, mission_svg, write_mission_figures};
pub use output::{geojson, png_bytes, sleeve_mesh, svg_string, write_png};
pub use plan_files::{
    FiguresWritten, PlanFigureBase, plan_png, plan_scene, plan_scene_named, write_plan_figures,
    write_plan_png,
};
pub use plan_geojson::plan_geojson;
pub use plan_png::{PlanScene, scene_png, scene_svg};
pub use profile::{PANELS, Panel, distances, leg_series, profile_png, profile_svg};
pub use provenance::{DemProvenance, PROVENANCE_KEY, Provenance, file_sha256, heights_sha256};
pub use replan_geojson::{GeoJsonObstacle, obstacles_from_geojson};
pub use report_html::{ReportInput, VIEWER_JS, plan_html};
pub use shown_frame::ShownFrame;
