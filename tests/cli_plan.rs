//! `axel plan` and the main job end to end: the files they write, the JSON keys, the frames of
//! the GeoJSON, an infeasible case's exit code and reason, bad input, and the §4.7 case on the
//! embedded wall (with the tether length checked against the slope's analytic length).

mod common;

use common::{axel, json};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];

#[test]
fn the_main_job_plans_writes_its_files_and_reports_the_keys() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("run")
        .args(SMALL)
        .args([
            "--anchor", "150,1100", "--goal", "140,1500", "--json", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let v = json(&out);
    let p = &v["plan"];
    for key in [
        "feasible",
        "sleeve_rank",
        "intermediate_anchors",
        "sleeves_considered",
        "descent_length_m",
        "ascent_length_m",
        "max_tension_n",
        "max_anchor_tension_n",
        "seconds",
    ] {
        assert!(!p[key].is_null(), "missing {key}: {p}");
    }
    assert_eq!(p["feasible"], true);
    assert_eq!(v["terrain"]["dem"]["points"], 300 * 1600);
    // Both counts: merged groups never outnumber the Definition 4.3 components they merge.
    let (groups, components) = (
        p["obstacles"].as_u64().unwrap(),
        p["obstacle_components"].as_u64().unwrap(),
    );
    assert!(
        groups > 0 && groups <= components,
        "{groups} groups, {components} components"
    );
    // No path is shorter than the straight line, nor absurdly longer on an open wall.
    let straight = 10f64.hypot(400.0);
    let descent = p["descent_length_m"].as_f64().unwrap();
    assert!(
        descent >= straight - 1.5 && descent < 1.5 * straight,
        "{descent}"
    );
    // The tension: at least the weight's component along a wall of 30° less the terrain's
    // roughness, Axel 2 under lunar gravity (the CLI's defaults); each waypoint's at most
    // the weight's component down its own local plane, m g sin α, over the cosine of the
    // tether's elevation off that plane (the tether holds the rover only along itself).
    let weight = axel_dyn::Rover::axel2().total_mass() * axel_dyn::MOON_GRAVITY;
    let t = p["max_tension_n"].as_f64().unwrap();
    assert!(t > weight * (25.0 * DEG).sin(), "{t} N");

    // The files.
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan.json")).unwrap()).unwrap();
    let descent = plan["descent"].as_array().unwrap();
    assert_eq!(
        descent.first().unwrap()["point"],
        serde_json::json!([150.0, 1100.0])
    );
    assert_eq!(
        descent.last().unwrap()["point"],
        serde_json::json!([140.0, 1500.0])
    );
    assert!(descent.iter().all(|w| w["tension_n"].as_f64().is_some()));
    // And at most the weight's component down the steepest local plane the round trip
    // crosses, over the cosine of the tether's largest elevation off the plane (the tether
    // holds the rover only along itself; a waypoint's prediction may come from a cell next to
    // its own, so the bound is taken over the whole path).
    let legs = || descent.iter().chain(plan["ascent"].as_array().unwrap());
    let most = |k: &str| {
        legs()
            .map(|w| w[k].as_f64().unwrap_or_else(|| panic!("{k} of {w}")))
            .fold(f64::MIN, f64::max)
    };
    let bound =
        weight * (most("local_slope_deg") * DEG).sin() / (most("tether_elevation_deg") * DEG).cos();
    assert!(
        most("tension_n") <= bound * (1.0 + 1e-9),
        "{} N over m g sin(alpha_max) / cos(eps_max) = {bound} N",
        most("tension_n")
    );
    let png = std::fs::read(dir.path().join("plan.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // Plans and obstacles share the map frame: easting = x, northing = −y.
    let gj: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan.geojson")).unwrap()).unwrap();
    let anchor = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["kind"] == "anchor")
        .unwrap();
    assert_eq!(
        anchor["geometry"]["coordinates"],
        serde_json::json!([150.0, -1100.0])
    );
    let obstacles: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("obstacles.geojson")).unwrap())
            .unwrap();
    let first = &obstacles["features"][0];
    // The centroid property is in the geometry's frame (map northing).
    let n = first["properties"]["centroid_map"][1].as_f64().unwrap();
    let ring = first["geometry"]["coordinates"][0].as_array().unwrap();
    let north: Vec<f64> = ring.iter().map(|p| p[1].as_f64().unwrap()).collect();
    let (lo, hi) = north
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &n| (l.min(n), h.max(n)));
    assert!(
        lo <= n + 1e-9 && n <= hi + 1e-9,
        "centroid northing {n} vs northings {lo}..{hi}"
    );
}

#[test]
fn an_infeasible_case_exits_3_with_its_reason_and_leaves_no_stale_plan() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("plan.json"), "{}").unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args([
            "--anchor", "150,1100", "--goal", "140,1500", "--mu", "0.01", "--json", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["feasible"], false);
    let reason = v["reason"].as_str().unwrap();
    assert!(reason.contains("theta_max"), "{reason}");
    assert!(!dir.path().join("plan.json").exists());
    assert!(dir.path().join("infeasible.json").exists());
}

#[test]
fn bad_points_and_parameters_are_named_without_a_panic() {
    let (a, g) = ("150,1100", "140,1500");
    for (args, needle) in [
        (
            ["--anchor", "5000,10", "--goal", g],
            "anchor at (5000, 10) m lies off the DEM",
        ),
        (
            ["--anchor", a, "--goal", "150,-40"],
            "goal at (150, -40) m lies off the DEM",
        ),
        (["--anchor", a, "--mu", "NaN"], "mu"),
        (["--anchor", "1,2,3", "--goal", g], "anchor"),
        (["--anchor", a, "--tether-length-m", "0"], "tether_length_m"),
    ] {
        let out = axel().arg("plan").args(SMALL).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        let code = out.status.code();
        // 1: a bad value the program rejects; 2: one the argument parser rejects; never 3
        // (infeasible) and never a panic.
        assert!(
            code == Some(1) || code == Some(2),
            "{args:?}: exit {code:?}"
        );
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn help_says_the_frame_of_anchor_and_goal() {
    let out = axel().args(["plan", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("DEM frame") && text.contains("down the rows"),
        "{text}"
    );
}

/// The tether along a 30° wall: the taut tether's length is the horizontal SHP over cos α, so
/// a tether 4 % short of that is infeasible for that reason and a longer one is not.
#[test]
fn tether_length_is_measured_along_the_slope() {
    let base = |tether: &str| {
        axel()
            .arg("plan")
            .args(["--width-m", "300", "--length-m", "2700", "--seed", "2"])
            .args([
                "--anchor",
                "150,1200",
                "--goal",
                "150,2600",
                "--json",
                "--tether-length-m",
                tether,
            ])
            .arg("--out")
            .arg(tempfile::tempdir().unwrap().path())
            .output()
            .unwrap()
    };
    let analytic = 1400.0 / (30.0 * DEG).cos();
    let out = base(&format!("{}", 0.96 * analytic));
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let failure = &v["rejected"][0]["failure"];
    assert_eq!(failure["kind"], "tether_too_short", "{v}");
    let needed = failure["needed_m"].as_f64().unwrap();
    // Roughness and the wall's ±1° plane variation lengthen it by well under 2 %.
    assert!(
        (needed - analytic).abs() < 0.02 * analytic,
        "{needed} vs {analytic}"
    );
    assert_eq!(
        json(&base(&format!("{}", 1.05 * analytic)))["feasible"],
        true
    );
}

/// The thesis's §4.7 case on the embedded wall, end to end with the default options.
#[test]
fn the_section_4_7_case_on_the_embedded_wall() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .args(["run", "--json", "--quiet", "--out", "axel-out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let v = json(&out);
    let p = &v["plan"];
    assert_eq!(p["feasible"], true, "{p}");
    assert_eq!(p["anchor"], serde_json::json!([550.0, 1100.0]));
    assert_eq!(p["goal"], serde_json::json!([500.0, 4700.0]));
    for f in ["plan.json", "plan.geojson", "obstacles.geojson", "plan.png"] {
        assert!(dir.path().join("axel-out").join(f).exists(), "{f}");
    }
    // The taut tether is at least the straight line; 3.6 km across the map on a 30° wall.
    let tether = p["max_tether_length_m"].as_f64().unwrap();
    let along = 12.0 + 3588.0 / (30.0 * DEG).cos();
    assert!((tether - along).abs() < 0.02 * along, "{tether} vs {along}");
}

#[test]
fn sleeves_come_best_first_from_the_same_pipeline() {
    let v = json(
        &axel()
            .arg("sleeves")
            .args(["--width-m", "200", "--length-m", "1600", "--seed", "1"])
            .args([
                "--anchor", "110,1100", "--goal", "100,1500", "-k", "3", "--json",
            ])
            .output()
            .unwrap(),
    );
    let sleeves = v["sleeves"].as_array().unwrap();
    assert_eq!(sleeves.len(), 3);
    let lengths: Vec<f64> = sleeves
        .iter()
        .map(|s| s["shp_length_m"].as_f64().unwrap())
        .collect();
    assert!(
        lengths.windows(2).all(|w| w[0] <= w[1]),
        "best first: {lengths:?}"
    );
    // The taut tether is never shorter than the straight line anchor-goal.
    assert!(lengths[0] >= 10f64.hypot(400.0) - 1e-9);
}

/// A DEM file planned with map coordinates (as QGIS shows them) and a window of it gives the
/// same plan as the DEM frame on the whole file.
#[test]
fn map_coordinates_and_windows_reach_the_same_plan() {
    let dir = tempfile::tempdir().unwrap();
    let tif = dir.path().join("wall.tif");
    json(
        &axel()
            .args(["terrain", "synth", "--out"])
            .arg(&tif)
            .args(SMALL)
            .arg("--json")
            .output()
            .unwrap(),
    );
    let run = |extra: &[&str]| {
        json(
            &axel()
                .args(["plan", "--dem"])
                .arg(&tif)
                .args(extra)
                .args(["--json", "--out"])
                .arg(dir.path().join("out"))
                .output()
                .unwrap(),
        )
    };
    let frame = run(&["--anchor", "150,1100", "--goal", "140,1500"]);
    // North-up GeoTIFF: easting = x, northing = −y.
    let map = run(&["--anchor-map", "150,-1100", "--goal-map", "140,-1500"]);
    for key in [
        "sleeve_rank",
        "descent_length_m",
        "intermediate_anchors",
        "max_tension_n",
    ] {
        assert_eq!(frame[key], map[key], "{key}");
    }
    // A window holding the band (map coordinates) plans the same round trip.
    let window = run(&[
        "--window",
        "0,-1000,299,-1599",
        "--anchor",
        "150,1100",
        "--goal",
        "140,1500",
    ]);
    assert_eq!(window["feasible"], true);
    let (a, b) = (
        frame["descent_length_m"].as_f64().unwrap(),
        window["descent_length_m"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 0.02 * a, "{a} vs {b}");
    let out = axel()
        .args(["plan", "--anchor-map", "1,2", "--anchor", "3,4"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "conflicting flags are a usage error"
    );
}

/// obstacles.geojson of a plan holds, by default, exactly the obstacles reaching into the
/// plan's band of rows (those from the anchor's to the goal's, one more each side), and with
/// `--all-obstacles` every obstacle of the wall: the band's set is checked against the whole
/// set filtered here by the rows the anchor and goal give (1 m cells, row centres at whole
/// metres from y = 0).
#[test]
fn obstacles_geojson_holds_the_band_unless_every_obstacle_is_asked_for() {
    let run = |extra: &[&str]| {
        let dir = tempfile::tempdir().unwrap();
        let out = axel()
            .arg("plan")
            .args(SMALL)
            .args([
                "--anchor", "150,1111", "--goal", "140,1296", "--json", "--out",
            ])
            .arg(dir.path())
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let gj: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.path().join("obstacles.geojson")).unwrap())
                .unwrap();
        gj
    };
    let ids = |gj: &serde_json::Value| -> Vec<(u64, u64, u64)> {
        gj["features"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                let p = &f["properties"];
                (
                    p["id"].as_u64().unwrap(),
                    p["row_min"].as_u64().unwrap(),
                    p["row_max"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    let band = run(&[]);
    let all = run(&["--all-obstacles"]);
    let total = all["properties"]["obstacles"].as_u64().unwrap();
    assert_eq!(
        ids(&all).len() as u64,
        total,
        "--all-obstacles wrote every obstacle"
    );
    assert!(all["properties"]["rows"].is_null());
    // Rows of y = 1111 and y = 1296 on 1 m cells centred on whole metres, one more each side
    // (chosen so that obstacles straddle both edges of the band: a filter on one end of an
    // obstacle's rows would drop them).
    let (r0, r1) = (1110, 1297);
    assert_eq!(band["properties"]["rows"], serde_json::json!([r0, r1]));
    let want: Vec<_> = ids(&all)
        .into_iter()
        .filter(|&(_, lo, hi)| hi >= r0 && lo <= r1)
        .collect();
    assert!(
        !want.is_empty() && (want.len() as u64) < total,
        "{} of {total}",
        want.len()
    );
    assert!(
        want.iter().any(|&(_, lo, _)| lo < r0) && want.iter().any(|&(_, _, hi)| hi > r1),
        "no obstacle straddles an edge of the band: the check would not see a one-ended filter"
    );
    assert_eq!(ids(&band), want);
    assert_eq!(band["properties"]["features_written"], want.len());
}

/// `--docking-distance-m` on a plain 30° plane (1 m cells, centres at whole metres), the anchor
/// on a cell corner (60.5, 30.5), μ = 0.3. A value below half a cell's diagonal (0.71 m) is
/// refused by name. A goal 3 m straight across from the anchor holds only docked (its tether
/// runs across the slope, 90° from up-slope against θ_max = asin(0.3 cot 30°) = 31.3°): with
/// the default (the rover's length, 1.13 m; the goal's cells lie ≥ 2.55 m from the anchor)
/// it is infeasible (exit 3), with a docking distance of 4 m (every cell round the goal
/// within 3.54 m of the anchor) feasible. A goal straight below is feasible with both.
#[test]
fn the_docking_distance_is_an_option_refused_below_half_a_cell_and_decides_a_docked_goal() {
    let dir = tempfile::tempdir().unwrap();
    let dem_path = dir.path().join("plane30.npy");
    let t = (30.0 * DEG).tan();
    let dem = axel_terrain::Dem::from_fn(120, 200, 1.0, 1.0, |_, y| -y * t).unwrap();
    axel_terrain::write_dem(&dem, &dem_path).unwrap();
    let run = |goal: &str, docking: Option<&str>| {
        let mut cmd = axel();
        cmd.arg("plan").arg("--dem").arg(&dem_path).args([
            "--anchor",
            "60.5,30.5",
            "--goal",
            goal,
            "--json",
        ]);
        if let Some(d) = docking {
            cmd.args(["--docking-distance-m", d]);
        }
        cmd.output().unwrap()
    };
    let low = run("60.5,150.5", Some("0.5"));
    let stderr = String::from_utf8_lossy(&low.stderr);
    assert_eq!(low.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("docking_distance_m") && stderr.contains("half a cell"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    for docking in [None, Some("4")] {
        let below = run("60.5,150.5", docking);
        assert_eq!(
            below.status.code(),
            Some(0),
            "{docking:?}: {}",
            String::from_utf8_lossy(&below.stderr)
        );
    }
    let across = |docking| {
        let out = run("63.5,30.5", docking);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
        )
    };
    let (code, text) = across(None);
    assert_eq!(code, Some(3), "{text}");
    let (code, text) = across(Some("4"));
    assert_eq!(code, Some(0), "{text}");
}
