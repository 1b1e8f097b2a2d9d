//! Pickling a `Dem`: what `Dem.__reduce__` sends (the constructor's arguments, the
//! georeference as a keyword) and `_dem_from_pickle`, which rebuilds it.
//!
//! May touch: the `Dem` wrapper (`dem`) and its georeference dict (`map_frame`), pyo3.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::Result;
use crate::terrain::dem::PyDem;
use crate::terrain::map_frame::map_frame_dict;

/// What `Dem.__reduce__` returns: `_dem_from_pickle` and the DEM's heights, cell sizes,
/// origin, no-data mask and georeference.
pub fn reduce<'py>(slf: &Bound<'py, PyDem>) -> PyResult<crate::Reduce<'py, Bound<'py, PyTuple>>> {
    let py = slf.py();
    let this = slf.get();
    let kw = PyDict::new(py);
    kw.set_item("map_frame", map_frame_dict(py, this.inner.map_frame())?)?;
    let args = (
        PyDem::heights(slf)?,
        this.inner.cell_x_m(),
        this.inner.cell_y_m(),
        {
            let [x, y] = this.inner.origin_m();
            (x, y)
        },
        this.nodata(py)?,
        kw,
    )
        .into_pyobject(py)?;
    Ok((py.import("axel._axel")?.getattr("_dem_from_pickle")?, args))
}

/// Unpickles a `Dem` (what `Dem.__reduce__` sends: the constructor's arguments with the
/// georeference as a keyword).
#[pyfunction]
#[pyo3(name = "_dem_from_pickle")]
pub fn dem_from_pickle(
    heights: &Bound<'_, PyAny>,
    cell_x_m: f64,
    cell_y_m: f64,
    origin_m: (f64, f64),
    nodata: Option<&Bound<'_, PyAny>>,
    kw: &Bound<'_, PyDict>,
) -> Result<PyDem> {
    let frame = kw
        .get_item("map_frame")?
        .map(Bound::cast_into::<PyDict>)
        .transpose()
        .map_err(PyErr::from)?;
    PyDem::new(
        heights,
        cell_x_m,
        Some(cell_y_m),
        origin_m,
        nodata,
        frame.as_ref(),
        false,
    )
}
