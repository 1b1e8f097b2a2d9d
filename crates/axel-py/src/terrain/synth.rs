//! The seeded synthetic crater wall (`axel.synthetic_wall`), rendered on rayon's pool with
//! progress and Ctrl-C.
//!
//! May touch: axel-terrain's synthesis, the progress runner, the `Dem` wrapper.

use std::sync::Arc;

use axel_terrain::WallParams;
use pyo3::prelude::*;

use crate::errors::Result;
use crate::progress;
use crate::terrain::dem::PyDem;

/// The seeded synthetic crater wall (stand-in for LOLA's Shackleton north wall).
///
/// `progress`: a callable `(stage, done, total)` or `True` for a text bar, called as the
/// bands of rows are rendered (`done / total` is the fraction done, from 0 to 1). Ctrl-C
/// (or an exception from the callback) stops the synthesis within a band of rows.
#[pyfunction]
#[pyo3(signature = (seed = None, width_m = None, length_m = None, cell_m = None, *, progress = None))]
pub fn synthetic_wall(
    py: Python<'_>,
    seed: Option<u64>,
    width_m: Option<f64>,
    length_m: Option<f64>,
    cell_m: Option<f64>,
    progress: Option<&Bound<'_, PyAny>>,
) -> Result<PyDem> {
    let defaults = WallParams::default();
    let params = WallParams {
        seed: seed.unwrap_or(defaults.seed),
        width_m: width_m.unwrap_or(defaults.width_m),
        length_m: length_m.unwrap_or(defaults.length_m),
        cell_m: cell_m.unwrap_or(defaults.cell_m),
        ..defaults
    };
    let cb = progress::callback(py, progress, "synthetic wall")?;
    let dem = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
        let dem = axel_terrain::synthetic_wall_with(&params, Some(&sink.hook("synthesis")))?;
        sink.send("done", 1, Some(1));
        Ok::<_, axel_terrain::TerrainError>(dem)
    })??;
    Ok(PyDem {
        inner: Arc::new(dem),
    })
}
