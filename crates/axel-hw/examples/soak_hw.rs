//! The hardware soak (issue 27): the `axel hw sim` session — the real master driving the
//! simulated rover down its slope, recorded to MCAP — paced to the wall clock for an hour of
//! simulated time, with a fault of a random kind (every kind of `ALL_KINDS`) at a random
//! time every few minutes. After each fault: the trip is detected, the device repaired
//! (`SimRover::repair`), a few seconds waited, a fault reset given; the supervisor must
//! re-arm and every drive return to operation enabled, and driving goes on.
//!
//! Requirements checked (exit status 1 if any fails, 2 on bad arguments):
//! - every fault quick-stopped within 20 ms of simulated time (fault → last drive's
//!   quick-stop acknowledgement of the fault's own trip, `SimRover::outcomes`);
//! - the supervisor re-armed after every fault, the drives enabled again within 100 ms of
//!   the reset (four controlwords at 2 ms cycles need 8 ms);
//! - resident memory flat: the least-squares slope of VmRSS, sampled every simulated minute
//!   (`--rss-every`), after the warm-up (the first 5 minutes), at most
//!   [`RSS_SLOPE_MAX_KIB_PER_H`] (judged on runs of 10 minutes or more, reported on any);
//! - the MCAP whole: read back to its end with the mcap crate's streaming reader (chunk CRCs
//!   checked), as many messages as were written, its summary present and counting the same.
//!
//! Prints progress every simulated minute on stderr and a JSON summary on stdout.
//!
//! Run (see the README): `cargo run --release -p axel-hw --example soak_hw -- [--seconds S]
//! [--no-realtime] [--seed N] [--fault-every S] [--hold S] [--rss-every S] [--mcap PATH]`;
//! defaults: 3600 s, paced to the wall clock, seed 0, a fault every 120 s on average (uniform
//! 60–180 s after the last re-arm), 3 s held stopped before the reset, resident memory
//! sampled every 60 s of simulated time, `target/soak_hw.mcap`.
//!
//! An example rather than a bench: `cargo bench` runs every bench of a package, and this
//! one takes an hour; an example is compiled by the crate's `cargo test` (so it cannot rot)
//! but only runs when asked for, and builds axel-hw's dependencies only.

#![allow(clippy::print_stdout, reason = "a test program reports on stdout")]
#![allow(clippy::print_stderr, reason = "progress goes to stderr")]

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use axel_hw::config::RoverConfig;
use axel_hw::mcap_log::McapLog;
use axel_hw::sim::fault::{ALL_KINDS, FaultKind, FaultSpec};
use axel_hw::sim::rover::{SimOptions, SimRover};
use axel_hw::sim::session::Session;
use serde::Serialize;

/// The quick-stop requirement \[ms\] (issue 27, as `tests/sim_rover.rs` checks it).
const QUICK_STOP_MAX_MS: f64 = 20.0;
/// How long a fault may take to trip the supervisor and have every drive acknowledge
/// \[s\]: far beyond the requirement, so that a late stop is measured, not cut off.
const TRIP_TIMEOUT_S: f64 = 1.0;
/// How long after the reset the drives may take to be enabled again \[s\].
const ENABLE_TIMEOUT_S: f64 = 0.1;
/// Flat memory \[KiB/h\]. What grows by design is the MCAP writer's chunk index (one entry
/// per chunk, kept for the summary: its fixed fields, a map of 3 channels' message-index
/// offsets and the allocator's overhead, a few hundred bytes; a chunk every 0.5 s of wall
/// time, or each MiB, is ≤ 7200 chunks ≈ 2–3 MiB an hour) and a few records per fault (trips, events, EMCYs); a leak
/// of 8 bytes per 2 ms control cycle (1.8 M cycles an hour) would be 14 MiB/h, one of
/// 8 bytes per frame (≈ 20 M an hour) 150 MiB/h.
const RSS_SLOPE_MAX_KIB_PER_H: f64 = 8192.0;
/// The warm-up before the memory slope counts \[s\] of simulated time.
const WARMUP_S: f64 = 300.0;
/// Runs shorter than this \[s\] report the memory slope without judging it.
const MEMORY_JUDGED_FROM_S: f64 = 600.0;

struct Args {
    seconds: f64,
    realtime: bool,
    seed: u64,
    fault_every_s: f64,
    hold_s: f64,
    rss_every_s: f64,
    mcap: PathBuf,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        seconds: 3600.0,
        realtime: true,
        seed: 0,
        fault_every_s: 120.0,
        hold_s: 3.0,
        rss_every_s: 60.0,
        mcap: PathBuf::from("target/soak_hw.mcap"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "--no-realtime" {
            a.realtime = false;
            continue;
        }
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let positive = |v: &str| -> Result<f64, String> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or_else(|| format!("{flag} {v:?}: expected a positive number of seconds"))
        };
        match flag.as_str() {
            "--seconds" => a.seconds = positive(&value)?,
            "--fault-every" => a.fault_every_s = positive(&value)?,
            "--hold" => a.hold_s = positive(&value)?,
            "--rss-every" => a.rss_every_s = positive(&value)?,
            "--seed" => {
                a.seed = value
                    .parse()
                    .map_err(|_| format!("--seed {value:?}: expected an unsigned integer"))?;
            }
            "--mcap" => a.mcap = PathBuf::from(value),
            _ => {
                return Err(format!(
                    "unknown option {flag:?}; options: --seconds S, --no-realtime, --seed N, \
                     --fault-every S, --hold S, --rss-every S, --mcap PATH"
                ));
            }
        }
    }
    Ok(a)
}

/// Resident set size \[KiB\] (VmRSS of /proc/self/status).
fn rss_kib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// CPU time of this process so far \[s\] (utime + stime of /proc/self/stat, at the usual
/// 100 ticks a second).
fn cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Least-squares slope of y over x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return f64::NAN;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    axel_hw::control::percentile::percentile(sorted, p)
}

/// What the soak saw of one fault.
#[derive(Debug, Clone, Serialize)]
struct FaultRecord {
    kind: FaultKind,
    injected_s: f64,
    cause: Option<String>,
    latency_ms: Option<f64>,
    detection_ms: Option<f64>,
    repaired_device: bool,
    /// Fault resets refused before one re-armed (a standing cause).
    resets_refused: usize,
    re_armed: bool,
    /// Fault reset → every drive in operation enabled \[ms\] of simulated time.
    re_enabled_ms: Option<f64>,
}

/// The MCAP read back.
#[derive(Debug, Serialize)]
struct McapCheck {
    path: String,
    bytes: u64,
    written: u64,
    read: u64,
    per_topic: BTreeMap<String, u64>,
    summary_present: bool,
    summary_message_count: Option<u64>,
    summary_chunk_count: Option<u32>,
    error: Option<String>,
}

fn read_back(path: &Path, written: u64) -> McapCheck {
    let mut check = McapCheck {
        path: path.display().to_string(),
        bytes: std::fs::metadata(path).map_or(0, |m| m.len()),
        written,
        read: 0,
        per_topic: BTreeMap::new(),
        summary_present: false,
        summary_message_count: None,
        summary_chunk_count: None,
        error: None,
    };
    if let Err(e) = stream_messages(path, &mut check) {
        check.error = Some(format!("reading the messages: {e}"));
    }
    match read_summary(path) {
        Ok(Some(s)) => {
            check.summary_present = true;
            check.summary_message_count = s.stats.as_ref().map(|s| s.message_count);
            check.summary_chunk_count = s.stats.as_ref().map(|s| s.chunk_count);
        }
        Ok(None) => {}
        Err(e) => {
            check
                .error
                .get_or_insert(format!("reading the summary: {e}"));
        }
    }
    check
}

/// Every message of the file, streamed from disk (the file is gigabytes), chunk CRCs checked.
fn stream_messages(path: &Path, check: &mut McapCheck) -> Result<(), Box<dyn std::error::Error>> {
    use mcap::records::Record;
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let mut file = File::open(path)?;
    let mut reader = LinearReader::new_with_options(LinearReaderOptions {
        validate_chunk_crcs: true,
        ..LinearReaderOptions::default()
    });
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(n) => {
                let got = file.read(reader.insert(n))?;
                reader.notify_read(got);
            }
            LinearReadEvent::Record { opcode, data } => match mcap::parse_record(opcode, data)? {
                Record::Channel(c) => {
                    topics.insert(c.id, c.topic);
                }
                Record::Message { header, .. } => {
                    *counts.entry(header.channel_id).or_default() += 1;
                    check.read += 1;
                }
                _ => {}
            },
        }
    }
    for (id, n) in counts {
        let topic = topics
            .get(&id)
            .cloned()
            .unwrap_or_else(|| format!("channel {id}"));
        check.per_topic.insert(topic, n);
    }
    Ok(())
}

/// The summary section, read from the file's end.
fn read_summary(path: &Path) -> Result<Option<mcap::Summary>, Box<dyn std::error::Error>> {
    use mcap::sans_io::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
    let mut file = File::open(path)?;
    let len = file.metadata()?.len();
    let mut reader =
        SummaryReader::new_with_options(SummaryReaderOptions::default().with_file_size(len));
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(n) => {
                let got = file.read(reader.insert(n))?;
                reader.notify_read(got);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

/// Where the fault cycle stands.
enum Phase {
    /// Driving until the next fault.
    Driving { fault_at_s: f64 },
    /// The fault is scheduled; waiting for its trip and every drive's acknowledgement.
    AwaitTrip {
        index: usize,
        since_s: f64,
        trips_before: usize,
    },
    /// Stopped, repaired; the fault reset is due at `reset_at_s`.
    Held { index: usize, reset_at_s: f64 },
    /// Reset given; waiting for every drive in operation enabled.
    ReEnabling { index: usize, reset_s: f64 },
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("soak_hw: {e}");
            return ExitCode::from(2);
        }
    };
    match soak(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("soak_hw: {e}");
            ExitCode::FAILURE
        }
    }
}

#[allow(clippy::too_many_lines, reason = "one loop, read top to bottom")]
fn soak(a: &Args) -> Result<bool, Box<dyn std::error::Error>> {
    if let Some(dir) = a.mcap.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let wall0 = Instant::now();
    let cpu0 = cpu_s();
    let opts = SimOptions {
        seed: a.seed,
        record: true,
        ..SimOptions::default()
    };
    let mut rover = SimRover::new(RoverConfig::axel2(), opts)?;
    let mut log = McapLog::create(&a.mcap)?;
    let mut session = Session::start(&rover, Some(&mut log))?;
    let mut rng = fastrand::Rng::with_seed(a.seed ^ 0x50AC_0000_0000_0027);
    let gap = |rng: &mut fastrand::Rng| a.fault_every_s * (0.5 + rng.f64());
    let t_start = rover.now().as_secs_f64();
    // The last fault must leave room to stop, hold, reset and re-enable before the end.
    let last_fault_s = t_start + a.seconds - (TRIP_TIMEOUT_S + a.hold_s + 2.0);
    let mut phase = Phase::Driving {
        fault_at_s: t_start + gap(&mut rng),
    };
    let mut records: Vec<FaultRecord> = Vec::new();
    let mut problems: Vec<String> = Vec::new();
    let mut rss: Vec<(f64, f64)> = Vec::new();
    let mut next_sample_s = 0.0;
    let step = 0.01;
    while session.elapsed_s(&rover) + 1e-9 < a.seconds {
        session.advance(&mut rover, step, a.realtime, Some(&mut log))?;
        let now = rover.now().as_secs_f64();
        let elapsed = session.elapsed_s(&rover);
        if elapsed + 1e-9 >= next_sample_s {
            let kib = rss_kib().unwrap_or(f64::NAN);
            rss.push((elapsed, kib));
            let lag = elapsed - wall0.elapsed().as_secs_f64();
            eprintln!(
                "soak_hw: {:>6.0} s simulated, {:>6.0} s wall ({}), {} faults, {} re-armed, \
                 worst quick stop {:.2} ms, RSS {kib:.0} KiB, {} MCAP messages, problems {}",
                elapsed,
                wall0.elapsed().as_secs_f64(),
                if a.realtime {
                    format!("sim − wall {lag:+.2} s")
                } else {
                    "not paced".to_owned()
                },
                records.len(),
                records.iter().filter(|r| r.re_armed).count(),
                records
                    .iter()
                    .filter_map(|r| r.latency_ms)
                    .fold(f64::NAN, f64::max),
                log.messages_written(),
                problems.len(),
            );
            next_sample_s += a.rss_every_s;
        }
        phase = match phase {
            Phase::Driving { fault_at_s } if now >= fault_at_s && now <= last_fault_s => {
                let kind = ALL_KINDS[rng.usize(0..ALL_KINDS.len())];
                rover.add_fault(FaultSpec { kind, at_s: now });
                records.push(FaultRecord {
                    kind,
                    injected_s: f64::NAN,
                    cause: None,
                    latency_ms: None,
                    detection_ms: None,
                    repaired_device: false,
                    resets_refused: 0,
                    re_armed: false,
                    re_enabled_ms: None,
                });
                Phase::AwaitTrip {
                    index: records.len() - 1,
                    since_s: now,
                    trips_before: rover.master.trips().len(),
                }
            }
            Phase::AwaitTrip {
                index,
                since_s,
                trips_before,
            } => {
                let trips = rover.master.trips();
                let stopped = trips.len() > trips_before
                    && trips.last().is_some_and(|t| t.all_stopped_s.is_some());
                if stopped || now - since_s > TRIP_TIMEOUT_S {
                    if !stopped {
                        problems.push(format!(
                            "fault {index} ({}) at {since_s:.3} s: no quick stop of every \
                             drive within {TRIP_TIMEOUT_S} s (trips {:?})",
                            records[index].kind,
                            &trips[trips_before..]
                        ));
                    }
                    if let Some(o) = rover.outcomes().last() {
                        records[index].latency_ms = o.latency_ms;
                    }
                    records[index].repaired_device = rover.repair(records[index].kind);
                    Phase::Held {
                        index,
                        reset_at_s: now + a.hold_s,
                    }
                } else {
                    Phase::AwaitTrip {
                        index,
                        since_s,
                        trips_before,
                    }
                }
            }
            Phase::Held { index, reset_at_s } if now >= reset_at_s => {
                if rover.fault_reset() {
                    records[index].re_armed = true;
                    Phase::ReEnabling {
                        index,
                        reset_s: now,
                    }
                } else if records[index].resets_refused >= 10 {
                    problems.push(format!(
                        "fault {index} ({}): the supervisor did not re-arm after 10 resets \
                         0.1 s apart; standing {:?}",
                        records[index].kind,
                        rover.master.standing_causes()
                    ));
                    Phase::Driving {
                        fault_at_s: now + gap(&mut rng),
                    }
                } else {
                    records[index].resets_refused += 1;
                    Phase::Held {
                        index,
                        reset_at_s: now + 0.1,
                    }
                }
            }
            Phase::ReEnabling { index, reset_s } => {
                let armed = rover.master.supervisor.tripped().is_none();
                if armed && rover.drives_enabled() {
                    records[index].re_enabled_ms = Some((now - reset_s) * 1e3);
                    Phase::Driving {
                        fault_at_s: now + gap(&mut rng),
                    }
                } else if now - reset_s > ENABLE_TIMEOUT_S {
                    problems.push(format!(
                        "fault {index} ({}): {ENABLE_TIMEOUT_S} s after the reset the \
                         supervisor is {} and the drives are {:?}",
                        records[index].kind,
                        if armed { "armed" } else { "tripped again" },
                        rover.master.drives.map(|d| d.state)
                    ));
                    Phase::Driving {
                        fault_at_s: now + gap(&mut rng),
                    }
                } else {
                    Phase::ReEnabling { index, reset_s }
                }
            }
            other => other,
        };
    }
    let report = session.report(&rover);
    let wall_s = wall0.elapsed().as_secs_f64();
    let cpu_s = cpu_s().zip(cpu0).map(|(b, a)| b - a);
    // Each fault's own outcome, from its own trip.
    for (r, o) in records.iter_mut().zip(&report.faults) {
        r.injected_s = o.injected_s;
        r.cause = o.event.map(|e| e.cause.as_str().to_owned());
        r.latency_ms = o.latency_ms;
        r.detection_ms = o.detection_ms;
    }
    if report.faults.len() != records.len() {
        problems.push(format!(
            "{} faults injected, {} outcomes",
            records.len(),
            report.faults.len()
        ));
    }
    for (i, r) in records.iter().enumerate() {
        match r.latency_ms {
            Some(l) if l <= QUICK_STOP_MAX_MS => {}
            Some(l) => problems.push(format!(
                "fault {i} ({}) at {:.3} s: quick stop after {l:.2} ms > {QUICK_STOP_MAX_MS} ms",
                r.kind, r.injected_s
            )),
            None => problems.push(format!(
                "fault {i} ({}) at {:.3} s: no quick stop of its own",
                r.kind, r.injected_s
            )),
        }
        if !r.re_armed || r.re_enabled_ms.is_none() {
            problems.push(format!(
                "fault {i} ({}): re-armed {}, drives enabled again {:?}",
                r.kind, r.re_armed, r.re_enabled_ms
            ));
        }
    }
    // Any trip that no injected fault caused (a spurious one) is a problem too.
    let own_trips = records.iter().filter(|r| r.latency_ms.is_some()).count();
    let trips = rover.master.trips().len();
    if trips != own_trips {
        problems.push(format!(
            "{trips} trips for {own_trips} faults that tripped: {:?}",
            rover.master.trips()
        ));
    }
    let written = log.messages_written();
    log.finish()?;
    let read_t0 = Instant::now();
    let mcap = read_back(&a.mcap, written);
    let read_s = read_t0.elapsed().as_secs_f64();
    if let Some(e) = &mcap.error {
        problems.push(format!("MCAP: {e}"));
    }
    if mcap.read != written || mcap.summary_message_count != Some(written) || !mcap.summary_present
    {
        problems.push(format!(
            "MCAP: {written} messages written, {} read, summary {} counting {:?}",
            mcap.read,
            if mcap.summary_present {
                "present"
            } else {
                "missing"
            },
            mcap.summary_message_count
        ));
    }
    // The allocator and the buffers grow to their working size in the first minutes
    // (steps of 1–2 MiB in a 120 s run); the slope is judged after them, on runs long enough
    // to have at least five samples after them.
    let warmup_s = WARMUP_S;
    let after: Vec<(f64, f64)> = rss
        .iter()
        .filter(|p| p.0 >= warmup_s && p.1.is_finite())
        .map(|&(t, k)| (t / 3600.0, k))
        .collect();
    let rss_slope = slope(&after);
    let rss_judged = a.seconds >= MEMORY_JUDGED_FROM_S;
    if rss_judged && (rss_slope.is_nan() || rss_slope > RSS_SLOPE_MAX_KIB_PER_H) {
        problems.push(format!(
            "resident memory grows {rss_slope:.0} KiB/h after {warmup_s:.0} s (limit \
             {RSS_SLOPE_MAX_KIB_PER_H} KiB/h, {} samples after the warm-up)",
            after.len()
        ));
    }
    let mut lat: Vec<f64> = records.iter().filter_map(|r| r.latency_ms).collect();
    lat.sort_by(f64::total_cmp);
    let mut per_kind: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &records {
        *per_kind.entry(r.kind.name()).or_default() += 1;
    }
    let rss_values: Vec<f64> = rss.iter().map(|p| p.1).filter(|k| k.is_finite()).collect();
    let summary = serde_json::json!({
        "passed": problems.is_empty(),
        "problems": problems,
        "seed": a.seed,
        "simulated_s": report.seconds,
        "realtime": a.realtime,
        "wall_s": wall_s,
        "cpu_s": cpu_s,
        "cpu_fraction_of_one_core": cpu_s.map(|c| c / wall_s),
        "faults": records.len(),
        "faults_per_kind": per_kind,
        "quick_stop_ms": {
            "limit": QUICK_STOP_MAX_MS,
            "timed": lat.len(),
            "p50": percentile(&lat, 50.0),
            "max": lat.last().copied().unwrap_or(f64::NAN),
            "min": lat.first().copied().unwrap_or(f64::NAN),
        },
        "re_armed": records.iter().filter(|r| r.re_armed).count(),
        "drives_re_enabled": records.iter().filter(|r| r.re_enabled_ms.is_some()).count(),
        "re_enable_max_ms": records.iter().filter_map(|r| r.re_enabled_ms).fold(f64::NAN, f64::max),
        "resets_refused": records.iter().map(|r| r.resets_refused).sum::<usize>(),
        "trips": trips,
        "rss_kib": {
            "samples": rss.len(),
            "warmup_s": warmup_s,
            "judged": rss_judged,
            "slope_kib_per_h_after_warmup": rss_slope,
            "limit_kib_per_h": RSS_SLOPE_MAX_KIB_PER_H,
            "min": rss_values.iter().copied().fold(f64::NAN, f64::min),
            "max": rss_values.iter().copied().fold(f64::NAN, f64::max),
            "first": rss_values.first(),
            "last": rss_values.last(),
        },
        "mcap": mcap,
        "mcap_read_s": read_s,
        "travel_m": report.travel_m,
        "tension": report.tension,
        "frames": report.frames,
        "bus_load_percent_1mbit": report.bus_load_percent_1mbit,
        "fault_records": records,
    });
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(summary["passed"] == true)
}
