//! What the benchmarks share: the Python that runs the peer scripts in `benches/peers/`.

use std::path::PathBuf;

/// The interpreter for the peers: `$AXEL_PYTHON`, else the project venv that
/// `scripts/test` makes (it has numpy, scipy and MuJoCo), else `python3` on the PATH.
pub fn peer_python() -> PathBuf {
    if let Some(python) = std::env::var_os("AXEL_PYTHON") {
        return PathBuf::from(python);
    }
    let venv = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/bin/python"));
    if venv.exists() {
        venv
    } else {
        PathBuf::from("python3")
    }
}
