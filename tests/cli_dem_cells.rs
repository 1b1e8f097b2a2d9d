//! End-to-end: a DEM file that places its grid nowhere (a `.npy`) planned with the cells
//! `--dem-cell-m` gives, against the same wall in a GeoTIFF that carries its 2 m cells (the
//! truth: the same heights, placed by the file); without the option a warning says 1 m was
//! assumed; the option is refused for a file with its own cells; a replan reads the cells
//! the plan recorded.

mod common;

use std::path::Path;

use common::{axel, json};

/// The same 300 m × 1500 m wall of 2 m cells written as `name` (by extension).
fn synth(path: &Path) {
    let out = axel()
        .args(["terrain", "synth", "--width-m", "300", "--length-m", "1500"])
        .args(["--cell-m", "2", "--seed", "5", "--quiet", "--out"])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

const ENDS: [&str; 4] = ["--anchor", "150,300", "--goal", "150,1300"];

fn plan(dem: &Path, extra: &[&str], out: &Path) -> (serde_json::Value, String) {
    let run = axel()
        .arg("plan")
        .arg("--dem")
        .arg(dem)
        .args(ENDS)
        .args(extra)
        .args(["--json", "--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{stderr}");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    (plan, stderr)
}

#[test]
fn a_npy_plans_in_the_cells_given_as_its_geotiff_does() {
    let dir = tempfile::tempdir().unwrap();
    let (tif, npy) = (dir.path().join("wall.tif"), dir.path().join("wall.npy"));
    synth(&tif);
    synth(&npy);

    let (truth, _) = plan(&tif, &[], &dir.path().join("tif"));
    let (given, stderr) = plan(&npy, &["--dem-cell-m", "2"], &dir.path().join("npy"));
    assert!(!stderr.contains("warning"), "{stderr}");
    for key in [
        "feasible",
        "shp",
        "shp_length_m",
        "descent",
        "ascent",
        "intermediate_anchors",
        "max_tension_n",
    ] {
        assert_eq!(given[key], truth[key], "{key}");
    }
    let prov = &given["provenance"]["dem"];
    assert_eq!(prov["dem_cell_m"], 2.0);
    assert_eq!(
        (prov["cell_x_m"].as_f64(), prov["cell_y_m"].as_f64()),
        (Some(2.0), Some(2.0))
    );
    assert!(
        prov["crs"]
            .as_str()
            .unwrap()
            .starts_with("none (the file places its grid nowhere"),
        "{prov}"
    );

    // Without the option: 1 m cells, said on stderr and in `terrain info`.
    let info = axel()
        .args(["terrain", "info", "--json"])
        .arg(&npy)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&info.stderr);
    assert!(
        stderr.contains("wall.npy gives no cell size: read with 1 m cells"),
        "{stderr}"
    );
    let info = json(&info);
    assert_eq!(info["source"]["cell_source"], "assumed");
    assert_eq!(info["dem"]["cell_x_m"], 1.0);

    // A replan of the .npy plan reloads its DEM with the recorded cells (a rock seen far
    // off the path, in map coordinates: E = x, N = -y).
    let plan_dir = dir.path().join("npy");
    std::fs::write(
        plan_dir.join("none.geojson"),
        r#"{"type":"Polygon","coordinates":[[[40,-1000],[50,-1000],[50,-1010],[40,-1010],[40,-1000]]]}"#,
    )
    .unwrap();
    let at = &given["descent"][40]["point"];
    let re = axel()
        .arg("replan")
        .arg("--plan")
        .arg(plan_dir.join("plan.json"))
        .arg("--at")
        .arg(format!("{},{}", at[0], at[1]))
        .arg("--obstacles")
        .arg(plan_dir.join("none.geojson"))
        .args(["--json", "--quiet", "--out"])
        .arg(dir.path().join("re"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&re.stderr);
    assert!(re.status.success(), "{stderr}");
    assert!(!stderr.contains("warning"), "{stderr}");
    assert_eq!(json(&re)["mode"], "continue");
}

#[test]
fn a_cell_size_for_a_file_with_its_own_is_refused_and_stream_refuses_one() {
    let dir = tempfile::tempdir().unwrap();
    let tif = dir.path().join("wall.tif");
    synth(&tif);
    let out = axel()
        .args(["terrain", "info", "--dem-cell-m", "5"])
        .arg(&tif)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("wall.tif gives its own cells (2 x 2 m)"),
        "{stderr}"
    );

    let npy = dir.path().join("wall.npy");
    synth(&npy);
    let out = axel()
        .args(["detect", "--stream", "--dem-cell-m", "2", "--dem"])
        .arg(&npy)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("drop --dem-cell-m"), "{stderr}");
}

/// A window of a `.npy` typed as if its northing grew down the rows (0..400 for the first
/// 400 m) covers one row: the error says so and what the window's coordinates are, instead
/// of the planes' "no plane slope"; the same rows asked as northing −400..0 are read.
#[test]
fn a_window_of_one_row_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let npy = dir.path().join("wall.npy");
    synth(&npy);
    let info = |window: &str| {
        axel()
            .args(["-q", "terrain", "info", "--dem-cell-m", "2", "--json"])
            .arg(format!("--window={window}"))
            .arg(&npy)
            .output()
            .unwrap()
    };
    let out = info("0,0,200,400");
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the window 0,0,200,400 covers only ")
            && stderr.contains(" x 1 cells of ")
            && stderr.contains("northing is minus the distance down the rows"),
        "{stderr}"
    );
    let v = json(&info("0,-400,200,0"));
    assert_eq!(v["dem"]["height"], 201, "{v}");
}
