//! DEM file input/output speed on a strip the size of the thesis's LOLA strip (1 km × 12 km
//! at 1 m = 12M points): f32 `GeoTIFF` and `NumPy` `.npy` read and write.
//!
//! Target (issue 2, §3): a 12M-point f32 `GeoTIFF` reads and writes in well under a second.
//! Run: `cargo bench --bench dem_io`.

use std::hint::black_box;

use axel_terrain::{Dem, TiffCompression, read_dem, write_dem, write_geotiff};
use criterion::{Criterion, criterion_group, criterion_main};

/// A 1000 × 12000 grid with a wall-like profile and some texture.
fn strip() -> Dem {
    Dem::from_fn(1000, 12_000, 1.0, 1.0, |x, y| {
        -0.55 * y + 3.0 * (0.05 * x).sin() * (0.031 * y).cos()
    })
    .expect("valid strip")
}

fn bench(c: &mut Criterion) {
    let dem = strip();
    let dir = tempfile::tempdir().expect("temp dir");
    let tif = dir.path().join("strip.tif");
    let npy = dir.path().join("strip.npy");
    let lzw = dir.path().join("strip_lzw.tif");
    write_dem(&dem, &tif).expect("write tif");
    write_dem(&dem, &npy).expect("write npy");
    write_geotiff(&dem, &lzw, TiffCompression::Lzw).expect("write lzw");

    let mut g = c.benchmark_group("dem_io_12M");
    g.sample_size(10);
    g.bench_function("geotiff_f32_write", |b| {
        b.iter(|| write_dem(black_box(&dem), &tif).expect("write"));
    });
    g.bench_function("geotiff_f32_read", |b| {
        b.iter(|| black_box(read_dem(&tif).expect("read")));
    });
    g.bench_function("geotiff_f32_lzw_read", |b| {
        b.iter(|| black_box(read_dem(&lzw).expect("read")));
    });
    g.bench_function("npy_f32_write", |b| {
        b.iter(|| write_dem(black_box(&dem), &npy).expect("write"));
    });
    g.bench_function("npy_f32_read", |b| {
        b.iter(|| black_box(read_dem(&npy).expect("read")));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
