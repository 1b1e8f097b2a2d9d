//! numpy arrays in: any array-like (lists, other dtypes, strided or unaligned buffers such as
//! the ones pickle protocol 5 hands back) made into an aligned 2-D array of the wanted dtype
//! by `numpy.require`, with a clear error naming the argument when it is not 2-D.
//!
//! May touch: numpy (the Python package and the crate), pyo3.

use numpy::{Element, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `obj` as an aligned 2-D array of `dtype` ("float64", "float32", "bool"), borrowed read-only.
pub fn require_2d<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    dtype: &str,
    what: &str,
) -> PyResult<PyReadonlyArray2<'py, T>> {
    let py = obj.py();
    let kw = PyDict::new(py);
    kw.set_item("dtype", dtype)?;
    kw.set_item("requirements", "A")?;
    let array = py
        .import("numpy")?
        .call_method("require", (obj,), Some(&kw))
        .map_err(|e| PyValueError::new_err(format!("{what} is not an array of {dtype}: {e}")))?;
    let ndim: usize = array.getattr("ndim")?.extract()?;
    if ndim != 2 {
        let shape = array.getattr("shape")?.str()?.to_string();
        return Err(PyValueError::new_err(format!(
            "{what} must be a 2-D array, got shape {shape}"
        )));
    }
    array.extract()
}

/// Whether `obj` is a numpy array of float32 (kept as float32 rather than widened).
pub fn is_float32(obj: &Bound<'_, PyAny>) -> bool {
    obj.getattr("dtype")
        .and_then(|d| d.str().map(|s| s == "float32"))
        .unwrap_or(false)
}
