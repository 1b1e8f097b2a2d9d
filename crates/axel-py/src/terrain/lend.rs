//! DEM heights from Python: a numpy float32 array's own memory lent to a `Dem` without a
//! copy where its layout allows (made read-only while lent), anything else copied to
//! float32.
//!
//! May touch: numpy (the array's flags and buffer), pyo3.

use std::sync::Arc;

use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;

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
// `Py<PyAny>` itself is Send + Sync.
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
        // It was made read-only when lent.
        unsafe {
            std::slice::from_raw_parts(self.ptr, self.len)
        }
    }
}

/// DEM heights from Python: (rows, cols) and their storage.
pub(super) enum HeightsIn {
    /// A numpy array's own memory, lent (see [`lend`]).
    Shared(Arc<NumpyHeights>),
    /// A row-major float32 copy.
    Copied(Vec<f32>),
}

/// The buffer of `obj` when it can be lent without a copy: an exact `numpy.ndarray` of
/// native float32, 2-D, C-contiguous, aligned, writable, owning its memory (not a view of
/// another array, whose other views could write under the DEM). The array is made
/// read-only here.
fn lend(obj: &Bound<'_, PyAny>) -> PyResult<Option<((usize, usize), NumpyHeights)>> {
    let py = obj.py();
    let ndarray = py.import("numpy")?.getattr("ndarray")?;
    if !obj.get_type().is(&ndarray) || !arrays::is_float32(obj) {
        return Ok(None);
    }
    let flags = obj.getattr("flags")?;
    let flag = |name: &str| -> PyResult<bool> { flags.getattr(name)?.extract() };
    let native: bool = obj.getattr("dtype")?.getattr("isnative")?.extract()?;
    let ndim: usize = obj.getattr("ndim")?.extract()?;
    // Only a writable array is lent: a read-only one may be a buffer numpy cannot make
    // writable again if the DEM refuses it (the lent array is restored on refusal).
    let lendable = native
        && ndim == 2
        && flag("c_contiguous")?
        && flag("aligned")?
        && flag("owndata")?
        && flag("writeable")?;
    if !lendable {
        return Ok(None);
    }
    let array = obj.cast::<PyArray2<f32>>()?;
    let kw = PyDict::new(py);
    kw.set_item("write", false)?;
    obj.call_method("setflags", (), Some(&kw))?;
    let dims = array.dims();
    let ptr = array.data().cast_const();
    Ok(Some((
        (dims[0], dims[1]),
        NumpyHeights {
            _array: obj.clone().unbind(),
            ptr,
            len: dims[0] * dims[1],
        },
    )))
}

/// Heights from Python as (rows, cols) and row-major float32 values: a float32 array that
/// owns its memory (C order, aligned, native byte order) is lent as it is unless `copy`;
/// anything else 2-D (other float32 layouts, float64, float16, integers, nested lists) is
/// copied, through float64 for the other dtypes, rounded to the DEM's float32 storage.
pub(super) fn heights_of(
    obj: &Bound<'_, PyAny>,
    copy: bool,
) -> PyResult<((usize, usize), HeightsIn)> {
    if !copy && let Some((dims, lent)) = lend(obj)? {
        return Ok((dims, HeightsIn::Shared(Arc::new(lent))));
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
