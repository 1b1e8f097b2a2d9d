//! Which rover a command uses: a named preset or a description file (TOML/JSON).
//!
//! May touch: axel-dyn's `Rover` loading only.

use std::path::Path;

use anyhow::Context;
use axel_dyn::Rover;

/// The rover from `--rover FILE`, else `--preset NAME`, else the preset `default`.
pub fn load(preset: Option<&str>, file: Option<&Path>, default: &str) -> anyhow::Result<Rover> {
    if let Some(path) = file {
        return Rover::from_path(path)
            .with_context(|| format!("loading the rover description {}", path.display()));
    }
    let name = preset.unwrap_or(default);
    Rover::preset(name).with_context(|| format!("choosing the rover preset {name:?}"))
}
