//! Speed of sloped-terrain obstacle detection (issue 3): the whole embedded crater wall (1 km
//! × 12 km at 1 m = 12M points), detection + labelling + fill + classes, on all cores.
//!
//! Target: ≤ 0.25 s, aim 0.12 s; peak extra memory ≤ 2× the DEM (48 MB of f32 heights).
//! In the same run, once: the peak heap growth during one detection (a counting global
//! allocator), the brute-force definition (every pair within a generous radius, plain f64,
//! union-find) on a 100-row slice, and the numpy peer `benches/peers/detect_numpy.py` on the
//! same DEM written to `.npy`; the ratios are printed. And the roofline: a STREAM triad's
//! bandwidth on this machine against detection's least traffic (9 bytes a point).
//! Run: `cargo bench --bench detect`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

mod common;
#[path = "peers/detect_rayon.rs"]
mod detect_rayon;

use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt::Write as _;
use std::hint::black_box;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use axel_terrain::{
    Dem, DetectionParams, PlaneParams, TerrainModel, WallParams, detect_obstacles,
    sloped_compatible, synthetic_wall, write_dem,
};
use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;

/// The system allocator, counting live and peak heap bytes.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

#[allow(
    unsafe_code,
    reason = "a GlobalAlloc is an unsafe trait; every call forwards to System"
)]
// SAFETY: every method forwards to `System` with the caller's layout and pointer unchanged;
// the counters are plain atomics.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as is.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            let live = LIVE.fetch_add(new_size, Ordering::Relaxed) + new_size;
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Root of `x` in a disjoint-set forest (path halving).
fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// The brute-force definition on rows `r0..r1`: every pair within `radius` cells, Definition
/// 4.4 in both directions, union-find over the compatible pairs. Returns (points in a pair,
/// components).
fn brute_force(
    dem: &Dem,
    model: &TerrainModel,
    p: &DetectionParams,
    r0: usize,
    r1: usize,
    radius: usize,
) -> (usize, usize) {
    let w = dem.width();
    let n = (r1 - r0) * w;
    let mut parent: Vec<usize> = (0..n).collect();
    let mut in_pair = vec![false; n];
    for r in r0..r1 {
        for c in 0..w {
            let Some(z1) = dem.get(c, r) else { continue };
            let a = [dem.x_m(c), dem.y_m(r), z1];
            for rr in r.saturating_sub(radius)..(r + radius + 1).min(r1) {
                for cc in c.saturating_sub(radius)..(c + radius + 1).min(w) {
                    if (rr, cc) <= (r, c) {
                        continue;
                    }
                    let Some(z2) = dem.get(cc, rr) else { continue };
                    let b = [dem.x_m(cc), dem.y_m(rr), z2];
                    if sloped_compatible(a, b, model.slope_rad(r), p)
                        || sloped_compatible(b, a, model.slope_rad(rr), p)
                    {
                        let (i, j) = ((r - r0) * w + c, (rr - r0) * w + cc);
                        in_pair[i] = true;
                        in_pair[j] = true;
                        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                        parent[ri.max(rj)] = ri.min(rj);
                    }
                }
            }
        }
    }
    let comps = (0..n)
        .filter(|&i| in_pair[i] && find(&mut parent, i) == i)
        .count();
    (in_pair.iter().filter(|&&b| b).count(), comps)
}

fn bench(c: &mut Criterion) {
    let dem = synthetic_wall(&WallParams::default()).expect("default wall");
    let model = TerrainModel::new(&dem, &PlaneParams::default()).expect("planes");
    let params = DetectionParams::default();
    let dem_bytes = dem.len() * 4;

    // Peak heap growth over one detection (the result included).
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let t = Instant::now();
    let map = detect_obstacles(&dem, &model, &params).expect("detect");
    let once_s = t.elapsed().as_secs_f64();
    let peak = PEAK.load(Ordering::Relaxed) - before;
    let y = |m: f64| ((m - dem.origin_m()[1]) / dem.cell_y_m()) as usize;
    let (a, b) = (y(1000.0), y(5000.0));
    let in_band: Vec<_> = map
        .obstacles()
        .iter()
        .filter(|o| (a..b).contains(&((o.centroid_m[1] - dem.origin_m()[1]) as usize)))
        .collect();
    let pos = in_band
        .iter()
        .filter(|o| o.class == axel_terrain::ObstacleClass::Positive)
        .count();
    println!(
        "detect: {} points, {} obstacles ({} positive), first run {:.3} s; peak extra heap {:.1} MB = {:.2}x the DEM ({:.1} MB)",
        dem.len(),
        map.len(),
        map.positive_count(),
        once_s,
        peak as f64 / 1e6,
        peak as f64 / dem_bytes as f64,
        dem_bytes as f64 / 1e6
    );
    println!(
        "detect: y in [1, 5] km: {} groups, {:.1} % positive; stats {:?}",
        in_band.len(),
        100.0 * pos as f64 / in_band.len().max(1) as f64,
        map.stats()
    );
    drop(map);

    let mut g = c.benchmark_group("detect");
    g.sample_size(10);
    g.bench_function("shackleton_wall_12M", |bch| {
        bch.iter(|| black_box(detect_obstacles(black_box(&dem), &model, &params).expect("detect")));
    });
    g.finish();

    // Fast path timed the plain way for the ratios (median of 5).
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            black_box(detect_obstacles(&dem, &model, &params).expect("detect"));
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let fast_s = times[2];

    // The plain rayon baseline (benches/peers/detect_rayon.rs) on the whole wall: same
    // compatible points, pairs and Definition 4.3 components first, then the median of 3.
    let slopes: Vec<f64> = model.planes().iter().map(|p| p.slope_rad).collect();
    let base = detect_rayon::detect(&dem, &slopes, &params);
    let lib = detect_obstacles(&dem, &model, &params).expect("detect");
    let s = lib.stats();
    assert_eq!(
        (
            base.compatible_points,
            base.compatible_pairs,
            base.pair_components
        ),
        (s.compatible_points, s.compatible_pairs, s.pair_components),
        "the baseline and the library disagree on the compatible pairs"
    );
    drop(lib);
    let mut base_times: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            black_box(detect_rayon::detect(&dem, &slopes, &params));
            t.elapsed().as_secs_f64()
        })
        .collect();
    base_times.sort_by(f64::total_cmp);
    println!(
        "detect: rayon baseline {:.3} s (median of 3, {} threads), detect_obstacles {fast_s:.3} s: {:.1}x; same {} compatible points, {} pairs, {} components",
        base_times[1],
        rayon::current_num_threads(),
        base_times[1] / fast_s,
        base.compatible_points,
        base.compatible_pairs,
        base.pair_components
    );

    // The roofline: this machine's memory bandwidth by a STREAM triad (a = b + s·c over three
    // f32 arrays the size of the DEM, rows in parallel, median of 5; counted as STREAM does,
    // 12 bytes a point), against what detection must move at the least: each height read once
    // (4 B), the obstacle mask (1 B) and the label grid (4 B) written once: 9 B a point.
    let n = dem.len();
    let (b_arr, c_arr) = (vec![1.0f32; n], vec![2.0f32; n]);
    let mut a_arr = vec![0.0f32; n];
    let mut triad: Vec<f64> = (0..5)
        .map(|k| {
            let s = 0.5 + k as f32;
            let t = Instant::now();
            a_arr
                .par_chunks_mut(1 << 16)
                .zip(b_arr.par_chunks(1 << 16))
                .zip(c_arr.par_chunks(1 << 16))
                .for_each(|((a, b), c)| {
                    for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                        *a = *b + s * *c;
                    }
                });
            black_box(&a_arr);
            t.elapsed().as_secs_f64()
        })
        .collect();
    triad.sort_by(f64::total_cmp);
    let bandwidth = 12.0 * n as f64 / triad[2];
    let floor_s = 9.0 * n as f64 / bandwidth;
    println!(
        "detect: roofline: STREAM triad {:.1} GB/s ({} threads, median of 5); detection's 9 B a point at that rate {:.4} s; detect_obstacles {fast_s:.3} s = {:.1}x the floor",
        bandwidth / 1e9,
        rayon::current_num_threads(),
        floor_s,
        fast_s / floor_s
    );
    drop((a_arr, b_arr, c_arr));

    // Brute force on a slice of 100 rows (100k points), per point.
    let (r0, r1) = (3000, 3100);
    let t = Instant::now();
    let (bf_points, bf_comps) = brute_force(&dem, &model, &params, r0, r1, 6);
    let bf_s = t.elapsed().as_secs_f64();
    let slice_points = (r1 - r0) * dem.width();
    let bf_full = bf_s * dem.len() as f64 / slice_points as f64;
    println!(
        "detect: brute force on rows {r0}..{r1}: {bf_s:.2} s ({bf_points} compatible points, {bf_comps} components) = {bf_full:.1} s per 12M points, {:.0}x the fast path ({fast_s:.3} s)",
        bf_full / fast_s
    );

    // numpy peer on the same DEM.
    let dir = std::env::temp_dir().join(format!("axel-detect-bench-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_ok() {
        let npy = dir.join("wall.npy");
        let slopes_txt = dir.join("slopes.txt");
        let mut slopes = String::new();
        for p in model.planes() {
            let _ = writeln!(slopes, "{:.17e}", p.slope_rad);
        }
        if write_dem(&dem, &npy).is_ok() && std::fs::write(&slopes_txt, slopes).is_ok() {
            let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/detect_numpy.py");
            let out = Command::new(common::peer_python())
                .arg(script)
                .arg(&npy)
                .arg(&slopes_txt)
                .arg(dem.cell_x_m().to_string())
                .arg(dem.cell_y_m().to_string())
                .output();
            match out {
                Ok(o) if o.status.success() => {
                    let text = String::from_utf8_lossy(&o.stdout);
                    let secs = serde_json::from_str::<serde_json::Value>(text.trim())
                        .ok()
                        .and_then(|v| v["seconds"].as_f64());
                    println!("detect: numpy peer: {}", text.trim());
                    if let Some(s) = secs {
                        println!("detect: numpy / fast path = {:.1}x", s / fast_s);
                    }
                }
                Ok(o) => println!(
                    "detect: numpy peer failed: {}",
                    String::from_utf8_lossy(&o.stderr)
                ),
                Err(e) => println!("detect: numpy peer not run: {e}"),
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
