//! What the end-to-end tests share: the `axel` binary, its one-JSON-object output, and the
//! data a report (plan.html, replan.html, mission.html) inlines.

use std::process::{Command, Output};

/// The `axel` binary built for these tests.
pub fn axel() -> Command {
    Command::new(env!("CARGO_BIN_EXE_axel"))
}

/// The JSON object a successful `axel ... --json` printed (fails the test otherwise).
#[allow(dead_code)] // not every test crate reads JSON
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "axel failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// The JSON the report inlines.
#[allow(dead_code)] // not every test crate reads a report
pub fn report_data(html: &str) -> serde_json::Value {
    let start = html
        .find(r#"<script id="axel-data" type="application/json">"#)
        .expect("the data script");
    let rest = &html[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</script>").unwrap();
    serde_json::from_str(&rest[open..close].replace("<\\/", "</")).expect("the data is JSON")
}
