//! `axel simulate`: the multiple-model dynamics (§4.2) of a tethered rover on a slope, written
//! as a CSV table or an MCAP log.
//!
//! Entry points: [`SimulateArgs`] / [`run`].
//! The report lists the run's events (tether overload or break, wheel lift-off, tip-over);
//! `--on-overload break` lets the tether break instead of stopping with an error.
//!
//! The JSON report and the MCAP's metadata carry the run's provenance (`run_provenance`:
//! the program, the rover and its gravity, every option).
//!
//! May touch: axel-dyn (`Scenario`, `simulate`), axel-hw's MCAP writer, the run's
//! provenance and the output helpers.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

use anyhow::{Context, bail};
use axel_dyn::{Event, OverloadPolicy, Scenario, SlipState};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::rover_source;
use super::run_provenance::{MCAP_METADATA_NAME, RunProvenance};

/// `axel simulate ...`
#[derive(Debug, Args, Serialize)]
pub struct SimulateArgs {
    /// Rover preset: axel1, axel1_ledge, axel2.
    #[arg(long, conflicts_with = "rover")]
    pub preset: Option<String>,
    /// Rover description file (.toml or .json) instead of a preset.
    #[arg(long)]
    pub rover: Option<PathBuf>,
    /// Slope of the plane θ_s, degrees (negative: the plane falls the other way).
    #[arg(
        long,
        default_value_t = 30.0,
        allow_negative_numbers = true,
        value_parser = super::angles::signed_slope_deg
    )]
    pub slope_deg: f64,
    /// Wheel–ground friction coefficient μ (default: the rover's).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Gravity, m/s² (default: the rover description's — Earth's for the presets, where
    /// `axel plan` defaults to the Moon's 1.625; every report states the one used).
    #[arg(long)]
    pub gravity_m_s2: Option<f64>,
    /// Simulated time, seconds.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Integration step, seconds.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Unreeled tether length at the start, metres.
    #[arg(long, default_value_t = 5.0)]
    pub tether_length_m: f64,
    /// Scenario as JSON (overrides the tethered-slope default built from the options above).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Trajectory output: .csv (one row per step) or .mcap (one JSON message per step).
    #[arg(long)]
    pub out: PathBuf,
    /// What a tension above the tether's rating does: stop (an error, the default) or break
    /// (the run goes on without the tether). Overrides the scenario file's `on_overload`.
    #[arg(long, value_parser = ["stop", "break"])]
    pub on_overload: Option<String>,
}

/// What `axel simulate` reports.
#[derive(Debug, Serialize)]
struct SimulateReport {
    rover: String,
    /// The gravity simulated, m/s².
    gravity_m_s2: f64,
    out: PathBuf,
    samples: usize,
    seconds: f64,
    final_tension_n: f64,
    max_tension_n: f64,
    slip_samples: usize,
    events: Vec<Event>,
}

/// Runs `axel simulate`.
pub fn run(args: &SimulateArgs, out: &Output) -> anyhow::Result<()> {
    let extension = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let as_mcap = match extension.as_deref() {
        Some("csv") => false,
        Some("mcap") => true,
        _ => bail!(
            "cannot write {}: the trajectory is written as .csv or .mcap",
            args.out.display()
        ),
    };
    let mut rover = rover_source::load(args.preset.as_deref(), args.rover.as_deref(), "axel1")?;
    if let Some(mu) = args.mu {
        rover.wheel_friction = mu;
    }
    if let Some(g) = args.gravity_m_s2 {
        rover = rover.with_gravity(g);
    }
    rover.validate().context("checking the rover description")?;
    let scenario = match &args.scenario {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading the scenario {}", path.display()))?;
            Scenario::from_json_str(&text)
                .with_context(|| format!("parsing the scenario {}", path.display()))?
        }
        None => Scenario::tethered_slope(&rover, args.slope_deg.to_radians(), args.tether_length_m),
    };
    let mut scenario = scenario;
    match args.on_overload.as_deref() {
        Some("break") => scenario.on_overload = OverloadPolicy::Break,
        Some(_) => scenario.on_overload = OverloadPolicy::Stop,
        None => {}
    }
    let provenance = RunProvenance::new("axel simulate", &rover, args, None)?;
    let progress = out.spinner("simulating");
    let trajectory = axel_dyn::simulate(&rover, &scenario, args.seconds, args.dt)
        .context("simulating the rover")?;
    progress.finish();
    if as_mcap {
        axel_hw::mcap_log::write_trajectory_with_metadata(
            &trajectory,
            &args.out,
            Some((MCAP_METADATA_NAME, &provenance.mcap_metadata()?)),
        )?;
    } else {
        let file =
            File::create(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
        trajectory
            .write_csv(BufWriter::new(file))
            .with_context(|| format!("writing {}", args.out.display()))?;
    }
    let report = SimulateReport {
        rover: rover.name.clone(),
        gravity_m_s2: rover.gravity,
        out: args.out.clone(),
        samples: trajectory.len(),
        seconds: trajectory.time.last().copied().unwrap_or(0.0),
        final_tension_n: trajectory.tension.last().copied().unwrap_or(0.0),
        max_tension_n: trajectory.tension.iter().copied().fold(0.0, f64::max),
        slip_samples: trajectory
            .slip
            .iter()
            .filter(|&&s| s != SlipState::NoSlip)
            .count(),
        events: trajectory.events.clone(),
    };
    out.emit(&provenance.attach(&report)?, || {
        format!(
            "{} under gravity {} m/s^2: {} samples over {:.3} s -> {}\nfinal tension {:.2} N, max {:.2} N, {} samples slipping, {} events",
            report.rover,
            report.gravity_m_s2,
            report.samples,
            report.seconds,
            report.out.display(),
            report.final_tension_n,
            report.max_tension_n,
            report.slip_samples,
            report.events.len()
        )
    })
}
