//! The `axel` command-line program: parse the arguments, run, map errors to an exit code.
//!
//! No algorithm lives here: each subcommand in `commands/` parses, calls a crate, formats.
//! Under `--json` an error is also one JSON object on stdout (`error`, `causes`, `exit_code`),
//! unless the command already printed its own (an infeasible plan's report).

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};

mod allocator;
mod commands;

fn main() -> ExitCode {
    let json_asked = std::env::args_os().any(|a| a == "--json");
    let parsed = commands::Args::command()
        .try_get_matches()
        .and_then(|m| commands::Args::from_arg_matches(&m).map(|a| (a, m)));
    let (args, matches) = match parsed {
        Ok(both) => both,
        Err(err) => {
            let code = err.exit_code();
            if json_asked && err.use_stderr() {
                print_json_error(&err.kind().to_string(), &[err.to_string()], code);
            }
            err.exit();
        }
    };
    let json = args.json;
    match commands::run(args, &matches) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            let causes = causes_not_said(&err);
            for cause in &causes {
                eprintln!("  caused by: {cause}");
            }
            // A valid question with the answer "no feasible plan" is not a failure to run.
            let code: u8 = if err.downcast_ref::<commands::NoPlan>().is_some() {
                3
            } else if err.downcast_ref::<commands::SomeTargets>().is_some() {
                // A mission that visits some of its targets, the others explained.
                4
            } else {
                1
            };
            if json && !commands::stdout_emitted() {
                print_json_error(&err.to_string(), &causes, i32::from(code));
            }
            ExitCode::from(code)
        }
    }
}

/// Prints an error as one JSON object on stdout (for `--json` callers).
fn print_json_error(error: &str, causes: &[String], exit_code: i32) {
    use std::io::Write as _;
    let value = serde_json::json!({
        "error": error,
        "causes": causes,
        "exit_code": exit_code,
    });
    let _ = writeln!(std::io::stdout().lock(), "{value}");
}

/// The causes of `err` after its own message, leaving out each one whose text the error or
/// a cause above it already says (an error that prints its source, as axel-hw's `Plant`
/// does, would repeat it), as Python's messages do.
fn causes_not_said(err: &anyhow::Error) -> Vec<String> {
    let mut said = err.to_string();
    let mut causes = Vec::new();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !said.contains(&text) {
            said.push('\n');
            said.push_str(&text);
            causes.push(text);
        }
    }
    causes
}
