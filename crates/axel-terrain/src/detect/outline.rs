//! Obstacle outlines: the boundary of each region's cells as a simple counter-clockwise
//! polygon in metres, optionally simplified outward.
//!
//! Entry point: [`outlines`] (called by [`ObstacleMap::outlines`], which checks the tolerance).
//!
//! A region is 4-connected, hole-free (the fill) and has no checkerboard 2 × 2 block (the
//! bridging), so its boundary along cell edges is one simple closed curve. It is traced from
//! the top-left corner of the region's first cell with the region on the left; a vertex is
//! emitted only where the direction changes, so collinear grid steps are merged.
//! Simplification removes reflex vertices only (each removal adds the triangle it cuts off
//! to the polygon), while all removed vertices stay within the tolerance of the new edge,
//! no other vertex lies in the added triangle (the ring stays simple) and no cell of another
//! obstacle's region meets the triangle's bounding box (outlines stay disjoint). The added
//! triangles lie in the convex hull of grid corners of the DEM, so outlines stay inside it.
//!
//! May touch: nothing but the map it reads.

use rayon::prelude::*;

use super::classify::runs_by_group;
use super::region::Run;
use super::{ObstacleMap, Outline};

/// One outline per obstacle of `map`, in id order.
pub(crate) fn outlines(map: &ObstacleMap, tolerance_m: f64) -> Vec<Outline> {
    let by_group = runs_by_group(&map.regions);
    let origin = [
        map.origin_m[0] - 0.5 * map.cell_m[0],
        map.origin_m[1] - 0.5 * map.cell_m[1],
    ];
    by_group
        .par_iter()
        .zip(&map.obstacles)
        .map(|(runs, ob)| {
            let corners = trace(runs);
            let mut vertices: Vec<[f64; 2]> = corners
                .iter()
                .map(|&[i, j]| {
                    [
                        origin[0] + i as f64 * map.cell_m[0],
                        origin[1] + j as f64 * map.cell_m[1],
                    ]
                })
                .collect();
            if tolerance_m > 0.0 {
                // A gained triangle may not reach a cell of another obstacle's region.
                let own = ob.id - 1;
                let blocked = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
                    let to_cell = |v: f64, o: f64, s: f64| (v - o) / s;
                    let xs = [a[0], b[0], c[0]].map(|v| to_cell(v, origin[0], map.cell_m[0]));
                    let ys = [a[1], b[1], c[1]].map(|v| to_cell(v, origin[1], map.cell_m[1]));
                    let lo =
                        |v: [f64; 3]| (v[0].min(v[1]).min(v[2]) - 1e-9).floor().max(0.0) as usize;
                    let hi =
                        |v: [f64; 3]| (v[0].max(v[1]).max(v[2]) + 1e-9).floor().max(0.0) as usize;
                    (lo(ys)..=hi(ys).min(map.height - 1)).any(|r| {
                        (lo(xs)..=hi(xs).min(map.width - 1))
                            .any(|c| map.regions.group_at(c, r).is_some_and(|g| g != own))
                    })
                };
                vertices = simplify_outward(&vertices, tolerance_m, blocked);
            }
            Outline {
                obstacle_id: ob.id,
                class: ob.class,
                vertices,
            }
        })
        .collect()
}

/// The boundary corners (grid corner coordinates [col, row]) of the region made of `runs`,
/// CCW in (x, y) with the region on the left, starting at its first cell's top-left corner.
pub(crate) fn trace(runs: &[Run]) -> Vec<[i64; 2]> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    let c0 = runs.iter().map(|r| r.start).min().unwrap_or(0) as i64 - 1;
    let c1 = runs.iter().map(|r| r.end).max().unwrap_or(0) as i64 + 1;
    let r0 = first.row as i64 - 1;
    let r1 = runs.last().map_or(0, |r| r.row) as i64 + 2;
    let bw = (c1 - c0) as usize;
    let bh = (r1 - r0) as usize;
    let mut bits = vec![false; bw * bh];
    for run in runs {
        let r = (run.row as i64 - r0) as usize;
        for c in run.start as i64..run.end as i64 {
            bits[r * bw + (c - c0) as usize] = true;
        }
    }
    let inside = |c: i64, r: i64| -> bool {
        let (lc, lr) = (c - c0, r - r0);
        lc >= 0
            && lr >= 0
            && (lc as usize) < bw
            && (lr as usize) < bh
            && bits[lr as usize * bw + lc as usize]
    };
    let start = [i64::from(first.start), i64::from(first.row)];
    let start_dir = [1i64, 0];
    let mut p = start;
    let mut d = start_dir;
    let mut out = vec![start];
    loop {
        p = [p[0] + d[0], p[1] + d[1]];
        // Cells ahead of corner p in direction d: left (−dy, dx) and right (dy, −dx) of it.
        let left = [-d[1], d[0]];
        let cell = |side: [i64; 2]| {
            // The cell whose centre is p + ½ d + ½ side.
            let cx = 2 * p[0] + d[0] + side[0];
            let cy = 2 * p[1] + d[1] + side[1];
            inside(cx.div_euclid(2), cy.div_euclid(2))
        };
        let ahead_left = cell(left);
        let ahead_right = cell([-left[0], -left[1]]);
        let nd = if !ahead_left {
            left
        } else if ahead_right {
            [d[1], -d[0]]
        } else {
            d
        };
        if p == start && nd == start_dir {
            break;
        }
        if nd != d {
            out.push(p);
            d = nd;
        }
    }
    out
}

/// Twice the signed area of triangle (a, b, c); > 0 when it turns left (CCW).
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Distance from `p` to segment `a`–`b`.
fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Whether `p` lies in the closed triangle (a, b, c), which is clockwise (a reflex corner).
fn in_triangle(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    cross(a, b, p) <= 0.0 && cross(b, c, p) <= 0.0 && cross(c, a, p) <= 0.0
}

/// Outward-only simplification of a CCW ring (see the module doc).
pub(crate) fn simplify_outward(
    ring: &[[f64; 2]],
    tol: f64,
    blocked: impl Fn([f64; 2], [f64; 2], [f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let n = ring.len();
    if n <= 4 {
        return ring.to_vec();
    }
    let mut next: Vec<usize> = (0..n).map(|i| (i + 1) % n).collect();
    let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
    let mut alive = vec![true; n];
    let mut count = n;
    let mut changed = true;
    while changed && count > 3 {
        changed = false;
        for i in 0..n {
            if !alive[i] || count <= 3 {
                continue;
            }
            let (a, b) = (prev[i], next[i]);
            let (pa, pi, pb) = (ring[a], ring[i], ring[b]);
            if cross(pa, pi, pb) >= 0.0 {
                continue; // convex (or straight at a grid corner): removing it would shrink
            }
            // Every original vertex between a and b (cyclically) within tol of the new edge.
            let mut k = (a + 1) % n;
            let mut ok = true;
            while k != b {
                if seg_dist(ring[k], pa, pb) > tol {
                    ok = false;
                    break;
                }
                k = (k + 1) % n;
            }
            if !ok {
                continue;
            }
            // No other live vertex in the triangle gained.
            let mut j = next[b];
            while j != a {
                if in_triangle(ring[j], pa, pi, pb) {
                    ok = false;
                    break;
                }
                j = next[j];
            }
            if !ok || blocked(pa, pi, pb) {
                continue;
            }
            alive[i] = false;
            next[a] = b;
            prev[b] = a;
            count -= 1;
            changed = true;
        }
    }
    // Drop vertices left collinear by the removals (no area change).
    let start = (0..n).find(|&i| alive[i]).unwrap_or(0);
    let mut out = Vec::with_capacity(count);
    let mut i = start;
    loop {
        let (pa, pi, pb) = (ring[prev[i]], ring[i], ring[next[i]]);
        if cross(pa, pi, pb) != 0.0 {
            out.push(pi);
        }
        i = next[i];
        if i == start {
            break;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs_of(rows: &[&str]) -> Vec<Run> {
        let mut out = Vec::new();
        for (r, line) in rows.iter().enumerate() {
            let b = line.as_bytes();
            let mut c = 0;
            while c < b.len() {
                if b[c] != b'#' {
                    c += 1;
                    continue;
                }
                let s = c;
                while c < b.len() && b[c] == b'#' {
                    c += 1;
                }
                out.push(Run {
                    row: r as u32,
                    start: s as u32,
                    end: c as u32,
                });
            }
        }
        out
    }

    fn area2(v: &[[i64; 2]]) -> i64 {
        (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum()
    }

    #[test]
    fn square_has_four_ccw_corners() {
        let v = trace(&runs_of(&["##", "##"]));
        assert_eq!(v, vec![[0, 0], [2, 0], [2, 2], [0, 2]]);
        assert_eq!(area2(&v), 8);
    }

    #[test]
    fn l_shape_area_and_corners() {
        let v = trace(&runs_of(&["#..", "#..", "###"]));
        assert_eq!(v.len(), 6);
        assert_eq!(area2(&v), 2 * 5);
    }

    #[test]
    fn staircase_simplifies_outward_within_tolerance() {
        // A diagonal staircase of unit cells: its reflex corners can be cut away.
        let v = trace(&runs_of(&["#...", "##..", "###.", "####"]));
        let ring: Vec<[f64; 2]> = v.iter().map(|p| [p[0] as f64, p[1] as f64]).collect();
        let s = simplify_outward(&ring, 0.75, |_, _, _| false);
        assert!(s.len() < ring.len());
        let area = |r: &[[f64; 2]]| -> f64 {
            (0..r.len())
                .map(|i| r[i][0] * r[(i + 1) % r.len()][1] - r[(i + 1) % r.len()][0] * r[i][1])
                .sum::<f64>()
                / 2.0
        };
        assert!(area(&s) >= area(&ring));
    }
}
