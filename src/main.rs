//! The `axel` command-line program: parse the arguments, run, map errors to an exit code.
//!
//! No algorithm lives here: each subcommand in `commands/` parses, calls a crate, formats.

use std::process::ExitCode;

use clap::Parser;

mod commands;

fn main() -> ExitCode {
    let args = commands::Args::parse();
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            // A valid question with the answer "no feasible plan" is not a failure to run.
            if err.downcast_ref::<commands::NoPlan>().is_some() {
                ExitCode::from(3)
            } else if err.downcast_ref::<commands::SomeTargets>().is_some() {
                // A mission that visits some of its targets, the others explained.
                ExitCode::from(4)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
