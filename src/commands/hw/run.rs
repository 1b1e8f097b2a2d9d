//! `axel hw run`: the master on a real bus with a rover description — configure, enable,
//! drive at --speed, stop on --stop-at, shut down; or, with --plan, follow a plan by the
//! executor's code (pose by wheel odometry). Parses, calls axel-hw's `realtime` and formats.
//!
//! May touch: axel-hw's master on a bus, the MCAP writer, the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, bail};
use axel_hw::mcap_log::McapLog;
use axel_hw::realtime::{self, RunOptions};
use clap::Args;

use super::follow::{FollowArgs, waypoint_table};
use super::{check_seconds, load_config, open_bus};
use crate::commands::output::Output;

/// `axel hw run`
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Bus address: socketcan:IFACE, slcan:/dev/DEVICE, slcan+tcp://HOST:PORT.
    #[arg(long)]
    pub bus: String,
    /// Rover description (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// Seconds to run (after configuration; with --plan: the time allowed per waypoint).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Down-slope driving speed, m/s (negative: up-slope; within ±1), from 0.5 s after the
    /// drives are enabled (ramped at --accel).
    #[arg(
        long,
        default_value_t = 0.0,
        conflicts_with = "plan",
        allow_negative_numbers = true,
        value_parser = super::drive_speed_m_s
    )]
    pub speed: f64,
    /// Acceleration up to --speed, m/s².
    #[arg(long, default_value_t = 0.25, conflicts_with = "plan")]
    pub accel: f64,
    /// Press the operator stop this many seconds after the drives are enabled.
    #[arg(long, conflicts_with = "plan")]
    pub stop_at: Option<f64>,
    /// The plan to follow (--plan: on this bus, the rover's pose from its wheels' odometry,
    /// where its tether wraps taken from the plan) and which part of it.
    #[command(flatten)]
    pub follow: FollowArgs,
    /// Record to this MCAP file.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// SCHED_FIFO priority of the control cycle's thread, 1-99 (0: normal scheduling). Where
    /// the OS refuses (no CAP_SYS_NICE or RLIMIT_RTPRIO), the run goes on with normal
    /// scheduling and says so.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: u8,
}

/// Runs `axel hw run`.
pub fn run(a: &RunArgs, out: &Output) -> anyhow::Result<()> {
    check_seconds("--seconds", a.seconds)?;
    if !(a.accel.is_finite() && a.accel > 0.0 && a.accel <= 10.0) {
        bail!("--accel {} must be in (0, 10] m/s²", a.accel);
    }
    if let Some(s) = a.stop_at {
        check_seconds("--stop-at", s)?;
    }
    let cfg = load_config(Some(&a.config))?;
    let plan = a
        .follow
        .plan
        .as_ref()
        .map(|p| a.follow.read(p))
        .transpose()?;
    let bus = open_bus(&a.bus)?;
    let mut log = a.record.as_ref().map(|p| McapLog::create(p)).transpose()?;
    if let Some(l) = log.as_mut() {
        l.add_hardware_topics()?;
    }
    if let Some((input, setup)) = plan {
        let report = realtime::run_plan_hardware(
            bus,
            cfg,
            &input,
            setup.as_ref(),
            a.seconds,
            a.rt_priority,
            log.as_mut(),
        )
        .context("following the plan on the bus")?;
        if let Some(l) = log {
            l.finish()?;
        }
        return out.emit(&report, || {
            let [x, y] = report.end_in_slope_m;
            let mut s = waypoint_table(&report.waypoints);
            let _ = write!(
                s,
                "\n(positions by wheel odometry, ending at ({x:.3}, {y:.3}) m heading {:.1} deg; \
                 tether anchor points as the plan says: a real rover does not sense its wraps)\n\
                 {} cycles ({}), start jitter p50 {:.1} µs, p99 {:.1} µs",
                report.end_heading_rad.to_degrees(),
                report.cycles,
                report.scheduling.describe(),
                report.jitter_p50_us,
                report.jitter_p99_us,
            );
            for e in &report.events {
                let _ = write!(s, "\nsupervisor: {} at {:.3} s", e.cause, e.t_s);
            }
            s
        });
    }
    let opts = RunOptions {
        seconds: a.seconds,
        drive_speed: a.speed,
        drive_from_s: 0.5,
        accel_m_s2: a.accel,
        operator_stop_s: a.stop_at,
        rt_priority: a.rt_priority,
    };
    let report = realtime::run_hardware(bus, cfg, opts, log.as_mut())?;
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
                "\nsupervisor: {} at {:.3} s; quick stop {}",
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
