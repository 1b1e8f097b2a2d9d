//! Anchor reachable-set grids (§4.5.5, Fig. 4.12, Fig. 4.20): every DEM cell inside a sleeve
//! with the 3-D taut tether to it — its most immediate anchor, its length on the terrain — the
//! tether's angle from up the local fall line and its elevation off the local plane, the local
//! slope, and whether the rover is controllable there (or docked at the anchor). Beside the
//! sleeve's own cells, the cells the 3-D tether itself crosses where its geodesic leaves the
//! sleeve's straight side (over a slope break; see [`ReachGrid::new`]), and the cells holding
//! the sleeve's two ends wherever in them the ends lie.
//!
//! Entry points: [`ReachGrid::new`] (one sleeve, from axel-geom's `SleeveMap`), the cell
//! accessors, the cell flags ([`IN_SLEEVE`], [`FREE`], [`CONTROLLABLE`], [`FITS`], [`USABLE`]).
//!
//! Frames: the DEM frame; tether angles in the rover's local tangent plane (see
//! [`crate::world`]'s `TetherSurface::direction_at` and `LocalFrame`).
//!
//! The cells are rasterised row by row in parallel (rayon); each cell's answer depends only on
//! the cell, so the grid is the same for any number of threads.
//!
//! May touch: [`crate::world`] (`Terrain`, `TetherSurface`, `AngleLimits`: read only),
//! axel-geom (the BTM and the sleeve's shortest-path map).

use axel_geom::geom::dist;
use axel_geom::spmap::SleeveMap;
use axel_geom::{Btm, Pt, Sleeve};
use rayon::prelude::*;

use super::reuse::reused_tether;
use crate::error::{PlanError, Result};
use crate::world::{AngleLimits, Terrain};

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

/// One cell's tether from its most immediate anchor: what depends on the anchor's point only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CellTether {
    /// 3-D length of the taut tether from the anchor to the cell, metres.
    pub(crate) from_node_m: f64,
    /// θ in the local tangent plane from up its fall line, radians (0 docked).
    pub(crate) theta_rad: f32,
    /// ε off the tether surface, radians (0 docked or lying on the ground).
    pub(crate) elevation_rad: f32,
    /// The local plane's slope, radians.
    pub(crate) alpha_rad: f32,
    /// Whether the rover holds there (Coulomb, with the tables' limits; docked: yes).
    pub(crate) holds: bool,
}

/// One cell's answer: its tether, the whole tether's length from a₀, its flags.
struct CellAnswer {
    tether: CellTether,
    length_m: f32,
    flags: u8,
}

/// What the grid keeps for one cell of the sleeve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridCell {
    /// Tree node of the most immediate anchor.
    pub(crate) node: u32,
    /// Length of the taut tether from the anchor a₀ to the cell, metres (3-D, see
    /// [`ReachGrid::new`]).
    pub(crate) tether_m: f32,
    /// Tether angle in the rover's local tangent plane from up its fall line, radians.
    pub(crate) angle: f32,
    /// The tether's elevation off the tangent plane at the rover, radians (0: on the ground).
    pub(crate) elevation: f32,
    /// The local plane's slope under the rover, radians.
    pub(crate) alpha: f32,
    /// Length of the taut tether from the most immediate anchor to the cell, metres (3-D).
    pub(crate) from_node_m: f64,
}

impl GridCell {
    const OUTSIDE: Self = Self {
        node: u32::MAX,
        tether_m: f32::NAN,
        angle: f32::NAN,
        elevation: f32::NAN,
        alpha: f32::NAN,
        from_node_m: f64::NAN,
    };
}

/// The anchor reachable-set grid of one sleeve (§4.5.5): per cell of the sleeve's bounding
/// window, the most immediate anchor, the tether length and angle, and the cell's flags.
#[derive(Debug, Clone)]
pub struct ReachGrid {
    pub(crate) col0: usize,
    pub(crate) row0: usize,
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    /// Per window cell, its index in `cells` (`u32::MAX` outside the sleeve): the sleeve is a
    /// band across a window that its wide triangles make up to ten times larger, so only the
    /// flags are kept for every window cell.
    pub(crate) slot: Vec<u32>,
    /// The sleeve's cells, row by row and by column within a row.
    pub(crate) cells: Vec<GridCell>,
    /// Window cells within the docking distance of the anchor, their tether straight to it:
    /// the rover standing on any of them has reached the anchor.
    pub(crate) dock: Vec<usize>,
    pub(crate) flags: Vec<u8>,
    pub(crate) map: SleeveMap,
    /// 3-D tether length from the anchor to each tree node, metres.
    pub(crate) node_len3_m: Vec<f64>,
}

impl ReachGrid {
    /// The grid of `sleeve` of `btm` (from its start, the anchor), with the controllable angles
    /// `limits`, the tether length `tether_length_m` and the docking distance `dock_m`;
    /// `reuse`, grids of the same planner (terrain, limits, lengths), lend each cell's tether
    /// where its most immediate anchor is the same (the first that can; [`super::reuse`]):
    /// the same grid, sooner.
    ///
    /// The tether is the 3-D taut tether of [`crate::world::TetherSurface`]: between its
    /// vertices it is the geodesic of the developable tether surface (straight when unfolded),
    /// spanning through the air over concave stretches; its length is measured along it, its
    /// direction at the rover is read in the rover's local plane (angle θ from up the local
    /// fall line, elevation ε off it), and the cell is controllable where the per-cell test
    /// ([`AngleLimits::allows_cell`]) holds with the local slope. A cell within `dock_m` of
    /// the anchor whose tether runs straight to it is the rover docked at the anchor:
    /// controllable whatever the angle.
    ///
    /// Long (about 130 lines) on purpose: its three parts — the 3-D length to every tree node,
    /// the sleeve's window of cells with the triangles crossing each row, and the parallel
    /// rasterisation of those rows — share a dozen locals (the window's bounds, the node
    /// heights) that would otherwise travel as a struct read in one place only; the comments
    /// mark the parts.
    pub fn new(
        btm: &Btm,
        sleeve: &Sleeve,
        terrain: &Terrain,
        limits: &AngleLimits,
        tether_length_m: f64,
        dock_m: f64,
        reuse: &[&ReachGrid],
    ) -> Result<Self> {
        let (tris, anchor) = (&sleeve.triangles[..], sleeve.start);
        let map = SleeveMap::new(btm, tris, anchor).ok_or(PlanError::InvalidGeometry {
            what: "sleeve triangles not adjacent",
        })?;
        let surface = terrain.tether_surface();
        // 3-D length to every tree node along the tether surface (parents before children).
        let mut node_len3_m = vec![0.0; map.node_count()];
        for n in 1..map.node_count() {
            let node = map.node(n as u32);
            let parent = node.parent as usize;
            node_len3_m[n] =
                node_len3_m[parent] + surface.length_m(map.node(parent as u32).point, node.point);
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
        let [ox, oy] = terrain.origin_m();
        let [cx, cy] = terrain.cell_m();
        let mut col_lo = ((x0 - ox) / cx).ceil().max(0.0) as usize;
        let mut row_lo = ((y0 - oy) / cy).ceil().max(0.0) as usize;
        let mut col_hi =
            (((x1 - ox) / cx).floor().max(-1.0) as i64).min(terrain.width() as i64 - 1);
        let mut row_hi =
            (((y1 - oy) / cy).floor().max(-1.0) as i64).min(terrain.height() as i64 - 1);
        // The cells holding the sleeve's two ends belong to it wherever in them the end lies
        // (step 2b): the window holds them, though an end off its cell's centre may put that
        // centre past the triangles' bounds.
        let end_cells = [sleeve.start, sleeve.end].map(|p| terrain.cell_of(p));
        for &(c, r) in end_cells.iter().flatten() {
            col_lo = col_lo.min(c);
            row_lo = row_lo.min(r);
            col_hi = col_hi.max(c as i64);
            row_hi = row_hi.max(r as i64);
        }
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
        // First each window cell's tree node (`u32::MAX` outside), then its index in `cells`.
        // Filled side by side: the window is millions of cells, and first writes fault pages.
        let mut slot = Vec::with_capacity(n);
        slot.par_extend(rayon::iter::repeat_n(u32::MAX, n));
        let mut flags = vec![0u8; n];
        // Where the tether from each tree node rests toward each row of the window (concave
        // stretches), computed the first time a cell of the node asks.
        let rests: Vec<std::sync::OnceLock<Vec<f64>>> = (0..map.node_count())
            .map(|_| std::sync::OnceLock::new())
            .collect();
        let row_range = row_lo..=(row_lo + rows.saturating_sub(1));
        // One cell's tether from tree node `nd`: a function of the cell and of the node's point
        // (and whether it is a₀, for docking) alone, so `reuse` lends it where its own cell
        // hangs from a node at the same point.
        let tether_from = |col: usize, row: usize, nd: u32| -> CellTether {
            let a = map.node(nd);
            if let Some(t) = reuse
                .iter()
                .find_map(|old| reused_tether(old, (col, row), a.point, nd == 0))
            {
                return t;
            }
            let p = [ox + col as f64 * cx, oy + row as f64 * cy];
            let h = dist(a.point, p);
            let frame = terrain.local_frame(col, row);
            let rest = rests[nd as usize]
                .get_or_init(|| surface.rest_points(a.point, row_range.clone()))[row - row_lo];
            let at = surface.direction_at(p, a.point, Some(rest), &frame);
            let docked = nd == 0 && h <= dock_m;
            let theta = if docked { 0.0 } else { at.theta_rad };
            // The Coulomb test from the vectors (no trigonometry).
            let holds = docked
                || limits.allows_cell_sin_cos(
                    frame.alpha_rad,
                    frame.slope_sin_cos(),
                    theta,
                    frame.sin_cos_of(at.dir),
                    at.elevation_sin_cos,
                );
            CellTether {
                from_node_m: at.length_m,
                theta_rad: theta as f32,
                elevation_rad: if docked { 0.0 } else { at.elevation_rad as f32 },
                alpha_rad: frame.alpha_rad as f32,
                holds,
            }
        };
        // One cell's answer, tied to tree node `nd`.
        let answer = |col: usize, row: usize, nd: u32| -> CellAnswer {
            let tether = tether_from(col, row, nd);
            let len = node_len3_m[nd as usize] + tether.from_node_m;
            let mut flags = IN_SLEEVE;
            if !terrain.blocked(col, row) {
                flags |= FREE;
            }
            if tether.holds {
                flags |= CONTROLLABLE;
            }
            if len <= tether_length_m {
                flags |= FITS;
            }
            CellAnswer {
                tether,
                length_m: len as f32,
                flags,
            }
        };
        let mut cells = Vec::new();
        if cols > 0 {
            // 1. Each cell's tree node, rows in parallel (the first triangle holding it wins).
            slot.par_chunks_mut(cols).enumerate().for_each(|(k, node)| {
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
                        node[j] = map.locate_in_near(i as usize, p, &mut hint);
                    }
                }
            });
            // 2. The tether's own cells (see `TetherSurface::geodesic_x_at`): along every tree
            // edge `p → n` the taut tether lies on the geodesic, which over a slope break bends
            // off the straight segment the sleeve's triangles are built on, out of the sleeve
            // where that segment is the sleeve's side. The cells from the segment's to the
            // geodesic's, row by row, are the rover standing on its own tether line, tied to
            // `p`: added (a blocked cell ends the row's run; cells already in the sleeve stay).
            // Each (edge, row)'s run worked out side by side (thousands of rows over a long
            // edge), then written in the serial order: edges by node, rows, columns.
            let edge_rows: Vec<(u32, usize)> = (1..map.node_count() as u32)
                .flat_map(|n| {
                    let (q, p) = (map.node(n).point, map.node(map.node(n).parent).point);
                    let (y_lo, y_hi) = (p[1].min(q[1]), p[1].max(q[1]));
                    let r_a = (((y_lo - oy) / cy).ceil().max(row_lo as f64)) as usize;
                    let r_b = (((y_hi - oy) / cy).floor() as i64).min((row_lo + rows) as i64 - 1);
                    (r_a as i64..=r_b).map(move |row| (n, row as usize))
                })
                .collect();
            let own: Vec<(usize, u32)> = edge_rows
                .par_iter()
                .with_min_len(64)
                .flat_map_iter(|&(n, row)| {
                    let (q, parent) = (map.node(n).point, map.node(n).parent);
                    let p = map.node(parent).point;
                    let y = oy + row as f64 * cy;
                    let mut run = Vec::new();
                    let Some(xg) = surface.geodesic_x_at(p, q, y) else {
                        return run.into_iter();
                    };
                    let xs = p[0] + (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]);
                    let (cs, cg) = (((xs - ox) / cx).round(), ((xg - ox) / cx).round());
                    let step = if cg >= cs { 1.0 } else { -1.0 };
                    let mut c = cs;
                    loop {
                        if c < col_lo as f64 || c >= (col_lo + cols) as f64 {
                            break;
                        }
                        let col = c as usize;
                        if terrain.blocked(col, row) {
                            break;
                        }
                        run.push(((row - row_lo) * cols + (col - col_lo), parent));
                        if c == cg {
                            break;
                        }
                        c += step;
                    }
                    run.into_iter()
                })
                .collect();
            for (j, parent) in own {
                if slot[j] == u32::MAX {
                    slot[j] = parent;
                }
            }
        }
        // 2b. The cells holding the sleeve's two ends, where their centres fall outside its
        // triangles (an end off its cell's centre, in a narrow corner of the end triangle: a
        // goal given on a cell corner): the rover on the anchor's cell hangs from the anchor,
        // on the goal's from the tether's last vertex before the goal (the SHP's).
        let last_tri = tris.len().saturating_sub(1);
        let end_nodes = [0, map.locate_in_near(last_tri, sleeve.end, &mut (0, 0))];
        for (cell, node) in end_cells.into_iter().zip(end_nodes) {
            if let Some((c, r)) = cell {
                let j = (r - row_lo) * cols + (c - col_lo);
                if slot[j] == u32::MAX {
                    slot[j] = node;
                }
            }
        }
        if cols > 0 {
            // 3. Each row's cells of the sleeve get consecutive places in `cells`, by column;
            //    then every cell's answer, rows in parallel.
            let counts: Vec<usize> = slot
                .par_chunks(cols)
                .map(|row| row.iter().filter(|&&nd| nd != u32::MAX).count())
                .collect();
            cells.par_extend(rayon::iter::repeat_n(
                GridCell::OUTSIDE,
                counts.iter().sum(),
            ));
            let mut rest: &mut [GridCell] = &mut cells;
            let mut per_row_cells = Vec::with_capacity(rows);
            let mut first = 0u32;
            for &count in &counts {
                let (this, tail) = rest.split_at_mut(count);
                per_row_cells.push((first, this));
                first += count as u32;
                rest = tail;
            }
            slot.par_chunks_mut(cols)
                .zip(flags.par_chunks_mut(cols))
                .zip(per_row_cells)
                .enumerate()
                .for_each(|(k, ((slot, fl), (first, out)))| {
                    let row = row_lo + k;
                    let mut next = 0usize;
                    for (j, s) in slot.iter_mut().enumerate() {
                        let nd = *s;
                        if nd == u32::MAX {
                            continue;
                        }
                        let c = answer(col_lo + j, row, nd);
                        out[next] = GridCell {
                            node: nd,
                            tether_m: c.length_m,
                            angle: c.tether.theta_rad,
                            elevation: c.tether.elevation_rad,
                            alpha: c.tether.alpha_rad,
                            from_node_m: c.tether.from_node_m,
                        };
                        fl[j] = c.flags;
                        *s = first + next as u32;
                        next += 1;
                    }
                });
        }
        // The cells within the docking distance of the anchor, in window order: only those in
        // the box of that radius round it (one cell wider each way) can be, so only those are
        // tested; the window is many times that box.
        let mut dock = Vec::new();
        if cols > 0 && rows > 0 {
            let span = |centre: f64, origin: f64, cell: f64, lo: usize, len: usize| {
                let first = ((centre - dock_m - origin) / cell).floor() - 1.0;
                let last = ((centre + dock_m - origin) / cell).ceil() + 1.0;
                let first = first.max(lo as f64) as usize;
                let last = last.min((lo + len - 1) as f64);
                (last >= first as f64).then_some(first..=last as usize)
            };
            if let (Some(row_span), Some(col_span)) = (
                span(anchor[1], oy, cy, row_lo, rows),
                span(anchor[0], ox, cx, col_lo, cols),
            ) {
                for r in row_span {
                    for c in col_span.clone() {
                        let i = (r - row_lo) * cols + (c - col_lo);
                        if slot[i] != u32::MAX
                            && cells[slot[i] as usize].node == 0
                            && dist(anchor, [ox + c as f64 * cx, oy + r as f64 * cy]) <= dock_m
                        {
                            dock.push(i);
                        }
                    }
                }
            }
        }
        Ok(Self {
            col0: col_lo,
            row0: row_lo,
            cols,
            rows,
            slot,
            cells,
            dock,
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
        // Millions of window cells: counted side by side.
        self.flags
            .par_iter()
            .with_min_len(1 << 16)
            .filter(|&&f| f & mask == mask)
            .count()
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

    /// The sleeve's data at window index `i`, `None` outside the sleeve.
    pub(crate) fn at(&self, i: usize) -> Option<&GridCell> {
        let k = *self.slot.get(i)?;
        (k != u32::MAX).then(|| &self.cells[k as usize])
    }

    /// The sleeve's data at window index `i`, [`GridCell::OUTSIDE`] (no node, NaN values)
    /// outside the sleeve.
    pub(crate) fn at_or_outside(&self, i: usize) -> GridCell {
        self.at(i).copied().unwrap_or(GridCell::OUTSIDE)
    }

    /// The most immediate anchor of DEM cell (col, row): its position (the anchor a₀ itself
    /// or an obstacle corner), `None` outside the sleeve.
    pub fn immediate_anchor(&self, col: usize, row: usize) -> Option<Pt> {
        let c = self.at(self.index(col, row)?)?;
        Some(self.map.node(c.node).point)
    }

    /// The tether's elevation off the local tangent plane at DEM cell (col, row), radians.
    pub fn tether_elevation_rad(&self, col: usize, row: usize) -> Option<f64> {
        let c = self.at(self.index(col, row)?)?;
        Some(f64::from(c.elevation))
    }

    /// The local plane's slope under the rover at DEM cell (col, row), radians.
    pub fn local_slope_rad(&self, col: usize, row: usize) -> Option<f64> {
        let c = self.at(self.index(col, row)?)?;
        Some(f64::from(c.alpha))
    }

    /// Tether angle at DEM cell (col, row) in its local tangent plane from up its fall line,
    /// radians.
    pub fn tether_angle_rad(&self, col: usize, row: usize) -> Option<f64> {
        let c = self.at(self.index(col, row)?)?;
        Some(f64::from(c.angle))
    }

    /// Length of the taut tether from the anchor to DEM cell (col, row), metres.
    pub fn tether_length_m(&self, col: usize, row: usize) -> Option<f64> {
        let c = self.at(self.index(col, row)?)?;
        Some(f64::from(c.tether_m))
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

#[cfg(test)]
mod tests {
    use crate::{PlanParams, Planner};
    use axel_geom::geom::dist;
    use axel_terrain::Dem;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The docking cells, tested in the box round the anchor only, are those of every
        /// window cell tested (sleeve cell hanging from a₀, centre within the docking distance
        /// of the anchor), in window order: on cells of 1 m and of 0.7 × 1.3 m, anchors off
        /// the cell centres and near the window's edge, docking distances up to 25 m.
        #[test]
        fn dock_cells_are_those_of_the_whole_window(
            anchor_x in 2.0f64..58.0,
            anchor_y in 0.5f64..10.0,
            dock_m in 0.0f64..25.0,
            cells in prop_oneof![Just([1.0, 1.0]), Just([0.7, 1.3])],
        ) {
            let [cx, cy] = cells;
            let dem = Dem::from_fn(60, 70, cx, cy, |x, y| {
                let rock = (x - 30.0).abs() < 4.0 && (y - 40.0).abs() < 4.0;
                -0.6 * y + 0.05 * x + if rock { 3.0 } else { 0.0 }
            })
            .unwrap();
            let params = PlanParams {
                docking_distance_m: Some(dock_m.max(0.5 * cx.hypot(cy) * 1.01)),
                ..PlanParams::default()
            };
            let planner = Planner::new(&dem, params).unwrap();
            let anchor = [anchor_x * cx, anchor_y * cy];
            let goal = [30.0 * cx, 65.0 * cy];
            let set = planner.sleeves(anchor, goal, 2).unwrap();
            prop_assume!(!set.sleeves.is_empty());
            for k in 0..set.sleeves.len() {
                let grid = planner.reach_grid(&set, k).unwrap();
                let dock_m = planner.params().docking_m(planner.terrain().cell_m());
                let [ox, oy] = planner.terrain().origin_m();
                let every: Vec<usize> = (0..grid.flags.len())
                    .filter(|&i| {
                        grid.at(i).is_some_and(|c| c.node == 0) && {
                            let (c, r) = grid.cell(i);
                            dist(anchor, [ox + c as f64 * cx, oy + r as f64 * cy]) <= dock_m
                        }
                    })
                    .collect();
                prop_assert_eq!(&grid.dock, &every);
                prop_assert!(!every.is_empty() || dock_m < 3.0, "no docking cell within {} m", dock_m);
            }
        }
    }
}
