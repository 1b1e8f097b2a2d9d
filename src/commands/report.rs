//! `axel report plan.json [--out plan.html]`: the plan report rebuilt from a plan file (or an
//! `infeasible.json`), its map's terrain and obstacles drawn from the DEM named by the usual
//! options (default: the embedded synthetic wall; `--no-terrain` for the vectors alone). The
//! plan file's own `provenance` and `options`, where it carries them, are shown as they are.
//!
//! Entry points: [`ReportArgs`], [`run`]. May touch: axel-plan's `Plan`, `Infeasibility`,
//! `Planner` (for the terrain) and `plan_html`, the files named on the command line.

use std::path::PathBuf;

use anyhow::Context;
use axel_plan::{Infeasibility, Plan, PlanParams, Planner, ReportInput};
use clap::Args;
use serde_json::json;

use super::output::Output;
use super::plan::DemSource;

/// Options of `axel report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The plan (plan.json) or the infeasible case (infeasible.json) to report on.
    pub plan: PathBuf,
    /// Where to write the report (default: plan.html beside the plan file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw no terrain (no DEM is read): the plan's vectors alone.
    #[arg(long)]
    pub no_terrain: bool,
    /// The DEM the plan was made on (default: the embedded synthetic wall).
    #[command(flatten)]
    pub source: DemSource,
}

/// Runs `axel report`.
pub fn run(args: &ReportArgs, out: &Output) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.plan)
        .with_context(|| format!("reading {}", args.plan.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", args.plan.display()))?;
    let (plan, infeasible): (Option<Plan>, Option<Infeasibility>) =
        match serde_json::from_value::<Plan>(value.clone()) {
            Ok(p) => (Some(p), None),
            Err(plan_err) => match serde_json::from_value::<Infeasibility>(value.clone()) {
                Ok(i) => (None, Some(i)),
                Err(_) => {
                    return Err(anyhow::Error::new(plan_err).context(format!(
                        "{} is neither a plan nor an infeasible case",
                        args.plan.display()
                    )));
                }
            },
        };
    let (planner, source) = if args.no_terrain {
        (None, "(terrain not drawn)".to_owned())
    } else {
        let (dem, source) = args.source.load(out)?;
        let progress = out.spinner("terrain planes and obstacle detection");
        let planner =
            Planner::new(&dem, PlanParams::default()).context("terrain planes and obstacles")?;
        drop(progress);
        (Some(planner), source)
    };
    let meta = json!({
        "rebuilt_from": args.plan.display().to_string(),
        "terrain_from": source,
        "provenance": value.get("provenance"),
        "options": value.get("options"),
    });
    let html = axel_plan::plan_html(&ReportInput {
        plan: plan.as_ref(),
        infeasibility: infeasible.as_ref(),
        terrain: planner.as_ref().map(|p| (p.terrain(), p.obstacles())),
        tether_holes: planner.as_ref().map(Planner::tether_holes),
        source: &source,
        meta,
        replan: None,
        mission: None,
    })
    .context("building the report")?;
    let path = args.out.clone().unwrap_or_else(|| {
        args.plan
            .parent()
            .unwrap_or_else(|| std::path::Path::new("."))
            .join("plan.html")
    });
    std::fs::write(&path, &html).with_context(|| format!("writing {}", path.display()))?;
    out.emit(
        &json!({"report": path.display().to_string(), "bytes": html.len()}),
        || format!("wrote {} ({} kB)", path.display(), html.len() / 1024),
    )
}
