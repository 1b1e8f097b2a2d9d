//! The Python peer of the map-output tests (rasterio, pyproj, shapely, numpy): found in
//! `$AXEL_PYTHON`, the project's venv (`.venv/bin/python`) or `python3`; missing, a test says
//! so and passes — except under CI=true, where it fails. Included by the tests that use it
//! (`#[path = "common/python_peer.rs"] mod python_peer;`).

use std::path::{Path, PathBuf};

/// A Python that imports `modules` (comma-separated), or `None` (a failure under CI=true,
/// naming `checks`: what CI must not lose).
pub fn python_with(modules: &str, checks: &str) -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    for py in [
        std::env::var_os("AXEL_PYTHON").map(PathBuf::from),
        Some(venv),
        Some(PathBuf::from("python3")),
    ]
    .into_iter()
    .flatten()
    {
        let ok = std::process::Command::new(&py)
            .args(["-c", &format!("import {modules}")])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(py);
        }
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{modules} not installed (the venv's requirements-test.txt has them): CI must check {checks}"
    );
    eprintln!("skipped: no Python with {modules}");
    None
}

/// Runs `code` in `py` with `args`; its stdout, trimmed (fails the test on a Python error).
#[allow(
    dead_code,
    reason = "not every test that finds the peer runs code through this"
)]
pub fn python(py: &Path, code: &str, args: &[&Path]) -> String {
    let out = std::process::Command::new(py)
        .args(["-c", code])
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_owned()
}
