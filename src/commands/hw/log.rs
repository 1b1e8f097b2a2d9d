//! `axel hw log`: a summary of an MCAP log (topics, message counts, time spans, the
//! supervisor's events). Parses, calls axel-hw's `mcap_log` and formats.
//!
//! May touch: axel-hw's MCAP reader, the file named, the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;

use axel_hw::mcap_log;
use clap::Args;

use crate::commands::output::Output;

/// `axel hw log`
#[derive(Debug, Args)]
pub struct LogArgs {
    /// The MCAP file.
    pub file: PathBuf,
}

/// Runs `axel hw log`.
pub fn run(a: &LogArgs, out: &Output) -> anyhow::Result<()> {
    let s = mcap_log::summarize(&a.file)?;
    out.emit(&s, || {
        let mut t = format!(
            "{}{}",
            a.file.display(),
            if s.complete {
                ""
            } else {
                " (truncated: read up to its last complete chunk)"
            }
        );
        for topic in &s.topics {
            let _ = write!(
                t,
                "\n{:<20} {:>8} messages  {:.3}..{:.3} s",
                topic.topic, topic.count, topic.first_s, topic.last_s
            );
        }
        for e in &s.events {
            let _ = write!(t, "\nsupervisor: {e}");
        }
        t
    })
}
