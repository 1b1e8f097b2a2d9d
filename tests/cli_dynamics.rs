//! End-to-end: `axel tension` and `axel simulate`, their outputs and their errors.

mod common;

use common::{axel, json};

#[test]
fn tension_reference_row_of_table_5_1() {
    let out = axel()
        .args(["tension", "--preset", "axel1", "--slope-deg", "30"])
        .args(["--caster-deg", "57.9", "--tether-deg", "3.3", "--json"])
        .output()
        .unwrap();
    let v = json(&out);
    // Table 5.1: 4.88 lb theoretical (the 0.02 lb gap is the thesis's pi ~ 3.14).
    let lbf = v["tension_lbf"].as_f64().unwrap();
    assert!((lbf - 4.88).abs() < 0.1, "{lbf}");
    let n = v["tension_n"].as_f64().unwrap();
    assert!((n / lbf - 4.448_221_615_260_5).abs() < 1e-9);
}

#[test]
fn tension_simulate_settles_at_the_static_balance_of_the_same_pose() {
    // The full dynamic model, every joint held at Table 5.1's 30°/−1.6°/9.9° pose, must
    // settle at the rigid-body moment balance with the arm's weight (within 1 %); Eq. 5.1
    // (light arm) differs from both by the arm's moment.
    let out = axel()
        .args(["tension", "--preset", "axel1", "--slope-deg", "30"])
        .args([
            "--caster-deg=-1.6",
            "--tether-deg",
            "9.9",
            "--simulate",
            "--json",
        ])
        .output()
        .unwrap();
    let v = json(&out);
    let sim = v["simulated_tension_n"].as_f64().unwrap();
    let arm = v["arm_weight_tension_n"].as_f64().unwrap();
    let eq51 = v["tension_n"].as_f64().unwrap();
    assert!((sim / arm - 1.0).abs() < 0.01, "{sim} vs {arm}");
    assert!((eq51 - arm).abs() > 0.05 * arm, "{eq51} vs {arm}");
    // Without --simulate the keys are absent; with --ledge it is refused.
    let plain = json(
        &axel()
            .args(["tension", "--preset", "axel1", "--json"])
            .output()
            .unwrap(),
    );
    assert!(plain.get("simulated_tension_n").is_none());
    let refused = axel()
        .args(["tension", "--ledge", "--simulate"])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    // A pose the rover cannot take is a clear error, non-zero exit.
    let bad = axel()
        .args([
            "tension",
            "--slope-deg",
            "30",
            "--caster-deg=-16.9",
            "--tether-deg",
            "16",
        ])
        .args(["--simulate"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("caster_rad"), "{err}");
}

#[test]
fn simulate_overload_stops_with_an_error_or_breaks_the_tether_by_option() {
    // Axel 2 with a 100 N rating hanging on a 30° slope (it needs ≈ m g sin θ ≈ 220 N).
    let dir = tempfile::tempdir().unwrap();
    let mut rover = axel_dyn::Rover::axel2();
    rover.tether_rating = 100.0;
    let rover_path = dir.path().join("weak.json");
    std::fs::write(&rover_path, rover.to_json_string().unwrap()).unwrap();
    let csv = dir.path().join("t.csv");
    let run = |extra: &[&str]| {
        axel()
            .args(["simulate", "--rover", rover_path.to_str().unwrap()])
            .args(["--seconds", "2", "--out", csv.to_str().unwrap(), "--json"])
            .args(extra)
            .output()
            .unwrap()
    };
    let stopped = run(&[]);
    assert!(!stopped.status.success());
    let err = String::from_utf8_lossy(&stopped.stderr);
    assert!(err.contains("tether overload"), "{err}");
    let v = json(&run(&["--on-overload", "break"]));
    let events: Vec<&str> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"]["event"].as_str().unwrap())
        .collect();
    assert_eq!(&events[..2], ["tether_overload", "tether_broke"], "{v}");
    assert_eq!(v["final_tension_n"].as_f64().unwrap(), 0.0);
    assert!(!run(&["--on-overload", "snap"]).status.success());
}

#[test]
fn ledge_peak_falls_as_the_anchor_rises() {
    let peak = |h: &str| {
        let v = json(
            &axel()
                .args(["tension", "--ledge", "--anchor-height-m", h, "--json"])
                .output()
                .unwrap(),
        );
        v["peak_tension_n"].as_f64().unwrap()
    };
    let (low, high) = (peak("0.5"), peak("2.0"));
    assert!(low > high, "peak at 0.5 m {low} N, at 2 m {high} N");
}

#[test]
fn simulate_writes_csv_and_mcap_with_one_record_per_step() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("traj.csv");
    let mcap_path = dir.path().join("traj.mcap");
    for path in [&csv, &mcap_path] {
        let v = json(
            &axel()
                .args(["simulate", "--preset", "axel2", "--slope-deg", "30"])
                .args(["--seconds", "0.2", "--json", "--out"])
                .arg(path)
                .output()
                .unwrap(),
        );
        assert_eq!(v["samples"], 201);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 202, "header + 201 rows");

    let bytes = std::fs::read(&mcap_path).unwrap();
    let mut count = 0;
    let mut last_tension = 0.0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert_eq!(message.channel.topic, "/axel/rover_state");
        let state: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        assert_eq!(state["q"].as_array().unwrap().len(), 7);
        last_tension = state["tension_n"].as_f64().unwrap();
        count += 1;
    }
    assert_eq!(count, 201);
    let csv_last: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(15)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last_tension, csv_last, "both logs hold the same trajectory");
}

#[test]
fn bad_inputs_fail_with_a_message() {
    let out = axel()
        .args(["tension", "--preset", "axel9"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("axel9"));

    let out = axel()
        .args(["simulate", "--out", "/tmp/axel-traj.parquet"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("axel-traj.parquet"));

    let out = axel()
        .args(["simulate", "--dt", "0", "--out"])
        .arg(std::env::temp_dir().join("axel-dt0.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
