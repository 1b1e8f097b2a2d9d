//! `axel tension`: static tether tension on a slope (thesis §5.1, Eq. 5.1) or over a ledge (§5.2).
//!
//! Entry points: [`TensionArgs`] / [`run`].
//! With `--simulate`, the slope answer adds the same balance with the arm's own weight
//! (`arm_weight_tension_n`, `static_tension_with_arm_weight`) and the full dynamic model's
//! settled tension with every joint held at the pose (`simulated_tension_n`,
//! `settle_held_pose`): the cross-check of the simulator's tether against the statics.
//!
//! May touch: axel-dyn (rover presets, `static_tension`, `static_tension_with_arm_weight`,
//! `settle_held_pose`, `ledge_climb`) and the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use axel_dyn::{HeldPose, LedgeParams, LedgePhase, Rover, WheelDrive};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::rover_source;

/// One pound-force in newtons (human output only).
const POUND_FORCE: f64 = 4.4482216152605;

/// `axel tension ...`
#[derive(Debug, Args)]
pub struct TensionArgs {
    /// Rover preset: axel1 (§5.1), axel1_ledge (§5.2), axel2. Default: axel1, or
    /// axel1_ledge with --ledge.
    #[arg(long, conflicts_with = "rover")]
    pub preset: Option<String>,
    /// Rover description file (.toml or .json) instead of a preset.
    #[arg(long)]
    pub rover: Option<PathBuf>,
    /// Slope θ_s from the horizontal, degrees.
    #[arg(
        long,
        default_value_t = 30.0,
        allow_negative_numbers = true,
        value_parser = super::angles::statics_slope_deg
    )]
    pub slope_deg: f64,
    /// Caster angle θ_c in the slope's frame from up-slope, away from the ground, degrees.
    #[arg(
        long,
        default_value_t = 57.9,
        allow_negative_numbers = true,
        value_parser = crate::commands::angles::caster_deg
    )]
    pub caster_deg: f64,
    /// Tether elevation θ_t above the horizontal, degrees.
    #[arg(
        long,
        default_value_t = 3.3,
        allow_negative_numbers = true,
        value_parser = crate::commands::angles::signed_slope_deg
    )]
    pub tether_deg: f64,
    /// Climb over a 90° ledge (§5.2) instead of balancing on a slope.
    #[arg(long)]
    pub ledge: bool,
    /// Ledge: anchor height above the plateau, metres.
    #[arg(
        long,
        default_value_t = 0.5,
        requires = "ledge",
        allow_negative_numbers = true
    )]
    pub anchor_height_m: f64,
    /// Ledge: anchor distance behind the edge, metres.
    #[arg(long, default_value_t = 3.0, requires = "ledge")]
    pub anchor_distance_m: f64,
    /// Ledge: drive the wheels up the wall at their traction limit (default: they roll freely).
    #[arg(long, requires = "ledge")]
    pub driven_wheels: bool,
    /// Ledge: number of samples along the climb.
    #[arg(long, default_value_t = 200, requires = "ledge")]
    pub samples: usize,
    /// Slope: also simulate the pose in the full dynamic model (every joint held, anchor 1 m
    /// along the tether, settled) and report `simulated_tension_n`.
    #[arg(long, conflicts_with = "ledge")]
    pub simulate: bool,
}

/// The slope answer as printed with `--json`.
#[derive(Debug, Serialize)]
struct SlopeReport {
    rover: String,
    slope_deg: f64,
    caster_deg: f64,
    tether_deg: f64,
    tension_n: f64,
    tension_lbf: f64,
    normal_force_n: f64,
    friction_force_n: f64,
    required_friction: f64,
    /// `--simulate`: the moment balance with the arm's weight at its centre.
    #[serde(skip_serializing_if = "Option::is_none")]
    arm_weight_tension_n: Option<f64>,
    /// `--simulate`: the full model's settled tension, joints held at the pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    simulated_tension_n: Option<f64>,
}

/// One ledge sample as printed with `--json`.
#[derive(Debug, Serialize)]
struct LedgePoint {
    free_tether_m: f64,
    wheel_axis_m: [f64; 2],
    tension_n: f64,
    caster_torque_nm: f64,
    corner_force_n: f64,
    wall_normal_n: f64,
    wheels_on_wall: bool,
}

/// The ledge answer as printed with `--json`.
#[derive(Debug, Serialize)]
struct LedgeReport {
    rover: String,
    anchor_height_m: f64,
    anchor_distance_m: f64,
    end: &'static str,
    peak_tension_n: f64,
    peak_tension_lbf: f64,
    peak_caster_torque_nm: f64,
    samples: Vec<LedgePoint>,
}

/// Runs `axel tension`.
pub fn run(args: &TensionArgs, out: &Output) -> anyhow::Result<()> {
    let rover = load_rover(args)?;
    if args.ledge {
        run_ledge(args, &rover, out)
    } else {
        run_slope(args, &rover, out)
    }
}

fn load_rover(args: &TensionArgs) -> anyhow::Result<Rover> {
    let default = if args.ledge { "axel1_ledge" } else { "axel1" };
    rover_source::load(args.preset.as_deref(), args.rover.as_deref(), default)
}

fn run_slope(args: &TensionArgs, rover: &Rover, out: &Output) -> anyhow::Result<()> {
    let (slope, caster, tether) = (
        args.slope_deg.to_radians(),
        args.caster_deg.to_radians(),
        args.tether_deg.to_radians(),
    );
    let r = axel_dyn::static_tension(rover, slope, caster, tether)
        .context("computing the static tether tension (Eq. 5.1)")?;
    let (arm_weight, simulated) = if args.simulate {
        let arm = axel_dyn::static_tension_with_arm_weight(rover, slope, caster, tether)
            .context("computing the static tension with the arm's weight")?;
        let settled = axel_dyn::settle_held_pose(rover, &HeldPose::new(slope, caster, tether))
            .context("simulating the held pose in the full dynamic model")?;
        (Some(arm.tension_n), Some(settled.tension_n))
    } else {
        (None, None)
    };
    let report = SlopeReport {
        rover: rover.name.clone(),
        slope_deg: args.slope_deg,
        caster_deg: args.caster_deg,
        tether_deg: args.tether_deg,
        tension_n: r.tension_n,
        tension_lbf: r.tension_lbf(),
        normal_force_n: r.normal_force_n,
        friction_force_n: r.friction_force_n,
        required_friction: r.required_friction,
        arm_weight_tension_n: arm_weight,
        simulated_tension_n: simulated,
    };
    out.emit(&report, || {
        let mut text = format!(
            "{}: slope {}°, caster {}°, tether {}°\n\
             tension_n   {:.2}\ntension_lbf {:.2}\n\
             ground: normal {:.1} N, friction {:.1} N up-slope (needs μ ≥ {:.3})",
            report.rover,
            report.slope_deg,
            report.caster_deg,
            report.tether_deg,
            report.tension_n,
            report.tension_lbf,
            report.normal_force_n,
            report.friction_force_n,
            report.required_friction,
        );
        if let (Some(a), Some(s)) = (report.arm_weight_tension_n, report.simulated_tension_n) {
            let _ = write!(
                text,
                "\nwith the arm's weight {a:.2} N; simulated (joints held, settled) {s:.2} N"
            );
        }
        text
    })
}

fn run_ledge(args: &TensionArgs, rover: &Rover, out: &Output) -> anyhow::Result<()> {
    let params = LedgeParams {
        anchor_height_m: args.anchor_height_m,
        anchor_distance_m: args.anchor_distance_m,
        wheel_drive: if args.driven_wheels {
            WheelDrive::Driven
        } else {
            WheelDrive::Rolling
        },
        samples: args.samples,
        ..LedgeParams::with_anchor_height(args.anchor_height_m)
    };
    let profile =
        axel_dyn::ledge_climb(rover, &params).context("simulating the ledge climb (§5.2)")?;
    let end = profile.end.as_str();
    let report = LedgeReport {
        rover: rover.name.clone(),
        anchor_height_m: params.anchor_height_m,
        anchor_distance_m: params.anchor_distance_m,
        end,
        peak_tension_n: profile.peak.tension_n,
        peak_tension_lbf: profile.peak.tension_n / POUND_FORCE,
        peak_caster_torque_nm: profile.peak.caster_torque_nm,
        samples: profile
            .samples
            .iter()
            .map(|s| LedgePoint {
                free_tether_m: s.free_tether_m,
                wheel_axis_m: s.wheel_axis_m,
                tension_n: s.tension_n,
                caster_torque_nm: s.caster_torque_nm,
                corner_force_n: s.corner_force_n,
                wall_normal_n: s.wall_normal_n,
                wheels_on_wall: s.phase == LedgePhase::WheelsOnWall,
            })
            .collect(),
    };
    out.emit(&report, || {
        let weight = rover.weight();
        let first = profile.samples.first().map_or(0.0, |s| s.tension_n);
        format!(
            "{}: ledge climb, anchor {} m high, {} m behind the edge\n\
             start tension {:.1} N ({:.2} × weight)\n\
             peak tension  {:.1} N = {:.1} lbf ({:.2} × weight), caster torque {:.1} N·m\n\
             ended: {} after {} samples",
            report.rover,
            report.anchor_height_m,
            report.anchor_distance_m,
            first,
            first / weight,
            report.peak_tension_n,
            report.peak_tension_lbf,
            report.peak_tension_n / weight,
            report.peak_caster_torque_nm,
            report.end,
            report.samples.len(),
        )
    })
}
