//! What is built once per terrain and read by every plan on it: the terrain (heights, row
//! slopes, rover obstacles, local planes, the tether surface), the controllable tether angles
//! (per cell and per row), the tether holes; and the
//! region of a planning job traced from them (or from an obstacle map).
//!
//! May touch: axel-terrain, axel-dyn (the controllability test), axel-geom (the region
//! polygon), `crate::error`.

mod angle_limits;
mod free_region;
mod holes;
mod obstacles;
mod terrain;
mod tether3d;

pub use angle_limits::AngleLimits;
pub(crate) use free_region::band_rows;
pub use free_region::{HoleGrid, traced_region, traced_region_on};
pub use holes::{DEFAULT_SNAG_HEIGHT_M, HoleCounts, NODATA_HOLE, TetherHoles};
pub use obstacles::RegionFromObstacles;
pub use terrain::Terrain;
pub(crate) use terrain::cell_of;
pub use tether3d::{LocalFrame, TetherAtCell, TetherSurface};
