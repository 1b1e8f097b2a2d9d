//! End-to-end: the `axel` binary's terrain commands, their JSON and their errors.

mod common;

use common::{axel, json};

#[test]
fn synth_then_info_round_trips_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wall.tif");
    let synth = axel()
        .args(["terrain", "synth", "--out"])
        .arg(&path)
        .args([
            "--width-m",
            "100",
            "--length-m",
            "1500",
            "--seed",
            "3",
            "--json",
        ])
        .output()
        .unwrap();
    let synth = json(&synth);
    assert_eq!(synth["dem"]["width"], 100);
    assert_eq!(synth["dem"]["height"], 1500);

    let info = json(
        &axel()
            .args(["terrain", "info", "--json"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    assert_eq!(info["dem"]["points"], 150_000);
    assert_eq!(info["dem"]["min_height_m"], synth["dem"]["min_height_m"]);
    let planes = &info["planes"];
    let free = planes["tether_free"].as_u64().unwrap();
    let demand = planes["tether_demand"].as_u64().unwrap();
    assert_eq!(free + demand, 1500);
    // The strip holds the rim (tether-free) and the start of the steep wall (tether-demand).
    assert!(free > 0 && demand > 0, "free {free}, demand {demand}");
}

#[test]
fn a_missing_file_is_a_clear_error_and_a_failure_exit() {
    let out = axel()
        .args(["terrain", "info", "/nonexistent/dem.tif"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("/nonexistent/dem.tif"), "stderr: {stderr}");
}

#[test]
fn a_file_that_is_not_a_dem_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("notes.tif");
    std::fs::write(&path, b"this is not a TIFF").unwrap();
    let out = axel()
        .args(["terrain", "info"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("notes.tif"), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
}
