//! Positive or negative (§4.7): each obstacle's points against the ring of points around it,
//! heights measured above the local plane; plus each obstacle's table row.
//!
//! Entry point: [`describe`] (one [`Obstacle`] per group, in id order).
//!
//! The local plane of an obstacle is the plane at the slope α of its centroid row (the mean
//! row of its labelled cells, rounded half up); the height of a point above it is
//! h = z cos α − (y − y_c) sin α (Definition 4.4's normal distance, up to a constant that
//! cancels). The ring is every cell with data that is not in the obstacle's region and is
//! 8-adjacent to it (regions are 8-separated, so the ring is free terrain). The obstacle is
//! positive when the ring's mean h is lower than the mean h of its own labelled cells,
//! negative otherwise; an obstacle without a ring (it covers its surroundings) is positive,
//! the conservative class for a tether. Sums run in raster order, so the result is the same
//! on any number of threads.
//!
//! May touch: the [`Dem`] (read only), the regions.

use std::ops::Range;

use rayon::prelude::*;

use super::grid::{Grid, Rows};
use super::region::{Regions, Run};
use super::{CellBox, Obstacle, ObstacleClass};
use crate::Dem;

/// One [`Obstacle`] per group of `regions`, ids 1, 2, … in order.
pub(crate) fn describe(dem: &Dem, slopes: &[f64], regions: &Regions) -> Vec<Obstacle> {
    let by_group = runs_by_group(regions);
    let rows = Rows::of_dem(dem);
    (0..regions.groups)
        .into_par_iter()
        .map(|g| describe_one(&rows, slopes, &by_group[g], g as u32 + 1))
        .collect()
}

/// The runs of each group, raster order inside a group.
pub(crate) fn runs_by_group(regions: &Regions) -> Vec<Vec<Run>> {
    let mut out = vec![Vec::new(); regions.groups];
    for (run, &g) in regions.runs.iter().zip(&regions.group) {
        out[g as usize].push(*run);
    }
    out
}

/// The integer statistics of one obstacle: its cells with data, their column and row sums,
/// its bounding box. Sums of integers, so the order the runs come in does not matter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tally {
    cells: u64,
    sum_c: u64,
    sum_r: u64,
    c0: usize,
    c1: usize,
    r0: usize,
    r1: usize,
}

impl Tally {
    /// Nothing counted yet.
    pub fn new() -> Self {
        Self {
            cells: 0,
            sum_c: 0,
            sum_r: 0,
            c0: usize::MAX,
            c1: 0,
            r0: usize::MAX,
            r1: 0,
        }
    }

    /// Adds one run of the region; `hole(col)` says which of its cells lack data.
    pub fn add_run(&mut self, run: &Run, hole: impl Fn(usize) -> bool) {
        let r = run.row as usize;
        self.c0 = self.c0.min(run.start as usize);
        self.c1 = self.c1.max(run.end as usize - 1);
        self.r0 = self.r0.min(r);
        self.r1 = self.r1.max(r);
        for c in run.start as usize..run.end as usize {
            if !hole(c) {
                self.cells += 1;
                self.sum_c += c as u64;
                self.sum_r += r as u64;
            }
        }
    }

    /// The obstacle's local plane: the slope of its centroid row (mean row, rounded half up).
    pub fn plane(&self, slopes: &[f64], grid: &Grid) -> LocalPlane {
        let n = self.cells.max(1);
        let row_c = ((2 * self.sum_r + n) / (2 * n)) as usize;
        LocalPlane {
            sin_a: slopes[row_c].sin(),
            cos_a: slopes[row_c].cos(),
            y_c: grid.y_m(row_c),
        }
    }
}

/// The plane heights are measured from: h = z cos α − (y − y_c) sin α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LocalPlane {
    sin_a: f64,
    cos_a: f64,
    y_c: f64,
}

impl LocalPlane {
    /// Height of a point of height `z` at `y_m` above the plane.
    #[inline]
    pub fn above(&self, z: f32, y_m: f64) -> f64 {
        f64::from(z) * self.cos_a - (y_m - self.y_c) * self.sin_a
    }
}

/// The floating-point sums of one obstacle, added in raster order (the order decides the
/// last bits, so both the in-memory and the streaming run add in that order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sums {
    sum_in: f64,
    lo: f64,
    hi: f64,
    sum_ring: f64,
    ring: u64,
}

impl Default for Sums {
    fn default() -> Self {
        Self {
            sum_in: 0.0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            sum_ring: 0.0,
            ring: 0,
        }
    }
}

impl Sums {
    /// Adds a point of the obstacle, `v` above its plane.
    #[inline]
    pub fn add_in(&mut self, v: f64) {
        self.sum_in += v;
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
    }

    /// Adds a point of its ring, `v` above its plane.
    #[inline]
    pub fn add_ring(&mut self, v: f64) {
        self.sum_ring += v;
        self.ring += 1;
    }
}

/// The table row of obstacle `id` from its tally and sums.
pub(crate) fn finish(id: u32, t: &Tally, s: &Sums, grid: &Grid) -> Obstacle {
    let n = t.cells.max(1);
    let mean_in = s.sum_in / t.cells as f64;
    let (class, mean_above_ring_m, peak_above_plane_m) = if s.ring == 0 {
        (ObstacleClass::Positive, 0.0, s.hi - mean_in)
    } else {
        let mean_ring = s.sum_ring / s.ring as f64;
        if mean_ring < mean_in {
            (
                ObstacleClass::Positive,
                mean_in - mean_ring,
                s.hi - mean_ring,
            )
        } else {
            (
                ObstacleClass::Negative,
                mean_in - mean_ring,
                s.lo - mean_ring,
            )
        }
    };
    let [cx, cy] = grid.cell_m;
    let (c0, c1, r0, r1) = (t.c0, t.c1, t.r0, t.r1);
    Obstacle {
        id,
        class,
        cells: t.cells as usize,
        ring_cells: s.ring as usize,
        bbox: CellBox {
            col_min: c0,
            col_max: c1,
            row_min: r0,
            row_max: r1,
            x_min_m: grid.x_m(c0) - 0.5 * cx,
            x_max_m: grid.x_m(c1) + 0.5 * cx,
            y_min_m: grid.y_m(r0) - 0.5 * cy,
            y_max_m: grid.y_m(r1) + 0.5 * cy,
        },
        centroid_m: [
            grid.origin_m[0] + cx * (t.sum_c as f64 / n as f64),
            grid.origin_m[1] + cy * (t.sum_r as f64 / n as f64),
        ],
        mean_above_ring_m,
        peak_above_plane_m,
    }
}

/// Adds to `sums` the points of the region `runs` (raster-ordered runs of one group) and of
/// its ring that lie in rows `row_range` of `rows`, in raster order.
pub(crate) fn add_rows(
    rows: &Rows<'_>,
    runs: &[Run],
    plane: &LocalPlane,
    row_range: Range<usize>,
    sums: &mut Sums,
) {
    let g = &rows.grid;
    let a = runs.partition_point(|x| (x.row as usize) < row_range.start);
    let b = runs.partition_point(|x| (x.row as usize) < row_range.end);
    for run in &runs[a..b] {
        let r = run.row as usize;
        let y = g.y_m(r);
        for c in run.start as usize..run.end as usize {
            if !rows.hole(c, r) {
                sums.add_in(plane.above(rows.z(c, r), y));
            }
        }
    }
    for_ring_cells(runs, g.width, g.height, row_range, |r, c| {
        if !rows.hole(c, r) {
            sums.add_ring(plane.above(rows.z(c, r), g.y_m(r)));
        }
    });
}

/// The table row of one obstacle from its region's runs.
fn describe_one(rows: &Rows<'_>, slopes: &[f64], runs: &[Run], id: u32) -> Obstacle {
    let mut tally = Tally::new();
    for run in runs {
        tally.add_run(run, |c| rows.hole(c, run.row as usize));
    }
    let plane = tally.plane(slopes, &rows.grid);
    let mut sums = Sums::default();
    add_rows(rows, runs, &plane, 0..rows.grid.height, &mut sums);
    finish(id, &tally, &sums, &rows.grid)
}

/// Visits, in raster order, every grid cell of rows `only` outside the region `runs`
/// (raster-ordered runs of one group) and 8-adjacent to it.
fn for_ring_cells(
    runs: &[Run],
    w: usize,
    h: usize,
    only: Range<usize>,
    mut visit: impl FnMut(usize, usize),
) {
    let Some(first) = runs.first() else { return };
    let r0 = first.row as usize;
    let r1 = runs.last().map_or(r0, |r| r.row as usize);
    let (lo, hi) = (
        r0.saturating_sub(1).max(only.start),
        (r1 + 1).min(h - 1).min(only.end.saturating_sub(1)),
    );
    if only.is_empty() || lo > hi {
        return;
    }
    // Runs of each row of the group.
    let row_slice = |r: usize| -> &[Run] {
        let a = runs.partition_point(|x| (x.row as usize) < r);
        let b = runs.partition_point(|x| (x.row as usize) <= r);
        &runs[a..b]
    };
    let mut dilated: Vec<(usize, usize)> = Vec::new();
    for r in lo..=hi {
        dilated.clear();
        for rr in r.saturating_sub(1)..=(r + 1) {
            for run in row_slice(rr) {
                dilated.push((
                    (run.start as usize).saturating_sub(1),
                    (run.end as usize + 1).min(w),
                ));
            }
        }
        dilated.sort_unstable();
        let own = row_slice(r);
        let mut k = 0;
        let mut next_col = 0;
        for &(s, e) in &dilated {
            for c in s.max(next_col)..e {
                while k < own.len() && (own[k].end as usize) <= c {
                    k += 1;
                }
                let inside = k < own.len() && (own[k].start as usize) <= c;
                if !inside {
                    visit(r, c);
                }
            }
            next_col = next_col.max(e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_of_one_cell_is_its_eight_neighbours() {
        let runs = [Run {
            row: 2,
            start: 2,
            end: 3,
        }];
        let mut got = Vec::new();
        for_ring_cells(&runs, 5, 5, 0..5, |r, c| got.push((r, c)));
        assert_eq!(
            got,
            vec![
                (1, 1),
                (1, 2),
                (1, 3),
                (2, 1),
                (2, 3),
                (3, 1),
                (3, 2),
                (3, 3)
            ]
        );
        let corner = [Run {
            row: 0,
            start: 0,
            end: 1,
        }];
        got.clear();
        for_ring_cells(&corner, 5, 5, 0..5, |r, c| got.push((r, c)));
        assert_eq!(got, vec![(0, 1), (1, 0), (1, 1)]);
    }
}
