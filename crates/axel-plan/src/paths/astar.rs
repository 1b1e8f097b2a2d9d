//! A* over 8-connected cells (no corner cutting) inside a mask, unweighted or with each step
//! weighted up near the mask's edge by the cells' clearance (the "safest" path cost, §4.7),
//! and that clearance by a chamfer distance transform. The oracle of the jump point search.
//!
//! Entry points: [`astar_cells`], [`clearance_m`]. May touch: [`super::window`].

use std::collections::BinaryHeap;

use super::window::{Item, NEIGHBOURS_8, Window};

/// Distance from every cell of the set to the nearest cell outside it (or the window's edge),
/// metres, by the two-pass 3-4 chamfer transform (within 8 % of Euclidean).
pub(crate) fn clearance_m(w: &Window, inside: &[bool]) -> Vec<f32> {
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
