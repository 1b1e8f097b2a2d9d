//! `axel hw sim`: the simulated rover — a session (driving at --speed, faults, recording,
//! optionally served as an SLCAN adapter), a fault campaign (--runs) or a plan followed
//! (--plan). Parses, calls axel-hw's `sim` and formats.
//!
//! A session's and a followed plan's JSON reports, and the MCAP of `--record`, carry the
//! run's provenance (`run_provenance`); the campaign's report (a JSON array) does not.
//!
//! May touch: axel-hw's simulated rover, campaigns and plan following, the MCAP writer,
//! the run's provenance, the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use axel_hw::mcap_log::McapLog;
use axel_hw::sim::fault::FaultSpec;
use axel_hw::sim::rover::{SimOptions, SimRover};
use axel_hw::sim::{campaign, follow, session};
use clap::Args;

use super::follow::{FollowArgs, waypoint_table};
use super::gateway::{self, GatewayArgs};
use super::{check_seconds, load_config};
use crate::commands::output::Output;
use crate::commands::run_provenance::{Followed, MCAP_METADATA_NAME, RunProvenance};

/// `axel hw sim`
#[derive(Debug, Args, serde::Serialize)]
pub struct SimArgs {
    /// Simulated seconds (default 5). With --plan: the time allowed per waypoint (default:
    /// twice the longest step between the leg's waypoints at --plan-speed-m-s, plus 10 s, at
    /// most 600 s); a waypoint not reached in it, with no fault injected, fails the run
    /// (exit 1).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Inject a fault: KIND@SECONDS (heartbeat-loss, bus-off, emcy, sensor-stuck,
    /// tension-spike, anchor-slip); repeatable.
    #[arg(long)]
    pub fault: Vec<String>,
    /// Record frames and telemetry to this MCAP file (a session: not with --plan, --mission
    /// or --runs, which would record nothing).
    #[arg(long, conflicts_with_all = ["plan", "mission", "runs"])]
    pub record: Option<PathBuf>,
    /// The plan to follow (--plan) and which part of it.
    #[command(flatten)]
    pub follow: FollowArgs,
    /// Follow this mission (a `mission.json` of `axel mission`) on one simulated rover: every
    /// leg's retreat and descent, then the ascent home, the tether's wraps carried from leg to
    /// leg, at --plan-speed-m-s; reports per waypoint and per target (reached, arrival time,
    /// measured against predicted tension, tether out). A target not reached fails the run
    /// (exit 1). --seconds is the time per waypoint, as with --plan.
    #[arg(long, conflicts_with_all = ["plan", "runs", "serve_slcan"])]
    pub mission: Option<PathBuf>,
    /// With --mission: hold the rover at each target reached for this many simulated
    /// seconds (drive stopped, the tension loop on the plan's tension there), reporting the
    /// tension held and the drift (0: no dwell; the mission's own dwell_s is its plan's).
    #[arg(long, default_value_t = 0.0, requires = "mission")]
    pub dwell_s: f64,
    /// Seed of noise, latency jitter and fault timing.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Down-slope driving speed, m/s (negative: up-slope; within ±1). The supervisor stopping
    /// the rover with no fault injected fails the session (exit 1; not with --serve-slcan,
    /// whose clients may stop it).
    #[arg(
        long,
        default_value_t = 0.1,
        allow_negative_numbers = true,
        value_parser = super::drive_speed_m_s
    )]
    pub speed: f64,
    /// Slope, degrees (negative: the plane falls the other way).
    #[arg(
        long,
        default_value_t = 30.0,
        allow_negative_numbers = true,
        value_parser = crate::commands::angles::signed_slope_deg
    )]
    pub slope_deg: f64,
    /// Rover description (TOML; default: Axel 2).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Pace the simulation to the wall clock.
    #[arg(long)]
    pub realtime: bool,
    /// Serve the simulated bus as an SLCAN adapter over TCP at this address (implies
    /// --realtime), e.g. 127.0.0.1:0; the address is printed on stderr.
    #[arg(long, conflicts_with = "plan")]
    pub serve_slcan: Option<String>,
    /// Who may reach the SLCAN gateway.
    #[command(flatten)]
    pub gateway: GatewayArgs,
    /// Fault campaign: this many seeded runs per fault kind given (or every kind), reporting
    /// latency p50/p99 instead of one session.
    #[arg(long, conflicts_with = "plan", value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: Option<u64>,
}

/// The longest default time per waypoint, seconds: ten minutes of simulated driving (60 m
/// at the default 0.1 m/s; a planner's waypoints are 5 m apart).
const MAX_DEFAULT_TIME_PER_WAYPOINT_S: f64 = 600.0;

/// The time a waypoint of `input` is given by default: twice the longest step between two
/// waypoints (the first from the start) at the input's speed, plus 10 s for the turns, the
/// tension loop settling and the drives' enabling.
pub(super) fn default_time_per_waypoint_s(input: &axel_hw::executor::PlanInput) -> f64 {
    let mut from = [0.0, 0.0];
    let mut longest = 0.0_f64;
    for w in &input.waypoints {
        let p = w.p_in_slope_m;
        longest = longest.max((p[0] - from[0]).hypot(p[1] - from[1]));
        from = p;
    }
    let speed = input.speed_m_s.max(1e-3);
    (2.0 * longest / speed + 10.0).min(MAX_DEFAULT_TIME_PER_WAYPOINT_S)
}

/// Runs `axel hw sim`.
pub fn run(a: &SimArgs, out: &Output) -> anyhow::Result<()> {
    if let Some(s) = a.seconds {
        check_seconds("--seconds", s)?;
    }
    let seconds = a.seconds.unwrap_or(5.0);
    let faults: Vec<FaultSpec> = a
        .fault
        .iter()
        .map(|f| f.parse())
        .collect::<Result<_, _>>()?;
    let cfg = load_config(a.config.as_ref())?;
    if let Some(runs) = a.runs {
        let runs = usize::try_from(runs).context("--runs")?;
        let progress = out.spinner("fault campaign");
        let stats = campaign::run_kinds(&cfg, &faults, runs, a.seed)?;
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
    if let Some(path) = &a.mission {
        return super::mission::run(a, path, cfg, faults, out);
    }
    if let Some(path) = &a.follow.plan {
        let (input, setup) = a.follow.read(path)?;
        let per_waypoint_s = a
            .seconds
            .unwrap_or_else(|| default_time_per_waypoint_s(&input));
        check_seconds("the time per waypoint", per_waypoint_s)?;
        let faulted = !faults.is_empty();
        // The plant's rover: the plan's (its provenance) where the plan sets the plant up,
        // else the default plant's, Axel 2 (Earth gravity).
        let plant_rover = setup
            .as_ref()
            .map_or_else(axel_dyn::Rover::axel2, |s| s.rover.clone());
        let provenance = RunProvenance::new(
            "axel hw sim --plan",
            &plant_rover,
            a,
            Some(Followed::of_file(path)?),
        )?;
        let report = follow::follow_plan(
            cfg,
            &input,
            setup,
            a.slope_deg.to_radians(),
            a.seed,
            faults,
            per_waypoint_s,
        )
        .with_context(|| format!("following {} on the simulated rover", path.display()))?;
        out.emit(&provenance.attach(&report)?, || {
            waypoint_table(&report.waypoints)
        })?;
        if let Some(w) = report.waypoints.iter().find(|w| !w.reached)
            && !faulted
        {
            anyhow::bail!(
                "following {}: waypoint {} of the leg was not reached in {per_waypoint_s:.1} s (the time per waypoint{}); {} of {} waypoints followed{}",
                path.display(),
                w.index,
                if a.seconds.is_some() {
                    ", --seconds"
                } else {
                    ", by default twice the longest step at --plan-speed-m-s plus 10 s"
                },
                report.waypoints.iter().filter(|w| w.reached).count(),
                input.waypoints.len(),
                if report.events.is_empty() {
                    String::new()
                } else {
                    let causes: Vec<String> = report
                        .events
                        .iter()
                        .map(|e| format!("{} at {:.3} s", e.cause, e.t_s))
                        .collect();
                    format!("; the supervisor stopped the rover: {}", causes.join(", "))
                }
            );
        }
        return Ok(());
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
        Some(bind) => Some(gateway::serve(rover.bus(), bind, &a.gateway)?),
        None => None,
    };
    // The session's plant is the default one: Axel 2 under Earth gravity.
    let provenance = RunProvenance::new("axel hw sim", &axel_dyn::Rover::axel2(), a, None)?;
    let mut log = a.record.as_ref().map(|p| McapLog::create(p)).transpose()?;
    if let Some(l) = log.as_mut() {
        l.write_metadata(MCAP_METADATA_NAME, &provenance.mcap_metadata()?)?;
    }
    let progress = out.spinner("simulating");
    let report = session::run(
        &mut rover,
        seconds,
        a.realtime || gateway.is_some(),
        log.as_mut(),
    )?;
    progress.finish();
    if let Some(l) = log {
        l.finish()?;
    }
    if let Some(g) = &gateway {
        gateway::report_refused(g);
    }
    drop(gateway);
    out.emit(&provenance.attach(&report)?, || {
        let t = &report.tension;
        let mut s = format!(
            "simulated {:.2} s: drove {:.3} m down-slope; tension {:.1}..{:.1} N (mean {:.1}), {:.1} % in band {:.0}..{:.0} N\n{} frames, bus load {:.1} % of 1 Mbit/s",
            report.seconds, report.travel_m, t.min_n, t.max_n, t.mean_n, 100.0 * t.in_band, t.band_n.0, t.band_n.1, report.frames, report.bus_load_percent_1mbit
        );
        // The events before the first injected fault (those after it are its, on its line).
        for e in unexplained(&report) {
            let _ = write!(s, "\nthe supervisor stopped the rover at {:.3} s: {}", e.t_s, e.cause);
        }
        for f in &report.faults {
            let _ = write!(s,
                "\nfault {} at {:.4} s: {} — quick stop of all drives {}",
                f.kind,
                f.injected_s,
                f.event.map_or("no supervisor event".to_owned(), |e| format!("{} after {:.2} ms", e.cause, f.detection_ms.unwrap_or(f64::NAN))),
                match (f.latency_ms, f.already_stopped) {
                    (Some(l), _) => format!("acknowledged {l:.2} ms after the fault"),
                    (None, true) => "already stopped by an earlier cause".to_owned(),
                    (None, false) => "NOT acknowledged".to_owned(),
                }
            );
        }
        s
    })?;
    // A served bus's clients may stop the rover themselves (NMT, an SDO to a drive): only a
    // session of its own fails on a stop.
    if let (Some(e), None) = (unexplained(&report).next(), &a.serve_slcan) {
        anyhow::bail!(
            "the supervisor stopped the rover at {:.3} s, before any fault injected: the session \
             did not drive for --seconds {seconds} as asked (a lower --speed, a gentler \
             --slope-deg?)",
            e.t_s,
        );
    }
    Ok(())
}

/// The supervisor's events of a session that no injected fault explains: those before the
/// first fault's injection (every event, with none injected).
fn unexplained(
    report: &session::SimReport,
) -> impl Iterator<Item = &axel_hw::control::supervisor::Event> {
    let first_fault_s = report
        .faults
        .iter()
        .map(|f| f.injected_s)
        .fold(f64::INFINITY, f64::min);
    report.events.iter().filter(move |e| e.t_s < first_fault_s)
}
