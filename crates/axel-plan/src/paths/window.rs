//! A window of grid cells as the path searches see it (cells of one reachable-set grid, a mask
//! of the cells inside), its 8 neighbour steps and the heap entry of the best-first searches.
//!
//! Entry points: [`Window`], [`NEIGHBOURS_8`], [`Item`]. May touch: nothing (small types).

use std::cmp::Ordering;

/// A cell window: `cols × rows` cells of size `cell_m`, the centre of window cell (0, 0) at
/// `origin_m` (DEM frame).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Window {
    pub cols: usize,
    pub rows: usize,
    pub origin_m: [f64; 2],
    pub cell_m: [f64; 2],
}

impl Window {
    pub(crate) fn centre(&self, i: usize) -> [f64; 2] {
        [
            self.origin_m[0] + (i % self.cols) as f64 * self.cell_m[0],
            self.origin_m[1] + (i / self.cols) as f64 * self.cell_m[1],
        ]
    }
}

/// The 8 neighbour steps (column, row): the straight ones, then the diagonals.
pub(crate) const NEIGHBOURS_8: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// A heap entry: `f = g + h`, then `g`, then the cell.
#[derive(PartialEq)]
pub(crate) struct Item(pub f64, pub f64, pub usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    /// Smallest `f` first; among equal `f` the deepest (largest `g`) first, which on open
    /// ground follows one line to the goal instead of widening a front of ties.
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
            .then(self.1.total_cmp(&o.1))
            .then(o.2.cmp(&self.2))
    }
}

/// Length of a cell path (centre to centre), metres.
#[cfg(test)]
pub(crate) fn path_length_m(w: &Window, cells: &[usize]) -> f64 {
    cells
        .windows(2)
        .map(|s| axel_geom::geom::dist(w.centre(s[0]), w.centre(s[1])))
        .sum()
}
