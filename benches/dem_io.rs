//! DEM file input/output speed on a strip the size of the thesis's LOLA strip (1 km × 12 km
//! at 1 m = 12M points): f32 `GeoTIFF` and `NumPy` `.npy` read and write.
//!
//! Target (issue 2, §3): a 12M-point f32 `GeoTIFF` reads and writes in well under a second.
//!
//! Issue 12: a window of a large tiled mosaic reads only its tiles. On an 8192 × 8192 f32
//! `GeoTIFF` in 256-cell tiles (256 MiB), a 1000 × 1000 window through [`load_dem`] against
//! the whole file; the bytes each read takes are printed once (stderr).
//! Run: `cargo bench --bench dem_io`.

use std::hint::black_box;

use axel_terrain::{
    Dem, LoadOptions, TiffCompression, load_dem, read_dem, write_dem, write_geotiff,
    write_geotiff_tiled,
};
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

/// Window against whole read of a large tiled `GeoTIFF`.
fn bench_window(c: &mut Criterion) {
    let n = 8192;
    let dem = Dem::from_fn(n, n, 1.0, 1.0, |x, y| {
        0.3 * x - 0.5 * y + (0.01 * x * y).sin()
    })
    .expect("mosaic")
    .with_origin([500_000.0, -4_000_000.0]);
    let dir = tempfile::tempdir().expect("temp dir");
    let tif = dir.path().join("mosaic_tiled.tif");
    write_geotiff_tiled(&dem, &tif, 256).expect("write tiled");
    drop(dem);
    // Map window (E, N) of 1000 x 1000 cells near the middle.
    let (e0, n0) = (500_000.0 + 3500.0, 4_000_000.0 - 3500.0);
    let window = LoadOptions {
        window: Some([e0, n0 - 999.0, e0 + 999.0, n0]),
        ..LoadOptions::default()
    };
    let whole = LoadOptions::default();
    let w = load_dem(&tif, &window).expect("window");
    let a = load_dem(&tif, &whole).expect("whole");
    eprintln!(
        "tiled 8192^2 f32 (256-cell tiles), file {} B: window {} x {} read {} B ({:.3} % of the file); whole read {} B",
        a.file_bytes,
        w.dem.width(),
        w.dem.height(),
        w.bytes_read,
        100.0 * w.bytes_read as f64 / a.file_bytes as f64,
        a.bytes_read
    );
    drop(a);
    let mut g = c.benchmark_group("dem_io_tiled_64M");
    g.sample_size(10);
    g.bench_function("window_1000x1000", |b| {
        b.iter(|| black_box(load_dem(&tif, &window).expect("window")));
    });
    g.bench_function("whole_8192x8192", |b| {
        b.iter(|| black_box(load_dem(&tif, &whole).expect("whole")));
    });
    g.finish();
}

criterion_group!(benches, bench, bench_window);
criterion_main!(benches);
