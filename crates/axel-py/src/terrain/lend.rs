//! DEM heights from Python: copied to float32 by default, or a numpy float32 array's own
//! memory lent to a `Dem` without a copy when the caller promises never to write to it again
//! (`Dem(..., lend=True)`; the array is made read-only). Lending is a promise, not a lock:
//! an array that owns its memory can always be made writable again (numpy allows it), and a
//! write then races the planner's threads, so nothing is lent unless asked.
//!
//! May touch: numpy (the array's flags and buffer), pyo3.

use std::sync::Arc;

use numpy::{PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;

/// How `Dem()` takes the caller's heights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Take {
    /// Copied: the caller's array stays theirs (the default).
    Copy,
    /// Lent without a copy, on the caller's promise (`lend=True`); an array whose layout
    /// cannot be lent raises `ValueError` saying why.
    Lend,
    /// Lent where the layout allows, else copied: only for arrays nobody but axel holds (the
    /// one unpickling made, a rasterio band axel read).
    LendIfPossible,
}

/// A float32 numpy array's buffer lent to a [`Dem`] without a copy: the array is held (so the
/// memory lives as long as the DEM) and was made read-only when it was lent.
pub(super) struct NumpyHeights {
    /// The array whose memory this is (kept alive; dropping it without the GIL is deferred
    /// by pyo3).
    _array: Py<PyAny>,
    ptr: *const f32,
    len: usize,
}

#[allow(
    unsafe_code,
    reason = "the numpy buffer is shared between threads read-only"
)]
// SAFETY: the buffer is only read, and the array holding it is kept alive by `_array`;
// `Py<PyAny>` itself is Send + Sync. That nobody writes it is the promise the caller made
// with `lend=True` (or axel's own, for `Take::LendIfPossible`).
unsafe impl Send for NumpyHeights {}
#[allow(
    unsafe_code,
    reason = "the numpy buffer is shared between threads read-only"
)]
// SAFETY: as for Send: shared reads only.
unsafe impl Sync for NumpyHeights {}

impl AsRef<[f32]> for NumpyHeights {
    fn as_ref(&self) -> &[f32] {
        #[allow(unsafe_code, reason = "a zero-copy view of a numpy array's buffer")]
        // SAFETY: `ptr` is the data of a C-contiguous, aligned, native float32 array of `len`
        // elements that owns its memory; `_array` keeps it alive, and numpy refuses to resize
        // an array while another reference to it is held (the contract numpy's own views
        // rely on: only `resize(refcheck=False)`, documented unsafe by numpy, breaks it).
        // It was made read-only when lent, and the caller promised (`lend=True`) not to make
        // it writable again.
        unsafe {
            std::slice::from_raw_parts(self.ptr, self.len)
        }
    }
}

/// DEM heights from Python: (rows, cols) and their storage.
pub(super) enum HeightsIn {
    /// A numpy array's own memory, lent (see [`lend`]), and whether the array was writable
    /// before (restored if the DEM refuses the heights).
    Shared(Arc<NumpyHeights>, bool),
    /// A row-major float32 copy.
    Copied(Vec<f32>),
}

/// Why `obj` cannot be lent, or None when it can: an exact `numpy.ndarray` of native
/// float32, 2-D, C-contiguous, aligned, owning its memory (not a view of another array or
/// of a buffer, whose other views could write under the DEM).
fn not_lendable(obj: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    let py = obj.py();
    let ndarray = py.import("numpy")?.getattr("ndarray")?;
    let ty = obj.get_type();
    if !ty.is(&ndarray) {
        return Ok(Some(format!("it is a {}, not a numpy.ndarray", ty.name()?)));
    }
    let dtype = obj.getattr("dtype")?;
    let native: bool = dtype.getattr("isnative")?.extract()?;
    if !arrays::is_float32(obj) || !native {
        let name = dtype.str()?;
        let order = if native {
            ""
        } else {
            " in the other byte order"
        };
        return Ok(Some(format!(
            "its dtype is {name}{order}, not native float32"
        )));
    }
    let ndim: usize = obj.getattr("ndim")?.extract()?;
    if ndim != 2 {
        return Ok(Some(format!("it has {ndim} dimensions, not 2")));
    }
    let flags = obj.getattr("flags")?;
    let flag = |name: &str| -> PyResult<bool> { flags.getattr(name)?.extract() };
    Ok(if !flag("c_contiguous")? {
        Some("it is not C-contiguous (Fortran order or strided)".into())
    } else if !flag("aligned")? {
        Some("it is not aligned".into())
    } else if !flag("owndata")? {
        Some("it does not own its memory (a view of another array or buffer)".into())
    } else {
        None
    })
}

/// Lends the buffer of `obj` (which [`not_lendable`] passed): the array is made read-only
/// here. Returns (rows, cols), the buffer, and whether it was writable before.
fn lend(obj: &Bound<'_, PyAny>) -> PyResult<((usize, usize), NumpyHeights, bool)> {
    let py = obj.py();
    let array = obj.cast::<PyArray2<f32>>()?;
    let was_writable: bool = obj.getattr("flags")?.getattr("writeable")?.extract()?;
    let kw = PyDict::new(py);
    kw.set_item("write", false)?;
    obj.call_method("setflags", (), Some(&kw))?;
    let dims = array.dims();
    let ptr = array.data().cast_const();
    Ok((
        (dims[0], dims[1]),
        NumpyHeights {
            _array: obj.clone().unbind(),
            ptr,
            len: dims[0] * dims[1],
        },
        was_writable,
    ))
}

/// Heights from Python as (rows, cols) and row-major float32 values, taken as `take` says:
/// lent when asked and the layout allows (a float32 array that owns its memory, C order,
/// aligned, native byte order); anything else 2-D (other float32 layouts, float64, float16,
/// integers, nested lists) is copied, through float64 for the other dtypes, rounded to the
/// DEM's float32 storage.
pub(super) fn heights_of(
    obj: &Bound<'_, PyAny>,
    take: Take,
) -> PyResult<((usize, usize), HeightsIn)> {
    if take != Take::Copy {
        match not_lendable(obj)? {
            None => {
                let (dims, lent, was_writable) = lend(obj)?;
                return Ok((dims, HeightsIn::Shared(Arc::new(lent), was_writable)));
            }
            Some(why) if take == Take::Lend => {
                return Err(PyValueError::new_err(format!(
                    "heights cannot be lent (lend=True) without a copy: {why}; lending takes a \
                     C-ordered, aligned numpy float32 array that owns its memory (leave out \
                     lend=True to copy it)"
                )));
            }
            Some(_) => {}
        }
    }
    if arrays::is_float32(obj) {
        let a = arrays::require_2d::<f32>(obj, "float32", "heights")?;
        let v = a.as_array();
        Ok((v.dim(), HeightsIn::Copied(v.iter().copied().collect())))
    } else {
        let a = arrays::require_2d::<f64>(obj, "float64", "heights")?;
        let v = a.as_array();
        Ok((
            v.dim(),
            HeightsIn::Copied(v.iter().map(|&h| h as f32).collect()),
        ))
    }
}
