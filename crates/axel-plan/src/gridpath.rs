//! Grid paths inside a set of cells: 8-connected cells (no corner cutting), with a
//! "shortest" cost (metres: jump point search, [`crate::jump_point`]) or a "safest" one (A*) (metres weighted up near the set's edge, §4.7:
//! "by avoiding the edges of the anchor reachable sets, the rover can minimize lateral tether
//! forces"), then straightened where the straight segment stays inside the set.
//!
//! Entry points: [`PathCost`], [`find_path`] → a polyline of cell centres in the DEM frame.
//! May touch: nothing but its inputs (a window of cells given as a mask).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The cost a grid path minimises.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PathCost {
    /// Length, metres.
    Shortest,
    /// Length weighted by `1 + weight / (1 + clearance_m)`, the clearance being the distance
    /// from the cell to the nearest cell outside the set: paths keep away from the edges.
    Safest {
        /// How strongly the edges repel (dimensionless; 0 is `Shortest`).
        weight: f64,
    },
}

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
    fn centre(&self, i: usize) -> [f64; 2] {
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

/// Distance from every cell of the set to the nearest cell outside it (or the window's edge),
/// metres, by the two-pass 3-4 chamfer transform (within 8 % of Euclidean).
fn clearance_m(w: &Window, inside: &[bool]) -> Vec<f32> {
    let (cols, rows) = (w.cols, w.rows);
    let big = f32::MAX / 4.0;
    let mut d: Vec<f32> = inside.iter().map(|&b| if b { big } else { 0.0 }).collect();
    let (a, b) = (3.0f32, 4.0f32);
    for r in 0..rows {
        for c in 0..cols {
            let i = r * cols + c;
            if d[i] == 0.0 {
                continue;
            }
            let mut v = if c == 0 || r == 0 || c + 1 == cols {
                a
            } else {
                d[i]
            };
            if c > 0 {
                v = v.min(d[i - 1] + a);
            }
            if r > 0 {
                v = v.min(d[i - cols] + a);
                if c > 0 {
                    v = v.min(d[i - cols - 1] + b);
                }
                if c + 1 < cols {
                    v = v.min(d[i - cols + 1] + b);
                }
            }
            d[i] = v;
        }
    }
    for r in (0..rows).rev() {
        for c in (0..cols).rev() {
            let i = r * cols + c;
            if d[i] == 0.0 {
                continue;
            }
            let mut v = if r + 1 == rows { d[i].min(a) } else { d[i] };
            if c + 1 < cols {
                v = v.min(d[i + 1] + a);
            }
            if r + 1 < rows {
                v = v.min(d[i + cols] + a);
                if c + 1 < cols {
                    v = v.min(d[i + cols + 1] + b);
                }
                if c > 0 {
                    v = v.min(d[i + cols - 1] + b);
                }
            }
            d[i] = v;
        }
    }
    let cell = w.cell_m[0].min(w.cell_m[1]) as f32;
    d.iter().map(|&v| v / a * cell).collect()
}

/// The least-cost path from window cell `from` to `to` through cells with `inside` set, as
/// cell centres (DEM frame), straightened; `None` when they are not connected. `Shortest` is
/// found by jump point search ([`crate::jump_point`]), `Safest` by A* over every cell.
pub(crate) fn find_path(
    w: &Window,
    inside: &[bool],
    from: usize,
    to: usize,
    cost: PathCost,
) -> Option<Vec<[f64; 2]>> {
    if !inside[from] || !inside[to] {
        return None;
    }
    let weight = match cost {
        PathCost::Shortest => 0.0,
        PathCost::Safest { weight } => weight.max(0.0),
    };
    let cells = if weight > 0.0 {
        let clear = clearance_m(w, inside);
        astar_cells(w, inside, from, to, weight, Some(&clear))?
    } else {
        crate::jump_point::jump_point_path(w, inside, from, to)?
    };
    let straight = straighten(w, inside, &cells, weight > 0.0);
    Some(straight.iter().map(|&i| w.centre(i)).collect())
}

/// Length of a cell path (centre to centre), metres.
#[cfg(test)]
pub(crate) fn path_length_m(w: &Window, cells: &[usize]) -> f64 {
    cells
        .windows(2)
        .map(|s| crate::geom::dist(w.centre(s[0]), w.centre(s[1])))
        .sum()
}

/// A* over 8-connected cells (no corner cutting) from `from` to `to` inside the mask: every
/// cell of the least-cost path, each step's length weighted by `1 + weight / (1 + m)` with `m`
/// the mean clearance of its two cells (`clear`; unweighted without it); `None` when not
/// connected.
pub(crate) fn astar_cells(
    w: &Window,
    inside: &[bool],
    from: usize,
    to: usize,
    weight: f64,
    clear: Option<&[f32]>,
) -> Option<Vec<usize>> {
    if !inside[from] || !inside[to] {
        return None;
    }
    let (cols, rows) = (w.cols as i64, w.rows as i64);
    let [cx, cy] = w.cell_m;
    let diag = cx.hypot(cy);
    let (tc, tr) = ((to % w.cols) as i64, (to / w.cols) as i64);
    let heuristic = |i: usize| {
        let (dc, dr) = (
            ((i % w.cols) as i64 - tc).abs() as f64,
            ((i / w.cols) as i64 - tr).abs() as f64,
        );
        // Octile distance on rectangular cells: the cheapest mix of diagonal and straight
        // steps covering the offset, a lower bound on every path's length (and its cost).
        if dc > dr {
            dr * diag + (dc - dr) * cx
        } else {
            dc * diag + (dr - dc) * cy
        }
    };
    let mut g = vec![f64::INFINITY; inside.len()];
    let mut prev = vec![usize::MAX; inside.len()];
    let mut heap = BinaryHeap::new();
    g[from] = 0.0;
    heap.push(Item(heuristic(from), 0.0, from));
    while let Some(Item(_, gi, i)) = heap.pop() {
        if gi > g[i] {
            continue; // a stale entry
        }
        if i == to {
            break;
        }
        let (c, r) = ((i % w.cols) as i64, (i / w.cols) as i64);
        for (dc, dr) in NEIGHBOURS_8 {
            let (nc, nr) = (c + dc, r + dr);
            if nc < 0 || nr < 0 || nc >= cols || nr >= rows {
                continue;
            }
            let j = (nr * cols + nc) as usize;
            if !inside[j] {
                continue;
            }
            if dc != 0 && dr != 0 {
                // No corner cutting: both orthogonal neighbours must be inside too.
                let a = (r * cols + nc) as usize;
                let b = (nr * cols + c) as usize;
                if !inside[a] || !inside[b] {
                    continue;
                }
            }
            let step = match (dc != 0, dr != 0) {
                (true, true) => diag,
                (true, false) => cx,
                _ => cy,
            };
            let mult = clear.map_or(1.0, |cl| {
                let m = 0.5 * (f64::from(cl[i]) + f64::from(cl[j]));
                1.0 + weight / (1.0 + m)
            });
            let ng = gi + step * mult;
            if ng < g[j] {
                g[j] = ng;
                prev[j] = i;
                heap.push(Item(ng + heuristic(j), ng, j));
            }
        }
    }
    if !g[to].is_finite() {
        return None;
    }
    let mut cells = vec![to];
    while let Some(&last) = cells.last() {
        if last == from {
            break;
        }
        cells.push(prev[last]);
    }
    cells.reverse();
    Some(cells)
}

/// Whether every cell the segment between the centres of cells `a` and `b` passes through is
/// inside (the cells met by sampling the segment every quarter cell, and their corner
/// neighbours where it crosses diagonally).
fn segment_inside(w: &Window, inside: &[bool], a: usize, b: usize) -> bool {
    let (ac, ar) = ((a % w.cols) as f64, (a / w.cols) as f64);
    let (bc, br) = ((b % w.cols) as f64, (b / w.cols) as f64);
    let n = (((bc - ac).abs().max((br - ar).abs())) * 4.0)
        .ceil()
        .max(1.0) as usize;
    let mut last = (usize::MAX, usize::MAX);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (c, r) = (
            (ac + t * (bc - ac) + 0.5).floor() as usize,
            (ar + t * (br - ar) + 0.5).floor() as usize,
        );
        if (c, r) == last {
            continue;
        }
        if !inside[r * w.cols + c] {
            return false;
        }
        if last.0 != usize::MAX && last.0 != c && last.1 != r {
            // A diagonal step: both cells beside it must be inside (no corner cutting).
            if !inside[last.1 * w.cols + c] || !inside[r * w.cols + last.0] {
                return false;
            }
        }
        last = (c, r);
    }
    true
}

/// Straightens a cell path. `Shortest`: string pulling — from each kept cell, the farthest
/// later cell in straight sight, found by bisection over the path (sight along a grid path is
/// nearly monotone; every kept segment is checked, so a wrong guess only shortens a jump).
/// `Safest`: only runs of cells that a straight segment follows within half a cell are
/// merged, so the path keeps the clearance it was found with.
fn straighten(w: &Window, inside: &[bool], cells: &[usize], keep_shape: bool) -> Vec<usize> {
    if cells.len() <= 2 {
        return cells.to_vec();
    }
    let sight = |i: usize, j: usize| {
        segment_inside(w, inside, cells[i], cells[j])
            && (!keep_shape || within_half_cell(w, &cells[i..=j]))
    };
    let last = cells.len() - 1;
    let mut out = vec![cells[0]];
    let mut i = 0;
    while i < last {
        let best = if sight(i, last) {
            last
        } else {
            // sight(i, lo) holds (neighbours on the path always see each other), sight(i, hi) fails.
            let (mut lo, mut hi) = (i + 1, last);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if sight(i, mid) { lo = mid } else { hi = mid }
            }
            lo
        };
        out.push(cells[best]);
        i = best;
    }
    out
}

/// Whether every cell of `run` lies within half a cell of the segment from its first to its last.
fn within_half_cell(w: &Window, run: &[usize]) -> bool {
    let a = w.centre(run[0]);
    let b = w.centre(run[run.len() - 1]);
    let tol = 0.5 * w.cell_m[0].max(w.cell_m[1]) + 1e-9;
    run.iter()
        .all(|&i| crate::geom::point_seg_distance(w.centre(i), a, b) <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(cols: usize, rows: usize) -> Window {
        Window {
            cols,
            rows,
            origin_m: [0.0, 0.0],
            cell_m: [1.0, 1.0],
        }
    }

    fn length(p: &[[f64; 2]]) -> f64 {
        p.windows(2).map(|s| crate::geom::dist(s[0], s[1])).sum()
    }

    #[test]
    fn open_field_gives_the_straight_line() {
        let w = window(40, 30);
        let inside = vec![true; 40 * 30];
        let p = find_path(&w, &inside, 0, 29 * 40 + 39, PathCost::Shortest).unwrap();
        assert_eq!(p.len(), 2);
        assert!((length(&p) - 39f64.hypot(29.0)).abs() < 1e-9);
    }

    #[test]
    fn wall_with_a_gap_is_passed_through_the_gap() {
        // A wall across row 10 with a gap at columns 30..=32: the path must go through it,
        // and its length is at least the two straight legs through the gap's nearest corner.
        let w = window(40, 21);
        let mut inside = vec![true; 40 * 21];
        for c in 0..40 {
            if !(30..=32).contains(&c) {
                inside[10 * 40 + c] = false;
            }
        }
        let (from, to) = (2 * 40 + 5, 18 * 40 + 5);
        let p = find_path(&w, &inside, from, to, PathCost::Shortest).unwrap();
        assert!(
            p.iter()
                .any(|q| q[1] == 10.0 && (30.0..=32.0).contains(&q[0]))
                || p.windows(2)
                    .any(|s| (s[0][1] - 10.0) * (s[1][1] - 10.0) <= 0.0)
        );
        let lower = 25f64.hypot(8.0) + 25f64.hypot(8.0);
        assert!(length(&p) >= lower - 1e-9, "{} < {lower}", length(&p));
        assert!(length(&p) <= lower + 4.0, "{}", length(&p));
        for s in p.windows(2) {
            // Every straightened segment stays inside: sample it.
            for k in 0..=100 {
                let t = f64::from(k) / 100.0;
                let q = [
                    s[0][0] + t * (s[1][0] - s[0][0]),
                    s[0][1] + t * (s[1][1] - s[0][1]),
                ];
                let (c, r) = ((q[0] + 0.5).floor() as usize, (q[1] + 0.5).floor() as usize);
                assert!(inside[r * 40 + c], "{q:?}");
            }
        }
        assert!(find_path(&w, &vec![false; 40 * 21], from, to, PathCost::Shortest).is_none());
    }

    #[test]
    fn safest_keeps_away_from_the_edge() {
        // A corridor 21 cells wide; start and goal near its left edge: the shortest path hugs
        // the edge, the safest one moves toward the middle.
        let w = window(21, 60);
        let inside = vec![true; 21 * 60];
        let (from, to) = (2 * 21 + 1, 57 * 21 + 1);
        let short = find_path(&w, &inside, from, to, PathCost::Shortest).unwrap();
        let safe = find_path(&w, &inside, from, to, PathCost::Safest { weight: 20.0 }).unwrap();
        let mean_x = |p: &[[f64; 2]]| p.iter().map(|q| q[0]).sum::<f64>() / p.len() as f64;
        assert!(short.iter().all(|q| q[0] == 1.0));
        assert!(mean_x(&safe) > 4.0, "{}", mean_x(&safe));
    }
}
