//! `axel hw sim --mission` end to end: a two-target mission planned by `axel mission` on a
//! plain 30° plane (an ESRI grid) and followed on one simulated rover — every target reached,
//! the measured tension on arrival within the tension loop's band of the plan's, the tether
//! out the plan's less the arm, the rover back at the ascent's end by a₀; a target not reached
//! in the time given fails naming it and its leg (exit 1); a damaged mission.json is refused.

mod common;

use common::{axel, json};
use std::path::{Path, PathBuf};

/// A 30° plane falling with y (DEM frame: y down the rows), 40 × 45 cells of 1 m: y from 0
/// at the top row to 45; with `block`, a 2 m block over columns 16–21, rows 11–13 (a tether
/// from the anchor at (20, 3) to a target below its right side wraps its corner).
fn plane(dir: &Path, block: bool) -> PathBuf {
    let t = 30f64.to_radians().tan();
    let (w, h) = (40, 45);
    let mut s = format!("ncols {w}\nnrows {h}\nxllcorner 0\nyllcorner -{h}\ncellsize 1\n");
    for r in 0..h {
        let z = -(f64::from(r) + 0.5) * t;
        let on_block = |c: i32| block && (16..=21).contains(&c) && (11..=13).contains(&r);
        let row: Vec<String> = (0..w)
            .map(|c| format!("{:.4}", z + if on_block(c) { 2.0 } else { 0.0 }))
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    let p = dir.join("plane.asc");
    std::fs::write(&p, s).unwrap();
    p
}

/// `axel mission` on the plane: the anchor near the top, a target 11 m below it and one 10 m
/// further down and 4 m across (two short legs, both continuing the laid tether). Returns
/// mission.json's path.
fn plan_mission(dir: &Path) -> PathBuf {
    plan_on(dir, false, "20,14;24,24")
}

/// `axel mission` from (20, 3) to `goals` on the plane (`block`: with the block).
fn plan_on(dir: &Path, block: bool, goals: &str) -> PathBuf {
    let out = axel()
        .arg("mission")
        .arg("--dem")
        .arg(plane(dir, block))
        .args(["--anchor", "20,3", "--goals", goals])
        .args(["--json", "--quiet", "--out"])
        .arg(dir.join("m"))
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["visited"], 2, "{v}");
    dir.join("m/mission.json")
}

fn sim(mission: &Path, extra: &[&str]) -> std::process::Output {
    axel()
        .args(["hw", "sim", "--json", "--plan-speed-m-s", "0.3"])
        .args(extra)
        .arg("--mission")
        .arg(mission)
        .output()
        .unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The band the measured tension keeps around a prediction `t` \[N\] for a rover of mass `m`
/// \[kg\] (as crates/axel-hw/tests/plan_tension.rs argues it): the tension loop's ±15 % (at
/// least 2 N, the load cell's noise and the loop's dead band), plus `m · ACCEL_MAX.0`, what the
/// tether takes up of the rover's braking into the target before the spool catches up.
fn band_n(t: f64, m: f64) -> f64 {
    (0.15 * t).max(2.0) + m * axel_hw::executor::ACCEL_MAX.0
}

#[test]
fn sim_follows_a_whole_mission_and_reports_per_target() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_mission(dir.path());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let v = json(&sim(&path, &[]));
    assert_eq!(v["completed"], true, "{v}");
    assert!(v["events"].as_array().unwrap().is_empty(), "{v}");
    let rover = axel_plan::PlanParams::default().rover;
    let arm = axel_hw::config::RoverConfig::axel2().caster_length_m;
    let targets = v["targets"].as_array().unwrap();
    let visits = m["visits"].as_array().unwrap();
    assert_eq!(targets.len(), visits.len(), "{v}");
    let mut last_arrival = 0.0;
    for (t, visit) in targets.iter().zip(visits) {
        assert_eq!(t["reached"], true, "{t}");
        assert_eq!(t["target"], visit["target"], "visit order: {t} {visit}");
        assert!(f(&t["arrival_s"]) > last_arrival, "arrivals in order: {t}");
        last_arrival = f(&t["arrival_s"]);
        // The prediction compared is the mission's arrival tension at that target.
        let predicted = f(&visit["arrival_tension_n"]);
        assert!(
            (f(&t["predicted_n"]) - predicted).abs() < 1e-9,
            "{t} {visit}"
        );
        let err = (f(&t["measured_n"]) - predicted).abs();
        assert!(
            err <= band_n(predicted, rover.total_mass()),
            "{t}: |measured − predicted| = {err} N"
        );
        // The plant's tether ends at the arm's tip, the plan's at the rover: the plan's less
        // the arm, within the arrival disc (0.02 m), the tether's stretch (≈ 40 N × 25 m /
        // 4e5 N = 2.5 mm) and the arm's being off the tether's line by a few degrees
        // (0.8 m × (1 − cos 10°) = 12 mm).
        let want = f(&visit["tether_length_m"]) - arm;
        assert!(
            (f(&t["tether_out_m"]) - want).abs() < 0.05,
            "{t}: tether out, want {want} m"
        );
    }
    // Back home: the ascent followed to its last waypoint on at least 3 m of tether (the
    // next is a₀ itself, where the rover docks rather than drives); the rover ends there,
    // as far from a₀ as the plan's tether there, within the arrival disc and the anchor's
    // sitting at axle height (the plan's tether is 3-D, on the plane the same).
    let ascent = m["ascent"].as_array().unwrap();
    let end = ascent
        .iter()
        .rposition(|w| f(&w["tether_length_m"]) >= 3.0)
        .unwrap();
    assert!(
        ascent[end + 1..]
            .iter()
            .all(|w| f(&w["tether_length_m"]) < 3.0)
    );
    let home = f(&ascent[end]["tether_length_m"]);
    assert!(
        (f(&v["end_from_anchor_m"]) - home).abs() < 0.05,
        "end {} m from a0, the ascent's end {home} m",
        v["end_from_anchor_m"]
    );
    // Every waypoint of every segment reached, the tour's indices in order.
    let mut next = 0;
    for s in v["segments"].as_array().unwrap() {
        for w in s["waypoints"].as_array().unwrap() {
            assert_eq!(w["reached"], true, "{w}");
            assert_eq!(w["index"].as_u64().unwrap(), next, "{w}");
            next += 1;
        }
    }
    // Too little time per waypoint: the first target is not reached, named with its leg.
    let out = sim(&path, &["--seconds", "1"]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("target 0 (leg 0) was not reached"), "{e}");
}

#[test]
fn the_wrap_of_one_leg_is_held_into_the_next_and_unwrapped_on_the_way_home() {
    // Two targets below the block's right side, (24, 20) and (25, 30): the tether from the
    // anchor wraps the block's corner (24, 11) on the way down to the deeper one, first, and
    // the second leg comes back up in the same class, so the plant must still hold that wrap
    // at the second target; the ascent home unwinds it.
    let dir = tempfile::tempdir().unwrap();
    let path = plan_on(dir.path(), true, "24,20;25,30");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let visits = m["visits"].as_array().unwrap();
    assert!(visits.iter().all(|v| v["wraps"] == 1), "{visits:?}");
    let v = json(&sim(&path, &[]));
    assert_eq!(v["completed"], true, "{v}");
    let rover = axel_plan::PlanParams::default().rover;
    let targets = v["targets"].as_array().unwrap();
    assert_eq!(targets.len(), 2, "{v}");
    for (t, visit) in targets.iter().zip(visits) {
        assert_eq!(t["reached"], true, "{t}");
        assert_eq!(t["wraps"], visit["wraps"], "the plant's wraps there: {t}");
        let predicted = f(&visit["arrival_tension_n"]);
        let err = (f(&t["measured_n"]) - predicted).abs();
        assert!(err <= band_n(predicted, rover.total_mass()), "{t}: {err} N");
    }
    // At the second target (the leg's last waypoint) the tether pulls from the wrap, not a0;
    // at the end of the ascent home, from a0 again.
    let segments = v["segments"].as_array().unwrap();
    let at_second = segments[1]["waypoints"].as_array().unwrap().last().unwrap();
    let a = &at_second["anchor_in_slope_m"];
    assert!(f(&a[0]).hypot(f(&a[1])) > 1.0, "{at_second}");
    assert_eq!(segments.last().unwrap()["kind"], "ascent_home");
    let home = segments.last().unwrap()["waypoints"]
        .as_array()
        .unwrap()
        .last()
        .unwrap();
    let a = &home["anchor_in_slope_m"];
    assert!(f(&a[0]).hypot(f(&a[1])) < 1e-9, "{home}");
}

#[test]
fn a_damaged_mission_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_mission(dir.path());
    let text = std::fs::read_to_string(&path).unwrap();
    // Cut short: not JSON any more.
    let cut = dir.path().join("cut.json");
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    let out = sim(&cut, &[]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("cut.json is not a mission.json of `axel mission`"),
        "{e}"
    );
    // The second leg's descent moved 5 m across: it no longer starts where the first ends.
    let mut m: serde_json::Value = serde_json::from_str(&text).unwrap();
    for w in m["legs"][1]["plan"]["descent"].as_array_mut().unwrap() {
        let x = f(&w["point"][0]);
        w["point"][0] = serde_json::json!(x + 5.0);
    }
    let moved = dir.path().join("moved.json");
    std::fs::write(&moved, m.to_string()).unwrap();
    let out = sim(&moved, &[]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("leg 1's descent starts at"), "{e}");
    // Not a mission at all (a plan's keys missing).
    let other = dir.path().join("other.json");
    std::fs::write(&other, r#"{"anchor": [0, 0]}"#).unwrap();
    let out = sim(&other, &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("is not a mission.json"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // --mission and --plan together: refused by clap (exit 2).
    let out = axel()
        .args(["hw", "sim", "--plan"])
        .arg(&path)
        .arg("--mission")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
