//! The subcommands of `axel` and the output conventions they share (`--json`, `--quiet`).

use clap::{Parser, Subcommand};

/// axel: plan and drive tethered rappelling rovers on crater walls.
///
/// With no subcommand, runs the main job on the embedded synthetic crater wall.
#[derive(Debug, Parser)]
#[command(name = "axel", version, about, long_about = None)]
pub struct Args {
    /// Print one JSON object for machines instead of the human summary.
    #[arg(long, global = true)]
    pub json: bool,
    /// No progress bars.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// What `axel` can do.
#[derive(Debug, Subcommand)]
pub enum Command {}

/// Runs the parsed command line.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        None => Ok(()),
    }
}
