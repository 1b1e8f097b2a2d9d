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

use rayon::prelude::*;

use super::region::{Regions, Run};
use super::{CellBox, Obstacle, ObstacleClass};
use crate::Dem;

/// One [`Obstacle`] per group of `regions`, ids 1, 2, … in order.
pub(crate) fn describe(dem: &Dem, slopes: &[f64], regions: &Regions) -> Vec<Obstacle> {
    let by_group = runs_by_group(regions);
    (0..regions.groups)
        .into_par_iter()
        .map(|g| describe_one(dem, slopes, &by_group[g], g as u32 + 1))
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

/// The table row of one obstacle from its region's runs.
fn describe_one(dem: &Dem, slopes: &[f64], runs: &[Run], id: u32) -> Obstacle {
    let w = dem.width();
    let nodata = dem.nodata_mask();
    let valid = |r: usize, c: usize| nodata.is_none_or(|m| !m[r * w + c]);
    let heights = dem.heights();
    let (mut cells, mut sum_c, mut sum_r) = (0u64, 0u64, 0u64);
    let (mut c0, mut c1) = (usize::MAX, 0);
    for run in runs {
        let r = run.row as usize;
        c0 = c0.min(run.start as usize);
        c1 = c1.max(run.end as usize - 1);
        for c in run.start as usize..run.end as usize {
            if valid(r, c) {
                cells += 1;
                sum_c += c as u64;
                sum_r += r as u64;
            }
        }
    }
    let r0 = runs.first().map_or(0, |r| r.row as usize);
    let r1 = runs.last().map_or(0, |r| r.row as usize);
    let n = cells.max(1);
    let row_c = ((2 * sum_r + n) / (2 * n)) as usize;
    let (sin_a, cos_a) = (slopes[row_c].sin(), slopes[row_c].cos());
    let y_c = dem.y_m(row_c);
    let above =
        |r: usize, c: usize| f64::from(heights[r * w + c]) * cos_a - (dem.y_m(r) - y_c) * sin_a;

    let mut sum_in = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for run in runs {
        let r = run.row as usize;
        for c in run.start as usize..run.end as usize {
            if valid(r, c) {
                let v = above(r, c);
                sum_in += v;
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    let (mut sum_ring, mut ring) = (0.0, 0u64);
    for_ring_cells(runs, dem.width(), dem.height(), |r, c| {
        if valid(r, c) {
            sum_ring += above(r, c);
            ring += 1;
        }
    });
    let mean_in = sum_in / cells as f64;
    let (class, mean_above_ring_m, peak_above_plane_m) = if ring == 0 {
        (ObstacleClass::Positive, 0.0, hi - mean_in)
    } else {
        let mean_ring = sum_ring / ring as f64;
        if mean_ring < mean_in {
            (ObstacleClass::Positive, mean_in - mean_ring, hi - mean_ring)
        } else {
            (ObstacleClass::Negative, mean_in - mean_ring, lo - mean_ring)
        }
    };
    let (cx, cy) = (dem.cell_x_m(), dem.cell_y_m());
    Obstacle {
        id,
        class,
        cells: cells as usize,
        ring_cells: ring as usize,
        bbox: CellBox {
            col_min: c0,
            col_max: c1,
            row_min: r0,
            row_max: r1,
            x_min_m: dem.x_m(c0) - 0.5 * cx,
            x_max_m: dem.x_m(c1) + 0.5 * cx,
            y_min_m: dem.y_m(r0) - 0.5 * cy,
            y_max_m: dem.y_m(r1) + 0.5 * cy,
        },
        centroid_m: [
            dem.origin_m()[0] + cx * (sum_c as f64 / n as f64),
            dem.origin_m()[1] + cy * (sum_r as f64 / n as f64),
        ],
        mean_above_ring_m,
        peak_above_plane_m,
    }
}

/// Visits, in raster order, every grid cell outside the region `runs` (raster-ordered runs
/// of one group) and 8-adjacent to it.
fn for_ring_cells(runs: &[Run], w: usize, h: usize, mut visit: impl FnMut(usize, usize)) {
    let Some(first) = runs.first() else { return };
    let r0 = first.row as usize;
    let r1 = runs.last().map_or(r0, |r| r.row as usize);
    // Runs of each row of the group.
    let row_slice = |r: usize| -> &[Run] {
        let a = runs.partition_point(|x| (x.row as usize) < r);
        let b = runs.partition_point(|x| (x.row as usize) <= r);
        &runs[a..b]
    };
    let mut dilated: Vec<(usize, usize)> = Vec::new();
    for r in r0.saturating_sub(1)..=(r1 + 1).min(h - 1) {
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
        for_ring_cells(&runs, 5, 5, |r, c| got.push((r, c)));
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
        for_ring_cells(&corner, 5, 5, |r, c| got.push((r, c)));
        assert_eq!(got, vec![(0, 1), (1, 0), (1, 1)]);
    }
}
