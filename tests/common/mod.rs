//! What the end-to-end tests share: the `axel` binary and its one-JSON-object output.

use std::process::{Command, Output};

/// The `axel` binary built for these tests.
pub fn axel() -> Command {
    Command::new(env!("CARGO_BIN_EXE_axel"))
}

/// The JSON object a successful `axel ... --json` printed (fails the test otherwise).
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "axel failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}
