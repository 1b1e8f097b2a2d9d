//! `axel hw devices`: the simulated devices (drives, load cell, anchor, plant) with no
//! master, served as an SLCAN adapter over TCP in wall-clock time, for `axel hw run` or
//! other tools to drive. Parses, calls axel-hw's `sim::devices` and formats.
//!
//! May touch: axel-hw's simulated devices and SLCAN gateway, the output helpers.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, bail};
use axel_hw::sim::devices;
use axel_hw::sim::fault::FaultSpec;
use axel_hw::sim::rover::{SimOptions, World};
use clap::Args;

use super::gateway::{self, GatewayArgs};
use super::{check_seconds, load_config};
use crate::commands::output::Output;

/// `axel hw devices`
#[derive(Debug, Args)]
pub struct DevicesArgs {
    /// Serve the devices' bus as an SLCAN adapter over TCP at this address, e.g.
    /// 127.0.0.1:0; the address is printed on stderr.
    #[arg(long)]
    pub serve_slcan: String,
    /// Who may reach it.
    #[command(flatten)]
    pub gateway: GatewayArgs,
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
    /// Slope, degrees (negative: the plane falls the other way).
    #[arg(
        long,
        default_value_t = 30.0,
        allow_negative_numbers = true,
        value_parser = crate::commands::angles::signed_slope_deg
    )]
    pub slope_deg: f64,
    /// How long an enabled drive waits for its next RPDO before it stops itself, ms.
    #[arg(long, default_value_t = 20)]
    pub rpdo_timeout_ms: u64,
}

/// Runs `axel hw devices`.
pub fn run(a: &DevicesArgs, out: &Output) -> anyhow::Result<()> {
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
    let gateway = gateway::serve(world.bus(), &a.serve_slcan, &a.gateway)?;
    let report = devices::run(&mut world, a.seconds, &faults, cfg.tension.band_n, a.seed)?;
    gateway::report_refused(&gateway);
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
