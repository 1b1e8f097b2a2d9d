//! The reports of a replan and a mission, end to end: `replan.html` beside replan.json and
//! `mission.html` beside mission.json are self-contained (no reference leaves the file) and
//! inline the data of their JSON: the replan's rover position, mode and new obstacles, and
//! the new plan's waypoints; the mission's legs (each its own layer, in the colours of
//! mission.png), their waypoints with tension, margin and tether length, the targets not
//! visited with their reasons, and the tour's figures.

mod common;

use common::{axel, json, report_data};
use std::path::Path;

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];

/// The report rounds every number to 0.01: agreement to half of that (and float noise).
const ROUNDING: f64 = 0.005 + 1e-9;

/// Nothing in the page asks for anything outside it.
fn assert_self_contained(name: &str, html: &str) {
    for bad in [
        "src=\"http",
        "href=\"http",
        "<link",
        "<script src",
        "url(http",
        "fetch(",
        "XMLHttpRequest",
        "import(",
    ] {
        assert!(!html.contains(bad), "{name} contains {bad:?}");
    }
}

fn point(v: &serde_json::Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() <= ROUNDING && (a[1] - b[1]).abs() <= ROUNDING
}

/// The report's waypoints against the JSON's: as many, the same points and tensions.
fn same_waypoints(what: &str, ours: &serde_json::Value, theirs: &serde_json::Value) {
    let (ours, theirs) = (ours.as_array().unwrap(), theirs.as_array().unwrap());
    assert_eq!(ours.len(), theirs.len(), "{what}: waypoints");
    for (a, b) in ours.iter().zip(theirs) {
        assert!(close(point(&a["point"]), point(&b["point"])), "{what}");
        let (ta, tb) = (a["tension_n"].as_f64(), b["tension_n"].as_f64());
        match (ta, tb) {
            (Some(x), Some(y)) => assert!((x - y).abs() <= ROUNDING, "{what}: {x} vs {y}"),
            (x, y) => assert_eq!(x, y, "{what}"),
        }
        for key in ["margin_deg", "tether_length_m"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!((x - y).abs() <= ROUNDING, "{what}: {key} {x} vs {y}");
        }
    }
}

/// A square of side `s` centred at `c` (DEM frame) as GeoJSON in the wall's map frame
/// (north-up: easting = x, northing = −y).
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

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_replan_writes_its_report_with_the_rover_and_the_new_obstacles() {
    let dir = tempfile::tempdir().unwrap();
    json(
        &axel()
            .arg("plan")
            .args(SMALL)
            .args(["--anchor", "150,1100", "--goal", "140,1500"])
            .args(["--json", "--quiet", "--out"])
            .arg(dir.path())
            .output()
            .unwrap(),
    );
    let plan = read_json(&dir.path().join("plan.json"));
    let descent: Vec<[f64; 2]> = plan["descent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| point(&w["point"]))
        .collect();
    let at = descent[descent.len() / 3];
    let below = descent[2 * descent.len() / 3];
    let gj = dir.path().join("new.geojson");
    std::fs::write(&gj, square_geojson([below[0] + 10.0, below[1]], 4.0)).unwrap();
    let re = dir.path().join("re");
    let v = json(
        &axel()
            .arg("replan")
            .args(SMALL)
            .arg("--plan")
            .arg(dir.path().join("plan.json"))
            .arg("--at")
            .arg(format!("{},{}", at[0], at[1]))
            .arg("--obstacles")
            .arg(&gj)
            .args(["--json", "--quiet", "--out"])
            .arg(&re)
            .output()
            .unwrap(),
    );
    let html_path = re.join("replan.html");
    assert!(
        v["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f.as_str() == html_path.to_str()),
        "replan.html among the files: {}",
        v["files"]
    );
    let html = std::fs::read_to_string(&html_path).unwrap();
    assert_self_contained("replan.html", &html);
    let written = read_json(&re.join("replan.json"));
    let mode = written["mode"].as_str().unwrap();
    assert!(
        html.contains(&format!(
            "<title>axel replan ({mode}) on synthetic crater wall (seed 1) — rover at"
        )),
        "the title names the mode"
    );
    let data = report_data(&html);
    let r = &data["replan"];
    assert_eq!(r["mode"], mode);
    assert!(close(point(&r["at"]), at), "{} vs {at:?}", r["at"]);
    let (ours, theirs) = (
        r["new_obstacles"].as_array().unwrap(),
        written["new_obstacles"].as_array().unwrap(),
    );
    assert_eq!(ours.len(), theirs.len());
    assert_eq!(ours.len(), 1);
    let (ring, ring_json) = (
        ours[0]["ring"].as_array().unwrap(),
        theirs[0]["ring"].as_array().unwrap(),
    );
    assert_eq!(ring.len(), ring_json.len());
    for (a, b) in ring.iter().zip(ring_json) {
        assert!(close(point(a), point(b)), "{a} vs {b}");
    }
    for leg in ["descent", "ascent"] {
        same_waypoints(leg, &data["plan"][leg], &written["plan"][leg]);
    }
    assert!(data["mission"].is_null());
    assert_eq!(data["meta"]["replan"]["mode"], mode);
    // The new obstacle and the rover are in the palette the viewer draws them with.
    assert!(data["palette"]["layers"]["new_obstacle"]["color"].is_string());
    assert!(data["palette"]["layers"]["rover"]["color"].is_string());
}

#[test]
fn a_mission_writes_its_report_with_each_leg_and_the_unvisited() {
    let dir = tempfile::tempdir().unwrap();
    // 350 m of tether: two targets visited, the one 400 m down not (see cli_mission).
    let out = axel()
        .arg("mission")
        .args(SMALL)
        .args(["--anchor", "150,1100"])
        .args(["--goals", "140,1500;100,1300;200,1250"])
        .args(["--tether-length-m", "350", "--json", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let html_path = dir.path().join("mission.html");
    assert!(
        v["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f.as_str() == html_path.to_str()),
        "mission.html among the files: {}",
        v["files"]
    );
    let html = std::fs::read_to_string(&html_path).unwrap();
    assert_self_contained("mission.html", &html);
    assert!(
        html.len() < 3_000_000,
        "mission.html is {} bytes",
        html.len()
    );
    assert!(
        html.contains(
            "<title>axel mission on synthetic crater wall (seed 1) — anchor (150, 1100) m, DEM frame, 2 of 3 targets visited</title>"
        ),
        "the title"
    );
    let written = read_json(&dir.path().join("mission.json"));
    let data = report_data(&html);
    let m = &data["mission"];
    let (legs, legs_json) = (
        m["legs"].as_array().unwrap(),
        written["legs"].as_array().unwrap(),
    );
    assert_eq!(legs.len(), 2);
    assert_eq!(legs.len(), legs_json.len());
    // The legs' colours are mission.png's: the palette's corridors 1 and 2 (blue, green).
    let corridors = data["palette"]["corridors"].as_array().unwrap();
    for (k, (l, lj)) in legs.iter().zip(legs_json).enumerate() {
        assert_eq!(l["key"], format!("leg{}", k + 1));
        assert_eq!(l["target"], lj["target"]);
        assert_eq!(l["mode"], lj["mode"]);
        assert_eq!(l["color"], corridors[k + 1], "leg {k}");
        same_waypoints(&format!("leg {k}"), &l["descent"], &lj["plan"]["descent"]);
    }
    same_waypoints("home", &m["ascent"], &written["ascent"]);
    // Distances along the tour grow: the profile runs leg after leg.
    let ends: Vec<f64> = legs.iter().map(|l| l["end_m"].as_f64().unwrap()).collect();
    assert!(ends[0] > 0.0 && ends[1] > ends[0], "{ends:?}");
    let (un, un_json) = (
        m["unvisited"].as_array().unwrap(),
        written["unvisited"].as_array().unwrap(),
    );
    assert_eq!(un.len(), 1);
    assert_eq!(un[0]["target"], un_json[0]["target"]);
    assert_eq!(un[0]["message"], un_json[0]["message"]);
    assert!(
        un[0]["message"]
            .as_str()
            .unwrap()
            .contains("the tether is 350.0 m"),
        "{}",
        un[0]["message"]
    );
    assert_eq!(m["totals"]["visited"], 2);
    let (a, b) = (
        m["totals"]["length_m"].as_f64().unwrap(),
        written["totals"]["length_m"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= ROUNDING, "{a} vs {b}");
    assert_eq!(m["visits"].as_array().unwrap().len(), 2);
    assert!(data["plan"].is_null());
    // The map's rasters are there: the hillshade and at least one obstacle class.
    let keys: Vec<&str> = data["terrain"]["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["key"].as_str().unwrap())
        .collect();
    assert!(keys.contains(&"terrain"), "{keys:?}");
}
