//! Sloped-terrain obstacle detection (thesis §4.4, §4.7; Definitions 4.2–4.4, Fig. 4.5,
//! 4.16): compatible points, obstacles as their connected groups, interiors filled, classes
//! positive or negative, outlines for the planner.
//!
//! Entry points: [`detect_obstacles`] (DEM + [`TerrainModel`] + [`DetectionParams`] →
//! [`ObstacleMap`]; [`detect_obstacles_with`] with a progress/cancel hook),
//! [`sloped_compatible`] (Definition 4.4 for one pair), [`ObstacleMap::outlines`] (simple
//! CCW polygons), and the outputs [`obstacles_geojson`], [`write_obstacles_png`],
//! [`write_labels`];
//! [`detect_obstacles_streaming`] does the same band by band from a [`RowSource`] (a file
//! read by bands), with the same results bit for bit (see `stream`).
//!
//! What is computed, in order:
//! 1. Compatible pairs (Definition 4.4). A pair (p1, p2) is tested against the plane of p1's
//!    row: slope α of that row from the [`TerrainModel`], as the thesis's "plane that goes
//!    through p1 at angle α". Because rows differ in α the directed test is not symmetric; a
//!    pair is compatible when either direction passes, which makes the relation symmetric.
//!    No-data cells are never compatible.
//!    On ground that also slopes across the rows (β), the plane is tilted against the row
//!    plane by γ, tan γ = tan β cos α: no clean-plane pair is compatible while γ < θ_max
//!    (β < 44.1° on a 30° wall at θ_max = 40°), so cross slopes the rover can stand on give
//!    no false obstacles, and a 1 m box on them is found (`cross_slope_tests`). Past that
//!    edge the row plane sees the whole plane as obstacle; such ground is steeper than θ_max
//!    in truth, where the rover cannot go anyway.
//! 2. The obstacle mask: both ends of every compatible pair and the 4-connected digital
//!    segment between them (the pair's face spans the cells between), so that Definition
//!    4.3's chains are connected on the grid.
//! 3. Diagonal contacts bridged (a 2 × 2 checkerboard made solid): obstacles that touch at
//!    a corner, or one obstacle touching itself, are MERGED, never kept apart, so every
//!    outline is a simple polygon without pinch points.
//! 4. Interiors filled (Fig. 4.5d): free cells that cannot reach the DEM border through
//!    4-connected free cells join the obstacle around them; obstacles nested inside another
//!    obstacle's ring join it. No-data cells count as free for this flood (a no-data hole
//!    inside a ring is enclosed; one touching the border is open) but are never labelled:
//!    an enclosed no-data cell lies inside its obstacle's outline with label 0.
//! 5. Groups: 8-connected components of the filled mask (= obstacle groups of Fig. 4.16),
//!    ids 1, 2, … in raster order of the first cell; every chain of Definition 4.3 lies in
//!    one group, and groups that touch are one.
//! 6. Classes (§4.7): positive when the ring of points around the obstacle lies lower than
//!    its points, heights above the local plane (see `classify`).
//!
//! Every step is exact and ordered (integer grids, raster-order sums), so the result does not
//! depend on the number of threads.
//!
//! May touch: the [`Dem`] and [`TerrainModel`] (read only); files only in the output
//! functions.

mod classify;
mod compat;
mod export;
mod grid;
mod outline;
mod region;
mod row_cache;
mod step_bound;
mod stream;

#[cfg(test)]
mod cross_slope_tests;
#[cfg(test)]
mod reference_tests;
#[cfg(test)]
mod stream_tests;

use serde::{Deserialize, Serialize};

use crate::error::{Result, TerrainError};
use crate::progress::{Progress, ProgressHook};
use crate::{Dem, MapFrame, TerrainModel};

pub use compat::sloped_compatible;
pub use export::{
    obstacles_geojson, obstacles_geojson_in_rows, obstacles_geojson_value, obstacles_png,
    write_labels, write_obstacles_geojson, write_obstacles_png,
};
pub use stream::{
    DemRows, LabelSink, MemoryFit, NoLabels, RowSource, StreamOptions, StreamedObstacles,
    detect_obstacles_streaming, detect_obstacles_streaming_to, detect_obstacles_streaming_to_with,
    detect_obstacles_streaming_with,
};

/// Parameters of sloped-terrain compatibility (Definition 4.4): H_min, H_max, θ_max.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DetectionParams {
    /// H_min: the largest obstacle the rover surmounts, m (thesis: 0.1 m).
    pub h_min_m: f64,
    /// H_max: the search limit on the height difference, m (thesis: 3 m).
    pub h_max_m: f64,
    /// θ_max: the steepest slope the rover climbs, rad (thesis: 40°).
    pub theta_max_rad: f64,
}

impl Default for DetectionParams {
    /// The thesis's values for Axel (§4.4): H_min = 0.1 m, H_max = 3 m, θ_max = 40°.
    fn default() -> Self {
        Self {
            h_min_m: Self::THESIS_H_MIN_M,
            h_max_m: Self::THESIS_H_MAX_M,
            theta_max_rad: Self::THESIS_THETA_MAX_DEG.to_radians(),
        }
    }
}

impl DetectionParams {
    /// H_min used in the thesis (§4.4), m.
    pub const THESIS_H_MIN_M: f64 = 0.1;
    /// H_max used in the thesis (§4.4), m.
    pub const THESIS_H_MAX_M: f64 = 3.0;
    /// θ_max used in the thesis (§4.4), degrees.
    pub const THESIS_THETA_MAX_DEG: f64 = 40.0;

    /// Checked parameters: 0 ≤ H_min < H_max, both finite, 0 < θ_max < π/2.
    pub fn new(h_min_m: f64, h_max_m: f64, theta_max_rad: f64) -> Result<Self> {
        let p = Self {
            h_min_m,
            h_max_m,
            theta_max_rad,
        };
        p.validate()?;
        Ok(p)
    }

    /// Parameters from the rover's capabilities (§4.4: "H_min is the maximum obstacle size
    /// that the rover can successfully traverse, θ_max is the maximum slope the rover can
    /// climb"), with the search limit H_max chosen by the caller.
    pub fn from_rover_limits(
        largest_obstacle_m: f64,
        steepest_slope_rad: f64,
        h_max_m: f64,
    ) -> Result<Self> {
        Self::new(largest_obstacle_m, h_max_m, steepest_slope_rad)
    }

    /// Errors unless 0 ≤ H_min < H_max (finite) and 0 < θ_max < π/2.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(TerrainError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.h_min_m.is_finite() && self.h_min_m >= 0.0) {
            return bad("h_min_m", self.h_min_m, "must be finite and >= 0");
        }
        if !(self.h_max_m.is_finite() && self.h_max_m > self.h_min_m) {
            return bad(
                "h_max_m",
                self.h_max_m,
                "must be finite and greater than h_min_m",
            );
        }
        if !(self.theta_max_rad > 0.0 && self.theta_max_rad < std::f64::consts::FRAC_PI_2) {
            return bad(
                "theta_max_rad",
                self.theta_max_rad,
                "must lie strictly between 0 and pi/2",
            );
        }
        Ok(())
    }
}

/// Positive obstacles rise above the ground plane and ensnare the tether; negative ones are
/// holes below it (§4.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleClass {
    /// The ring of points around it is lower than its points.
    Positive,
    /// The ring of points around it is not lower than its points.
    Negative,
}

impl ObstacleClass {
    /// "positive" or "negative".
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Positive => "positive",
            Self::Negative => "negative",
        }
    }
}

/// The bounding box of an obstacle's region: cells (inclusive) and metres (cell edges).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellBox {
    /// First column.
    pub col_min: usize,
    /// Last column (inclusive).
    pub col_max: usize,
    /// First row.
    pub row_min: usize,
    /// Last row (inclusive).
    pub row_max: usize,
    /// Left edge, m.
    pub x_min_m: f64,
    /// Right edge, m.
    pub x_max_m: f64,
    /// Top (up-slope) edge, m.
    pub y_min_m: f64,
    /// Bottom (down-slope) edge, m.
    pub y_max_m: f64,
}

/// One obstacle group (Definition 4.3, filled as in Fig. 4.5d) and its statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Label in the grid, 1, 2, … in raster order of the first cell.
    pub id: u32,
    /// Positive or negative (§4.7).
    pub class: ObstacleClass,
    /// Labelled cells (cells with data).
    pub cells: usize,
    /// Cells with data in the ring around it.
    pub ring_cells: usize,
    /// Bounding box of the region.
    pub bbox: CellBox,
    /// Mean position of the labelled cells' centres, [x, y] m.
    pub centroid_m: [f64; 2],
    /// Mean height of its points above the local plane minus that of the ring, m (signed).
    pub mean_above_ring_m: f64,
    /// Extreme height above the ring's mean level on the local plane, m: the highest point
    /// of a positive obstacle (> 0), the deepest of a negative one (≤ 0).
    pub peak_above_plane_m: f64,
}

/// Counts gathered while detecting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DetectionStats {
    /// Compatible pairs (unordered).
    pub compatible_pairs: usize,
    /// Points that belong to at least one compatible pair.
    pub compatible_points: usize,
    /// Cells on the segments joining pairs, not themselves in a pair.
    pub segment_cells: usize,
    /// Cells added to bridge diagonal contacts.
    pub bridged_cells: usize,
    /// Enclosed cells added by the fill (no-data included).
    pub filled_cells: usize,
    /// Definition 4.3 obstacles: connected components of the compatible-pair graph
    /// (chains of compatible pairs), before segments, bridging and the fill merge touching
    /// ones into the obstacle groups of Fig. 4.16. Not the same count as the groups.
    pub pair_components: usize,
}

/// The result of [`detect_obstacles`]: the label grid, the obstacle table, the regions.
#[derive(Debug, Clone)]
pub struct ObstacleMap {
    width: usize,
    height: usize,
    origin_m: [f64; 2],
    cell_m: [f64; 2],
    params: DetectionParams,
    labels: Vec<u32>,
    obstacles: Vec<Obstacle>,
    regions: region::Regions,
    stats: DetectionStats,
    map: MapFrame,
}

/// A polygon around one obstacle, for the planner's triangulation.
///
/// Vertices in metres, [x, y] in the design frame (x across the slope, y down it),
/// counter-clockwise in that frame's coordinates: the shoelace area
/// ½ Σ (x_i y_{i+1} − x_{i+1} y_i) is positive and the obstacle lies to the left of each edge,
/// "left" of direction (dx, dy) being (−dy, dx). Drawn with y pointing down the page (crest
/// at the top, as in Fig. 4.16) the ring therefore appears clockwise. The ring is not closed
/// (the first vertex is not repeated), simple, with no two consecutive edges collinear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outline {
    /// Id of the obstacle it surrounds.
    pub obstacle_id: u32,
    /// Class of that obstacle.
    pub class: ObstacleClass,
    /// Vertices, CCW, not closed.
    pub vertices: Vec<[f64; 2]>,
}

/// Detects and classifies the obstacles of `dem` on the planes of `model` (Definitions
/// 4.3–4.4, §4.7): compatible pairs, groups, fill, classes.
pub fn detect_obstacles(
    dem: &Dem,
    model: &TerrainModel,
    params: &DetectionParams,
) -> Result<ObstacleMap> {
    detect_obstacles_with(dem, model, params, None)
}

/// [`detect_obstacles`] reporting to `progress` (see [`ProgressHook`]): one unit per band of
/// 96 rows of the pair scan (the bulk of the work), then one each for bridging, grouping and
/// labelling with the obstacle table; a `Break` from the hook stops it with
/// [`TerrainError::Cancelled`]. The map is the same with or without a hook.
pub fn detect_obstacles_with(
    dem: &Dem,
    model: &TerrainModel,
    params: &DetectionParams,
    progress: Option<ProgressHook<'_>>,
) -> Result<ObstacleMap> {
    params.validate()?;
    if model.planes().len() != dem.height() {
        return Err(TerrainError::ModelMismatch {
            dem_rows: dem.height(),
            model_rows: model.planes().len(),
        });
    }
    let slopes: Vec<f64> = model.planes().iter().map(|p| p.slope_rad).collect();
    let units = dem.height().div_ceil(compat::BAND_ROWS) + 3;
    detect_core(
        dem,
        &slopes,
        params,
        &Progress::new(progress, units, "obstacle detection"),
    )
}

/// [`detect_obstacles`] with one slope per row given directly.
#[cfg(test)]
pub(crate) fn detect_with_slopes(
    dem: &Dem,
    slopes: &[f64],
    params: &DetectionParams,
) -> Result<ObstacleMap> {
    detect_core(dem, slopes, params, &Progress::none())
}

/// The detection itself, reporting to `progress` and stopping when it does.
fn detect_core(
    dem: &Dem,
    slopes: &[f64],
    params: &DetectionParams,
    progress: &Progress<'_>,
) -> Result<ObstacleMap> {
    params.validate()?;
    if slopes.len() != dem.height() {
        return Err(TerrainError::ModelMismatch {
            dem_rows: dem.height(),
            model_rows: slopes.len(),
        });
    }
    check_slopes(slopes)?;
    let (w, h) = (dem.width(), dem.height());
    let scan = compat::scan(dem, slopes, params, progress)?;
    let mut mask = scan.mask;
    let bridged = region::bridge_diagonals(&mut mask, w, h);
    progress.advance(1);
    progress.check()?;
    let regions = region::Regions::from_mask(&mask, w, h);
    drop(mask);
    progress.advance(1);
    progress.check()?;
    let mut labels = vec![0u32; w * h];
    regions.write_labels(&mut labels, dem.nodata_mask());
    let obstacles = classify::describe(dem, slopes, &regions);
    progress.advance(1);
    progress.check()?;
    let stats = DetectionStats {
        compatible_pairs: scan.pairs,
        compatible_points: scan.endpoints,
        segment_cells: scan.marked - scan.endpoints,
        bridged_cells: bridged,
        filled_cells: regions.filled_cells,
        pair_components: scan.components,
    };
    Ok(ObstacleMap {
        width: w,
        height: h,
        origin_m: dem.origin_m(),
        cell_m: [dem.cell_x_m(), dem.cell_y_m()],
        params: *params,
        labels,
        obstacles,
        regions,
        stats,
        map: *dem.map_frame(),
    })
}

/// Errors unless every row's slope is finite and within (−π/2, π/2).
fn check_slopes(slopes: &[f64]) -> Result<()> {
    match slopes
        .iter()
        .find(|a| !(a.is_finite() && a.abs() < std::f64::consts::FRAC_PI_2))
    {
        Some(&a) => Err(TerrainError::InvalidParameter {
            name: "slope_rad",
            value: a,
            reason: "every row's slope must be finite and within (-pi/2, pi/2)",
        }),
        None => Ok(()),
    }
}

impl ObstacleMap {
    /// Columns of the label grid (the DEM's).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows of the label grid (the DEM's).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Centre of cell (0, 0), [x, y] m (as [`Dem::origin_m`]).
    pub fn origin_m(&self) -> [f64; 2] {
        self.origin_m
    }

    /// Cell size [x, y], m.
    pub fn cell_m(&self) -> [f64; 2] {
        self.cell_m
    }

    /// The grid's extent to the cell edges, [x_min, x_max, y_min, y_max] m (the origin is
    /// the centre of cell (0, 0), so the extent starts half a cell before it).
    pub fn extent_m(&self) -> [f64; 4] {
        let [ox, oy] = self.origin_m;
        let [cx, cy] = self.cell_m;
        [
            ox - 0.5 * cx,
            ox + (self.width as f64 - 0.5) * cx,
            oy - 0.5 * cy,
            oy + (self.height as f64 - 0.5) * cy,
        ]
    }

    /// The parameters used.
    pub fn params(&self) -> &DetectionParams {
        &self.params
    }

    /// Label per cell, row-major: 0 obstacle-free (or no data), else the obstacle id.
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// The label grid, moved out (for zero-copy hand-off).
    pub fn into_labels(self) -> Vec<u32> {
        self.labels
    }

    /// Label of cell (col, row), `None` outside the grid.
    pub fn label(&self, col: usize, row: usize) -> Option<u32> {
        (col < self.width && row < self.height).then(|| self.labels[row * self.width + col])
    }

    /// Every obstacle, in id order (`obstacles()[k].id == k + 1`).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The obstacle with label `id`.
    pub fn obstacle(&self, id: u32) -> Option<&Obstacle> {
        (id as usize)
            .checked_sub(1)
            .and_then(|k| self.obstacles.get(k))
    }

    /// Number of obstacle groups.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether no obstacle was found.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Number of positive obstacles.
    pub fn positive_count(&self) -> usize {
        self.count(ObstacleClass::Positive)
    }

    /// Number of negative obstacles.
    pub fn negative_count(&self) -> usize {
        self.count(ObstacleClass::Negative)
    }

    /// Number of obstacles of `class`.
    pub fn count(&self, class: ObstacleClass) -> usize {
        self.obstacles.iter().filter(|o| o.class == class).count()
    }

    /// Labelled (obstacle) cells.
    pub fn obstacle_cells(&self) -> usize {
        self.obstacles.iter().map(|o| o.cells).sum()
    }

    /// Counts gathered while detecting.
    pub fn stats(&self) -> &DetectionStats {
        &self.stats
    }

    /// The DEM's georeference (DEM frame to its CRS), for outputs in map coordinates.
    pub fn map_frame(&self) -> &MapFrame {
        &self.map
    }

    /// Definition 4.3 obstacles (chains of compatible pairs, [`DetectionStats::pair_components`]),
    /// to report beside [`ObstacleMap::len`] (the merged, filled obstacle groups).
    pub fn pair_components(&self) -> usize {
        self.stats.pair_components
    }

    /// Each obstacle's outline: one simple CCW polygon per obstacle, in id order (see
    /// [`Outline`]). Grid steps along a straight edge are merged.
    ///
    /// `tolerance_m` = 0 gives the exact boundary of the region's cells. A positive
    /// tolerance simplifies it outward only: a vertex is dropped only where the ring turns
    /// away from the obstacle (so the polygon grows, never shrinks), while every dropped
    /// vertex stays within `tolerance_m` of the new edge, no other vertex falls in the area
    /// gained (the ring stays simple) and that area's bounding box meets no cell of another
    /// obstacle (outlines stay disjoint). On a grid a dropped corner lies at least
    /// cell / √2 from the new edge, so tolerances below that change nothing.
    pub fn outlines(&self, tolerance_m: f64) -> Result<Vec<Outline>> {
        if !(tolerance_m.is_finite() && tolerance_m >= 0.0) {
            return Err(TerrainError::InvalidParameter {
                name: "tolerance_m",
                value: tolerance_m,
                reason: "must be finite and >= 0",
            });
        }
        Ok(outline::outlines(self, tolerance_m))
    }

    /// Outlines as plain rings, the holes the planner's triangulation takes.
    pub fn outline_rings(
        &self,
        class: Option<ObstacleClass>,
        tolerance_m: f64,
    ) -> Result<Vec<Vec<[f64; 2]>>> {
        Ok(self
            .outlines(tolerance_m)?
            .into_iter()
            .filter(|o| class.is_none_or(|c| o.class == c))
            .map(|o| o.vertices)
            .collect())
    }
}
