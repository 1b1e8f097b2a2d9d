//! The Python module `axel._axel`: thin wrappers over the axel crates, numpy in and out,
//! one conversion from the crates' errors to the exception classes of `axel.errors` (`errors`).
//!
//! No algorithm lives here: each wrapper parses, calls a crate function, and converts.
//! May depend on: every axel crate, pyo3, numpy.

#![allow(
    clippy::needless_pass_by_value,
    reason = "pyo3 extracts Python arguments by value (PathBuf, PyReadonlyArray, Vec)"
)]

use pyo3::prelude::*;

mod angles;
mod arrays;
mod r#dyn;
mod errors;
mod hw;
mod plan;
mod progress;
mod terrain;

/// What a `__reduce__` returns: the callable that rebuilds the object and its arguments.
type Reduce<'py, A> = (Bound<'py, PyAny>, A);

/// The compiled core of the `axel` Python package.
#[pymodule]
fn _axel(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    terrain::register(m)?;
    r#dyn::register(m)?;
    plan::register(m)?;
    hw::register(m)?;
    errors::register(m)?;
    Ok(())
}
