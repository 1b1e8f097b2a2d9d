//! Unit tests of the BTM sweep on hand-made rings (independent truths: areas, Euler, edges).

use super::*;
use std::collections::HashSet;

fn ccw(mut r: Vec<Pt>) -> Vec<Pt> {
    if crate::geom::signed_area(&r) < 0.0 {
        r.reverse();
    }
    r
}
fn cw(mut r: Vec<Pt>) -> Vec<Pt> {
    if crate::geom::signed_area(&r) > 0.0 {
        r.reverse();
    }
    r
}

/// Checks area, Euler's formula, boundary edges and triangle orientation.
pub(crate) fn check(rings: &[Vec<Pt>]) -> Btm {
    let btm = triangulate_rings(rings, Vec::new()).expect("triangulates");
    let want: f64 = crate::geom::signed_area(&rings[0])
        + rings[1..]
            .iter()
            .map(|r| crate::geom::signed_area(r))
            .sum::<f64>();
    let got = btm.area();
    assert!(
        (got - want).abs() <= 1e-9 * want.abs(),
        "area {got} vs {want}"
    );
    for t in &btm.triangles {
        let [a, b, c] = t.map(|i| btm.points[i as usize]);
        assert_eq!(orient(a, b, c), 1, "triangle not CCW / degenerate");
    }
    // Euler: V − E + F = 1 − holes with F the number of triangles (no outer face).
    let mut edges = HashSet::new();
    for t in &btm.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let (v, e, f) = (
        btm.points.len() as i64,
        edges.len() as i64,
        btm.triangles.len() as i64,
    );
    assert_eq!(v - e + f, 1 - (rings.len() as i64 - 1));
    // Every ring edge is a triangle edge, on a boundary (no neighbour).
    let mut directed = HashSet::new();
    for (t, tri) in btm.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            if btm.neighbors[t][k] == NO_TRIANGLE {
                directed.insert((a, b));
            }
        }
    }
    let mut base = 0u32;
    let mut ring_edges = 0;
    for r in rings {
        let m = r.len() as u32;
        for i in 0..m {
            assert!(
                directed.contains(&(base + i, base + (i + 1) % m)),
                "ring edge missing"
            );
            ring_edges += 1;
        }
        base += m;
    }
    assert_eq!(directed.len(), ring_edges, "extra boundary edges");
    btm
}

#[test]
fn square_with_collinear_vertices() {
    let outer = ccw(vec![
        [0., 0.],
        [1., 0.],
        [2., 0.],
        [3., 0.],
        [3., 1.],
        [3., 2.],
        [3., 3.],
        [2., 3.],
        [1., 3.],
        [0., 3.],
        [0., 2.],
        [0., 1.],
    ]);
    check(&[outer]);
}

#[test]
fn square_with_square_holes_equal_y() {
    let outer = ccw(vec![[0., 0.], [10., 0.], [10., 10.], [0., 10.]]);
    let h1 = cw(vec![[1., 1.], [3., 1.], [3., 3.], [1., 3.]]);
    let h2 = cw(vec![[5., 1.], [7., 1.], [7., 3.], [5., 3.]]);
    let h3 = cw(vec![
        [3.0000001, 5.],
        [5., 5.],
        [5., 7.],
        [4., 7.],
        [3.0000001, 7.],
    ]);
    let h4 = cw(vec![[1., 5.], [3., 5.], [3., 7.], [1., 7.]]);
    check(&[outer, h1, h2, h3, h4]);
}

#[test]
fn comb_polygon() {
    // A comb: many split/merge-like reflex vertices at equal y.
    let mut outer = vec![[0., 0.], [20., 0.], [20., 5.]];
    for i in (0..10).rev() {
        let x = 2.0 * i as f64;
        outer.push([x + 1.5, 5.]);
        outer.push([x + 1.0, 1.]);
        outer.push([x + 0.5, 5.]);
    }
    outer.push([0., 5.]);
    check(&[ccw(outer)]);
    let mut down = vec![[0., 5.]];
    for i in 0..10 {
        let x = 2.0 * i as f64;
        down.push([x + 0.5, 0.]);
        down.push([x + 1.0, 4.]);
        down.push([x + 1.5, 0.]);
    }
    down.push([20., 0.]);
    down.push([20., 5.]);
    check(&[ccw(down)]);
}
