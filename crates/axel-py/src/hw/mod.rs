//! The `axel.hw` side of the module: the simulated rover on its CAN bus and plan following.
//!
//! May touch: its submodules' registration only.

pub mod follow;
pub mod report;
pub mod sim_rover;

use pyo3::prelude::*;

/// Adds the hardware classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    sim_rover::register(m)?;
    follow::register(m)
}
