//! The picture of a plan from the planner that made it: the planner's terrain, obstacles and
//! parameters as the [`PlanScene`], as PNG bytes or a file.
//!
//! Entry points: [`plan_png`], [`write_plan_png`]. May touch: [`super::plan_png`],
//! [`crate::planner`]'s `Planner` (read only), the file named by the caller.

use super::plan_png::{PlanScene, scene_png};
use crate::error::{PlanError, Result};
use crate::model::Plan;
use crate::planner::Planner;

/// What [`plan_png`] draws of `planner`.
pub fn plan_scene(planner: &Planner) -> PlanScene<'_> {
    PlanScene {
        terrain: planner.terrain(),
        obstacles: planner.obstacles(),
        controllability: planner.params().controllability,
        tether_length_m: planner.params().tether_length_m,
    }
}

/// The picture of `plan` made by `planner`, PNG bytes; `px_per_m` pixels per metre (default:
/// the plot's longer side 1800 px).
pub fn plan_png(planner: &Planner, plan: &Plan, px_per_m: Option<f64>) -> Result<Vec<u8>> {
    scene_png(&plan_scene(planner), plan, px_per_m)
}

/// Writes [`plan_png`] to `path`.
pub fn write_plan_png(
    path: &std::path::Path,
    planner: &Planner,
    plan: &Plan,
    px_per_m: Option<f64>,
) -> Result<()> {
    let bytes = plan_png(planner, plan, px_per_m)?;
    std::fs::write(path, bytes).map_err(|source| PlanError::Io {
        path: path.display().to_string(),
        source,
    })
}
