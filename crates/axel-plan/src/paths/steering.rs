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

use std::collections::BinaryHeap;

use super::gridpath::{pull_string, segment_cells, segment_inside};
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
/// vertical projection).
fn lifted(frame: &LocalFrame, d: [f64; 2]) -> [f64; 3] {
    let n = frame.n;
    [d[0], d[1], -(n[0] * d[0] + n[1] * d[1]) / n[2]]
}

/// The horizontal DEM-frame direction `d` lifted onto the local plane of `frame`, as an
/// angle from up the fall line (toward `across` positive).
fn heading_in_plane_rad(frame: &LocalFrame, d: [f64; 2]) -> f64 {
    frame.angle_of(lifted(frame, d))
}

/// The tether at a point as the steering test reads it: its in-plane angle from up the local
/// fall line, the bound there, the local frame, the grid node of the most immediate anchor.
#[derive(Debug, Clone, Copy)]
struct TetherInPlane {
    theta_rad: f64,
    /// sin θ, cos θ.
    sin_cos_theta: [f64; 2],
    bound_rad: Option<f64>,
    /// sin of the bound.
    sin_bound: Option<f64>,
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
    let theta_rad = f64::from(cell.angle);
    let (sin_t, cos_t) = theta_rad.sin_cos();
    Some(TetherInPlane {
        theta_rad,
        sin_cos_theta: [sin_t, cos_t],
        bound_rad,
        sin_bound: bound_rad.map(f64::sin),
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
    /// Whether heading along the DEM-frame direction `d` keeps within the bound: the bearing
    /// `asin |sin(h − θ)|` at most the bound b ∈ [0, π/2], that is |sin(h − θ)| ≤ sin b (asin
    /// is increasing), tested without trigonometry — sin h and cos h are the projections of
    /// the lifted heading on `across` and `up` over its length r, so
    /// |s cos θ − c sin θ| ≤ r sin b. The one verdict of the search and of the path's check.
    fn within(&self, d: [f64; 2]) -> bool {
        let Some(sin_b) = self.sin_bound else {
            return true;
        };
        let e = lifted(&self.frame, d);
        let dot = |a: [f64; 3]| a[0] * e[0] + a[1] * e[1] + a[2] * e[2];
        let (s, c) = (dot(self.frame.across), dot(self.frame.up));
        let [sin_t, cos_t] = self.sin_cos_theta;
        (s * cos_t - c * sin_t).abs() <= sin_b * (s * s + c * c).sqrt()
    }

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
            if let Some(t) = tether_at_cell(spec, grid, i)
                && !t.within(d)
            {
                return Some((p, t.steer(d)));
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

/// One step of the search, with what it must pass, as window-index offsets from the cell it
/// leaves (every such cell lies in the step's bounding box, so in the window whenever both
/// ends are): the cells it must find inside ([`segment_cells`], as [`segment_inside`] tests a
/// segment) and the cells whose tether it must steer within (its samples every quarter cell,
/// as [`first_unsteerable`] meets them; both cells where a sample lies on a cell edge, so
/// that this test is never looser than the check of the path it builds).
struct Move {
    dc: i64,
    dr: i64,
    /// DEM-frame direction, metres (its length the step's).
    d: [f64; 2],
    len_m: f64,
    inside: Vec<isize>,
    steer: Vec<isize>,
}

impl Move {
    fn new(dc: i64, dr: i64, w: &Window) -> Self {
        let [cx, cy] = w.cell_m;
        let at = |x: i64, y: i64| y as isize * w.cols as isize + x as isize;
        let mut inside = Vec::new();
        segment_cells(dc, dr, |x, y| {
            if !inside.contains(&at(x, y)) {
                inside.push(at(x, y));
            }
            true
        });
        let d = [dc as f64 * cx, dr as f64 * cy];
        let len_m = d[0].hypot(d[1]);
        let k = (len_m / (0.25 * cx.min(cy))).ceil().max(1.0) as usize;
        let near = |v: f64| {
            let u = v + 0.5;
            if (u - u.round()).abs() < 1e-9 {
                vec![u.round() as i64 - 1, u.round() as i64]
            } else {
                vec![u.floor() as i64]
            }
        };
        let mut steer = Vec::new();
        for j in 0..=k {
            let t = j as f64 / k as f64;
            for x in near(t * dc as f64) {
                for y in near(t * dr as f64) {
                    if !steer.contains(&at(x, y)) {
                        steer.push(at(x, y));
                    }
                }
            }
        }
        Self {
            dc,
            dr,
            d,
            len_m,
            inside,
            steer,
        }
    }
}

/// The shortest path from window cell `from` to `to` through `inside` whose every step
/// heads within the steering bound of the tether of every cell it crosses, as
/// [`first_unsteerable`] tests it (32 headings, no corner cutting: [`segment_inside`]),
/// straightened where the straight segment stays inside and steerable
/// ([`first_unsteerable`]); `None` when no such path exists. What the round trip takes where
/// the shortest path is not steerable: a descent that turns down along its tether and back,
/// where the straight traverse would cross it.
///
/// Each cell's verdict for the 32 headings is computed once, when the search first meets
/// the cell, as one bit per heading (the same test as [`first_unsteerable`]'s, so the same
/// verdict): a step then tests a bit of each cell it crosses.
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
    let moves: Vec<Move> = steps().map(|(dc, dr)| Move::new(dc, dr, w)).collect();
    debug_assert!(moves.len() <= 32, "one bit per heading in a u32");
    // The window's cells are the grid's (one index). Per cell: 0 while not met, else bit 32
    // and bit k set where heading k is within the bound of the cell's tether (or the cell
    // has none, or no bound).
    let mut headings_ok = vec![0u64; inside.len()];
    let mut heading_ok = |i: usize, k: usize| {
        if headings_ok[i] == 0 {
            let bits = tether_at_cell(spec, grid, i).map_or(u32::MAX, |t| {
                moves
                    .iter()
                    .enumerate()
                    .fold(0u32, |acc, (k, m)| acc | (u32::from(t.within(m.d)) << k))
            });
            headings_ok[i] = (1 << 32) | u64::from(bits);
        }
        headings_ok[i] & (1 << k) != 0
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
        for (k, m) in moves.iter().enumerate() {
            let (nc, nr) = (c + m.dc, r + m.dr);
            if nc < 0 || nr < 0 || nc >= w.cols as i64 || nr >= w.rows as i64 {
                continue;
            }
            let j = nr as usize * w.cols + nc as usize;
            let cell = |o: isize| (i as isize + o) as usize;
            if !inside[j]
                || !m.inside.iter().all(|&o| inside[cell(o)])
                || !m.steer.iter().all(|&o| heading_ok(cell(o), k))
            {
                continue;
            }
            let gj = gi + m.len_m;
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
            && first_unsteerable(spec, grid, &[w.centre(cells[a]), w.centre(cells[b])]).is_none()
    };
    Some(
        pull_string(cells.len(), sight)
            .into_iter()
            .map(|k| w.centre(cells[k]))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The search's and the path check's trig-free verdict equals the bearing of
        /// axel-dyn's definition against the bound, on any local plane, tether and heading
        /// not within 1e-9 rad of the bound (where rounding may decide either way).
        #[test]
        fn the_trig_free_verdict_is_the_bearing_against_the_bound(
            gx in -2.0f64..2.0,
            gy in -2.0f64..2.0,
            theta in -3.1f64..3.1,
            bound in 0.01f64..1.56,
            heading in -std::f64::consts::PI..std::f64::consts::PI,
        ) {
            let frame = LocalFrame::from_gradient([gx, gy]);
            let t = TetherInPlane {
                theta_rad: theta,
                sin_cos_theta: [theta.sin(), theta.cos()],
                bound_rad: Some(bound),
                sin_bound: Some(bound.sin()),
                frame,
                node: 0,
            };
            let d = [heading.cos(), heading.sin()];
            let margin = t.steer(d).margin_rad().unwrap();
            prop_assume!(margin.abs() > 1e-9);
            prop_assert_eq!(t.within(d), margin >= 0.0, "margin {}", margin);
            // Without a bound every heading is within.
            let free = TetherInPlane { bound_rad: None, sin_bound: None, ..t };
            prop_assert!(free.within(d));
        }
    }
}
