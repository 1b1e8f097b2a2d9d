//! The digital elevation model: a row-major grid of heights with a cell size, an origin and
//! an optional no-data mask.
//!
//! Frame (design.md): x across the slope (column index grows with x), y down the slope (row
//! index grows with y), z up. Heights are stored as `f32` (12M points = 48 MB) and read as
//! `f64` for the maths, from the DEM's own vector or from memory shared with another owner
//! ([`Dem::from_shared`], e.g. a numpy array: no copy). A hole is a hole: a no-data cell is
//! never silently zero; it is only filled when the caller asks for it
//! ([`Dem::fill_nodata_along_rows`]).
//!
//! May touch: nothing outside this crate's error type; rayon (whole-grid scans in parallel).

use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{Result, TerrainError};
use crate::georef::{Aeqd, MapFrame};
use crate::heights::{Heights, SharedHeights};

/// A digital elevation model (DEM): heights on a regular grid, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Dem {
    width: usize,
    height: usize,
    cell_x_m: f64,
    cell_y_m: f64,
    origin_m: [f64; 2],
    heights: Heights,
    nodata: Option<Vec<bool>>,
    map: MapFrame,
    /// The projected CRS's EPSG code, when the file names one (GeoTIFF's
    /// `ProjectedCSTypeGeoKey`): kept through windows and strips, written back.
    crs_epsg: Option<u16>,
    /// The CRS's name as the file gives it (a GeoTIFF's citation or WKT, the `.prj` beside
    /// an ESRI ASCII grid, a PDS3 label's `MAP_PROJECTION_TYPE` and target), when it gives
    /// one: kept through windows and strips.
    crs_name: Option<String>,
    /// When the map coordinates are metres of an azimuthal equidistant plane (a strip cut
    /// from a resampled geographic grid): that plane, so that a `GeoTIFF` names it.
    local_plane: Option<Aeqd>,
}

impl Dem {
    /// Cells per chunk of the whole-grid checks that run in parallel.
    const CHECK_CHUNK: usize = 1 << 16;

    /// The largest grid accepted (2^31 points, 8 GiB of `f32`): anything larger is refused
    /// before allocation.
    pub const MAX_POINTS: usize = 1 << 31;

    /// Checks dimensions against [`Dem::MAX_POINTS`] and returns the point count.
    ///
    /// Readers call this with the dimensions from a file header *before* allocating.
    pub fn checked_len(width: usize, height: usize) -> Result<usize> {
        if width == 0 || height == 0 {
            return Err(TerrainError::InvalidDims {
                width,
                height,
                reason: "a DEM needs at least one row and one column",
            });
        }
        let len = width.checked_mul(height).ok_or(TerrainError::InvalidDims {
            width,
            height,
            reason: "width x height overflows",
        })?;
        if len > Self::MAX_POINTS {
            return Err(TerrainError::TooLarge {
                width,
                height,
                max: Self::MAX_POINTS,
            });
        }
        Ok(len)
    }

    /// A DEM of `width` columns × `height` rows from row-major `heights` (row 0 first), with
    /// square or rectangular cells of `cell_x_m` × `cell_y_m` metres and origin (0, 0).
    ///
    /// Every height must be finite; use [`Dem::with_nodata`] to mark holes.
    pub fn new(
        width: usize,
        height: usize,
        cell_x_m: f64,
        cell_y_m: f64,
        heights: Vec<f32>,
    ) -> Result<Self> {
        Self::with_nodata(width, height, cell_x_m, cell_y_m, heights, None)
    }

    /// Like [`Dem::new`] with a no-data mask (`true` = no data). Heights under the mask may
    /// be anything (NaN included); they are never read as terrain. A mask with no hole is
    /// dropped.
    pub fn with_nodata(
        width: usize,
        height: usize,
        cell_x_m: f64,
        cell_y_m: f64,
        heights: Vec<f32>,
        nodata: Option<Vec<bool>>,
    ) -> Result<Self> {
        Self::build(
            width,
            height,
            cell_x_m,
            cell_y_m,
            Heights::Owned(Arc::new(heights)),
            nodata,
        )
    }

    /// Like [`Dem::with_nodata`] on heights another owner holds (a numpy array, a memory
    /// map): no copy is made; the DEM keeps `heights` alive and only reads it (see
    /// [`SharedHeights`] for the owner's contract). Editing calls
    /// ([`Dem::fill_nodata_along_rows`]) copy the heights into the DEM's own storage first.
    pub fn from_shared(
        width: usize,
        height: usize,
        cell_x_m: f64,
        cell_y_m: f64,
        heights: SharedHeights,
        nodata: Option<Vec<bool>>,
    ) -> Result<Self> {
        Self::build(
            width,
            height,
            cell_x_m,
            cell_y_m,
            Heights::Shared(heights),
            nodata,
        )
    }

    /// Whether the heights are another owner's memory ([`Dem::from_shared`]) rather than
    /// the DEM's own.
    pub fn shares_heights(&self) -> bool {
        self.heights.is_shared()
    }

    /// Validates the grid and builds the DEM.
    fn build(
        width: usize,
        height: usize,
        cell_x_m: f64,
        cell_y_m: f64,
        heights: Heights,
        nodata: Option<Vec<bool>>,
    ) -> Result<Self> {
        let expected = Self::checked_len(width, height)?;
        if heights.len() != expected {
            return Err(TerrainError::LengthMismatch {
                width,
                height,
                expected,
                got: heights.len(),
            });
        }
        if let Some(mask) = &nodata
            && mask.len() != expected
        {
            return Err(TerrainError::LengthMismatch {
                width,
                height,
                expected,
                got: mask.len(),
            });
        }
        if !(cell_x_m.is_finite() && cell_x_m > 0.0 && cell_y_m.is_finite() && cell_y_m > 0.0) {
            return Err(TerrainError::InvalidCellSize {
                cell_x: cell_x_m,
                cell_y: cell_y_m,
            });
        }
        // The first bad height in raster order: chunks checked in parallel, branch-free (a
        // fold, which vectorises), and only a bad chunk searched for its first bad cell.
        let bad = heights
            .par_chunks(Self::CHECK_CHUNK)
            .enumerate()
            .find_map_first(|(k, hs)| {
                let holes = nodata
                    .as_deref()
                    .map(|m| &m[k * Self::CHECK_CHUNK..k * Self::CHECK_CHUNK + hs.len()]);
                let bad_at = |i: usize| !holes.is_some_and(|m| m[i]) && !hs[i].is_finite();
                let clean = match holes {
                    None => hs.iter().fold(true, |ok, h| ok & h.is_finite()),
                    Some(m) => hs
                        .iter()
                        .zip(m)
                        .fold(true, |ok, (h, &hole)| ok & (hole | h.is_finite())),
                };
                (!clean)
                    .then(|| (0..hs.len()).find(|&i| bad_at(i)))
                    .flatten()
                    .map(|i| k * Self::CHECK_CHUNK + i)
            });
        if let Some(i) = bad {
            return Err(TerrainError::NonFiniteHeight {
                col: i % width,
                row: i / width,
                value: f64::from(heights[i]),
            });
        }
        let nodata = nodata.filter(|mask| mask.iter().any(|&hole| hole));
        Ok(Self {
            width,
            height,
            cell_x_m,
            cell_y_m,
            origin_m: [0.0, 0.0],
            heights,
            nodata,
            map: MapFrame::default(),
            crs_epsg: None,
            crs_name: None,
            local_plane: None,
        })
    }

    /// A DEM whose heights come from `f(x_m, y_m)` at each cell centre (origin (0, 0)).
    pub fn from_fn(
        width: usize,
        height: usize,
        cell_x_m: f64,
        cell_y_m: f64,
        f: impl Fn(f64, f64) -> f64,
    ) -> Result<Self> {
        let len = Self::checked_len(width, height)?;
        let mut heights = Vec::with_capacity(len);
        for row in 0..height {
            for col in 0..width {
                heights.push(f(col as f64 * cell_x_m, row as f64 * cell_y_m) as f32);
            }
        }
        Self::new(width, height, cell_x_m, cell_y_m, heights)
    }

    /// The same DEM placed with cell (0, 0) at `origin_m` = [x, y] metres.
    #[must_use]
    pub fn with_origin(mut self, origin_m: [f64; 2]) -> Self {
        self.origin_m = origin_m.map(|v| v + 0.0); // + 0.0 turns -0.0 into 0.0
        self
    }

    /// The same DEM with `map` as its georeference (how DEM-frame points lie in the
    /// file's CRS); the default is north-up, DEM frame (x, y) = map (E, −N).
    #[must_use]
    pub fn with_map_frame(mut self, map: MapFrame) -> Self {
        self.map = map;
        self
    }

    /// The georeference: how DEM-frame points lie in the file's CRS.
    pub fn map_frame(&self) -> &MapFrame {
        &self.map
    }

    /// The same DEM in the projected CRS of EPSG code `epsg` (`None`: not named).
    #[must_use]
    pub fn with_crs_epsg(mut self, epsg: Option<u16>) -> Self {
        self.crs_epsg = epsg;
        self
    }

    /// The EPSG code of the projected CRS its map coordinates are in, when the file named
    /// one.
    pub fn crs_epsg(&self) -> Option<u16> {
        self.crs_epsg
    }

    /// The same DEM with `name` as its CRS's name (`None`: the file names none); blank
    /// names count as none.
    #[must_use]
    pub fn with_crs_name(mut self, name: Option<String>) -> Self {
        self.crs_name = name.map(|n| n.trim().to_owned()).filter(|n| !n.is_empty());
        self
    }

    /// The same DEM with its map coordinates in metres of the azimuthal equidistant plane
    /// `plane` (`None`: not such a plane).
    #[must_use]
    pub fn with_local_plane(mut self, plane: Option<Aeqd>) -> Self {
        self.local_plane = plane;
        self
    }

    /// The azimuthal equidistant plane whose metres the map coordinates are, if any (see
    /// [`Dem::with_local_plane`]).
    pub fn local_plane(&self) -> Option<&Aeqd> {
        self.local_plane.as_ref()
    }

    /// The CRS's name as the file gives it, when it gives one (see [`Dem::with_crs_name`]).
    pub fn crs_name(&self) -> Option<&str> {
        self.crs_name.as_deref()
    }

    /// Map coordinates to the DEM frame: `p_in_map` is (E, N) in the DEM's CRS (metres; a
    /// rotated strip included) or (longitude, latitude) in degrees for a grid resampled
    /// from a geographic one; the result is (x across, y down the rows) in metres, the
    /// frame of [`Dem::x_m`] / [`Dem::y_m`] and of the planner. This is what QGIS shows
    /// under the cursor turned into what `--anchor` / `--goal` take.
    pub fn map_to_dem(&self, p_in_map: [f64; 2]) -> Result<[f64; 2]> {
        self.map.map_to_dem(p_in_map)
    }

    /// The inverse of [`Dem::map_to_dem`]: DEM-frame metres to map coordinates ((E, N)
    /// metres, or (longitude, latitude) degrees).
    pub fn dem_to_map(&self, p_in_dem: [f64; 2]) -> Result<[f64; 2]> {
        self.map.dem_to_map(p_in_dem)
    }

    /// Fractional (column, row) of the DEM-frame point `p_in_dem` (cell centres at whole
    /// numbers; may lie outside the grid).
    pub fn cell_of(&self, p_in_dem: [f64; 2]) -> [f64; 2] {
        [
            (p_in_dem[0] - self.origin_m[0]) / self.cell_x_m,
            (p_in_dem[1] - self.origin_m[1]) / self.cell_y_m,
        ]
    }

    /// Number of columns (x).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows (y).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of grid points, width × height.
    pub fn len(&self) -> usize {
        self.heights.len()
    }

    /// Always false: a DEM has at least one point.
    pub fn is_empty(&self) -> bool {
        self.heights.is_empty()
    }

    /// Cell size across the slope (x), metres.
    pub fn cell_x_m(&self) -> f64 {
        self.cell_x_m
    }

    /// Cell size down the slope (y), metres.
    pub fn cell_y_m(&self) -> f64 {
        self.cell_y_m
    }

    /// Position [x, y] in metres of the centre of cell (column 0, row 0).
    pub fn origin_m(&self) -> [f64; 2] {
        self.origin_m
    }

    /// x of column `col`'s centre, metres.
    pub fn x_m(&self, col: usize) -> f64 {
        self.origin_m[0] + col as f64 * self.cell_x_m
    }

    /// y of row `row`'s centre, metres.
    pub fn y_m(&self, row: usize) -> f64 {
        self.origin_m[1] + row as f64 * self.cell_y_m
    }

    /// All heights, row-major (no-data cells hold whatever the source held).
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    /// Consumes the DEM, giving back its heights and no-data mask (shared heights are
    /// copied out).
    pub fn into_parts(self) -> (Vec<f32>, Option<Vec<bool>>) {
        (self.heights.into_vec(), self.nodata)
    }

    /// Row `row`'s heights, or `None` past the last row.
    pub fn row(&self, row: usize) -> Option<&[f32]> {
        (row < self.height).then(|| &self.heights[row * self.width..(row + 1) * self.width])
    }

    /// The no-data mask (`true` = no data), `None` when every cell has data.
    pub fn nodata_mask(&self) -> Option<&[bool]> {
        self.nodata.as_deref()
    }

    /// Number of no-data cells.
    pub fn nodata_count(&self) -> usize {
        self.nodata
            .as_ref()
            .map_or(0, |m| m.iter().filter(|&&hole| hole).count())
    }

    /// Whether cell (col, row) exists and has data.
    pub fn is_valid(&self, col: usize, row: usize) -> bool {
        col < self.width
            && row < self.height
            && self
                .nodata
                .as_ref()
                .is_none_or(|m| !m[row * self.width + col])
    }

    /// Height at (col, row) in metres; `None` outside the grid or on no-data.
    pub fn get(&self, col: usize, row: usize) -> Option<f64> {
        self.is_valid(col, row)
            .then(|| f64::from(self.heights[row * self.width + col]))
    }

    /// Lowest and highest valid height, metres; `None` when every cell is no-data.
    pub fn height_range(&self) -> Option<(f64, f64)> {
        let nodata = self.nodata.as_deref();
        let chunk = Self::CHECK_CHUNK;
        let range = self
            .heights
            .par_chunks(chunk)
            .enumerate()
            .filter_map(|(k, hs)| {
                // Valid heights are finite (checked when the grid is made): min and max from
                // ±∞ by plain comparisons (no NaN to pass over, so they vectorise), with
                // whether any cell was valid.
                let (mut lo, mut hi, mut any) = (f32::INFINITY, f32::NEG_INFINITY, false);
                match nodata {
                    None => {
                        for &h in hs {
                            lo = if h < lo { h } else { lo };
                            hi = if h > hi { h } else { hi };
                        }
                        any = !hs.is_empty();
                    }
                    Some(m) => {
                        for (&h, &hole) in hs.iter().zip(&m[k * chunk..]) {
                            if !hole {
                                lo = if h < lo { h } else { lo };
                                hi = if h > hi { h } else { hi };
                                any = true;
                            }
                        }
                    }
                }
                any.then_some((lo, hi))
            })
            .reduce_with(|a, b| (a.0.min(b.0), a.1.max(b.1)));
        range.map(|(lo, hi)| (f64::from(lo), f64::from(hi)))
    }

    /// The sub-grid of columns `col0..col0 + width` and rows `row0..row0 + height`, keeping
    /// world positions (its origin moves with it).
    pub fn window(&self, col0: usize, row0: usize, width: usize, height: usize) -> Result<Self> {
        let out_of_range = || TerrainError::WindowOutOfRange {
            col0,
            col1: col0.saturating_add(width),
            row0,
            row1: row0.saturating_add(height),
            width: self.width,
            height: self.height,
        };
        let col1 = col0.checked_add(width).ok_or_else(out_of_range)?;
        let row1 = row0.checked_add(height).ok_or_else(out_of_range)?;
        if col1 > self.width || row1 > self.height {
            return Err(out_of_range());
        }
        Self::checked_len(width, height)?;
        let pick = |v: &[f32]| -> Vec<f32> {
            (row0..row1)
                .flat_map(|r| {
                    v[r * self.width + col0..r * self.width + col1]
                        .iter()
                        .copied()
                })
                .collect()
        };
        let heights = pick(&self.heights);
        let nodata = self.nodata.as_ref().map(|m| {
            (row0..row1)
                .flat_map(|r| {
                    m[r * self.width + col0..r * self.width + col1]
                        .iter()
                        .copied()
                })
                .collect()
        });
        let mut dem =
            Self::with_nodata(width, height, self.cell_x_m, self.cell_y_m, heights, nodata)?;
        dem.origin_m = [self.x_m(col0), self.y_m(row0)];
        dem.map = self.map;
        dem.crs_epsg = self.crs_epsg;
        dem.crs_name.clone_from(&self.crs_name);
        dem.local_plane = self.local_plane;
        Ok(dem)
    }

    /// Fills no-data cells by linear interpolation between the nearest valid cells of the
    /// same row (constant extension at row ends). Only on request: nothing else fills holes.
    ///
    /// Returns the number of cells filled; rows with no valid cell are left as no-data.
    pub fn fill_nodata_along_rows(&mut self) -> usize {
        let Some(mask) = self.nodata.as_mut() else {
            return 0;
        };
        let w = self.width;
        let mut filled = 0;
        let heights = self.heights.make_mut();
        for r in 0..self.height {
            let hs = &mut heights[r * w..(r + 1) * w];
            let ms = &mut mask[r * w..(r + 1) * w];
            let valid: Vec<usize> = (0..w).filter(|&c| !ms[c]).collect();
            let (Some(&first), Some(&last)) = (valid.first(), valid.last()) else {
                continue;
            };
            let mut k = 0; // index into `valid` of the last valid cell at or before c
            for c in 0..w {
                if !ms[c] {
                    continue;
                }
                let value = if c < first {
                    hs[first]
                } else if c > last {
                    hs[last]
                } else {
                    while valid[k + 1] < c {
                        k += 1;
                    }
                    let (a, b) = (valid[k], valid[k + 1]);
                    let t = (c - a) as f32 / (b - a) as f32;
                    hs[a] + t * (hs[b] - hs[a])
                };
                hs[c] = value;
                ms[c] = false;
                filled += 1;
            }
        }
        if mask.iter().all(|&hole| !hole) {
            self.nodata = None;
        }
        filled
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_zero_and_overflowing_dims() {
        assert!(matches!(
            Dem::new(0, 3, 1.0, 1.0, vec![]),
            Err(TerrainError::InvalidDims { .. })
        ));
        assert!(matches!(
            Dem::checked_len(usize::MAX, 2),
            Err(TerrainError::InvalidDims { .. })
        ));
        assert!(matches!(
            Dem::checked_len(1 << 20, 1 << 20),
            Err(TerrainError::TooLarge { .. })
        ));
    }

    #[test]
    fn rejects_length_mismatch_bad_cells_and_nan() {
        assert!(matches!(
            Dem::new(2, 2, 1.0, 1.0, vec![0.0; 3]),
            Err(TerrainError::LengthMismatch {
                expected: 4,
                got: 3,
                ..
            })
        ));
        assert!(matches!(
            Dem::new(2, 2, 0.0, 1.0, vec![0.0; 4]),
            Err(TerrainError::InvalidCellSize { .. })
        ));
        assert!(matches!(
            Dem::new(2, 2, 1.0, 1.0, vec![0.0, 0.0, f32::NAN, 0.0]),
            Err(TerrainError::NonFiniteHeight { col: 0, row: 1, .. })
        ));
    }

    /// On a grid of several of the check's chunks, the first bad height in raster order is
    /// named (not the first chunk's to finish), a bad height under a hole is no error, and
    /// the range is that of the valid heights.
    #[test]
    fn the_first_bad_height_of_a_large_grid_is_named() {
        let (w, h) = (1000, 300);
        let mut heights: Vec<f32> = (0..w * h).map(|i| (1 + i % 977) as f32).collect();
        heights[0] = -5.0;
        heights[250 * w + 3] = f32::INFINITY;
        heights[140 * w + 999] = f32::NAN;
        heights[260 * w] = f32::NAN;
        assert!(matches!(
            Dem::new(w, h, 1.0, 1.0, heights.clone()),
            Err(TerrainError::NonFiniteHeight {
                col: 999,
                row: 140,
                ..
            })
        ));
        let mut mask = vec![false; w * h];
        mask[140 * w + 999] = true;
        assert!(matches!(
            Dem::with_nodata(w, h, 1.0, 1.0, heights.clone(), Some(mask.clone())),
            Err(TerrainError::NonFiniteHeight {
                col: 3,
                row: 250,
                ..
            })
        ));
        for i in [250 * w + 3, 260 * w] {
            mask[i] = true;
        }
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights.clone(), Some(mask.clone())).unwrap();
        assert_eq!(dem.height_range(), Some((-5.0, 977.0)));
        mask[0] = true; // the lowest height: left out of the range
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(mask)).unwrap();
        assert_eq!(dem.height_range(), Some((1.0, 977.0)));
    }

    #[test]
    fn nodata_is_never_read_as_terrain() {
        let dem = Dem::with_nodata(
            2,
            2,
            1.0,
            1.0,
            vec![1.0, f32::NAN, 3.0, 4.0],
            Some(vec![false, true, false, false]),
        )
        .unwrap();
        assert_eq!(dem.get(1, 0), None);
        assert_eq!(dem.get(0, 1), Some(3.0));
        assert_eq!(dem.nodata_count(), 1);
        assert_eq!(dem.height_range(), Some((1.0, 4.0)));
    }

    #[test]
    fn window_keeps_world_positions() {
        let dem = Dem::from_fn(4, 3, 2.0, 1.0, |x, y| x + 10.0 * y).unwrap();
        let w = dem.window(1, 1, 2, 2).unwrap();
        assert_eq!(w.origin_m(), [2.0, 1.0]);
        assert_eq!(w.get(0, 0), Some(12.0));
        assert_eq!(w.get(1, 1), Some(24.0));
        assert!(dem.window(3, 0, 2, 1).is_err());
    }

    #[test]
    fn shared_heights_are_validated_read_in_place_and_copied_on_edit() {
        let owner: SharedHeights = std::sync::Arc::new(vec![1.0f32, f32::NAN, 3.0, 4.0]);
        assert!(matches!(
            Dem::from_shared(2, 2, 1.0, 1.0, owner.clone(), None),
            Err(TerrainError::NonFiniteHeight { col: 1, row: 0, .. })
        ));
        assert!(matches!(
            Dem::from_shared(3, 2, 1.0, 1.0, owner.clone(), None),
            Err(TerrainError::LengthMismatch {
                expected: 6,
                got: 4,
                ..
            })
        ));
        let mask = Some(vec![false, true, false, false]);
        let mut dem = Dem::from_shared(2, 2, 1.0, 1.0, owner.clone(), mask).unwrap();
        assert!(dem.shares_heights());
        assert_eq!(dem.heights().as_ptr(), (*owner).as_ref().as_ptr());
        let copy = dem.clone();
        assert!(copy.shares_heights() && copy.heights().as_ptr() == dem.heights().as_ptr());
        assert_eq!(dem.fill_nodata_along_rows(), 1);
        assert!(!dem.shares_heights());
        assert_eq!(dem.get(1, 0), Some(1.0));
        assert!(
            (*owner).as_ref()[1].is_nan(),
            "the owner's memory is never written"
        );
        let owned = Dem::new(2, 2, 1.0, 1.0, vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!(!owned.shares_heights());
    }

    #[test]
    fn fill_interpolates_only_on_request() {
        let mut dem = Dem::with_nodata(
            4,
            1,
            1.0,
            1.0,
            vec![0.0, f32::NAN, f32::NAN, 3.0],
            Some(vec![false, true, true, false]),
        )
        .unwrap();
        assert_eq!(dem.get(1, 0), None);
        assert_eq!(dem.fill_nodata_along_rows(), 2);
        assert_eq!(dem.get(1, 0), Some(1.0));
        assert_eq!(dem.get(2, 0), Some(2.0));
        assert!(dem.nodata_mask().is_none());
    }
}
