//! The entry point behind `Dem.from_rasterio` for a geographic (longitude/latitude) dataset:
//! its band becomes the [`GeoGrid`] the `GeoTIFF` reader builds (cell centres from the
//! north-up transform, the mask as no-data, the body the CRS gives) and is resampled by
//! [`GeoGrid::to_local_metric`], the code path `Dem.read` takes for a geographic file.
//!
//! Only converts and calls; errors name the dataset.
//! May touch: axel-terrain, the `Dem` wrapper in `terrain` (its numpy conversion), `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::{Body, GeoGrid, LocalGrid, TerrainError};
use pyo3::prelude::*;

use crate::errors::{Error, Result};
use crate::progress;
use crate::terrain::dem::PyDem;

/// The body's axes as the CRS gives them: (semi-major m, semi-minor m).
type AxesIn = (Option<f64>, Option<f64>);

/// What to resample: (window (lon_min, lat_min, lon_max, lat_max) degrees, cell m, radius m).
type RequestIn = (Option<(f64, f64, f64, f64)>, Option<f64>, Option<f64>);

/// What `Dem.from_rasterio` calls for a geographic CRS: band `band` of `dataset` (its name,
/// for errors) as `heights` with the `nodata` mask, placed by the rasterio (GDAL) transform
/// `(a, b, c, d, e, f)` (lon = a·col + b·row + c, lat = d·col + e·row + f at pixel corners,
/// degrees), on a body of the CRS's `axes`, resampled as `request` asks (see `Dem.read`).
#[pyfunction]
#[pyo3(name = "_dem_from_geographic")]
#[pyo3(signature = (dataset, band, heights, nodata, transform, axes, request))]
fn dem_from_geographic(
    dataset: String,
    band: usize,
    heights: &Bound<'_, PyAny>,
    nodata: Option<&Bound<'_, PyAny>>,
    transform: (f64, f64, f64, f64, f64, f64),
    axes: AxesIn,
    request: RequestIn,
) -> Result<PyDem> {
    let path = PathBuf::from(&dataset);
    let named = |source: TerrainError| TerrainError::BadDem {
        path: path.clone(),
        source: Box::new(source),
    };
    let unsupported = |feature: String| TerrainError::Unsupported {
        path: path.clone(),
        format: "rasterio dataset",
        feature,
    };
    let (a, b, c, d, e, f) = transform;
    if ![a, b, c, d, e, f].iter().all(|v| v.is_finite()) {
        return Err(unsupported(format!("non-finite geographic transform {transform:?}")).into());
    }
    if b != 0.0 || d != 0.0 {
        return Err(unsupported(format!(
            "rotated or sheared geographic transform (b = {b}, d = {d}): only north-up \
             longitude/latitude grids are resampled"
        ))
        .into());
    }
    if !(a > 0.0 && e < 0.0) {
        return Err(unsupported(format!(
            "mirrored or south-up geographic transform (a = {a}, e = {e}): columns must run \
             east (a > 0) and rows south (e < 0)"
        ))
        .into());
    }
    let samples = match PyDem::new(heights, 1.0, None, (0.0, 0.0), nodata, None, false) {
        Ok(dem) => Arc::unwrap_or_clone(dem.inner),
        Err(Error::Terrain(err)) => return Err(named(err).into()),
        Err(err) => return Err(err),
    };
    if samples.nodata_count() == samples.width() * samples.height() {
        return Err(unsupported(format!(
            "band {band} holds only no-data ({} x {} pixels, all masked)",
            samples.width(),
            samples.height()
        ))
        .into());
    }
    // No name: the radius comes from the axes (or the argument), never from a body name.
    let body = Body {
        name: None,
        semi_major_m: axes.0,
        semi_minor_m: axes.1,
    };
    // Cell (0, 0)'s centre, as the GeoTIFF reader places it (PixelIsArea: half a cell in).
    let grid = GeoGrid::new(samples, c + 0.5 * a, f + 0.5 * e, a, -e, body).map_err(named)?;
    let (window, cell_m, body_radius_m) = request;
    let window_deg = window.map(|(w0, w1, w2, w3)| [w0, w1, w2, w3]);
    let dem = progress::run(heights.py(), None, progress::On::Pool, move |_| {
        // Only the cells holding the window (and one around it), as `load_dem` reads them.
        let grid = match window_deg {
            Some(w) => {
                let [c0, r0, cw, ch] = grid.pixel_window(w)?;
                grid.crop(c0, r0, cw, ch)?
            }
            None => grid,
        };
        let req = LocalGrid {
            window_deg,
            cell_m,
            body_radius_m,
        };
        grid.to_local_metric(&req).map(|(dem, _)| dem)
    })?
    .map_err(named)?;
    Ok(PyDem {
        inner: Arc::new(dem),
    })
}

/// Adds `_dem_from_geographic` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_function(wrap_pyfunction!(dem_from_geographic, m)?)?;
    Ok(())
}
