//! The terrain as the planner reads it, built once per DEM: heights (no-data cells read from
//! the surface around them), one signed plane slope per row, the rover-obstacle mask (any
//! obstacle, positive or negative, and no-data), the local plane under the rover at every cell
//! (axel-terrain's `LocalPlanes` over the rover's footprint, obstacles left out) and the
//! surface the tether lies on ([`super::tether3d`]); the tether angle in a row's slope plane
//! (the row-plane model, still read by the search's segment filter).
//!
//! Entry points: [`Terrain::new`], its cell accessors, [`Terrain::tether_angle_rad`],
//! [`tether_angle_on_slope`], [`cell_of`].
//!
//! Frames: the DEM frame (x across, y down the rows, metres; cell centres at
//! `origin + (col, row) · cell`). A tether angle is measured IN THE SLOPE PLANE of the cell's
//! row (the thesis's "angle from the vertical", Eq. 4.41): the horizontal offset to the anchor
//! (dx, dy) is lifted onto the plane by axel-dyn's `slope_plane_from_dem` (across `dx`, up
//! the fall line `∓dy / cos α`, the one place that lift is written). A row whose terrain
//! falls with y (signed α < 0, the crater wall) has up-slope −y.
//!
//! May touch: axel-terrain (`Dem`, `TerrainModel`, `ObstacleMap` labels, `LocalPlanes`),
//! axel-dyn's `slope_plane_from_dem`, [`super::tether3d`], [`crate::error`], rayon.

use std::sync::Arc;

use axel_geom::Pt;
use axel_terrain::{Dem, LocalPlanes, ObstacleMap, TerrainModel};
use rayon::prelude::*;

use super::tether3d::{LocalFrame, TetherSurface};

use crate::error::{PlanError, Result};

/// The terrain as the planner reads it: heights, one signed plane slope per row, and the
/// rover-obstacle mask (any obstacle, positive or negative, and no-data cells).
#[derive(Debug, Clone)]
pub struct Terrain {
    width: usize,
    height: usize,
    origin_m: Pt,
    cell_m: Pt,
    /// The DEM itself (its heights and no-data mask; no-data heights are never read as
    /// terrain): a clone, which shares the heights of a DEM that borrows them (a numpy
    /// array lent from Python) instead of copying them.
    dem: Dem,
    slopes_rad: Vec<f64>,
    blocked: Arc<Vec<bool>>,
    /// The least-squares plane under the rover at every cell (axel-terrain's `LocalPlanes`).
    local: LocalPlanes,
    /// The developable surface the taut tether lies on.
    surface: TetherSurface,
}

impl Terrain {
    /// The terrain of `dem` with its planes `model` and obstacles `map` (all the same grid),
    /// its local planes over the 3 × 3 cells around each cell.
    pub fn new(dem: &Dem, model: &TerrainModel, map: &ObstacleMap) -> Result<Self> {
        Self::with_footprint(dem, model, map, [0.0, 0.0])
    }

    /// [`Terrain::new`] with the local planes fitted over a rover footprint of
    /// `footprint_m` = `[length, track width]` metres (axel-terrain's `LocalPlanes`).
    pub fn with_footprint(
        dem: &Dem,
        model: &TerrainModel,
        map: &ObstacleMap,
        footprint_m: [f64; 2],
    ) -> Result<Self> {
        let (w, h) = (dem.width(), dem.height());
        if model.planes().len() != h || map.width() != w || map.height() != h {
            return Err(PlanError::InvalidGeometry {
                what: "DEM, terrain planes and obstacle map cover different grids",
            });
        }
        let nodata = dem.nodata_mask();
        // An `Arc<Vec<_>>`, not an `Arc<[_]>`: made from a `Vec`, that would copy 1 byte a cell.
        let blocked: Arc<Vec<bool>> = Arc::new(
            map.labels()
                .par_iter()
                .enumerate()
                .map(|(i, &l)| l != 0 || nodata.is_some_and(|m| m[i]))
                .collect(),
        );
        let local = LocalPlanes::new_sharing_exclusion(
            dem,
            footprint_m[0],
            footprint_m[1],
            Some(Arc::clone(&blocked)),
        )?;
        let surface = TetherSurface::new(dem, &blocked);
        Ok(Self {
            width: w,
            height: h,
            origin_m: dem.origin_m(),
            cell_m: [dem.cell_x_m(), dem.cell_y_m()],
            dem: dem.clone(),
            slopes_rad: model.planes().iter().map(|p| p.slope_rad).collect(),
            local,
            surface,
            blocked,
        })
    }

    /// The same terrain with its local planes refitted over another footprint (when its
    /// window differs; else a clone sharing nothing but equal).
    pub(crate) fn refit(&self, footprint_m: [f64; 2]) -> Result<Self> {
        let mut t = self.clone();
        t.local = LocalPlanes::new_sharing_exclusion(
            &self.dem,
            footprint_m[0],
            footprint_m[1],
            Some(Arc::clone(&self.blocked)),
        )?;
        Ok(t)
    }

    /// The local planes' window half-size for a footprint, cells `[x, y]`.
    pub(crate) fn local_half_cells(&self) -> [usize; 2] {
        self.local.half_cells()
    }

    /// The local planes under the rover.
    pub fn local_planes(&self) -> &LocalPlanes {
        &self.local
    }

    /// The surface the taut tether lies on.
    pub fn tether_surface(&self) -> &TetherSurface {
        &self.surface
    }

    /// The rover's local tangent plane at cell (col, row): the least-squares plane over its
    /// footprint (obstacle and no-data cells left out), or the row plane where none could be
    /// fitted.
    pub fn local_frame(&self, col: usize, row: usize) -> LocalFrame {
        let g = self
            .local
            .gradient(col, row)
            .unwrap_or_else(|| [0.0, self.slope_rad(row).tan()]);
        LocalFrame::from_gradient(g)
    }

    /// The DEM the terrain was built from.
    pub fn dem(&self) -> &Dem {
        &self.dem
    }

    /// Columns of the grid.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows of the grid.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Centre of cell (0, 0), metres.
    pub fn origin_m(&self) -> Pt {
        self.origin_m
    }

    /// Cell size [x, y], metres.
    pub fn cell_m(&self) -> Pt {
        self.cell_m
    }

    /// Signed slope of `row`'s plane, radians (negative: the terrain falls with y).
    pub fn slope_rad(&self, row: usize) -> f64 {
        self.slopes_rad[row.min(self.height - 1)]
    }

    /// Every row's signed slope, radians, row by row.
    pub(crate) fn row_slopes_rad(&self) -> &[f64] {
        &self.slopes_rad
    }

    /// Whether the rover cannot stand on cell (col, row): an obstacle or no data.
    pub fn blocked(&self, col: usize, row: usize) -> bool {
        self.blocked[row * self.width + col]
    }

    /// Height of cell (col, row), metres; on a no-data cell, the surface interpolated from
    /// the valid cells around it (or the row plane's height when there are none).
    pub fn cell_height(&self, col: usize, row: usize) -> f64 {
        let i = row * self.width + col;
        if self.is_nodata(i) {
            self.height_at(self.cell_centre(col, row))
        } else {
            f64::from(self.dem.heights()[i])
        }
    }

    /// Whether the cell of raster index `i` has no data.
    pub(crate) fn is_nodata(&self, i: usize) -> bool {
        self.dem.nodata_mask().is_some_and(|m| m[i])
    }

    /// Centre of cell (col, row), metres.
    pub fn cell_centre(&self, col: usize, row: usize) -> Pt {
        [
            self.origin_m[0] + col as f64 * self.cell_m[0],
            self.origin_m[1] + row as f64 * self.cell_m[1],
        ]
    }

    /// The cell holding point `p` (DEM frame), `None` outside the grid (or not finite).
    pub fn cell_of(&self, p: Pt) -> Option<(usize, usize)> {
        cell_of(p, self.origin_m, self.cell_m, (self.width, self.height))
    }

    /// Height of the surface at `p` by bilinear interpolation of the valid cell centres around
    /// it (clamped to the grid; metres); where all four are no-data, the nearest valid height
    /// of the same row, else 0.
    pub fn height_at(&self, p: Pt) -> f64 {
        let fx = ((p[0] - self.origin_m[0]) / self.cell_m[0]).clamp(0.0, (self.width - 1) as f64);
        let fy = ((p[1] - self.origin_m[1]) / self.cell_m[1]).clamp(0.0, (self.height - 1) as f64);
        let (c0, r0) = (fx.floor() as usize, fy.floor() as usize);
        let (c1, r1) = ((c0 + 1).min(self.width - 1), (r0 + 1).min(self.height - 1));
        let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
        let mut sum = 0.0;
        let mut wsum = 0.0;
        for (c, r, w) in [
            (c0, r0, (1.0 - tx) * (1.0 - ty)),
            (c1, r0, tx * (1.0 - ty)),
            (c0, r1, (1.0 - tx) * ty),
            (c1, r1, tx * ty),
        ] {
            let i = r * self.width + c;
            if !self.is_nodata(i) && w > 0.0 {
                sum += w * f64::from(self.dem.heights()[i]);
                wsum += w;
            }
        }
        if wsum > 0.0 {
            return sum / wsum;
        }
        // Every neighbour is a hole: the nearest valid cell of the row, outward.
        let row = r0 * self.width;
        (0..self.width)
            .flat_map(|d| [c0.checked_sub(d), Some(c0 + d)])
            .flatten()
            .filter(|&c| c < self.width)
            .find(|&c| !self.is_nodata(row + c))
            .map_or(0.0, |c| f64::from(self.dem.heights()[row + c]))
    }

    /// The tether angle at `p` toward `anchor` in the slope plane of `row` (see the module doc),
    /// radians in (−π, π], 0 straight up the fall line.
    pub fn tether_angle_rad(&self, row: usize, p: Pt, anchor: Pt) -> f64 {
        tether_angle_on_slope(self.slope_rad(row), [anchor[0] - p[0], anchor[1] - p[1]])
    }
}

/// The tether angle on a plane of signed slope `alpha` for a tether pointing `to_anchor` (DEM
/// frame, from the rover toward its anchor), radians in (−π, π], 0 straight up the fall line.
pub(crate) fn tether_angle_on_slope(alpha: f64, to_anchor: Pt) -> f64 {
    let lifted = axel_dyn::slope_plane_from_dem(alpha, to_anchor);
    // Up-slope is −y where the terrain falls with y, +y where it rises: the angle is counted
    // toward +x on the first, toward −x on the second (the DEM turned half round).
    let across = if alpha <= 0.0 {
        lifted.across_m
    } else {
        -lifted.across_m
    };
    across.atan2(lifted.up_m)
}

/// The cell (col, row) of a grid of `dims` = (width, height) cells holding point `p`, `None`
/// outside it or when `p` is not finite.
pub(crate) fn cell_of(
    p: Pt,
    origin_m: Pt,
    cell_m: Pt,
    dims: (usize, usize),
) -> Option<(usize, usize)> {
    let c = ((p[0] - origin_m[0]) / cell_m[0] + 0.5).floor();
    let r = ((p[1] - origin_m[1]) / cell_m[1] + 0.5).floor();
    (c >= 0.0 && r >= 0.0 && (c as usize) < dims.0 && (r as usize) < dims.1)
        .then_some((c as usize, r as usize))
}
