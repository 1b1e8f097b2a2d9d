//! End-to-end tests of `axel hw`: the simulated rover with faults, recording and a kill,
//! the CANopen tools against the simulated rover over SLCAN/TCP, bad input.

mod common;

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::Duration;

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
        // A recording with a followed plan or mission would record nothing; a dwell needs a
        // mission's targets: refused by name, never a silent no-op.
        (
            vec!["hw", "sim", "--plan", "p.json", "--record", "r.mcap"],
            "--record",
        ),
        (
            vec!["hw", "sim", "--mission", "m.json", "--record", "r.mcap"],
            "--record",
        ),
        (vec!["hw", "sim", "--dwell-s", "20"], "--mission"),
        // A speed that is no number, past ±1 m/s or NaN: refused by its option, never driven
        // as zero (NaN once was).
        (vec!["hw", "sim", "--speed", "nan"], "--speed"),
        (vec!["hw", "sim", "--speed", "1.5"], "--speed"),
        (vec!["hw", "sim", "--speed=-2"], "--speed"),
        (vec!["hw", "sim", "--speed", "fast"], "--speed"),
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
        (
            vec![
                "hw",
                "devices",
                "--serve-slcan",
                "127.0.0.1:0",
                "--fault",
                "bus-off@1",
            ],
            "bus-off",
        ),
        (
            vec![
                "hw",
                "run",
                "--bus",
                "virtual",
                "--config",
                "crates/axel-hw/rover.toml",
                "--speed",
                "5",
            ],
            "--speed",
        ),
        (
            vec![
                "hw",
                "run",
                "--bus",
                "slcan+tcp://127.0.0.1:1",
                "--config",
                "crates/axel-hw/rover.toml",
            ],
            "127.0.0.1:1",
        ),
        (
            vec![
                "hw",
                "run",
                "--bus",
                "slcan+tcp://127.0.0.1:1",
                "--config",
                "/nonexistent/rover.toml",
            ],
            "/nonexistent/rover.toml",
        ),
    ] {
        let out = axel().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The anchor's holding margin (capacity / tension) the simulated rover's supervisor requires:
/// its configuration's, read from axel-hw rather than written here again.
fn anchor_margin_min() -> f64 {
    axel_hw::config::RoverConfig::axel2()
        .supervisor
        .anchor_margin_min
}

#[test]
fn a_session_the_supervisor_stops_with_no_fault_injected_fails_and_says_why() {
    // 0.5 m/s down 30°: the tension loop lags the wheels' pay-out, the tension rises past what
    // the anchor holds with margin and the supervisor stops the rover. The session once
    // printed its tension and exited 0 as if it had driven.
    let out = axel()
        .args(["hw", "sim", "--seconds", "1", "--speed", "0.5", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    // The report still comes whole on stdout before the failure.
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = &v["events"][0];
    assert_eq!(e["cause"], "anchor-margin", "{v}");
    let margin = e["margin"].as_f64().unwrap();
    assert!(margin < anchor_margin_min(), "{margin}");
    // The stop comes after driving starts (0.5 s in) and before the session's end.
    let t = e["t_s"].as_f64().unwrap();
    assert!(t > 0.5 && t < 1.0, "{t}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("stopped the rover at {t:.3} s")),
        "{err}"
    );
    assert!(err.contains("before any fault injected"), "{err}");
    // The text summary names the stop and its cause.
    let out = axel()
        .args(["hw", "sim", "--seconds", "1", "--speed", "0.5"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!(
            "the supervisor stopped the rover at {t:.3} s: anchor holding margin {margin:.3}"
        )),
        "{text}"
    );
    // The same speed with a fault injected before the stop: the fault's, exit 0.
    let out = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "1",
            "--speed",
            "0.5",
            "--fault",
            "emcy@0.3",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("fault emcy at 0.3"), "{text}");
    assert!(!text.contains("the supervisor stopped the rover"), "{text}");
    // The default 0.1 m/s drives the whole second, and a negative speed drives up-slope.
    for (speed, up) in [("0.1", false), ("-0.1", true)] {
        let out = axel()
            .args(["hw", "sim", "--seconds", "1.5", "--speed", speed, "--json"])
            .output()
            .unwrap();
        let v = json(&out);
        assert!(out.status.success(), "{speed}: {v}");
        assert_eq!(v["events"], serde_json::json!([]), "{speed}");
        let travel = v["travel_m"].as_f64().unwrap();
        // About 1 s of driving at 0.1 m/s after the start at 0.5 s.
        assert!(
            (travel < -0.03) == up && travel.abs() > 0.03,
            "{speed}: {travel}"
        );
    }
}

#[test]
fn a_slope_the_anchor_cannot_hold_is_refused_at_start_up_in_words() {
    // The simulated DuAxel anchor (90 kg, braked μ 0.8, on 5°) holds μ m g cos 5° − m g sin 5°
    // = 626.5 N; Axel 2 (100 lb) parked on θ pulls m g sin θ: the margin falls under 1.5 past
    // θ = 69.9°. 65° starts (margin 1.55); 75° does not (1.46), before the drives are enabled.
    // The error once printed the supervisor's Rust debug text after a timeout.
    let g = 9.806_65;
    let capacity = 90.0 * g * (0.8 * 5f64.to_radians().cos() - 5f64.to_radians().sin());
    let margin_on = |deg: f64| capacity / (100.0 * 0.453_592_37 * g * deg.to_radians().sin());
    let min = anchor_margin_min();
    assert!(margin_on(65.0) > min && margin_on(75.0) < min);
    let ok = axel()
        .args(["hw", "sim", "--seconds", "0.2", "--slope-deg", "65"])
        .output()
        .unwrap();
    assert!(ok.status.success(), "{ok:?}");
    let out = axel()
        .args(["hw", "sim", "--seconds", "0.2", "--slope-deg", "75"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stopped the start-up, before the drives were enabled"),
        "{err}"
    );
    assert!(
        err.contains("below the smallest margin the supervisor allows, 1.500"),
        "{err}"
    );
    // The margin it names is the statics' (the parked rover's tension to the settling's 1e-4).
    let named: f64 = err
        .split("anchor holding margin ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|m| m.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        (named - margin_on(75.0)).abs() < 0.005,
        "{named} against {}",
        margin_on(75.0)
    );
    for debug in ["Some(", "Event {", "SwitchOnDisabled", "timed out"] {
        assert!(!err.contains(debug), "{debug}: {err}");
    }
}

/// The message log times (first, last) \[s\] of every complete chunk of an MCAP file, in file
/// order, read from the records' framing (MCAP spec: after the 8-byte magic, records of an
/// opcode byte and a little-endian u64 length; a Chunk (0x06) opens with its messages'
/// start and end times, u64 nanoseconds); a truncated record ends the list. Chunks without
/// messages (the schemas-only first flush) are left out.
fn mcap_chunk_times(bytes: &[u8]) -> Vec<(f64, f64)> {
    let u64_at = |i: usize| -> Option<u64> {
        Some(u64::from_le_bytes(bytes.get(i..i + 8)?.try_into().ok()?))
    };
    let mut out = Vec::new();
    let mut i = 8;
    while let (Some(&op), Some(len)) = (bytes.get(i), u64_at(i + 1)) {
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| (i + 9).checked_add(l))
        else {
            break;
        };
        if end > bytes.len() {
            break;
        }
        if op == 0x06
            && let (Some(first), Some(last)) = (u64_at(i + 9), u64_at(i + 17))
            && last > 0
        {
            out.push((first as f64 * 1e-9, last as f64 * 1e-9));
        }
        i = end;
    }
    out
}

#[test]
fn a_killed_recorder_loses_at_most_the_last_second() {
    let _one_at_a_time = realtime_turn();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.mcap");
    // Paced to the wall clock (`--realtime`), so that the log's own times are the clock the
    // recorder flushes by (0.5 s of wall time; where the process falls behind, the log's
    // clock runs slower and a flush covers less of it, never more).
    let mut child = axel()
        .args([
            "hw",
            "sim",
            "--realtime",
            "--seconds",
            "600",
            "--quiet",
            "--record",
        ])
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(6));
    child.kill().unwrap();
    let _ = child.wait();
    // The flushes as the file has them: every complete chunk with its messages' first and
    // last log times. A flush every 0.5 s (at most 1 s) means consecutive chunks end at most
    // 1 s of log time apart, so at most the last second was in memory when the process died.
    let bytes = std::fs::read(&path).unwrap();
    let chunks = mcap_chunk_times(&bytes);
    assert!(
        chunks.len() >= 6,
        "the recorder flushed {} chunks in 6 s: {chunks:?}",
        chunks.len()
    );
    let gaps: Vec<f64> = chunks.windows(2).map(|w| w[1].1 - w[0].1).collect();
    let worst = gaps.iter().copied().fold(0.0, f64::max);
    assert!(
        worst <= 1.0,
        "largest gap between flushed chunks {worst:.3} s of log time: {chunks:?}"
    );
    // And the flushes went on through the run, not only at its start (the paced clock falls
    // behind the wall's 6 s on a loaded machine: 0.4× with a debug build under a load of 12
    // on 2 cores; so only a loose floor, 1 s).
    let last = chunks.last().unwrap().1;
    assert!(
        last >= 1.0,
        "the last chunk ends at {last:.3} s of log time"
    );
    // Everything up to the last complete chunk reads back, in order, on all three topics.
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
    let _one_at_a_time = realtime_turn();
    let mut sim_cmd = axel();
    sim_cmd.args([
        "hw",
        "sim",
        "--seconds",
        "30",
        "--speed",
        "0",
        "--quiet",
        "--serve-slcan",
        "127.0.0.1:0",
    ]);
    sim_cmd.stdout(Stdio::null());
    let (mut sim, bus) = spawn_serving(sim_cmd);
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
                                             {"p_in_slope_m": [-0.2, 0.05], "tension_n": 260.0}]}"#,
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
    for ((k, p), at) in w
        .iter()
        .zip([230.0, 260.0])
        .zip([[-0.1, 0.0], [-0.2, 0.05]])
    {
        assert_eq!(k["reached"], true);
        // There in x and y (the second waypoint 5 cm across the slope).
        let got = &k["p_in_slope_m"];
        let (x, y) = (got[0].as_f64().unwrap(), got[1].as_f64().unwrap());
        assert!(
            (x - at[0]).hypot(y - at[1]) < axel_hw::executor::ARRIVAL_M,
            "{k}"
        );
        // Followed in x and y: the cross-track error is reported and inside its bound.
        // No wrap asked for: the tether pulled from a₀, nothing pending.
        assert_eq!(k["anchor_in_slope_m"], serde_json::json!([0.0, 0.0]), "{k}");
        assert_eq!(k["wrap_pending"], false, "{k}");
        let xt = k["max_cross_track_m"].as_f64().unwrap();
        assert!(xt <= axel_hw::executor::CROSS_TRACK_BOUND_M, "{k}");
        assert!(
            (k["measured_n"].as_f64().unwrap() - p).abs() < 0.15 * p,
            "{k}"
        );
    }
    // A start waypoint belongs to a planner's plan only.
    let out = axel()
        .args(["hw", "sim", "--plan-start", "1", "--plan"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("plan start"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // At most one waypoint; none is refused.
    let v = json(
        &axel()
            .args(["hw", "sim", "--json", "--plan-count", "1", "--plan"])
            .arg(&plan)
            .output()
            .unwrap(),
    );
    assert_eq!(v["waypoints"].as_array().unwrap().len(), 1, "{v}");
    let out = axel()
        .args(["hw", "sim", "--plan-count", "0", "--plan"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("plan-count"));
    // So does a leg; and a leg has a name.
    for (leg, says) in [
        ("ascent", "a leg applies"),
        ("sideways", "descent, ascent or round-trip"),
    ] {
        let out = axel()
            .args(["hw", "sim", "--leg", leg, "--plan"])
            .arg(&plan)
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{err}");
    }
    let out = axel()
        .args(["hw", "sim", "--plan", "/nonexistent/plan.json"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/plan.json"));
}

/// Heartbeat producer time and consumer timeout for the TCP link between two processes on a
/// shared, loaded machine (the 5/12 ms of the real bus trip on a scheduler stall that a CAN
/// wire does not have; a stall longer than the timeout fails a test with the supervisor's
/// cause in its message) \[s\].
const HB_S: f64 = 0.05;
const HB_TIMEOUT_S: f64 = 0.5;

/// Allowance for a frame's delivery over the link (both processes must be scheduled) \[s\].
const LINK_S: f64 = 0.05;

/// The most simulated time the devices may have given up by falling behind the wall clock
/// (their report's `slipped_ms`) and the most a master cycle may have started late (its
/// `jitter_max_us`) for a run's timing to be checked at all \[s\]: the bounds below widen by
/// the measured values, so those are capped first (a quarter of the 1 s the checks span,
/// and the link's allowance).
const SLIPPED_MAX_S: f64 = 0.25;
const LAG_MAX_S: f64 = LINK_S;

/// The quick-stop requirement: every drive stopped within 20 ms of the cause \[s\].
const QUICK_STOP_S: f64 = 0.020;

/// How many times a two-process run is tried before its timing must be checkable.
const TIMELY_TRIES: usize = 3;

/// `run` (the master's and the devices' reports of one two-process run) repeated until the
/// devices slipped and the master lagged no more than the caps — a run on a machine that
/// stalled the processes longer says nothing of the timing, and is run again (reported on
/// stderr), at most [`TIMELY_TRIES`] times; the last one is returned whatever its timing, for
/// [`slipped_and_lag`] to fail on.
fn on_a_timely_run(
    run: impl Fn() -> (serde_json::Value, serde_json::Value),
) -> (serde_json::Value, serde_json::Value) {
    for attempt in 1..TIMELY_TRIES {
        let (r, d) = run();
        let slipped = f(&d["slipped_ms"]) * 1e-3;
        let lag = f(&r["jitter_max_us"]) * 1e-6;
        if slipped <= SLIPPED_MAX_S && lag <= LAG_MAX_S {
            return (r, d);
        }
        eprintln!(
            "run {attempt}: the machine stalled the processes (slipped {slipped:.3} s, lag \
             {lag:.3} s, caps {SLIPPED_MAX_S} s and {LAG_MAX_S} s): run again"
        );
    }
    run()
}

/// The devices' `slipped` and the master's `lag` of a run \[s\], each checked against its cap.
fn slipped_and_lag(run: &serde_json::Value, dev: &serde_json::Value) -> (f64, f64) {
    let slipped = f(&dev["slipped_ms"]) * 1e-3;
    let lag = f(&run["jitter_max_us"]) * 1e-6;
    assert!(
        slipped <= SLIPPED_MAX_S,
        "the devices slipped {slipped} s behind the wall clock (cap {SLIPPED_MAX_S} s)"
    );
    assert!(
        lag <= LAG_MAX_S,
        "a master cycle started {lag} s late (cap {LAG_MAX_S} s)"
    );
    (slipped, lag)
}

/// The wall-clock tests (the `hw run` ones, each two processes in real time, and the two
/// that run a simulation flat out or paced) run one at a time: their own load is what would
/// make the real-time ones slip or stall.
static REALTIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// This test's turn among the wall-clock tests (held until the guard drops; a test that
/// panicked while holding it does not block the others).
fn realtime_turn() -> std::sync::MutexGuard<'static, ()> {
    REALTIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The Axel 2 description with the heartbeats above.
fn tcp_rover_toml(dir: &std::path::Path) -> std::path::PathBuf {
    let mut cfg = axel_hw::config::RoverConfig::axel2();
    cfg.heartbeat_ms = (HB_S * 1e3) as u16;
    cfg.heartbeat_timeout_ms = (HB_TIMEOUT_S * 1e3) as u16;
    let path = dir.join("rover.toml");
    std::fs::write(&path, cfg.to_toml()).unwrap();
    path
}

/// Starts `axel hw devices` (no master) with `args`; returns the child and its bus address.
fn spawn_devices(config: &std::path::Path, args: &[&str]) -> (std::process::Child, String) {
    let mut cmd = axel();
    cmd.args(["hw", "devices", "--json", "--serve-slcan", "127.0.0.1:0"])
        .args(["--rpdo-timeout-ms", "500", "--config"])
        .arg(config)
        .args(args)
        .stdout(Stdio::piped());
    spawn_serving(cmd)
}

/// Spawns `cmd` (an `axel hw … --serve-slcan 127.0.0.1:0`), reads the address it announces on
/// its first stderr line; returns the child and the bus address to give `--bus`.
fn spawn_serving(mut cmd: std::process::Command) -> (std::process::Child, String) {
    let mut child = cmd.stderr(Stdio::piped()).spawn().unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("serving SLCAN on ")
        .unwrap_or_else(|| panic!("the server said {line:?}"))
        .to_owned();
    (child, format!("slcan+tcp://{addr}"))
}

/// `axel hw run` against the devices with `args`; its JSON report.
fn hw_run(bus: &str, config: &std::path::Path, args: &[&str]) -> serde_json::Value {
    let out = axel()
        .args(["hw", "run", "--json", "--bus", bus, "--config"])
        .arg(config)
        .args(args)
        .output()
        .unwrap();
    json(&out)
}

/// Waits for the devices to finish their seconds; their JSON report.
fn devices_report(child: std::process::Child) -> serde_json::Value {
    json(&child.wait_with_output().unwrap())
}

fn states(v: &serde_json::Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|d| d.get("state").unwrap_or(d).as_str().unwrap().to_owned())
        .collect()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn hw_run_drives_the_devices_only_sim_holds_tension_and_stops_on_the_operator() {
    let _one_at_a_time = realtime_turn();
    let dir = tempfile::tempdir().unwrap();
    let config = tcp_rover_toml(dir.path());
    let record = dir.path().join("run.mcap");
    let speed = 0.05;
    let (run, dev) = on_a_timely_run(|| {
        let (devices, bus) = spawn_devices(&config, &["--seconds", "7"]);
        let run = hw_run(
            &bus,
            &config,
            &[
                "--seconds",
                "4",
                "--speed",
                "0.05",
                "--stop-at",
                "3",
                "--record",
                record.to_str().unwrap(),
            ],
        );
        (run, devices_report(devices))
    });

    // The cycle's thread got SCHED_FIFO at the default priority, or the report says why not.
    let sched = &run["scheduling"];
    match sched["policy"].as_str() {
        Some("fifo") => assert_eq!(sched["priority"], 50, "{sched}"),
        Some("normal") => assert!(
            sched["refused"].as_str().is_some_and(|r| !r.is_empty()),
            "{sched}"
        ),
        _ => panic!("scheduling: {sched}"),
    }

    // The master brought every drive to operation enabled (NMT, SDO set-up, controlword
    // sequence), as the master and as the drives themselves saw it.
    let enabled = f(&run["enabled_at_s"]);
    assert!(enabled < 1.0, "{run}");
    let dev_enabled = f(&dev["enabled_at_s"]);
    // The operator stop 3 s after enabling (at the first cycle after, however late it
    // started): the supervisor's event, and every drive's acknowledgement, inside the
    // heartbeat timeout (a slower stop would look like a lost node).
    assert_eq!(run["trip"]["cause"], "operator-stop", "{run}");
    let (slipped, lag) = slipped_and_lag(&run, &dev);
    let stop_after = f(&run["trip"]["t_s"]) - enabled;
    assert!(
        (3.0..3.0 + 0.002 + lag).contains(&stop_after),
        "{stop_after}"
    );
    // The master's own count, trip to the last drive's acknowledgement on its clock: the
    // requirement plus the link's two crossings (the command out, the statusword back).
    let latency = f(&run["quick_stop_latency_ms"]);
    assert!(
        latency <= (QUICK_STOP_S + 2.0 * LINK_S) * 1e3,
        "quick stop acknowledged after {latency} ms"
    );
    assert!(
        states(&run["drives_at_end"])
            .iter()
            .all(|s| s == "quick-stop-active")
    );
    assert!(
        states(&dev["drive_states"])
            .iter()
            .all(|s| s == "quick-stop-active"),
        "{dev}"
    );
    // The drives saw the same stop on their own clock, 3 s after they were enabled: later
    // by the link and the master's lateness in seeing them enabled, earlier by the simulated
    // time that slipped when the devices' process fell behind the wall clock.
    let dev_stop = f(&dev["first_stop_s"]) - dev_enabled;
    assert!(
        dev_stop <= 3.0 + 2.0 * LINK_S + lag && dev_stop >= 3.0 - slipped - LINK_S,
        "{dev}"
    );
    // One quick stop for all: the master sends the drives' controlwords back to back, so on
    // the devices' 1 ms ticks (simulated time) they may straddle a tick or a few, but all
    // land within the issue's 20 ms bound for a quick stop.
    let spread = f(&dev["all_stopped_s"]) - f(&dev["first_stop_s"]);
    assert!(
        (0.0..=QUICK_STOP_S).contains(&spread),
        "stop spread {spread} s: {dev}"
    );

    // The tension loop held the band while driving, as the master's load cell measured it
    // and in the plant's truth. (Their means are not compared: the master samples each wall
    // cycle, the devices each simulated millisecond, and the two differ where time slipped.)
    for t in [&run["tension"], &dev["tension"]] {
        assert!(f(&t["in_band"]) >= 0.99, "{t}");
    }
    // It drove down-slope at the commanded speed from 0.5 s after enabling (wall clock) to
    // the stop, ramped at the default 0.25 m/s² (0.2 s, half of it lost). On the plant's
    // (simulated) clock the drive started between 0.5 s less what slipped and 0.5 s plus the
    // link and the master's lateness. The plant cannot outrun the wheels (a quick stop from
    // 0.15 rad/s adds < 1 mm), and wheel slip under the tether load costs a few per cent
    // (3.4 % in `axel hw sim`).
    let ramp_s = speed / 0.25;
    let earliest = (0.5 - slipped).max(0.0);
    let latest = 0.5 + 2.0 * LINK_S + lag;
    let most = speed * (dev_stop - earliest);
    let least = speed * (dev_stop - latest - ramp_s / 2.0);
    let travel = f(&dev["travel_m"]);
    assert!(
        travel <= 1.02 * most && travel >= 0.85 * least,
        "travelled {travel} m, commanded {least}..{most} m"
    );

    // Everything went to the recording: frames both ways, telemetry, the supervisor event.
    let back = axel_hw::mcap_log::read_messages(&std::fs::read(&record).unwrap()).unwrap();
    assert!(back.complete);
    let on = |topic: &str| -> Vec<serde_json::Value> {
        back.messages
            .iter()
            .filter(|m| m.topic == topic)
            .map(|m| serde_json::from_slice(&m.data).unwrap())
            .collect()
    };
    let frames = on("/can/frames");
    for dir in ["rx", "tx"] {
        assert!(
            frames.iter().filter(|m| m["dir"] == dir).count() > 1000,
            "{dir}"
        );
    }
    let telemetry = on("/axel/telemetry");
    assert!(telemetry.len() >= 1900, "{} samples", telemetry.len());
    assert!(telemetry.iter().any(|s| {
        states(&s["drive_states"])
            .iter()
            .all(|s| s == "operation-enabled")
    }));
    let events = on("/axel/supervisor");
    assert_eq!(events.len(), 1);
    assert_eq!(events[0]["cause"], "operator-stop");
}

#[test]
fn hw_run_quick_stops_on_device_faults_and_shuts_down_at_the_end() {
    let _one_at_a_time = realtime_turn();
    let dir = tempfile::tempdir().unwrap();
    let config = tcp_rover_toml(dir.path());
    // A drive faults (EMCY) 0.6 s after enabling, the load cell falls silent at 1.1 s.
    let (run, dev) = on_a_timely_run(|| {
        let (devices, bus) = spawn_devices(
            &config,
            &[
                "--seconds",
                "6",
                "--seed",
                "3",
                "--fault",
                "emcy@0.6",
                "--fault",
                "heartbeat-loss@1.1",
            ],
        );
        let run = hw_run(&bus, &config, &["--seconds", "3.5", "--speed", "0.05"]);
        (run, devices_report(devices))
    });
    let enabled = f(&run["enabled_at_s"]);
    let trip = &run["trip"];
    assert_eq!(trip["cause"], "emcy", "{run}");
    // On the devices' clock 0.6 s after enabling; on the master's, later by what slipped
    // and by the link, earlier by the master's lateness in seeing the drives enabled.
    let (slipped, lag) = slipped_and_lag(&run, &dev);
    let emcy_after = f(&trip["t_s"]) - enabled - 0.6;
    assert!(
        (-LINK_S - lag..LINK_S + slipped).contains(&emcy_after),
        "{run}\n{dev}"
    );
    // The 20 ms requirement in simulated time, on the devices' clock: from the EMCY's
    // injection (the faulted drive leaves operation enabled at once) to the last of the
    // other three quick-stopped by the master — the EMCY's way to the master, its reaction
    // and the quick stop's way back included (the devices' clock does not run while their
    // process is stalled, the master's stalls count).
    let fault_s = f(&dev["faults"][0]["t_s"]);
    let all_stopped = f(&dev["all_stopped_s"]);
    assert!(
        f(&dev["first_stop_s"]) >= fault_s && all_stopped - fault_s <= QUICK_STOP_S,
        "EMCY at {fault_s} s, every drive stopped at {all_stopped} s (devices' clock)\n{dev}"
    );
    assert!(
        f(&run["quick_stop_latency_ms"]) <= (QUICK_STOP_S + 2.0 * LINK_S) * 1e3,
        "{run}"
    );
    let node = trip["node"].as_u64().unwrap() as usize;
    // The faulted drive is in fault, the others in quick stop — on both sides.
    for s in [states(&run["drives"]), states(&dev["drive_states"])] {
        for (i, s) in s.iter().enumerate() {
            let want = if i + 1 == node {
                "fault"
            } else {
                "quick-stop-active"
            };
            assert_eq!(s, want, "drive {}", i + 1);
        }
    }
    // The silent load cell is found by its heartbeat: last heard at most one producer period
    // before the fault (0.5 s after the EMCY on the devices' clock, plus what slipped),
    // lost a timeout after that, seen at the next cycle; measured from the trip, which came
    // late by the EMCY's delivery over the link.
    let lost = run["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["cause"] == "heartbeat-lost")
        .unwrap_or_else(|| panic!("{run}"));
    assert_eq!(lost["node"], 10);
    let after = f(&lost["t_s"]) - f(&trip["t_s"]) - 0.5;
    assert!(
        (HB_TIMEOUT_S - HB_S - LINK_S..HB_TIMEOUT_S + 0.002 + lag + slipped).contains(&after),
        "lost {after} s after the fault\n{dev}"
    );
    assert_eq!(dev["faults"].as_array().unwrap().len(), 2);
}

#[test]
fn hw_run_without_a_stop_ends_with_the_drives_shut_down() {
    let _one_at_a_time = realtime_turn();
    let dir = tempfile::tempdir().unwrap();
    let config = tcp_rover_toml(dir.path());
    let (devices, bus) = spawn_devices(&config, &["--seconds", "3.5"]);
    let run = hw_run(&bus, &config, &["--seconds", "1.5"]);
    let dev = devices_report(devices);
    assert!(run["trip"].is_null(), "{run}");
    assert!(
        states(&run["drives_at_end"])
            .iter()
            .all(|s| s == "operation-enabled")
    );
    // Shutdown (controlword 0x06) takes an enabled drive to ready to switch on.
    for s in [states(&run["drives"]), states(&dev["drive_states"])] {
        assert!(s.iter().all(|s| s == "ready-to-switch-on"), "{s:?}");
    }
    // Standing still (speed 0), the loop holds the set-point: 250 N ± the band.
    assert!(f(&dev["tension"]["in_band"]) >= 0.99, "{dev}");
    assert!(f(&dev["travel_m"]).abs() < 0.02, "{dev}");
}

#[test]
fn sim_follows_a_planner_plan_on_the_plant_the_plan_describes() {
    // `axel plan`'s descent on a plain 30° plane (Axel 2 under lunar gravity), cut to its
    // first three waypoints so that the run stays short: the plant is set up at the first
    // with at least 3 m of tether (waypoint 1 here), so the plan's ≈ 36 N is what the rover
    // hangs at, and the measured tension on arrival is the prediction within the loop's
    // ±15 % plus the speed ramp's inertia (45 kg × 0.2 m/s²).
    let t = 30f64.to_radians().tan();
    let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    let mut plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
    plan.descent.truncate(3);
    assert!(plan.descent[0].tether_length_m < 3.0 && plan.descent[1].tether_length_m >= 3.0);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    std::fs::write(&path, serde_json::to_string(&plan).unwrap()).unwrap();
    let v = json(
        &axel()
            .args([
                "hw",
                "sim",
                "--json",
                "--seconds",
                "60",
                "--plan-speed-m-s",
                "0.3",
                "--plan",
            ])
            .arg(&path)
            .output()
            .unwrap(),
    );
    let w = v["waypoints"].as_array().unwrap();
    assert_eq!(w.len(), 2, "{v}");
    for (k, p) in w.iter().zip(&plan.descent[1..]) {
        assert_eq!(k["reached"], true, "{k}");
        let predicted = p.tension_n.unwrap();
        assert!(
            (k["predicted_n"].as_f64().unwrap() - predicted).abs() < 1e-9,
            "{k}"
        );
        let band = 0.15 * predicted + 45.0 * axel_hw::executor::ACCEL_MAX.0;
        assert!(
            (k["measured_n"].as_f64().unwrap() - predicted).abs() < band,
            "{k}"
        );
    }
    assert_eq!(v["events"].as_array().unwrap().len(), 0, "{v}");
}

#[test]
fn hw_run_follows_a_plan_on_the_devices_by_wheel_odometry() {
    // The executor's own code on the real master over SLCAN/TCP: `axel hw run --plan`
    // drives the devices-only simulation (no master of its own) along the plan of
    // `sim_follows_a_plan_and_compares_tension`, its pose from the wheel drives' position
    // actual. Each waypoint is reached by odometry within the arrival tolerance and followed
    // within the pure pursuit's cross-track bound (by odometry); the plant's own truth at the
    // end went down-slope past the first waypoint. (`crates/axel-hw/tests/bus_rover.rs`
    // runs the same code in simulated time, free of the machine's load.)
    let _one_at_a_time = realtime_turn();
    let dir = tempfile::tempdir().unwrap();
    // The heartbeats of `tcp_rover_toml`, with a consumer timeout of 5 s: this run is
    // longer than the others, and on a loaded machine a stall of either process past
    // 0.5 s trips the supervisor (correctly: "heartbeat lost") before the plan is done.
    let mut cfg = axel_hw::config::RoverConfig::axel2();
    cfg.heartbeat_ms = (HB_S * 1e3) as u16;
    cfg.heartbeat_timeout_ms = 5000;
    let config = dir.path().join("rover.toml");
    std::fs::write(&config, cfg.to_toml()).unwrap();
    let plan = dir.path().join("plan.json");
    let targets = [([-0.1, 0.0], 230.0), ([-0.2, 0.05], 260.0)];
    std::fs::write(
        &plan,
        r#"{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [-0.1, 0.0], "tension_n": 230.0},
                                             {"p_in_slope_m": [-0.2, 0.05], "tension_n": 260.0}]}"#,
    )
    .unwrap();
    // The devices' simulated seconds: enabling and the plan take about 4 s of them. The
    // master's time per waypoint is wall-clock time, and a debug build of the devices on a
    // loaded machine may run several times slower than the wall clock (their report's
    // `slipped_ms`): 60 s.
    let (devices, bus) = spawn_devices(&config, &["--seconds", "8"]);
    let mut args = vec!["--seconds", "60", "--plan"];
    let plan_arg = plan.to_str().unwrap();
    args.push(plan_arg);
    let run = hw_run(&bus, &config, &args);
    let dev = devices_report(devices);
    let w = run["waypoints"].as_array().unwrap();
    assert_eq!(w.len(), 2, "{run}");
    for (k, (at, predicted)) in w.iter().zip(targets) {
        assert_eq!(k["reached"], true, "{k}\n{run}");
        let p = &k["p_in_slope_m"];
        assert!(
            (f(&p[0]) - at[0]).hypot(f(&p[1]) - at[1]) < axel_hw::executor::ARRIVAL_M,
            "{k}"
        );
        assert!(
            f(&k["max_cross_track_m"]) <= axel_hw::executor::CROSS_TRACK_BOUND_M,
            "{k}"
        );
        assert!(
            (f(&k["measured_n"]) - predicted).abs() < 0.15 * predicted,
            "{k}"
        );
        // The anchor point is the plan's word on a real rover: a₀, not measured.
        assert_eq!(k["anchor_in_slope_m"], serde_json::json!([0.0, 0.0]), "{k}");
        assert_eq!(k["anchor_measured"], false, "{k}");
    }
    assert_eq!(run["events"].as_array().unwrap().len(), 0, "{run}");
    // The plant's truth, which the master never sees: the rover went down-slope past the
    // first waypoint. (Not exactly where the odometry says: where the plant's wheels slip,
    // turning while the tether pulls, wheel odometry cannot see it.)
    let (odo, truth) = (&run["end_in_slope_m"], &dev["end_in_slope_m"]);
    assert!(
        f(&truth[0]) < targets[0].0[0],
        "odometry {odo}, the plant's {truth}"
    );
    // Shut down at the end, on both sides.
    for s in [states(&run["drives"]), states(&dev["drive_states"])] {
        assert!(s.iter().all(|s| s == "ready-to-switch-on"), "{s:?}");
    }
    // A plan belongs with the executor's options, not with --speed.
    let out = axel()
        .args(["hw", "run", "--bus", &bus, "--speed", "0.1", "--config"])
        .arg(&config)
        .arg("--plan")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speed"));
}
