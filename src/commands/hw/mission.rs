//! `axel hw sim --mission`: reads a `mission.json` of `axel mission`, follows the whole tour
//! on the simulated rover (axel-hw's `sim::mission`), prints per target and per waypoint, and
//! fails (exit 1) naming the target and leg not reached. Parses, calls axel-hw and formats.
//!
//! May touch: axel-hw's executor and simulated rover, the mission file named, the output
//! helpers.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use axel_hw::config::RoverConfig;
use axel_hw::executor::{MissionInput, PlanInput, SegmentKind};
use axel_hw::sim::fault::FaultSpec;
use axel_hw::sim::mission::{self, MissionFollowReport};

use super::check_seconds;
use super::follow::waypoint_table;
use super::sim::{SimArgs, default_time_per_waypoint_s};
use crate::commands::output::Output;

/// Reads the mission at `path` for `speed_m_s`: what to follow, on the mission's rover (its
/// provenance's where it has one, else the planner's default, Axel 2 under lunar gravity).
/// A mission's targets as its outputs name them: each one's label (`target 3 "seep C"`) and
/// name, where it has one.
struct TargetNames {
    labels: Vec<String>,
    names: Vec<Option<String>>,
}

/// The mission's executor input, with its targets' names.
fn read(path: &Path, speed_m_s: f64) -> anyhow::Result<(MissionInput, TargetNames)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mission: axel_plan::Mission = serde_json::from_str(&text).with_context(|| {
        format!(
            "{} is not a mission.json of `axel mission` (or is damaged)",
            path.display()
        )
    })?;
    let rover = match axel_plan::Provenance::of_plan_json(&text) {
        Ok(Some(p)) => p.params.rover,
        _ => axel_plan::PlanParams::default().rover,
    };
    let targets = 0..mission.targets.len();
    let names = TargetNames {
        labels: targets.clone().map(|j| mission.target_label(j)).collect(),
        names: targets
            .map(|j| mission.target_name(j).map(str::to_owned))
            .collect(),
    };
    let input = MissionInput::from_mission(&mission, speed_m_s, &rover)
        .with_context(|| format!("in {}", path.display()))?;
    Ok((input, names))
}

/// The default time per waypoint over the whole tour: the largest of the segments' (see
/// `--seconds`).
fn time_per_waypoint_s(input: &MissionInput) -> f64 {
    input
        .segments
        .iter()
        .map(|s| default_time_per_waypoint_s(&as_from_start(&s.input)))
        .fold(0.0, f64::max)
}

/// The segment's waypoints relative to its own start (the first step from where the
/// previous one ends is not counted: that is within the arrival tolerance).
fn as_from_start(input: &PlanInput) -> PlanInput {
    let mut p = input.clone();
    if let Some(first) = p.waypoints.first().map(|w| w.p_in_slope_m) {
        for w in &mut p.waypoints {
            w.p_in_slope_m = [w.p_in_slope_m[0] - first[0], w.p_in_slope_m[1] - first[1]];
        }
    }
    p
}

/// The human summary: per target (its name last, where it has one), then the tour, then per
/// segment the waypoint table.
fn human(r: &MissionFollowReport, names: &TargetNames) -> String {
    let mut s = String::from(
        "target  leg reached  arrival s  predicted N  measured N  tether out m (plan m)  wraps",
    );
    for t in &r.targets {
        let name = names
            .names
            .get(t.target)
            .and_then(Option::as_deref)
            .map_or_else(String::new, |name| format!("  {name}"));
        let _ = write!(
            s,
            "\n{:>6} {:>4} {:>7} {:>10.1} {:>12.1} {:>11.1} {:>12.2} ({:.2}) {:>6}{name}",
            t.target,
            t.leg,
            t.reached,
            t.arrival_s,
            t.predicted_n,
            t.measured_n,
            t.tether_out_m,
            t.predicted_tether_m,
            t.wraps
        );
        if let Some(d) = &t.dwell {
            let _ = write!(
                s,
                "\n        dwell {:.1} s at {:.1} N: held {:.1} N (least {:.1}, most {:.1}), drift {:.3} m (most {:.3} m), tether {:+.3} m",
                d.seconds,
                d.setpoint_n,
                d.mean_n,
                d.min_n,
                d.max_n,
                d.drift_m,
                d.max_drift_m,
                d.tether_change_m
            );
        }
    }
    let _ = write!(
        s,
        "\ntour {}: {:.1} s simulated; at the end {:.2} m from a0 on {:.2} m of tether",
        if r.completed {
            "followed to the end"
        } else {
            "NOT completed"
        },
        r.seconds,
        r.end_from_anchor_m,
        r.end_tether_out_m
    );
    for seg in &r.segments {
        let _ = write!(
            s,
            "\n\n{}:\n{}",
            seg.kind.describe(),
            waypoint_table(&seg.waypoints)
        );
    }
    s
}

/// Runs `axel hw sim --mission PATH`.
pub fn run(
    a: &SimArgs,
    path: &Path,
    cfg: RoverConfig,
    faults: Vec<FaultSpec>,
    out: &Output,
) -> anyhow::Result<()> {
    let (input, names) = read(path, a.follow.plan_speed_m_s)?;
    let per_waypoint_s = a.seconds.unwrap_or_else(|| time_per_waypoint_s(&input));
    check_seconds("the time per waypoint", per_waypoint_s)?;
    let faulted = !faults.is_empty();
    let progress = out.spinner("following the mission");
    let report = mission::follow_mission(cfg, &input, a.seed, faults, per_waypoint_s, a.dwell_s)
        .context("following the mission on the simulated rover")?;
    progress.finish();
    let provenance = crate::commands::run_provenance::RunProvenance::new(
        "axel hw sim --mission",
        &input.setup.rover,
        a,
        Some(crate::commands::run_provenance::Followed::of_file(path)?),
    )?;
    out.emit(&provenance.attach(&report)?, || human(&report, &names))?;
    if let Some((seg, w)) = report.first_miss()
        && !faulted
    {
        let label = |j: usize| {
            names
                .labels
                .get(j)
                .cloned()
                .unwrap_or_else(|| format!("target {j}"))
        };
        let what = match seg.kind {
            SegmentKind::Descent { leg, target } => {
                format!("{} (leg {leg}) was not reached", label(target))
            }
            SegmentKind::Retreat { leg } => format!(
                "leg {leg}'s retreat stopped short, so {} was not reached",
                input
                    .segments
                    .iter()
                    .find_map(|s| match s.kind {
                        SegmentKind::Descent { leg: l, target } if l == leg => Some(target),
                        _ => None,
                    })
                    .map_or_else(|| "target ?".to_owned(), label)
            ),
            SegmentKind::AscentHome => {
                "every target was reached but the ascent home stopped short".to_owned()
            }
        };
        anyhow::bail!(
            "following {}: {what}: waypoint {} of the tour not reached in {per_waypoint_s:.1} s (the time per waypoint{}); {} of {} targets reached{}",
            path.display(),
            w.index,
            if a.seconds.is_some() {
                ", --seconds"
            } else {
                ", by default twice the longest step at --plan-speed-m-s plus 10 s"
            },
            report.targets.iter().filter(|t| t.reached).count(),
            input
                .segments
                .iter()
                .filter(|s| matches!(s.kind, SegmentKind::Descent { .. }))
                .count(),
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
    Ok(())
}
