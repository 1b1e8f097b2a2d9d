//! Detection beyond memory (issue 12): streaming detection of a 400M-point synthetic DEM
//! (20 km × 20 km at 1 m, a `GeoTIFF` on disk) with the labels written to a `GeoTIFF`, its
//! peak resident memory (target ≤ 2 GB) and its throughput per point against the in-memory
//! run on the 12M embedded wall, measured in the same run.
//!
//! Every measured run is a child process (this binary again, `--child …`), which reports
//! its own peak resident set (`VmHWM` of `/proc/self/status`) and its times as one JSON
//! line; the parent prints medians and ratios. Like for like: both runs read the DEM from
//! a `GeoTIFF`, build the plane model, detect and write the labels `GeoTIFF`; the in-memory
//! run's detection time alone is printed beside it.
//!
//! The DEMs are generated once into `target/axel-bench/` (the generator's memory is not
//! measured) and the 400M file and its labels are deleted at the end.
//!
//! Run: `nice cargo bench --bench detect_stream` (the 400M figure, ~1.6 GB of disk), or
//! `AXEL_BENCH_STREAM_SIDE_M=4000 cargo bench --bench detect_stream` for a quick check on a
//! 4 km × 4 km DEM. `AXEL_BENCH_REPEATS` (default 3) sets the runs per 12M figure.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use axel_terrain::{
    DemFileRows, DetectionParams, PlaneParams, StreamOptions, TerrainModel, WallParams,
    detect_obstacles, detect_obstacles_streaming_to, read_dem, synthetic_wall, write_dem,
    write_labels,
};

/// Peak resident set of this process, kB (`VmHWM`).
fn peak_rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

/// One measured run, in this (child) process; prints its JSON line.
fn child(mode: &str, dem: &Path, labels: &Path, band_rows: usize) {
    let params = DetectionParams::default();
    let planes = PlaneParams::default();
    let t = Instant::now();
    let mut passes = [0.0f64; 4];
    let (points, detect_s, stats, obstacles) = if mode == "memory" {
        let dem = read_dem(dem).expect("reading the DEM");
        let t_detect = Instant::now();
        let model = TerrainModel::new(&dem, &planes).expect("plane model");
        let map = detect_obstacles(&dem, &model, &params).expect("detection");
        let detect_s = t_detect.elapsed().as_secs_f64();
        write_labels(&map, &dem, labels).expect("writing labels");
        (dem.len(), detect_s, *map.stats(), map.len())
    } else {
        let mut src = DemFileRows::open(dem).expect("opening the DEM");
        let opts = StreamOptions { band_rows };
        let found = detect_obstacles_streaming_to(&mut src, &planes, &params, &opts, labels)
            .expect("streaming detection");
        let s = t.elapsed().as_secs_f64();
        passes = found.pass_seconds();
        (
            found.width() * found.height(),
            s,
            *found.stats(),
            found.len(),
        )
    };
    let seconds = t.elapsed().as_secs_f64();
    println!(
        "{}",
        serde_json::json!({
            "mode": mode,
            "points": points,
            "seconds": seconds,
            "detect_seconds": detect_s,
            "peak_rss_kb": peak_rss_kb(),
            "obstacles": obstacles,
            "stats": stats,
            "pass_seconds": passes,
        })
    );
}

/// Runs one child and parses its JSON line.
fn run_child(mode: &str, dem: &Path, labels: &Path, band_rows: usize) -> serde_json::Value {
    let exe = std::env::current_exe().expect("own path");
    let out = Command::new(exe)
        .args(["--child", mode])
        .arg(dem)
        .arg(labels)
        .arg(band_rows.to_string())
        .output()
        .expect("starting the child");
    assert!(
        out.status.success(),
        "child {mode} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().expect("a JSON line");
    serde_json::from_str(line).expect("the child's JSON")
}

/// Median of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Writes the wall of `params` to `path` unless it is there already.
fn generate(params: &WallParams, path: &Path) {
    if path.exists() {
        return;
    }
    let t = Instant::now();
    let dem = synthetic_wall(params).expect("generating the wall");
    let tmp = path.with_extension("part.tif");
    write_dem(&dem, &tmp).expect("writing the wall");
    std::fs::rename(&tmp, path).expect("renaming the wall");
    println!(
        "generated {} ({} x {} points) in {:.1} s",
        path.display(),
        dem.width(),
        dem.height(),
        t.elapsed().as_secs_f64()
    );
}

/// The 1-, 5- and 15-minute load averages.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or_else(
        |_| "?".to_owned(),
        |s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--child") {
        let band_rows = args[k + 4].parse().expect("band rows");
        child(
            &args[k + 1],
            Path::new(&args[k + 2]),
            Path::new(&args[k + 3]),
            band_rows,
        );
        return;
    }
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let side_m: f64 = std::env::var("AXEL_BENCH_STREAM_SIDE_M")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000.0);
    let repeats: usize = std::env::var("AXEL_BENCH_REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let band_rows = StreamOptions::default().band_rows;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/axel-bench");
    std::fs::create_dir_all(&dir).expect("bench dir");
    let wall12 = dir.join("wall12m.tif");
    generate(&WallParams::default(), &wall12);
    let labels = dir.join("labels.tif");

    // The 12M wall, in memory and streamed, alternating.
    let (mut mem_s, mut mem_detect_s, mut str_s) = (Vec::new(), Vec::new(), Vec::new());
    let (mut mem_rss, mut str_rss) = (0u64, 0u64);
    let mut points12 = 0.0;
    for _ in 0..repeats {
        let a = run_child("memory", &wall12, &labels, band_rows);
        let b = run_child("stream", &wall12, &labels, band_rows);
        assert_eq!(
            a["stats"], b["stats"],
            "streamed and in-memory runs disagree"
        );
        assert_eq!(a["obstacles"], b["obstacles"]);
        points12 = a["points"].as_f64().unwrap();
        mem_s.push(a["seconds"].as_f64().unwrap());
        mem_detect_s.push(a["detect_seconds"].as_f64().unwrap());
        str_s.push(b["seconds"].as_f64().unwrap());
        mem_rss = mem_rss.max(a["peak_rss_kb"].as_u64().unwrap());
        str_rss = str_rss.max(b["peak_rss_kb"].as_u64().unwrap());
    }
    let (m, md, s) = (
        median(&mut mem_s),
        median(&mut mem_detect_s),
        median(&mut str_s),
    );
    let ns = |sec: f64, n: f64| 1e9 * sec / n;
    println!(
        "12M wall ({points12} points, {repeats} runs each, medians): in memory {m:.3} s \
         end to end ({:.1} ns/point; detection alone {md:.3} s, {:.1} ns/point), peak RSS \
         {:.0} MB; streamed {s:.3} s ({:.1} ns/point), peak RSS {:.0} MB; streamed / in \
         memory per point = {:.2}",
        ns(m, points12),
        ns(md, points12),
        mem_rss as f64 / 1024.0,
        ns(s, points12),
        str_rss as f64 / 1024.0,
        s / m,
    );

    // The big DEM, streamed once.
    let big = dir.join(format!("wall{}x{}.tif", side_m as u64, side_m as u64));
    generate(
        &WallParams {
            width_m: side_m,
            length_m: side_m,
            ..WallParams::default()
        },
        &big,
    );
    let load_before = load_average();
    let c = run_child("stream", &big, &labels, band_rows);
    let load_after = load_average();
    let points = c["points"].as_f64().unwrap();
    let secs = c["seconds"].as_f64().unwrap();
    let rss_mb = c["peak_rss_kb"].as_u64().unwrap() as f64 / 1024.0;
    println!(
        "passes (slopes, scan + regions, labels, heights), s: {}; compatible pairs {}",
        c["pass_seconds"], c["stats"]["compatible_pairs"]
    );
    println!(
        "{side_m} m x {side_m} m ({points} points) streamed, labels to GeoTIFF: {secs:.1} s \
         ({:.1} ns/point; {:.2} x the 12M in-memory run per point end to end, {:.2} x its \
         detection alone), peak RSS {rss_mb:.0} MB (target <= 2048 MB: {}), {} obstacles; \
         load average before {load_before}, after {load_after}",
        ns(secs, points),
        ns(secs, points) / ns(m, points12),
        ns(secs, points) / ns(md, points12),
        if rss_mb <= 2048.0 { "met" } else { "MISSED" },
        c["obstacles"],
    );
    let _ = std::fs::remove_file(&big);
    let _ = std::fs::remove_file(&labels);
}
