//! Outputs a mission team can trust (issue 23), end to end on a small synthetic wall: nothing
//! succeeds silently (replan on another DEM or with obstacles off it, a followed plan cut short
//! by the time per waypoint, a sleeve listing with no sleeve, anchor = goal, the goal above the
//! anchor, a tiny miss printed as "0.0", `--mu -0.3`), errors under `--json` are JSON on
//! stdout, and every plan carries its provenance (DEM and its SHA-256, options, rover, gravity,
//! version), which `replan` uses and checks.

mod common;

use std::path::Path;
use std::process::Output;

use common::{axel, json};

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];
const ENDS: [&str; 4] = ["--anchor", "150,1100", "--goal", "140,1500"];

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The one JSON object a failed `--json` run printed on stdout.
fn json_error(out: &Output) -> serde_json::Value {
    assert!(!out.status.success(), "expected a failure: {}", stderr(out));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON object ({e}): {:?}\nstderr: {}",
            String::from_utf8_lossy(&out.stdout),
            stderr(out)
        )
    })
}

/// The SHA-256 of a file as `sha256sum` (coreutils, an independent implementation) gives it.
fn sha256sum(path: &Path) -> String {
    let out = std::process::Command::new("sha256sum")
        .arg(path)
        .output()
        .expect("sha256sum (coreutils) runs");
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_owned()
}

fn synth(path: &Path, seed: &str) {
    let out = axel()
        .args(["terrain", "synth", "--width-m", "300", "--length-m", "1600"])
        .args(["--seed", seed, "--quiet", "--out"])
        .arg(path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
}

/// A square of side `s` centred at `c` (DEM frame) in the wall's map frame (northing = −y),
/// or with the northing's sign flipped (`flip`: the mistake of writing −y as the northing).
fn square_geojson(c: [f64; 2], s: f64, flip: bool) -> String {
    let h = s / 2.0;
    let sign = if flip { 1.0 } else { -1.0 };
    let ring: Vec<[f64; 2]> = [[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]]
        .iter()
        .map(|d| [c[0] + d[0], sign * (c[1] + d[1])])
        .collect();
    serde_json::json!({
        "type": "FeatureCollection",
        "features": [{"type": "Feature", "properties": {"id": 1},
                      "geometry": {"type": "Polygon", "coordinates": [ring]}}]
    })
    .to_string()
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// A third of the way down the plan's descent, and a point 10 m beside it further down.
fn at_and_beside(plan: &serde_json::Value) -> ([f64; 2], [f64; 2]) {
    let d = plan["descent"].as_array().unwrap();
    let p = |w: &serde_json::Value| {
        [
            w["point"][0].as_f64().unwrap(),
            w["point"][1].as_f64().unwrap(),
        ]
    };
    let at = p(&d[d.len() / 3]);
    let below = p(&d[2 * d.len() / 3]);
    (at, [below[0] + 10.0, below[1]])
}

#[test]
fn a_plan_records_its_dem_and_replan_uses_it_and_refuses_another() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.tif");
    let other = dir.path().join("b.tif");
    synth(&a, "1");
    synth(&other, "2");
    let out = axel()
        .arg("plan")
        .arg("--dem")
        .arg(&a)
        .args(ENDS)
        .args(["--mu", "0.3", "--json", "--quiet", "--out"])
        .arg(dir.path().join("run1"))
        .output()
        .unwrap();
    json(&out);
    let plan = read_json(&dir.path().join("run1/plan.json"));
    let prov = &plan["provenance"];
    assert_eq!(prov["dem"]["path"], a.display().to_string(), "{prov}");
    assert_eq!(prov["dem"]["file_sha256"], sha256sum(&a), "{prov}");
    assert_eq!(
        prov["dem"]["file_bytes"],
        std::fs::metadata(&a).unwrap().len(),
        "{prov}"
    );
    assert_eq!(prov["params"]["controllability"]["mu"], 0.3, "{prov}");
    assert_eq!(prov["gravity_m_s2"], axel_dyn::MOON_GRAVITY, "{prov}");
    assert_eq!(prov["rover"], "axel2", "{prov}");
    assert_eq!(
        prov["program"],
        format!("axel {}", env!("CARGO_PKG_VERSION")),
        "{prov}"
    );
    assert!(prov["dem"]["map_frame"].is_object(), "{prov}");
    assert!(prov["dem"]["crs"].is_string(), "{prov}");

    let (at, rock) = at_and_beside(&plan);
    let gj = dir.path().join("new.geojson");
    std::fs::write(&gj, square_geojson(rock, 4.0, false)).unwrap();
    let replan = |extra: &[&str], out_dir: &str| {
        axel()
            .arg("replan")
            .arg("--plan")
            .arg(dir.path().join("run1/plan.json"))
            .arg("--at")
            .arg(format!("{},{}", at[0], at[1]))
            .arg("--obstacles")
            .arg(&gj)
            .args(extra)
            .args(["--json", "--quiet", "--out"])
            .arg(dir.path().join(out_dir))
            .output()
            .unwrap()
    };
    // No --dem: the plan's own DEM (before: the embedded default wall, silently).
    let v = json(&replan(&[], "re1"));
    assert_eq!(v["source"], a.display().to_string(), "{v}");
    let re = read_json(&dir.path().join("re1/replan.json"));
    assert_eq!(re["provenance"]["dem"]["file_sha256"], sha256sum(&a));
    assert_eq!(re["provenance"]["overrides"], serde_json::json!([]));
    // Another DEM: refused, naming the hashes.
    let b = other.to_str().unwrap();
    let out = replan(&["--dem", b], "re2");
    let e = json_error(&out);
    assert_eq!(out.status.code(), Some(1));
    let msg = e["error"].as_str().unwrap();
    assert!(msg.contains("not the DEM the plan was made on"), "{msg}");
    assert!(msg.contains(&sha256sum(&other)), "{msg}");
    assert!(!dir.path().join("re2/replan.json").exists());
    // The same terrain in another file (an ESRI grid of the same heights) has other bytes:
    // refused too; with the override it proceeds and says so in its provenance.
    let asc = dir.path().join("a.asc");
    let out = axel()
        .args(["terrain", "synth", "--width-m", "300", "--length-m", "1600"])
        .args(["--seed", "1", "--quiet", "--out"])
        .arg(&asc)
        .output()
        .unwrap();
    assert!(out.status.success());
    let asc_s = asc.to_str().unwrap();
    assert!(!replan(&["--dem", asc_s], "re3").status.success());
    json(&replan(&["--dem", asc_s, "--accept-other-dem"], "re3"));
    let re = read_json(&dir.path().join("re3/replan.json"));
    let o = re["provenance"]["overrides"].as_array().unwrap();
    assert!(
        o.iter()
            .any(|s| s.as_str().unwrap().contains("--accept-other-dem")),
        "{o:?}"
    );
    // Other options: refused by name; the plan's options are the default.
    let out = replan(&["--mu=0.5"], "re4");
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("controllability.mu"),
        "{}",
        stderr(&out)
    );
    // Obstacles with the northing's sign flipped lie off the DEM: refused, naming the
    // obstacle and the DEM's extent (before: "0 cells blocked", exit 0).
    std::fs::write(&gj, square_geojson(rock, 4.0, true)).unwrap();
    let out = replan(&[], "re5");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let s = stderr(&out);
    assert!(
        s.contains("new obstacle 1") && s.contains("off the DEM"),
        "{s}"
    );
    assert!(s.contains("the DEM spans map x"), "{s}");
}

#[test]
fn a_plan_without_provenance_needs_its_dem_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args(ENDS)
        .args(["--json", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    json(&out);
    let mut plan = read_json(&dir.path().join("plan.json"));
    let (at, rock) = at_and_beside(&plan);
    plan.as_object_mut().unwrap().remove("provenance");
    let bare = dir.path().join("bare.json");
    std::fs::write(&bare, plan.to_string()).unwrap();
    let gj = dir.path().join("new.geojson");
    std::fs::write(&gj, square_geojson(rock, 4.0, false)).unwrap();
    let run = |extra: &[&str]| {
        axel()
            .arg("replan")
            .arg("--plan")
            .arg(&bare)
            .arg("--at")
            .arg(format!("{},{}", at[0], at[1]))
            .arg("--obstacles")
            .arg(&gj)
            .args(extra)
            .args(["--quiet", "--out"])
            .arg(dir.path().join("re"))
            .output()
            .unwrap()
    };
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("records no provenance"),
        "{}",
        stderr(&out)
    );
    let out = run(&SMALL);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_followed_plan_runs_its_waypoints_or_fails() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args(ENDS)
        .args(["--json", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    json(&out);
    let plan = dir.path().join("plan.json");
    // Waypoints 5 m apart at 0.1 m/s: ~50 s each. The default time per waypoint
    // covers them (before: 5 s, the second "reached: false" and exit 0).
    let out = axel()
        .args([
            "hw",
            "sim",
            "--json",
            "--quiet",
            "--plan-count",
            "2",
            "--plan",
        ])
        .arg(&plan)
        .output()
        .unwrap();
    let v = json(&out);
    let w = v["waypoints"].as_array().unwrap();
    assert_eq!(w.len(), 2, "{v}");
    assert!(w.iter().all(|w| w["reached"] == true), "{v}");
    // A time per waypoint too short for the step fails, naming it.
    let out = axel()
        .args([
            "hw",
            "sim",
            "--quiet",
            "--plan-count",
            "2",
            "--seconds",
            "5",
            "--plan",
        ])
        .arg(&plan)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("not reached in 5.0 s"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_sleeve_listing_with_no_sleeve_fails() {
    // A search cap too small to finish one sleeve (the README's `-k 5 --all-classes` on the
    // full wall hits the default cap the same way, and listed nothing with exit 0).
    let out = axel()
        .arg("sleeves")
        .args(SMALL)
        .args(ENDS)
        .args([
            "-k",
            "5",
            "--all-classes",
            "--max-expansions",
            "1",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let s = stderr(&out);
    assert!(
        s.contains("no sleeve found") && s.contains("--max-expansions"),
        "{s}"
    );
}

#[test]
fn anchor_at_the_goal_and_the_goal_above_the_anchor_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args([
            "--anchor", "150,1100", "--goal", "150,1100", "--json", "--quiet", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let e = json_error(&out);
    assert_eq!(e["exit_code"], 1);
    assert!(
        e["error"].as_str().unwrap().contains("same DEM cell"),
        "{e}"
    );
    assert!(!dir.path().join("plan.json").exists());
    // Swapped: an infeasible case (exit 3) whose reason says first that the goal is above.
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args([
            "--anchor", "140,1500", "--goal", "150,1100", "--json", "--quiet", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.starts_with("the goal lies above the anchor"),
        "{reason}"
    );
    // The stale plan of an earlier feasible run is gone, and a feasible run afterwards
    // removes the infeasible.json it supersedes.
    json(
        &axel()
            .arg("plan")
            .args(SMALL)
            .args(ENDS)
            .args(["--json", "--quiet", "--out"])
            .arg(dir.path())
            .output()
            .unwrap(),
    );
    assert!(dir.path().join("plan.json").exists());
    assert!(
        !dir.path().join("infeasible.json").exists(),
        "an old infeasible.json stays beside the new plan.json"
    );
}

#[test]
fn negative_looking_numbers_parse_and_bad_ones_are_named_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args(ENDS)
        .args(["--mu", "-0.3", "--json", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let e = json_error(&out);
    assert_eq!(e["exit_code"], 1, "{e}");
    let all = e.to_string();
    assert!(all.contains("mu = -0.3") && all.contains(">= 0"), "{all}");
    // A parse error under --json: JSON too, exit 2.
    let out = axel()
        .args(["plan", "--json", "--no-such-option"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = json_error(&out);
    assert_eq!(e["exit_code"], 2);
}

/// A LOLA-like global PDS3 image of 2-degree cells, its label detached: `LDEM_4.LBL` naming
/// `LDEM_4.IMG` (a bare image) in `dir`. Returns the two files' sizes.
fn detached_ldem(dir: &Path) -> (u64, u64) {
    detached_ldem_offset(dir, 0.0)
}

/// As [`detached_ldem`], the values stored with `OFFSET = offset_m`.
fn detached_ldem_offset(dir: &Path, offset_m: f64) -> (u64, u64) {
    let (w, h) = (180usize, 90usize);
    let label = format!(
        "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = {}\r\n\
         ^IMAGE = \"LDEM_4.IMG\"\r\nTARGET_NAME = MOON\r\nOBJECT = IMAGE\r\n LINES = {h}\r\n\
         LINE_SAMPLES = {w}\r\n SAMPLE_TYPE = LSB_INTEGER\r\n SAMPLE_BITS = 16\r\n\
         SCALING_FACTOR = 0.5\r\n OFFSET = {offset_m}\r\nEND_OBJECT = IMAGE\r\n\
         OBJECT = IMAGE_MAP_PROJECTION\r\n MAP_PROJECTION_TYPE = \"SIMPLE CYLINDRICAL\"\r\n\
         CENTER_LATITUDE = 0\r\n CENTER_LONGITUDE = 180\r\n MAP_RESOLUTION = 0.5 <PIX/DEG>\r\n\
         LINE_PROJECTION_OFFSET = 44.5\r\n SAMPLE_PROJECTION_OFFSET = 89.5\r\n\
         END_OBJECT = IMAGE_MAP_PROJECTION\r\nEND\r\n",
        2 * w
    );
    let mut image = Vec::new();
    for r in 0..h {
        for c in 0..w {
            image.extend_from_slice(&(((r * 7 + c * 3) % 200) as i16).to_le_bytes());
        }
    }
    std::fs::write(dir.join("LDEM_4.LBL"), &label).unwrap();
    std::fs::write(dir.join("LDEM_4.IMG"), &image).unwrap();
    (label.len() as u64, image.len() as u64)
}

#[test]
fn a_pds3_image_by_its_bare_name_finds_its_label_and_sizes_add_up() {
    let dir = tempfile::tempdir().unwrap();
    let (label_bytes, image_bytes) = detached_ldem(dir.path());
    let info = |name: &str| {
        axel()
            .current_dir(dir.path())
            .args([
                "terrain",
                "info",
                "--json",
                "--window",
                "-180,-90,180,-80",
                name,
            ])
            .output()
            .unwrap()
    };
    // The bare relative name (before: "no .lbl beside it", while ./LDEM_4.IMG worked).
    let bare = json(&info("LDEM_4.IMG"));
    let dotted = json(&info("./LDEM_4.IMG"));
    assert_eq!(bare["dem"], dotted["dem"]);
    // Read through the label: both files count (before: "read 64550 of 1190 bytes", the
    // label's size alone).
    let via_label = json(&info("LDEM_4.LBL"));
    let s = &via_label["source"];
    assert_eq!(s["file_bytes"], label_bytes + image_bytes, "{s}");
    assert!(
        s["bytes_read"].as_u64().unwrap() <= s["file_bytes"].as_u64().unwrap(),
        "{s}"
    );
}

#[test]
fn a_window_off_the_dem_names_the_window_and_the_dems_extent() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.tif");
    synth(&a, "1");
    let out = axel()
        .args(["terrain", "info", "--json", "--window", "5000,0,6000,100"])
        .arg(&a)
        .output()
        .unwrap();
    let e = json_error(&out);
    let cause = e["causes"][0].as_str().unwrap();
    // The wall's map extent: easting 0..300, northing -1600..0, cell edges half a metre out
    // (before: "invalid parameter window = 5000").
    assert!(cause.contains("5000,0,6000,100"), "{cause}");
    assert!(
        cause.contains("x -0.5 .. 299.5, y -1599.5 .. 0.5"),
        "{cause}"
    );
}

#[test]
fn lola_radii_become_heights_above_the_reference_sphere() {
    let dir = tempfile::tempdir().unwrap();
    detached_ldem_offset(dir.path(), 1_737_400.0);
    let info = json(
        &axel()
            .current_dir(dir.path())
            .args([
                "terrain",
                "info",
                "--json",
                "--window",
                "-180,-90,180,-80",
                "LDEM_4.LBL",
            ])
            .output()
            .unwrap(),
    );
    // The stored values are 0 .. 199 × 0.5 m: heights 0 .. 99.5 m above the 1737.4 km sphere
    // (before: 1737400 .. 1737499.5, radii). Bilinear resampling stays within the samples.
    let (lo, hi) = (
        info["dem"]["min_height_m"].as_f64().unwrap(),
        info["dem"]["max_height_m"].as_f64().unwrap(),
    );
    assert!(lo >= 0.0 && hi <= 99.5 && hi > lo, "{lo} .. {hi}");
    assert_eq!(
        info["source"]["geographic"]["height_datum_m"], 1_737_400.0,
        "{info}"
    );
}

#[test]
fn json_alone_writes_no_files() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(
        &axel()
            .arg("plan")
            .args(SMALL)
            .args(ENDS)
            .args(["--json", "--quiet"])
            .current_dir(dir.path())
            .output()
            .unwrap(),
    );
    assert_eq!(v["feasible"], true);
    assert_eq!(v["files"], serde_json::json!([]), "{v}");
    // Before: ./axel-out written silently.
    assert!(!dir.path().join("axel-out").exists());
}

#[test]
fn summaries_state_rover_gravity_and_map_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.tif");
    synth(&a, "1");
    // The wall's map frame is north-up: easting = x, northing = -y.
    let out = axel()
        .arg("plan")
        .arg("--dem")
        .arg(&a)
        .args([
            "--anchor-map",
            "150,-1100",
            "--goal-map",
            "140,-1500",
            "--quiet",
            "--out",
        ])
        .arg(dir.path().join("p"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("in map coordinates (150.000, -1100.000) -> (140.000, -1500.000)"),
        "{text}"
    );
    assert!(
        text.contains("rover axel2 under gravity 1.625 m/s^2"),
        "{text}"
    );
    // `simulate` states its gravity (the preset's, Earth's) beside the rover.
    let csv = dir.path().join("t.csv");
    let v = json(
        &axel()
            .args(["simulate", "--seconds", "0.05", "--json", "--out"])
            .arg(&csv)
            .output()
            .unwrap(),
    );
    assert_eq!(v["rover"], "axel1");
    assert!(
        (v["gravity_m_s2"].as_f64().unwrap() - 9.80665).abs() < 1e-12,
        "{v}"
    );
}

#[test]
fn a_global_mosaic_is_described_not_refused() {
    let dir = tempfile::tempdir().unwrap();
    detached_ldem_offset(dir.path(), 1_737_400.0);
    // No --window (before: "window_deg = 360 ... too large", exit 1).
    let v = json(
        &axel()
            .current_dir(dir.path())
            .args(["terrain", "info", "--json", "LDEM_4.IMG"])
            .output()
            .unwrap(),
    );
    assert_eq!(v["global"], true, "{v}");
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(180), Some(90))
    );
    assert_eq!(
        v["bounds_deg"],
        serde_json::json!([0.0, -90.0, 360.0, 90.0]),
        "{v}"
    );
    assert_eq!(v["body"]["height_datum_m"], 1_737_400.0);
    assert!(v["note"].as_str().unwrap().contains("--window"), "{v}");
}
