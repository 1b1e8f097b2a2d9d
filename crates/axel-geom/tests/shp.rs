//! Sleeves and shortest homotopic paths against independent truths: an analytic detour around a
//! square, a visibility-graph Dijkstra inside each sleeve, random paths in the sleeve (never
//! shorter; pulled taut they give the same SHP), and brute-force enumeration of all simple dual
//! paths for the best-first order.

use axel_geom::{Btm, NO_TRIANGLE, Region, RegionOptions, Side, SleeveSearchOptions};
use proptest::prelude::*;
use std::collections::HashSet;

type Pt = [f64; 2];

fn d(a: Pt, b: Pt) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Pt> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn orient(a: Pt, b: Pt, c: Pt) -> f64 {
    robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    )
}

#[test]
fn detour_around_one_square_is_analytic() {
    // Square obstacle [4, 6]² between anchor (5, 0) and goal (5, 10).
    let region = Region::new(
        &rect(0., -1., 10., 11.),
        vec![rect(4., 4., 6., 6.)],
        RegionOptions::default(),
    )
    .unwrap();
    let btm = region.triangulate().unwrap();
    let sleeves: Vec<_> = btm.sleeves([5.0, 0.0], [5.0, 10.0]).unwrap().collect();
    assert_eq!(sleeves.len(), 2, "one sleeve on each side");
    let want = d([5., 0.], [4., 4.]) + 2.0 + d([4., 6.], [5., 10.]);
    for s in &sleeves {
        let shp = s.shp(&btm).unwrap();
        assert!(
            (shp.length_m - want).abs() < 1e-12,
            "{} vs {want}",
            shp.length_m
        );
        assert!((s.shp_length_m - want).abs() < 1e-12);
        assert_eq!(shp.anchors.len(), 2);
        assert!(shp.anchors.iter().all(|a| a.hole == Some(0)));
        let x = shp.anchors[0].point[0];
        // Going +y with the obstacle at x > 4 on the right... seen from above (CCW = left turn).
        let side = if x == 6.0 { Side::Left } else { Side::Right };
        assert!(shp.anchors.iter().all(|a| a.side == side));
        // SHP edge of a_1: the segment a_0 a_1 extended to the sleeve's border.
        let e = &shp.shp_edges[0];
        assert_eq!(e.anchor_index, 1);
        let dir = [e.to[0] - e.from[0], e.to[1] - e.from[1]];
        let want_dir = [
            shp.path[1][0] - shp.path[0][0],
            shp.path[1][1] - shp.path[0][1],
        ];
        assert!(
            (dir[0] * want_dir[1] - dir[1] * want_dir[0]).abs() < 1e-9 * (1.0 + d(e.from, e.to))
        );
        assert!(dir[0] * want_dir[0] + dir[1] * want_dir[1] > 0.0);
    }
    let mut search = btm.sleeves([5.0, 0.0], [5.0, 10.0]).unwrap();
    assert!(search.by_ref().count() == 2 && search.status().exhausted && !search.status().capped);
}

#[test]
fn cap_is_reported() {
    let holes: Vec<_> = (0..6)
        .flat_map(|i| {
            (0..6).map(move |j| {
                rect(
                    2. + 3. * i as f64,
                    2. + 3. * j as f64,
                    3. + 3. * i as f64,
                    3. + 3. * j as f64,
                )
            })
        })
        .collect();
    let region = Region::new(&rect(0., 0., 20., 20.), holes, RegionOptions::default()).unwrap();
    let btm = region.triangulate().unwrap();
    let mut s = btm
        .sleeves_with(
            [0.5, 0.5],
            [19.5, 19.5],
            SleeveSearchOptions {
                max_expansions: 5,
                ..SleeveSearchOptions::default()
            },
        )
        .unwrap();
    let got = s.by_ref().count();
    assert!(
        s.status().capped && !s.status().exhausted,
        "{got} sleeves, {:?}",
        s.status()
    );
}

fn closed_cross(p: Pt, q: Pt, a: Pt, b: Pt) -> bool {
    let (o1, o2) = (orient(p, q, a), orient(p, q, b));
    let (o3, o4) = (orient(a, b, p), orient(a, b, q));
    if o1 * o2 > 0.0 || o3 * o4 > 0.0 {
        return false;
    }
    if o1 == 0.0 && o2 == 0.0 {
        // Collinear: overlap of the projections.
        let ax = usize::from((q[0] - p[0]).abs() <= (q[1] - p[1]).abs());
        let (lo, hi) = (p[ax].min(q[ax]), p[ax].max(q[ax]));
        return a[ax].max(b[ax]) >= lo && a[ax].min(b[ax]) <= hi;
    }
    true
}

/// Point in the closed triangle, within 1e-9 m (a midpoint of an edge is rounded off it).
fn in_tri(btm: &Btm, t: u32, m: Pt) -> bool {
    let [a, b, c] = btm.triangles()[t as usize].map(|i| btm.points()[i as usize]);
    [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(p, q)| orient(p, q, m) >= -1e-9 * d(p, q))
}

/// Whether the segment u v runs forward through the sleeve from triangle `i` to triangle `j`:
/// it meets every portal in between and each piece between its border-vertex touches lies in
/// the triangles `i..=j` (the sleeve unfolded, so that a vertex where the sleeve touches itself
/// is not a shortcut).
fn segment_through(
    btm: &Btm,
    tris: &[u32],
    portals: &[[Pt; 2]],
    i: usize,
    j: usize,
    u: Pt,
    v: Pt,
) -> bool {
    if (i..j).any(|k| !closed_cross(u, v, portals[k][0], portals[k][1])) {
        return false;
    }
    let mut ts = vec![0.0, 1.0];
    let len2 = (v[0] - u[0]).powi(2) + (v[1] - u[1]).powi(2);
    if len2 == 0.0 {
        return true;
    }
    for &t in &tris[i..=j] {
        for &w in &btm.triangles()[t as usize] {
            let w = btm.points()[w as usize];
            if orient(u, v, w) == 0.0 {
                let s = ((w[0] - u[0]) * (v[0] - u[0]) + (w[1] - u[1]) * (v[1] - u[1])) / len2;
                if s > 0.0 && s < 1.0 {
                    ts.push(s);
                }
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.windows(2).all(|w| {
        let s = 0.5 * (w[0] + w[1]);
        let m = [u[0] + s * (v[0] - u[0]), u[1] + s * (v[1] - u[1])];
        tris[i..=j].iter().any(|&t| in_tri(btm, t, m))
    })
}

/// Shortest path over the visibility graph of the sleeve's vertex occurrences (a vertex once per
/// maximal run of consecutive sleeve triangles holding it), Dijkstra in O(n²) plainly.
fn visibility_shortest(btm: &Btm, tris: &[u32], s: Pt, g: Pt) -> f64 {
    let portals: Vec<[Pt; 2]> = tris
        .windows(2)
        .map(|w| {
            let k = btm.neighbors()[w[0] as usize]
                .iter()
                .position(|&u| u == w[1])
                .unwrap();
            let t = btm.triangles()[w[0] as usize];
            [
                btm.points()[t[(k + 1) % 3] as usize],
                btm.points()[t[(k + 2) % 3] as usize],
            ]
        })
        .collect();
    // Nodes: (point, first triangle position, last triangle position).
    let mut nodes: Vec<(Pt, usize, usize)> = vec![(s, 0, 0), (g, tris.len() - 1, tris.len() - 1)];
    let mut verts: Vec<u32> = tris
        .iter()
        .flat_map(|&t| btm.triangles()[t as usize])
        .collect();
    verts.sort_unstable();
    verts.dedup();
    for v in verts {
        let mut k = 0;
        while k < tris.len() {
            if btm.triangles()[tris[k] as usize].contains(&v) {
                let start = k;
                while k + 1 < tris.len() && btm.triangles()[tris[k + 1] as usize].contains(&v) {
                    k += 1;
                }
                nodes.push((btm.points()[v as usize], start, k));
            }
            k += 1;
        }
    }
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let Some(u) = (0..n)
            .filter(|&i| !done[i])
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        else {
            break;
        };
        if !dist[u].is_finite() {
            break;
        }
        done[u] = true;
        let (pu, iu, ju) = nodes[u];
        for v in 0..n {
            let (pv, iv, jv) = nodes[v];
            let nd = dist[u] + d(pu, pv);
            if done[v] || nd >= dist[v] {
                continue;
            }
            let ok = (iu..=ju).any(|i| {
                (iv.max(i)..=jv).any(|j| segment_through(btm, tris, &portals, i, j, pu, pv))
            });
            if ok {
                dist[v] = nd;
            }
        }
    }
    dist[1]
}

/// A random field of disjoint boxes and triangles.
fn field(seeds: &[(u8, u8, u8, f64)]) -> Region {
    let mut used = HashSet::new();
    let mut holes = Vec::new();
    for &(i, j, kind, f) in seeds {
        if !used.insert((i, j)) {
            continue;
        }
        let (x, y) = (2.0 + 4.0 * f64::from(i), 2.0 + 4.0 * f64::from(j));
        let s = 1.0 + 2.0 * f;
        holes.push(match kind % 3 {
            0 => rect(x, y, x + s, y + s * 0.7),
            1 => vec![[x, y], [x + s, y + 0.3], [x + 0.5 * s, y + s]],
            _ => vec![
                [x, y],
                [x + s, y],
                [x + s, y + 1.0],
                [x + 0.5, y + 1.0],
                [x + 0.5, y + s],
                [x, y + s],
            ],
        });
    }
    Region::new(&rect(0., 0., 26., 26.), holes, RegionOptions::default()).unwrap()
}

/// Every simple dual path from `a` to `b` (depth-first, plainly).
fn all_simple_paths(btm: &Btm, a: u32, b: u32, limit: usize) -> Vec<Vec<u32>> {
    fn dfs(
        btm: &Btm,
        path: &mut Vec<u32>,
        on: &mut Vec<bool>,
        b: u32,
        out: &mut Vec<Vec<u32>>,
        limit: usize,
    ) {
        if out.len() >= limit {
            return;
        }
        let t = *path.last().unwrap();
        if t == b {
            out.push(path.clone());
            return;
        }
        for &u in &btm.neighbors()[t as usize] {
            if u != NO_TRIANGLE && !on[u as usize] {
                on[u as usize] = true;
                path.push(u);
                dfs(btm, path, on, b, out, limit);
                path.pop();
                on[u as usize] = false;
            }
        }
    }
    let mut on = vec![false; btm.triangles().len()];
    on[a as usize] = true;
    let mut out = Vec::new();
    dfs(btm, &mut vec![a], &mut on, b, &mut out, limit);
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    /// Funnel = visibility-graph shortest path, on the first sleeves of random fields; random
    /// paths through the same portals are never shorter and pull taut to the same SHP.
    #[test]
    fn funnel_matches_visibility_graph(
        seeds in prop::collection::vec((0u8..6, 0u8..6, 0u8..3, 0.0f64..1.0), 1..14),
        ts in prop::collection::vec(0.05f64..0.95, 400),
        ax in 0.3f64..25.7, gx in 0.3f64..25.7,
    ) {
        let region = field(&seeds);
        let btm = region.triangulate().unwrap();
        let (a, g) = ([ax, 0.5], [gx, 25.5]);
        let mut last = 0.0;
        for (k, s) in btm.sleeves(a, g).unwrap().take(4).enumerate() {
            prop_assert!(s.shp_length_m >= last - 1e-9, "not best first");
            last = s.shp_length_m;
            let shp = s.shp(&btm).unwrap();
            prop_assert!((shp.length_m - s.shp_length_m).abs() <= 1e-9 * shp.length_m);
            let vis = visibility_shortest(&btm, &s.triangles, a, g);
            prop_assert!((vis - shp.length_m).abs() <= 1e-9 * vis, "funnel {} vs visibility {vis}", shp.length_m);
            // A random path through the portals.
            let mut poly = vec![a];
            for (i, w) in s.triangles.windows(2).enumerate() {
                let k = btm.neighbors()[w[0] as usize].iter().position(|&u| u == w[1]).unwrap();
                let tri = btm.triangles()[w[0] as usize];
                let (p, q) = (btm.points()[tri[(k + 1) % 3] as usize], btm.points()[tri[(k + 2) % 3] as usize]);
                let t = ts[(i + 37 * k) % ts.len()];
                poly.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
            poly.push(g);
            let len: f64 = poly.windows(2).map(|w| d(w[0], w[1])).sum();
            prop_assert!(len >= shp.length_m - 1e-9, "a path shorter than the SHP");
            let (s2, shp2) = btm.tether_sleeve(&poly).unwrap();
            prop_assert_eq!(&s2.triangles, &s.triangles, "sleeve {} of the slack tether differs", k);
            prop_assert!((shp2.length_m - shp.length_m).abs() <= 1e-9 * shp.length_m);
            prop_assert_eq!(shp2.path.len(), shp.path.len());
        }
    }

    /// Corridors never lose the best sleeve, and every corridor is one of the classes: its
    /// sleeve is one of the full listing's (the same triangles) with the same SHP, best first.
    #[test]
    fn corridors_keep_the_best_sleeve(
        seeds in prop::collection::vec((0u8..6, 0u8..6, 0u8..3, 0.0f64..1.0), 1..14),
        ax in 0.3f64..25.7, gx in 0.3f64..25.7,
    ) {
        const CAP: usize = 2000;
        let region = field(&seeds);
        let btm = region.triangulate().unwrap();
        let (a, g) = ([ax, 0.5], [gx, 25.5]);
        let listing: Vec<_> = btm.sleeves(a, g).unwrap().take(CAP).collect();
        let all: Vec<f64> = listing.iter().map(|s| s.shp_length_m).collect();
        let by_triangles: std::collections::HashMap<&[u32], usize> =
            listing.iter().enumerate().map(|(i, s)| (s.triangles.as_slice(), i)).collect();
        let opts = SleeveSearchOptions { corridors: true, ..SleeveSearchOptions::default() };
        let corridors: Vec<_> = btm.sleeves_with(a, g, opts).unwrap().collect();
        prop_assert!(!corridors.is_empty());
        prop_assert!((corridors[0].shp_length_m - all[0]).abs() <= 1e-9 * all[0],
            "best corridor {} vs best sleeve {}", corridors[0].shp_length_m, all[0]);
        prop_assert!(corridors.len() <= all.len().max(1) || all.len() == CAP);
        let mut last = 0.0;
        for (k, c) in corridors.iter().enumerate() {
            prop_assert!(c.shp_length_m >= last - 1e-9, "not best first");
            last = c.shp_length_m;
            // Within the listing's reach (all of it, or shorter than its last), the corridor
            // is one of its sleeves, and the SHPs are the same polyline.
            if all.len() < CAP || c.shp_length_m < all[CAP - 1] {
                let i = by_triangles.get(c.triangles.as_slice()).copied();
                prop_assert!(i.is_some(), "corridor {} is no sleeve of the listing", k);
                let want = listing[i.unwrap()].shp(&btm).unwrap();
                let got = c.shp(&btm).unwrap();
                prop_assert_eq!(&got.path, &want.path, "corridor {}", k);
                prop_assert!((c.shp_length_m - listing[i.unwrap()].shp_length_m).abs() <= 1e-9 * c.shp_length_m);
            }
        }
    }

    /// Best first and complete: the search gives every simple dual path, in SHP-length order,
    /// as brute force does.
    #[test]
    fn search_agrees_with_brute_force(
        seeds in prop::collection::vec((0u8..3, 0u8..3, 0u8..3, 0.0f64..1.0), 1..5),
        ax in 0.3f64..13.0, gx in 0.3f64..13.0,
    ) {
        let mut holes = Vec::new();
        let mut used = HashSet::new();
        for &(i, j, _, f) in &seeds {
            if used.insert((i, j)) {
                let (x, y) = (2.0 + 4.0 * f64::from(i), 2.0 + 4.0 * f64::from(j));
                holes.push(rect(x, y, x + 1.0 + f, y + 1.5));
            }
        }
        let region = Region::new(&rect(0., 0., 14., 14.), holes, RegionOptions::default()).unwrap();
        let btm = region.triangulate().unwrap();
        let (a, g) = ([ax, 0.5], [gx, 13.5]);
        let (ta, tg) = (btm.locate(a).unwrap(), btm.locate(g).unwrap());
        let brute = all_simple_paths(&btm, ta, tg, 100_000);
        let mut want: Vec<f64> = brute.iter().map(|p| btm.shp_through(p, a, g).unwrap().length_m).collect();
        want.sort_by(f64::total_cmp);
        let mut search = btm.sleeves(a, g).unwrap();
        let got: Vec<_> = search.by_ref().collect();
        prop_assert!(search.status().exhausted);
        prop_assert_eq!(got.len(), want.len());
        let paths: HashSet<_> = got.iter().map(|s| s.triangles.clone()).collect();
        prop_assert_eq!(paths.len(), got.len(), "a sleeve given twice");
        for (s, w) in got.iter().zip(&want) {
            prop_assert!((s.shp_length_m - w).abs() <= 1e-9 * w, "{} vs {}", s.shp_length_m, w);
            prop_assert!(brute.contains(&s.triangles));
        }
    }
}

#[test]
fn slack_tether_errors() {
    let region = Region::new(
        &rect(0., 0., 10., 10.),
        vec![rect(4., 4., 6., 6.)],
        RegionOptions::default(),
    )
    .unwrap();
    let btm = region.triangulate().unwrap();
    // Once around the obstacle: no sleeve holds it.
    let around = [
        [5.0, 1.0],
        [8.0, 5.0],
        [5.0, 9.0],
        [2.0, 5.0],
        [5.0, 2.0],
        [8.5, 5.0],
        [5.0, 9.5],
    ];
    assert!(matches!(
        btm.tether_sleeve(&around),
        Err(axel_geom::GeomError::TetherWindsAround { .. })
    ));
    // Straight through the obstacle.
    assert!(matches!(
        btm.tether_sleeve(&[[5.0, 1.0], [5.0, 9.0]]),
        Err(axel_geom::GeomError::TetherLeavesRegion { segment: 0 })
    ));
    // Half way round and back: the same as not going round.
    let (s, shp) = btm
        .tether_sleeve(&[
            [5.0, 1.0],
            [8.0, 5.0],
            [5.0, 9.0],
            [8.0, 5.0],
            [5.0, 1.5],
            [1.0, 5.0],
            [5.0, 9.0],
        ])
        .unwrap();
    assert!((shp.length_m - (d([5., 1.], [4., 4.]) + 2.0 + d([4., 6.], [5., 9.]))).abs() < 1e-12);
    assert_eq!(shp.anchors.len(), 2);
    assert!(shp.anchors.iter().all(|a| a.point[0] == 4.0));
    assert_eq!(s.triangles.first(), btm.locate([5.0, 1.0]).as_ref());
    assert!(
        btm.sleeves([5.0, 5.0], [5.0, 9.0]).is_err(),
        "anchor inside the obstacle"
    );
}

/// A field the proptest above found (two holes, anchor and goal at opposite corners) where
/// apex-only dominance lost the best sleeve: the dominated partial sleeve's funnel differed from
/// the dominating one's beyond the shared apex.
#[test]
fn corridors_keep_the_best_sleeve_on_the_found_field() {
    let region = field(&[
        (4, 3, 2, 0.771_270_653_833_716_2),
        (2, 3, 0, 0.764_666_307_358_648_5),
    ]);
    let btm = region.triangulate().unwrap();
    let (a, g) = (
        [21.924_931_569_916_126, 0.5],
        [16.348_937_262_070_134, 25.5],
    );
    let best = btm.sleeves(a, g).unwrap().next().unwrap().shp_length_m;
    let opts = SleeveSearchOptions {
        corridors: true,
        ..SleeveSearchOptions::default()
    };
    let corridor = btm
        .sleeves_with(a, g, opts)
        .unwrap()
        .next()
        .unwrap()
        .shp_length_m;
    assert!(
        (corridor - best).abs() <= 1e-9 * best,
        "best corridor {corridor} vs best sleeve {best}"
    );
}
