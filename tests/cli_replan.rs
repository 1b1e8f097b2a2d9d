//! `axel replan` end to end on a small synthetic wall: a plan, then a replan after a new
//! obstacle given as GeoJSON in map coordinates; the JSON has every key of `axel plan --json`;
//! bad input (a rover off the laid tether or off the DEM, malformed GeoJSON, an obstacle on
//! the rover, a file that is no plan) is named, with a non-zero exit and no panic.

mod common;

use common::{axel, json};
use std::path::Path;

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];
const ENDS: [&str; 4] = ["--anchor", "150,1100", "--goal", "140,1500"];

/// A square of side `s` centred at `c` (DEM frame) as a GeoJSON FeatureCollection in the
/// wall's map frame (north-up: easting = x, northing = −y).
fn square_geojson(c: [f64; 2], s: f64) -> String {
    let h = s / 2.0;
    let ring: Vec<[f64; 2]> = [[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]]
        .iter()
        .map(|d| [c[0] + d[0], -(c[1] + d[1])])
        .collect();
    serde_json::json!({
        "type": "FeatureCollection",
        "features": [{"type": "Feature", "properties": {"id": 1},
                      "geometry": {"type": "Polygon", "coordinates": [ring]}}]
    })
    .to_string()
}

/// Plans into `dir`; returns `axel plan --json`'s object and the plan.json.
fn plan(dir: &Path) -> (serde_json::Value, serde_json::Value) {
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args(ENDS)
        .args(["--json", "--quiet", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    let report = json(&out);
    let text = std::fs::read_to_string(dir.join("plan.json")).unwrap();
    (report, serde_json::from_str(&text).unwrap())
}

fn point(v: &serde_json::Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

/// `axel replan` of `dir`'s plan.json with the new obstacles of `dir/new.geojson`, the rover
/// given by each `(option, point)` (`--at` in the DEM frame, `--at-map` in map coordinates).
fn replan_command(dir: &Path, rover: &[(&str, [f64; 2])]) -> std::process::Command {
    let mut cmd = axel();
    cmd.arg("replan")
        .args(SMALL)
        .arg("--plan")
        .arg(dir.join("plan.json"));
    for (option, p) in rover {
        cmd.arg(option).arg(format!("{},{}", p[0], p[1]));
    }
    cmd.arg("--obstacles").arg(dir.join("new.geojson"));
    cmd
}

fn replan(dir: &Path, at: [f64; 2], geojson: &str) -> std::process::Output {
    std::fs::write(dir.join("new.geojson"), geojson).unwrap();
    replan_command(dir, &[("--at", at)])
        .args(["--json", "--quiet", "--out"])
        .arg(dir.join("re"))
        .output()
        .unwrap()
}

#[test]
fn replans_with_the_keys_of_plan_and_names_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (plan_report, plan_json) = plan(dir.path());
    let descent: Vec<[f64; 2]> = plan_json["descent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| point(&w["point"]))
        .collect();
    let at = descent[descent.len() / 3];
    let below = descent[2 * descent.len() / 3];
    // A 4 m rock 10 m beside the descent, further down.
    let out = replan(
        dir.path(),
        at,
        &square_geojson([below[0] + 10.0, below[1]], 4.0),
    );
    let v = json(&out);
    for key in plan_report.as_object().unwrap().keys() {
        assert!(
            v.get(key).is_some(),
            "missing {key} of axel plan --json: {v}"
        );
    }
    assert_eq!(v["feasible"], true);
    let mode = v["mode"].as_str().unwrap();
    assert!(mode == "continue" || mode == "retreat", "{mode}");
    assert_eq!(point(&v["at"]), at);
    assert_eq!(v["new_obstacles"].as_array().unwrap().len(), 1);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("re/replan.json")).unwrap())
            .unwrap();
    // The new descent starts at the rover (continue) or where the retreat ends, within a cell.
    let from = if mode == "continue" {
        at
    } else {
        point(&v["retreat_to"])
    };
    let d0 = point(&written["plan"]["descent"][0]["point"]);
    assert!(
        (d0[0] - from[0]).abs() <= 0.5 && (d0[1] - from[1]).abs() <= 0.5,
        "{d0:?} vs {from:?}"
    );
    // The new obstacle is in the replan's own files, in the DEM frame.
    let ring = &written["new_obstacles"][0]["ring"];
    let xs: Vec<f64> = ring
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_f64().unwrap())
        .collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((lo - (below[0] + 8.0)).abs() < 1e-9, "{lo}");
    assert!(dir.path().join("re/replan.geojson").exists());
    // The human summary names the rover's point in the DEM frame and in map coordinates
    // (the synthetic wall's map frame: easting = x, northing = -y).
    let human = replan_command(dir.path(), &[("--at", at)])
        .args(["--quiet", "--out"])
        .arg(dir.path().join("re_human"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&human.stdout);
    let want = format!(
        "from ({:.1}, {:.1}) [map ({:.3}, {:.3})]",
        at[0], at[1], at[0], -at[1]
    );
    assert!(text.contains(&want), "{want} not in: {text}");
    // The same rover given in map coordinates (--at-map E,N: northing = -y) replans the same:
    // the rover's DEM-frame point and the replan's mode, retreat, obstacles, sleeves and
    // anchors as with --at.
    let at_map = [at[0], -at[1]];
    let by_map = replan_command(dir.path(), &[("--at-map", at_map)])
        .args(["--json", "--quiet", "--out"])
        .arg(dir.path().join("re_map"))
        .output()
        .unwrap();
    let v_map = json(&by_map);
    assert_eq!(point(&v_map["at"]), at);
    for key in [
        "mode",
        "retreat_to",
        "new_obstacles",
        "sleeves_considered",
        "intermediate_anchors",
    ] {
        assert_eq!(v_map[key], v[key], "{key}");
    }
    let out = replan_command(dir.path(), &[("--at-map", at_map), ("--at", at)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "--at and --at-map together");

    // Bad input: a clear message, exit code 1, never a panic.
    let far = square_geojson([below[0] + 10.0, below[1]], 4.0);
    let cases: Vec<([f64; 2], String, &str)> = vec![
        ([at[0] + 60.0, at[1]], far.clone(), "from the plan's descent path"),
        ([-500.0, at[1]], far.clone(), "off the DEM"),
        (at, "{\"type\": \"Polygon\"".into(), "malformed GeoJSON"),
        (
            at,
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[1,2]}}]}"#.into(),
            "not a Polygon",
        ),
        (at, square_geojson([at[0], at[1] + 1.0], 4.0), "new obstacle"),
    ];
    for (p, gj, says) in cases {
        let out = replan(dir.path(), p, &gj);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{p:?} {says}: {err}");
        assert!(err.contains(says), "{says}: {err}");
    }
    std::fs::write(dir.path().join("plan.json"), "{\"feasible\": true}").unwrap();
    let out = replan(dir.path(), at, &far);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("is not a plan.json"), "{err}");
}
