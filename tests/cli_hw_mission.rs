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
/// (`slope_deg` 30 for all but the held-wrap tours, which run on 20°, 25° and 30°.)
fn plane_at(dir: &Path, block: bool, slope_deg: f64) -> PathBuf {
    let t = slope_deg.to_radians().tan();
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
    plan_on_at(dir, block, 30.0, goals)
}

/// [`plan_on`] on the plane falling at `slope_deg` ([`plane_at`]).
fn plan_on_at(dir: &Path, block: bool, slope_deg: f64, goals: &str) -> PathBuf {
    let out = axel()
        .arg("mission")
        .arg("--dem")
        .arg(plane_at(dir, block, slope_deg))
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
    // A mission whose targets were named (`axel mission --goals-map` of named features):
    // the table ends each named target's row with its name, the failure names it.
    let mut named = m.clone();
    named["target_names"] = serde_json::json!(["upper ledge", ""]);
    let named_path = dir.path().join("named.json");
    std::fs::write(&named_path, named.to_string()).unwrap();
    let out = axel()
        .args([
            "hw",
            "sim",
            "--plan-speed-m-s",
            "0.3",
            "--seconds",
            "1",
            "--mission",
        ])
        .arg(&named_path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("target 0 \"upper ledge\" (leg 0) was not reached"),
        "{e}"
    );
    let table = String::from_utf8_lossy(&out.stdout);
    let row = table.lines().nth(1).unwrap_or_default();
    assert!(
        row.trim_start().starts_with('0') && row.ends_with("  upper ledge"),
        "{table}"
    );
}

#[test]
fn the_wrap_of_one_leg_is_held_into_the_next_and_unwrapped_on_the_way_home() {
    wrap_held_into_the_next_leg(20.0);
}

/// The largest bearing between heading and tether on a plane of `slope_deg` at the plan's
/// μ (0.3), from the free body by hand (axel-dyn's steering module): sin b = 0.7 μ w_b /
/// ((tan α − μ) L) with Axel 2's L = 0.8 m and w_b = 0.4 m, degrees.
fn steer_bound_deg(slope_deg: f64) -> f64 {
    let mu = 0.3;
    let s = 0.7 * mu * 0.4 / ((slope_deg.to_radians().tan() - mu) * 0.8);
    s.min(1.0).asin().to_degrees()
}

/// Every waypoint of a mission.json (every leg's descent and ascent) has the plane's
/// steering bound and heads within it — by the planner's fields, and from the geometry alone
/// on this plane of `slope_deg` falling with y: a horizontal offset (dx, dy) lies in the slope
/// as across dx, up the fall line −dy / cos α; the heading is the offset to the next
/// waypoint, the tether the offset to the waypoint's anchor (straight on the plane: the block
/// only turns it at its corner, the waypoint's anchor then). Left out: the rover leaving or
/// coming back to a₀ within its docking distance (1.13 m) / sin(bound) of it, where the
/// planner does not apply the bound (its path starts on a cell beside a₀), and repeated
/// points. Tolerance: the planner judges each cell by the tether at its centre (as it judges
/// θ), up to half a cell's diagonal (0.71 m) from the waypoint: the tether turns by at most
/// atan(0.71 / r) between them, `r` the distance to the anchor.
fn assert_steerable(m: &serde_json::Value, slope_deg: f64, bound_deg: f64) {
    let cos_a = slope_deg.to_radians().cos();
    let in_plane = |d: [f64; 2]| d[0].atan2(-d[1] / cos_a);
    let a0 = [f(&m["anchor"][0]), f(&m["anchor"][1])];
    let near_a0 = 1.13 / bound_deg.to_radians().sin();
    for leg in m["legs"].as_array().unwrap() {
        for part in ["descent", "ascent"] {
            let w = leg["plan"][part].as_array().unwrap();
            for (k, p) in w.iter().enumerate() {
                let Some(b) = p["steer_bound_in_plane_deg"].as_f64() else {
                    continue; // docked at a0 or leaving it
                };
                assert!((b - bound_deg).abs() < 0.05, "{b} vs {bound_deg}: {p}");
                assert!(f(&p["steer_bearing_in_plane_deg"]) <= b + 1e-9, "{p}");
                assert!(f(&p["steer_margin_deg"]) >= 0.0, "{p}");
                let xy = |v: &serde_json::Value| [f(&v[0]), f(&v[1])];
                let (here, anchor) = (xy(&p["point"]), xy(&p["anchor_point"]));
                let next = if k + 1 < w.len() {
                    [xy(&w[k + 1]["point"]), here]
                } else {
                    [here, xy(&w[k - 1]["point"])]
                };
                let d = [next[0][0] - next[1][0], next[0][1] - next[1][1]];
                let t = [anchor[0] - here[0], anchor[1] - here[1]];
                let from_a0 = (here[0] - a0[0]).hypot(here[1] - a0[1]);
                if d[0].hypot(d[1]) < 1e-9 || from_a0 < near_a0 {
                    continue;
                }
                let bearing = (in_plane(d) - in_plane(t)).sin().abs().asin().to_degrees();
                let turn = (0.5f64.hypot(0.5) / t[0].hypot(t[1])).atan().to_degrees();
                assert!(
                    bearing <= bound_deg + turn,
                    "{bearing} deg > {bound_deg}: {p}"
                );
            }
        }
    }
}

/// On 30° at the plan's μ 0.3 the rover cannot stand alone (tan 30° = 0.577 > μ) and can
/// steer at most 22.25° off its tether (`steer_bound_deg`). Before the steering bound the
/// planner's descent crossed the slope above the block at about (23.5, 8.5), 29° off the
/// fall line with the heading across it, and on the rover the tether's turning moment beat
/// the wheels' differential grip (a trip at 26 s). Now the planner takes a steerable tour:
/// down along the tether past the block's corner, the wrap held into the second leg.
#[test]
fn on_the_steeper_plane_the_held_wrap_tour_is_planned_within_the_steering_bound() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_on_at(dir.path(), true, 30.0, "24,20;25,30");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert!(
        m["visits"]
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v["wraps"] == 1)
    );
    let bound = steer_bound_deg(30.0);
    assert!((bound - 22.25).abs() < 0.01, "{bound}");
    assert_steerable(&m, 30.0, bound);
}

/// The steerable 30° tour on the rover. It no longer trips for steering at 26 s (before the
/// steering bound). The tour runs down the a0–corner line itself (the radial heading is the
/// steerable one), where the tether wraps the corner early (waypoint 3), leaves it as the
/// rover weaves across the line, and takes it again: the plant keeps the corner it left and
/// wraps it again where the line sweeps back over it (`Plant::check_unwrap`). Before that it
/// waited for the plan's ask at waypoint 5, when the line already ran through the block, and
/// wrapped at once round a point off the line with about a metre of free tether: EA / l =
/// 400 kN/m, the tension spiked to 1.4 kN (36.6 N predicted) and the supervisor tripped at
/// 48.3 s (4.9 kN over the 890 N limit).
#[test]
fn the_wrap_of_one_leg_is_held_on_the_steeper_plane() {
    wrap_held_into_the_next_leg(30.0);
}

/// A steep plane where the physics allows the tour: on 25° the rover still hangs on its
/// tether at the plan's μ 0.3 (tan 25° = 0.466 > μ), so the steering bound applies, but it
/// is asin(0.084 / (0.1663 × 0.8)) = 39.15° and the shortest tour keeps within it (checked); the rover follows it with the
/// wrap held and unwound on the way home.
#[test]
fn the_wrap_of_one_leg_is_held_where_the_steep_plane_lets_the_rover_steer() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_on_at(dir.path(), true, 25.0, "24,20;25,30");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let bound = steer_bound_deg(25.0);
    assert!((bound - 39.15).abs() < 0.01, "{bound}");
    assert!(bound < 90.0);
    assert_steerable(&m, 25.0, bound);
    wrap_held_into_the_next_leg(25.0);
}

/// Two targets below the block's right side, (24, 20) and (25, 30), on the plane at
/// `slope_deg`: the tether from the anchor wraps the block's corner (24, 11) on the way down
/// to the deeper one, first, and the second leg comes back up in the same class, so the
/// plant must still hold that wrap at the second target; the ascent home unwinds it.
fn wrap_held_into_the_next_leg(slope_deg: f64) {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_on_at(dir.path(), true, slope_deg, "24,20;25,30");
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

/// A 20° plane falling with y, 70 × 50 cells of 1 m, with a 2 m block over columns 20–50,
/// rows 20–25: below each of its sides a target, (11, 36) and (59, 36), from the anchor
/// (35, 3) above its middle.
fn wide_block(dir: &Path) -> PathBuf {
    let t = 20f64.to_radians().tan();
    let (w, h) = (70, 50);
    let mut s = format!("ncols {w}\nnrows {h}\nxllcorner 0\nyllcorner -{h}\ncellsize 1\n");
    for r in 0..h {
        let z = -(f64::from(r) + 0.5) * t;
        let on_block = |c: i32| (20..=50).contains(&c) && (20..=25).contains(&r);
        let row: Vec<String> = (0..w)
            .map(|c| format!("{:.4}", z + if on_block(c) { 2.0 } else { 0.0 }))
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    let p = dir.join("wide.asc");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn a_retreat_leg_unwraps_on_the_rover_and_both_sides_are_reached() {
    // Left target first, then the right one, in the order given: the tether laid round the
    // block's left side meets the right target almost across the slope (beyond any
    // controllable angle), so the second leg retreats along the laid tether to above the
    // block, where the tether from a0 is straight again, and goes down the right side.
    // (≈ 140 s in a debug build, 13 s in release: 540 s of tour simulated at 1 ms. The same
    // block scaled to 0.6 or 0.7 of this plane plans the same tour but trips at the second
    // leg's first corner: its 12 m tether, stiffer, goes slack in the turn in place after
    // the retreat's reversal and snaps taut, a loop issue of its own.)
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("mission")
        .arg("--dem")
        .arg(wide_block(dir.path()))
        .args([
            "--anchor",
            "35,3",
            "--goals",
            "11,36;59,36",
            "--order",
            "given",
        ])
        .args(["--json", "--quiet", "--out"])
        .arg(dir.path().join("m"))
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["visited"], 2, "{v}");
    let path = dir.path().join("m/mission.json");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let legs = m["legs"].as_array().unwrap();
    assert_eq!(legs[1]["mode"], "retreat", "{}", v["legs"]);
    let visits = m["visits"].as_array().unwrap();
    assert!(f(&visits[0]["wraps"]) >= 1.0, "{visits:?}");
    // The second leg's descent crosses the slope above the block, passing below a0: the
    // rover heads up to 90° off its tether there. At the plan's tension (the rover hanging
    // on its tether, Eq. 5.1) the tether's yaw couple on the arm took the wheels' whole grip
    // (0.91 of it on 20°), the rover slipped and turned towards its tether, and the tension
    // reached 67 N, tripping the anchor's margin; the executor caps the couple
    // (`executor::follow::OFF_TETHER_COUPLE`). No trip, no event.
    let r = json(&sim(&path, &[]));
    assert_eq!(r["completed"], true, "{r}");
    assert!(
        r["events"].as_array().unwrap().is_empty(),
        "{}",
        r["events"]
    );
    let segments = r["segments"].as_array().unwrap();
    let kinds: Vec<&str> = segments
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["descent", "retreat", "descent", "ascent_home"],
        "{r}"
    );
    // At the left target the plant's tether holds the left side's wrap(s); at the retreat's
    // end (above the block) none: the retreat's unwrap happened on the rover, and the tether
    // pulls from a0 again.
    let wraps = |s: &serde_json::Value| s["wraps_at_end"].as_array().unwrap().len();
    assert_eq!(
        wraps(&segments[0]) as f64,
        f(&visits[0]["wraps"]),
        "{}",
        segments[0]["wraps_at_end"]
    );
    assert_eq!(wraps(&segments[1]), 0, "{}", segments[1]["wraps_at_end"]);
    let end = segments[1]["waypoints"].as_array().unwrap().last().unwrap();
    assert_eq!(end["reached"], true, "{end}");
    let a = &end["anchor_in_slope_m"];
    assert!(f(&a[0]).hypot(f(&a[1])) < 1e-9, "{end}");
    // Both targets reached, each with the plant's wraps the mission's; the right side's
    // wraps (if any) are not the left side's corners: across the block, 30 m away. The
    // right leg's tether turns at two corners of the block's tether hole, (52, 18) and
    // (53, 20), and no waypoint of its descent lies in the first one's reachable set (a
    // 21.6° wedge the rover crosses between two waypoints 4 m apart): the plant, told the
    // plan's anchors before each waypoint's own (`anchors_before`), wraps both in turn;
    // told the second alone it pulled from a₀ straight to it, through the first corner's
    // cell, and held one wrap of the plan's two.
    let targets = r["targets"].as_array().unwrap();
    assert_eq!(targets.len(), 2);
    let rover = axel_plan::PlanParams::default().rover;
    for (t, visit) in targets.iter().zip(visits) {
        assert_eq!(t["reached"], true, "{t}");
        assert_eq!(t["wraps"], visit["wraps"], "{t}");
        let predicted = f(&visit["arrival_tension_n"]);
        let err = (f(&t["measured_n"]) - predicted).abs();
        assert!(err <= band_n(predicted, rover.total_mass()), "{t}: {err} N");
    }
    let left: Vec<[f64; 2]> = serde_json::from_value(segments[0]["wraps_at_end"].clone()).unwrap();
    let right: Vec<[f64; 2]> = serde_json::from_value(segments[2]["wraps_at_end"].clone()).unwrap();
    for p in &right {
        for q in &left {
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) > 20.0, "{p:?} vs {q:?}");
        }
    }
}

#[test]
fn the_rover_dwells_at_each_target_held_by_the_tension_loop() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_mission(dir.path());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let visits = m["visits"].as_array().unwrap();
    let plain = json(&sim(&path, &[]));
    let dwell_s = 20.0;
    let v = json(&sim(&path, &["--dwell-s", "20"]));
    assert_eq!(v["completed"], true, "{v}");
    let rover = axel_plan::PlanParams::default().rover;
    let targets = v["targets"].as_array().unwrap();
    assert_eq!(targets.len(), visits.len());
    for (t, visit) in targets.iter().zip(visits) {
        assert!(plain["targets"][0]["dwell"].is_null());
        let d = &t["dwell"];
        // Held for the dwell, to the plant's 1 ms step.
        assert!(
            f(&d["seconds"]) >= dwell_s && f(&d["seconds"]) < dwell_s + 2e-3,
            "{d}"
        );
        // The set-point is the plan's tension there. The loop keeps the mean within its
        // ±15 % band (at least 2 N: the load cell's noise and the dead band) of it, and the
        // extremes within the arrival's band (the same, plus the m · ACCEL_MAX the tether
        // takes of the braking into the target, which the dwell starts with).
        let predicted = f(&visit["arrival_tension_n"]);
        assert!((f(&d["setpoint_n"]) - predicted).abs() < 1e-9, "{d}");
        let loop_band = (0.15 * predicted).max(2.0);
        assert!((f(&d["mean_n"]) - predicted).abs() <= loop_band, "{d}");
        for k in ["min_n", "max_n"] {
            assert!(
                (f(&d[k]) - predicted).abs() <= band_n(predicted, rover.total_mass()),
                "{k}: {d}"
            );
        }
        assert!(f(&d["min_n"]) <= f(&d["mean_n"]) && f(&d["mean_n"]) <= f(&d["max_n"]));
        // The rover stands (no drive): it moves only as the spool moves the tether, so its
        // drift is the tether paid out or taken in, to the tether's stretch over the swing
        // (≈ 10 N × 25 m / 4e5 N = 0.6 mm) and the arm's tip turning about the rover (0.8 m ×
        // a few mrad): 5 mm.
        assert!(
            (f(&d["drift_m"]) - f(&d["tether_change_m"]).abs()).abs() < 5e-3,
            "{d}"
        );
        assert!(f(&d["drift_m"]) <= f(&d["max_drift_m"]), "{d}");
    }
    // The tour is longer by the dwells, and the later arrival by the first dwell.
    let extra = f(&v["seconds"]) - f(&plain["seconds"]);
    assert!(
        (extra - 2.0 * dwell_s).abs() < 1.0,
        "{extra} s more than without dwells"
    );
    let later = f(&targets[1]["arrival_s"]) - f(&plain["targets"][1]["arrival_s"]);
    assert!((later - dwell_s).abs() < 1.0, "{later}");
    // A dwell that is not a duration: refused naming it (exit 1).
    let out = sim(&path, &["--dwell-s=-1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("dwell_s"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn mission_json_carries_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let path = plan_mission(dir.path());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let p = &m["provenance"];
    let dem = dir.path().join("plane.asc");
    let (bytes, sha) = axel_plan::file_sha256(&dem).unwrap();
    assert_eq!(p["dem"]["path"], dem.display().to_string().as_str(), "{p}");
    assert_eq!(p["dem"]["file_bytes"], bytes);
    assert_eq!(p["dem"]["file_sha256"], sha.as_str());
    assert_eq!(p["dem"]["width"], 40);
    assert_eq!(p["dem"]["height"], 45);
    assert!(p["dem"]["window"].is_null());
    assert_eq!(p["made_by"], "axel mission");
    assert_eq!(
        p["program"],
        format!("axel {}", env!("CARGO_PKG_VERSION")).as_str()
    );
    let params = axel_plan::PlanParams::default();
    assert_eq!(p["gravity_m_s2"], params.rover.gravity);
    assert_eq!(p["rover"], params.rover.name.as_str());
    assert_eq!(p["params"]["tether_length_m"], params.tether_length_m);
    // What `axel hw sim --mission` reads back.
    let text = std::fs::read_to_string(&path).unwrap();
    let back = axel_plan::Provenance::of_plan_json(&text).unwrap().unwrap();
    assert_eq!(back.params.rover.gravity, params.rover.gravity);
}
