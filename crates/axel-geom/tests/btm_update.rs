//! The local BTM update (`Btm::insert_holes`) against a full rebuild of the region with the new
//! holes, and against spade's constrained Delaunay triangulation: hand-made regions, random
//! regions (proptest, general position: the very same triangles; grid-like holes with
//! cocircular points: the same Delaunay cells), holes near the border, and holes that touch
//! (the embedded wall's region: axel-plan's `tests/wall_hole_insertion.rs`).
//!
//! Tie rule (the CDT is unique up to the diagonals of cocircular groups): two triangulations
//! are the same CDT when their sets of *Delaunay-cell edges* agree — the constrained edges plus
//! every edge whose two triangles' four points are not cocircular (exact in-circle test ≠ 0).
//! Inside a group of cocircular points any diagonal is as good; the cell edges are unique.

mod common;

use axel_geom::{Btm, GeomError, Region, RegionOptions};
use common::cdt::{Key, Pt, assert_same_cdt, key, rect, triangle_set};
use common::geometry::inside;
use proptest::prelude::*;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::{BTreeSet, HashMap};

/// spade's CDT of the region's rings, the faces inside the region kept.
fn spade_triangles(outer: &[Pt], holes: &[Vec<Pt>]) -> BTreeSet<[Key; 3]> {
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut handle = HashMap::new();
    for r in std::iter::once(outer).chain(holes.iter().map(Vec::as_slice)) {
        for p in r {
            handle.insert(key(*p), cdt.insert(Point2::new(p[0], p[1])).unwrap());
        }
    }
    for r in std::iter::once(outer).chain(holes.iter().map(Vec::as_slice)) {
        for i in 0..r.len() {
            cdt.add_constraint(handle[&key(r[i])], handle[&key(r[(i + 1) % r.len()])]);
        }
    }
    cdt.inner_faces()
        .filter_map(|f| {
            let v = f.positions().map(|p| [p.x, p.y]);
            let c = [
                (v[0][0] + v[1][0] + v[2][0]) / 3.0,
                (v[0][1] + v[1][1] + v[2][1]) / 3.0,
            ];
            (inside(outer, c) && !holes.iter().any(|h| inside(h, c))).then(|| {
                let mut k = v.map(key);
                k.sort_unstable();
                k
            })
        })
        .collect()
}

fn star(cx: f64, cy: f64, r: f64, angles: &[f64], radii: &[f64]) -> Vec<Pt> {
    let mut a: Vec<(f64, f64)> = angles.iter().copied().zip(radii.iter().copied()).collect();
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    a.dedup_by(|x, y| (x.0 - y.0).abs() < 1e-3);
    a.iter()
        .map(|&(t, k)| [cx + r * k * t.cos(), cy + r * k * t.sin()])
        .collect()
}

/// Inserts `new` into the BTM of (outer, old) and checks it against the full rebuild of
/// (outer, old + new), and against spade in general position; returns the updated BTM.
fn check_insert(outer: &[Pt], old: Vec<Vec<Pt>>, new: &[Vec<Pt>], general: bool) -> Btm {
    let region = Region::new(outer, old.clone(), RegionOptions::default()).unwrap();
    let mut btm = region.triangulate().unwrap();
    let before = btm.triangles().len();
    let list: Vec<(Option<u32>, Vec<Pt>)> = new.iter().map(|h| (None, h.clone())).collect();
    let rep = btm.insert_holes(&list).expect("inserts");
    assert_eq!(rep.holes, new.len());
    assert_eq!(
        btm.triangles().len(),
        before + new.iter().map(|h| h.len() + 2).sum::<usize>(),
        "a hole of m vertices adds m + 2 triangles (Euler)"
    );
    let mut all = old;
    all.extend(new.iter().cloned());
    let full = Region::new(outer, all, RegionOptions::default()).unwrap();
    let rebuilt = full.triangulate().unwrap();
    assert_same_cdt(&btm, &rebuilt, general);
    if general {
        assert_eq!(
            triangle_set(&btm),
            spade_triangles(full.outer(), full.holes()),
            "not spade's CDT"
        );
    }
    btm
}

#[test]
fn one_square_hole_in_a_square() {
    let outer = rect(0., 0., 10., 10.);
    let btm = check_insert(&outer, vec![], &[rect(4., 4., 6., 6.)], false);
    assert_eq!(btm.hole_count(), 1);
    assert_eq!(btm.triangles().len(), 8);
}

#[test]
fn hole_between_holes_and_near_the_border() {
    let outer = vec![[0.1, -0.2], [40.3, 0.05], [40.7, 20.2], [-0.3, 19.9]];
    let old = vec![
        star(
            8.0,
            10.0,
            4.0,
            &[0.1, 1.3, 2.2, 3.5, 4.4, 5.6],
            &[0.9, 0.7, 1.0, 0.6, 0.8, 0.95],
        ),
        star(
            30.0,
            9.0,
            4.0,
            &[0.4, 1.9, 3.1, 4.0, 5.2],
            &[0.9, 0.8, 0.7, 1.0, 0.6],
        ),
    ];
    // Between the two, and 1 µm from the upper-left border edge's neighbourhood.
    let new = vec![
        star(
            19.0,
            10.5,
            3.0,
            &[0.2, 1.1, 2.5, 3.9, 5.0],
            &[0.9, 0.8, 1.0, 0.7, 0.85],
        ),
        vec![[1.0, 1.0], [3.0, -0.17], [2.0, 3.0]],
    ];
    check_insert(&outer, old, &new, true);
}

#[test]
fn hole_a_micrometre_from_the_border() {
    let outer = rect(0., 0., 100., 50.);
    let old = vec![rect(10., 10., 20., 20.), rect(60., 5., 70., 40.)];
    let new = vec![
        vec![[30.0, 1e-6], [40.0, 1e-6], [35.3, 7.1]],
        vec![[1e-6, 30.2], [5.1, 31.3], [1e-6, 37.9]],
    ];
    check_insert(&outer, old, &new, false);
}

#[test]
fn hole_around_an_old_hole_like_a_c() {
    // A C-shaped new hole nearly enclosing an old one: the cavity surrounds kept triangles.
    let outer = rect(0., 0., 100., 100.);
    let old = vec![rect(45., 45., 55., 55.)];
    let c = vec![
        [30., 30.],
        [70., 30.],
        [70., 40.],
        [40., 40.],
        [40., 60.],
        [70., 60.],
        [70., 70.],
        [30., 70.],
    ];
    check_insert(&outer, old, &[c], false);
}

#[test]
fn touching_holes_are_refused_by_name() {
    let outer = rect(0., 0., 100., 100.);
    let region = Region::with_obstacle_ids(
        &outer,
        vec![(7, rect(10., 10., 20., 20.)), (9, rect(50., 50., 60., 60.))],
        RegionOptions::default(),
    )
    .unwrap();
    let btm0 = region.triangulate().unwrap();
    let cases: Vec<(Vec<Pt>, &str)> = vec![
        (rect(20., 12., 25., 18.), "obstacle 7"), // shares an edge
        (rect(15., 15., 30., 30.), "obstacle 7"), // overlaps
        (rect(40., 40., 70., 70.), "obstacle 9"), // encloses
        (rect(52., 52., 55., 55.), "obstacle 9"), // inside
        (rect(-5., 30., 5., 40.), "the region's border"), // crosses the border
        (rect(0., 30., 5., 40.), "the region's border"), // on the border
        (rect(120., 30., 130., 40.), "the region's border"), // outside
    ];
    for (ring, by) in cases {
        let mut btm = btm0.clone();
        let err = btm.insert_holes(&[(Some(100), ring.clone())]).unwrap_err();
        match &err {
            GeomError::HoleTouches { hole: 0, by: got } => assert_eq!(got, by, "{ring:?}"),
            other => panic!("{ring:?}: {other}"),
        }
        assert!(err.to_string().contains(by));
        assert_eq!(
            triangle_set(&btm),
            triangle_set(&btm0),
            "unchanged on error"
        );
    }
    // Two new holes touching each other: the second names the first.
    let mut btm = btm0.clone();
    let err = btm
        .insert_holes(&[
            (None, rect(30., 30., 40., 40.)),
            (None, rect(40., 30., 45., 35.)),
        ])
        .unwrap_err();
    assert!(
        matches!(&err, GeomError::HoleTouches { hole: 1, by } if by == "new hole 0"),
        "{err}"
    );
    assert_eq!(btm.hole_count(), 2, "unchanged on error");
}

#[test]
fn bad_rings_are_refused() {
    let mut btm = Region::new(&rect(0., 0., 10., 10.), vec![], RegionOptions::default())
        .unwrap()
        .triangulate()
        .unwrap();
    for (ring, why) in [
        (vec![[1., 1.], [2., 2.]], "fewer than 3"),
        (vec![[1., 1.], [2., 2.], [3., 3.]], "zero area"),
        (
            vec![[1., 1.], [3., 3.], [3., 1.], [1., 4.]],
            "self-intersecting",
        ),
        (vec![[1., 1.], [f64::NAN, 2.], [3., 1.]], "not finite"),
    ] {
        let err = btm.insert_holes(&[(None, ring)]).unwrap_err();
        assert!(
            matches!(&err, GeomError::InvalidPolygon { which, .. } if which == "new hole 0"),
            "{err}"
        );
        assert!(err.to_string().contains(why), "{err}");
    }
    // A closed GeoJSON-style ring (first point repeated) is fine.
    btm.insert_holes(&[(Some(3), vec![[4., 4.], [6., 4.], [6., 6.], [4., 4.]])])
        .unwrap();
    assert_eq!(btm.hole_obstacle_id(0), Some(3));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]

    /// Random star holes in general position on a 4 × 4 layout; a random subset of the slots
    /// is inserted afterwards: the same triangles as the full rebuild and as spade.
    #[test]
    fn random_regions_match_the_rebuild_and_spade(
        holes in prop::collection::vec((prop::collection::vec(0.0f64..std::f64::consts::TAU, 3..9), prop::collection::vec(0.3f64..1.0, 8), any::<bool>()), 2..16),
        jitter in prop::collection::vec(-0.3f64..0.3, 32),
    ) {
        let outer = vec![[0.1, -0.2], [40.3, 0.05], [40.7, 40.2], [-0.3, 39.9]];
        let (mut old, mut new) = (Vec::new(), Vec::new());
        for (k, (angles, radii, late)) in holes.iter().enumerate() {
            let (i, j) = (k % 4, k / 4);
            let cx = 5.0 + 10.0 * i as f64 + jitter[2 * k];
            let cy = 5.0 + 10.0 * j as f64 + jitter[2 * k + 1];
            let s = star(cx, cy, 4.0, angles, &radii[..angles.len().min(8)]);
            // The region's cleaning (a self-intersecting star becomes its hull) applied alone.
            let Ok(one) = Region::new(&outer, vec![s], RegionOptions::default()) else { continue };
            if let Some(s) = one.holes().first() {
                if *late { new.push(s.clone()) } else { old.push(s.clone()) }
            }
        }
        prop_assume!(!new.is_empty());
        check_insert(&outer, old, &new, true);
    }

    /// Axis-aligned rectangles on a grid (many cocircular points, collinear vertices): the
    /// same Delaunay cells as the full rebuild.
    #[test]
    fn grid_rectangles_match_the_rebuild(
        cells in prop::collection::vec((0u8..6, 0u8..6, 1u8..4, 1u8..4, any::<bool>()), 2..20),
    ) {
        let mut used = std::collections::HashSet::new();
        let (mut old, mut new) = (Vec::new(), Vec::new());
        for (i, j, w, h, late) in cells {
            if used.insert((i, j)) {
                let (x, y) = (f64::from(i) * 5.0 + 1.0, f64::from(j) * 5.0 + 1.0);
                let r = rect(x, y, x + f64::from(w), y + f64::from(h));
                if late { new.push(r) } else { old.push(r) }
            }
        }
        prop_assume!(!new.is_empty());
        check_insert(&rect(0., 0., 30., 30.), old, &new, false);
    }
}
