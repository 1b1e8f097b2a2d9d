//! `axel campaign` end to end on a 20° plane with a wide block (an ESRI grid): four targets,
//! two below each side of the block, from two candidate anchors, no retreat along the laid
//! tether — the tether round one side's lower corner meets the other side's targets almost
//! horizontally, beyond any controllable angle, so one rappel cannot serve both sides.
//!
//! Independent checks: every rappel of campaign.json re-checked by `check_mission` on a
//! planner built here from the same file; the number of rappels equals the smallest cover
//! found by brute force (every subset of the targets from every anchor planned as a mission
//! of its own, a subset servable when its mission visits all of it, then the fewest servable
//! subsets covering every target); the boundary's reasons; the provenance's DEM hash against
//! the file's own; exit codes 0 / 4 / 3 and bad arguments (2).

mod common;

use common::{axel, json};
use std::path::{Path, PathBuf};

use axel_plan::mission::Retreat;
use axel_plan::{MissionParams, PlanParams, Planner, check_mission};

const W: usize = 100;
const H: usize = 70;
/// The block: columns 20–80, rows 30–37 (2 m high).
const BLOCK: [usize; 4] = [20, 80, 30, 37];
const ANCHORS: &str = "50,4;30,4";
const TARGETS: [[f64; 2]; 4] = [[10.0, 52.0], [14.0, 60.0], [90.0, 52.0], [86.0, 60.0]];

/// The plane at 20° falling with y (DEM frame: y down the rows), 1 m cells, as ESRI ASCII.
fn plane(dir: &Path) -> PathBuf {
    let t = 20f64.to_radians().tan();
    let mut s = format!("ncols {W}\nnrows {H}\nxllcorner 0\nyllcorner -{H}\ncellsize 1\n");
    for r in 0..H {
        let z = -(r as f64 + 0.5) * t;
        let on =
            |c: usize| (BLOCK[0]..=BLOCK[1]).contains(&c) && (BLOCK[2]..=BLOCK[3]).contains(&r);
        let row: Vec<String> = (0..W)
            .map(|c| format!("{:.4}", z + if on(c) { 2.0 } else { 0.0 }))
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    let p = dir.join("plane.asc");
    std::fs::write(&p, s).unwrap();
    p
}

fn goals(t: &[[f64; 2]]) -> String {
    t.iter()
        .map(|p| format!("{},{}", p[0], p[1]))
        .collect::<Vec<_>>()
        .join(";")
}

fn campaign(dem: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    axel()
        .arg("campaign")
        .arg("--dem")
        .arg(dem)
        .args(extra)
        .args(["--json", "--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

fn no_retreat() -> MissionParams {
    MissionParams {
        retreat: Retreat::Never,
        ..MissionParams::default()
    }
}

/// The fewest subsets of `0..n` among `servable` (bit sets) whose union is every target.
fn smallest_cover(n: usize, servable: &[u32]) -> Option<usize> {
    let all = (1_u32 << n) - 1;
    (1..=n).find(|&k| {
        // Every k-combination of the servable sets (k ≤ n ≤ 4: few).
        fn pick(sets: &[u32], k: usize, acc: u32, all: u32) -> bool {
            if k == 0 {
                return acc == all;
            }
            (0..sets.len()).any(|i| pick(&sets[i + 1..], k - 1, acc | sets[i], all))
        }
        pick(servable, k, 0, all)
    })
}

#[test]
fn a_campaign_takes_the_fewest_rappels_and_each_passes_its_re_check() {
    let dir = tempfile::tempdir().unwrap();
    let dem_path = plane(dir.path());
    let out = campaign(
        &dem_path,
        &dir.path().join("c"),
        &[
            "--anchors",
            ANCHORS,
            "--goals",
            &goals(&TARGETS),
            "--no-retreat",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = json(&out);
    assert_eq!(report["served"], 4, "{report}");
    let text = std::fs::read_to_string(dir.path().join("c/campaign.json")).unwrap();
    let c: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rappels = c["rappels"].as_array().unwrap();

    // The independent re-check of every rappel, on a planner of our own.
    let dem = axel_terrain::load_dem(&dem_path, &axel_terrain::LoadOptions::default())
        .unwrap()
        .dem;
    let planner = Planner::new(&dem, PlanParams::default()).unwrap();
    let mut served = Vec::new();
    for (k, r) in rappels.iter().enumerate() {
        let m: axel_plan::Mission = serde_json::from_value(r["mission"].clone()).unwrap();
        let check = check_mission(&planner, &m).unwrap();
        assert!(
            check.problems.is_empty(),
            "rappel {k}: {:?}",
            check.problems
        );
        assert_eq!(check.legs_checked, m.legs.len());
        // Its targets are its mission's visits, mapped back to the campaign's indices.
        let offered: Vec<usize> = serde_json::from_value(r["offered"].clone()).unwrap();
        let targets: Vec<usize> = serde_json::from_value(r["targets"].clone()).unwrap();
        assert_eq!(
            targets,
            m.order.iter().map(|&j| offered[j]).collect::<Vec<_>>()
        );
        let a: [f64; 2] = serde_json::from_value(r["anchor"].clone()).unwrap();
        assert_eq!(m.anchor, a);
        served.extend(targets);
    }
    served.sort_unstable();
    assert_eq!(served, vec![0, 1, 2, 3], "each target once");

    // Brute force: every subset from every anchor, its own mission.
    let anchors = [[50.0, 4.0], [30.0, 4.0]];
    let mut servable = Vec::new();
    for set in 1_u32..16 {
        let t: Vec<[f64; 2]> = (0..4)
            .filter(|&j| set & (1 << j) != 0)
            .map(|j| TARGETS[j])
            .collect();
        if anchors.iter().any(|&a| {
            planner
                .mission(a, &t, &no_retreat())
                .unwrap()
                .totals
                .visited
                == t.len()
        }) {
            servable.push(set);
        }
    }
    let fewest = smallest_cover(4, &servable).expect("every target servable alone");
    assert_eq!(rappels.len(), fewest, "servable subsets {servable:?}");
    // The case is one where grouping matters: more than one rappel, fewer than one each.
    assert!(fewest > 1 && fewest < 4, "{servable:?}");

    // The boundary after the first rappel: the targets it left, each with its reason from
    // that rappel's anchor — not reachable even alone (a plan from that anchor fails), or
    // reachable alone but not after the targets it visited (a plan succeeds).
    let b = &c["boundaries"][0];
    assert_eq!(b["after_rappel"], 0, "{c}");
    let a0: [f64; 2] = serde_json::from_value(rappels[0]["anchor"].clone()).unwrap();
    let left = b["left"].as_array().unwrap();
    assert!(!left.is_empty(), "{c}");
    for u in left {
        let j = u["target"].as_u64().unwrap() as usize;
        let alone = planner.plan(a0, TARGETS[j]);
        match u["reason"]["kind"].as_str().unwrap() {
            "not_after" => assert!(alone.is_ok(), "{u}"),
            "not_alone" => assert!(alone.is_err(), "{u}"),
            other => panic!("{other}: {u}"),
        }
        assert!(!u["message"].as_str().unwrap().is_empty(), "{u}");
    }
    assert!(c["unreachable"].as_array().unwrap().is_empty());

    // Provenance as plan.json's: the DEM file's size and SHA-256, the options, the rover.
    let p = &c["provenance"];
    let (bytes, sha) = axel_plan::file_sha256(&dem_path).unwrap();
    assert_eq!(p["dem"]["file_sha256"], sha.as_str());
    assert_eq!(p["dem"]["file_bytes"], bytes);
    assert_eq!(p["dem"]["path"], dem_path.display().to_string());
    assert_eq!(p["made_by"], "axel campaign");
    assert_eq!(
        p["program"],
        format!("axel {}", env!("CARGO_PKG_VERSION")).as_str()
    );
    let params = PlanParams::default();
    assert_eq!(p["gravity_m_s2"], params.rover.gravity);
    assert_eq!(p["params"]["tether_length_m"], params.tether_length_m);
}

#[test]
fn exit_codes_say_how_much_was_served() {
    let dir = tempfile::tempdir().unwrap();
    let dem_path = plane(dir.path());
    // A target inside the block (the rover cannot stand on it): 4, the rest served.
    let mut t = TARGETS[..2].to_vec();
    t.push([50.0, 33.0]);
    let out = campaign(
        &dem_path,
        &dir.path().join("a"),
        &["--anchor", "50,4", "--goals", &goals(&t)],
    );
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("2 of 3 targets served"), "{e}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("a/campaign.json")).unwrap())
            .unwrap();
    let u = c["unreachable"].as_array().unwrap();
    assert_eq!(u.len(), 1, "{c}");
    assert_eq!(u[0]["target"], 2);
    // Only that target: 3.
    let out = campaign(
        &dem_path,
        &dir.path().join("b"),
        &["--anchor", "50,4", "--goals", "50,33"],
    );
    assert_eq!(out.status.code(), Some(3));
    // An anchor off the DEM: an error naming it (1).
    let out = campaign(
        &dem_path,
        &dir.path().join("d"),
        &["--anchors", "50,4;500,4", "--goals", "10,52"],
    );
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("candidate anchor 1"), "{e}");
    // Bad arguments (2): --anchors beside --anchor, anchors that are not points.
    for bad in [
        &["--anchors", "50,4", "--anchor", "50,4", "--goals", "10,52"][..],
        &["--anchors", "50;4", "--goals", "10,52"][..],
    ] {
        let out = campaign(&dem_path, &dir.path().join("e"), bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn the_readme_campaign_names_its_boundaries_in_the_campaigns_indices() {
    // The README's example on the embedded wall: the first rappel (from 550,1100) leaves
    // two targets, the second (450,1100) is planned over those two only, so its mission's
    // own indices are not the campaign's; every boundary must name the targets in the
    // campaign's indices, "not after" the targets of the rappel it follows.
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("campaign")
        .args(["--anchors", "550,1100;450,1100"])
        .args([
            "--goals",
            "544,1397;600,1250;500,1500;560,1650;620,1450;420,1300",
        ])
        .args(["--no-retreat", "--json", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let report = json(&out);
    assert_eq!(report["served"], 6, "{report}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("campaign.json")).unwrap())
            .unwrap();
    let rappels = c["rappels"].as_array().unwrap();
    let boundaries = c["boundaries"].as_array().unwrap();
    assert!(
        boundaries.iter().any(|b| b["after_rappel"] != 0),
        "the case needs a boundary after a later rappel: {c}"
    );
    for b in boundaries {
        let k = b["after_rappel"].as_u64().unwrap() as usize;
        let served: Vec<u64> = serde_json::from_value(rappels[k]["targets"].clone()).unwrap();
        for u in b["left"].as_array().unwrap() {
            let j = u["target"].as_u64().unwrap();
            assert!(!served.contains(&j), "{u}");
            // Served by a later rappel (every target is served here).
            assert!(
                rappels[k + 1..].iter().any(|r| r["targets"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|t| t.as_u64() == Some(j))),
                "{u}"
            );
            if u["reason"]["kind"] == "not_after" {
                let after: Vec<u64> = serde_json::from_value(u["reason"]["after"].clone()).unwrap();
                assert_eq!(after, served, "rappel {k}: {u}");
                assert!(
                    u["message"]
                        .as_str()
                        .unwrap()
                        .contains(&format!("not after targets {served:?}")),
                    "{u}"
                );
            }
        }
    }
}

#[test]
fn targets_named_in_a_geojson_file_are_named_in_the_report_and_the_file() {
    // The four targets as a GIS writes them (map coordinates: easting x, northing −y on this
    // grid), named; the --json report and campaign.json carry the names by target index, and
    // each rappel's mission the names of the targets it was offered.
    let dir = tempfile::tempdir().unwrap();
    let dem_path = plane(dir.path());
    let names = ["west upper", "west lower", "east upper", "east lower"];
    let features: Vec<serde_json::Value> = TARGETS
        .iter()
        .zip(names)
        .map(|(t, name)| {
            serde_json::json!({"type": "Feature", "properties": {"name": name},
                "geometry": {"type": "Point", "coordinates": [t[0], -t[1]]}})
        })
        .collect();
    let file = dir.path().join("targets.geojson");
    std::fs::write(
        &file,
        serde_json::json!({"type": "FeatureCollection", "features": features}).to_string(),
    )
    .unwrap();
    let out = campaign(
        &dem_path,
        &dir.path().join("n"),
        &[
            "--anchors",
            ANCHORS,
            "--goals-map",
            file.to_str().unwrap(),
            "--no-retreat",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = json(&out);
    assert_eq!(report["targets"], serde_json::json!(TARGETS), "{report}");
    assert_eq!(report["target_names"], serde_json::json!(names), "{report}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("n/campaign.json")).unwrap())
            .unwrap();
    assert_eq!(c["target_names"], serde_json::json!(names));
    for r in c["rappels"].as_array().unwrap() {
        let offered: Vec<&str> = r["offered"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| names[j.as_u64().unwrap() as usize])
            .collect();
        assert_eq!(
            r["mission"]["target_names"],
            serde_json::json!(offered),
            "{r}"
        );
    }
}
