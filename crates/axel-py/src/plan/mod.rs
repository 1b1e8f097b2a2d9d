//! The `axel.plan` side of the module: the planning geometry, the planner, its plans and
//! replanning.
//!
//! May touch: its submodules' registration only.

pub mod geometry;
pub mod mission;
pub mod planner;
pub mod replan;

use pyo3::prelude::*;

/// Adds the planning classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> crate::errors::Result<()> {
    geometry::register(m)?;
    planner::register(m)?;
    replan::register(m)?;
    mission::register(m)?;
    Ok(())
}
