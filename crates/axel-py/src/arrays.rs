//! numpy arrays in and out: any array-like (lists, other dtypes, strided or unaligned buffers
//! such as the ones pickle protocol 5 hands back) made into an aligned 2-D array of the
//! wanted dtype by `numpy.require`, with a clear error naming the argument when it is not
//! 2-D; (n, 2) arrays of points to `[x, y]` pairs and back; arrays handed out read-only for
//! good.
//!
//! May touch: numpy (the Python package and the crate), pyo3.

use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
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

/// An (n, 2) float64 array of points into `[x, y]` pairs.
pub fn points_of(obj: &Bound<'_, PyAny>, what: &str) -> crate::errors::Result<Vec<[f64; 2]>> {
    let array = require_2d::<f64>(obj, "float64", what)?;
    let view = array.as_array();
    if view.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "{what} must be an (n, 2) array of [x, y] metres, got shape {:?}",
            view.dim()
        ))
        .into());
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// One point `(x, y)` (two numbers: a tuple, a list, an array of two), named `what` in the
/// error: a string ("150,1100", as the CLI takes it) is refused by saying so.
pub fn point_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    if let Ok(s) = obj.cast::<pyo3::types::PyString>() {
        return Err(PyValueError::new_err(format!(
            "{what} must be a point (x, y) of two numbers (metres, DEM frame), not the string {:?}: write ({})",
            s.to_string_lossy(),
            s.to_string_lossy().replace(',', ", ")
        )));
    }
    obj.extract::<[f64; 2]>().map_err(|_| {
        let shown = obj
            .repr()
            .map_or_else(|_| "?".to_owned(), |r| r.to_string_lossy().into_owned());
        PyValueError::new_err(format!(
            "{what} must be a point (x, y) of two numbers (metres, DEM frame), got {shown}"
        ))
    })
}

/// `[x, y]` pairs into an (n, 2) float64 array.
pub fn array_of<'py>(py: Python<'py>, points: &[[f64; 2]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 2])
}

/// Makes the numpy array `array` read-only (`setflags(write=False)`).
pub fn make_read_only(array: &Bound<'_, PyAny>) -> PyResult<()> {
    let kw = PyDict::new(array.py());
    kw.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kw))?;
    Ok(())
}

/// `values` (row-major, `shape` = (rows, cols)) as a read-only 2-D array that numpy refuses
/// to make writable again: the array's base is rust-numpy's holder of the Vec (neither an
/// array nor a buffer), not a writable array it was reshaped from, which would let
/// `flags.writeable = True` through.
pub fn read_only_2d<T: Element>(
    py: Python<'_>,
    values: Vec<T>,
    shape: (usize, usize),
) -> PyResult<Bound<'_, PyArray2<T>>> {
    let array = Array2::from_shape_vec(shape, values)
        .map_err(|e| PyValueError::new_err(e.to_string()))?
        .into_pyarray(py);
    make_read_only(array.as_any())?;
    Ok(array)
}
