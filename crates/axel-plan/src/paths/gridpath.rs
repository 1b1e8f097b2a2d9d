//! Grid paths inside a set of cells: 8-connected cells (no corner cutting), with a
//! "shortest" cost (metres: jump point search, [`super::jump_point`]) or a "safest" one
//! (A*, [`super::astar`]) (metres weighted up near the set's edge, §4.7:
//! "by avoiding the edges of the anchor reachable sets, the rover can minimize lateral tether
//! forces"), then straightened where the straight segment stays inside the set.
//!
//! Entry points: [`PathCost`], [`find_path`] → a polyline of cell centres in the DEM frame.
//! May touch: [`super::window`], [`super::astar`], [`super::jump_point`], axel-geom's point
//! helpers (nothing but its inputs: a window of cells given as a mask).

use axel_geom::geom::point_seg_distance;

use super::astar::{astar_cells, clearance_m};
use super::jump_point::jump_point_path;
use super::window::Window;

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

/// The least-cost path from window cell `from` to `to` through cells with `inside` set, as
/// cell centres (DEM frame), straightened; `None` when they are not connected. `Shortest` is
/// found by jump point search ([`super::jump_point`]), `Safest` by A* over every cell.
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
        jump_point_path(w, inside, from, to)?
    };
    let straight = straighten(w, inside, &cells, weight > 0.0);
    Some(straight.iter().map(|&i| w.centre(i)).collect())
}

/// Whether every cell the segment between the centres of cells `a` and `b` passes through is
/// inside (the cells met by sampling the segment every quarter cell, and their corner
/// neighbours where it crosses diagonally: [`segment_cells`]).
pub(super) fn segment_inside(w: &Window, inside: &[bool], a: usize, b: usize) -> bool {
    let (ac, ar) = ((a % w.cols) as i64, (a / w.cols) as i64);
    let (bc, br) = ((b % w.cols) as i64, (b / w.cols) as i64);
    // Every cell met lies in the bounding box of `a` and `b`, so inside the window.
    segment_cells(bc - ac, br - ar, |x, y| {
        inside[(ar + y) as usize * w.cols + (ac + x) as usize]
    })
}

/// Calls `f` on the cells (offsets from its first cell) that the segment from a cell's centre
/// to the centre of the cell `(dc, dr)` away meets, until `f` returns false (then false):
/// the cells of its samples every quarter cell along the longer axis, and at a diagonal step
/// between two samples' cells both cells beside it, before the second (no corner cutting). Offsets, not window
/// indices, so that the same segment anywhere meets the same cells (a search's moves are
/// tabled once from it). Every cell lies in the segment's bounding box.
pub(super) fn segment_cells(dc: i64, dr: i64, mut f: impl FnMut(i64, i64) -> bool) -> bool {
    let n = (4 * dc.abs().max(dr.abs())).max(1);
    let mut last: Option<(i64, i64)> = None;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let c = (t * dc as f64 + 0.5).floor() as i64;
        let r = (t * dr as f64 + 0.5).floor() as i64;
        if last == Some((c, r)) {
            continue;
        }
        if let Some((lc, lr)) = last
            && lc != c
            && lr != r
            && (!f(c, lr) || !f(lc, r))
        {
            return false;
        }
        if !f(c, r) {
            return false;
        }
        last = Some((c, r));
    }
    true
}

/// Straightens a cell path. `Shortest`: string pulling ([`pull_string`]) — from each kept
/// cell, the farthest later cell in straight sight. `Safest`: only runs of cells that a straight segment follows within half a cell are
/// merged, so the path keeps the clearance it was found with.
fn straighten(w: &Window, inside: &[bool], cells: &[usize], keep_shape: bool) -> Vec<usize> {
    if cells.len() <= 2 {
        return cells.to_vec();
    }
    let sight = |i: usize, j: usize| {
        segment_inside(w, inside, cells[i], cells[j])
            && (!keep_shape || within_half_cell(w, &cells[i..=j]))
    };
    pull_string(cells.len(), sight)
        .into_iter()
        .map(|k| cells[k])
        .collect()
}

/// String pulling over a path of `n` points by `sight(i, j)` (point `j` in straight sight of
/// point `i`): the indices kept, from each kept point the farthest later one in sight, found
/// by bisection over the path (sight along a grid path is nearly monotone; every kept segment
/// is checked, so a wrong guess only shortens a jump). Neighbours on the path always see
/// each other.
pub(crate) fn pull_string(n: usize, sight: impl Fn(usize, usize) -> bool) -> Vec<usize> {
    if n <= 2 {
        return (0..n).collect();
    }
    let last = n - 1;
    let mut out = vec![0];
    let mut i = 0;
    while i < last {
        let best = if sight(i, last) {
            last
        } else {
            // sight(i, lo) holds, sight(i, hi) fails.
            let (mut lo, mut hi) = (i + 1, last);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if sight(i, mid) { lo = mid } else { hi = mid }
            }
            lo
        };
        out.push(best);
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
        .all(|&i| point_seg_distance(w.centre(i), a, b) <= tol)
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
        p.windows(2)
            .map(|s| axel_geom::geom::dist(s[0], s[1]))
            .sum()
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

    proptest::proptest! {
        /// The cells a segment meets run from its first cell to its last, each 4-adjacent to
        /// one met before it (no corner cut), all in its bounding box, each once.
        #[test]
        fn a_segment_meets_a_four_connected_chain_of_cells(dc in -12i64..=12, dr in -12i64..=12) {
            let mut cells: Vec<(i64, i64)> = Vec::new();
            assert!(segment_cells(dc, dr, |x, y| {
                cells.push((x, y));
                true
            }));
            proptest::prop_assert_eq!(cells.first(), Some(&(0, 0)));
            proptest::prop_assert!(cells.contains(&(dc, dr)));
            for (k, &(x, y)) in cells.iter().enumerate() {
                proptest::prop_assert!(x >= dc.min(0) && x <= dc.max(0));
                proptest::prop_assert!(y >= dr.min(0) && y <= dr.max(0));
                if k > 0 {
                    let adjacent = cells[..k].iter().any(|&(a, b)| (a - x).abs() + (b - y).abs() == 1);
                    proptest::prop_assert!(adjacent, "{:?} not 4-adjacent to a cell before it in {:?}", (x, y), cells);
                }
            }
        }
    }
}
