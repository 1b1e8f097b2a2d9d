//! The CDT comparison of the BTM tests: two triangulations are the same CDT when their
//! Delaunay-cell edges agree (the tie rule of `tests/btm_update.rs`), checked with the exact
//! in-circle test of the `robust` crate, independent of the crate's own flips.
//! Shared with axel-plan's `tests/wall_hole_insertion.rs` (by path).

#![allow(dead_code)]

use axel_geom::{Btm, NO_TRIANGLE};
use std::collections::BTreeSet;

pub type Pt = [f64; 2];
pub type Key = (u64, u64);

pub fn key(p: Pt) -> Key {
    (p[0].to_bits(), p[1].to_bits())
}

pub fn undirected(a: Pt, b: Pt) -> (Key, Key) {
    let (ka, kb) = (key(a), key(b));
    if ka < kb { (ka, kb) } else { (kb, ka) }
}

pub fn incircle(a: Pt, b: Pt, c: Pt, d: Pt) -> f64 {
    let k = |p: Pt| robust::Coord { x: p[0], y: p[1] };
    robust::incircle(k(a), k(b), k(c), k(d))
}

/// The triangles as sorted coordinate triples.
pub fn triangle_set(btm: &Btm) -> BTreeSet<[Key; 3]> {
    let pts = btm.points();
    btm.triangles()
        .iter()
        .map(|t| {
            let mut k = t.map(|i| key(pts[i as usize]));
            k.sort_unstable();
            k
        })
        .collect()
}

/// The Delaunay-cell edges (see the module doc), and a check that every interior edge is
/// locally Delaunay and that the dual graph is consistent.
pub fn cell_edges(btm: &Btm) -> BTreeSet<(Key, Key)> {
    let (pts, tris, nb) = (btm.points(), btm.triangles(), btm.neighbors());
    let p = |v: u32| pts[v as usize];
    let mut out = BTreeSet::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            let u = nb[t][k];
            if u == NO_TRIANGLE {
                out.insert(undirected(p(a), p(b)));
                continue;
            }
            let tu = tris[u as usize];
            let ku = (0..3)
                .find(|&j| nb[u as usize][j] == t as u32)
                .expect("neighbour relation is symmetric");
            assert_eq!(
                (tu[(ku + 1) % 3], tu[(ku + 2) % 3]),
                (b, a),
                "neighbours disagree on their shared edge"
            );
            let d = incircle(p(tri[0]), p(tri[1]), p(tri[2]), p(tu[ku]));
            assert!(d <= 0.0, "an interior edge that is not locally Delaunay");
            if d < 0.0 {
                out.insert(undirected(p(a), p(b)));
            }
        }
    }
    out
}

/// The same CDT: triangle for triangle in general position, else by the tie rule; plus the
/// same area, the same vertices and ring of each vertex.
pub fn assert_same_cdt(local: &Btm, rebuilt: &Btm, general_position: bool) {
    assert_eq!(local.points().len(), rebuilt.points().len(), "vertex count");
    assert_eq!(
        local.triangles().len(),
        rebuilt.triangles().len(),
        "triangle count"
    );
    assert_eq!(local.hole_count(), rebuilt.hole_count(), "hole count");
    let a = rebuilt.area();
    assert!((local.area() - a).abs() <= 1e-9 * a, "area");
    let ring_of = |b: &Btm| -> BTreeSet<(Key, bool)> {
        (0..b.points().len() as u32)
            .map(|v| (key(b.points()[v as usize]), b.vertex_hole(v).is_some()))
            .collect()
    };
    assert_eq!(
        ring_of(local),
        ring_of(rebuilt),
        "vertices or their rings differ"
    );
    if general_position {
        assert_eq!(
            triangle_set(local),
            triangle_set(rebuilt),
            "not the same triangles"
        );
    }
    assert_eq!(
        cell_edges(local),
        cell_edges(rebuilt),
        "not the same Delaunay cells"
    );
}

/// The region's rings read back from a BTM (vertices are stored ring by ring, in order).
pub fn rings_of(btm: &Btm) -> (Vec<Pt>, Vec<Vec<Pt>>) {
    let mut outer = Vec::new();
    let mut holes = vec![Vec::new(); btm.hole_count()];
    for (v, p) in btm.points().iter().enumerate() {
        match btm.vertex_hole(v as u32) {
            None => outer.push(*p),
            Some(k) => holes[k].push(*p),
        }
    }
    (outer, holes)
}

pub fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Pt> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}
