//! `axel campaign`: the targets of `--goals` (or `--goals-map`) grouped into rappels from the
//! candidate anchors of `--anchors X,Y;X,Y;…` (or `--anchors-map`, or `--anchor` alone)
//! (axel-plan's `Planner::campaign`: greedy set cover, each rappel a whole mission); every
//! rappel's mission re-checked (`check_mission`) before `campaign.json` is written to
//! `--out DIR` (default `./axel-out`; under `--json` without `--out`, no file): the rappels,
//! each with its anchor, its targets and its mission, the reason each group boundary exists
//! (the targets a rappel left, with why its mission could not take them), the targets no
//! rappel serves with their reasons, and the run's provenance (as `plan.json`'s).
//!
//! Exit codes: 0 every target served, 4 some (the rest explained), 3 none, 1 an error, 2 bad
//! arguments. The mission options are `axel mission`'s.
//!
//! Entry points: [`CampaignArgs`], [`run`].
//! May touch: axel-plan's `Planner::campaign` and `check_mission`, the DEM loading and the
//! options of `axel mission`, the file named.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::Context;
use axel_plan::io::ShownFrame;
use axel_plan::{Campaign, CampaignParams, Planner, Provenance, check_mission};
use clap::Args;
use serde::Serialize;

use super::mission::MissionArgs;
use super::parse_point;

/// Points "X,Y;X,Y;…" on the command line.
#[derive(Debug, Clone)]
pub struct Points(pub Vec<[f64; 2]>);

/// Parses "X,Y;X,Y;…".
fn parse_points(s: &str) -> Result<Points, String> {
    let pts = s
        .split(';')
        .filter(|p| !p.trim().is_empty())
        .map(parse_point)
        .collect::<Result<Vec<_>, _>>()?;
    if pts.is_empty() {
        return Err(format!("no point in {s:?}: expected X,Y;X,Y;…"));
    }
    Ok(Points(pts))
}

/// Options of `axel campaign`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// The candidate anchors, "X,Y;X,Y;…" in the DEM frame (default: --anchor alone).
    #[arg(long, value_parser = parse_points, allow_hyphen_values = true, conflicts_with_all = ["anchors_map", "anchor", "anchor_map"])]
    pub anchors: Option<Points>,
    /// The candidate anchors in the DEM's map coordinates, "E,N;E,N;…".
    #[arg(long, value_parser = parse_points, allow_hyphen_values = true, conflicts_with_all = ["anchor", "anchor_map"])]
    pub anchors_map: Option<Points>,
    /// At most this many rappels (0: no limit).
    #[arg(long, default_value_t = 0)]
    pub max_rappels: usize,
    /// The targets and the mission and planning options (those of `axel mission`).
    #[command(flatten)]
    pub mission: MissionArgs,
}

/// One rappel's re-check in campaign.json.
#[derive(Serialize)]
struct RappelCheck {
    rappel: usize,
    legs_checked: usize,
    problems: Vec<String>,
}

/// What campaign.json holds.
#[derive(Serialize)]
struct CampaignFile<'a> {
    source: &'a str,
    #[serde(flatten)]
    campaign: &'a Campaign,
    checks: &'a [RappelCheck],
}

/// What `axel campaign --json` prints.
#[derive(Serialize)]
struct CampaignReport<'a> {
    source: &'a str,
    anchors: &'a [[f64; 2]],
    targets: &'a [[f64; 2]],
    /// One per target ("" for one without), as campaign.json has them; absent when none had.
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    target_names: &'a [String],
    rappels: Vec<serde_json::Value>,
    served: usize,
    boundaries: &'a [axel_plan::mission::CampaignBoundary],
    unreachable: &'a [axel_plan::mission::Unvisited],
    missions_planned: usize,
    files: Vec<String>,
    seconds: f64,
}

/// Runs `axel campaign`.
pub fn run(args: &CampaignArgs, out: &super::output::Output) -> anyhow::Result<()> {
    let started = Instant::now();
    let m = &args.mission;
    let p = &m.planning;
    let (params, mission_params) = m.checked_params("campaign")?;
    let (dem, source) = p.source.load(out)?;
    let anchors = match (&args.anchors, &args.anchors_map) {
        (Some(a), _) => a.0.clone(),
        (None, Some(a)) => {
            a.0.iter()
                .map(|&q| {
                    dem.map_to_dem(q).with_context(|| {
                        format!(
                            "converting --anchors-map {},{} to the DEM frame",
                            q[0], q[1]
                        )
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?
        }
        (None, None) => vec![p.endpoints.resolve(&dem)?.0],
    };
    for (k, &a) in anchors.iter().enumerate() {
        axel_plan::check_point_in_dem(&dem, a, "anchor")
            .map_err(|e| super::point_errors::shown(&dem, e))
            .with_context(|| format!("candidate anchor {k}"))?;
    }
    let (targets, names) = m.targets(&dem)?;
    let provenance = Provenance::new("axel campaign", p.source.provenance(&dem)?, &params);
    let progress = out.spinner("terrain planes and obstacle detection");
    let planner = Planner::new(&dem, params).context("terrain planes and obstacle detection")?;
    drop(progress);
    let spinner = out.spinner("planning the campaign");
    let campaign = planner
        .campaign(
            &anchors,
            &targets,
            &CampaignParams {
                mission: mission_params,
                max_rappels: args.max_rappels,
            },
        )
        .context("planning the campaign")?;
    let campaign = if names.iter().any(|n| !n.is_empty()) {
        campaign.with_target_names(names)?
    } else {
        campaign
    };
    let mut checks = Vec::with_capacity(campaign.rappels.len());
    for (k, r) in campaign.rappels.iter().enumerate() {
        let c = check_mission(&planner, &r.mission)
            .with_context(|| format!("re-checking rappel {k}"))?;
        if !c.problems.is_empty() {
            anyhow::bail!(
                "rappel {k}'s mission failed its re-check (a bug, please report): {}",
                c.problems.join("; ")
            );
        }
        checks.push(RappelCheck {
            rappel: k,
            legs_checked: c.legs_checked,
            problems: c.problems,
        });
    }
    drop(spinner);
    let mut files = Vec::new();
    if let Some(dir) = p.out_dir(out) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the output directory {}", dir.display()))?;
        let path = dir.join("campaign.json");
        let text = provenance
            .attach(
                serde_json::to_value(CampaignFile {
                    source: &source,
                    campaign: &campaign,
                    checks: &checks,
                })
                .context("serialising the campaign")?,
            )?
            .to_string();
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        files.push(path.display().to_string());
    }
    let served: usize = campaign.rappels.iter().map(|r| r.targets.len()).sum();
    let rappels = campaign
        .rappels
        .iter()
        .map(|r| {
            serde_json::json!({
                "anchor_index": r.anchor_index, "anchor": r.anchor, "targets": r.targets,
                "length_m": r.mission.totals.length_m, "time_s": r.mission.totals.time_s,
                "peak_tension_n": r.mission.totals.peak_tension_n,
            })
        })
        .collect();
    let report = CampaignReport {
        source: &source,
        anchors: &anchors,
        targets: &targets,
        target_names: &campaign.target_names,
        rappels,
        served,
        boundaries: &campaign.boundaries,
        unreachable: &campaign.unreachable,
        missions_planned: campaign.missions_planned,
        files,
        seconds: started.elapsed().as_secs_f64(),
    };
    let shown = ShownFrame::of(&dem);
    out.emit(&report, || human(&campaign, &report, &shown))?;
    let others: Vec<String> = campaign
        .unreachable
        .iter()
        .map(|u| {
            let why = u.reason.describe_in(&|p| shown.point_dm(p));
            let label = campaign.target_label(u.target);
            format!("{label} {}: {why}", shown.point_dm(u.point))
        })
        .collect();
    super::mission::targets_outcome(
        served,
        targets.len(),
        ["served", "can be served by any rappel"],
        &others,
    )
}

/// The human summary of a campaign, its points in the frame `shown` (the DEM's map, or the
/// DEM frame).
fn human(c: &Campaign, r: &CampaignReport<'_>, shown: &ShownFrame) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "campaign on {} ({}): {} rappel(s) serve {} of {} targets from {} candidate anchor(s)",
        r.source,
        shown.unit_note(),
        c.rappels.len(),
        r.served,
        c.targets.len(),
        c.anchors.len()
    );
    for (k, rp) in c.rappels.iter().enumerate() {
        let t = &rp.mission.totals;
        let _ = writeln!(
            s,
            "  rappel {k} from anchor {} {}: targets {:?}, {:.1} m, {:.2} h, peak tension {:.1} N",
            rp.anchor_index,
            shown.point_dm(rp.anchor),
            rp.targets,
            t.length_m,
            t.time_s / 3600.0,
            t.peak_tension_n
        );
        for b in c.boundaries.iter().filter(|b| b.after_rappel == k) {
            for u in &b.left {
                let _ = writeln!(
                    s,
                    "    left for later: {} {}: {}",
                    c.target_label(u.target),
                    shown.point_dm(u.point),
                    u.reason.describe_in(&|p| shown.point_dm(p))
                );
            }
        }
    }
    for u in &c.unreachable {
        let _ = writeln!(
            s,
            "  unreachable: {} {}: {}",
            c.target_label(u.target),
            shown.point_dm(u.point),
            u.reason.describe_in(&|p| shown.point_dm(p))
        );
    }
    let _ = write!(
        s,
        "every rappel re-checked; {} missions planned in {:.2} s\nfiles: {}",
        c.missions_planned,
        c.seconds,
        r.files.join(", ")
    );
    s
}
