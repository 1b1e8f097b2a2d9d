//! `axel hw`: the rover's hardware over CAN — the simulated rover (`sim`), its devices alone
//! for an external master (`devices`), the master on a real bus (`run`), a log summary
//! (`log`) and the CANopen tools (`sdo`, `nmt`, `dump`).
//! Everything here parses, calls axel-hw and formats.
//!
//! May touch: axel-hw and the output helpers.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use axel_hw::bus::address::BusAddress;
use axel_hw::bus::slcan_gateway::SlcanGateway;
use axel_hw::bus::{BusEvent, CanBus};
use axel_hw::canopen::NmtCommand;
use axel_hw::canopen::sdo::{self, RealTime};
use axel_hw::canopen::value::{self, DataType};
use axel_hw::config::RoverConfig;
use axel_hw::executor::{self, Leg, PlanInput};
use axel_hw::mcap_log::{self, McapLog};
use axel_hw::realtime::RunOptions;
use axel_hw::sim::campaign;
use axel_hw::sim::devices;
use axel_hw::sim::fault::{ALL_KINDS, FaultSpec};
use axel_hw::sim::rover::{SimOptions, SimRover, World};
use axel_hw::sim::session;
use clap::{Args, Subcommand};
use serde::Serialize;

use super::output::Output;

/// `axel hw ...`
#[derive(Debug, Args)]
pub struct HwArgs {
    #[command(subcommand)]
    pub command: HwCommand,
}

/// The hardware subcommands.
#[derive(Debug, Subcommand)]
pub enum HwCommand {
    /// Run the simulated rover (drives, load cell, anchor on a virtual bus, axel-dyn plant).
    Sim(SimArgs),
    /// Serve the simulated devices (drives, load cell, anchor, plant) with no master, as an
    /// SLCAN adapter over TCP, for `axel hw run` or other tools to drive.
    Devices(DevicesArgs),
    /// Run the master on a real bus with a rover description.
    Run(RunArgs),
    /// Summarise an MCAP log.
    Log(LogArgs),
    /// Read or write an object by SDO.
    Sdo(SdoArgs),
    /// Send an NMT command.
    Nmt(NmtArgs),
    /// Print frames as they arrive.
    Dump(DumpArgs),
}

/// `axel hw sim`
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Simulated seconds (with --plan: the time allowed per waypoint).
    #[arg(long, default_value_t = 5.0)]
    pub seconds: f64,
    /// Inject a fault: KIND@SECONDS (heartbeat-loss, bus-off, emcy, sensor-stuck,
    /// tension-spike, anchor-slip); repeatable.
    #[arg(long)]
    pub fault: Vec<String>,
    /// Record frames and telemetry to this MCAP file.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Follow this plan in x and y — a `plan.json` of `axel plan` (the leg of --leg), or the
    /// executor's own JSON: `{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [x, y],
    /// "tension_n": T, "anchor_in_slope_m": [x, y]}]}` (slope frame, x up-slope, y across,
    /// metres from the rover's start; the wrapped anchor optional, from a₀) — reporting per
    /// waypoint the cross-track error, the measured against the predicted tension, the
    /// anchor point the tether pulled from (`anchor_in_slope_m`, from a₀) and whether a
    /// wrap or an unwrap the plan asked for is still pending (`wrap_pending`,
    /// `unwrap_pending`), instead of driving at --speed.
    #[arg(long, conflicts_with_all = ["runs", "serve_slcan"])]
    pub plan: Option<PathBuf>,
    /// Which part of a `plan.json` of `axel plan` to follow: `descent`, `ascent` (from the
    /// goal back up, the tether unwrapping its intermediate anchors; it ends at the last
    /// waypoint on at least 3 m of tether) or `round-trip` (both).
    #[arg(long, default_value = "descent", value_parser = parse_leg)]
    pub leg: Leg,
    /// Where to start on a `plan.json` of `axel plan`: the index of the waypoint of the leg
    /// (counted along it: on the round trip the descent's, then the ascent's) the simulated
    /// plant is set up at (the planner's default rover, Axel 2 under lunar gravity; that
    /// waypoint's slope; a₀ and any wrap where the plan has them). By default the first
    /// whose tether from a₀ is at least 3 m long, on the ascent its first (the goal).
    #[arg(long)]
    pub plan_start: Option<usize>,
    /// Follow at most this many waypoints of the leg (from the start; default: to its end).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub plan_count: Option<u64>,
    /// Driving speed along a `plan.json`'s leg, m/s.
    #[arg(long, default_value_t = 0.1)]
    pub plan_speed_m_s: f64,
    /// Seed of noise, latency jitter and fault timing.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Down-slope driving speed, m/s.
    #[arg(long, default_value_t = 0.1)]
    pub speed: f64,
    /// Slope, degrees.
    #[arg(long, default_value_t = 30.0)]
    pub slope_deg: f64,
    /// Rover description (TOML; default: Axel 2).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Pace the simulation to the wall clock.
    #[arg(long)]
    pub realtime: bool,
    /// Serve the simulated bus as an SLCAN adapter over TCP at this address (implies
    /// --realtime), e.g. 127.0.0.1:0; the address is printed on stderr.
    #[arg(long)]
    pub serve_slcan: Option<String>,
    /// Fault campaign: this many seeded runs per fault kind given (or every kind), reporting
    /// latency p50/p99 instead of one session.
    #[arg(long)]
    pub runs: Option<usize>,
}

/// `axel hw devices`
#[derive(Debug, Args)]
pub struct DevicesArgs {
    /// Serve the devices' bus as an SLCAN adapter over TCP at this address, e.g.
    /// 127.0.0.1:0; the address is printed on stderr.
    #[arg(long)]
    pub serve_slcan: String,
    /// Simulated seconds to run, paced to the wall clock (longer in wall time when the
    /// process falls behind and simulated time slips).
    #[arg(long, default_value_t = 30.0)]
    pub seconds: f64,
    /// Inject a fault KIND@SECONDS, seconds after the drives first reach operation enabled
    /// (heartbeat-loss, emcy, sensor-stuck, tension-spike, anchor-slip); repeatable.
    #[arg(long)]
    pub fault: Vec<String>,
    /// Rover description (TOML; default: Axel 2): node ids and heartbeat time.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Seed of sensor noise, latency jitter and the faulting drive.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Slope, degrees.
    #[arg(long, default_value_t = 30.0)]
    pub slope_deg: f64,
    /// How long an enabled drive waits for its next RPDO before it stops itself, ms.
    #[arg(long, default_value_t = 20)]
    pub rpdo_timeout_ms: u64,
}

/// `axel hw run`
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Bus address: socketcan:IFACE, slcan:/dev/DEVICE, slcan+tcp://HOST:PORT.
    #[arg(long)]
    pub bus: String,
    /// Rover description (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// Seconds to run (after configuration).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Down-slope driving speed, m/s, from 0.5 s after the drives are enabled (ramped at
    /// --accel).
    #[arg(long, default_value_t = 0.0)]
    pub speed: f64,
    /// Acceleration up to --speed, m/s².
    #[arg(long, default_value_t = 0.25)]
    pub accel: f64,
    /// Press the operator stop this many seconds after the drives are enabled.
    #[arg(long)]
    pub stop_at: Option<f64>,
    /// Record to this MCAP file.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// SCHED_FIFO priority of the control cycle's thread, 1-99 (0: normal scheduling). Where
    /// the OS refuses (no CAP_SYS_NICE or RLIMIT_RTPRIO), the run goes on with normal
    /// scheduling and says so.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: u8,
}

/// `axel hw log`
#[derive(Debug, Args)]
pub struct LogArgs {
    /// The MCAP file.
    pub file: PathBuf,
}

/// `axel hw sdo`
#[derive(Debug, Args)]
pub struct SdoArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// Node id.
    #[arg(long)]
    pub node: u8,
    /// Data type for writing (and for showing a read).
    #[arg(long = "type", global = true)]
    pub ty: Option<String>,
    #[command(subcommand)]
    pub op: SdoOp,
}

/// SDO operations.
#[derive(Debug, Subcommand)]
pub enum SdoOp {
    /// Read INDEX[:SUB].
    Read {
        /// e.g. 0x1018:1
        object: String,
    },
    /// Write VALUE to INDEX[:SUB] (needs --type).
    Write {
        /// e.g. 0x6040:0
        object: String,
        /// The value.
        value: String,
    },
}

/// `axel hw nmt`
#[derive(Debug, Args)]
pub struct NmtArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// start, stop, pre-op, reset, reset-comm.
    pub command: String,
    /// Node id (0 = all).
    pub node: u8,
}

/// `axel hw dump`
#[derive(Debug, Args)]
pub struct DumpArgs {
    /// Bus address.
    #[arg(long)]
    pub bus: String,
    /// Stop after this many frames.
    #[arg(long)]
    pub count: Option<usize>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// Runs `axel hw`.
pub fn run(args: &HwArgs, out: &Output) -> anyhow::Result<()> {
    match &args.command {
        HwCommand::Sim(a) => sim(a, out),
        HwCommand::Devices(a) => devices(a, out),
        HwCommand::Run(a) => run_master(a, out),
        HwCommand::Log(a) => log(a, out),
        HwCommand::Sdo(a) => sdo_tool(a, out),
        HwCommand::Nmt(a) => nmt(a, out),
        HwCommand::Dump(a) => dump(a, out),
    }
}

fn load_config(path: Option<&PathBuf>) -> anyhow::Result<RoverConfig> {
    match path {
        None => Ok(RoverConfig::axel2()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            RoverConfig::from_toml(&text).with_context(|| format!("in {}", p.display()))
        }
    }
}

fn open_bus(address: &str) -> anyhow::Result<Box<dyn CanBus>> {
    let a: BusAddress = address.parse()?;
    Ok(a.open()?)
}

fn sim(a: &SimArgs, out: &Output) -> anyhow::Result<()> {
    check_seconds("--seconds", a.seconds)?;
    let faults: Vec<FaultSpec> = a
        .fault
        .iter()
        .map(|f| f.parse())
        .collect::<Result<_, _>>()?;
    let cfg = load_config(a.config.as_ref())?;
    if let Some(runs) = a.runs {
        if runs == 0 {
            bail!("--runs must be at least 1");
        }
        let kinds: Vec<_> = if faults.is_empty() {
            ALL_KINDS.to_vec()
        } else {
            faults.iter().map(|f| f.kind).collect()
        };
        let at = faults.first().map_or(0.3, |f| f.at_s);
        let progress = out.spinner("fault campaign");
        let stats = kinds
            .iter()
            .map(|&k| campaign::run(&cfg, k, runs, a.seed, at))
            .collect::<Result<Vec<_>, _>>()?;
        progress.finish();
        return out.emit(&stats, || {
            let mut s =
                String::from("kind            runs stopped  p50 ms  p99 ms  max ms  detect p50 ms");
            for c in &stats {
                let _ = write!(
                    s,
                    "\n{:<15} {:>4} {:>7} {:>7.2} {:>7.2} {:>7.2} {:>8.2}",
                    c.kind.name(),
                    c.runs,
                    c.stopped_runs,
                    c.p50_ms,
                    c.p99_ms,
                    c.max_ms,
                    c.detection_p50_ms
                );
            }
            s
        });
    }
    if let Some(path) = &a.plan {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let rover = axel_plan::PlanParams::default().rover;
        let (mut plan, setup) =
            PlanInput::with_plant(&text, a.plan_speed_m_s, a.leg, a.plan_start, &rover)
                .with_context(|| format!("in {}", path.display()))?;
        if let Some(n) = a.plan_count {
            plan.waypoints
                .truncate(usize::try_from(n).unwrap_or(usize::MAX));
        }
        let mut rover =
            executor::rover_to_follow(cfg, &plan, setup, a.slope_deg.to_radians(), a.seed, faults)
                .context("starting the simulated rover")?;
        let reports = executor::execute(&mut rover, &plan, a.seconds)?;
        let value = serde_json::json!({"waypoints": reports, "events": rover.master.events(), "faults": rover.outcomes()});
        return out.emit(&value, || {
            let mut s =
                String::from("waypoint reached   t s  predicted N  measured N  max error N  cross-track max/RMS m  tether from (m from a0)");
            for w in &reports {
                let [ax, ay] = w.anchor_in_slope_m;
                let pending = match (w.wrap_pending, w.unwrap_pending) {
                    (true, _) => ", wrap pending",
                    (_, true) => ", unwrap pending",
                    _ => "",
                };
                let _ = write!(
                    s,
                    "\n{:>8} {:>7} {:>5.2} {:>12.1} {:>11.1} {:>12.1}  {:.3}/{:.3}  ({ax:.2}, {ay:.2}){pending}",
                    w.index,
                    w.reached,
                    w.t_s,
                    w.predicted_n,
                    w.measured_n,
                    w.max_error_n,
                    w.max_cross_track_m,
                    w.rms_cross_track_m
                );
            }
            s
        });
    }
    let opts = SimOptions {
        seed: a.seed,
        slope: a.slope_deg.to_radians(),
        drive_speed: a.speed,
        record: a.record.is_some(),
        ..SimOptions::default()
    };
    let mut rover = SimRover::new(cfg, opts).context("starting the simulated rover")?;
    for f in faults {
        rover.add_fault(f);
    }
    let gateway = match &a.serve_slcan {
        Some(bind) => {
            let g = SlcanGateway::serve(rover.bus(), bind)?;
            eprintln!("serving SLCAN on {}", g.addr());
            let _ = std::io::stderr().flush();
            Some(g)
        }
        None => None,
    };
    let mut log = a.record.as_ref().map(|p| McapLog::create(p)).transpose()?;
    let progress = out.spinner("simulating");
    let report = session::run(
        &mut rover,
        a.seconds,
        a.realtime || gateway.is_some(),
        log.as_mut(),
    )?;
    progress.finish();
    if let Some(l) = log {
        l.finish()?;
    }
    drop(gateway);
    out.emit(&report, || {
        let t = &report.tension;
        let mut s = format!(
            "simulated {:.2} s: drove {:.3} m down-slope; tension {:.1}..{:.1} N (mean {:.1}), {:.1} % in band {:.0}..{:.0} N\n{} frames, bus load {:.1} % of 1 Mbit/s",
            report.seconds, report.travel_m, t.min_n, t.max_n, t.mean_n, 100.0 * t.in_band, t.band_n.0, t.band_n.1, report.frames, report.bus_load_percent_1mbit
        );
        for f in &report.faults {
            let _ = write!(s,
                "\nfault {} at {:.4} s: {} — quick stop of all drives {}",
                f.kind,
                f.injected_s,
                f.event.map_or("no supervisor event".to_owned(), |e| format!("{:?} after {:.2} ms", e.cause, f.detection_ms.unwrap_or(f64::NAN))),
                match (f.latency_ms, f.already_stopped) {
                    (Some(l), _) => format!("acknowledged {l:.2} ms after the fault"),
                    (None, true) => "already stopped by an earlier cause".to_owned(),
                    (None, false) => "NOT acknowledged".to_owned(),
                }
            );
        }
        s
    })
}

/// `--leg`: a leg's name.
fn parse_leg(s: &str) -> Result<Leg, String> {
    s.parse().map_err(|e: axel_hw::HwError| e.to_string())
}

fn check_seconds(name: &str, s: f64) -> anyhow::Result<()> {
    if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
        bail!("{name} {s} must be in (0, 3600]");
    }
    Ok(())
}

fn devices(a: &DevicesArgs, out: &Output) -> anyhow::Result<()> {
    check_seconds("--seconds", a.seconds)?;
    if a.rpdo_timeout_ms == 0 {
        bail!("--rpdo-timeout-ms must be at least 1");
    }
    let faults: Vec<FaultSpec> = a
        .fault
        .iter()
        .map(|f| f.parse())
        .collect::<Result<_, _>>()?;
    devices::check_faults(&faults)?;
    let cfg = load_config(a.config.as_ref())?;
    let opts = SimOptions {
        seed: a.seed,
        slope: a.slope_deg.to_radians(),
        ..SimOptions::default()
    };
    let mut world = World::new(&cfg, &opts, Duration::from_millis(a.rpdo_timeout_ms))
        .context("starting the simulated devices")?;
    let gateway = SlcanGateway::serve(world.bus(), &a.serve_slcan)?;
    eprintln!("serving SLCAN on {}", gateway.addr());
    let _ = std::io::stderr().flush();
    let report = devices::run(&mut world, a.seconds, &faults, cfg.tension.band_n, a.seed)?;
    drop(gateway);
    out.emit(&report, || {
        let t = &report.tension;
        format!(
            "devices ran {:.2} s (slipped {:.1} ms): drives enabled at {}, drove {:.3} m down-slope; tension while enabled {:.1}..{:.1} N, {:.1} % in band; drives at the end {:?}; {} frames",
            report.seconds,
            report.slipped_ms,
            report.enabled_at_s.map_or("never".to_owned(), |s| format!("{s:.3} s")),
            report.travel_m,
            t.min_n,
            t.max_n,
            100.0 * t.in_band,
            report.drive_states,
            report.frames
        )
    })
}

fn run_master(a: &RunArgs, out: &Output) -> anyhow::Result<()> {
    check_seconds("--seconds", a.seconds)?;
    if !(a.speed.is_finite() && a.speed.abs() <= 1.0) {
        bail!("--speed {} must be within ±1 m/s", a.speed);
    }
    if !(a.accel.is_finite() && a.accel > 0.0 && a.accel <= 10.0) {
        bail!("--accel {} must be in (0, 10] m/s²", a.accel);
    }
    if let Some(s) = a.stop_at {
        check_seconds("--stop-at", s)?;
    }
    let cfg = load_config(Some(&a.config))?;
    let bus = open_bus(&a.bus)?;
    let mut log = a.record.as_ref().map(|p| McapLog::create(p)).transpose()?;
    if let Some(l) = log.as_mut() {
        l.add_hardware_topics()?;
    }
    let opts = RunOptions {
        seconds: a.seconds,
        drive_speed: a.speed,
        drive_from_s: 0.5,
        accel_m_s2: a.accel,
        operator_stop_s: a.stop_at,
        rt_priority: a.rt_priority,
    };
    let report = axel_hw::realtime::run_hardware(bus, cfg, opts, log.as_mut())?;
    if let Some(l) = log {
        l.finish()?;
    }
    out.emit(&report, || {
        let t = &report.tension;
        let mut s = format!(
            "{} cycles ({}), start jitter p50 {:.1} µs, p99 {:.1} µs; drives enabled {}; tension {:.1}..{:.1} N ({:.1} % in band)",
            report.cycles,
            report.scheduling.describe(),
            report.jitter_p50_us,
            report.jitter_p99_us,
            report.enabled_at_s.map_or("never".to_owned(), |s| format!("after {s:.3} s")),
            t.min_n,
            t.max_n,
            100.0 * t.in_band
        );
        if let Some(e) = &report.trip {
            let _ = write!(
                s,
                "\nsupervisor: {:?} at {:.3} s; quick stop {}",
                e.cause,
                e.t_s,
                report
                    .quick_stop_latency_ms
                    .map_or("NOT acknowledged".to_owned(), |l| format!("acknowledged after {l:.2} ms"))
            );
        }
        s
    })
}

fn log(a: &LogArgs, out: &Output) -> anyhow::Result<()> {
    let s = mcap_log::summarize(&a.file)?;
    out.emit(&s, || {
        let mut t = format!(
            "{}{}",
            a.file.display(),
            if s.complete {
                ""
            } else {
                " (truncated: read up to its last complete chunk)"
            }
        );
        for topic in &s.topics {
            let _ = write!(
                t,
                "\n{:<20} {:>8} messages  {:.3}..{:.3} s",
                topic.topic, topic.count, topic.first_s, topic.last_s
            );
        }
        for e in &s.events {
            let _ = write!(t, "\nsupervisor: {e}");
        }
        t
    })
}

#[derive(Serialize)]
struct SdoReport {
    node: u8,
    index: u16,
    subindex: u8,
    bytes: String,
    value: String,
}

fn sdo_tool(a: &SdoArgs, out: &Output) -> anyhow::Result<()> {
    let ty: Option<DataType> = a.ty.as_deref().map(str::parse).transpose()?;
    let mut t = RealTime::new(open_bus(&a.bus)?);
    let (object, data) = match &a.op {
        SdoOp::Read { object } => {
            let (index, sub) = value::parse_object(object)?;
            let data = sdo::read(&mut t, a.node, index, sub)?;
            ((index, sub), data)
        }
        SdoOp::Write { object, value: v } => {
            let (index, sub) = value::parse_object(object)?;
            let Some(ty) = ty else {
                bail!("writing needs --type (u8, u16, u32, i8, i16, i32, str, hex, ...)")
            };
            let data = value::encode(ty, v)?;
            sdo::write(&mut t, a.node, index, sub, &data)?;
            ((index, sub), data)
        }
    };
    let report = SdoReport {
        node: a.node,
        index: object.0,
        subindex: object.1,
        bytes: value::to_hex(&data),
        value: value::format(ty, &data)?,
    };
    out.emit(&report, || report.value.clone())
}

fn nmt(a: &NmtArgs, out: &Output) -> anyhow::Result<()> {
    let cmd = NmtCommand::parse(&a.command)?;
    if a.node > 127 {
        bail!("node {} is not 0 (all) or 1–127", a.node);
    }
    let mut bus = open_bus(&a.bus)?;
    let frame = cmd.frame(a.node);
    bus.send(&frame)?;
    out.emit(&serde_json::json!({"sent": frame.to_string()}), || {
        format!("sent {frame}")
    })
}

fn dump(a: &DumpArgs, out: &Output) -> anyhow::Result<()> {
    let mut bus = open_bus(&a.bus)?;
    let start = Instant::now();
    let end = a
        .seconds
        .map(|s| start + Duration::from_secs_f64(s.max(0.0)));
    let mut n = 0usize;
    let mut stdout = std::io::stdout().lock();
    while a.count.is_none_or(|c| n < c) {
        let wait = end.map_or(Duration::from_millis(100), |e| {
            e.saturating_duration_since(Instant::now())
                .min(Duration::from_millis(100))
        });
        if end.is_some_and(|e| Instant::now() >= e) {
            break;
        }
        match bus.receive(wait)? {
            Some(BusEvent::Frame(f)) => {
                n += 1;
                let t = start.elapsed().as_secs_f64();
                if out.json {
                    writeln!(
                        stdout,
                        "{}",
                        serde_json::json!({"t": t, "frame": f.to_string()})
                    )?;
                } else {
                    writeln!(stdout, "({t:.6}) {} {f}", bus.name())?;
                }
            }
            Some(BusEvent::Error(e)) => writeln!(stdout, "error frame: {e:?}")?,
            None => {}
        }
    }
    Ok(())
}
