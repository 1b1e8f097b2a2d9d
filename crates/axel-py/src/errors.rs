//! The exception hierarchy of `axel`: `AxelError` and one subclass per crate error type.
//!
//! May touch: the axel crates' error enums and pyo3 only.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _axel,
    AxelError,
    PyException,
    "Base class of every axel error."
);
create_exception!(
    _axel,
    TerrainError,
    AxelError,
    "A DEM, terrain or obstacle-detection error."
);
create_exception!(
    _axel,
    DynamicsError,
    AxelError,
    "A rover-dynamics or tension error."
);
create_exception!(_axel, PlanError, AxelError, "A planning-geometry error.");
create_exception!(
    _axel,
    HardwareError,
    AxelError,
    "A CAN bus, CANopen or simulated-rover error."
);

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AxelError", py.get_type::<AxelError>())?;
    m.add("TerrainError", py.get_type::<TerrainError>())?;
    m.add("DynamicsError", py.get_type::<DynamicsError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    m.add("HardwareError", py.get_type::<HardwareError>())?;
    Ok(())
}

/// The full cause chain of an error, one cause per `: `.
fn chain(err: &dyn std::error::Error) -> String {
    let mut msg = err.to_string();
    let mut source = err.source();
    while let Some(cause) = source {
        msg.push_str(": ");
        msg.push_str(&cause.to_string());
        source = cause.source();
    }
    msg
}

/// Converts a terrain error into `axel.TerrainError`.
pub fn terrain(err: &axel_terrain::TerrainError) -> PyErr {
    TerrainError::new_err(chain(err))
}

/// Converts a dynamics error into `axel.DynamicsError`.
pub fn dynamics(err: &axel_dyn::DynError) -> PyErr {
    DynamicsError::new_err(chain(err))
}

/// Converts a planning error into `axel.PlanError`.
pub fn plan(err: &axel_plan::PlanError) -> PyErr {
    PlanError::new_err(chain(err))
}

/// Converts a hardware error into `axel.HardwareError`.
pub fn hardware(err: &axel_hw::HwError) -> PyErr {
    HardwareError::new_err(chain(err))
}
