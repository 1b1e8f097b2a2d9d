//! A planner's errors about one point (off the DEM, on an obstacle or no data, outside the
//! region, the rover off its tether) as people read them: the point in the DEM's shown frame
//! (a georeferenced DEM's easting and northing, as `--anchor-map` took it; the DEM frame
//! otherwise), not the DEM frame's metres the library's message carries ("goal at (400230,
//! -4998580) m" for a goal typed as 400230,4998580).
//!
//! May touch: axel-plan's `ShownFrame` and `PlanError` (formatting only).

use axel_plan::PlanError;
use axel_plan::io::ShownFrame;
use axel_terrain::Dem;

/// `e` as an error whose message shows its point in `dem`'s shown frame; other errors
/// unchanged.
pub fn shown(dem: &Dem, e: PlanError) -> anyhow::Error {
    let frame = ShownFrame::of(dem);
    if frame.map().is_some() && e.point_and_rest().is_some() {
        anyhow::anyhow!(frame.error_message(&e))
    } else {
        anyhow::Error::new(e)
    }
}
