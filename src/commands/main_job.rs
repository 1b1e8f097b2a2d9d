//! The main job (`axel` with no arguments, or `axel run`): on a DEM — by default the embedded
//! synthetic crater wall — the terrain planes (§4.3), the obstacles between the anchor's and
//! the goal's rows (§4.4), and the best sleeves with their taut tethers (§4.5.3–4.5.4), as
//! far as the stack goes today (the reachable-set planner is not specified yet).
//!
//! May touch: the terrain and sleeves commands' helpers; every stage is a crate call.

use axel_terrain::{ObstacleClass, ObstacleMap, PlaneParams};
use clap::{Args, Parser};
use serde::Serialize;

use super::output::Output;
use super::sleeves::{self, SleevesArgs, SleevesReport};
use super::terrain::{self, TerrainSummary};

/// Options of the main job: those of `axel sleeves` (DEM or generator, anchor, goal, k).
#[derive(Debug, Args)]
pub struct MainArgs {
    #[command(flatten)]
    pub plan: SleevesArgs,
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

/// Obstacle counts in the band of rows the tether crosses.
#[derive(Debug, Serialize)]
struct BandObstacles {
    y_from_m: f64,
    y_to_m: f64,
    groups: usize,
    positive: usize,
    negative: usize,
}

/// What the main job reports.
#[derive(Debug, Serialize)]
struct MainReport {
    source: String,
    terrain: TerrainSummary,
    obstacles: BandObstacles,
    sleeves: SleevesReport,
}

/// Obstacles whose centroid lies between the anchor's and the goal's rows.
fn band(map: &ObstacleMap, anchor: [f64; 2], goal: [f64; 2]) -> BandObstacles {
    let (y_from_m, y_to_m) = (anchor[1].min(goal[1]), anchor[1].max(goal[1]));
    let inside: Vec<_> = map
        .obstacles()
        .iter()
        .filter(|o| (y_from_m..=y_to_m).contains(&o.centroid_m[1]))
        .collect();
    let positive = inside
        .iter()
        .filter(|o| o.class == ObstacleClass::Positive)
        .count();
    BandObstacles {
        y_from_m,
        y_to_m,
        groups: inside.len(),
        positive,
        negative: inside.len() - positive,
    }
}

/// Runs the main job.
pub fn run(args: &MainArgs, out: &Output) -> anyhow::Result<()> {
    let plan = &args.plan;
    let dem = match &plan.dem {
        Some(path) => terrain::read(path, out)?,
        None => plan.wall.generate(out)?,
    };
    let source = plan.dem.as_ref().map_or_else(
        || format!("synthetic crater wall (seed {})", plan.wall.seed),
        |p| p.display().to_string(),
    );
    let model = terrain::planes(&dem, PlaneParams::default())?;
    let terrain = terrain::summarise_model(&dem, &model)?;
    let (sleeves, map) = sleeves::plan_sleeves(&dem, &model, plan, out)?;
    let report = MainReport {
        source,
        terrain,
        obstacles: band(&map, plan.anchor, plan.goal),
        sleeves,
    };
    out.emit(&report, || {
        let o = &report.obstacles;
        format!(
            "axel main job on {}\n\n{}\n\nobstacles with y in {:.0} .. {:.0} m: {} groups, {} positive ({:.1} %), {} negative\n\nsleeves from the anchor ({}, {}) to the goal ({}, {}):\n{}",
            report.source,
            report.terrain.human(),
            o.y_from_m,
            o.y_to_m,
            o.groups,
            o.positive,
            100.0 * o.positive as f64 / o.groups.max(1) as f64,
            o.negative,
            plan.anchor[0],
            plan.anchor[1],
            plan.goal[0],
            plan.goal[1],
            sleeves::human(&report.sleeves)
        )
    })
}
