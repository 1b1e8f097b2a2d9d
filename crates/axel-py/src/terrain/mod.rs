//! The `axel.terrain` side of the module: DEMs, the terrain planes, obstacle detection.
//!
//! May touch: its submodules' registration only.

pub mod dem;
pub mod detect;
pub mod geographic;
pub mod stream;

use pyo3::prelude::*;

/// Adds the terrain classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> crate::errors::Result<()> {
    dem::register(m)?;
    geographic::register(m)?;
    detect::register(m)?;
    stream::register(m)?;
    Ok(())
}
