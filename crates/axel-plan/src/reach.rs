//! Anchor reachable-set grids (§4.5.5, Fig. 4.12, Fig. 4.20): every DEM cell inside a sleeve
//! with the taut tether to it — its most immediate anchor, its length — the tether's angle from
//! the up-slope direction, and whether the rover is controllable there.
//!
//! Entry points: [`ReachGrid::new`] (one sleeve, from its [`crate::spmap::SleeveMap`]), the cell
//! accessors, [`AngleLimits`] (each row's controllable tether angles from a
//! [`Controllability`] test) and [`Terrain`] (the DEM, its row planes and the rover
//! obstacles, as the planner holds them).
//!
//! Frames: the DEM frame (x across, y down the rows, metres; cell centres at
//! `origin + (col, row) · cell`). A tether angle is measured IN THE SLOPE PLANE of the cell's
//! row (the thesis's "angle from the vertical", Eq. 4.41): the horizontal offset to the anchor
//! (dx, dy) is lifted onto the plane, whose up-slope unit vector projects to (0, ∓1): across
//! component `dx`, up-slope component `∓dy / cos α`. A row whose terrain falls with y
//! (signed α < 0, the crater wall) has up-slope −y.
//!
//! The cells are rasterised row by row in parallel (rayon); each cell's answer depends only on
//! the cell, so the grid is the same for any number of threads.
//!
//! May touch: axel-terrain (`Dem`, `TerrainModel`, `ObstacleMap` labels), axel-dyn
//! (`Controllability`, `CellQuery`), [`crate::spmap`], [`crate::btm`].

use axel_dyn::{CellQuery, Controllability};
use axel_terrain::{Dem, ObstacleMap, TerrainModel};
use rayon::prelude::*;

use crate::btm::Btm;
use crate::error::{PlanError, Result};
use crate::geom::{Pt, dist, norm};
use crate::spmap::SleeveMap;

/// The cell is inside the sleeve.
pub(crate) const IN_SLEEVE: u8 = 1;
/// The rover may stand on the cell: no obstacle of either class, no no-data.
pub(crate) const FREE: u8 = 2;
/// The rover is controllable toward its most immediate anchor there.
pub(crate) const CONTROLLABLE: u8 = 4;
/// The taut tether to the cell fits the tether length.
pub(crate) const FITS: u8 = 8;
/// All four: a cell of some anchor reachable set.
pub(crate) const USABLE: u8 = IN_SLEEVE | FREE | CONTROLLABLE | FITS;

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
    blocked: Vec<bool>,
}

impl Terrain {
    /// The terrain of `dem` with its planes `model` and obstacles `map` (all the same grid).
    pub fn new(dem: &Dem, model: &TerrainModel, map: &ObstacleMap) -> Result<Self> {
        let (w, h) = (dem.width(), dem.height());
        if model.planes().len() != h || map.width() != w || map.height() != h {
            return Err(PlanError::InvalidGeometry {
                what: "DEM, terrain planes and obstacle map cover different grids",
            });
        }
        let nodata = dem.nodata_mask();
        let blocked = map
            .labels()
            .iter()
            .enumerate()
            .map(|(i, &l)| l != 0 || nodata.is_some_and(|m| m[i]))
            .collect();
        Ok(Self {
            width: w,
            height: h,
            origin_m: dem.origin_m(),
            cell_m: [dem.cell_x_m(), dem.cell_y_m()],
            dem: dem.clone(),
            slopes_rad: model.planes().iter().map(|p| p.slope_rad).collect(),
            blocked,
        })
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
    let [dx, dy] = to_anchor;
    // Up-slope is −y where the terrain falls with y, +y where it rises.
    let (across, up) = if alpha <= 0.0 {
        (dx, -dy / alpha.cos())
    } else {
        (-dx, dy / alpha.cos())
    };
    across.atan2(up)
}

/// Steps of the outward scan over the half-turn (5° each).
const ANGLE_SCAN_STEPS: u32 = 36;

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

/// Each row's controllable tether angles under one [`Controllability`] test: the interval
/// `[−neg, pos]` around the up-slope direction that the test accepts without a break, found
/// by a scan in 5° steps and bisection to the test's boundary.
///
/// The test is asked once per distinct row slope (rounded to `slope_step_rad` when that is
/// positive, so an expensive test is asked a few hundred times rather than once per row or
/// cell). The interval assumption — if the rover is controllable with its tether at θ it is
/// at every angle between θ and straight up-slope — holds for Eq. 4.41 by its closed form and
/// is checked for the quasi-static test against per-angle queries in the tests.
#[derive(Debug, Clone)]
pub struct AngleLimits {
    /// `(neg, pos)` per row, radians in `[0, π]`; `(−1, −1)` where not even θ = 0 is controllable.
    rows: Vec<(f64, f64)>,
}

impl AngleLimits {
    /// The limits of every row of `terrain` under `test`.
    pub fn new(terrain: &Terrain, test: &dyn Controllability, slope_step_rad: f64) -> Self {
        let key = |a: f64| {
            if slope_step_rad > 0.0 {
                (a.abs() / slope_step_rad).round() * slope_step_rad
            } else {
                a.abs()
            }
        };
        let mut keys: Vec<f64> = terrain.slopes_rad.iter().map(|&a| key(a)).collect();
        keys.sort_by(f64::total_cmp);
        keys.dedup();
        let limits: Vec<(f64, f64)> = keys
            .par_iter()
            .map(|&alpha| {
                let ok = |theta: f64| test.is_controllable(&CellQuery::facing_tether(alpha, theta));
                if !ok(0.0) {
                    return (-1.0, -1.0);
                }
                // Outward from straight up-slope in coarse steps to the first angle the test
                // refuses, then bisection between the last accepted and that one.
                let side = |sign: f64| {
                    let step = std::f64::consts::PI / f64::from(ANGLE_SCAN_STEPS);
                    let mut lo = 0.0;
                    for k in 1..=ANGLE_SCAN_STEPS {
                        let hi = f64::from(k) * step;
                        if !ok(sign * hi) {
                            let mut hi = hi;
                            for _ in 0..40 {
                                let mid = 0.5 * (lo + hi);
                                if ok(sign * mid) { lo = mid } else { hi = mid }
                            }
                            return lo;
                        }
                        lo = hi;
                    }
                    std::f64::consts::PI
                };
                (side(-1.0), side(1.0))
            })
            .collect();
        let rows = terrain
            .slopes_rad
            .iter()
            .map(|&a| {
                let k = key(a);
                let i = keys.partition_point(|&x| x < k);
                limits[i]
            })
            .collect();
        Self { rows }
    }

    /// Whether the tether angle `theta` (radians, as [`Terrain::tether_angle_rad`]) is
    /// controllable on `row`.
    pub fn allows(&self, row: usize, theta: f64) -> bool {
        let (neg, pos) = self.rows[row.min(self.rows.len() - 1)];
        theta >= -neg && theta <= pos
    }

    /// The largest controllable |θ| on `row` toward the side of `theta`, radians (negative
    /// when not even straight up-slope is controllable).
    pub fn limit_toward(&self, row: usize, theta: f64) -> f64 {
        let (neg, pos) = self.rows[row.min(self.rows.len() - 1)];
        if theta < 0.0 { neg } else { pos }
    }
}

/// The anchor reachable-set grid of one sleeve (§4.5.5): per cell of the sleeve's bounding
/// window, the most immediate anchor, the tether length and angle, and the cell's flags.
#[derive(Debug, Clone)]
pub struct ReachGrid {
    pub(crate) col0: usize,
    pub(crate) row0: usize,
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    /// Tree node of the most immediate anchor (`u32::MAX` outside the sleeve).
    pub(crate) node: Vec<u32>,
    /// Length of the taut tether from the anchor to the cell, metres (3-D, see [`ReachGrid::new`]).
    pub(crate) tether_m: Vec<f32>,
    /// Tether angle in the slope plane from up-slope, radians.
    pub(crate) angle: Vec<f32>,
    pub(crate) flags: Vec<u8>,
    pub(crate) map: SleeveMap,
    /// 3-D tether length from the anchor to each tree node, metres.
    pub(crate) node_len3_m: Vec<f64>,
}

impl ReachGrid {
    /// The grid of the sleeve `tris` of `btm` from `anchor`, with the controllable angles
    /// `limits` and the tether length `tether_length_m`.
    ///
    /// The tether's length is measured in 3-D along the taut tether: straight chords between
    /// its vertices, their heights from the DEM (bilinear at obstacle corners) — over a convex
    /// bump between two vertices the real tether is longer by the bump's sag.
    pub fn new(
        btm: &Btm,
        tris: &[u32],
        anchor: Pt,
        terrain: &Terrain,
        limits: &AngleLimits,
        tether_length_m: f64,
    ) -> Result<Self> {
        let map = SleeveMap::new(btm, tris, anchor).ok_or(PlanError::InvalidGeometry {
            what: "sleeve triangles not adjacent",
        })?;
        // 3-D length to every tree node (parents come before children).
        let mut node_len3_m = vec![0.0; map.node_count()];
        let mut node_z = vec![terrain.height_at(anchor); map.node_count()];
        for n in 1..map.node_count() {
            let node = map.node(n as u32);
            let parent = node.parent as usize;
            node_z[n] = terrain.height_at(node.point);
            let h = dist(map.node(parent as u32).point, node.point);
            node_len3_m[n] = node_len3_m[parent] + norm(h, node_z[n] - node_z[parent]);
        }
        // The sleeve's window of cells.
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for &t in tris {
            for p in btm.tri_pts(t) {
                x0 = x0.min(p[0]);
                y0 = y0.min(p[1]);
                x1 = x1.max(p[0]);
                y1 = y1.max(p[1]);
            }
        }
        let [ox, oy] = terrain.origin_m;
        let [cx, cy] = terrain.cell_m;
        let col_lo = ((x0 - ox) / cx).ceil().max(0.0) as usize;
        let row_lo = ((y0 - oy) / cy).ceil().max(0.0) as usize;
        let col_hi = (((x1 - ox) / cx).floor().max(-1.0) as i64).min(terrain.width as i64 - 1);
        let row_hi = (((y1 - oy) / cy).floor().max(-1.0) as i64).min(terrain.height as i64 - 1);
        let cols = (col_hi + 1 - col_lo as i64).max(0) as usize;
        let rows = (row_hi + 1 - row_lo as i64).max(0) as usize;
        // Which triangles (by their index in the sleeve) cross each row's centre line.
        let mut per_row: Vec<Vec<u32>> = vec![Vec::new(); rows];
        for (i, &t) in tris.iter().enumerate() {
            let pts = btm.tri_pts(t);
            let lo = pts.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
            let r_lo = (((lo - oy) / cy).ceil().max(row_lo as f64) as usize).max(row_lo);
            let r_hi = ((hi - oy) / cy).floor();
            if r_hi < row_lo as f64 {
                continue;
            }
            let r_hi = (r_hi as usize).min(row_lo + rows.saturating_sub(1));
            for r in r_lo..=r_hi {
                per_row[r - row_lo].push(i as u32);
            }
        }
        let n = cols * rows;
        let mut node = vec![u32::MAX; n];
        let mut tether_m = vec![f32::NAN; n];
        let mut angle = vec![f32::NAN; n];
        let mut flags = vec![0u8; n];
        let anchor_snap = 0.5 * cx.min(cy);
        if cols > 0 {
            node.par_chunks_mut(cols)
                .zip(tether_m.par_chunks_mut(cols))
                .zip(angle.par_chunks_mut(cols))
                .zip(flags.par_chunks_mut(cols))
                .enumerate()
                .for_each(|(k, (((node, tether), ang), fl))| {
                    let row = row_lo + k;
                    let y = oy + row as f64 * cy;
                    for &i in &per_row[k] {
                        let Some((xl, xr)) = row_span(btm.tri_pts(tris[i as usize]), y) else {
                            continue;
                        };
                        let c_lo = (((xl - ox) / cx).ceil().max(col_lo as f64)) as usize;
                        let c_hi = ((xr - ox) / cx).floor();
                        if c_hi < col_lo as f64 {
                            continue;
                        }
                        let c_hi = (c_hi as usize).min(col_lo + cols - 1);
                        let mut hint = (0, 0);
                        for col in c_lo..=c_hi {
                            let j = col - col_lo;
                            if node[j] != u32::MAX {
                                continue; // on an edge shared with an earlier triangle
                            }
                            let p = [ox + col as f64 * cx, y];
                            let nd = map.locate_in_near(i as usize, p, &mut hint);
                            let a = map.node(nd);
                            let h = dist(a.point, p);
                            let z = terrain.cell_height(col, row);
                            let len = node_len3_m[nd as usize] + norm(h, z - node_z[nd as usize]);
                            let theta = if nd == 0 && h <= anchor_snap {
                                0.0 // the rover at the anchor itself
                            } else {
                                terrain.tether_angle_rad(row, p, a.point)
                            };
                            node[j] = nd;
                            tether[j] = len as f32;
                            ang[j] = theta as f32;
                            let mut f = IN_SLEEVE;
                            if !terrain.blocked(col, row) {
                                f |= FREE;
                            }
                            if limits.allows(row, theta) {
                                f |= CONTROLLABLE;
                            }
                            if len <= tether_length_m {
                                f |= FITS;
                            }
                            fl[j] = f;
                        }
                    }
                });
        }
        Ok(Self {
            col0: col_lo,
            row0: row_lo,
            cols,
            rows,
            node,
            tether_m,
            angle,
            flags,
            map,
            node_len3_m,
        })
    }

    /// Index into the window of DEM cell (col, row), `None` outside the window.
    pub(crate) fn index(&self, col: usize, row: usize) -> Option<usize> {
        (col >= self.col0
            && row >= self.row0
            && col < self.col0 + self.cols
            && row < self.row0 + self.rows)
            .then(|| (row - self.row0) * self.cols + (col - self.col0))
    }

    /// DEM cell (col, row) of window index `i`.
    pub(crate) fn cell(&self, i: usize) -> (usize, usize) {
        (self.col0 + i % self.cols, self.row0 + i / self.cols)
    }

    /// The window of the grid: first column, first row, columns, rows (DEM cells).
    pub fn window(&self) -> [usize; 4] {
        [self.col0, self.row0, self.cols, self.rows]
    }

    /// Cells inside the sleeve.
    pub fn cells_in_sleeve(&self) -> usize {
        self.count(IN_SLEEVE)
    }

    /// Cells of the sleeve where the rover may stand and is controllable within the tether
    /// length: the union of the sleeve's anchor reachable sets before connectivity.
    pub fn usable_cells(&self) -> usize {
        self.count(USABLE)
    }

    fn count(&self, mask: u8) -> usize {
        self.flags.iter().filter(|&&f| f & mask == mask).count()
    }

    /// Whether DEM cell (col, row) is in the sleeve, free, controllable and within the
    /// tether length.
    pub fn usable(&self, col: usize, row: usize) -> bool {
        self.index(col, row)
            .is_some_and(|i| self.flags[i] & USABLE == USABLE)
    }

    /// Whether DEM cell (col, row) is in the sleeve and the rover is controllable there
    /// (whatever stands on the cell).
    pub fn controllable(&self, col: usize, row: usize) -> Option<bool> {
        let i = self.index(col, row)?;
        (self.flags[i] & IN_SLEEVE != 0).then_some(self.flags[i] & CONTROLLABLE != 0)
    }

    /// The most immediate anchor of DEM cell (col, row): its position (the anchor a₀ itself
    /// or an obstacle corner), `None` outside the sleeve.
    pub fn immediate_anchor(&self, col: usize, row: usize) -> Option<Pt> {
        let i = self.index(col, row)?;
        let n = self.node[i];
        (n != u32::MAX).then(|| self.map.node(n).point)
    }

    /// Tether angle at DEM cell (col, row) in its slope plane from up-slope, radians.
    pub fn tether_angle_rad(&self, col: usize, row: usize) -> Option<f64> {
        let i = self.index(col, row)?;
        (self.node[i] != u32::MAX).then(|| f64::from(self.angle[i]))
    }

    /// Length of the taut tether from the anchor to DEM cell (col, row), metres.
    pub fn tether_length_m(&self, col: usize, row: usize) -> Option<f64> {
        let i = self.index(col, row)?;
        (self.node[i] != u32::MAX).then(|| f64::from(self.tether_m[i]))
    }
}

/// Where the horizontal line at `y` crosses the closed triangle `t`: `[x_left, x_right]`.
fn row_span(t: [Pt; 3], y: f64) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        if (a[1] - y) * (b[1] - y) > 0.0 {
            continue;
        }
        if a[1] == b[1] {
            lo = lo.min(a[0].min(b[0]));
            hi = hi.max(a[0].max(b[0]));
        } else {
            let x = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    (lo <= hi).then_some((lo, hi))
}
