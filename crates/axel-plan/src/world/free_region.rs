//! The region of a planning job traced on the grid: the free component of the band of rows
//! between the anchor's and the goal's that holds both, with the tether holes of
//! [`crate::TetherHoles`] cut out exactly along the cell edges (no convex hulls). Obstacles that
//! cross the band's border become notches of its outer ring; enclosed ones become holes.
//!
//! Entry points: [`traced_region`] (the planner's tether holes), [`traced_region_on`] (any
//! [`HoleGrid`]). May touch: the [`Terrain`] and [`TetherHoles`] it reads (`super::terrain`,
//! `super::holes`), axel-geom's `Region` (it builds one) and point helpers, [`crate::error`].
//!
//! Steps:
//! 1. the band: the rows of the anchor and the goal with one row of margin each side;
//! 2. the anchor's free component, 4-connected (tether holes are 8-connected: no tether passes
//!    between two hole cells that touch at a corner); when the goal is not in it, the error names
//!    the obstacles on the wall between them ([`PlanError::RegionSeparated`]);
//! 3. pinches — two free cells of the component that touch only at a corner, with hole cells on
//!    the other diagonal — are closed by taking one of the two free cells out (conservative: the
//!    region loses that cell), so every boundary curve is simple and the curves are disjoint;
//! 4. the boundary is traced along the cell edges with the region on the left (outer ring
//!    counter-clockwise, holes clockwise in (x, y)), a vertex wherever the direction turns, each
//!    vertex carrying the obstacle id of a hole cell at its corner;
//! 5. optional simplification by a tolerance, which only ever takes area away from the region:
//!    a vertex where the region is convex is dropped when every vertex it stood for stays within
//!    the tolerance of the new edge and the cut-off triangle (closed) holds no other ring vertex
//!    and neither the anchor nor the goal — so the rings stay simple and disjoint.

use axel_geom::geom::{orient, point_seg_distance, signed_area};
use axel_geom::{Pt, Region, RegionReport};
use rayon::prelude::*;
use std::collections::{BTreeSet, HashMap};

use super::holes::{NODATA_HOLE, TetherHoles};
use super::terrain::{Terrain, cell_of};
use crate::error::{PlanError, Result};

/// Not in the component.
const OUT: u8 = 0;
/// Free, not (yet) in the component.
const FREE: u8 = 1;
/// In the anchor's component.
const IN: u8 = 2;
/// Free but in the goal's component (only while naming a separating wall).
const GOAL: u8 = 3;

/// A ring in grid corners: its corners and the obstacle id at each.
struct Ring {
    corners: Vec<[i64; 2]>,
    ids: Vec<Option<u32>>,
}

/// The band's cells and their state.
struct Band {
    w: usize,
    r0: usize,
    rows: usize,
    state: Vec<u8>,
}

impl Band {
    fn at(&self, c: i64, rr: i64) -> u8 {
        if c < 0 || rr < 0 || c >= self.w as i64 || rr >= self.rows as i64 {
            OUT
        } else {
            self.state[rr as usize * self.w + c as usize]
        }
    }

    fn inside(&self, c: i64, rr: i64) -> bool {
        self.at(c, rr) == IN
    }

    /// Floods `mark` (≠ `over`) from `seed` over cells in state `over` (4-connected); returns
    /// the count. By spans: a seed's whole run of `over` cells along its row is marked at
    /// once, and the runs of the rows above and below it seed the next spans (a scanline
    /// fill: the same cells as cell by cell, with a stack entry per run, not per cell).
    fn flood(&mut self, seed: usize, over: u8, mark: u8) -> usize {
        debug_assert_ne!(over, mark);
        if self.state[seed] != over {
            return 0;
        }
        let w = self.w;
        let mut stack = vec![seed];
        let mut n = 0;
        while let Some(i) = stack.pop() {
            if self.state[i] != over {
                continue; // reached by another span since it was pushed
            }
            let (rr, c) = (i / w, i % w);
            let row = &mut self.state[rr * w..(rr + 1) * w];
            let (mut lo, mut hi) = (c, c);
            while lo > 0 && row[lo - 1] == over {
                lo -= 1;
            }
            while hi + 1 < w && row[hi + 1] == over {
                hi += 1;
            }
            row[lo..=hi].fill(mark);
            n += hi - lo + 1;
            for next in [rr.wrapping_sub(1), rr + 1] {
                if next >= self.rows {
                    continue;
                }
                let next_row = &self.state[next * w..(next + 1) * w];
                let mut in_run = false;
                for (x, &st) in next_row.iter().enumerate().take(hi + 1).skip(lo) {
                    let open = st == over;
                    if open && !in_run {
                        stack.push(next * w + x);
                    }
                    in_run = open;
                }
            }
        }
        n
    }
}

/// A grid of cells that are tether holes or not: what the region is traced from (its band's
/// rows are read side by side, hence `Sync`).
pub trait HoleGrid: Sync {
    /// Columns.
    fn width(&self) -> usize;
    /// Rows.
    fn height(&self) -> usize;
    /// Centre of cell (0, 0), metres.
    fn origin_m(&self) -> Pt;
    /// Cell size [x, y], metres.
    fn cell_m(&self) -> Pt;
    /// The hole at cell (col, row): `None` free, `Some(id)` an obstacle's, or
    /// `Some(NODATA_HOLE)`.
    fn hole(&self, col: usize, row: usize) -> Option<u32>;
    /// Whether cell (col, row) is a hole: [`Self::hole`]`.is_some()`, where a grid may know
    /// it sooner than the id.
    fn is_hole(&self, col: usize, row: usize) -> bool {
        self.hole(col, row).is_some()
    }
    /// Row `row` of the grid into `out` (`width()` cells): `hole` where [`Self::is_hole`],
    /// else `free`.
    fn mark_row(&self, row: usize, out: &mut [u8], [free, hole]: [u8; 2]) {
        for (c, o) in out.iter_mut().enumerate() {
            *o = if self.is_hole(c, row) { hole } else { free };
        }
    }
}

/// The planner's tether holes on its terrain.
struct PlannerHoles<'a>(&'a Terrain, &'a TetherHoles);

impl HoleGrid for PlannerHoles<'_> {
    fn width(&self) -> usize {
        self.0.width()
    }
    fn height(&self) -> usize {
        self.0.height()
    }
    fn origin_m(&self) -> Pt {
        self.0.origin_m()
    }
    fn cell_m(&self) -> Pt {
        self.0.cell_m()
    }
    fn hole(&self, col: usize, row: usize) -> Option<u32> {
        self.1.label(col, row)
    }
    fn is_hole(&self, col: usize, row: usize) -> bool {
        self.1.is_hole(col, row)
    }
    fn mark_row(&self, row: usize, out: &mut [u8], marks: [u8; 2]) {
        self.1.mark_row(row, out, marks);
    }
}

/// The positive obstacles of an obstacle map as the holes (§4.4's reading: negative obstacles
/// do not snag the tether), for [`super::RegionFromObstacles::from_obstacles`].
pub(crate) struct PositiveObstacles<'a>(pub(crate) &'a axel_terrain::ObstacleMap);

impl HoleGrid for PositiveObstacles<'_> {
    fn width(&self) -> usize {
        self.0.width()
    }
    fn height(&self) -> usize {
        self.0.height()
    }
    fn origin_m(&self) -> Pt {
        self.0.origin_m()
    }
    fn cell_m(&self) -> Pt {
        self.0.cell_m()
    }
    fn hole(&self, col: usize, row: usize) -> Option<u32> {
        let id = self.0.label(col, row).filter(|&l| l != 0)?;
        (self.0.obstacle(id)?.class == axel_terrain::ObstacleClass::Positive).then_some(id)
    }
}

/// The rows `[r0, r1]` of the band of `anchor` and `goal` (DEM frame) with one row of margin,
/// on a grid of `rows` rows whose cell (0, 0) has its centre at y = `origin_y` and whose cells
/// are `cell_y` tall.
pub(crate) fn band_rows(
    (origin_y, cell_y, rows): (f64, f64, usize),
    anchor: Pt,
    goal: Pt,
) -> (usize, usize) {
    let y_lo = origin_y - 0.5 * cell_y;
    let row =
        |y: f64| (((y - y_lo) / cell_y).floor().max(0.0) as usize).min(rows.saturating_sub(1));
    (
        row(anchor[1].min(goal[1])).saturating_sub(1),
        (row(anchor[1].max(goal[1])) + 1).min(rows.saturating_sub(1)),
    )
}

/// The traced region from `anchor` to `goal` (DEM frame, on free cells; see the module doc)
/// with the planner's tether holes, simplified by `tolerance_m` (0: the exact cell edges),
/// without the holes smaller than `min_hole_area_m2`.
pub fn traced_region(
    terrain: &Terrain,
    holes: &TetherHoles,
    anchor: Pt,
    goal: Pt,
    tolerance_m: f64,
    min_hole_area_m2: f64,
) -> Result<Region> {
    traced_region_on(
        &PlannerHoles(terrain, holes),
        anchor,
        goal,
        tolerance_m,
        min_hole_area_m2,
    )
}

/// [`traced_region`] on any [`HoleGrid`].
pub fn traced_region_on(
    grid: &dyn HoleGrid,
    anchor: Pt,
    goal: Pt,
    tolerance_m: f64,
    min_hole_area_m2: f64,
) -> Result<Region> {
    if !(tolerance_m.is_finite() && tolerance_m >= 0.0) {
        return Err(PlanError::InvalidParameter {
            name: "outline_tolerance_m",
            value: tolerance_m,
            reason: "must be finite and >= 0",
        });
    }
    let dims = (grid.width(), grid.height());
    let cell = |p: Pt, what| {
        cell_of(p, grid.origin_m(), grid.cell_m(), dims).ok_or(PlanError::PointOutsideRegion {
            what,
            x: p[0],
            y: p[1],
        })
    };
    let (ac, gc) = (cell(anchor, "anchor")?, cell(goal, "goal")?);
    let (r0, r1) = band_rows(
        (grid.origin_m()[1], grid.cell_m()[1], grid.height()),
        anchor,
        goal,
    );
    let w = grid.width();
    let rows = r1 - r0 + 1;
    let mut band = Band {
        w,
        r0,
        rows,
        state: vec![OUT; w * rows],
    };
    band.state
        .par_chunks_mut(w.max(1))
        .enumerate()
        .for_each(|(k, row)| grid.mark_row(r0 + k, row, [FREE, OUT]));
    let index = |(c, r): (usize, usize)| (r - r0) * w + c;
    let (ai, gi) = (index(ac), index(gc));
    for (what, i, p) in [("anchor", ai, anchor), ("goal", gi, goal)] {
        if band.state[i] == OUT {
            return Err(PlanError::PointOutsideRegion {
                what,
                x: p[0],
                y: p[1],
            });
        }
    }
    let mut report = RegionReport::default();
    band.flood(ai, FREE, IN);
    loop {
        if band.state[gi] != IN {
            return Err(separating_wall(&mut band, grid, gi));
        }
        let closed = close_pinches(&mut band, ai, gi);
        if closed == 0 {
            break;
        }
        report.pinch_cells_closed += closed;
        // Closing may cut the component: flood it again.
        for s in &mut band.state {
            if *s == IN {
                *s = FREE;
            }
        }
        band.flood(ai, FREE, IN);
    }
    report.free_cells = band.state.iter().map(|&s| usize::from(s == IN)).sum();
    let rings = trace(&band, grid)?;
    report.vertices_traced = rings.iter().map(|r| r.corners.len()).sum();
    // To metres.
    let (o, cm) = (grid.origin_m(), grid.cell_m());
    let to_m = |[i, j]: [i64; 2]| {
        [
            o[0] - 0.5 * cm[0] + i as f64 * cm[0],
            o[1] - 0.5 * cm[1] + (r0 as i64 + j) as f64 * cm[1],
        ]
    };
    let mut rings: Vec<(Vec<Pt>, Vec<Option<u32>>)> = rings
        .into_iter()
        .map(|r| (r.corners.into_iter().map(to_m).collect(), r.ids))
        .collect();
    if tolerance_m > 0.0 {
        simplify(&mut rings, tolerance_m, &[anchor, goal], cm);
    }
    report.vertices_kept = rings.iter().map(|r| r.0.len()).sum();
    let outer_at = rings.iter().position(|r| signed_area(&r.0) > 0.0);
    let Some(outer_at) = outer_at else {
        return Err(PlanError::InvalidGeometry {
            what: "the traced free component has no outer boundary",
        });
    };
    let (outer, outer_ids) = rings.swap_remove(outer_at);
    report.holes_given = rings.len();
    rings.retain(|r| -signed_area(&r.0) >= min_hole_area_m2);
    report.dropped_small = report.holes_given - rings.len();
    report.holes_kept = rings.len();
    report.merged_into_border = border_components(&band, grid);
    Ok(Region::from_clean_rings(outer, outer_ids, rings, report))
}

/// The tether-hole components (8-connected) of the band that touch the component and the band's
/// border: they are clipped into the outer ring.
fn border_components(band: &Band, holes: &dyn HoleGrid) -> usize {
    let (w, rows) = (band.w, band.rows);
    let top_bottom = [0, rows - 1]
        .into_iter()
        .flat_map(|rr| (0..w).map(move |c| (c, rr)));
    let sides = (0..rows).flat_map(|rr| [(0, rr), (w - 1, rr)]);
    top_bottom
        .chain(sides)
        .filter(|&(c, rr)| band.at(c as i64, rr as i64) == OUT)
        .filter_map(|(c, rr)| holes.hole(c, band.r0 + rr))
        .collect::<BTreeSet<u32>>()
        .len()
}

/// The error naming the wall between the anchor's component and the goal's.
fn separating_wall(band: &mut Band, holes: &dyn HoleGrid, gi: usize) -> PlanError {
    band.flood(gi, FREE, GOAL);
    let w = band.w as i64;
    let mut near = [BTreeSet::new(), BTreeSet::new()];
    for rr in 0..band.rows as i64 {
        for c in 0..w {
            let side = match band.at(c, rr) {
                IN => 0,
                GOAL => 1,
                _ => continue,
            };
            for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (nc, nr) = (c + dc, rr + dr);
                if nc < 0 || nr < 0 || nc >= w || nr >= band.rows as i64 {
                    continue;
                }
                if let Some(l) = holes.hole(nc as usize, band.r0 + nr as usize) {
                    near[side].insert(l);
                }
            }
        }
    }
    let both: BTreeSet<u32> = near[0].intersection(&near[1]).copied().collect();
    let wall = if both.is_empty() { &near[0] } else { &both };
    PlanError::RegionSeparated {
        obstacles: wall
            .iter()
            .copied()
            .filter(|&l| l != NODATA_HOLE)
            .take(32)
            .collect(),
        nodata: wall.contains(&NODATA_HOLE),
    }
}

/// Closes every pinch of the component (see the module doc); returns the cells closed.
fn close_pinches(band: &mut Band, ai: usize, gi: usize) -> usize {
    let w = band.w;
    let mut closed = 0;
    for rr in 0..band.rows.saturating_sub(1) {
        let mut next = 0;
        while next + 1 < w {
            let c = next;
            // A pinch needs its top cells to differ and its left cells to differ: where no
            // window of the next SPAN has both, none is a pinch, and the scan (which changes
            // nothing there) goes past them.
            if c % SPAN == 0 {
                let end = (c + SPAN).min(w - 1);
                let top = &band.state[rr * w + c..=rr * w + end];
                let bottom = &band.state[(rr + 1) * w + c..(rr + 1) * w + end];
                let maybe =
                    top.iter()
                        .zip(&top[1..])
                        .zip(bottom)
                        .fold(0u8, |any, ((&t0, &t1), &b0)| {
                            let (t0, t1, b0) = (t0 == IN, t1 == IN, b0 == IN);
                            any | (u8::from(t0 != t1) & u8::from(t0 != b0))
                        });
                if maybe == 0 {
                    next = end;
                    continue;
                }
            }
            next = c + 1;
            // The 2 × 2 window read from the rows as they stand (a cell closed earlier in the
            // scan counts as closed), as four bits: a pinch is a diagonal pair alone.
            let at = |i: usize| u8::from(band.state[i] == IN);
            let (top, bottom) = (rr * w + c, (rr + 1) * w + c);
            let q = at(top) | at(top + 1) << 1 | at(bottom) << 2 | at(bottom + 1) << 3;
            let pair = match q {
                0b1001 => [(c, rr), (c + 1, rr + 1)],
                0b0110 => [(c + 1, rr), (c, rr + 1)],
                _ => continue,
            };
            closed += usize::from(close_pinch(band, pair, [ai, gi]));
        }
    }
    closed
}

/// Closes one cell of the diagonal `pair` of a pinch: the one with fewer neighbours in the
/// component (the first on a tie), never the anchor's or the goal's cell (`ends`); whether
/// it closed one.
fn close_pinch(band: &mut Band, pair: [(usize, usize); 2], ends: [usize; 2]) -> bool {
    let w = band.w;
    let degree = |(c, rr): (usize, usize)| {
        let (c, rr) = (c as i64, rr as i64);
        [(1, 0), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .filter(|(dc, dr)| band.inside(c + dc, rr + dr))
            .count()
    };
    let idx = |(c, rr): (usize, usize)| rr * w + c;
    let mut order = pair;
    if degree(order[1]) < degree(order[0]) {
        order.swap(0, 1);
    }
    let Some(&pick) = order.iter().find(|&&p| !ends.contains(&idx(p))) else {
        return false;
    };
    band.state[idx(pick)] = OUT;
    true
}

/// Cells whose need of a closer look the band's scans test at once.
const SPAN: usize = 32;

/// Direction codes of boundary edges: +x, +y, −x, −y (grid corners; y down the rows).
const STEP: [[i64; 2]; 4] = [[1, 0], [0, 1], [-1, 0], [0, -1]];
const NONE: u8 = u8::MAX;

/// The component's boundary edges at the grid corners, `(w + 1) × (rows + 1)`: at each corner
/// the direction code of the edge leaving it with the component on its left, [`NONE`] where
/// none does; an error where two would (a pinch left).
fn edges(band: &Band) -> Result<Vec<u8>> {
    let (w, rows) = (band.w, band.rows);
    let cw = w + 1;
    let mut out = vec![NONE; cw * (rows + 1)];
    let mut set = |i: i64, j: i64, d: u8| -> Result<()> {
        let k = j as usize * cw + i as usize;
        if out[k] != NONE {
            return Err(PlanError::InvalidGeometry {
                what: "a pinch left in the traced free component",
            });
        }
        out[k] = d;
        Ok(())
    };
    // Each cell of the component's edges to cells outside it, row by row (its row and the
    // rows above and below as slices: no bounds test per neighbour).
    for rr in 0..rows {
        let row = |r: usize| &band.state[r * w..(r + 1) * w];
        let (cur, up, down) = (
            row(rr),
            (rr > 0).then(|| row(rr - 1)),
            (rr + 1 < rows).then(|| row(rr + 1)),
        );
        let mut c = 0;
        while c < w {
            // Spans of SPAN cells with no cell of the component, or inside it with their
            // neighbours all in it too, have no edge: gone past at once.
            if c % SPAN == 0 {
                let end = (c + SPAN).min(w);
                // (Folds over bytes without early exits, which vectorise.)
                let all_in = |s: &[u8]| s.iter().fold(1u8, |all, &x| all & u8::from(x == IN)) == 1;
                let none_in = cur[c..end]
                    .iter()
                    .fold(0u8, |any, &x| any | u8::from(x == IN))
                    == 0;
                // (Not at the band's sides: their cells have an edge there.)
                let interior = || {
                    c > 0
                        && end < w
                        && all_in(&cur[c - 1..=end])
                        && up.is_some_and(|u| all_in(&u[c..end]))
                        && down.is_some_and(|d| all_in(&d[c..end]))
                };
                if none_in || interior() {
                    c = end;
                    continue;
                }
            }
            if cur[c] != IN {
                c += 1;
                continue;
            }
            let (ci, ri) = (c as i64, rr as i64);
            if up.is_none_or(|u| u[c] != IN) {
                set(ci, ri, 0)?;
            }
            if !(c + 1 < w && cur[c + 1] == IN) {
                set(ci + 1, ri, 1)?;
            }
            if down.is_none_or(|d| d[c] != IN) {
                set(ci + 1, ri + 1, 2)?;
            }
            if !(c > 0 && cur[c - 1] == IN) {
                set(ci, ri + 1, 3)?;
            }
            c += 1;
        }
    }
    Ok(out)
}

/// The boundary rings of the component, along the cell edges with the component on the left.
fn trace(band: &Band, holes: &dyn HoleGrid) -> Result<Vec<Ring>> {
    let w = band.w;
    let cw = w + 1;
    let mut out = edges(band)?;
    // The obstacle id at a corner: a hole cell among the four around it (in the DEM).
    let id_at = |i: i64, j: i64| -> Option<u32> {
        let mut best: Option<u32> = None;
        for (dc, dr) in [(-1, -1), (0, -1), (-1, 0), (0, 0)] {
            let (c, r) = (i + dc, band.r0 as i64 + j + dr);
            if c < 0 || r < 0 || c >= w as i64 || r >= holes.height() as i64 {
                continue;
            }
            if band.inside(c, j + dr) {
                continue;
            }
            if let Some(l) = holes.hole(c as usize, r as usize)
                && l != NODATA_HOLE
            {
                best = Some(best.map_or(l, |b: u32| b.min(l)));
            }
        }
        best
    };
    let mut rings = Vec::new();
    let mut from = 0;
    // Each ring from its first edge in raster order (the edges of rings traced are cleared).
    while let Some(offset) = out[from..].iter().position(|&d| d != NONE) {
        let start = from + offset;
        from = start + 1;
        let mut corners = Vec::new();
        let mut k = start;
        let mut prev = NONE;
        let first = out[start];
        loop {
            let d = out[k];
            if d == NONE {
                return Err(PlanError::InvalidGeometry {
                    what: "an open boundary in the traced free component",
                });
            }
            out[k] = NONE;
            let (i, j) = ((k % cw) as i64, (k / cw) as i64);
            if d != prev {
                corners.push([i, j]);
            }
            prev = d;
            let [di, dj] = STEP[d as usize];
            k = (j + dj) as usize * cw + (i + di) as usize;
            if k == start {
                break;
            }
        }
        if prev == first && corners.len() > 1 {
            corners.remove(0);
        }
        let ids = corners.iter().map(|&[i, j]| id_at(i, j)).collect();
        rings.push(Ring { corners, ids });
    }
    Ok(rings)
}

/// A bucket grid of the live ring vertices, for the "no vertex in the cut triangle" test.
struct Buckets {
    size: f64,
    map: HashMap<(i64, i64), Vec<(u32, u32)>>,
}

impl Buckets {
    fn key(&self, p: Pt) -> (i64, i64) {
        (
            (p[0] / self.size).floor() as i64,
            (p[1] / self.size).floor() as i64,
        )
    }

    fn remove(&mut self, p: Pt, id: (u32, u32)) {
        let k = self.key(p);
        if let Some(v) = self.map.get_mut(&k) {
            v.retain(|&x| x != id);
        }
    }
}

/// Simplifies the rings in place (see the module doc, step 5).
fn simplify(rings: &mut [(Vec<Pt>, Vec<Option<u32>>)], tol: f64, keep_out: &[Pt], cell_m: Pt) {
    let size = (4.0 * tol).max(2.0 * cell_m[0].max(cell_m[1]));
    let mut buckets = Buckets {
        size,
        map: HashMap::new(),
    };
    for (ri, (pts, _)) in rings.iter().enumerate() {
        for (vi, &p) in pts.iter().enumerate() {
            let k = buckets.key(p);
            buckets
                .map
                .entry(k)
                .or_default()
                .push((ri as u32, vi as u32));
        }
    }
    // Live vertices per ring as a doubly linked list over the original indices.
    let originals: Vec<Vec<Pt>> = rings.iter().map(|r| r.0.clone()).collect();
    for ri in 0..rings.len() {
        let n = originals[ri].len();
        if n < 5 {
            continue;
        }
        let mut next: Vec<usize> = (0..n).map(|i| (i + 1) % n).collect();
        let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
        let mut alive = vec![true; n];
        let mut live = n;
        let mut changed = true;
        while changed && live > 4 {
            changed = false;
            for v in 0..n {
                if !alive[v] || live <= 4 {
                    continue;
                }
                let (u, x) = (prev[v], next[v]);
                let pts = &originals[ri];
                let (pu, pv, px) = (pts[u], pts[v], pts[x]);
                if orient(pu, pv, px) < 0 {
                    continue;
                }
                // Every vertex this edge stands for stays within the tolerance.
                let mut k = (u + 1) % n;
                let mut near = true;
                while k != x {
                    if point_seg_distance(pts[k], pu, px) > tol {
                        near = false;
                        break;
                    }
                    k = (k + 1) % n;
                }
                if !near || keep_out.iter().any(|&q| in_closed_triangle(q, pu, pv, px)) {
                    continue;
                }
                if triangle_holds_vertex(&buckets, &originals, (ri, [u, v, x]), [pu, pv, px]) {
                    continue;
                }
                alive[v] = false;
                live -= 1;
                next[u] = x;
                prev[x] = u;
                buckets.remove(pv, (ri as u32, v as u32));
                changed = true;
            }
        }
        let (pts, ids) = &mut rings[ri];
        let old_ids = std::mem::take(ids);
        let mut kept = Vec::with_capacity(live);
        for (i, &a) in alive.iter().enumerate() {
            if a {
                kept.push(i);
            }
        }
        *pts = kept.iter().map(|&i| originals[ri][i]).collect();
        *ids = kept.iter().map(|&i| old_ids[i]).collect();
    }
}

/// Whether a live vertex other than the triangle's own lies in the closed triangle.
fn triangle_holds_vertex(
    buckets: &Buckets,
    originals: &[Vec<Pt>],
    (ring, own): (usize, [usize; 3]),
    [a, b, c]: [Pt; 3],
) -> bool {
    let lo = [a[0].min(b[0]).min(c[0]), a[1].min(b[1]).min(c[1])];
    let hi = [a[0].max(b[0]).max(c[0]), a[1].max(b[1]).max(c[1])];
    let (k0, k1) = (buckets.key(lo), buckets.key(hi));
    for i in k0.0..=k1.0 {
        for j in k0.1..=k1.1 {
            let Some(list) = buckets.map.get(&(i, j)) else {
                continue;
            };
            for &(r, v) in list {
                let (r, v) = (r as usize, v as usize);
                if r == ring && own.contains(&v) {
                    continue;
                }
                let p = originals[r][v];
                if p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] {
                    continue;
                }
                if in_closed_triangle(p, a, b, c) {
                    return true;
                }
            }
        }
    }
    false
}

/// Whether `p` lies in the closed triangle (a, b, c) (any orientation, exact).
fn in_closed_triangle(p: Pt, a: Pt, b: Pt, c: Pt) -> bool {
    let (d1, d2, d3) = (orient(a, b, p), orient(b, c, p), orient(c, a, p));
    let neg = d1 < 0 || d2 < 0 || d3 < 0;
    let pos = d1 > 0 || d2 > 0 || d3 > 0;
    !(neg && pos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The cells 4-connected to `seed` through cells in state `over`, one cell at a time.
    fn reference_component(state: &[u8], w: usize, seed: usize, over: u8) -> Vec<bool> {
        let rows = state.len() / w;
        let mut seen = vec![false; state.len()];
        if state[seed] != over {
            return seen;
        }
        let mut stack = vec![seed];
        seen[seed] = true;
        while let Some(i) = stack.pop() {
            let (r, c) = (i / w, i % w);
            let near = [
                (c > 0).then(|| i - 1),
                (c + 1 < w).then(|| i + 1),
                (r > 0).then(|| i - w),
                (r + 1 < rows).then(|| i + w),
            ];
            for j in near.into_iter().flatten() {
                if !seen[j] && state[j] == over {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        seen
    }

    /// The edges cell by cell, each neighbour read through `Band::inside`.
    fn reference_edges(band: &Band) -> Result<Vec<u8>> {
        let cw = band.w + 1;
        let mut out = vec![NONE; cw * (band.rows + 1)];
        let mut set = |i: i64, j: i64, d: u8| -> Result<()> {
            let k = j as usize * cw + i as usize;
            if out[k] != NONE {
                return Err(PlanError::InvalidGeometry { what: "pinch" });
            }
            out[k] = d;
            Ok(())
        };
        for rr in 0..band.rows as i64 {
            for c in 0..band.w as i64 {
                if !band.inside(c, rr) {
                    continue;
                }
                if !band.inside(c, rr - 1) {
                    set(c, rr, 0)?;
                }
                if !band.inside(c + 1, rr) {
                    set(c + 1, rr, 1)?;
                }
                if !band.inside(c, rr + 1) {
                    set(c + 1, rr + 1, 2)?;
                }
                if !band.inside(c - 1, rr) {
                    set(c, rr + 1, 3)?;
                }
            }
        }
        Ok(out)
    }

    /// The pinches found window by window, each cell read through `Band::inside` (and closed
    /// by the same rule).
    fn reference_close_pinches(band: &mut Band, ai: usize, gi: usize) -> usize {
        let w = band.w;
        let mut closed = 0;
        for rr in 0..band.rows.saturating_sub(1) {
            for c in 0..w.saturating_sub(1) {
                let (ci, ri) = (c as i64, rr as i64);
                let q = [
                    band.inside(ci, ri),
                    band.inside(ci + 1, ri),
                    band.inside(ci, ri + 1),
                    band.inside(ci + 1, ri + 1),
                ];
                let pair = match q {
                    [true, false, false, true] => [(c, rr), (c + 1, rr + 1)],
                    [false, true, true, false] => [(c + 1, rr), (c, rr + 1)],
                    _ => continue,
                };
                closed += usize::from(close_pinch(band, pair, [ai, gi]));
            }
        }
        closed
    }

    proptest! {
        /// Closing pinches with whole spans gone past closes the cells the window-by-window
        /// scan closes, on random bands wider than several spans (diagonal contacts, chains
        /// of them where one closing makes the next, the anchor and goal cells among them).
        #[test]
        fn span_pinch_closing_is_the_window_scan(
            w in 2usize..140,
            rows in 2usize..10,
            cells in proptest::collection::vec(prop_oneof![3 => Just(IN), 2 => Just(OUT), 1 => Just(FREE)], 1400),
            ends in (any::<usize>(), any::<usize>()),
        ) {
            let state: Vec<u8> = cells[..w * rows].to_vec();
            let (ai, gi) = (ends.0 % (w * rows), ends.1 % (w * rows));
            let mut got = Band { w, r0: 0, rows, state: state.clone() };
            let mut want = Band { w, r0: 0, rows, state };
            let n = close_pinches(&mut got, ai, gi);
            prop_assert_eq!(n, reference_close_pinches(&mut want, ai, gi));
            prop_assert_eq!(got.state, want.state);
        }

        /// The edges with whole spans gone past are the edges cell by cell (or both find the
        /// same pinch), on bands wider than several spans: wide blocks of the component with
        /// holes and notches, at the band's sides too.
        #[test]
        fn span_edges_are_the_cell_edges(
            w in 1usize..140,
            rows in 1usize..12,
            holes in proptest::collection::vec((0usize..140, 0usize..12, 1usize..40, 1usize..4), 0..6),
        ) {
            let mut state = vec![IN; w * rows];
            for (c0, r0, len, h) in holes {
                for r in r0..(r0 + h).min(rows) {
                    for c in c0..(c0 + len).min(w) {
                        state[r * w + c] = OUT;
                    }
                }
            }
            let band = Band { w, r0: 0, rows, state };
            match (edges(&band), reference_edges(&band)) {
                (Ok(got), Ok(want)) => prop_assert_eq!(got, want),
                (Err(_), Err(_)) => {}
                (got, want) => prop_assert!(false, "{:?} vs {:?}", got.is_ok(), want.is_ok()),
            }
        }

        /// The span flood marks exactly the 4-connected component and counts it, leaving every
        /// other cell as it was, on random bands of free, hole and other cells (combs, spirals
        /// and diagonals arise), from any seed.
        #[test]
        fn span_flood_marks_the_component(
            w in 1usize..40,
            rows in 1usize..30,
            cells in proptest::collection::vec(prop_oneof![6 => Just(FREE), 3 => Just(OUT), 1 => Just(GOAL)], 1200),
            seed in any::<usize>(),
        ) {
            let state: Vec<u8> = cells[..w * rows].to_vec();
            let seed = seed % (w * rows);
            let want = reference_component(&state, w, seed, FREE);
            let mut band = Band { w, r0: 0, rows, state: state.clone() };
            let n = band.flood(seed, FREE, IN);
            prop_assert_eq!(n, want.iter().filter(|&&x| x).count());
            for (i, (&got, &before)) in band.state.iter().zip(&state).enumerate() {
                prop_assert_eq!(got, if want[i] { IN } else { before }, "cell {}", i);
            }
        }
    }
}
