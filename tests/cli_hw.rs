//! End-to-end tests of `axel hw`: the simulated rover with faults, recording and a kill,
//! the CANopen tools against the simulated rover over SLCAN/TCP, bad input.

mod common;

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{axel, json};

#[test]
fn sim_reports_each_fault_with_its_quick_stop_latency() {
    let out = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "1",
            "--fault",
            "sensor-stuck@0.6",
            "--json",
        ])
        .output()
        .unwrap();
    let v = json(&out);
    let f = &v["faults"][0];
    assert_eq!(f["kind"], "sensor-stuck");
    assert_eq!(f["event"]["cause"], "sensor-implausible");
    assert_eq!(f["all_drives_stopped"], true);
    let latency = f["latency_ms"].as_f64().unwrap();
    // 6 identical samples at 2 ms make 10–12 ms to detect, then the acknowledgements.
    assert!(latency > 9.0 && latency <= 20.0, "{latency}");
    assert!(v["bus_load_percent_1mbit"].as_f64().unwrap() < 100.0);
}

#[test]
fn bad_input_is_refused_with_its_name() {
    for (args, needle) in [
        (vec!["hw", "sim", "--fault", "fire@1"], "fire"),
        (vec!["hw", "sim", "--fault", "emcy"], "KIND@SECONDS"),
        (vec!["hw", "sim", "--seconds=-1"], "--seconds"),
        (
            vec![
                "hw", "sdo", "--bus", "can0", "--node", "1", "read", "0x1000",
            ],
            "can0",
        ),
        (
            vec![
                "hw", "sdo", "--bus", "virtual", "--node", "1", "read", "0x1000",
            ],
            "virtual",
        ),
        (
            vec!["hw", "nmt", "--bus", "slcan+tcp://127.0.0.1:1", "go", "1"],
            "go",
        ),
        (
            vec!["hw", "log", "/nonexistent/x.mcap"],
            "/nonexistent/x.mcap",
        ),
    ] {
        let out = axel().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_killed_recorder_loses_at_most_the_last_second() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.mcap");
    let mut child = axel()
        .args(["hw", "sim", "--seconds", "600", "--quiet", "--record"])
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Watch the file grow: every growth is a flushed chunk.
    let start = Instant::now();
    let mut last_size = 0;
    let mut growth_times = Vec::new();
    while start.elapsed() < Duration::from_secs(8) {
        let size = std::fs::metadata(&path).map_or(0, |m| m.len());
        if size != last_size {
            growth_times.push(Instant::now());
            last_size = size;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    let _ = child.wait();
    assert!(
        growth_times.len() >= 4,
        "the recorder flushed {} times in 8 s",
        growth_times.len()
    );
    // After the first chunk, the gaps between flushes are at most a second (0.5 s nominal),
    // so at most the last second was in memory when the process died.
    let gaps: Vec<f64> = growth_times
        .windows(2)
        .skip(1)
        .map(|w| (w[1] - w[0]).as_secs_f64())
        .collect();
    let worst = gaps.iter().copied().fold(0.0, f64::max);
    assert!(worst <= 1.0, "largest gap between flushes {worst:.3} s");
    // Everything up to the last complete chunk reads back, in order, on all three topics.
    let bytes = std::fs::read(&path).unwrap();
    let back = axel_hw::mcap_log::read_messages(&bytes).unwrap();
    assert!(!back.complete, "a killed recorder leaves no summary");
    let telemetry: Vec<_> = back
        .messages
        .iter()
        .filter(|m| m.topic == "/axel/telemetry")
        .collect();
    assert!(
        telemetry.len() > 100,
        "{} telemetry messages",
        telemetry.len()
    );
    assert!(telemetry.windows(2).all(|w| w[0].t < w[1].t));
    assert!(back.messages.iter().any(|m| m.topic == "/can/frames"));
    let v: serde_json::Value = serde_json::from_slice(&telemetry.last().unwrap().data).unwrap();
    assert_eq!(v["drive_states"][0], "operation-enabled");
    // `axel hw log` reads the truncated file too.
    let out = axel()
        .args(["hw", "log", "--json"])
        .arg(&path)
        .output()
        .unwrap();
    let s = json(&out);
    assert_eq!(s["complete"], false);
}

#[test]
fn canopen_tools_talk_to_the_simulated_rover_over_slcan_tcp() {
    let mut sim = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "30",
            "--speed",
            "0",
            "--quiet",
            "--serve-slcan",
            "127.0.0.1:0",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(sim.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("serving SLCAN on ")
        .expect(&line)
        .to_owned();
    let bus = format!("slcan+tcp://{addr}");
    let run = |args: &[&str]| {
        let out = axel().args(["hw"]).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    // Segmented SDO upload (the device name is longer than 4 bytes).
    assert_eq!(
        run(&[
            "sdo", "--bus", &bus, "--node", "3", "read", "0x1008", "--type", "str"
        ])
        .trim(),
        "caster"
    );
    // Expedited read of the device type: a CiA 402 drive.
    assert_eq!(
        run(&[
            "sdo", "--bus", &bus, "--node", "3", "--type", "u32", "read", "0x1000"
        ])
        .trim(),
        "131474"
    );
    // Write and read back.
    run(&[
        "sdo", "--bus", &bus, "--node", "4", "--type", "u16", "write", "0x1017:0", "7",
    ]);
    assert_eq!(
        run(&[
            "sdo", "--bus", &bus, "--node", "4", "--type", "u16", "read", "0x1017"
        ])
        .trim(),
        "7"
    );
    // An abort, decoded.
    let out = axel()
        .args(["hw", "sdo", "--bus", &bus, "--node", "4", "read", "0x1234"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("object does not exist"));
    // The bus as it runs: SYNCs, PDOs, heartbeats.
    let dumped = run(&["dump", "--bus", &bus, "--count", "200"]);
    assert_eq!(dumped.lines().count(), 200);
    assert!(dumped.contains(" 080#"), "SYNC seen");
    assert!(
        dumped.contains(" 70A#05"),
        "load cell heartbeat, operational"
    );
    // NMT stop of the load cell: its heartbeat reports stopped.
    run(&["nmt", "--bus", &bus, "stop", "10"]);
    let dumped = run(&["dump", "--bus", &bus, "--seconds", "0.3"]);
    assert!(dumped.contains(" 70A#04"), "{dumped}");
    let _ = sim.kill();
    let _ = sim.wait();
}

#[test]
fn sim_follows_a_plan_and_compares_tension() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    std::fs::write(
        &plan,
        r#"{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [-0.1, 0.0], "tension_n": 230.0},
                                             {"p_in_slope_m": [-0.2, 0.0], "tension_n": 260.0}]}"#,
    )
    .unwrap();
    let v = json(
        &axel()
            .args(["hw", "sim", "--json", "--plan"])
            .arg(&plan)
            .output()
            .unwrap(),
    );
    let w = v["waypoints"].as_array().unwrap();
    assert_eq!(w.len(), 2);
    for (k, p) in w.iter().zip([230.0, 260.0]) {
        assert_eq!(k["reached"], true);
        assert!(
            (k["measured_n"].as_f64().unwrap() - p).abs() < 0.15 * p,
            "{k}"
        );
    }
    let out = axel()
        .args(["hw", "sim", "--plan", "/nonexistent/plan.json"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/plan.json"));
}
