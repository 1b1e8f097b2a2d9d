//! What `axel hw sim --plan` and `axel hw run --plan` share: the options that pick what to
//! follow (`--plan`, `--leg`, `--plan-start`, `--plan-count`, `--plan-speed-m-s`), reading
//! the plan, and the per-waypoint table.
//!
//! May touch: axel-hw's executor, the plan file named, the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use axel_hw::executor::{Leg, PlanInput, PlantSetup, Selection, WaypointReport};
use clap::Args;

/// Which plan to follow, and which part of it.
#[derive(Debug, Args, serde::Serialize)]
pub struct FollowArgs {
    /// Follow this plan in x and y — a `plan.json` of `axel plan` (the leg of --leg), or the
    /// executor's own JSON: `{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [x, y],
    /// "tension_n": T, "anchor_in_slope_m": [x, y]}]}` (thesis frame, x up-slope, y across,
    /// metres from the rover's start; the wrapped anchor optional, from a₀) — reporting per
    /// waypoint the cross-track error, the measured against the predicted tension, the
    /// anchor point the tether pulled from (`anchor_in_slope_m`, from a₀) and whether a
    /// wrap or an unwrap the plan asked for is still pending (`wrap_pending`,
    /// `unwrap_pending`), instead of driving at --speed.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Which part of a `plan.json` of `axel plan` to follow: `descent`, `ascent` (from the
    /// goal back up, the tether unwrapping its intermediate anchors; it ends at the last
    /// waypoint on at least 3 m of tether) or `round-trip` (both).
    #[arg(long, default_value = "descent", value_parser = parse_leg)]
    #[serde(serialize_with = "leg_name")]
    pub leg: Leg,
    /// Where to start on a `plan.json` of `axel plan`: the index of the waypoint of the leg
    /// (counted along it: on the round trip the descent's, then the ascent's) the rover
    /// starts at (the simulated plant is set up there: the planner's default rover, Axel 2
    /// under lunar gravity; that waypoint's slope; a₀ and any wrap where the plan has them).
    /// By default the first whose tether from a₀ is at least 3 m long, on the ascent its
    /// first (the goal).
    #[arg(long)]
    pub plan_start: Option<usize>,
    /// Follow at most this many waypoints of the leg (from the start; default: to its end).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub plan_count: Option<u64>,
    /// Driving speed along a `plan.json`'s leg, m/s.
    #[arg(long, default_value_t = 0.1)]
    pub plan_speed_m_s: f64,
}

impl FollowArgs {
    /// The plan at `path` read for these options: what to follow and the situation at its
    /// start (a planner's plan has one).
    pub fn read(&self, path: &PathBuf) -> anyhow::Result<(PlanInput, Option<PlantSetup>)> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let selection = Selection {
            leg: self.leg,
            start: self.plan_start,
            count: self
                .plan_count
                .map(|n| usize::try_from(n).unwrap_or(usize::MAX)),
            speed_m_s: self.plan_speed_m_s,
        };
        // The plan's own rover and gravity where its provenance records them (a plan.json of
        // `axel plan`), else the planner's default (Axel 2 under lunar gravity).
        let rover = match axel_plan::Provenance::of_plan_json(&text) {
            Ok(Some(p)) => p.params.rover,
            _ => axel_plan::PlanParams::default().rover,
        };
        PlanInput::select(&text, &selection, &rover)
            .with_context(|| format!("in {}", path.display()))
    }
}

/// A leg as its name in the provenance's options.
#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde's serialize_with passes a reference"
)]
fn leg_name<S: serde::Serializer>(leg: &Leg, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(leg.name())
}

/// `--leg`: a leg's name.
fn parse_leg(s: &str) -> Result<Leg, String> {
    s.parse().map_err(|e: axel_hw::HwError| e.to_string())
}

/// The per-waypoint table of a followed plan.
pub fn waypoint_table(reports: &[WaypointReport]) -> String {
    let mut s = String::from(
        "waypoint reached   t s  predicted N  measured N  max error N  cross-track max/RMS m  tether from (m from a0)",
    );
    for w in reports {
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
}
