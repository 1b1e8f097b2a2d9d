//! Tether holes: the cells that can hold a taut tether, beside the rover-obstacle mask of
//! [`crate::Terrain::blocked`] (every obstacle, positive or negative, and no-data: where the
//! rover cannot drive). Two masks, one meaning each.
//!
//! Entry point: [`TetherHoles::new`]. May touch: the [`Terrain`] and the obstacle map it reads, [`crate::error`].
//!
//! A cell is a tether hole when it is
//! - a cell of a **positive obstacle** (§4.4) whose highest point rises at least the snag height
//!   above the level of the ring around it on its local plane (`peak_above_plane_m`); lower
//!   positive obstacles are ridden over by the tether (the rover still avoids them);
//! - a **rim** cell of a negative obstacle (a crater): a cell of it that itself rises at least the
//!   snag height above that ring level — the rim holds a tether although its crater, classed by
//!   its mean height, is negative;
//! - a **no-data** cell: unknown ground is never reachable and is assumed to hold the tether.
//!
//! Heights above the ring level are measured as in the detection's classification (axel-terrain
//! `classify`): on the plane of the obstacle's centroid row, h = z cos α − (y − y_c) sin α, minus
//! the ring's mean (recovered as the obstacle's mean h minus its `mean_above_ring_m`).
//!
//! # The snag height, and its default
//! A tether of diameter d pressed sideways against an edge of height h touches it at h; when
//! h < d/2 the contact normal points above the horizontal and the wrap force 2T sin(φ/2) lifts the
//! tether over the edge once tan β > μ_t (β the normal's elevation), so edges lower than about the
//! tether's radius cannot hold it; above d/2 they can, whatever the tension, because the wrap force
//! grows with T exactly as the friction that resists sliding does, and the tether's own weight
//! (newtons per metre) is negligible beside wrap forces of tens to hundreds of newtons. For Axel 2's
//! tether (strength fibres with power and communication lines, about a centimetre thick) the
//! physical threshold is therefore millimetres — below anything a DEM resolves. The smallest height
//! the terrain model reports at all is the detection's H_min (0.1 m, §4.4: smaller steps are not
//! obstacles), so the default snag height is that value, [`DEFAULT_SNAG_HEIGHT_M`]: every detected
//! positive obstacle that rises H_min above its surroundings holds the tether, as in the thesis,
//! and a crater rim counts once it rises as much, which keeps DEM noise out of the rim test. Raise
//! it for a tether known to ride over low rounded rocks; lower it only with a DEM sharper than H_min.

use super::terrain::Terrain;
use crate::error::{PlanError, Result};
use axel_terrain::{ObstacleClass, ObstacleMap};
use rayon::prelude::*;

/// The default snag height, metres (see the module doc): the detection's H_min.
pub const DEFAULT_SNAG_HEIGHT_M: f64 = 0.1;

/// Label of a no-data tether hole in [`TetherHoles::label`].
pub const NODATA_HOLE: u32 = u32::MAX;

/// What the tether-hole mask holds, counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct HoleCounts {
    /// Positive obstacles that hold the tether (rise at least the snag height).
    pub snagging_positive: usize,
    /// Positive obstacles lower than the snag height: the tether rides over them, the rover
    /// still avoids them.
    pub ridden_over_positive: usize,
    /// Negative obstacles (craters) with a rim that holds the tether.
    pub snagging_rims: usize,
    /// Rim cells in those rims.
    pub rim_cells: usize,
    /// No-data cells (unknown ground: tether holes, never reachable).
    pub nodata_cells: usize,
}

/// The tether-hole mask of a terrain (see the module doc).
///
/// Held as one bit per cell (rows padded to whole words, so rows are built side by side) and
/// the hole cells' labels as runs along each row: a wall is mostly free, so a few runs a row
/// replace a label in every cell (48 MB on a 12M-cell wall, most of it touched where
/// obstacles are spread over the wall).
#[derive(Debug, Clone)]
pub struct TetherHoles {
    width: usize,
    height: usize,
    /// Words of [`Self::bits`] per row.
    words_per_row: usize,
    /// Bit `c % 64` of word `row · words_per_row + c / 64`: whether (c, row) is a hole.
    bits: Vec<u64>,
    /// Row `r`'s runs are `runs[row_start[r] .. row_start[r + 1]]`, by column.
    row_start: Vec<usize>,
    runs: Vec<HoleRun>,
    /// Per obstacle that holds the tether, how high it rises above its ring level, metres: a
    /// positive obstacle's peak, a rim's highest cell.
    holding_height_m: std::collections::HashMap<u32, f64>,
    snag_height_m: f64,
    counts: HoleCounts,
}

/// Hole cells `c0 .. c1` of one row with one label (an obstacle id or [`NODATA_HOLE`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HoleRun {
    row: u32,
    c0: u32,
    c1: u32,
    label: u32,
}

/// The runs of `cells` (raster indices, ascending) labelled `label` on a grid `w` wide.
fn runs_of(cells: &[usize], w: usize, label: u32, out: &mut Vec<HoleRun>) {
    for &i in cells {
        let (row, c) = ((i / w) as u32, (i % w) as u32);
        match out.last_mut() {
            Some(run) if run.label == label && run.row == row && run.c1 == c => run.c1 += 1,
            _ => out.push(HoleRun {
                row,
                c0: c,
                c1: c + 1,
                label,
            }),
        }
    }
}

impl TetherHoles {
    /// The tether holes of `terrain` with its obstacles `map` and a snag height, metres.
    pub fn new(terrain: &Terrain, map: &ObstacleMap, snag_height_m: f64) -> Result<Self> {
        if !(snag_height_m.is_finite() && snag_height_m >= 0.0) {
            return Err(PlanError::InvalidParameter {
                name: "snag_height_m",
                value: snag_height_m,
                reason: "must be finite and >= 0",
            });
        }
        let (w, h) = (terrain.width(), terrain.height());
        if map.width() != w || map.height() != h {
            return Err(PlanError::InvalidGeometry {
                what: "terrain and obstacle map cover different grids",
            });
        }
        let mut counts = HoleCounts::default();
        // No-data runs, rows side by side.
        let mut runs: Vec<HoleRun> = match terrain.dem().nodata_mask() {
            None => Vec::new(),
            Some(nodata) => nodata
                .par_chunks(w.max(1))
                .enumerate()
                .flat_map_iter(|(r, row)| {
                    let cells: Vec<usize> = (0..w).filter(|&c| row[c]).map(|c| r * w + c).collect();
                    let mut out = Vec::new();
                    runs_of(&cells, w, NODATA_HOLE, &mut out);
                    out
                })
                .collect(),
        };
        counts.nodata_cells = runs.iter().map(|r| (r.c1 - r.c0) as usize).sum();
        let grid = map.labels();
        // Per obstacle: its hole cells (all of a snagging positive one, the rim of a negative).
        let per_obstacle: Vec<(u32, bool, Vec<usize>, f64)> = map
            .obstacles()
            .par_iter()
            .map(|o| {
                let b = &o.bbox;
                let cells = (b.row_min..=b.row_max)
                    .flat_map(move |r| (b.col_min..=b.col_max).map(move |c| r * w + c));
                let own = |i: &usize| grid[*i] == o.id && !terrain.is_nodata(*i);
                match o.class {
                    ObstacleClass::Positive => {
                        let snags = o.peak_above_plane_m >= snag_height_m;
                        let cells = if snags {
                            cells.filter(own).collect()
                        } else {
                            Vec::new()
                        };
                        (o.id, snags, cells, o.peak_above_plane_m)
                    }
                    ObstacleClass::Negative => {
                        let (rim, top) =
                            rim_cells(terrain, o, cells.filter(own).collect(), snag_height_m);
                        (o.id, false, rim, top)
                    }
                }
            })
            .collect();
        let mut holding_height_m = std::collections::HashMap::new();
        for (id, positive_snag, cells, top) in per_obstacle {
            if !cells.is_empty() {
                holding_height_m.insert(id, top);
            }
            let class = map.obstacle(id).map(|o| o.class);
            match class {
                Some(ObstacleClass::Positive) if positive_snag => counts.snagging_positive += 1,
                Some(ObstacleClass::Positive) => counts.ridden_over_positive += 1,
                _ if !cells.is_empty() => {
                    counts.snagging_rims += 1;
                    counts.rim_cells += cells.len();
                }
                _ => {}
            }
            runs_of(&cells, w, id, &mut runs);
        }
        // The cell sets are disjoint (an obstacle's own cells, no-data apart), so their runs
        // are too: by row and column they are the mask row by row.
        runs.par_sort_unstable_by_key(|r| (r.row, r.c0));
        let mut row_start = vec![0usize; h + 1];
        for run in &runs {
            row_start[run.row as usize + 1] += 1;
        }
        for r in 0..h {
            row_start[r + 1] += row_start[r];
        }
        let words_per_row = w.div_ceil(64);
        let mut bits = vec![0u64; words_per_row * h];
        if words_per_row > 0 {
            bits.par_chunks_mut(words_per_row)
                .enumerate()
                .for_each(|(r, words)| {
                    for run in &runs[row_start[r]..row_start[r + 1]] {
                        for c in run.c0 as usize..run.c1 as usize {
                            words[c / 64] |= 1 << (c % 64);
                        }
                    }
                });
        }
        Ok(Self {
            width: w,
            height: h,
            words_per_row,
            bits,
            row_start,
            runs,
            holding_height_m,
            snag_height_m,
            counts,
        })
    }

    /// Columns of the grid.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows of the grid.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The snag height the mask was made with, metres.
    pub fn snag_height_m(&self) -> f64 {
        self.snag_height_m
    }

    /// What the mask holds.
    pub fn counts(&self) -> HoleCounts {
        self.counts
    }

    /// How high obstacle `id` rises above the level of the ring around it where it holds the
    /// tether, metres (a positive obstacle's peak, a rim's highest cell); `None` when it holds
    /// no tether.
    pub fn holding_height_m(&self, id: u32) -> Option<f64> {
        self.holding_height_m.get(&id).copied()
    }

    /// Whether cell (col, row) holds a taut tether; the cell must lie on the grid (as an
    /// index into it would).
    pub fn is_hole(&self, col: usize, row: usize) -> bool {
        assert!(
            col < self.width && row < self.height,
            "cell ({col}, {row}) outside the grid"
        );
        (self.bits[row * self.words_per_row + col / 64] >> (col % 64)) & 1 != 0
    }

    /// Row `row` into `out` (`width()` cells): `hole` at its holes, else `free`.
    pub(crate) fn mark_row(&self, row: usize, out: &mut [u8], [free, hole]: [u8; 2]) {
        let words = &self.bits[row * self.words_per_row..(row + 1) * self.words_per_row];
        for (chunk, &word) in out.chunks_mut(64).zip(words) {
            for (k, o) in chunk.iter_mut().enumerate() {
                *o = if (word >> k) & 1 != 0 { hole } else { free };
            }
        }
    }

    /// Whether a cell whose square holds the DEM-frame point `p_in_dem` (a cell corner holds
    /// four) is a no-data hole, on `terrain`'s grid.
    pub fn nodata_touches(&self, terrain: &Terrain, p_in_dem: [f64; 2]) -> bool {
        const EPS: f64 = 1e-6;
        let [fc, fr] = terrain.dem().cell_of(p_in_dem);
        if !(fc.is_finite() && fr.is_finite()) {
            return false;
        }
        // The cells k whose square [k − ½, k + ½] holds f, clipped to 0..n.
        let span = |f: f64, n: usize| {
            let lo = (f - 0.5 - EPS).ceil().max(0.0);
            let end = ((f + 0.5 + EPS).floor() + 1.0).min(n as f64);
            if end > lo {
                lo as usize..end as usize
            } else {
                0..0
            }
        };
        span(fr, terrain.height())
            .any(|r| span(fc, terrain.width()).any(|c| self.label(c, r) == Some(NODATA_HOLE)))
    }

    /// The hole at cell (col, row): `None` (no hole), `Some(id)` an obstacle, `Some(NODATA_HOLE)`.
    pub fn label(&self, col: usize, row: usize) -> Option<u32> {
        if !self.is_hole(col, row) {
            return None;
        }
        let runs = &self.runs[self.row_start[row]..self.row_start[row + 1]];
        let k = runs.partition_point(|run| run.c1 as usize <= col);
        runs.get(k)
            .filter(|run| run.c0 as usize <= col)
            .map(|run| run.label)
    }
}

/// The cells (indices) of negative obstacle `o` that rise at least `snag_m` above its ring
/// level, and the highest such rise (metres).
fn rim_cells(
    terrain: &Terrain,
    o: &axel_terrain::Obstacle,
    cells: Vec<usize>,
    snag_m: f64,
) -> (Vec<usize>, f64) {
    if cells.is_empty() {
        return (cells, f64::NEG_INFINITY);
    }
    let w = terrain.width();
    let [oy, cy] = [terrain.origin_m()[1], terrain.cell_m()[1]];
    // The centroid row, as the classification rounds it (half up).
    let row_c =
        (((o.centroid_m[1] - oy) / cy + 0.5).floor().max(0.0) as usize).min(terrain.height() - 1);
    let alpha = terrain.slope_rad(row_c);
    let (sin_a, cos_a) = alpha.sin_cos();
    let y_c = oy + row_c as f64 * cy;
    let above = |i: usize| {
        let (c, r) = (i % w, i / w);
        terrain.cell_height(c, r) * cos_a - (oy + r as f64 * cy - y_c) * sin_a
    };
    let mean_in = cells.iter().map(|&i| above(i)).sum::<f64>() / cells.len() as f64;
    let ring_level = mean_in - o.mean_above_ring_m;
    let mut top = f64::NEG_INFINITY;
    let rim = cells
        .into_iter()
        .filter(|&i| {
            let rise = above(i) - ring_level;
            top = top.max(rise);
            rise >= snag_m
        })
        .collect();
    (rim, top)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PlanParams, Planner};
    use axel_terrain::Dem;

    /// The mask as a label per cell, written the plain way: no-data first, then each
    /// obstacle's hole cells (a snagging positive obstacle's own cells, a negative one's rim).
    fn dense_labels(terrain: &Terrain, map: &ObstacleMap, snag_m: f64) -> Vec<u32> {
        let (w, h) = (terrain.width(), terrain.height());
        let mut labels: Vec<u32> = (0..w * h)
            .map(|i| if terrain.is_nodata(i) { NODATA_HOLE } else { 0 })
            .collect();
        for o in map.obstacles() {
            let own: Vec<usize> = (0..w * h)
                .filter(|&i| map.labels()[i] == o.id && !terrain.is_nodata(i))
                .collect();
            let cells = match o.class {
                ObstacleClass::Positive if o.peak_above_plane_m >= snag_m => own,
                ObstacleClass::Positive => Vec::new(),
                ObstacleClass::Negative => rim_cells(terrain, o, own, snag_m).0,
            };
            for i in cells {
                labels[i] = o.id;
            }
        }
        labels
    }

    /// Every cell's bit, label and marked row, and the no-data count, against the dense
    /// labelling.
    fn assert_same_as_dense(dem: &Dem, snag_m: f64) -> HoleCounts {
        let planner = Planner::new(
            dem,
            PlanParams {
                snag_height_m: snag_m,
                ..PlanParams::default()
            },
        )
        .unwrap();
        let (terrain, map) = (planner.terrain(), planner.obstacles());
        let holes = TetherHoles::new(terrain, map, snag_m).unwrap();
        let want = dense_labels(terrain, map, snag_m);
        let (w, h) = (terrain.width(), terrain.height());
        for r in 0..h {
            for c in 0..w {
                let l = want[r * w + c];
                assert_eq!(holes.label(c, r), (l != 0).then_some(l), "label ({c}, {r})");
                assert_eq!(holes.is_hole(c, r), l != 0, "bit ({c}, {r})");
            }
        }
        let mut row = vec![0u8; w];
        for r in 0..h {
            holes.mark_row(r, &mut row, [7, 9]);
            for (c, &m) in row.iter().enumerate() {
                assert_eq!(
                    m,
                    if want[r * w + c] != 0 { 9 } else { 7 },
                    "row ({c}, {r})"
                );
            }
        }
        let nodata_cells = want.iter().filter(|&&l| l == NODATA_HOLE).count();
        assert_eq!(holes.counts().nodata_cells, nodata_cells);
        holes.counts()
    }

    /// A 25° wall 130 cells wide (rows of three words, the last partly used) with tall and
    /// low boxes, one at a row's end, and no-data patches (one beside a box, one at a row's
    /// end); and the crater of `tests/tether_holes.rs` whose raised rim holds the tether.
    #[test]
    fn bits_and_runs_hold_the_dense_labels() {
        let t = 25f64.to_radians().tan();
        let (w, h) = (130usize, 90usize);
        let boxes = [
            (10.0, 16.0, 10.0, 18.0, 2.0),
            (26.0, 29.0, 12.0, 15.0, 0.3),
            (60.0, 64.0, 10.0, 13.0, 1.5),
            (126.0, 129.0, 40.0, 44.0, 1.0),
        ];
        let dem = Dem::from_fn(w, h, 1.0, 1.0, |x, y| {
            let up: f64 = boxes
                .iter()
                .filter(|&&(x0, x1, y0, y1, _)| x >= x0 && x <= x1 && y >= y0 && y <= y1)
                .map(|b| b.4)
                .sum();
            -y * t + up
        })
        .unwrap();
        let mut nodata = vec![false; w * h];
        for (c, r) in [(30, 14), (31, 14), (32, 14), (129, 70), (128, 70), (0, 80)] {
            nodata[r * w + c] = true;
        }
        let (heights, _) = dem.into_parts();
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(nodata)).unwrap();
        let tall = assert_same_as_dense(&dem, 0.1);
        let low = assert_same_as_dense(&dem, 1.2);
        assert_eq!(tall.nodata_cells, 6);
        assert!(tall.snagging_positive >= 3, "{tall:?}");
        assert!(low.ridden_over_positive >= 1, "{low:?}");
        let crater = Dem::from_fn(60, 60, 1.0, 1.0, |x, y| {
            let r = ((x - 30.0).powi(2) + (y - 30.0).powi(2)).sqrt();
            -y * t
                + if r < 8.0 {
                    -4.0 * (1.0 - (r / 8.0).powi(2))
                } else if r < 11.0 {
                    1.0
                } else {
                    0.0
                }
        })
        .unwrap();
        let rim = assert_same_as_dense(&crater, 0.5);
        assert!(rim.snagging_rims == 1 && rim.rim_cells > 0, "{rim:?}");
    }
}
