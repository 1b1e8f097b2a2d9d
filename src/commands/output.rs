//! How every subcommand speaks: one JSON object with `--json`, a human summary otherwise,
//! and progress spinners on stderr only when it is a terminal and `--quiet` is off.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

/// Whether a command printed its result on stdout (then `main` adds no JSON error object).
static EMITTED: AtomicBool = AtomicBool::new(false);

/// Whether anything was printed on stdout by [`Output::emit`].
pub fn stdout_emitted() -> bool {
    EMITTED.load(Ordering::Relaxed)
}

/// The output mode chosen on the command line (shared by reference with every command).
#[derive(Debug)]
pub struct Output {
    pub json: bool,
    pub quiet: bool,
}

impl Output {
    /// Prints `value` as one JSON object with `--json`, else the human text.
    pub fn emit<T: Serialize>(
        &self,
        value: &T,
        human: impl FnOnce() -> String,
    ) -> anyhow::Result<()> {
        let mut stdout = std::io::stdout().lock();
        EMITTED.store(true, Ordering::Relaxed);
        if self.json {
            serde_json::to_writer(&mut stdout, value).context("writing JSON to stdout")?;
            writeln!(stdout).context("writing to stdout")?;
        } else {
            writeln!(stdout, "{}", human()).context("writing to stdout")?;
        }
        Ok(())
    }

    /// A spinner with `message`, hidden when stderr is not a terminal or with `--quiet`/`--json`.
    pub fn spinner(&self, message: &str) -> Progress {
        if self.quiet || self.json || !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let bar = ProgressBar::new_spinner().with_message(message.to_owned());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.enable_steady_tick(Duration::from_millis(100));
        Progress(Some(bar))
    }
}

/// A running spinner (or nothing); cleared when finished or dropped.
pub struct Progress(Option<ProgressBar>);

impl Progress {
    /// Clears the spinner.
    pub fn finish(self) {
        drop(self);
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}
