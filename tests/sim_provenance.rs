//! Simulations say what made them (issue 23): `axel simulate` and `axel hw sim` (a session,
//! `--plan`, `--mission`) carry a `provenance` block in their JSON reports, in plan.json's
//! style — the program and its version, the command, the rover and its gravity, every option
//! — with, when a plan or a mission is followed, that file's path, size and SHA-256 (checked
//! against coreutils' `sha256sum`) and the provenance it carries; and their MCAP recordings
//! (`simulate --out *.mcap`, `hw sim --record`) hold the same block in a metadata record
//! `axel.provenance`, read back here with the `mcap` crate.

mod common;

use std::path::{Path, PathBuf};

use common::{axel, json};

/// The provenance block of a JSON report, with its headline fields checked.
fn provenance(
    v: &serde_json::Value,
    made_by: &str,
    rover: &str,
    gravity: f64,
) -> serde_json::Value {
    let p = v["provenance"].clone();
    assert_eq!(
        p["program"],
        format!("axel {}", env!("CARGO_PKG_VERSION")),
        "{p}"
    );
    assert_eq!(p["made_by"], made_by, "{p}");
    assert_eq!(p["rover"], rover, "{p}");
    // The gravity is the rover description's own, written as a number, not recomputed.
    assert_eq!(p["gravity_m_s2"].as_f64(), Some(gravity), "{p}");
    assert_eq!(
        p["rover_description"]["gravity"].as_f64(),
        Some(gravity),
        "{p}"
    );
    assert!(p["options"].is_object(), "{p}");
    p
}

/// The `axel.provenance` metadata record of the MCAP at `path`, read with the mcap crate's
/// summary index.
fn mcap_provenance(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .expect("an MCAP with a summary")
        .expect("a summary");
    let records: Vec<mcap::records::Metadata> = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .filter(|m| m.name == "axel.provenance")
        .collect();
    assert_eq!(
        records.len(),
        1,
        "one axel.provenance record in {}",
        path.display()
    );
    let m = &records[0].metadata;
    let p: serde_json::Value =
        serde_json::from_str(&m["provenance"]).expect("the provenance as JSON");
    assert_eq!(m["program"], p["program"].as_str().unwrap());
    assert_eq!(m["rover"], p["rover"].as_str().unwrap());
    assert_eq!(
        m["gravity_m_s2"].parse::<f64>().unwrap(),
        p["gravity_m_s2"].as_f64().unwrap()
    );
    p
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

#[test]
fn simulate_reports_and_records_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("traj.mcap");
    let out = axel()
        .args([
            "simulate",
            "--preset",
            "axel2",
            "--seconds",
            "0.2",
            "--gravity-m-s2",
            "1.625",
        ])
        .args(["--slope-deg", "25", "--json", "--quiet", "--out"])
        .arg(&mcap)
        .output()
        .unwrap();
    let v = json(&out);
    let p = provenance(&v, "axel simulate", "axel2", 1.625);
    let o = &p["options"];
    assert_eq!(o["seconds"].as_f64(), Some(0.2), "{o}");
    assert_eq!(o["slope_deg"].as_f64(), Some(25.0), "{o}");
    assert_eq!(
        o["dt"].as_f64(),
        Some(1e-3),
        "the default, recorded too: {o}"
    );
    assert_eq!(o["preset"], "axel2", "{o}");
    assert_eq!(
        mcap_provenance(&mcap),
        p,
        "the MCAP's block is the report's"
    );
}

#[test]
fn a_hw_sim_session_reports_and_records_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("run.mcap");
    let out = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "0.5",
            "--speed",
            "0.05",
            "--json",
            "--quiet",
        ])
        .arg("--record")
        .arg(&mcap)
        .output()
        .unwrap();
    let v = json(&out);
    // The session's plant: Axel 2 under Earth gravity (axel-dyn's preset).
    let g = axel_dyn_axel2_gravity();
    let p = provenance(&v, "axel hw sim", "axel2", g);
    assert_eq!(p["options"]["speed"].as_f64(), Some(0.05), "{p}");
    assert_eq!(p["options"]["seconds"].as_f64(), Some(0.5), "{p}");
    assert!(p["followed"].is_null(), "{p}");
    assert_eq!(mcap_provenance(&mcap), p);
}

/// Earth's standard gravity, the Axel 2 preset's (axel-dyn's EARTH_GRAVITY: the presets are
/// described under Earth's gravity, where the thesis measured them).
fn axel_dyn_axel2_gravity() -> f64 {
    9.80665
}

/// A 30° plane falling with y, 40 × 45 cells of 1 m (an ESRI grid), as tests/cli_hw_mission.rs.
fn plane(dir: &Path) -> PathBuf {
    let t = 30f64.to_radians().tan();
    let (w, h) = (40, 45);
    let mut s = format!("ncols {w}\nnrows {h}\nxllcorner 0\nyllcorner -{h}\ncellsize 1\n");
    for r in 0..h {
        let z = -(f64::from(r) + 0.5) * t;
        let row: Vec<String> = (0..w).map(|_| format!("{z:.4}")).collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    let p = dir.join("plane.asc");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn following_a_plan_or_a_mission_carries_its_file_and_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let dem = plane(dir.path());
    let out = axel()
        .arg("plan")
        .arg("--dem")
        .arg(&dem)
        .args([
            "--anchor", "20,3", "--goal", "20,14", "--json", "--quiet", "--out",
        ])
        .arg(dir.path().join("p"))
        .output()
        .unwrap();
    json(&out);
    let plan_path = dir.path().join("p/plan.json");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    let plan_gravity = plan["provenance"]["gravity_m_s2"].as_f64().unwrap();
    let out = axel()
        .args([
            "hw",
            "sim",
            "--plan-count",
            "1",
            "--plan-speed-m-s",
            "0.3",
            "--json",
        ])
        .arg("--plan")
        .arg(&plan_path)
        .output()
        .unwrap();
    let v = json(&out);
    let rover = plan["provenance"]["rover"].as_str().unwrap();
    let p = provenance(&v, "axel hw sim --plan", rover, plan_gravity);
    let f = &p["followed"];
    assert_eq!(f["path"], plan_path.display().to_string(), "{f}");
    assert_eq!(f["file_sha256"], sha256sum(&plan_path), "{f}");
    assert_eq!(
        f["file_bytes"].as_u64(),
        Some(std::fs::metadata(&plan_path).unwrap().len())
    );
    assert_eq!(
        f["provenance"], plan["provenance"],
        "the plan's own provenance"
    );
    assert_eq!(
        p["options"]["follow"]["plan_count"].as_u64(),
        Some(1),
        "{p}"
    );
    assert_eq!(p["options"]["follow"]["leg"], "descent", "{p}");

    let out = axel()
        .arg("mission")
        .arg("--dem")
        .arg(&dem)
        .args([
            "--anchor", "20,3", "--goals", "20,14", "--json", "--quiet", "--out",
        ])
        .arg(dir.path().join("m"))
        .output()
        .unwrap();
    json(&out);
    let mission_path = dir.path().join("m/mission.json");
    let mission: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&mission_path).unwrap()).unwrap();
    let out = axel()
        .args([
            "hw",
            "sim",
            "--plan-speed-m-s",
            "0.3",
            "--json",
            "--mission",
        ])
        .arg(&mission_path)
        .output()
        .unwrap();
    let v = json(&out);
    let p = &v["provenance"];
    assert_eq!(p["made_by"], "axel hw sim --mission", "{p}");
    assert_eq!(
        p["followed"]["file_sha256"],
        sha256sum(&mission_path),
        "{p}"
    );
    assert_eq!(
        p["followed"]["provenance"],
        mission
            .get("provenance")
            .cloned()
            .unwrap_or(serde_json::Value::Null),
        "the mission's own provenance (or null where it has none)"
    );
    // The plant's gravity: the mission's rover where its provenance gives one, else the
    // planner's default rover, Axel 2 on the Moon (axel-dyn's MOON_GRAVITY).
    let g = mission["provenance"]["gravity_m_s2"]
        .as_f64()
        .unwrap_or(1.625);
    assert_eq!(p["gravity_m_s2"].as_f64(), Some(g), "{p}");
}
