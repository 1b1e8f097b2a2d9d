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
#[derive(Debug, Clone)]
pub struct TetherHoles {
    width: usize,
    height: usize,
    /// 0: no hole; an obstacle id; [`NODATA_HOLE`].
    labels: Vec<u32>,
    /// Per obstacle that holds the tether, how high it rises above its ring level, metres: a
    /// positive obstacle's peak, a rim's highest cell.
    holding_height_m: std::collections::HashMap<u32, f64>,
    snag_height_m: f64,
    counts: HoleCounts,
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
        let mut labels = vec![0u32; w * h];
        let mut counts = HoleCounts::default();
        for (i, l) in labels.iter_mut().enumerate() {
            if terrain.is_nodata(i) {
                *l = NODATA_HOLE;
                counts.nodata_cells += 1;
            }
        }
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
            for i in cells {
                labels[i] = id;
            }
        }
        Ok(Self {
            width: w,
            height: h,
            labels,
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

    /// Whether cell (col, row) holds a taut tether.
    pub fn is_hole(&self, col: usize, row: usize) -> bool {
        self.labels[row * self.width + col] != 0
    }

    /// The hole at cell (col, row): `None` (no hole), `Some(id)` an obstacle, `Some(NODATA_HOLE)`.
    pub fn label(&self, col: usize, row: usize) -> Option<u32> {
        let l = self.labels[row * self.width + col];
        (l != 0).then_some(l)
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
