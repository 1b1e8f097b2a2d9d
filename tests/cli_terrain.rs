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

/// Writes the synthetic wall (`width_m` x `length_m`, seed 3) to `path`.
fn synth_to(path: &std::path::Path, width_m: &str, length_m: &str) {
    let out = axel()
        .args(["terrain", "synth", "--out"])
        .arg(path)
        .args(["--width-m", width_m, "--length-m", length_m, "--seed", "3"])
        .args(["--json"])
        .output()
        .unwrap();
    json(&out);
}

#[test]
fn a_window_in_map_coordinates_reads_only_that_part() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wall.tif");
    synth_to(&path, "100", "3000");
    let whole = json(
        &axel()
            .args(["terrain", "info", "--json"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    let e0 = whole["dem"]["origin_m"][0].as_f64().unwrap();
    let n0 = -whole["dem"]["origin_m"][1].as_f64().unwrap();
    // Columns 10..=29 and the first 200 rows, in easting/northing (north-up: N = -y).
    let window = format!("{},{},{},{}", e0 + 10.0, n0 - 199.0, e0 + 29.0, n0);
    let info = json(
        &axel()
            .args(["terrain", "info", "--json", "--window", &window])
            .arg(&path)
            .output()
            .unwrap(),
    );
    assert_eq!(info["dem"]["width"], 20);
    assert_eq!(info["dem"]["height"], 200);
    assert_eq!(info["dem"]["origin_m"][0].as_f64().unwrap(), e0 + 10.0);
    let read = info["source"]["bytes_read"].as_u64().unwrap();
    let file = info["source"]["file_bytes"].as_u64().unwrap();
    // The tiff crate writes ~1 MB strips: the window needs the first of two.
    assert!(read < file, "read {read} of {file}");
    // detect takes the same window.
    let det = json(
        &axel()
            .args(["detect", "--json", "--window", &window, "--dem"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    assert_eq!(det["points"], 20 * 200);
    // A window off the DEM is an error naming the file.
    let out = axel()
        .args(["terrain", "info", "--window", "-5e6,-5e6,-4e6,-4e6"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("wall.tif"));
}

#[test]
fn a_strip_along_any_direction_keeps_map_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("wall.tif");
    synth_to(&src, "300", "400");
    let strip = dir.path().join("strip.tif");
    // From (40, -50) towards the south-east, 60 m wide, 1 m cells.
    let v = json(
        &axel()
            .args(["terrain", "strip", "--json", "--dem"])
            .arg(&src)
            .args([
                "--from",
                "100,-50",
                "--to",
                "250,-250",
                "--width-m",
                "60",
                "--cell-m",
                "1",
            ])
            .arg("--out")
            .arg(&strip)
            .output()
            .unwrap(),
    );
    assert_eq!(v["dem"]["width"], 60);
    assert_eq!(v["dem"]["height"], 251); // 250 m long: rows 0..=250
    // Row 0's corners straddle --from across the strip, at 29.5 m each side.
    let c0 = &v["corners_map"][0];
    let c1 = &v["corners_map"][1];
    let mid = [
        f64::midpoint(c0[0].as_f64().unwrap(), c1[0].as_f64().unwrap()),
        f64::midpoint(c0[1].as_f64().unwrap(), c1[1].as_f64().unwrap()),
    ];
    assert!(
        (mid[0] - 100.0).abs() < 1e-6 && (mid[1] + 50.0).abs() < 1e-6,
        "{mid:?}"
    );
    let info = json(
        &axel()
            .args(["terrain", "info", "--json"])
            .arg(&strip)
            .output()
            .unwrap(),
    );
    assert_eq!(info["source"]["map_frame"], "rotated");
    assert_eq!(info["dem"]["points"], 60 * 251);
}

/// A global lunar SIMPLE CYLINDRICAL PDS3 image (LOLA LDEM layout) of 2-degree cells.
fn ldem(path: &std::path::Path, target: &str) {
    let (w, h) = (180usize, 90usize);
    let label = format!(
        "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 1024\r\n\
         LABEL_RECORDS = 1\r\n^IMAGE = 2\r\n{target}OBJECT = IMAGE\r\n LINES = {h}\r\n\
         LINE_SAMPLES = {w}\r\n SAMPLE_TYPE = LSB_INTEGER\r\n SAMPLE_BITS = 16\r\n\
         SCALING_FACTOR = 0.5\r\n OFFSET = 0\r\nEND_OBJECT = IMAGE\r\n\
         OBJECT = IMAGE_MAP_PROJECTION\r\n MAP_PROJECTION_TYPE = \"SIMPLE CYLINDRICAL\"\r\n\
         CENTER_LATITUDE = 0\r\n CENTER_LONGITUDE = 180\r\n MAP_RESOLUTION = 0.5 <PIX/DEG>\r\n\
         LINE_PROJECTION_OFFSET = 44.5\r\n SAMPLE_PROJECTION_OFFSET = 89.5\r\n\
         END_OBJECT = IMAGE_MAP_PROJECTION\r\nEND\r\n"
    );
    let mut bytes = label.into_bytes();
    bytes.resize(1024, b' ');
    for r in 0..h {
        for c in 0..w {
            bytes.extend_from_slice(&(((r * 7 + c * 3) % 200) as i16).to_le_bytes());
        }
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn geographic_grids_are_resampled_not_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("LDEM_2.IMG");
    ldem(&path, "TARGET_NAME = MOON\r\n");
    let info = json(
        &axel()
            .args(["terrain", "info", "--json", "--window", "-180,-90,180,-80"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    let g = &info["source"]["geographic"];
    assert_eq!(g["radius_source"], "body name");
    assert_eq!(g["radius_m"], 1_737_400.0);
    assert_eq!(g["centre_lat_deg"], -90.0);
    // The largest scale error is the azimuthal scale c / sin c - 1 at the output grid's
    // corners (the grid is centred on the pole): c = half-diagonal / R.
    let err = g["max_scale_error"].as_f64().unwrap();
    let (w, h) = (
        info["dem"]["width"].as_f64().unwrap(),
        info["dem"]["height"].as_f64().unwrap(),
    );
    let cell = info["dem"]["cell_x_m"].as_f64().unwrap();
    let c = cell * (w - 1.0).hypot(h - 1.0) / 2.0 / 1_737_400.0;
    assert!((err - (c / c.sin() - 1.0)).abs() < 1e-9, "{err}");
    // The cap reaches 10 degrees from the pole: c at least that.
    assert!(c > 10f64.to_radians());
    assert_eq!(
        info["source"]["map_frame"],
        "geographic (azimuthal equidistant)"
    );
    // Without a body name: a clear error asking for --body-radius-m, then it works with it.
    let anon = dir.path().join("ANON.IMG");
    ldem(&anon, "");
    let out = axel()
        .args(["terrain", "info", "--window", "0,-10,20,10"])
        .arg(&anon)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--body-radius-m") && stderr.contains("ANON.IMG"),
        "{stderr}"
    );
    let ok = json(
        &axel()
            .args(["terrain", "info", "--json", "--window", "0,-10,20,10"])
            .args(["--body-radius-m", "3389500"])
            .arg(&anon)
            .output()
            .unwrap(),
    );
    assert_eq!(ok["source"]["geographic"]["radius_source"], "argument");
}

#[test]
fn a_map_dems_plane_runs_are_named_by_their_northing() {
    // 2 m cells, EPSG:32633, the first cell's centre at N 5000299: 100 rows at 10° (tether
    // free under the 20° threshold), then 100 at 30°. Rows run east–west, so each plane run
    // is a band of northings: the first from the first row's N 5000299 to the break's last
    // 10° row, N 5000299 − 2·99 = 5000101 (the row planes lean on their neighbours, so the
    // run's end may move a row; 4 m allowed), the last ending at N 5000299 − 2·199 = 4999901.
    // Once they were named only by the DEM frame's y (−northing).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("break.tif");
    let (w, h) = (50, 200);
    let (t10, t30) = (10f64.to_radians().tan(), 30f64.to_radians().tan());
    let z_of_row = |r: usize| {
        let d = 2.0 * r as f64;
        if r < 100 {
            -t10 * d
        } else {
            -t10 * 200.0 - t30 * (d - 200.0)
        }
    };
    let heights = (0..w * h).map(|i| z_of_row(i / w) as f32).collect();
    let dem = axel_terrain::Dem::new(w, h, 2.0, 2.0, heights)
        .unwrap()
        .with_origin([500_001.0, -5_000_299.0])
        .with_crs_epsg(Some(32633));
    axel_terrain::write_dem(&dem, &path).unwrap();
    let info = json(
        &axel()
            .args(["terrain", "info", "--json"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    let runs = info["planes"]["runs"].as_array().unwrap();
    let first = &runs[0];
    let last = runs.last().unwrap();
    assert_eq!(first["class"], "tether-free", "{runs:?}");
    assert_eq!(last["class"], "tether-demand", "{runs:?}");
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    assert!(
        (f(&first["northing_start_m"]) - 5_000_299.0).abs() < 1e-6,
        "{first}"
    );
    assert!(
        (f(&first["northing_end_m"]) - 5_000_101.0).abs() <= 4.0,
        "{first}"
    );
    assert!(
        (f(&last["northing_end_m"]) - 4_999_901.0).abs() < 1e-6,
        "{last}"
    );
    // The DEM frame's y is still there: minus the northing on this map.
    for r in runs {
        assert!(
            (f(&r["y_start_m"]) + f(&r["northing_start_m"])).abs() < 1e-6,
            "{r}"
        );
    }
    let text = axel()
        .args(["terrain", "info"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("by northing"), "{text}");
    assert!(text.contains("\n  N 5000299.0 .. "), "{text}");
    // The same grid as a .npy, which no map places: its runs stay in the DEM frame.
    let bare = dir.path().join("break.npy");
    let heights = (0..w * h).map(|i| z_of_row(i / w) as f32).collect();
    axel_terrain::write_dem(
        &axel_terrain::Dem::new(w, h, 2.0, 2.0, heights).unwrap(),
        &bare,
    )
    .unwrap();
    let info = json(
        &axel()
            .args(["terrain", "info", "--json", "--dem-cell-m", "2"])
            .arg(&bare)
            .output()
            .unwrap(),
    );
    assert!(
        info["planes"]["runs"][0].get("northing_start_m").is_none(),
        "{info}"
    );
}
