//! Speed of the planning geometry (issue 5) on the thesis's Shackleton case (§4.7): the region
//! y ∈ [1.1 km, 4.7 km] of the synthetic crater wall with all its positive obstacles as holes;
//! anchor [550, 1100], goal [500, 4700].
//!
//! Targets: BTM ≤ 20 ms, first sleeve + SHP ≤ 5 ms, the 10 best sleeves (with SHPs) ≤ 50 ms.
//! Setup (wall, planes, detection, outlines, region) runs once, outside the timings; the sizes
//! are printed. Also a stress field of 3000 seeded grid-like holes in the same rectangle. Run: `cargo bench --bench plan`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::hint::black_box;
use std::time::Instant;

use axel_plan::{Region, RegionFromObstacles, RegionOptions};
use axel_terrain::{
    DetectionParams, PlaneParams, TerrainModel, WallParams, detect_obstacles, synthetic_wall,
};
use criterion::{Criterion, criterion_group, criterion_main};

const ANCHOR: [f64; 2] = [550.0, 1100.0];
const GOAL: [f64; 2] = [500.0, 4700.0];

fn region(tolerance_m: f64) -> Region {
    let t = Instant::now();
    let dem = synthetic_wall(&WallParams {
        length_m: 5_000.0,
        ..WallParams::default()
    })
    .expect("wall");
    let model = TerrainModel::new(&dem, &PlaneParams::default()).expect("planes");
    let map = detect_obstacles(&dem, &model, &DetectionParams::default()).expect("detection");
    let region = Region::from_obstacles(&map, tolerance_m, ANCHOR, GOAL, RegionOptions::default())
        .expect("region");
    let verts: usize = region.outer().len() + region.holes().iter().map(Vec::len).sum::<usize>();
    println!(
        "setup {:.1} s: {} obstacles ({} positive); region tolerance {tolerance_m} m: {} holes, {verts} vertices; {:?}",
        t.elapsed().as_secs_f64(),
        map.len(),
        map.positive_count(),
        region.holes().len(),
        region.report()
    );
    region
}

/// A stress field: 3000 seeded grid-like rectilinear holes (L, T and plus shapes of 4–24 m,
/// many equal y-coordinates, some 1 mm apart) over x ∈ [0, 1000], y ∈ [1100, 4700].
fn field() -> Region {
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (nx, ny) = (30, 100);
    let (cw, ch) = (1000.0 / f64::from(nx), 3600.0 / f64::from(ny));
    let mut holes = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let s = 4.0 + 20.0 * next();
            let x = f64::from(i) * cw + (cw - s) * next();
            let y = 1100.0 + f64::from(j) * ch + (ch - s) * next();
            let (x, y, s) = (x.round(), y.round(), s.round());
            let (m, n) = ((x + 0.4 * s).round(), (y + 0.4 * s).round());
            let shape = match (i + j) % 3 {
                0 => vec![
                    [x, y],
                    [x + s, y],
                    [x + s, n],
                    [m, n],
                    [m, y + s],
                    [x, y + s],
                ],
                1 => vec![
                    [x, y],
                    [x + s, y],
                    [x + s, n],
                    [(x + 0.6 * s).round(), n],
                    [(x + 0.6 * s).round(), y + s],
                    [m, y + s],
                    [m, n],
                    [x, n],
                ],
                _ => vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]],
            };
            holes.push(((j * nx + i) as u32, shape));
        }
    }
    Region::between_rows(0.0, 1000.0, 1099.0, 4701.0, holes, RegionOptions::default())
        .expect("field")
}

fn bench(c: &mut Criterion) {
    let stress = field();
    let verts: usize = stress.holes().iter().map(Vec::len).sum();
    println!(
        "stress field: {} holes, {verts} vertices; {:?}",
        stress.holes().len(),
        stress.report()
    );
    for (name, region) in [
        ("tol1", region(1.0)),
        ("tol0", region(0.0)),
        ("field3000", stress),
    ] {
        let btm = region.triangulate().expect("btm");
        println!(
            "BTM: {} vertices, {} triangles, {} flips",
            btm.points().len(),
            btm.triangles().len(),
            btm.flip_count()
        );
        let mut search = btm.sleeves(ANCHOR, GOAL).expect("sleeves");
        let first: Vec<_> = search.by_ref().take(10).collect();
        for (i, s) in first.iter().enumerate() {
            let shp = s.shp(&btm).expect("shp");
            println!(
                "  sleeve {i}: {} triangles, SHP {:.2} m, {} anchors",
                s.triangles.len(),
                shp.length_m,
                shp.anchors.len()
            );
        }
        println!("  search: {:?}", search.status());
        let mut g = c.benchmark_group(format!("plan_{name}"));
        g.sample_size(20);
        g.bench_function("btm", |b| {
            b.iter(|| black_box(region.triangulate().expect("btm")));
        });
        g.bench_function("first_sleeve_shp", |b| {
            b.iter(|| {
                let s = btm
                    .sleeves(ANCHOR, GOAL)
                    .expect("sleeves")
                    .next()
                    .expect("a sleeve");
                black_box(s.shp(&btm).expect("shp"))
            });
        });
        g.bench_function("ten_sleeves_shp", |b| {
            b.iter(|| {
                let v: Vec<_> = btm
                    .sleeves(ANCHOR, GOAL)
                    .expect("sleeves")
                    .take(10)
                    .map(|s| s.shp(&btm).expect("shp"))
                    .collect();
                black_box(v)
            });
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
