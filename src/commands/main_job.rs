//! The main job (`axel` with no arguments, or `axel run`): the thesis's §4.7 case end to end on
//! a DEM — by default the embedded synthetic crater wall: terrain planes (§4.3), obstacles
//! (§4.4), BTM and sleeves (§4.5.4), anchor reachable sets and passability (§4.5.5, Fig. 4.8),
//! the round trip with its predicted tension; writes `plan.json`, `plan.geojson`,
//! `obstacles.geojson` and `plan.png` to `--out` (default `./axel-out/`).
//!
//! May touch: the plan and terrain commands' helpers; every stage is a crate call.

use std::time::Instant;

use clap::{Args, Parser};
use serde::Serialize;

use super::output::Output;
use super::plan::{self, PlanArgs, PlanReport};
use super::terrain::{self, TerrainSummary};

/// Options of the main job: those of `axel plan`.
#[derive(Debug, Args)]
pub struct MainArgs {
    #[command(flatten)]
    pub plan: PlanArgs,
}

/// The main job's options as a stand-alone parser, for `axel` with no subcommand.
#[derive(Debug, Parser)]
struct Defaults {
    #[command(flatten)]
    args: MainArgs,
}

impl MainArgs {
    /// Every option at its default.
    pub fn defaults() -> Self {
        Defaults::parse_from(["axel"]).args
    }
}

/// What the main job reports.
#[derive(Debug, Serialize)]
struct MainReport<'a> {
    terrain: TerrainSummary,
    plan: &'a PlanReport,
}

/// Runs the main job.
pub fn run(args: &MainArgs, out: &Output) -> anyhow::Result<()> {
    let started = Instant::now();
    let (dem, source) = args.plan.source.load(out)?;
    let load_s = started.elapsed().as_secs_f64();
    let t_summary = Instant::now();
    // The planes the planner reads, built once for the summary and the planner.
    let model = terrain::planes(&dem, args.plan.params()?.planes)?;
    let terrain = terrain::summarise_model(&dem, &model)?;
    let summary_s = t_summary.elapsed().as_secs_f64();
    let mut run = plan::plan_on(&dem, Some(&model), source, &args.plan, out, started)?;
    drop(model);
    run.report.stage_seconds["load_s"] = serde_json::json!(load_s);
    run.report.stage_seconds["terrain_summary_s"] = serde_json::json!(summary_s);
    let human_terrain = terrain.human();
    let report = MainReport {
        terrain,
        plan: &run.report,
    };
    out.emit(&report, || {
        let p = &run.report;
        format!(
            "axel main job on {}\nanchor ({}, {}) -> goal ({}, {}) in the {}\n\n{}\n\n{}",
            p.source,
            p.anchor[0],
            p.anchor[1],
            p.goal[0],
            p.goal[1],
            p.frame,
            human_terrain,
            plan::human(&run)
        )
    })?;
    plan::finish(&run)
}
