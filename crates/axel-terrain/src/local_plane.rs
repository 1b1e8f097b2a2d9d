//! The terrain under a rover: a least-squares plane at every cell of a DEM, fitted over the
//! rover's footprint, giving the true slope and the fall-line direction where the rover stands
//! (the row planes of [`crate::TerrainModel`] have one slope per row and no cross slope).
//!
//! Entry points: [`LocalPlanes::new`], [`LocalPlanes::gradient`], [`LocalPlanes::slope_rad`],
//! [`LocalPlanes::fall_line`], [`LocalPlanes::normal`], [`footprint_half_cells`].
//!
//! # The window
//! The rover's heading is not known when the planes are built, so the window is the square of
//! cells whose centres lie within the footprint's circumradius `r = ½·hypot(length, width)` of
//! the cell's centre along each axis (every heading's footprint fits in it): `h = ⌈r / cell⌉`
//! cells each side, but at least one (a plane needs the 3 × 3 stencil of the central
//! differences; a footprint smaller than a cell takes it). The fit is
//! `z = c + g_x·u + g_y·v` over the window's cells, `(u, v)` their offsets from the cell's
//! centre in metres, by ordinary least squares (the centred normal equations, solved in f64).
//!
//! # No-data and the DEM's edges
//! A no-data cell is left out of the fit (it has no height to fit), and so is any cell the
//! caller marks ([`LocalPlanes::new_excluding`]: the planner leaves out obstacles); at the DEM's edges the
//! window is clipped to the grid, so an edge cell's plane is fitted over the cells that exist
//! (a one-sided fit: still the least-squares plane of those points). A cell whose window holds
//! fewer than three valid cells, or only collinear ones, has no plane: [`LocalPlanes::gradient`]
//! answers `None` there and the caller chooses (the planner falls back to the row plane). A
//! no-data cell with enough valid neighbours gets the plane of its neighbours.
//!
//! # Storage, threads and laziness
//! Two `f32` per cell (`∂z/∂x`, `∂z/∂y` of the DEM frame; NaN where there is no plane):
//! 8 bytes a cell, 29 MB for the 1 km × 3.6 km band at 1 m. The planes are fitted a block of
//! [`BLOCK_ROWS`] rows at a time, when a cell of the block is first read, and kept: a planner
//! on a whole wall that plans in one band fits only that band's rows. Each cell's plane
//! depends only on its window, so a plane is the same whichever block, thread or order fitted
//! it; [`LocalPlanes::unfit_cells`] and equality fit every block (in parallel, rayon).
//!
//! Frames: the DEM frame (x across, y down the rows, z up); the fall line points downhill,
//! `−∇z / |∇z|`.
//!
//! May touch: [`crate::Dem`], [`crate::error`], rayon.

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::Dem;
use crate::error::{Result, TerrainError};

/// The least-squares plane at every cell of a DEM over a rover's footprint (each block of
/// rows fitted when first read; see the module doc).
#[derive(Debug, Clone)]
pub struct LocalPlanes {
    width: usize,
    height: usize,
    half: [usize; 2],
    /// What the fits read: the DEM (its heights shared, not copied) and the cells left out.
    source: Arc<FitSource>,
    /// Per block of [`BLOCK_ROWS`] rows, once fitted: `(∂z/∂x, ∂z/∂y)` per cell, row-major
    /// (NaN where no plane could be fitted), and the count of such cells.
    blocks: Vec<OnceLock<Block>>,
}

/// Rows fitted together, when the first of their cells is read.
pub const BLOCK_ROWS: usize = 64;

#[derive(Debug)]
struct FitSource {
    dem: Dem,
    exclude: Option<Arc<Vec<bool>>>,
}

#[derive(Debug, Clone)]
struct Block {
    grad: Vec<[f32; 2]>,
    unfit: usize,
}

impl PartialEq for LocalPlanes {
    /// The same grid and window, and the same plane at every cell (fitting every block).
    fn eq(&self, other: &Self) -> bool {
        self.width == other.width
            && self.height == other.height
            && self.half == other.half
            && (0..self.blocks.len()).all(|b| {
                let (x, y) = (self.block(b), other.block(b));
                x.unfit == y.unfit
                    && x.grad.len() == y.grad.len()
                    && x.grad.iter().zip(&y.grad).all(|(g, h)| {
                        g.iter()
                            .zip(h)
                            .all(|(a, b)| a == b || (a.is_nan() && b.is_nan()))
                    })
            })
    }
}

/// The window's half-size in cells `[across x, along y]` for a footprint of `length_m` ×
/// `width_m` on cells of `cell_m` = `[x, y]` metres (see the module doc): at least 1.
///
/// # Errors
/// [`TerrainError::InvalidParameter`] naming `footprint_length_m` or `footprint_width_m` when
/// one is not finite or negative.
pub fn footprint_half_cells(length_m: f64, width_m: f64, cell_m: [f64; 2]) -> Result<[usize; 2]> {
    for (name, v) in [
        ("footprint_length_m", length_m),
        ("footprint_width_m", width_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(TerrainError::InvalidParameter {
                name,
                value: v,
                reason: "must be finite and >= 0",
            });
        }
    }
    let r = 0.5 * length_m.hypot(width_m);
    // A window wider than the DEM is clipped anyway; the cap keeps the cast in range.
    let h = |cell: f64| ((r / cell).ceil().clamp(1.0, 1.0e6)) as usize;
    Ok([h(cell_m[0]), h(cell_m[1])])
}

impl LocalPlanes {
    /// The planes of `dem` over a footprint of `length_m` × `width_m` (the rover's length
    /// along its heading and its track width, metres).
    ///
    /// # Errors
    /// As [`footprint_half_cells`].
    pub fn new(dem: &Dem, length_m: f64, width_m: f64) -> Result<Self> {
        Self::new_excluding(dem, length_m, width_m, None)
    }

    /// [`LocalPlanes::new`] leaving out, beside the no-data cells, the cells `exclude` marks
    /// (row-major, `true` = leave out; a mask of another length is ignored): the planner
    /// leaves out the obstacles, on which the rover does not stand, so a box's height does
    /// not tilt the ground beside it.
    ///
    /// # Errors
    /// As [`footprint_half_cells`].
    pub fn new_excluding(
        dem: &Dem,
        length_m: f64,
        width_m: f64,
        exclude: Option<&[bool]>,
    ) -> Result<Self> {
        Self::new_sharing_exclusion(
            dem,
            length_m,
            width_m,
            exclude.map(|m| Arc::new(m.to_vec())),
        )
    }

    /// [`LocalPlanes::new_excluding`] with the mask shared, not copied (the planner's
    /// obstacle mask).
    ///
    /// # Errors
    /// As [`footprint_half_cells`].
    pub fn new_sharing_exclusion(
        dem: &Dem,
        length_m: f64,
        width_m: f64,
        exclude: Option<Arc<Vec<bool>>>,
    ) -> Result<Self> {
        let half = footprint_half_cells(length_m, width_m, [dem.cell_x_m(), dem.cell_y_m()])?;
        Ok(Self::lazy(dem, half, exclude))
    }

    /// The planes of `dem` over a window of `half` = `[hx, hy]` cells each side (each ≥ 1).
    pub fn with_half_cells(dem: &Dem, half: [usize; 2]) -> Self {
        Self::lazy(dem, half, None)
    }

    fn lazy(dem: &Dem, half: [usize; 2], exclude: Option<Arc<Vec<bool>>>) -> Self {
        let (w, h) = (dem.width(), dem.height());
        let exclude = exclude.filter(|m| m.len() == w * h);
        Self {
            width: w,
            height: h,
            half: [half[0].max(1), half[1].max(1)],
            source: Arc::new(FitSource {
                dem: dem.clone(),
                exclude,
            }),
            blocks: (0..h.div_ceil(BLOCK_ROWS))
                .map(|_| OnceLock::new())
                .collect(),
        }
    }

    /// Block `b`, fitted now if no read has fitted it yet.
    fn block(&self, b: usize) -> &Block {
        self.blocks[b].get_or_init(|| {
            let rows = b * BLOCK_ROWS..((b + 1) * BLOCK_ROWS).min(self.height);
            fit_rows(&self.source, self.half, rows)
        })
    }

    /// Fits now, side by side (rayon), the blocks holding the rows `rows` (clipped to the
    /// grid) that no read has fitted yet: a caller that knows which rows it will read (a
    /// plan's band) has them fitted on all cores, not one block at a time by its first reader.
    pub fn prefit_rows(&self, rows: std::ops::Range<usize>) {
        let end = rows.end.min(self.height);
        if rows.start >= end {
            return;
        }
        (rows.start / BLOCK_ROWS..end.div_ceil(BLOCK_ROWS))
            .into_par_iter()
            .for_each(|b| {
                self.block(b);
            });
    }

    /// Fits every block not yet fitted (in parallel).
    fn fit_all(&self) {
        self.prefit_rows(0..self.height);
    }

    /// Columns of the grid.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows of the grid.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The window's half-size in cells, `[across x, along y]`.
    pub fn half_cells(&self) -> [usize; 2] {
        self.half
    }

    /// Cells with no plane (fewer than three valid, non-collinear cells in their window);
    /// fits every block.
    pub fn unfit_cells(&self) -> usize {
        self.fit_all();
        (0..self.blocks.len()).map(|b| self.block(b).unfit).sum()
    }

    /// The plane's gradient `(∂z/∂x, ∂z/∂y)` at cell (col, row) in the DEM frame, `None`
    /// where no plane could be fitted (or off the grid).
    pub fn gradient(&self, col: usize, row: usize) -> Option<[f64; 2]> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let first = row / BLOCK_ROWS * BLOCK_ROWS;
        let g = self.block(row / BLOCK_ROWS).grad[(row - first) * self.width + col];
        (!g[0].is_nan()).then(|| [f64::from(g[0]), f64::from(g[1])])
    }

    /// The plane's slope from the horizontal at (col, row), radians in `[0, π/2)`.
    pub fn slope_rad(&self, col: usize, row: usize) -> Option<f64> {
        self.gradient(col, row).map(|[gx, gy]| gx.hypot(gy).atan())
    }

    /// The horizontal unit vector of the fall line (downhill) at (col, row), DEM frame;
    /// `None` where there is no plane or it is level.
    pub fn fall_line(&self, col: usize, row: usize) -> Option<[f64; 2]> {
        let [gx, gy] = self.gradient(col, row)?;
        let m = gx.hypot(gy);
        (m > 0.0).then(|| [-gx / m, -gy / m])
    }

    /// The plane's upward unit normal at (col, row), DEM frame.
    pub fn normal(&self, col: usize, row: usize) -> Option<[f64; 3]> {
        let [gx, gy] = self.gradient(col, row)?;
        let m = (1.0 + gx * gx + gy * gy).sqrt();
        Some([-gx / m, -gy / m, 1.0 / m])
    }
}

/// The planes of the rows `rows` of `source`'s DEM (a block; see the module doc).
fn fit_rows(source: &FitSource, half: [usize; 2], rows: std::ops::Range<usize>) -> Block {
    let dem = &source.dem;
    let (w, h) = (dem.width(), dem.height());
    let (cx, cy) = (dem.cell_x_m(), dem.cell_y_m());
    let z = dem.heights();
    let nodata = dem.nodata_mask();
    let exclude = source.exclude.as_deref().map(Vec::as_slice);
    let valid = |i: usize| nodata.is_none_or(|m| !m[i]) && exclude.is_none_or(|m| !m[i]);
    let (hx, hy) = (half[0] as f64, half[1] as f64);
    // Σ u² over the full window: (2h_y + 1) Σ_{k=−h_x}^{h_x} (k c_x)², and Σ v² likewise.
    let suu_full = (2.0 * hy + 1.0) * cx * cx * hx * (hx + 1.0) * (2.0 * hx + 1.0) / 3.0;
    let svv_full = (2.0 * hx + 1.0) * cy * cy * hy * (hy + 1.0) * (2.0 * hy + 1.0) / 3.0;
    let mut grad = vec![[0.0f32; 2]; w * rows.len()];
    let mut sums = RowSums::default();
    let mut unfit = 0;
    for (row, out) in rows.zip(grad.chunks_exact_mut(w)) {
        let r0 = row.saturating_sub(half[1]);
        let r1 = (row + half[1]).min(h - 1);
        let rows_full = row >= half[1] && row + half[1] < h;
        sums.fill(z, w, row, r0..=r1, cy, [nodata, exclude]);
        if rows_full {
            sums.window_sums(half[0], cx);
        }
        for (col, g) in out.iter_mut().enumerate() {
            let c0 = col.saturating_sub(half[0]);
            let c1 = (col + half[0]).min(w - 1);
            // A window wholly inside the grid with no cell left out: the centred sums of u
            // and v vanish, so the fit is g_x = Σ u z / Σ u², g_y = Σ v z / Σ v² (the same
            // least squares, from the window's column sums).
            if rows_full && col >= half[0] && col + half[0] < w && sums.none_left_out(c0..=c1) {
                *g = [
                    (sums.suz[col] / suu_full) as f32,
                    (sums.svz[col] / svv_full) as f32,
                ];
                continue;
            }
            *g = general_fit(z, w, [col, row], [c0, r0, c1, r1], [cx, cy], &valid).unwrap_or_else(
                || {
                    unfit += 1;
                    [f32::NAN; 2]
                },
            );
        }
    }
    Block { grad, unfit }
}

/// One output row's column sums over its window's rows: Σ z, Σ v z (v the row offset in
/// metres) and the count of cells left out, per column. Reused from row to row by a thread.
#[derive(Default)]
struct RowSums {
    z: Vec<f64>,
    vz: Vec<f64>,
    left_out: Vec<u32>,
    /// Prefix sums of `left_out` (one longer), for a window's count in O(1).
    left_out_prefix: Vec<u32>,
    /// Per column `col` of the row, over the window's columns `col + k`, `k` from `−h_x` to
    /// `h_x` in turn: Σ u z (u = k·c_x) and Σ v z (see [`RowSums::window_sums`]).
    suz: Vec<f64>,
    svz: Vec<f64>,
}

impl RowSums {
    fn fill(
        &mut self,
        z: &[f32],
        w: usize,
        row: usize,
        rows: std::ops::RangeInclusive<usize>,
        cy: f64,
        masks: [Option<&[bool]>; 2],
    ) {
        self.z.clear();
        self.z.resize(w, 0.0);
        self.vz.clear();
        self.vz.resize(w, 0.0);
        self.left_out.clear();
        self.left_out.resize(w, 0);
        for r in rows {
            let v = (r as f64 - row as f64) * cy;
            let span = r * w..(r + 1) * w;
            for ((s, sv), &zc) in self.z.iter_mut().zip(&mut self.vz).zip(&z[span.clone()]) {
                let zc = f64::from(zc);
                *s += zc;
                *sv += v * zc;
            }
            for mask in masks.into_iter().flatten() {
                for (n, &out) in self.left_out.iter_mut().zip(&mask[span.clone()]) {
                    *n += u32::from(out);
                }
            }
        }
        self.left_out_prefix.clear();
        self.left_out_prefix.push(0);
        let mut run = 0;
        for &n in &self.left_out {
            run += n;
            self.left_out_prefix.push(run);
        }
    }

    /// Fills [`RowSums::suz`] and [`RowSums::svz`] at the columns whose window lies inside the
    /// row (`h_x ≤ col < w − h_x`; the others are left at 0), summing the window's columns in
    /// order from its left edge: one column offset at a time over the whole row, so the loops
    /// vectorise and each column's sum is taken in the same order as a loop over its window.
    fn window_sums(&mut self, hx: usize, cx: f64) {
        let w = self.z.len();
        self.suz.clear();
        self.suz.resize(w, 0.0);
        self.svz.clear();
        self.svz.resize(w, 0.0);
        if w < 2 * hx + 1 {
            return;
        }
        let inner = hx..w - hx;
        for k in 0..=2 * hx {
            let u = (k as f64 - hx as f64) * cx;
            let (z, vz) = (&self.z[k..k + inner.len()], &self.vz[k..k + inner.len()]);
            let (suz, svz) = (&mut self.suz[inner.clone()], &mut self.svz[inner.clone()]);
            for (((s, sv), &zc), &vzc) in suz.iter_mut().zip(svz).zip(z).zip(vz) {
                *s += u * zc;
                *sv += vzc;
            }
        }
    }

    fn none_left_out(&self, cols: std::ops::RangeInclusive<usize>) -> bool {
        self.left_out_prefix[cols.end() + 1] == self.left_out_prefix[*cols.start()]
    }
}

/// The least-squares plane of the valid cells of the window `[c0, r0, c1, r1]` around `cell`
/// (the centred normal equations, heights relative to the first valid one), `None` with
/// fewer than three valid cells or only collinear ones.
fn general_fit(
    z: &[f32],
    w: usize,
    cell: [usize; 2],
    window: [usize; 4],
    cell_m: [f64; 2],
    valid: &impl Fn(usize) -> bool,
) -> Option<[f32; 2]> {
    let ([col, row], [c0, r0, c1, r1], [cx, cy]) = (cell, window, cell_m);
    let mut z0 = None;
    let (mut n, mut su, mut sv, mut suu, mut svv, mut suv) = (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut sz, mut suz, mut svz) = (0.0f64, 0.0, 0.0);
    for r in r0..=r1 {
        let v = (r as f64 - row as f64) * cy;
        for c in c0..=c1 {
            let i = r * w + c;
            if !valid(i) {
                continue;
            }
            let u = (c as f64 - col as f64) * cx;
            let zi = f64::from(z[i]) - *z0.get_or_insert(f64::from(z[i]));
            n += 1.0;
            su += u;
            sv += v;
            suu += u * u;
            svv += v * v;
            suv += u * v;
            sz += zi;
            suz += u * zi;
            svz += v * zi;
        }
    }
    if n < 3.0 {
        return None;
    }
    // Centred normal equations of the slope part: S [gx gy]ᵀ = b.
    let a11 = suu - su * su / n;
    let a22 = svv - sv * sv / n;
    let a12 = suv - su * sv / n;
    let b1 = suz - su * sz / n;
    let b2 = svz - sv * sz / n;
    let det = a11 * a22 - a12 * a12;
    let scale = (a11 + a22) * (a11 + a22);
    // Collinear cells (or NaN sums): no plane.
    if det.partial_cmp(&(1e-9 * scale)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some([
        ((b1 * a22 - b2 * a12) / det) as f32,
        ((a11 * b2 - a12 * b1) / det) as f32,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane is its own least-squares fit: every cell (edges and corners included, where the
    /// window is clipped) gets the plane's gradient to f32 rounding of the heights.
    #[test]
    fn a_plane_is_recovered_at_every_cell_edges_included() {
        let (ax, ay) = (15f64.to_radians().tan(), -30f64.to_radians().tan());
        let dem = Dem::from_fn(12, 9, 1.0, 2.0, |x, y| 500.0 + ax * x + ay * y).unwrap();
        let planes = LocalPlanes::new(&dem, 1.13, 0.8).unwrap();
        assert_eq!(planes.half_cells(), [1, 1]);
        assert_eq!(planes.unfit_cells(), 0);
        for row in 0..9 {
            for col in 0..12 {
                let [gx, gy] = planes.gradient(col, row).unwrap();
                // f32 heights near 500 m carry ±3e-5 m; over a 1 m baseline that is 1e-4.
                assert!(
                    (gx - ax).abs() < 1e-4 && (gy - ay).abs() < 1e-4,
                    "{col} {row}"
                );
            }
        }
        // True slope of the plane: tan α = |∇z| (32.5° for 30° down the rows, 15° across).
        let alpha = planes.slope_rad(5, 4).unwrap();
        assert!((alpha - ax.hypot(ay).atan()).abs() < 1e-4);
        assert!(
            (alpha.to_degrees() - 32.5).abs() < 0.2,
            "{}",
            alpha.to_degrees()
        );
        // The fall line points downhill: a step along it lowers z.
        let f = planes.fall_line(5, 4).unwrap();
        assert!(ax * f[0] + ay * f[1] < 0.0);
    }

    /// Least squares, not a stencil: on a quadratic bowl the fit over a symmetric 3 × 3 window
    /// is the exact gradient at the centre (the quadratic terms are even and drop out), which
    /// a one-sided difference is not.
    #[test]
    fn the_fit_is_centred_least_squares() {
        let dem =
            Dem::from_fn(7, 7, 1.0, 1.0, |x, y| 0.1 * x * x + 0.05 * y * y + 0.3 * x).unwrap();
        let planes = LocalPlanes::with_half_cells(&dem, [1, 1]);
        let [gx, gy] = planes.gradient(3, 2).unwrap();
        assert!((gx - (0.2 * 3.0 + 0.3)).abs() < 1e-5, "{gx}");
        assert!((gy - (0.1 * 2.0)).abs() < 1e-5, "{gy}");
    }

    /// No-data cells are left out; a cell with too few valid neighbours has no plane.
    #[test]
    fn no_data_is_left_out_and_too_few_points_give_no_plane() {
        let heights: Vec<f32> = (0..25)
            .map(|i| (i % 5) as f32 * 0.5 + (i / 5) as f32)
            .collect();
        let mut mask = vec![false; 25];
        mask[12] = true; // the centre
        mask[6] = true;
        let dem = Dem::with_nodata(5, 5, 1.0, 1.0, heights.clone(), Some(mask)).unwrap();
        let planes = LocalPlanes::with_half_cells(&dem, [1, 1]);
        let [gx, gy] = planes.gradient(2, 2).unwrap();
        assert!((gx - 0.5).abs() < 1e-6 && (gy - 1.0).abs() < 1e-6);
        // Only a corner cell valid in every window: nothing fits.
        let mut mask = vec![true; 25];
        mask[0] = false;
        mask[24] = false;
        let dem = Dem::with_nodata(5, 5, 1.0, 1.0, heights, Some(mask)).unwrap();
        let planes = LocalPlanes::with_half_cells(&dem, [1, 1]);
        assert_eq!(planes.unfit_cells(), 25);
        assert!(planes.gradient(0, 0).is_none());
    }

    /// The least-squares plane solved from scratch (the 3 × 3 normal equations of
    /// z = c + g_x u + g_y v by Cramer's rule) over the cells of a window.
    fn brute_lsq(pts: &[(f64, f64, f64)]) -> [f64; 2] {
        let mut m = [[0.0f64; 3]; 3];
        let mut b = [0.0f64; 3];
        for &(u, v, z) in pts {
            let row = [1.0, u, v];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += row[i] * row[j];
                }
                b[i] += row[i] * z;
            }
        }
        let det3 = |a: [[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det3(m);
        let with = |k: usize| {
            let mut a = m;
            for i in 0..3 {
                a[i][k] = b[i];
            }
            det3(a) / d
        };
        [with(1), with(2)]
    }

    /// On rough random heights, interior cells (the fast path), edge cells and cells beside
    /// excluded ones (the general path) all get the least-squares plane of their window.
    #[test]
    fn every_path_is_the_least_squares_plane_of_its_window() {
        let (w, h) = (9, 8);
        let heights = rough_heights(0x2545_f491_4f6c_dd1d, w * h);
        let dem = Dem::new(w, h, 0.5, 0.8, heights.clone()).unwrap();
        let mut exclude = vec![false; w * h];
        exclude[3 * w + 5] = true;
        let planes = LocalPlanes::new_excluding(&dem, 1.0, 1.2, Some(&exclude)).unwrap();
        assert_window_planes(&planes, &heights, &exclude, [0.5, 0.8], 0..h);
    }

    /// Random heights in [0, 3) m, `n` of them, from the seed `state`.
    fn rough_heights(mut state: u64, n: usize) -> Vec<f32> {
        let mut rnd = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 33) as f64 / f64::from(1u32 << 31)
        };
        (0..n).map(|_| (rnd() * 3.0) as f32).collect()
    }

    /// Asserts that every cell of the rows `rows` has the least-squares plane ([`brute_lsq`])
    /// of its window's cells not in `exclude`, on cells of `cell_m` metres.
    fn assert_window_planes(
        planes: &LocalPlanes,
        heights: &[f32],
        exclude: &[bool],
        cell_m: [f64; 2],
        rows: impl IntoIterator<Item = usize>,
    ) {
        let (w, h) = (planes.width(), planes.height());
        let [hx, hy] = planes.half_cells();
        for row in rows {
            for col in 0..w {
                let mut pts = Vec::new();
                for r in row.saturating_sub(hy)..=(row + hy).min(h - 1) {
                    for c in col.saturating_sub(hx)..=(col + hx).min(w - 1) {
                        if !exclude[r * w + c] {
                            let u = (c as f64 - col as f64) * cell_m[0];
                            let v = (r as f64 - row as f64) * cell_m[1];
                            pts.push((u, v, f64::from(heights[r * w + c])));
                        }
                    }
                }
                let want = brute_lsq(&pts);
                let got = planes.gradient(col, row).unwrap();
                assert!(
                    (got[0] - want[0]).abs() < 1e-5 && (got[1] - want[1]).abs() < 1e-5,
                    "({col}, {row}): {got:?} vs {want:?}"
                );
            }
        }
    }

    /// Across the blocks fitted on first read: cells on both sides of a block's edge (whose
    /// windows reach into the next block, with left-out cells there) get the least-squares
    /// plane of their window whatever block is read first, and two planes read in opposite
    /// orders, from threads, are equal.
    #[test]
    fn blocks_read_in_any_order_give_each_window_its_plane() {
        let (w, h) = (6, 2 * BLOCK_ROWS + 9);
        let heights = rough_heights(0x9e37_79b9_7f4a_7c15, w * h);
        let dem = Dem::new(w, h, 0.7, 0.9, heights.clone()).unwrap();
        let mut exclude = vec![false; w * h];
        for (c, r) in [(2, BLOCK_ROWS), (3, BLOCK_ROWS - 1), (0, 2 * BLOCK_ROWS)] {
            exclude[r * w + c] = true;
        }
        let planes = LocalPlanes::new_excluding(&dem, 1.0, 1.2, Some(&exclude)).unwrap();
        let edge_rows = [
            h - 1,
            2 * BLOCK_ROWS,
            2 * BLOCK_ROWS - 1,
            BLOCK_ROWS,
            BLOCK_ROWS - 1,
            0,
        ];
        assert_window_planes(&planes, &heights, &exclude, [0.7, 0.9], edge_rows);
        let other = LocalPlanes::new_excluding(&dem, 1.0, 1.2, Some(&exclude)).unwrap();
        std::thread::scope(|s| {
            s.spawn(|| {
                for r in (0..h).rev() {
                    assert!(other.gradient(0, r).is_some());
                }
            });
            s.spawn(|| {
                for r in 0..h {
                    assert!(other.gradient(w - 1, r).is_some());
                }
            });
        });
        assert!(planes == other);
        assert_eq!(planes.unfit_cells(), 0);
    }

    /// `prefit_rows` fits the blocks holding the rows asked (clipped to the grid) and no other,
    /// with the planes a read would fit.
    #[test]
    fn prefit_rows_fits_the_blocks_of_those_rows() {
        let (w, h) = (5, 3 * BLOCK_ROWS + 10);
        let heights = rough_heights(0x2545_f491_4f6c_dd1d, w * h);
        let dem = Dem::new(w, h, 1.0, 1.0, heights).unwrap();
        let fitted = |p: &LocalPlanes| -> Vec<usize> {
            (0..p.blocks.len())
                .filter(|&b| p.blocks[b].get().is_some())
                .collect()
        };
        let planes = LocalPlanes::new(&dem, 1.0, 1.0).unwrap();
        planes.prefit_rows(BLOCK_ROWS + 3..2 * BLOCK_ROWS + 1);
        assert_eq!(fitted(&planes), vec![1, 2]);
        planes.prefit_rows(3 * BLOCK_ROWS + 9..h + 50);
        planes.prefit_rows(5..5);
        assert_eq!(fitted(&planes), vec![1, 2, 3]);
        let read = LocalPlanes::new(&dem, 1.0, 1.0).unwrap();
        for r in BLOCK_ROWS..h {
            for c in 0..w {
                assert_eq!(planes.gradient(c, r), read.gradient(c, r), "({c}, {r})");
            }
        }
    }

    #[test]
    fn a_bad_footprint_is_named() {
        let dem = Dem::from_fn(3, 3, 1.0, 1.0, |_, _| 0.0).unwrap();
        let err = LocalPlanes::new(&dem, f64::NAN, 1.0).unwrap_err();
        assert!(
            matches!(
                err,
                TerrainError::InvalidParameter {
                    name: "footprint_length_m",
                    ..
                }
            ),
            "{err}"
        );
        assert_eq!(footprint_half_cells(3.0, 4.0, [1.0, 0.5]).unwrap(), [3, 5]);
    }
}
