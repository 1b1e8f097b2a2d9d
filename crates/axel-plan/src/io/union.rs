//! The union of a sleeve's triangles as valid polygons (OGC simple features, as GEOS/shapely
//! check them): a MultiPolygon of the triangles themselves is invalid (its parts share edges),
//! so the sleeve is written as the boundary of their union — the edges that belong to one
//! triangle only, traced into rings — shells counter-clockwise, holes clockwise (DEM frame),
//! each hole in the smallest shell holding it.
//!
//! Triangles of one mesh share their vertices exactly (the same `f64`s), which is what finds
//! the shared edges; a ring that would pass a vertex twice (triangles touching at a corner) is
//! split there into rings that touch at that point, which OGC allows.
//!
//! Entry point: [`union_polygons`]. May touch: nothing outside this module (pure geometry).

use std::collections::HashMap;

/// A vertex key: the coordinates' bits (shared vertices are the same `f64`s).
type Key = (u64, u64);

/// A directed edge: from, to.
type Edge = ([f64; 2], [f64; 2]);

fn key(p: [f64; 2]) -> Key {
    (p[0].to_bits(), p[1].to_bits())
}

/// Twice the signed area of a ring (positive: counter-clockwise).
fn area2(ring: &[[f64; 2]]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// Whether `p` lies inside the ring (even-odd rule).
fn inside(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = ring.len();
    let mut c = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

/// The union of `triangles` (DEM frame, any orientation; degenerate ones skipped) as
/// polygons: each an outer ring (counter-clockwise) and its holes (clockwise), rings open
/// (the first vertex not repeated).
pub(crate) fn union_polygons(triangles: &[[[f64; 2]; 3]]) -> Vec<Vec<Vec<[f64; 2]>>> {
    // Directed edges of the counter-clockwise triangles, counted.
    let mut edges: HashMap<(Key, Key), Edge> = HashMap::new();
    for t in triangles {
        let mut t = *t;
        let a = area2(&t);
        if a == 0.0 || !a.is_finite() {
            continue;
        }
        if a < 0.0 {
            t.swap(1, 2);
        }
        for i in 0..3 {
            let (p, q) = (t[i], t[(i + 1) % 3]);
            // An edge shared with a neighbour appears once each way: both are interior.
            if edges.remove(&(key(q), key(p))).is_none() {
                edges.insert((key(p), key(q)), (p, q));
            }
        }
    }
    // Outgoing boundary edges by vertex.
    let mut out: HashMap<Key, Vec<Edge>> = HashMap::new();
    let mut all: Vec<Edge> = edges.into_values().collect();
    // A deterministic order (HashMap's is not).
    all.sort_by(|a, b| {
        (a.0[0], a.0[1], a.1[0], a.1[1])
            .partial_cmp(&(b.0[0], b.0[1], b.1[0], b.1[1]))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for &(p, q) in &all {
        out.entry(key(p)).or_default().push((p, q));
    }
    let mut rings: Vec<Vec<[f64; 2]>> = Vec::new();
    for &(p0, q0) in &all {
        // Take the edge if still unused.
        let Some(list) = out.get_mut(&key(p0)) else {
            continue;
        };
        let Some(i) = list.iter().position(|e| key(e.1) == key(q0)) else {
            continue;
        };
        list.swap_remove(i);
        let mut ring = vec![p0];
        let (mut from, mut at) = (p0, q0);
        while key(at) != key(p0) {
            ring.push(at);
            let Some(list) = out.get_mut(&key(at)) else {
                break;
            };
            if list.is_empty() {
                break;
            }
            // The same wedge's other edge: the first outgoing one clockwise from the way
            // back (at → from), so that a pinch vertex splits the rings.
            let back = (from[1] - at[1]).atan2(from[0] - at[0]);
            let cw = |e: &Edge| {
                let d = (e.1[1] - at[1]).atan2(e.1[0] - at[0]);
                (back - d).rem_euclid(std::f64::consts::TAU)
            };
            let j = (0..list.len())
                .min_by(|&x, &y| {
                    let (a, b) = (cw(&list[x]), cw(&list[y]));
                    // A zero turn is the way back itself: last.
                    let fix = |v: f64| if v == 0.0 { f64::INFINITY } else { v };
                    fix(a)
                        .partial_cmp(&fix(b))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .unwrap_or(0);
            let e = list.swap_remove(j);
            from = at;
            at = e.1;
        }
        if ring.len() >= 3 {
            rings.push(ring);
        }
    }
    let (shells, holes): (Vec<_>, Vec<_>) = rings.into_iter().partition(|r| area2(r) > 0.0);
    let mut polys: Vec<Vec<Vec<[f64; 2]>>> = shells.into_iter().map(|s| vec![s]).collect();
    for h in holes {
        let probe = [
            f64::midpoint(h[0][0], h[1][0]),
            f64::midpoint(h[0][1], h[1][1]),
        ];
        let best = polys
            .iter()
            .enumerate()
            .filter(|(_, p)| inside(&p[0], probe))
            .min_by(|a, b| {
                area2(&a.1[0])
                    .partial_cmp(&area2(&b.1[0]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .map(|(i, _)| i);
        if let Some(i) = best {
            polys[i].push(h);
        }
    }
    polys
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strip_of_triangles_is_one_ring() {
        // A unit square as two triangles, then a third beside it: a 2 × 1 rectangle's
        // boundary, less the shared diagonal and edge.
        let tris = [
            [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            [[1.0, 0.0], [2.0, 0.0], [1.0, 1.0]],
        ];
        let p = union_polygons(&tris);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].len(), 1);
        let ring = &p[0][0];
        assert_eq!(ring.len(), 5, "{ring:?}");
        // Area 1.5, counter-clockwise.
        assert!((area2(ring) / 2.0 - 1.5).abs() < 1e-12);
    }

    #[test]
    fn triangles_touching_at_a_corner_give_two_rings_and_a_ring_of_them_a_hole() {
        let tris = [
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [[1.0, 0.0], [2.0, 0.0], [2.0, -1.0]],
        ];
        let p = union_polygons(&tris);
        assert_eq!(p.len(), 2);
        assert!(p.iter().all(|q| q[0].len() == 3));
        // Eight triangles round a square hole (the square [1,2]²) in a 3 × 3 square.
        let s = |x: f64, y: f64| [x, y];
        let mut ring_tris = Vec::new();
        for (a, b, c, d) in [
            (s(0.0, 0.0), s(3.0, 0.0), s(2.0, 1.0), s(1.0, 1.0)),
            (s(3.0, 0.0), s(3.0, 3.0), s(2.0, 2.0), s(2.0, 1.0)),
            (s(3.0, 3.0), s(0.0, 3.0), s(1.0, 2.0), s(2.0, 2.0)),
            (s(0.0, 3.0), s(0.0, 0.0), s(1.0, 1.0), s(1.0, 2.0)),
        ] {
            ring_tris.push([a, b, c]);
            ring_tris.push([a, c, d]);
        }
        let p = union_polygons(&ring_tris);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].len(), 2, "a shell and its hole: {p:?}");
        assert!((area2(&p[0][0]) / 2.0 - 9.0).abs() < 1e-12);
        assert!((area2(&p[0][1]) / 2.0 + 1.0).abs() < 1e-12);
    }
}
