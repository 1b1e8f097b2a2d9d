//! BTM checks against independent truths: shoelace areas, Euler's formula, the ring edges, no
//! triangle inside a hole, and spade's constrained Delaunay triangulation as an oracle.

mod common;

use axel_geom::{Btm, NO_TRIANGLE, Region, RegionOptions};
use common::geometry::inside;
use proptest::prelude::*;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::{BTreeSet, HashMap, HashSet};

type Pt = [f64; 2];

fn shoelace(r: &[Pt]) -> f64 {
    let n = r.len();
    (0..n)
        .map(|i| r[i][0] * r[(i + 1) % n][1] - r[(i + 1) % n][0] * r[i][1])
        .sum::<f64>()
        * 0.5
}

fn key(p: Pt) -> (u64, u64) {
    (p[0].to_bits(), p[1].to_bits())
}

fn undirected(a: Pt, b: Pt) -> ((u64, u64), (u64, u64)) {
    let (ka, kb) = (key(a), key(b));
    if ka < kb { (ka, kb) } else { (kb, ka) }
}

/// All the checks of the issue on one region.
fn check_region(region: &Region, btm: &Btm, general_position: bool) {
    let pts = btm.points();
    let tris = btm.triangles();
    // Areas: triangles sum to the region's area minus the holes'.
    let want = shoelace(region.outer()).abs()
        - region
            .holes()
            .iter()
            .map(|h| shoelace(h).abs())
            .sum::<f64>();
    let got: f64 = tris
        .iter()
        .map(|t| shoelace(&[pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]]))
        .sum();
    assert!((got - want).abs() <= 1e-9 * want, "area {got} vs {want}");
    // Every triangle counter-clockwise and non-degenerate (exact orientation).
    for t in tris {
        let [a, b, c] = t.map(|i| robust::Coord {
            x: pts[i as usize][0],
            y: pts[i as usize][1],
        });
        assert!(
            robust::orient2d(a, b, c) > 0.0,
            "degenerate or clockwise triangle"
        );
    }
    // Euler: V − E + F = 1 − h, F counting triangles only (the plane minus the outer face).
    let mut edges = HashSet::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let euler = pts.len() as i64 - edges.len() as i64 + tris.len() as i64;
    assert_eq!(euler, 1 - region.holes().len() as i64);
    // Boundary edges (no neighbour) are exactly the ring edges.
    let mut boundary = HashSet::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            if btm.neighbors()[t][k] == NO_TRIANGLE {
                boundary.insert(undirected(
                    pts[tri[(k + 1) % 3] as usize],
                    pts[tri[(k + 2) % 3] as usize],
                ));
            }
        }
    }
    let mut ring_edges = HashSet::new();
    for r in std::iter::once(region.outer()).chain(region.holes().iter().map(Vec::as_slice)) {
        for i in 0..r.len() {
            ring_edges.insert(undirected(r[i], r[(i + 1) % r.len()]));
        }
    }
    assert_eq!(boundary, ring_edges);
    // No triangle overlaps a hole: centroids outside every hole, inside the outer ring.
    for t in tris {
        let c = [
            (pts[t[0] as usize][0] + pts[t[1] as usize][0] + pts[t[2] as usize][0]) / 3.0,
            (pts[t[0] as usize][1] + pts[t[1] as usize][1] + pts[t[2] as usize][1]) / 3.0,
        ];
        assert!(inside(region.outer(), c));
        assert!(
            region.holes().iter().all(|h| !inside(h, c)),
            "triangle inside a hole"
        );
    }
    // Oracle: spade's CDT with the ring edges as constraints, faces inside the region kept.
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut handle = HashMap::new();
    for p in pts {
        let h = cdt.insert(Point2::new(p[0], p[1])).unwrap();
        handle.insert(key(*p), h);
    }
    for r in std::iter::once(region.outer()).chain(region.holes().iter().map(Vec::as_slice)) {
        for i in 0..r.len() {
            cdt.add_constraint(handle[&key(r[i])], handle[&key(r[(i + 1) % r.len()])]);
        }
    }
    let mut oracle_area = 0.0;
    let mut oracle_tris = BTreeSet::new();
    let mut oracle_boundary: HashMap<_, usize> = HashMap::new();
    for f in cdt.inner_faces() {
        let v = f.positions().map(|p| [p.x, p.y]);
        let c = [
            (v[0][0] + v[1][0] + v[2][0]) / 3.0,
            (v[0][1] + v[1][1] + v[2][1]) / 3.0,
        ];
        if !inside(region.outer(), c) || region.holes().iter().any(|h| inside(h, c)) {
            continue;
        }
        oracle_area += shoelace(&v).abs();
        let mut k = v.map(key);
        k.sort_unstable();
        oracle_tris.insert(k);
        for i in 0..3 {
            *oracle_boundary
                .entry(undirected(v[i], v[(i + 1) % 3]))
                .or_default() += 1;
        }
    }
    assert!(
        (oracle_area - got).abs() <= 1e-9 * want,
        "covered area differs from spade"
    );
    let oracle_boundary: HashSet<_> = oracle_boundary
        .into_iter()
        .filter(|e| e.1 == 1)
        .map(|e| e.0)
        .collect();
    assert_eq!(oracle_boundary, ring_edges, "boundary differs from spade's");
    assert_eq!(oracle_tris.len(), tris.len());
    if general_position {
        // The CDT is unique without four cocircular points: the very same triangles.
        let mine: BTreeSet<_> = tris
            .iter()
            .map(|t| {
                let mut k = t.map(|i| key(pts[i as usize]));
                k.sort_unstable();
                k
            })
            .collect();
        assert_eq!(
            mine, oracle_tris,
            "not the constrained Delaunay triangulation"
        );
    }
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Pt> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// A grid-like rectilinear outline in the cell at (x, y) of size s: an L, T or plus of unit
/// squares, with extra collinear vertices; `margin` from the cell's sides (tiny = near touching).
fn grid_hole(x: f64, y: f64, s: f64, shape: u8, margin: f64, split: usize) -> Vec<Pt> {
    let (a, b) = (x + margin, x + s - margin);
    let (c, d) = (y + margin, y + s - margin);
    let (m1, m2) = (x + s * 0.4, x + s * 0.6);
    let (n1, n2) = (y + s * 0.4, y + s * 0.6);
    let base: Vec<Pt> = match shape % 4 {
        0 => vec![[a, c], [b, c], [b, d], [a, d]],
        1 => vec![[a, c], [b, c], [b, n1], [m1, n1], [m1, d], [a, d]],
        2 => vec![
            [m1, c],
            [m2, c],
            [m2, n1],
            [b, n1],
            [b, n2],
            [m2, n2],
            [m2, d],
            [m1, d],
            [m1, n2],
            [a, n2],
            [a, n1],
            [m1, n1],
        ],
        _ => vec![
            [a, c],
            [b, c],
            [b, n1],
            [m2, n1],
            [m2, d],
            [m1, d],
            [m1, n1],
            [a, n1],
        ],
    };
    // Collinear points: split every edge into `split` pieces.
    let mut out = Vec::new();
    for i in 0..base.len() {
        let (p, q) = (base[i], base[(i + 1) % base.len()]);
        for k in 0..split {
            let t = k as f64 / split as f64;
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

#[test]
fn hand_made_region_with_grid_holes() {
    let holes = vec![
        grid_hole(10., 10., 10., 0, 1.0, 3),
        grid_hole(20., 10., 10., 1, 1e-7, 2),
        grid_hole(30., 10., 10., 2, 1e-7, 1),
        grid_hole(10., 20., 10., 3, 0.5, 4),
    ];
    let region = Region::new(&rect(0., 0., 50., 50.), holes, RegionOptions::default()).unwrap();
    assert_eq!(region.report().holes_kept, 4);
    let btm = region.triangulate().unwrap();
    check_region(&region, &btm, false);
}

#[test]
fn thousands_of_holes() {
    let mut holes = Vec::new();
    for i in 0..50 {
        for j in 0..40 {
            holes.push(grid_hole(
                i as f64 * 4.0,
                j as f64 * 4.0,
                4.0,
                ((i * 7 + j * 3) % 4) as u8,
                if (i + j) % 3 == 0 { 1e-9 } else { 0.5 },
                1 + (i + j) % 3,
            ));
        }
    }
    let region = Region::new(&rect(-1., -1., 201., 161.), holes, RegionOptions::default()).unwrap();
    assert_eq!(region.holes().len(), 2000);
    let btm = region.triangulate().unwrap();
    let want = region.area();
    assert!((btm.area() - want).abs() <= 1e-9 * want);
    let mut edges = HashSet::new();
    for t in btm.triangles() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    assert_eq!(
        btm.points().len() as i64 - edges.len() as i64 + btm.triangles().len() as i64,
        1 - 2000
    );
}

fn star(cx: f64, cy: f64, r: f64, angles: &[f64], radii: &[f64]) -> Vec<Pt> {
    let mut a: Vec<(f64, f64)> = angles.iter().copied().zip(radii.iter().copied()).collect();
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    a.dedup_by(|x, y| (x.0 - y.0).abs() < 1e-3);
    a.iter()
        .map(|&(t, k)| [cx + r * k * t.cos(), cy + r * k * t.sin()])
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// Grid-like holes (collinear vertices, equal y, near touching) on a random subset of cells.
    #[test]
    fn random_grid_holes(cells in prop::collection::vec((0u8..8, 0u8..8, 0u8..4, 0u8..3, 1usize..4), 1..30)) {
        let mut used = HashSet::new();
        let mut holes = Vec::new();
        for (i, j, shape, m, split) in cells {
            if used.insert((i, j)) {
                let margin = [1e-9, 0.3, 1.0][m as usize];
                holes.push(grid_hole(f64::from(i) * 5.0, f64::from(j) * 5.0, 5.0, shape, margin, split));
            }
        }
        let region = Region::new(&rect(-0.5, -0.5, 40.5, 40.5), holes, RegionOptions::default()).unwrap();
        let btm = region.triangulate().unwrap();
        check_region(&region, &btm, false);
    }

    /// Random star-shaped holes in general position: the result is spade's CDT triangle for triangle.
    #[test]
    fn random_star_holes_match_spade(
        holes in prop::collection::vec((prop::collection::vec(0.0f64..std::f64::consts::TAU, 3..9), prop::collection::vec(0.3f64..1.0, 8)), 1..16),
        jitter in prop::collection::vec(-0.3f64..0.3, 32),
    ) {
        let mut rings = Vec::new();
        for (k, (angles, radii)) in holes.iter().enumerate() {
            let (i, j) = (k % 4, k / 4);
            let cx = 5.0 + 10.0 * i as f64 + jitter[2 * k];
            let cy = 5.0 + 10.0 * j as f64 + jitter[2 * k + 1];
            let s = star(cx, cy, 4.0, angles, &radii[..angles.len().min(8)]);
            if s.len() >= 3 {
                rings.push(s);
            }
        }
        let outer = vec![[0.1, -0.2], [40.3, 0.05], [40.7, 40.2], [-0.3, 39.9]];
        let region = Region::new(&outer, rings, RegionOptions::default()).unwrap();
        let btm = region.triangulate().unwrap();
        check_region(&region, &btm, true);
    }
}
