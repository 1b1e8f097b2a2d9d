//! `axel mission` end to end on a small synthetic wall: four targets visited (exit 0) with
//! mission.json, mission.geojson (map coordinates: north-up, so northing = −y) and
//! mission.png; a tether too short for one target (exit 4, its reason), for all (exit 3);
//! the targets from a GeoJSON file in map coordinates give the same tour; the order given is
//! kept; bad input named (exit 1) and bad arguments refused (exit 2), never a panic.

mod common;

use common::{axel, json};
use std::path::Path;

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];
const ANCHOR: [&str; 2] = ["--anchor", "150,1100"];
const GOALS: &str = "140,1500;100,1300;200,1250;160,1400";

fn mission(dir: &Path, extra: &[&str]) -> std::process::Output {
    axel()
        .arg("mission")
        .args(SMALL)
        .args(ANCHOR)
        .args(extra)
        .args(["--json", "--quiet", "--out"])
        .arg(dir)
        .output()
        .unwrap()
}

fn order(v: &serde_json::Value) -> Vec<u64> {
    v["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

#[test]
fn a_mission_visits_every_target_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = mission(dir.path(), &["--goals", GOALS]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["visited"], 4);
    let mut o = order(&v);
    o.sort_unstable();
    assert_eq!(o, vec![0, 1, 2, 3]);
    assert!(v["check_problems"].as_array().unwrap().is_empty());
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mission.geojson")).unwrap())
            .unwrap();
    let features = gj["features"].as_array().unwrap();
    let legs: Vec<&serde_json::Value> = features
        .iter()
        .filter(|f| f["properties"]["kind"] == "leg")
        .collect();
    assert_eq!(legs.len(), 4);
    assert!(legs.iter().all(|f| f["geometry"]["type"] == "LineString"));
    // Targets in map coordinates: the wall is north-up at the origin, northing = −y.
    for f in features
        .iter()
        .filter(|f| f["properties"]["kind"] == "target")
    {
        let c = &f["geometry"]["coordinates"];
        let (x, y) = (
            f["properties"]["x_m"].as_f64().unwrap(),
            f["properties"]["y_m"].as_f64().unwrap(),
        );
        assert_eq!(c[0].as_f64().unwrap(), x);
        assert_eq!(c[1].as_f64().unwrap(), -y);
    }
    let png = std::fs::read(dir.path().join("mission.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.path().join("mission.svg")).unwrap();
    assert!(svg.contains("id=\"layer-leg\""), "the legs in mission.svg");
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mission.json")).unwrap())
            .unwrap();
    assert_eq!(written["legs"].as_array().unwrap().len(), 4);
    assert!(written["check"]["problems"].as_array().unwrap().is_empty());

    // The same targets from a GeoJSON file in map coordinates: the same tour.
    let pts: Vec<serde_json::Value> = GOALS
        .split(';')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            serde_json::json!({"type": "Feature", "properties": {},
                "geometry": {"type": "Point", "coordinates": [x, -y]}})
        })
        .collect();
    let file = dir.path().join("goals.geojson");
    std::fs::write(
        &file,
        serde_json::json!({"type": "FeatureCollection", "features": pts}).to_string(),
    )
    .unwrap();
    let out = mission(&dir.path().join("f"), &["--goals", file.to_str().unwrap()]);
    let w = json(&out);
    assert_eq!(order(&w), order(&v));
    assert_eq!(w["totals"]["length_m"], v["totals"]["length_m"]);

    // The order given is kept.
    let out = mission(
        &dir.path().join("g"),
        &["--goals", GOALS, "--order", "given"],
    );
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(order(&json(&out)), vec![0, 1, 2, 3]);
}

#[test]
fn exit_codes_say_some_none_error_and_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    // 350 m of tether: the target 400 m down (more on the slope) is out of reach.
    let out = mission(
        dir.path(),
        &[
            "--goals",
            "140,1500;100,1300;200,1250",
            "--tether-length-m",
            "350",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The report is still printed (the exit code says "some").
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["visited"], 2);
    let u = &v["unvisited"][0];
    assert_eq!(u["target"], 0);
    assert_eq!(u["reason"]["kind"], "not_alone");
    let msg = u["message"].as_str().unwrap();
    assert!(msg.contains("the tether is 350.0 m"), "{msg}");
    // None in reach.
    let out = mission(
        &dir.path().join("n"),
        &["--goals", "140,1500;160,1450", "--tether-length-m", "150"],
    );
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Errors: a target off the DEM, a goals file with no point in it.
    let out = mission(&dir.path().join("e"), &["--goals", "140,1500;5000,1300"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("target"));
    let bad = dir.path().join("bad.geojson");
    std::fs::write(
        &bad,
        r#"{"type":"Feature","geometry":{"type":"Polygon","coordinates":[]}}"#,
    )
    .unwrap();
    let out = mission(&dir.path().join("e2"), &["--goals", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Polygon"));
    // Bad arguments: exit 2 from the parser.
    for args in [
        vec!["--goals", "140,1500;x"],
        vec!["--goals", "140,1500", "--order", "sideways"],
        vec![],
    ] {
        let out = mission(&dir.path().join("b"), &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

/// On a DEM with a map frame of its own (a strip cut at an angle, rows along it), the
/// summary shows the anchor and the targets in the map coordinates they were typed in, and
/// names the frame; before, it showed them in the strip's DEM frame, unnamed.
#[test]
fn the_summary_shows_points_in_the_maps_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let (wall, strip) = (dir.path().join("wall.tif"), dir.path().join("strip.tif"));
    let ok = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    ok(axel()
        .args(["terrain", "synth", "--quiet", "--out"])
        .arg(&wall)
        .args(SMALL)
        .output()
        .unwrap());
    ok(axel()
        .args(["terrain", "strip", "--quiet", "--dem"])
        .arg(&wall)
        .args([
            "--from",
            "150,-1050",
            "--to",
            "170,-1550",
            "--width-m",
            "120",
        ])
        .args(["--cell-m", "1", "--out"])
        .arg(&strip)
        .output()
        .unwrap());
    let summary = ok(axel()
        .args(["mission", "--quiet", "--dem"])
        .arg(&strip)
        .args([
            "--anchor-map",
            "151,-1070",
            "--goals-map",
            "158,-1300;165,-1480",
        ])
        .arg("--out")
        .arg(dir.path().join("m"))
        .output()
        .unwrap());
    assert!(
        summary.starts_with("mission from (E 151.0, N -1070.0) on ")
            && summary.contains("(m, the file's CRS)"),
        "{summary}"
    );
    for target in ["(E 158.0, N -1300.0)", "(E 165.0, N -1480.0)"] {
        assert!(summary.contains(target), "{target} in {summary}");
    }
}

#[test]
fn targets_named_in_a_geojson_file_are_named_in_every_output() {
    // The names a person gives targets in a GIS (a feature's `name`, else its `id`; a
    // MultiPoint's points numbered after it), in the summary, the --json report, mission.json,
    // mission.geojson and mission.html: once only their indices. Target 0 sits 400 m down:
    // 350 m of tether leaves it unvisited, named with its reason.
    let dir = tempfile::tempdir().unwrap();
    let feature = |props: serde_json::Value, geometry: serde_json::Value| serde_json::json!({"type": "Feature", "properties": props, "geometry": geometry});
    let point = |x: f64, y: f64| serde_json::json!({"type": "Point", "coordinates": [x, -y]});
    let file = dir.path().join("named.geojson");
    let collection = serde_json::json!({"type": "FeatureCollection", "features": [
        feature(serde_json::json!({"name": "seep C"}), point(140.0, 1500.0)),
        feature(serde_json::json!({"name": " ", "id": 17}), point(100.0, 1300.0)),
        feature(serde_json::json!({}), point(200.0, 1250.0)),
        feature(serde_json::json!({"name": "boulders"}),
            serde_json::json!({"type": "MultiPoint", "coordinates": [[160.0, -1400.0], [170.0, -1350.0]]})),
    ]});
    std::fs::write(&file, collection.to_string()).unwrap();
    let want = ["seep C", "17", "", "boulders 1", "boulders 2"];
    let out_dir = dir.path().join("out");
    let args = [
        "--goals-map",
        file.to_str().unwrap(),
        "--tether-length-m",
        "350",
    ];
    let out = mission(&out_dir, &args);
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["unvisited"][0]["target"], 0, "{v}");
    // The --json report names them as mission.json does (a blank name gives way to the id).
    assert_eq!(v["target_names"], serde_json::json!(want), "{v}");
    let file_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("mission.json")).unwrap())
            .unwrap();
    assert_eq!(file_json["target_names"], serde_json::json!(want));
    // GeoJSON: every target feature carries its name (null without one).
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("mission.geojson")).unwrap())
            .unwrap();
    let mut named = 0;
    for f in gj["features"].as_array().unwrap() {
        let p = &f["properties"];
        if p["kind"] != "target" {
            continue;
        }
        let k = p["target"].as_u64().unwrap() as usize;
        match want[k] {
            "" => assert!(p["name"].is_null(), "{p}"),
            name => assert_eq!(p["name"], name, "{p}"),
        }
        named += 1;
    }
    assert_eq!(named, want.len());
    // The page's data labels each target.
    let page = std::fs::read_to_string(out_dir.join("mission.html")).unwrap();
    let data = common::report_data(&page);
    let labels: Vec<&str> = data["mission"]["target_labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    assert_eq!(
        labels,
        [
            "target 0 \"seep C\"",
            "target 1 \"17\"",
            "target 2",
            "target 3 \"boulders 1\"",
            "target 4 \"boulders 2\""
        ]
    );
    // The summary names each visit and the target left, with its reason.
    let text = axel()
        .arg("mission")
        .args(SMALL)
        .args(ANCHOR)
        .args(args)
        .args(["--quiet", "--out"])
        .arg(dir.path().join("text"))
        .output()
        .unwrap();
    let summary = String::from_utf8_lossy(&text.stdout);
    assert!(
        summary.contains("not visited: target 0 \"seep C\""),
        "{summary}"
    );
    for (k, name) in want.iter().enumerate().skip(1) {
        let label = if name.is_empty() {
            format!(". target {k} (")
        } else {
            format!(". target {k} \"{name}\" (")
        };
        assert!(summary.contains(&label), "{label}: {summary}");
    }
}
