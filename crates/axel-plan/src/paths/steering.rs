//! Steering along a path against the tether: at a point of a path heading `d` (a horizontal
//! DEM-frame direction), the bearing between the heading and the taut tether's direction at
//! the rover (its cell's, at the centre, as the grid judges a cell's θ), both in the rover's
//! local tangent plane (the slope frame of the local plane: angles from up its fall line),
//! against axel-dyn's [`axel_dyn::steer_bound_rad`] for the local slope and the plan's μ
//! (no bound where the rover can stand alone, tan α ≤ μ; none either leaving a₀, within the
//! docking distance / sin(bound) of it, where the path starts on a cell beside a₀). A
//! path whose every segment keeps within the bound is steerable; the first point that does
//! not is the sleeve's [`crate::model::Failure::NotSteerable`] ([`first_unsteerable`]).
//!
//! Where the shortest path is not steerable, [`steerable_path`] searches again with every
//! step within the bound (32 headings), so the planner routes around an unsteerable
//! traverse (down along the tether and back) where one exists.
//!
//! Entry points (crate-internal): [`SteerSpec`], [`steer_at`], [`first_unsteerable`],
//! [`steerable_path`].
//!
//! May touch: [`crate::reach`] (the grid, read only), [`crate::world`]'s `Terrain` and
//! `LocalFrame`, [`super::window`], `super::gridpath`'s segment test, axel-dyn's steering
//! bound.

use axel_dyn::{Rover, bearing_off_line_rad, steer_bound_rad};
use axel_geom::Pt;
use axel_geom::geom::dist;

use std::cell::RefCell;
use std::collections::BinaryHeap;

use super::gridpath::{pull_string, segment_inside};
use super::window::{Item, Window};
use crate::reach::ReachGrid;
use crate::world::{LocalFrame, Terrain};

/// What the steering test needs: the terrain (local planes, tether surface), the rover (arm
/// length, wheel base) and the wheels' friction coefficient μ (the plan's controllability
/// μ).
pub(crate) struct SteerSpec<'a> {
    pub terrain: &'a Terrain,
    pub rover: &'a Rover,
    pub mu: f64,
    /// The docking distance, metres: a path starts (and ends) on a cell within it of a₀, not
    /// at a₀ itself ([`crate::PlanParams::docking_m`]).
    pub docking_m: f64,
}

/// The steering at one point of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SteerAt {
    /// The bearing between the heading and the tether at the rover, in the local tangent
    /// plane, folded onto the arm's line, radians in [0, π/2].
    pub bearing_in_plane_rad: f64,
    /// The largest bearing there, radians (`None`: the rover stands alone, no bound).
    pub bound_in_plane_rad: Option<f64>,
    /// The grid's node of the most immediate anchor.
    pub node: u32,
    /// The local slope, radians.
    pub slope_rad: f64,
}

impl SteerAt {
    /// `bound − bearing`, radians; `None` without a bound.
    pub fn margin_rad(&self) -> Option<f64> {
        self.bound_in_plane_rad
            .map(|b| b - self.bearing_in_plane_rad)
    }
}

/// The horizontal DEM-frame direction `d` lifted onto the local plane of `frame` (its
/// vertical projection), as an angle from up the fall line (toward `across` positive).
fn heading_in_plane_rad(frame: &LocalFrame, d: [f64; 2]) -> f64 {
    let n = frame.n;
    let dz = -(n[0] * d[0] + n[1] * d[1]) / n[2];
    frame.angle_of([d[0], d[1], dz])
}

/// The tether at a point as the steering test reads it: its in-plane angle from up the local
/// fall line, the bound there, the local frame, the grid node of the most immediate anchor.
#[derive(Debug, Clone, Copy)]
struct TetherInPlane {
    theta_rad: f64,
    bound_rad: Option<f64>,
    frame: LocalFrame,
    node: u32,
}

/// The tether the grid lays to cell `i`'s most immediate anchor, its direction at the cell's
/// centre on the tether surface — the cell's, as the grid judges a cell's tether angle (a
/// point a fraction of a cell from a wrap has no meaningful angle of its own), so that the
/// search, the path's check and the waypoints read one value per cell; `None` on a cell with
/// no anchor, docked at a₀ (the rover at its anchor: the arm holds it), or so near a₀ that
/// the start's offset alone could pass the bound (below).
fn tether_at_cell(spec: &SteerSpec<'_>, grid: &ReachGrid, i: usize) -> Option<TetherInPlane> {
    let terrain = spec.terrain;
    let cell = grid.at(i)?;
    let n = cell.node;
    if n == 0 && grid.dock.contains(&i) {
        return None;
    }
    let (c, r) = grid.cell(i);
    let p = terrain.cell_centre(c, r);
    let node = grid.map.node(n);
    let frame = terrain.local_frame(c, r);
    // μ and the slope were checked with the plan's parameters and the terrain; an input
    // the bound refuses (it cannot be one here) is taken as no bound.
    let bound_rad = steer_bound_rad(spec.rover, frame.alpha_rad, spec.mu)
        .ok()
        .flatten();
    // Leaving (or coming back to) a₀: the path starts on a cell up to the docking distance
    // `e` off a₀, where the rover leaving the dock backs out along its tether's line. A line
    // passing `e` from a₀ is `asin(e / s)` off the tether at `s` from it, so within
    // `s < e / sin b_max` that offset alone can exceed the bound: the start's discretisation,
    // not the rover's heading. There the test is left out.
    if n == 0
        && let Some(b) = bound_rad
        && dist(p, node.point) * b.sin() < spec.docking_m
    {
        return None;
    }
    // θ as the grid computed it for the cell (the same direction at the same centre; kept
    // as f32): recomputing it here walked the profile's hull from the anchor to the row for
    // every sample of the path.
    Some(TetherInPlane {
        theta_rad: f64::from(cell.angle),
        bound_rad,
        frame,
        node: n,
    })
}

/// The grid's index of the cell holding `p`.
fn cell_index(spec: &SteerSpec<'_>, grid: &ReachGrid, p: Pt) -> Option<usize> {
    let (c, r) = spec.terrain.cell_of(p)?;
    grid.index(c, r)
}

impl TetherInPlane {
    fn steer(&self, d: [f64; 2]) -> SteerAt {
        SteerAt {
            bearing_in_plane_rad: bearing_off_line_rad(
                heading_in_plane_rad(&self.frame, d),
                self.theta_rad,
            ),
            bound_in_plane_rad: self.bound_rad,
            node: self.node,
            slope_rad: self.frame.alpha_rad,
        }
    }
}

/// The steering at `p` heading along the DEM-frame direction `d`, against the tether of
/// `p`'s cell ([`tether_at_cell`]); `None` where that has none, or for a zero heading.
pub(crate) fn steer_at(
    spec: &SteerSpec<'_>,
    grid: &ReachGrid,
    p: Pt,
    d: [f64; 2],
) -> Option<SteerAt> {
    if d[0].hypot(d[1]) <= 1e-12 {
        return None;
    }
    tether_at_cell(spec, grid, cell_index(spec, grid, p)?).map(|t| t.steer(d))
}

/// The first point along `line` (DEM frame) where the heading is beyond the steering bound,
/// with its steering: sampled every quarter cell along each segment (so every cell the
/// segment crosses by more than a quarter cell is met), each sample heading along its
/// segment against its cell's tether.
pub(crate) fn first_unsteerable(
    spec: &SteerSpec<'_>,
    grid: &ReachGrid,
    line: &[Pt],
) -> Option<(Pt, SteerAt)> {
    first_unsteerable_by(spec, grid, line, |i| tether_at_cell(spec, grid, i))
}

/// [`first_unsteerable`] with the cells' tethers from `tether` (the search's table).
fn first_unsteerable_by(
    spec: &SteerSpec<'_>,
    grid: &ReachGrid,
    line: &[Pt],
    tether: impl Fn(usize) -> Option<TetherInPlane>,
) -> Option<(Pt, SteerAt)> {
    let [cx, cy] = spec.terrain.cell_m();
    let step = 0.25 * cx.min(cy);
    for s in line.windows(2) {
        let len = dist(s[0], s[1]);
        let d = [s[1][0] - s[0][0], s[1][1] - s[0][1]];
        if len <= 1e-12 {
            continue;
        }
        let k = (len / step).ceil().max(1.0) as usize;
        let mut last = usize::MAX;
        for j in 0..=k {
            let t = j as f64 / k as f64;
            let p = [s[0][0] + t * d[0], s[0][1] + t * d[1]];
            let Some(i) = cell_index(spec, grid, p) else {
                continue;
            };
            if i == last {
                continue;
            }
            last = i;
            if let Some(at) = tether(i).map(|t| t.steer(d))
                && at.margin_rad().is_some_and(|m| m < 0.0)
            {
                return Some((p, at));
            }
        }
    }
    None
}

/// The steps of the steering search: every cell offset `(dc, dr)` with `max(|dc|, |dr|) ≤ 3`
/// and no common factor — the 8 neighbours and 24 longer moves, 32 headings, 8° to 18° apart
/// (on a level grid: 18.4° between (1, 0) and (3, 1), 8.1° between (1, 1) and (3, 2)) — so
/// that a bound of ~20° off a tether at any angle has a step well within it.
fn steps() -> impl Iterator<Item = (i64, i64)> {
    fn gcd(a: i64, b: i64) -> i64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    (-3i64..=3)
        .flat_map(|dc| (-3i64..=3).map(move |dr| (dc, dr)))
        .filter(|&(dc, dr)| (dc, dr) != (0, 0) && gcd(dc.abs(), dr.abs()) == 1)
}

/// One step of the search: its cell offset, its DEM-frame direction (metres) and the cells
/// its samples meet, relative to its first cell.
type Move = ((i64, i64), [f64; 2], Vec<(i64, i64)>);

/// The shortest path from window cell `from` to `to` through `inside` whose every step
/// heads within the steering bound of the tether of every cell it crosses, as
/// [`first_unsteerable`] tests it (32 headings, no corner cutting: [`segment_inside`]), straightened where the straight segment stays inside
/// and steerable ([`first_unsteerable`]); `None` when no such path exists. What the round trip
/// takes where the shortest path is not steerable: a descent that turns down along its
/// tether and back, where the straight traverse would cross it.
pub(crate) fn steerable_path(
    spec: &SteerSpec<'_>,
    grid: &ReachGrid,
    w: &Window,
    inside: &[bool],
    from: usize,
    to: usize,
) -> Option<Vec<Pt>> {
    if !inside[from] || !inside[to] {
        return None;
    }
    // The window's cells are the grid's (one index): each cell's tether, computed once when
    // the search first meets it (the search sees a fraction of a large window).
    let table: RefCell<Vec<Option<Option<TetherInPlane>>>> = RefCell::new(vec![None; inside.len()]);
    let lookup = |i: usize| {
        if i >= inside.len() {
            return None;
        }
        if let Some(t) = table.borrow()[i] {
            return t;
        }
        let t = tether_at_cell(spec, grid, i);
        table.borrow_mut()[i] = Some(t);
        t
    };
    // Each step's cells as `first_unsteerable` meets them (its samples every quarter cell,
    // relative to the step's first cell; both cells where a sample lies on a cell edge, so
    // that this test is never looser than the check of the path it builds).
    let [cx, cy] = w.cell_m;
    let quarter = 0.25 * cx.min(cy);
    let moves: Vec<Move> = steps()
        .map(|(dc, dr)| {
            let d = [dc as f64 * cx, dr as f64 * cy];
            let k = (d[0].hypot(d[1]) / quarter).ceil().max(1.0) as usize;
            let near = |v: f64| {
                let u = v + 0.5;
                let f = u.floor();
                if (u - u.round()).abs() < 1e-9 {
                    vec![u.round() as i64 - 1, u.round() as i64]
                } else {
                    vec![f as i64]
                }
            };
            let mut cells = Vec::new();
            for j in 0..=k {
                let t = j as f64 / k as f64;
                for x in near(t * dc as f64) {
                    for y in near(t * dr as f64) {
                        if !cells.contains(&(x, y)) {
                            cells.push((x, y));
                        }
                    }
                }
            }
            ((dc, dr), d, cells)
        })
        .collect();
    let step_ok = |c: i64, r: i64, d: [f64; 2], cells: &[(i64, i64)]| {
        cells.iter().all(|&(x, y)| {
            let (cc, rr) = (c + x, r + y);
            if cc < 0 || rr < 0 || cc >= w.cols as i64 || rr >= w.rows as i64 {
                return true;
            }
            lookup(rr as usize * w.cols + cc as usize)
                .is_none_or(|t| t.steer(d).margin_rad().is_none_or(|m| m >= 0.0))
        })
    };
    let goal = w.centre(to);
    let h = |i: usize| dist(w.centre(i), goal);
    let mut g = vec![f64::INFINITY; inside.len()];
    let mut prev = vec![usize::MAX; inside.len()];
    let mut heap = BinaryHeap::new();
    g[from] = 0.0;
    heap.push(Item(h(from), 0.0, from));
    while let Some(Item(_, gi, i)) = heap.pop() {
        if i == to {
            break;
        }
        if gi > g[i] {
            continue;
        }
        let (c, r) = ((i % w.cols) as i64, (i / w.cols) as i64);
        for ((dc, dr), d, cells) in &moves {
            let (nc, nr) = (c + dc, r + dr);
            if nc < 0 || nr < 0 || nc >= w.cols as i64 || nr >= w.rows as i64 {
                continue;
            }
            let j = nr as usize * w.cols + nc as usize;
            if !inside[j] {
                continue;
            }
            if !segment_inside(w, inside, i, j) || !step_ok(c, r, *d, cells) {
                continue;
            }
            let gj = gi + d[0].hypot(d[1]);
            if gj < g[j] {
                g[j] = gj;
                prev[j] = i;
                heap.push(Item(gj + h(j), gj, j));
            }
        }
    }
    if !g[to].is_finite() {
        return None;
    }
    let mut cells = vec![to];
    while let Some(&i) = cells.last() {
        if i == from {
            break;
        }
        cells.push(prev[i]);
    }
    cells.reverse();
    // String pulling as `gridpath`'s, the segment also steerable.
    let sight = |a: usize, b: usize| {
        segment_inside(w, inside, cells[a], cells[b])
            && first_unsteerable_by(
                spec,
                grid,
                &[w.centre(cells[a]), w.centre(cells[b])],
                lookup,
            )
            .is_none()
    };
    Some(
        pull_string(cells.len(), sight)
            .into_iter()
            .map(|k| w.centre(cells[k]))
            .collect(),
    )
}
