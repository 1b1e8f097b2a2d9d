//! Every GeoJSON any command writes is valid under shapely (GEOS's OGC validity: the one GIS
//! tools apply) — plan.geojson, obstacles.geojson, replan.geojson, `sleeves --geojson-out`,
//! `detect --geojson-out` — on a small synthetic wall. The sleeve used to be a MultiPolygon
//! of its triangles, which share edges ("Self-intersection"); it is the union now.
//!
//! The peer: shapely in the project's venv (`.venv/bin/python`, or `$AXEL_PYTHON`), else
//! `python3`. Missing, the test says so and passes — except under CI=true, where it fails.

mod common;
#[path = "common/python_peer.rs"]
mod python_peer;

use common::{axel, json};

const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];
const ENDS: [&str; 4] = ["--anchor", "150,1100", "--goal", "140,1500"];

const CHECK: &str = r"
import json, sys
from shapely.geometry import shape
from shapely.validation import explain_validity
bad = []
n = 0
# The sleeve's area is its triangles' (the map frame is rigid): the union lost none of them.
plan = json.load(open(sys.argv[1]))
tri = sum(abs((b[0]-a[0])*(c[1]-a[1]) - (c[0]-a[0])*(b[1]-a[1])) / 2
          for a, b, c in plan['sleeve_triangles'])
sleeve = shape(json.load(open(sys.argv[2]))['features'][0]['geometry'])
if abs(sleeve.area - tri) > 1e-6 * tri:
    bad.append(f'sleeve area {sleeve.area} != the triangles {tri}')
for path in sys.argv[2:]:
    for i, f in enumerate(json.load(open(path))['features']):
        g = shape(f['geometry'])
        n += 1
        if not g.is_valid:
            kind = f['properties'].get('kind')
            bad.append(f'{path} feature {i} ({kind}): {explain_validity(g)}')
print(n)
if bad:
    print('\n'.join(bad[:20]), file=sys.stderr)
    sys.exit(1)
";

#[test]
fn every_geojson_written_is_valid_under_shapely() {
    let Some(py) = python_peer::python_with("shapely", "GeoJSON validity") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |args: &[&str]| {
        let out = axel().args(args).output().unwrap();
        json(&out)
    };
    let p = |name: &str| d.join(name).to_str().unwrap().to_owned();
    let plan_dir = p("plan");
    let mut plan_args = vec!["plan", "--json", "--quiet", "--out", &plan_dir];
    plan_args.extend(SMALL);
    plan_args.extend(ENDS);
    run(&plan_args);
    let sleeves_gj = p("sleeves.geojson");
    let mut sleeves = vec!["sleeves", "-k", "3", "--json", "--quiet", "--geojson-out"];
    sleeves.push(&sleeves_gj);
    sleeves.extend(SMALL);
    sleeves.extend(ENDS);
    run(&sleeves);
    let wall = p("wall.tif");
    let mut synth = vec!["terrain", "synth", "--quiet", "--json", "--out", &wall];
    synth.extend(SMALL);
    run(&synth);
    let detect_gj = p("detect.geojson");
    run(&[
        "detect",
        "--dem",
        &wall,
        "--json",
        "--quiet",
        "--geojson-out",
        &detect_gj,
    ]);
    // A replan after a 4 m rock beside the descent.
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("plan/plan.json")).unwrap()).unwrap();
    let desc = plan["descent"].as_array().unwrap();
    let pt = |w: &serde_json::Value| {
        [
            w["point"][0].as_f64().unwrap(),
            w["point"][1].as_f64().unwrap(),
        ]
    };
    let at = pt(&desc[desc.len() / 3]);
    let below = pt(&desc[2 * desc.len() / 3]);
    let c = [below[0] + 10.0, below[1]];
    let ring: Vec<[f64; 2]> = [
        [-2.0, -2.0],
        [2.0, -2.0],
        [2.0, 2.0],
        [-2.0, 2.0],
        [-2.0, -2.0],
    ]
    .iter()
    .map(|o| [c[0] + o[0], -(c[1] + o[1])])
    .collect();
    let rock = p("rock.geojson");
    std::fs::write(
        &rock,
        serde_json::json!({"type": "FeatureCollection", "features": [{"type": "Feature",
            "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring]}}]})
        .to_string(),
    )
    .unwrap();
    let at_s = format!("{},{}", at[0], at[1]);
    let re_dir = p("re");
    run(&[
        "replan",
        "--plan",
        &p("plan/plan.json"),
        "--at",
        &at_s,
        "--obstacles",
        &rock,
        "--json",
        "--quiet",
        "--out",
        &re_dir,
    ]);
    let files = [
        p("plan/plan.json"),
        p("plan/plan.geojson"),
        p("plan/obstacles.geojson"),
        sleeves_gj,
        detect_gj,
        p("re/replan.geojson"),
    ];
    let out = std::process::Command::new(&py)
        .args(["-c", CHECK])
        .args(&files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "invalid geometries:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(n > 10, "{n} features checked");
}
