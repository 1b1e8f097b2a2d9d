//! `axel replan`: the rover, at `--at` on the descent of `--plan` (a `plan.json` of
//! `axel plan`), has seen the new obstacles of `--obstacles` (GeoJSON polygons in the DEM's map
//! coordinates): a new plan that continues in the laid tether's homotopy class or retreats
//! along it (axel-plan's `Planner::replan`), written to `--out DIR` as `replan.json` (the
//! replan with its plan, the keys of `plan.json` under `plan`) and `replan.geojson`.
//!
//! plan.json does not record the terrain it was planned on: the DEM and planning options are
//! `axel plan`'s and must be the ones the plan was made with (a plan whose descent does not
//! fit the region is refused); the anchor and the goal are the plan's (`--anchor`/`--goal`
//! are not read).
//!
//! Entry points: [`ReplanArgs`], [`run`]. May touch: axel-plan's `Planner` and replan, the
//! DEM loading of `axel plan`, the files named.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use axel_plan::{Plan, PlanError, Planner, Replan, check_point_in_dem, obstacles_from_geojson};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::parse_point;
use super::plan::{NoPlan, POINT_FRAME_HELP, PlanArgs, PlanReport, describe_infeasibility};

/// Options of `axel replan`.
#[derive(Debug, Args)]
pub struct ReplanArgs {
    /// The plan being driven: the plan.json `axel plan` wrote.
    #[arg(long = "plan")]
    pub plan_path: PathBuf,
    /// The rover's position "X,Y" on the plan's descent (same frame as --anchor; see --help).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, long_help = format!("The rover's position \"X,Y\" on the plan's descent, {POINT_FRAME_HELP}."))]
    pub at: [f64; 2],
    /// The new obstacles: a GeoJSON file of Polygon/MultiPolygon features in the DEM's map
    /// coordinates (as obstacles.geojson and plan.geojson are written).
    #[arg(long)]
    pub obstacles: PathBuf,
    /// The terrain and planning options the plan was made with (those of `axel plan`).
    #[command(flatten)]
    pub planning: PlanArgs,
}

/// What `axel replan --json` prints: `axel plan --json`'s keys, then the replan's own.
#[derive(Debug, Serialize)]
struct ReplanReport<'a> {
    #[serde(flatten)]
    plan: PlanReport,
    /// "continue" or "retreat".
    mode: &'static str,
    at: [f64; 2],
    retreat_to: Option<[f64; 2]>,
    retreat_length_m: f64,
    new_obstacles: &'a [axel_plan::NewObstacle],
    btm_update: &'a axel_plan::BtmUpdate,
    replan_seconds: &'a axel_plan::ReplanTimings,
}

/// Runs `axel replan`.
pub fn run(args: &ReplanArgs, out: &Output) -> anyhow::Result<()> {
    let started = Instant::now();
    let text = std::fs::read_to_string(&args.plan_path)
        .with_context(|| format!("reading the plan {}", args.plan_path.display()))?;
    let plan: Plan = serde_json::from_str(&text).with_context(|| {
        format!(
            "{} is not a plan.json of `axel plan`",
            args.plan_path.display()
        )
    })?;
    let gj = std::fs::read_to_string(&args.obstacles)
        .with_context(|| format!("reading the new obstacles {}", args.obstacles.display()))?;
    let p = &args.planning;
    if p.endpoints.anchor_map.is_some() || p.endpoints.goal_map.is_some() {
        anyhow::bail!(
            "--anchor-map/--goal-map do not apply to axel replan: the anchor and the goal are the plan's"
        );
    }
    let params = p.params()?;
    params.validate().context("checking the plan parameters")?;
    let (dem, source) = p.source.load(out)?;
    let new_obstacles = obstacles_from_geojson(&gj, dem.map_frame())
        .with_context(|| format!("reading the new obstacles {}", args.obstacles.display()))?;
    check_point_in_dem(&dem, plan.anchor, "the plan's anchor")
        .context("was the plan made on this DEM?")?;
    check_point_in_dem(&dem, args.at, "rover (--at)")?;
    let progress = out.spinner("terrain planes and obstacle detection");
    let t_setup = Instant::now();
    let planner = Planner::new(&dem, params).context("terrain planes and obstacle detection")?;
    let setup_s = t_setup.elapsed().as_secs_f64();
    drop(progress);
    let spinner = out.spinner("replanning");
    let rings: Vec<Vec<[f64; 2]>> = new_obstacles.into_iter().map(|o| o.ring_in_dem).collect();
    let result = planner.replan(&plan, args.at, &rings);
    drop(spinner);
    let replan = match result {
        Ok(r) => r,
        Err(PlanError::Infeasible(why)) => {
            let value = serde_json::json!({
                "feasible": false,
                "source": source,
                "at": args.at,
                "reason": why.summary(),
                "rejected": why.verdicts,
            });
            out.emit(&value, || describe_infeasibility(&why))?;
            return Err(NoPlan(why.summary()).into());
        }
        Err(e) => return Err(anyhow::Error::new(e).context("replanning")),
    };
    std::fs::create_dir_all(&p.out)
        .with_context(|| format!("creating the output directory {}", p.out.display()))?;
    let json_path = p.out.join("replan.json");
    let text = serde_json::to_string(&replan).context("serialising the replan")?;
    std::fs::write(&json_path, text).with_context(|| format!("writing {}", json_path.display()))?;
    let gj_path = p.out.join("replan.geojson");
    let gj = axel_plan::plan_geojson(&replan.plan, planner.map_frame()).context("plan GeoJSON")?;
    std::fs::write(&gj_path, gj.to_string())
        .with_context(|| format!("writing {}", gj_path.display()))?;
    let map = planner.obstacles();
    let mut report = PlanReport {
        feasible: true,
        obstacles: map.len() + replan.new_obstacles.len(),
        seconds: started.elapsed().as_secs_f64(),
        stage_seconds: serde_json::json!({ "setup_s": setup_s, "replan": replan.timings }),
        files: vec![
            json_path.display().to_string(),
            gj_path.display().to_string(),
        ],
        ..PlanReport::empty(&planner, source, replan.plan.anchor, replan.plan.goal)
    };
    report.fill_from(&replan.plan)?;
    let full = ReplanReport {
        plan: report,
        mode: replan.mode.as_str(),
        at: replan.at,
        retreat_to: replan.retreat_to,
        retreat_length_m: replan.retreat_length_m,
        new_obstacles: &replan.new_obstacles,
        btm_update: &replan.btm_update,
        replan_seconds: &replan.timings,
    };
    out.emit(&full, || human(&replan, &full.plan))
}

/// The human summary of a replan.
fn human(r: &Replan, report: &PlanReport) -> String {
    let mut s = String::new();
    let _ = match r.retreat_to {
        None => writeln!(
            s,
            "continue from ({:.1}, {:.1}): the laid tether's class admits a plan",
            r.at[0], r.at[1]
        ),
        Some(to) => writeln!(
            s,
            "retreat from ({:.1}, {:.1}) along the laid tether to ({:.1}, {:.1}) ({:.1} m), then another corridor",
            r.at[0], r.at[1], to[0], to[1], r.retreat_length_m
        ),
    };
    for o in &r.new_obstacles {
        let _ = writeln!(
            s,
            "  new obstacle {}: {} vertices, {} cells blocked",
            o.obstacle_id,
            o.ring.len(),
            o.blocked_cells
        );
    }
    let u = &r.btm_update;
    let _ = if u.local {
        writeln!(
            s,
            "BTM updated locally: {} triangles removed, {} made, {} flips ({} in all)",
            u.insertion.triangles_removed,
            u.insertion.triangles_added,
            u.insertion.flips,
            u.triangles
        )
    } else {
        writeln!(
            s,
            "BTM rebuilt ({}): {} triangles",
            u.rebuilt_because.as_deref().unwrap_or("-"),
            u.triangles
        )
    };
    let p = &r.plan;
    let _ = writeln!(
        s,
        "sleeve {} ({} considered): descent {:.1} m, ascent {:.1} m, {} intermediate anchor(s), max tension {:.1} N",
        p.sleeve_rank,
        p.sleeves_considered,
        p.descent_length_m,
        p.ascent_length_m,
        p.intermediate_anchors.len(),
        p.max_tension_n
    );
    let _ = write!(
        s,
        "files: {}\nreplan took {:.3} s (of {:.2} s)",
        report.files.join(", "),
        r.timings.total_s,
        report.seconds
    );
    s
}
