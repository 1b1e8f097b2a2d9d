//! The `axel.dyn` side of the module: rovers, simulation, tension and the wheel models.
//!
//! May touch: its submodules' registration only.

pub mod rover;
pub mod simulate;
pub mod statics;

use pyo3::prelude::*;

/// Adds the dynamics classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> crate::errors::Result<()> {
    rover::register(m)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    statics::register(m)?;
    Ok(())
}
