//! The DEM as detection reads it: the whole grid's geometry ([`Grid`]) and a band of its rows
//! ([`Rows`]), indexed by the whole grid's row numbers, so that the in-memory run (one band
//! holding every row) and the streaming run (bands read one after another) do the same
//! arithmetic on the same values.
//!
//! May touch: the [`Dem`] it views (read only).

use crate::Dem;

/// Size and placement of the whole grid: what every coordinate is computed from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct Grid {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Centre of cell (0, 0), [x, y] m (as [`Dem::origin_m`]).
    pub origin_m: [f64; 2],
    /// Cell size [x, y], m.
    pub cell_m: [f64; 2],
}

impl Grid {
    /// The geometry of `dem`.
    pub fn of(dem: &Dem) -> Self {
        Self {
            width: dem.width(),
            height: dem.height(),
            origin_m: dem.origin_m(),
            cell_m: [dem.cell_x_m(), dem.cell_y_m()],
        }
    }

    /// x of column `col`'s centre, m (the same expression as [`Dem::x_m`]).
    #[inline]
    pub fn x_m(&self, col: usize) -> f64 {
        self.origin_m[0] + col as f64 * self.cell_m[0]
    }

    /// y of row `row`'s centre, m (the same expression as [`Dem::y_m`]).
    #[inline]
    pub fn y_m(&self, row: usize) -> f64 {
        self.origin_m[1] + row as f64 * self.cell_m[1]
    }
}

/// Rows `first .. first + n` of the grid: their heights and holes, row-major.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rows<'a> {
    /// The whole grid.
    pub grid: Grid,
    /// First row held.
    pub first: usize,
    /// Heights of the rows held.
    pub heights: &'a [f32],
    /// No-data flags of the rows held (`None`: no hole).
    pub nodata: Option<&'a [bool]>,
}

impl<'a> Rows<'a> {
    /// Every row of `dem`.
    pub fn of_dem(dem: &'a Dem) -> Self {
        Self::band(Grid::of(dem), 0, dem)
    }

    /// The rows of `band` (a DEM of the grid's width), which are rows `first ..` of `grid`.
    pub fn band(grid: Grid, first: usize, band: &'a Dem) -> Self {
        debug_assert_eq!(band.width(), grid.width);
        Self {
            grid,
            first,
            heights: band.heights(),
            nodata: band.nodata_mask(),
        }
    }

    /// One past the last row held.
    pub fn end(&self) -> usize {
        self.first + self.heights.len() / self.grid.width
    }

    /// Offset of cell (col, row) in the held slices.
    #[inline]
    fn at(&self, col: usize, row: usize) -> usize {
        (row - self.first) * self.grid.width + col
    }

    /// Height of cell (col, row) (any value at a hole).
    #[inline]
    pub fn z(&self, col: usize, row: usize) -> f32 {
        self.heights[self.at(col, row)]
    }

    /// Whether cell (col, row) is no-data.
    #[inline]
    pub fn hole(&self, col: usize, row: usize) -> bool {
        self.nodata.is_some_and(|m| m[self.at(col, row)])
    }

    /// Heights of rows `r0 .. r1`.
    pub fn heights_of(&self, r0: usize, r1: usize) -> &'a [f32] {
        let w = self.grid.width;
        &self.heights[(r0 - self.first) * w..(r1 - self.first) * w]
    }

    /// No-data flags of rows `r0 .. r1`.
    pub fn nodata_of(&self, r0: usize, r1: usize) -> Option<&'a [bool]> {
        let w = self.grid.width;
        self.nodata
            .map(|m| &m[(r0 - self.first) * w..(r1 - self.first) * w])
    }
}
