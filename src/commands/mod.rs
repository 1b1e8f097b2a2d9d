//! The subcommands of `axel` and the output conventions they share (`--json`, `--quiet`).
//!
//! Each subcommand lives in its own module with an `Args` struct and a `run` function;
//! this module dispatches, and holds the one point parser ("A,B") the commands share.

use clap::{Parser, Subcommand};

mod angles;
mod campaign;
mod detect;
mod hw;
mod main_job;
mod mission;
mod output;
mod plan;
mod point_errors;
mod replan;
mod report;
mod rover_source;
mod run_provenance;
mod simulate;
mod sleeves;
mod tension;
mod terrain;

pub use mission::SomeTargets;
use output::Output;
pub use output::stdout_emitted;
pub use plan::NoPlan;

/// axel: plan and drive tethered rappelling rovers on crater walls.
///
/// With no subcommand, runs the main job on the embedded synthetic crater wall.
#[derive(Debug, Parser)]
#[command(name = "axel", version, about, long_about = None)]
pub struct Args {
    /// Print one JSON object for machines instead of the human summary.
    #[arg(long, global = true)]
    pub json: bool,
    /// No progress spinners.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// What `axel` can do.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job on a DEM (default: the embedded synthetic crater wall).
    Run(main_job::MainArgs),
    /// Make the synthetic crater wall, or describe a DEM and its terrain planes.
    Terrain(terrain::TerrainArgs),
    /// Detect obstacles by sloped-terrain compatibility (§4.4, Definition 4.4).
    Detect(detect::DetectArgs),
    /// Predict the tether tension: static on a slope (Eq. 5.1) or climbing a ledge (§5.2).
    Tension(tension::TensionArgs),
    /// Simulate the multiple-model dynamics (§4.2) of the tethered rover on a slope.
    Simulate(simulate::SimulateArgs),
    /// Sleeves (homotopy classes of tether paths) and their shortest homotopic paths (§4.5).
    Sleeves(sleeves::SleevesArgs),
    /// The rover's hardware over CAN: simulated rover, CANopen tools, the master (§6.1–6.3).
    Hw(hw::HwArgs),
    /// Plan a round trip (Fig. 4.8): reachable sets, passability, descent and ascent with
    /// predicted tension; exit code 3 when no sleeve admits one.
    Plan(plan::PlanArgs),
    /// Replan on the way down: the rover at --at on a plan's descent has seen new obstacles;
    /// continue in the laid tether's class or retreat along it (exit code 3 when neither).
    Replan(replan::ReplanArgs),
    /// Rebuild the plan report (plan.html: map, layers, hover readout, profile) from a
    /// plan.json or infeasible.json.
    Report(report::ReportArgs),
    /// One rappel visiting several targets and back, the tether's state in the search; exit
    /// code 4 when only some targets can be visited, 3 when none.
    Mission(mission::MissionArgs),
    /// Targets grouped into rappels from candidate anchors (--anchors), each rappel a
    /// mission; exit code 4 when only some targets can be served, 3 when none.
    Campaign(campaign::CampaignArgs),
}

/// Runs the parsed command line (`matches`: the same, with where each value came from).
pub fn run(args: Args, matches: &clap::ArgMatches) -> anyhow::Result<()> {
    let out = Output {
        json: args.json,
        quiet: args.quiet,
    };
    match args.command {
        None => in_pool(|| main_job::run(&main_job::MainArgs::defaults(), &out)),
        Some(Command::Run(main)) => in_pool(|| main_job::run(&main, &out)),
        Some(Command::Terrain(terrain)) => in_pool(|| terrain::run(&terrain, &out)),
        Some(Command::Detect(detect)) => in_pool(|| detect::run(&detect, &out)),
        Some(Command::Tension(tension)) => tension::run(&tension, &out),
        Some(Command::Simulate(simulate)) => simulate::run(&simulate, &out),
        Some(Command::Sleeves(sleeves)) => in_pool(|| sleeves::run(&sleeves, &out)),
        Some(Command::Hw(hw)) => hw::run(&hw, &out),
        Some(Command::Plan(plan)) => in_pool(|| plan::run(&plan, &out)),
        Some(Command::Replan(replan)) => {
            let given = Given(matches.subcommand_matches("replan").cloned());
            in_pool(|| replan::run(&replan, &given, &out))
        }
        Some(Command::Report(report)) => in_pool(|| report::run(&report, &out)),
        Some(Command::Mission(mission)) => in_pool(|| mission::run(&mission, &out)),
        Some(Command::Campaign(campaign)) => in_pool(|| campaign::run(&campaign, &out)),
    }
}

/// Which options the user gave on the command line (not their defaults): a command that takes
/// its options from a file (a plan's provenance) lets only these override it.
pub struct Given(Option<clap::ArgMatches>);

impl Given {
    /// Whether the option whose clap id is `id` (its field name) was on the command line.
    pub fn has(&self, id: &str) -> bool {
        self.0.as_ref().is_some_and(|m| {
            matches!(
                m.try_get_raw(id).ok().and(m.value_source(id)),
                Some(clap::parser::ValueSource::CommandLine)
            )
        })
    }
}

/// Runs a command made of the crates' parallel loops (terrain, detection, planning) on a
/// thread of rayon's pool, the main thread waiting: its loops then run on that thread and
/// the pool's others, instead of each being handed from the main thread to the pool and
/// waited for (as the Python module runs the same calls). Simulations and the hardware keep
/// the main thread.
fn in_pool<T: Send>(command: impl FnOnce() -> T + Send) -> T {
    rayon::scope(|_| command())
}

/// Parses a point "A,B" (two finite numbers: X,Y in the DEM frame or E,N in map coordinates).
pub fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got {s:?}"))?;
    let x: f64 = x.trim().parse().map_err(|e| format!("x of {s:?}: {e}"))?;
    let y: f64 = y.trim().parse().map_err(|e| format!("y of {s:?}: {e}"))?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(format!("{s:?} is not a finite point"));
    }
    Ok([x, y])
}
