//! Jump point search (Harabor & Grastien, AAAI 2011) for the "shortest" grid path: the same
//! least-length 8-connected path as A* with no corner cutting, found by expanding only the
//! cells where an optimal path may turn (jump points) and scanning straight runs in between.
//!
//! The variant is the one without corner cutting (a diagonal step needs both orthogonal
//! neighbours inside, as [`super::astar`]'s A*): moving straight, a cell is a jump point when
//! a cell beside it is inside but the one beside its predecessor is not (the only way round
//! that corner passes through it); moving diagonally, a cell is a jump point when a straight
//! scan from it along either component finds one. Every step type has one fixed cost (the
//! cells may be rectangular), so the usual argument holds: among the shortest paths there is
//! one that moves diagonally first and only turns at jump points.
//!
//! Entry point: [`jump_point_path`] → every cell of the path (the runs between jump points
//! filled in). The A* of [`super::astar`] is its oracle in the tests (equal lengths).
//!
//! May touch: [`super::window`] (nothing but its inputs: a cell window given as a mask).

use std::collections::{BinaryHeap, HashMap};

use super::window::{Item, NEIGHBOURS_8, Window};

/// Step lengths: across (x), down (y), diagonal, metres.
#[derive(Debug, Clone, Copy)]
struct Steps {
    x: f64,
    y: f64,
    diag: f64,
}

/// The mask as a grid with signed cell coordinates (outside the window is outside).
struct Grid<'a> {
    cols: i64,
    rows: i64,
    inside: &'a [bool],
}

impl Grid<'_> {
    fn free(&self, c: i64, r: i64) -> bool {
        c >= 0
            && r >= 0
            && c < self.cols
            && r < self.rows
            && self.inside[(r * self.cols + c) as usize]
    }

    fn index(&self, c: i64, r: i64) -> usize {
        (r * self.cols + c) as usize
    }

    /// Whether the step from (c, r) by (dc, dr) is allowed: the target inside and, on a
    /// diagonal, both orthogonal neighbours too.
    fn can_step(&self, c: i64, r: i64, dc: i64, dr: i64) -> bool {
        self.free(c + dc, r + dr)
            && (dc == 0 || dr == 0 || (self.free(c + dc, r) && self.free(c, r + dr)))
    }

    /// The first jump point from (c, r) moving straight by (dc, dr), `None` when the run
    /// ends at the mask's edge.
    fn jump_straight(
        &self,
        mut c: i64,
        mut r: i64,
        dc: i64,
        dr: i64,
        goal: (i64, i64),
    ) -> Option<(i64, i64)> {
        loop {
            if !self.free(c + dc, r + dr) {
                return None;
            }
            c += dc;
            r += dr;
            if (c, r) == goal {
                return Some((c, r));
            }
            let forced = if dc != 0 {
                (self.free(c, r - 1) && !self.free(c - dc, r - 1))
                    || (self.free(c, r + 1) && !self.free(c - dc, r + 1))
            } else {
                (self.free(c - 1, r) && !self.free(c - 1, r - dr))
                    || (self.free(c + 1, r) && !self.free(c + 1, r - dr))
            };
            if forced {
                return Some((c, r));
            }
        }
    }

    /// The first jump point from (c, r) moving by (dc, dr) (straight or diagonal).
    fn jump(
        &self,
        mut c: i64,
        mut r: i64,
        dc: i64,
        dr: i64,
        goal: (i64, i64),
    ) -> Option<(i64, i64)> {
        if dc == 0 || dr == 0 {
            return self.jump_straight(c, r, dc, dr, goal);
        }
        loop {
            if !self.can_step(c, r, dc, dr) {
                return None;
            }
            c += dc;
            r += dr;
            if (c, r) == goal
                || self.jump_straight(c, r, dc, 0, goal).is_some()
                || self.jump_straight(c, r, 0, dr, goal).is_some()
            {
                return Some((c, r));
            }
        }
    }
}

/// The directions worth scanning from (c, r) reached moving by (dc, dr) (pruned
/// neighbours, with the forced ones); every direction from the start.
fn directions(g: &Grid<'_>, c: i64, r: i64, dir: Option<(i64, i64)>) -> Vec<(i64, i64)> {
    let Some((dc, dr)) = dir else {
        return NEIGHBOURS_8.to_vec();
    };
    if dc != 0 && dr != 0 {
        // Reached diagonally: both cells behind were inside, so nothing is forced.
        return vec![(dc, 0), (0, dr), (dc, dr)];
    }
    // Reached straight: on, and round each side that opens.
    let mut out = vec![(dc, dr)];
    let sides = if dc != 0 {
        [(0, 1), (0, -1)]
    } else {
        [(1, 0), (-1, 0)]
    };
    for (sc, sr) in sides {
        if g.free(c + sc, r + sr) {
            out.push((sc, sr));
            out.push((dc + sc, dr + sr));
        }
    }
    out
}

/// The shortest 8-connected path (no corner cutting) from window cell `from` to `to` through
/// cells with `inside` set, as every cell it passes; `None` when they are not connected.
pub(crate) fn jump_point_path(
    w: &Window,
    inside: &[bool],
    from: usize,
    to: usize,
) -> Option<Vec<usize>> {
    if !inside[from] || !inside[to] {
        return None;
    }
    let grid = Grid {
        cols: w.cols as i64,
        rows: w.rows as i64,
        inside,
    };
    let steps = Steps {
        x: w.cell_m[0],
        y: w.cell_m[1],
        diag: w.cell_m[0].hypot(w.cell_m[1]),
    };
    let at = |i: usize| ((i % w.cols) as i64, (i / w.cols) as i64);
    let goal = at(to);
    // The octile distance: the exact length between two cells joined by a clear run, and a
    // lower bound on any path's otherwise.
    let octile = |a: (i64, i64), b: (i64, i64)| {
        let (dc, dr) = (((a.0 - b.0).abs()) as f64, ((a.1 - b.1).abs()) as f64);
        if dc > dr {
            dr * steps.diag + (dc - dr) * steps.x
        } else {
            dc * steps.diag + (dr - dc) * steps.y
        }
    };
    let mut best: HashMap<usize, (f64, usize)> = HashMap::new();
    let mut heap = BinaryHeap::new();
    best.insert(from, (0.0, usize::MAX));
    heap.push(Item(octile(at(from), goal), 0.0, from));
    let mut reached = false;
    while let Some(Item(_, gi, i)) = heap.pop() {
        if best.get(&i).is_some_and(|&(g, _)| gi > g) {
            continue; // a stale entry
        }
        if i == to {
            reached = true;
            break;
        }
        let (c, r) = at(i);
        let parent = best[&i].1;
        let dir = (parent != usize::MAX).then(|| {
            let (pc, pr) = at(parent);
            ((c - pc).signum(), (r - pr).signum())
        });
        for (dc, dr) in directions(&grid, c, r, dir) {
            let Some(j) = grid.jump(c, r, dc, dr, goal) else {
                continue;
            };
            let ng = gi + octile((c, r), j);
            let j = grid.index(j.0, j.1);
            if best.get(&j).is_none_or(|&(g, _)| ng < g) {
                best.insert(j, (ng, i));
                heap.push(Item(ng + octile(at(j), goal), ng, j));
            }
        }
    }
    if !reached {
        return None;
    }
    // The jump points back to the start, then every cell of each run between them.
    let mut points = vec![to];
    while let Some(&last) = points.last() {
        if last == from {
            break;
        }
        points.push(best[&last].1);
    }
    points.reverse();
    let mut cells = vec![from];
    for pair in points.windows(2) {
        let ((mut c, mut r), (tc, tr)) = (at(pair[0]), at(pair[1]));
        let (dc, dr) = ((tc - c).signum(), (tr - r).signum());
        while (c, r) != (tc, tr) {
            c += dc;
            r += dr;
            cells.push(grid.index(c, r));
        }
    }
    Some(cells)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::astar::astar_cells;
    use crate::paths::window::path_length_m;
    use proptest::prelude::*;

    fn window(cols: usize, rows: usize, cell_m: [f64; 2]) -> Window {
        Window {
            cols,
            rows,
            origin_m: [0.0, 0.0],
            cell_m,
        }
    }

    /// Every step of `cells` is to an 8-neighbour inside the mask, without cutting a corner.
    fn assert_valid(w: &Window, inside: &[bool], cells: &[usize]) {
        for s in cells.windows(2) {
            let (a, b) = (s[0], s[1]);
            let (ac, ar) = ((a % w.cols) as i64, (a / w.cols) as i64);
            let (bc, br) = ((b % w.cols) as i64, (b / w.cols) as i64);
            assert!(
                (ac - bc).abs() <= 1 && (ar - br).abs() <= 1 && a != b,
                "{a} → {b}"
            );
            assert!(inside[b]);
            if ac != bc && ar != br {
                assert!(inside[(ar as usize) * w.cols + bc as usize]);
                assert!(inside[(br as usize) * w.cols + ac as usize]);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// On random masks (dense to sparse obstacles, square and rectangular cells), jump
        /// point search finds a path exactly when A* does, and one of the same length.
        #[test]
        fn same_length_as_astar(
            cols in 2usize..40,
            rows in 2usize..40,
            density in 0.0f64..0.45,
            cx in prop::sample::select(vec![1.0, 0.5, 2.0, 1.3]),
            cy in prop::sample::select(vec![1.0, 0.7, 2.0]),
            seed in any::<u64>(),
            ends in any::<(u32, u32)>(),
        ) {
            let w = window(cols, rows, [cx, cy]);
            let mut rng = crate::test_rng::XorShift::new(seed);
            let mut next = || rng.unit();
            let inside: Vec<bool> = (0..cols * rows).map(|_| next() >= density).collect();
            let n = cols * rows;
            let (from, to) = (ends.0 as usize % n, ends.1 as usize % n);
            let reference = astar_cells(&w, &inside, from, to, 0.0, None);
            let jps = jump_point_path(&w, &inside, from, to);
            prop_assert_eq!(reference.is_some(), jps.is_some());
            if let (Some(a), Some(j)) = (reference, jps) {
                assert_valid(&w, &inside, &j);
                prop_assert_eq!(j[0], from);
                prop_assert_eq!(*j.last().unwrap(), to);
                let (la, lj) = (path_length_m(&w, &a), path_length_m(&w, &j));
                prop_assert!((la - lj).abs() <= 1e-9 * la.max(1.0), "A* {} m, JPS {} m", la, lj);
            }
        }
    }

    #[test]
    fn open_field_is_one_diagonal_then_one_straight_run() {
        let w = window(50, 20, [1.0, 1.0]);
        let inside = vec![true; 50 * 20];
        let cells = jump_point_path(&w, &inside, 0, 19 * 50 + 49).unwrap();
        // 19 diagonal steps and 30 straight ones: 50 cells, length 19√2 + 30.
        assert_eq!(cells.len(), 50);
        let l = path_length_m(&w, &cells);
        assert!((l - (19.0 * 2f64.sqrt() + 30.0)).abs() < 1e-9, "{l}");
    }

    #[test]
    fn separated_cells_have_no_path() {
        let w = window(10, 10, [1.0, 1.0]);
        let mut inside = vec![true; 100];
        for r in 0..10 {
            inside[r * 10 + 5] = false;
        }
        assert!(jump_point_path(&w, &inside, 0, 9).is_none());
        // A gap in the wall reached only past a corner: (5, 4) open, (4, 4) closed, so the
        // gap is entered diagonally from (4, 3) or (4, 5), which cuts the wall's corner.
        inside[4 * 10 + 5] = true;
        inside[4 * 10 + 4] = false;
        assert!(jump_point_path(&w, &inside, 0, 9).is_none());
        assert!(astar_cells(&w, &inside, 0, 9, 0.0, None).is_none());
        // Opening (4, 4) makes it a straight way through.
        inside[4 * 10 + 4] = true;
        let cells = jump_point_path(&w, &inside, 0, 9).unwrap();
        assert!(cells.contains(&(4 * 10 + 5)));
    }
}
