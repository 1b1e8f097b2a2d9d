//! End-to-end: `axel detect` on a generated DEM file, its JSON and its three output files.

mod common;

use common::{axel, json};

#[test]
fn detect_reports_and_writes_labels_geojson_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.npy");
    let status = axel()
        .args([
            "terrain",
            "synth",
            "--width-m",
            "150",
            "--length-m",
            "1400",
            "--quiet",
            "--out",
        ])
        .arg(&dem)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let (labels, geojson, png) = (
        dir.path().join("labels.tif"),
        dir.path().join("obstacles.geojson"),
        dir.path().join("fig416.png"),
    );
    let out = axel()
        .args(["detect", "--json", "--y-range", "1000:1400", "--dem"])
        .arg(&dem)
        .arg("--labels-out")
        .arg(&labels)
        .arg("--geojson-out")
        .arg(&geojson)
        .arg("--png-out")
        .arg(&png)
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["points"], 150 * 400);
    let obstacles = v["obstacles"].as_u64().unwrap();
    // Definition 4.3's chains are reported beside the merged groups: each group holds one.
    assert!(v["definition_4_3_components"].as_u64().unwrap() >= obstacles);
    assert_eq!(
        obstacles,
        v["positive"].as_u64().unwrap() + v["negative"].as_u64().unwrap()
    );
    assert!(v["seconds"].as_f64().unwrap() >= 0.0);

    let features: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    assert_eq!(
        features["features"].as_array().unwrap().len() as u64,
        obstacles
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    // The label grid reads back as a DEM-shaped grid whose largest id is the obstacle count.
    let grid = axel_terrain::read_dem(&labels).unwrap();
    assert_eq!((grid.width(), grid.height()), (150, 400));
    let max_id = grid.heights().iter().copied().fold(0.0f32, f32::max);
    assert_eq!(max_id as u64, obstacles);
}

#[test]
fn detect_refuses_bad_parameters_and_empty_ranges() {
    for args in [
        vec![
            "detect",
            "--width-m",
            "50",
            "--length-m",
            "100",
            "--h-min",
            "-1",
        ],
        vec![
            "detect",
            "--width-m",
            "50",
            "--length-m",
            "100",
            "--y-range",
            "5000:6000",
        ],
        vec!["detect", "--y-range", "10:5"],
    ] {
        let out = axel().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} should fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!stderr.is_empty());
    }
}

#[test]
fn detect_stream_gives_the_in_memory_result_and_labels() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.tif");
    let status = axel()
        .args([
            "terrain",
            "synth",
            "--width-m",
            "120",
            "--length-m",
            "1300",
            "--quiet",
            "--out",
        ])
        .arg(&dem)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let (whole, streamed) = (
        dir.path().join("whole.tif"),
        dir.path().join("streamed.tif"),
    );
    let run = |extra: &[&str], labels: &std::path::Path| {
        let out = axel()
            .args(["detect", "--json", "--dem"])
            .arg(&dem)
            .args(extra)
            .arg("--labels-out")
            .arg(labels)
            .output()
            .unwrap();
        json(&out)
    };
    let a = run(&["--in-memory"], &whole);
    let b = run(&["--stream", "--band-rows", "96"], &streamed);
    assert!(b["streamed_bands"].as_u64().unwrap() >= 13);
    assert!(a["streamed_bands"].is_null());
    // By default a whole file with only labels out streams (in the default bands), with the
    // same answer.
    let d = run(&[], &streamed);
    assert!(d["streamed_bands"].as_u64().unwrap() >= 1, "{d}");
    assert_eq!(a["stats"], d["stats"]);
    for key in [
        "points",
        "obstacles",
        "definition_4_3_components",
        "positive",
        "negative",
        "obstacle_cells",
        "stats",
        "y_range_m",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    assert!(a["obstacles"].as_u64().unwrap() > 0);
    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&streamed).unwrap());
    // With --in-memory, a memory budget below the in-memory run's need (10 bytes a point)
    // streams all the same, in the longest bands that fit it; one below what even 96-row
    // bands need is refused.
    let points = a["points"].as_u64().unwrap();
    let half_mb = format!("{}", (points * 10 / 2) as f64 / f64::from(1u32 << 20));
    let c = run(&["--in-memory", "--memory-budget-mb", &half_mb], &streamed);
    assert!(c["streamed_bands"].as_u64().unwrap() >= 1, "{c}");
    assert_eq!(a["stats"], c["stats"]);
    let refused = axel()
        .args(["detect", "--json", "--memory-budget-mb", "0", "--dem"])
        .arg(&dem)
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("memory-budget-mb") && err.contains("memory_budget_mb"),
        "{err}"
    );
}

#[test]
fn detect_stream_refuses_what_it_cannot_do() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("flat.asc");
    std::fs::write(
        &dem,
        "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n0 0 0\n0 0 0\n0 0 0\n",
    )
    .unwrap();
    // A flat text grid streams (no obstacle).
    let out = axel()
        .args(["detect", "--json", "--stream", "--dem"])
        .arg(&dem)
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(
        (v["obstacles"].as_u64(), v["streamed_bands"].as_u64()),
        (Some(0), Some(1))
    );
    for (args, needle) in [
        (vec!["--stream", "--y-range", "0:2"], "--y-range"),
        (vec!["--stream", "--png-out", "x.png"], "--png-out"),
    ] {
        let out = axel()
            .args(["detect", "--dem"])
            .arg(&dem)
            .args(&args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
