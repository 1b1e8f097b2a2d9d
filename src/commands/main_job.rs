//! The main job (`axel` with no arguments, or `axel run`): the terrain analysis of a DEM —
//! by default the embedded synthetic crater wall — as far as the stack goes today.
//!
//! May touch: the terrain command's helpers; every stage it adds is a crate call.

use std::path::PathBuf;

use axel_terrain::{PlaneParams, WallParams};
use clap::Args;

use super::output::Output;
use super::terrain::{self, WallArgs};

/// Options of the main job.
#[derive(Debug, Args)]
pub struct MainArgs {
    /// A DEM file to analyse; without it, the embedded synthetic crater wall is generated.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    #[command(flatten)]
    pub wall: WallArgs,
}

impl Default for MainArgs {
    fn default() -> Self {
        let wall = WallParams::default();
        Self {
            dem: None,
            wall: WallArgs {
                seed: wall.seed,
                width_m: wall.width_m,
                length_m: wall.length_m,
                cell_m: wall.cell_m,
            },
        }
    }
}

/// Runs the main job.
pub fn run(args: &MainArgs, out: &Output) -> anyhow::Result<()> {
    let dem = match &args.dem {
        Some(path) => terrain::read(path, out)?,
        None => args.wall.generate(out)?,
    };
    let source = args.dem.as_ref().map_or_else(
        || format!("synthetic crater wall (seed {})", args.wall.seed),
        |p| p.display().to_string(),
    );
    let summary = terrain::summarise(&dem, PlaneParams::default())?;
    out.emit(
        &serde_json::json!({ "source": source, "terrain": summary }),
        || format!("axel main job on {source}\n{}", summary.human()),
    )
}
