//! Unpickling a `Dem`: `_dem_from_pickle` rebuilds it from what `Dem.__reduce__` sends (the
//! constructor's arguments, the georeference and the CRS as keywords), lending the heights array
//! unpickling made (only the DEM holds it) where its layout allows.
//!
//! May touch: the `Dem` wrapper (`dem`), pyo3.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Result;
use crate::terrain::dem::{Crs, PyDem};
use crate::terrain::lend::Take;

/// Unpickles a `Dem` (what `Dem.__reduce__` sends: the constructor's arguments with the
/// georeference as a keyword). `heights` is lent without a copy where its layout allows and
/// made read-only: pass only an array nothing else holds (as unpickling's is).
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
    // Pickles made before the CRS travelled have none: `None`.
    let crs = Crs {
        epsg: kw
            .get_item("crs_epsg")?
            .map(|v| v.extract::<Option<u16>>())
            .transpose()?
            .flatten(),
        name: kw
            .get_item("crs_name")?
            .map(|v| v.extract::<Option<String>>())
            .transpose()?
            .flatten(),
    };
    PyDem::from_heights(
        heights,
        cell_x_m,
        Some(cell_y_m),
        origin_m,
        nodata,
        frame.as_ref(),
        crs,
        Take::LendIfPossible,
    )
}
