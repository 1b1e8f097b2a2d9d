//! Errors about one point (off the DEM, on no data) name the point in the DEM's map
//! coordinates as the user typed them (`--goal-map 400090,4999790`), with the CRS, and for a
//! point off the DEM the DEM's extent in those coordinates; a mission's target that cannot be
//! visited is named once, in map coordinates, its reason without the DEM frame's point.
//! Before, the messages carried the DEM frame's metres ("goal at (400090, -4999790) m").
//! So do an infeasible plan's reason and a replan's summary.
//! The synthetic wall (no map) keeps the DEM frame, named.

mod common;

use std::path::Path;

use axel_terrain::{Dem, write_dem};
use common::axel;

/// A 30° wall of 2 m cells, 200 m × 400 m, EPSG:32618, its first cell's centre at
/// (E 400001, N 4999999): E 400000 .. 400200, N 4999600 .. 5000000, a no-data block over
/// E 400080 .. 400100, N 4999780 .. 4999800.
fn write_wall(path: &Path) {
    let (w, h) = (100, 200);
    let t = 30f64.to_radians().tan();
    let heights = (0..w * h)
        .map(|i| (-2.0 * t * (i / w) as f64) as f32)
        .collect();
    let mask = (0..w * h)
        .map(|i| (40..50).contains(&(i % w)) && (100..110).contains(&(i / w)))
        .collect();
    let dem = Dem::with_nodata(w, h, 2.0, 2.0, heights, Some(mask))
        .unwrap()
        .with_origin([400_001.0, -4_999_999.0])
        .with_crs_epsg(Some(32618));
    write_dem(&dem, path).unwrap();
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = axel().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn point_errors_name_the_point_in_map_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.tif");
    write_wall(&dem);
    let dem = dem.to_str().unwrap();
    let anchor = ["--anchor-map", "400100,4999990"];

    let plan = |goal: &str| {
        let mut args = vec!["-q", "plan", "--dem", dem];
        args.extend(anchor);
        args.extend(["--goal-map", goal]);
        run(&args)
    };
    let (code, _, err) = plan("400090,4999790");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("goal at (E 400090.0, N 4999790.0) m, EPSG:32618, is on a no-data cell"),
        "{err}"
    );
    assert!(!err.contains("-4999790"), "{err}");
    let (code, _, err) = plan("400100,4990000");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "goal at (E 400100.0, N 4990000.0) m, EPSG:32618, lies off the DEM (E 400000.0 .. 400200.0, N 4999600.0 .. 5000000.0)"
        ),
        "{err}"
    );

    // A mission: the target on the hole is not visited, named once in map coordinates.
    let mut args = vec!["-q", "mission", "--dem", dem];
    args.extend(anchor);
    args.extend(["--goals-map", "400100,4999700;400090,4999790"]);
    let out_dir = dir.path().join("mission");
    args.extend(["--out", out_dir.to_str().unwrap()]);
    let (code, out, err) = run(&args);
    assert_eq!(code, Some(4), "{err}");
    assert!(
        out.contains(
            "not visited: target 1 (E 400090.0, N 4999790.0): target is on a no-data cell"
        ),
        "{out}"
    );
    assert!(
        !out.contains("-4999790") && !err.contains("-4999790"),
        "{out}{err}"
    );
    // The picture lists it the same way, and draws the hole as a no-data hole.
    let svg = std::fs::read_to_string(out_dir.join("mission.svg")).unwrap();
    assert!(
        svg.contains("target 1 (E 400090, N 4999790)"),
        "not in mission.svg"
    );
    assert!(!svg.contains("-4999790"));
    assert!(svg.contains("no-data hole (unknown; assumed to hold the tether)"));

    // A replan with the rover on the hole.
    let plan_dir = dir.path().join("plan");
    let mut args = vec!["-q", "plan", "--dem", dem];
    args.extend(anchor);
    args.extend([
        "--goal-map",
        "400100,4999700",
        "--out",
        plan_dir.to_str().unwrap(),
    ]);
    let (code, _, err) = run(&args);
    assert_eq!(code, Some(0), "{err}");
    let obstacles = dir.path().join("rock.geojson");
    std::fs::write(
        &obstacles,
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
            "geometry":{"type":"Polygon","coordinates":[[[400150,4999650],[400156,4999650],
            [400156,4999656],[400150,4999656],[400150,4999650]]]}}]}"#,
    )
    .unwrap();
    let plan_json = plan_dir.join("plan.json");
    let (code, _, err) = run(&[
        "-q",
        "replan",
        "--plan",
        plan_json.to_str().unwrap(),
        "--at-map",
        "400090,4999790",
        "--obstacles",
        obstacles.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "rover (--at-map) at (E 400090.0, N 4999790.0) m, EPSG:32618, is on a no-data cell"
        ),
        "{err}"
    );
    // The rover on the descent: the summary says its point as typed, the DEM frame's after.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_json).unwrap()).unwrap();
    let p = &plan["descent"][10]["point"];
    let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    let at = format!("{x},{}", -y);
    let (code, out, err) = run(&[
        "-q",
        "replan",
        "--plan",
        plan_json.to_str().unwrap(),
        "--at-map",
        &at,
        "--obstacles",
        obstacles.to_str().unwrap(),
        "--out",
        dir.path().join("re").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let want = format!("from (E {x:.1}, N {:.1}) [DEM frame ({x:.1}, {y:.1})]", -y);
    assert!(out.contains(&want), "{want} not in: {out}");
}

#[test]
fn without_a_map_the_dem_frame_is_named() {
    let (code, _, err) = run(&["-q", "plan", "--anchor", "550,1100", "--goal", "500,14700"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("goal at (500, 14700) m lies off the DEM (x -0.5 .. 999.5, y -0.5 .. 11999.5 m, DEM frame"),
        "{err}"
    );
}

#[test]
fn a_y_range_off_a_map_dem_says_what_y_is_and_where_map_coordinates_go() {
    // `detect --y-range 0:100` on a UTM file selects nothing: its rows' DEM-frame y are minus
    // the northings (−4999999 .. −4999601). The refusal says so and names --window.
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.tif");
    write_wall(&dem);
    let (code, _, err) = run(&[
        "detect",
        "--dem",
        dem.to_str().unwrap(),
        "--y-range",
        "0:100",
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("rows span y = -4999999 .. -4999601 m"),
        "{err}"
    );
    assert!(err.contains("minus the northing"), "{err}");
    assert!(
        err.contains("--window X0,Y0,X1,Y1 takes the map's coordinates"),
        "{err}"
    );
    // The synthetic wall has no map: no such note.
    let (code, _, err) = run(&["detect", "--y-range", "20000:30000"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(!err.contains("map DEM"), "{err}");
}

#[test]
fn an_infeasible_plan_on_a_map_dem_names_its_points_in_map_coordinates() {
    // 100 m of tether for a goal 290 m down: no sleeve can serve it. The one-line reason (the
    // error, the --json report's `reason`, plan.html's summary) names the anchor and goal as
    // they were typed, not as the DEM frame's (400100, -4999990).
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.tif");
    write_wall(&dem);
    let out_dir = dir.path().join("out");
    let args = [
        "-q",
        "plan",
        "--dem",
        dem.to_str().unwrap(),
        "--anchor-map",
        "400100,4999990",
        "--goal-map",
        "400100,4999700",
        "--tether-length-m",
        "100",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    let (code, _, err) = run(&args);
    assert_eq!(code, Some(3), "{err}");
    let said = "no feasible round trip from (E 400100.0, N 4999990.0) to (E 400100.0, N 4999700.0)";
    assert!(err.contains(said), "{err}");
    assert!(!err.contains("-4999"), "{err}");
    let mut json_args = args.to_vec();
    json_args.push("--json");
    let (code, stdout, err) = run(&json_args);
    assert_eq!(code, Some(3), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let reason = v["reason"].as_str().unwrap();
    assert!(reason.starts_with(said), "{reason}");
    let page = std::fs::read_to_string(out_dir.join("plan.html")).unwrap();
    let data = common::report_data(&page);
    let summary = data["infeasible"]["summary"].as_str().unwrap();
    assert!(summary.starts_with(said), "{summary}");
}

#[test]
fn an_infeasible_plan_without_a_map_keeps_the_dem_frame() {
    let (code, _, err) = run(&[
        "-q",
        "plan",
        "--anchor",
        "550,1100",
        "--goal",
        "500,4700",
        "--tether-length-m",
        "1000",
        "--json",
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("no feasible round trip from (550, 1100) to (500, 4700)"),
        "{err}"
    );
}

#[test]
fn detect_on_a_map_dem_spans_its_rows_by_northing() {
    // The summary and --json name the rows' span by northing on a UTM file (the DEM frame's
    // y is minus it); the synthetic wall keeps y.
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("wall.tif");
    write_wall(&dem);
    let dem = dem.to_str().unwrap();
    let (code, out, err) = run(&["-q", "detect", "--dem", dem]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("(100 x 200, N 4999999 .. 4999601 m)"), "{out}");
    let (code, out, err) = run(&["-q", "detect", "--dem", dem, "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        v["northing_range_m"],
        serde_json::json!([4_999_999.0, 4_999_601.0])
    );
    assert_eq!(
        v["y_range_m"],
        serde_json::json!([-4_999_999.0, -4_999_601.0])
    );
    let (code, out, err) = run(&[
        "-q",
        "detect",
        "--width-m",
        "200",
        "--length-m",
        "300",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.get("northing_range_m").is_none(), "{v}");
}
