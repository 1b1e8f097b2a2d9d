//! The one error type of `axel-plan`.
//!
//! May touch: std, thiserror, axel-terrain's and axel-dyn's error types, [`crate::model`]'s
//! `Infeasibility`. Add variants here; never panic on user input. axel-geom's errors come in
//! by [`crate::geom_error`] (each to its namesake variant here).

/// Result with [`PlanError`].
pub type Result<T, E = PlanError> = std::result::Result<T, E>;

/// Everything that can go wrong in `axel-plan`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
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
    /// A replanning rover position that is not on the tether already laid (the plan's
    /// descent path from the anchor).
    #[error(
        "the rover at ({x}, {y}) m is {distance_m:.2} m from the plan's descent path (the tether laid so far); at most {tolerance_m:.2} m is accepted"
    )]
    RoverOffTether {
        x: f64,
        y: f64,
        distance_m: f64,
        tolerance_m: f64,
    },
    /// A new obstacle of a replan that lies on the path already driven (where the tether is
    /// laid): the rover drove there, so it cannot be an obstacle it has only now seen.
    #[error(
        "new obstacle {obstacle_id} lies on the path already driven from the anchor to the rover (the tether laid so far)"
    )]
    ObstacleOnLaidTether { obstacle_id: u32 },
    /// A result that cannot be written as JSON.
    #[error("cannot write {what} as JSON: {message}")]
    Serialise { what: &'static str, message: String },
    /// New obstacles given as GeoJSON that cannot be read.
    #[error("malformed GeoJSON obstacles: {what}")]
    GeoJson { what: String },
    /// A point given in the DEM frame that lies off the DEM's grid.
    #[error(
        "{what} at ({x}, {y}) m lies off the DEM (x {:.1} .. {:.1}, y {:.1} .. {:.1} m, DEM frame: x across, y down the rows)",
        extent[0], extent[1], extent[2], extent[3]
    )]
    PointOffDem {
        what: &'static str,
        x: f64,
        y: f64,
        /// `[x_min, x_max, y_min, y_max]` of the grid's cell edges, metres.
        extent: [f64; 4],
    },
    /// A point the rover cannot stand on (an obstacle of either class, or no data).
    #[error("{what} at ({x}, {y}) m is on {by}: the rover cannot stand there")]
    PointBlocked {
        what: &'static str,
        x: f64,
        y: f64,
        by: String,
        /// The obstacle's id in the obstacle map; `None` for a no-data cell.
        obstacle_id: Option<u32>,
    },
    /// The anchor and the goal lie in different free components of the tether-demand band:
    /// tether holes (obstacles that hold a tether, or no-data) wall them apart.
    #[error(
        "the anchor and the goal are separated by tether holes across the band: obstacles {obstacles:?}{}; no tether can pass",
        if *.nodata { " and no-data cells" } else { "" }
    )]
    RegionSeparated {
        /// Ids of the obstacles on the wall between the two (smallest first, at most 32).
        obstacles: Vec<u32>,
        /// Whether no-data cells are part of the wall.
        nodata: bool,
    },
    /// No sleeve admits a round trip; every sleeve's failure is inside.
    #[error("{}", .0.summary())]
    Infeasible(Box<crate::model::Infeasibility>),
    /// The dynamics side failed (rover parameters, controllability test).
    #[error(transparent)]
    Dyn(#[from] axel_dyn::DynError),
    /// The terrain side failed (outlines of the obstacle map).
    #[error(transparent)]
    Terrain(#[from] axel_terrain::TerrainError),
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}
