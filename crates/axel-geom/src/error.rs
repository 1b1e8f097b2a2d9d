//! The one error type of `axel-geom`: what the planar geometry refuses (bad parameters,
//! unusable polygons, points or tethers outside the region, touching holes).
//!
//! Each variant has a namesake with the same fields and message in axel-plan's `PlanError`,
//! which converts every `GeomError` into it (`From<GeomError> for PlanError`).
//!
//! May touch: std, thiserror. Add variants here; never panic on user input.

/// Result with [`GeomError`].
pub type Result<T, E = GeomError> = std::result::Result<T, E>;

/// Everything that can go wrong in `axel-geom`.
/// Not `#[non_exhaustive]`: axel-plan converts it variant by variant, exhaustively, so a new
/// variant must be given its namesake there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeomError {
    /// A parameter outside its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A polygon of the region that is not usable (too few vertices, not finite, zero area,
    /// self-intersecting).
    #[error("invalid polygon {which}: {reason}")]
    InvalidPolygon { which: String, reason: &'static str },
    /// The triangulation met geometry it cannot handle (overlapping or touching rings).
    #[error("invalid geometry for the triangulation: {what}")]
    InvalidGeometry { what: &'static str },
    /// A point (anchor, goal, tether vertex) outside the region or inside an obstacle.
    #[error("{what} at ({x}, {y}) m is outside the region or inside an obstacle")]
    PointOutsideRegion { what: &'static str, x: f64, y: f64 },
    /// A tether polyline that leaves the region or crosses an obstacle.
    #[error("tether polyline segment {segment} leaves the region or crosses an obstacle")]
    TetherLeavesRegion { segment: usize },
    /// A tether polyline that winds around an obstacle: its homotopy class has no sleeve.
    #[error(
        "tether polyline winds around an obstacle (its reduced dual walk revisits triangle {triangle})"
    )]
    TetherWindsAround { triangle: u32 },
    /// An obstacle that cuts the region in two across its whole width.
    #[error("obstacle {hole} splits the region; no tether can pass it")]
    ObstacleSplitsRegion { hole: usize },
    /// A hole inserted into an existing BTM ([`crate::Btm::insert_holes`]) that touches or
    /// overlaps an obstacle already there, another new hole, or the region's border.
    #[error("new hole {hole} touches or overlaps {by}")]
    HoleTouches {
        /// Index of the new hole in the list given.
        hole: usize,
        /// What it touches: "obstacle 12", "hole 3", "new hole 0", "the region's border".
        by: String,
    },
}
