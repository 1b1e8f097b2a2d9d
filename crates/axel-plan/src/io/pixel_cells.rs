//! The DEM cells under a map view's pixels (the view's metres are the DEM frame's), worked
//! out once per column and once per row of pixels: a pixel's x depends on its column alone
//! and its y on its row alone, so the cell holding its centre, and the cells its footprint
//! covers, are a column's and a row's answers put together. The rasters (hillshade,
//! obstacles, tether holes, reach classes) read these instead of dividing and flooring at
//! each of their millions of pixels; the answers are the same expressions, so the same cells.
//!
//! Entry point: [`PixelCells`]. May touch: [`super::chart::MapView`], `crate::world`'s terrain
//! grid (its origin, cell size and dimensions; read only).

use super::chart::MapView;
use crate::world::Terrain;

/// Per column and per row of a view's pixels, their DEM cells.
pub(crate) struct PixelCells {
    /// Per pixel column: the DEM column holding its centre, `None` off the grid.
    col: Vec<Option<usize>>,
    /// Per pixel row: the DEM row holding its centre, `None` off the grid.
    row: Vec<Option<usize>>,
    /// Per pixel column: the DEM columns `[c0, c1]` under its footprint, clipped to the grid
    /// (empty, `c0 > c1`, off it), at least its own cell where it is on the grid.
    foot_col: Vec<[i64; 2]>,
    /// Per pixel row: the DEM rows `[r0, r1]` under its footprint, as `foot_col`.
    foot_row: Vec<[i64; 2]>,
}

impl PixelCells {
    /// The cells of `terrain`'s grid under `view`'s pixels.
    pub(crate) fn new(terrain: &Terrain, view: &MapView) -> Self {
        let [ox, oy] = terrain.origin_m();
        let [cx, cy] = terrain.cell_m();
        let (w, h) = (terrain.width(), terrain.height());
        let half = 0.5 / view.scale;
        // The cell holding coordinate v on an axis of n cells from o by s (as `cell_of`).
        let centre = |v: f64, o: f64, s: f64, n: usize| {
            let k = ((v - o) / s + 0.5).floor();
            (k >= 0.0 && (k as usize) < n).then_some(k as usize)
        };
        let foot = |v: f64, o: f64, s: f64, n: usize| {
            [
                ((v - half - o) / s + 0.5).floor().max(0.0) as i64,
                (((v + half - o) / s + 0.5).floor() as i64).min(n as i64 - 1),
            ]
        };
        let xs: Vec<f64> = (0..view.pw).map(|i| view.metres(i, 0)[0]).collect();
        let ys: Vec<f64> = (0..view.ph).map(|j| view.metres(0, j)[1]).collect();
        Self {
            col: xs.iter().map(|&x| centre(x, ox, cx, w)).collect(),
            row: ys.iter().map(|&y| centre(y, oy, cy, h)).collect(),
            foot_col: xs.iter().map(|&x| foot(x, ox, cx, w)).collect(),
            foot_row: ys.iter().map(|&y| foot(y, oy, cy, h)).collect(),
        }
    }

    /// The DEM cell (col, row) holding the centre of pixel (i, j), `None` off the grid.
    #[inline]
    pub(crate) fn cell(&self, i: usize, j: usize) -> Option<(usize, usize)> {
        self.col[i].zip(self.row[j])
    }

    /// The cells `[c0, c1, r0, r1]` (inclusive, clipped) under pixel (i, j)'s footprint.
    #[inline]
    pub(crate) fn footprint(&self, i: usize, j: usize) -> [i64; 4] {
        let ([c0, c1], [r0, r1]) = (self.foot_col[i], self.foot_row[j]);
        [c0, c1, r0, r1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PlanParams, Planner};
    use axel_terrain::Dem;

    /// Against the per-pixel expressions (the cell of the pixel's centre, its footprint's
    /// cells) at every pixel of views that start off the grid, end past it, and have pixels
    /// smaller and larger than a cell, on a grid whose origin and cells are not round.
    #[test]
    fn per_axis_cells_are_the_per_pixel_cells() {
        let dem = Dem::from_fn(37, 23, 0.7, 1.3, |x, y| 0.1 * x - 0.2 * y)
            .unwrap()
            .with_origin([-3.1, 5.45]);
        let planner = Planner::new(&dem, PlanParams::default()).unwrap();
        let terrain = planner.terrain();
        let [ox, oy] = terrain.origin_m();
        let [cx, cy] = terrain.cell_m();
        let (w, h) = (terrain.width() as i64, terrain.height() as i64);
        for (x0, y0, scale, pw, ph) in [
            (-6.0, 3.0, 2.3, 80, 90),
            (-3.1, 5.45, 0.4, 15, 14),
            (10.0, 20.0, 7.0, 120, 100),
        ] {
            let view = MapView {
                left: 50.0,
                top: 20.0,
                x0,
                y0,
                scale,
                pw,
                ph,
            };
            let cells = PixelCells::new(terrain, &view);
            let half = 0.5 / view.scale;
            for j in 0..ph {
                for i in 0..pw {
                    let m = view.metres(i, j);
                    assert_eq!(cells.cell(i, j), terrain.cell_of(m), "pixel ({i}, {j})");
                    let want = [
                        ((m[0] - half - ox) / cx + 0.5).floor().max(0.0) as i64,
                        (((m[0] + half - ox) / cx + 0.5).floor() as i64).min(w - 1),
                        ((m[1] - half - oy) / cy + 0.5).floor().max(0.0) as i64,
                        (((m[1] + half - oy) / cy + 0.5).floor() as i64).min(h - 1),
                    ];
                    assert_eq!(cells.footprint(i, j), want, "pixel ({i}, {j})");
                }
            }
        }
    }
}
