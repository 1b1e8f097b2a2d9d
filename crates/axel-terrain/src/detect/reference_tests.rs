//! Brute-force reference for obstacle detection, written as plainly as the definitions
//! (tests only): every pair of points within a generous radius, the segments, bridging
//! rounds, a flood fill from the border, 8-connected groups by breadth-first search,
//! classes by summing over the whole grid. The fast path must agree with it exactly.
//! Also the analytic cases of the issue.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use proptest::prelude::*;

use super::*;
use crate::{PlaneParams, TerrainModel};

/// Definition 4.4, plainly: is p2 compatible with p1 on the plane through p1 of unit
/// normal `n` (for a row of slope α, n = (0, −sin α, cos α)).
fn def_4_4(p1: [f64; 3], p2: [f64; 3], n: [f64; 3], p: &DetectionParams) -> bool {
    let v = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
    let d = (n[0] * v[0] + n[1] * v[1] + n[2] * v[2]).abs();
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    p.h_min_m < d && d < p.h_max_m && d / norm > p.theta_max_rad.sin()
}

/// The unit normal of the plane each row's pairs are measured against: the row plane of
/// slope α, or, for a row past the cross-slope edge, the ground's own plane of gradient
/// g = (∂z/∂x, ∂z/∂y), n = (−g_x, −g_y, 1) / ‖·‖. Which rows lie past the edge is the
/// documented rule `compat::cross_tilt` (tested on its own in `cross_slope_tests.rs`), read
/// over the whole grid: that is the window the scan reads for grids of at most `BAND_ROWS`
/// rows, the only ones that may hold such a row here.
fn row_normals(dem: &Dem, slopes: &[f64], p: &DetectionParams) -> Vec<[f64; 3]> {
    let rows = super::grid::Rows::of_dem(dem);
    let h = dem.height();
    (0..h)
        .map(
            |r| match super::compat::cross_tilt(&rows, r, (0, h), slopes[r], p.theta_max_rad) {
                Some([gx, gy]) => {
                    assert!(
                        h <= super::compat::BAND_ROWS,
                        "a tilted row on a multi-band grid"
                    );
                    let m = (1.0 + gx * gx + gy * gy).sqrt();
                    [-gx / m, -gy / m, 1.0 / m]
                }
                None => [0.0, -slopes[r].sin(), slopes[r].cos()],
            },
        )
        .collect()
}

/// The reference's result.
struct Reference {
    labels: Vec<u32>,
    obstacles: Vec<Obstacle>,
    pairs: usize,
    /// Definition 4.3 obstacles: components of the pair graph.
    components: usize,
    compatible_points: usize,
}

/// The segment rule of the fast path, restated: from the raster-first end, step along the
/// axis whose next cell boundary the line crosses first (rows on a tie).
fn segment(a: (usize, usize), b: (usize, usize)) -> Vec<(usize, usize)> {
    let (a, b) = if (a.1, a.0) <= (b.1, b.0) {
        (a, b)
    } else {
        (b, a)
    };
    let (nx, ny) = (a.0.abs_diff(b.0), a.1.abs_diff(b.1));
    let mut cells = vec![a];
    let (mut c, mut r) = a;
    let (mut ix, mut iy) = (0, 0);
    while ix < nx || iy < ny {
        // Crossing "times" (ix + ½)/nx and (iy + ½)/ny, compared as fractions.
        let step_x = iy == ny || (ix < nx && (2 * ix + 1) * ny < (2 * iy + 1) * nx);
        if step_x {
            c = if b.0 > a.0 { c + 1 } else { c - 1 };
            ix += 1;
        } else {
            r += 1;
            iy += 1;
        }
        cells.push((c, r));
    }
    cells
}

fn reference(dem: &Dem, slopes: &[f64], p: &DetectionParams, radius: usize) -> Reference {
    let (w, h) = (dem.width(), dem.height());
    let point = |c: usize, r: usize| [dem.x_m(c), dem.y_m(r), dem.get(c, r).unwrap()];
    let mut region = vec![false; w * h];
    let mut endpoint = vec![false; w * h];
    let mut pairs = 0;
    let mut pair_list: Vec<(usize, usize)> = Vec::new();
    let normal = row_normals(dem, slopes, p);
    for r1 in 0..h {
        for c1 in 0..w {
            if !dem.is_valid(c1, r1) {
                continue;
            }
            for r2 in r1.saturating_sub(radius)..(r1 + radius + 1).min(h) {
                for c2 in c1.saturating_sub(radius)..(c1 + radius + 1).min(w) {
                    if (r2, c2) <= (r1, c1) || !dem.is_valid(c2, r2) {
                        continue;
                    }
                    let (a, b) = (point(c1, r1), point(c2, r2));
                    if def_4_4(a, b, normal[r1], p) || def_4_4(b, a, normal[r2], p) {
                        pairs += 1;
                        pair_list.push((r1 * w + c1, r2 * w + c2));
                        endpoint[r1 * w + c1] = true;
                        endpoint[r2 * w + c2] = true;
                        for (c, r) in segment((c1, r1), (c2, r2)) {
                            region[r * w + c] = true;
                        }
                    }
                }
            }
        }
    }
    // Bridging rounds.
    loop {
        let mut found = Vec::new();
        for r in 0..h.saturating_sub(1) {
            for c in 0..w.saturating_sub(1) {
                let q = [
                    region[r * w + c],
                    region[r * w + c + 1],
                    region[(r + 1) * w + c],
                    region[(r + 1) * w + c + 1],
                ];
                if q == [true, false, false, true] || q == [false, true, true, false] {
                    found.push((r, c));
                }
            }
        }
        if found.is_empty() {
            break;
        }
        for (r, c) in found {
            for i in [
                r * w + c,
                r * w + c + 1,
                (r + 1) * w + c,
                (r + 1) * w + c + 1,
            ] {
                region[i] = true;
            }
        }
    }
    // Fill: free cells the border cannot reach through 4-connected free cells.
    let mut outside = vec![false; w * h];
    let mut queue = VecDeque::new();
    for r in 0..h {
        for c in 0..w {
            if (r == 0 || c == 0 || r == h - 1 || c == w - 1) && !region[r * w + c] {
                outside[r * w + c] = true;
                queue.push_back((c, r));
            }
        }
    }
    while let Some((c, r)) = queue.pop_front() {
        let near = [
            (c.wrapping_sub(1), r),
            (c + 1, r),
            (c, r.wrapping_sub(1)),
            (c, r + 1),
        ];
        for (nc, nr) in near {
            if nc < w && nr < h && !region[nr * w + nc] && !outside[nr * w + nc] {
                outside[nr * w + nc] = true;
                queue.push_back((nc, nr));
            }
        }
    }
    for i in 0..w * h {
        if !outside[i] {
            region[i] = true;
        }
    }
    // Groups, 8-connected, numbered in raster order.
    let mut group = vec![0u32; w * h];
    let mut next = 0;
    for start in 0..w * h {
        if !region[start] || group[start] != 0 {
            continue;
        }
        next += 1;
        group[start] = next;
        let mut queue = VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            let (c, r) = ((i % w) as isize, (i / w) as isize);
            for dr in -1..=1 {
                for dc in -1..=1 {
                    let (nc, nr) = (c + dc, r + dr);
                    if nc >= 0 && nr >= 0 && (nc as usize) < w && (nr as usize) < h {
                        let j = nr as usize * w + nc as usize;
                        if region[j] && group[j] == 0 {
                            group[j] = next;
                            queue.push_back(j);
                        }
                    }
                }
            }
        }
    }
    let labels: Vec<u32> = (0..w * h)
        .map(|i| {
            if dem.is_valid(i % w, i / w) {
                group[i]
            } else {
                0
            }
        })
        .collect();
    // Classes and the table.
    let mut obstacles = Vec::new();
    for id in 1..=next {
        let mut cells = 0u64;
        let (mut sum_c, mut sum_r) = (0u64, 0u64);
        let (mut c0, mut c1, mut r0, mut r1) = (usize::MAX, 0, usize::MAX, 0);
        for r in 0..h {
            for c in 0..w {
                if group[r * w + c] == id {
                    c0 = c0.min(c);
                    c1 = c1.max(c);
                    r0 = r0.min(r);
                    r1 = r1.max(r);
                    if labels[r * w + c] == id {
                        cells += 1;
                        sum_c += c as u64;
                        sum_r += r as u64;
                    }
                }
            }
        }
        let row_c = ((2 * sum_r + cells) / (2 * cells)) as usize;
        let alpha = slopes[row_c];
        let above = |c: usize, r: usize| {
            dem.get(c, r).unwrap() * alpha.cos() - (dem.y_m(r) - dem.y_m(row_c)) * alpha.sin()
        };
        let (mut sum_in, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        let (mut sum_ring, mut ring) = (0.0, 0u64);
        for r in 0..h {
            for c in 0..w {
                if labels[r * w + c] == id {
                    let v = above(c, r);
                    sum_in += v;
                    lo = lo.min(v);
                    hi = hi.max(v);
                } else if group[r * w + c] != id && dem.is_valid(c, r) {
                    let touches = (r.saturating_sub(1)..(r + 2).min(h)).any(|rr| {
                        (c.saturating_sub(1)..(c + 2).min(w)).any(|cc| group[rr * w + cc] == id)
                    });
                    if touches {
                        sum_ring += above(c, r);
                        ring += 1;
                    }
                }
            }
        }
        let mean_in = sum_in / cells as f64;
        let (class, mean_above_ring_m, peak_above_plane_m) = if ring == 0 {
            (ObstacleClass::Positive, 0.0, hi - mean_in)
        } else {
            let mean_ring = sum_ring / ring as f64;
            if mean_ring < mean_in {
                (ObstacleClass::Positive, mean_in - mean_ring, hi - mean_ring)
            } else {
                (ObstacleClass::Negative, mean_in - mean_ring, lo - mean_ring)
            }
        };
        let (cx, cy) = (dem.cell_x_m(), dem.cell_y_m());
        obstacles.push(Obstacle {
            id,
            class,
            cells: cells as usize,
            ring_cells: ring as usize,
            bbox: CellBox {
                col_min: c0,
                col_max: c1,
                row_min: r0,
                row_max: r1,
                x_min_m: dem.x_m(c0) - 0.5 * cx,
                x_max_m: dem.x_m(c1) + 0.5 * cx,
                y_min_m: dem.y_m(r0) - 0.5 * cy,
                y_max_m: dem.y_m(r1) + 0.5 * cy,
            },
            centroid_m: [
                dem.origin_m()[0] + cx * (sum_c as f64 / cells as f64),
                dem.origin_m()[1] + cy * (sum_r as f64 / cells as f64),
            ],
            mean_above_ring_m,
            peak_above_plane_m,
        });
    }
    // Definition 4.3 by breadth-first search over the pair graph.
    let mut adj: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &(a, b) in &pair_list {
        adj.entry(a).or_default().push(b);
        adj.entry(b).or_default().push(a);
    }
    let mut seen = BTreeSet::new();
    let mut components = 0;
    for &start in adj.keys() {
        if !seen.insert(start) {
            continue;
        }
        components += 1;
        let mut queue = VecDeque::from([start]);
        while let Some(v) = queue.pop_front() {
            for &u in &adj[&v] {
                if seen.insert(u) {
                    queue.push_back(u);
                }
            }
        }
    }
    Reference {
        labels,
        obstacles,
        pairs,
        components,
        compatible_points: endpoint.iter().filter(|&&e| e).count(),
    }
}

fn assert_agrees(dem: &Dem, slopes: &[f64], p: &DetectionParams, radius: usize) -> ObstacleMap {
    let fast = detect_with_slopes(dem, slopes, p).unwrap();
    let slow = reference(dem, slopes, p, radius);
    assert_eq!(fast.stats().compatible_pairs, slow.pairs, "pair count");
    assert_eq!(
        fast.pair_components(),
        slow.components,
        "Definition 4.3 components"
    );
    // Every chain lies in one group and every group holds one.
    assert!(fast.pair_components() >= fast.len());
    assert_eq!(
        fast.stats().compatible_points,
        slow.compatible_points,
        "compatible points"
    );
    assert!(fast.labels() == slow.labels.as_slice(), "labels differ");
    assert_eq!(fast.obstacles(), slow.obstacles.as_slice());
    fast
}

/// A random rough DEM: a sloped plane, boxes and pits, noise, some no-data.
fn random_dem(seed: u64, w: usize, h: usize, nodata_pct: u64, cell: [f64; 2]) -> Dem {
    let mut s = seed | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let tilt = -1.2 * rnd();
    let mut z: Vec<f64> = (0..w * h)
        .map(|i| tilt * (i / w) as f64 * cell[1] + 0.3 * rnd())
        .collect();
    for _ in 0..(w * h / 40).max(2) {
        let (c, r) = ((rnd() * w as f64) as usize, (rnd() * h as f64) as usize);
        let (bw, bh) = (1 + (rnd() * 4.0) as usize, 1 + (rnd() * 4.0) as usize);
        let dz = 5.0 * rnd() - 2.0;
        for rr in r..(r + bh).min(h) {
            for cc in c..(c + bw).min(w) {
                z[rr * w + cc] += dz;
            }
        }
    }
    let mask: Vec<bool> = (0..w * h)
        .map(|_| rnd() * 100.0 < nodata_pct as f64)
        .collect();
    let heights = z.iter().map(|&v| v as f32).collect();
    Dem::with_nodata(w, h, cell[0], cell[1], heights, Some(mask)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn fast_path_equals_brute_force_on_random_dems(
        seed in any::<u64>(),
        w in 3usize..26,
        h in 3usize..26,
        nodata_pct in 0u64..12,
        cell_y in prop::sample::select(vec![1.0, 0.75, 1.5]),
        h_max in 1.0f64..4.0,
        theta_deg in 25.0f64..60.0,
    ) {
        let dem = random_dem(seed, w, h, nodata_pct, [1.0, cell_y]).with_origin([100.0, 2000.0]);
        let p = DetectionParams::new(0.1, h_max, theta_deg.to_radians()).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default());
        let slopes: Vec<f64> = match &model {
            Ok(m) => m.planes().iter().map(|pl| pl.slope_rad).collect(),
            Err(_) => vec![-0.3; h],
        };
        // Every pair of the grid: the radius covers it whole.
        assert_agrees(&dem, &slopes, &p, w.max(h));
    }

    #[test]
    fn result_does_not_depend_on_the_thread_count(seed in any::<u64>()) {
        let dem = random_dem(seed, 60, 150, 3, [1.0, 1.0]);
        let slopes = vec![-0.5; 150];
        let p = DetectionParams::default();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap()
            .install(|| detect_with_slopes(&dem, &slopes, &p).unwrap());
        let three = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap()
            .install(|| detect_with_slopes(&dem, &slopes, &p).unwrap());
        prop_assert!(one.labels() == three.labels());
        prop_assert_eq!(one.obstacles(), three.obstacles());
    }
}

/// A flat (or sloped by `tan_a`) DEM w × h with a block of `dz_normal` (normal to the plane)
/// over columns `c0..c1`, rows `r0..r1`.
fn block_dem(w: usize, h: usize, tan_a: f64, block: [usize; 4], dz_normal: f64) -> Dem {
    let [c0, c1, r0, r1] = block;
    let lift = dz_normal / tan_a.atan().cos();
    let heights = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            let inside = (c0..c1).contains(&c) && (r0..r1).contains(&r);
            (tan_a * r as f64 + if inside { lift } else { 0.0 }) as f32
        })
        .collect();
    Dem::new(w, h, 1.0, 1.0, heights).unwrap()
}

/// The cells of the block and its 4-neighbour ring (the compatible floor cells on flat
/// ground: at 1 m a floor cell is compatible with a 1 m box cell only when h < cot 40° m).
fn box_and_ring(w: usize, block: [usize; 4]) -> Vec<usize> {
    let [c0, c1, r0, r1] = block;
    let mut cells = Vec::new();
    for r in r0 - 1..=r1 {
        for c in c0 - 1..=c1 {
            let in_cols = (c0..c1).contains(&c);
            let in_rows = (r0..r1).contains(&r);
            if in_cols || in_rows {
                cells.push(r * w + c);
            }
        }
    }
    cells
}

#[test]
fn flat_box_is_one_positive_obstacle_with_exact_footprint() {
    let (w, h) = (40, 30);
    let block = [15, 21, 10, 16];
    let dem = block_dem(w, h, 0.0, block, 1.0);
    let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
    assert_eq!(map.len(), 1);
    assert_eq!(map.obstacles()[0].class, ObstacleClass::Positive);
    let got: Vec<usize> = (0..w * h).filter(|&i| map.labels()[i] == 1).collect();
    assert_eq!(got, box_and_ring(w, block));
    // The 4 × 4 top inside the box's rim is flat: it joins by the fill.
    assert_eq!(map.stats().filled_cells, 16);
    // 36 box cells at 1 m and 24 floor cells at 0 against a ring at 0.
    assert_eq!(map.obstacles()[0].peak_above_plane_m, 1.0);
    assert!((map.obstacles()[0].mean_above_ring_m - 0.6).abs() < 1e-12);

    // With the model's own row slopes (rows through the box are tilted a little) on a wide
    // DEM, the same footprint.
    let (w, h) = (400, 30);
    let dem = block_dem(w, h, 0.0, block, 1.0);
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let map = detect_obstacles(&dem, &model, &DetectionParams::default()).unwrap();
    let got: Vec<usize> = (0..w * h).filter(|&i| map.labels()[i] == 1).collect();
    assert_eq!(map.len(), 1);
    assert_eq!(got, box_and_ring(w, block));
}

#[test]
fn flat_pit_is_one_negative_obstacle() {
    let (w, h) = (40, 30);
    let block = [15, 21, 10, 16];
    let dem = block_dem(w, h, 0.0, block, -1.0);
    let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
    assert_eq!(map.len(), 1);
    let ob = &map.obstacles()[0];
    assert_eq!(ob.class, ObstacleClass::Negative);
    assert_eq!(ob.peak_above_plane_m, -1.0);
    let got: Vec<usize> = (0..w * h).filter(|&i| map.labels()[i] == 1).collect();
    assert_eq!(got, box_and_ring(w, block));
}

#[test]
fn box_on_a_45_degree_plane_is_one_positive_obstacle() {
    // The box stands 1 m out of the plane (normal height), its walls vertical. Relative to
    // the plane its up-slope wall is steep; at 1 m sampling the down-slope wall's nearest
    // floor point lies 2.4 m along the plane, under θ_max: the definition then sees the
    // up-slope face only. Sampled at 0.1 m every wall is steeper than θ_max along the plane.
    let p = DetectionParams::default();
    let (w, h) = (12, 14);
    let block = [4, 8, 5, 9];
    let dem = block_dem(w, h, -1.0, block, 1.0);
    let slopes = vec![-std::f64::consts::FRAC_PI_4; h];
    let map = assert_agrees(&dem, &slopes, &p, 8);
    assert_eq!(map.len(), 1);
    assert_eq!(map.obstacles()[0].class, ObstacleClass::Positive);
    assert!((block[0]..block[1]).all(|c| map.labels()[block[2] * w + c] == 1));

    // 0.1 m cells: a 1 m box (10 × 10 cells) on a 45° plane, every box cell an obstacle.
    let (w, h, cell) = (40usize, 40usize, 0.1);
    let lift = 1.0 / std::f64::consts::FRAC_PI_4.cos();
    let heights = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            let inside = (15..25).contains(&c) && (15..25).contains(&r);
            (-(r as f64) * cell + if inside { lift } else { 0.0 }) as f32
        })
        .collect();
    let dem = Dem::new(w, h, cell, cell, heights).unwrap();
    let map = detect_with_slopes(&dem, &vec![-std::f64::consts::FRAC_PI_4; h], &p).unwrap();
    assert_eq!(map.len(), 1);
    assert_eq!(map.obstacles()[0].class, ObstacleClass::Positive);
    for r in 15..25 {
        for c in 15..25 {
            assert_eq!(map.labels()[r * w + c], 1, "box cell ({c}, {r})");
        }
    }
    // Nothing far from the box: a floor point is compatible with a box point of normal
    // height 1 m only within cot θ_max = 1.19 m of it along the plane (< 2 m in x and y).
    let bb = map.obstacles()[0].bbox;
    assert!(
        15 - bb.col_min <= 20
            && bb.col_max - 24 <= 20
            && 15 - bb.row_min <= 20
            && bb.row_max - 24 <= 20
    );
    assert!(
        bb.col_min < 15 && bb.col_max > 24,
        "the floor beside the box is compatible too"
    );
}

#[test]
fn five_centimetre_step_is_nothing() {
    let (w, h) = (30, 20);
    let heights = (0..w * h)
        .map(|i| if i % w >= 15 { 0.05 } else { 0.0 })
        .collect();
    let dem = Dem::new(w, h, 1.0, 1.0, heights).unwrap();
    let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
    assert!(map.is_empty());
}

#[test]
fn cliff_taller_than_h_max_is_not_an_obstacle() {
    // Definition 4.4 bounds d < H_max: across a vertical 4 m cliff every pair has d = 4 m,
    // and on either side d = 0, so a cliff taller than H_max yields no obstacle at all. A
    // 2.5 m cliff is a strip along its foot and brink (open at the DEM border: no fill).
    let (w, h) = (30, 20);
    for (step, expect_empty) in [(4.0f32, true), (2.5, false)] {
        let heights = (0..w * h)
            .map(|i| if i % w >= 15 { step } else { 0.0 })
            .collect();
        let dem = Dem::new(w, h, 1.0, 1.0, heights).unwrap();
        let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
        assert_eq!(map.is_empty(), expect_empty, "step {step}");
        if !expect_empty {
            assert_eq!(map.len(), 1);
            assert_eq!(map.stats().filled_cells, 0);
            let ob = &map.obstacles()[0];
            assert_eq!((ob.bbox.row_min, ob.bbox.row_max), (0, h - 1));
        }
    }
}

#[test]
fn nodata_is_never_compatible_nor_labelled() {
    let (w, h) = (20, 20);
    let block = [6, 12, 6, 12];
    let flat = block_dem(w, h, 0.0, block, 1.0);
    let (heights, _) = flat.into_parts();
    // A no-data hole in the middle of the box's top, and one on the floor ring.
    let mut mask = vec![false; w * h];
    mask[9 * w + 9] = true;
    mask[5 * w + 8] = true;
    let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(mask)).unwrap();
    let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
    assert_eq!(map.len(), 1);
    assert_eq!(map.labels()[9 * w + 9], 0);
    assert_eq!(map.labels()[5 * w + 8], 0);
}

#[test]
fn crater_wall_window_agrees_with_brute_force() {
    let params = crate::WallParams::default();
    let Ok(dem) = crate::synthetic_wall(&crate::WallParams {
        width_m: 200.0,
        length_m: 1400.0,
        ..params
    }) else {
        panic!("the synthetic wall generator failed");
    };
    // A 200 × 200 m window across the crest and onto the wall.
    let win = dem.window(0, 1000, 200, 200).unwrap();
    let model = TerrainModel::new(&win, &PlaneParams::default()).unwrap();
    let slopes: Vec<f64> = model.planes().iter().map(|pl| pl.slope_rad).collect();
    let map = assert_agrees(&win, &slopes, &DetectionParams::default(), 6);
    assert!(!map.is_empty(), "the wall window holds obstacles");
}

#[test]
fn params_are_validated() {
    assert!(DetectionParams::new(0.1, 3.0, 40f64.to_radians()).is_ok());
    assert!(DetectionParams::new(-0.1, 3.0, 0.7).is_err());
    assert!(DetectionParams::new(0.5, 0.4, 0.7).is_err());
    assert!(DetectionParams::new(0.1, f64::NAN, 0.7).is_err());
    assert!(DetectionParams::new(0.1, 3.0, 0.0).is_err());
    assert!(DetectionParams::new(0.1, 3.0, 1.6).is_err());
    let r = DetectionParams::from_rover_limits(0.2, 30f64.to_radians(), 3.0).unwrap();
    assert_eq!((r.h_min_m, r.theta_max_rad), (0.2, 30f64.to_radians()));
    let d = DetectionParams::default();
    assert_eq!((d.h_min_m, d.h_max_m), (0.1, 3.0));
    let dem = Dem::new(3, 3, 1.0, 1.0, vec![0.0; 9]).unwrap();
    let other = Dem::new(3, 4, 1.0, 1.0, vec![0.0; 12]).unwrap();
    let model = TerrainModel::new(&other, &PlaneParams::default()).unwrap();
    assert!(matches!(
        detect_obstacles(&dem, &model, &d),
        Err(TerrainError::ModelMismatch {
            dem_rows: 3,
            model_rows: 4
        })
    ));
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether closed segments a–b and c–d share a point (exact on grid coordinates).
fn segments_touch(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        orient(p, q, r) == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    (o1 * o2 < 0.0 && o3 * o4 < 0.0) || on(a, b, c) || on(a, b, d) || on(c, d, a) || on(c, d, b)
}

fn area(ring: &[[f64; 2]]) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// Simple: non-adjacent edges share no point, adjacent ones only their vertex, no two
/// consecutive edges collinear.
fn assert_simple(ring: &[[f64; 2]]) {
    let n = ring.len();
    assert!(n >= 4, "a grid polygon has at least 4 vertices");
    for i in 0..n {
        let (a, b, c) = (ring[i], ring[(i + 1) % n], ring[(i + 2) % n]);
        assert!(orient(a, b, c) != 0.0, "collinear step at {b:?}");
        for j in i + 2..n {
            if (j + 1) % n == i {
                continue;
            }
            let (p, q) = (ring[j], ring[(j + 1) % n]);
            assert!(
                !segments_touch(a, b, p, q),
                "edges {a:?}-{b:?} and {p:?}-{q:?} meet"
            );
        }
    }
}

/// Whether `p` is strictly inside or on the ring (crossing number plus boundary test).
fn inside_or_on(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if segments_touch(a, b, p, p) {
            return true;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn outlines_are_simple_ccw_and_cover_exactly_the_region(
        seed in any::<u64>(),
        w in 4usize..40,
        h in 4usize..40,
        nodata_pct in 0u64..10,
        tol in prop::sample::select(vec![0.0, 0.8, 1.5, 3.0]),
    ) {
        let dem = random_dem(seed, w, h, nodata_pct, [1.0, 1.0]);
        let slopes = vec![-0.6; h];
        let map = detect_with_slopes(&dem, &slopes, &DetectionParams::default()).unwrap();
        let exact = map.outlines(0.0).unwrap();
        let by_group = super::classify::runs_by_group(&map.regions);
        prop_assert_eq!(exact.len(), map.len());
        for (o, runs) in exact.iter().zip(&by_group) {
            assert_simple(&o.vertices);
            let cells: u32 = runs.iter().map(|r| r.end - r.start).sum();
            prop_assert_eq!(area(&o.vertices), f64::from(cells));
            // Every region cell centre is inside its outline.
            for run in runs {
                for c in run.start..run.end {
                    let centre = [f64::from(c), f64::from(run.row)];
                    prop_assert!(inside_or_on(&o.vertices, centre));
                }
            }
        }
        let simple = map.outlines(tol).unwrap();
        for (s, e) in simple.iter().zip(&exact) {
            assert_simple(&s.vertices);
            prop_assert!(area(&s.vertices) >= area(&e.vertices));
            prop_assert!(s.vertices.len() <= e.vertices.len());
            // Never shrinks: every exact vertex is inside or on the simplified ring.
            for &v in &e.vertices {
                prop_assert!(inside_or_on(&s.vertices, v));
            }
            // Within the tolerance: every simplified vertex is an exact vertex.
            for v in &s.vertices {
                prop_assert!(e.vertices.contains(v));
            }
        }
        // Distinct obstacles stay disjoint.
        for i in 0..simple.len() {
            for j in i + 1..simple.len() {
                let (a, b) = (&simple[i].vertices, &simple[j].vertices);
                for k in 0..a.len() {
                    for l in 0..b.len() {
                        prop_assert!(!segments_touch(a[k], a[(k + 1) % a.len()], b[l], b[(l + 1) % b.len()]));
                    }
                }
                prop_assert!(!inside_or_on(b, a[0]) && !inside_or_on(a, b[0]));
            }
        }
    }
}

/// Two 2 m boxes 4 cells apart on flat ground: no ground cell is compatible with both (a
/// 2 m step is steep enough only within 2 m, horizontally), so Definition 4.3 sees two
/// obstacles; the segments of the pairs fill the gap, so the map has one merged group.
/// The two counts differ, which is why both are reported.
#[test]
fn definition_4_3_components_are_not_the_merged_groups() {
    let (w, h) = (24, 16);
    let heights = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            let boxed = (5..8).contains(&r) && ((5..8).contains(&c) || (12..15).contains(&c));
            if boxed { 2.0 } else { 0.0 }
        })
        .collect();
    let dem = Dem::new(w, h, 1.0, 1.0, heights).unwrap();
    let map = assert_agrees(&dem, &vec![0.0; h], &DetectionParams::default(), 6);
    assert_eq!(map.pair_components(), 2);
    assert_eq!(map.len(), 1);
}
