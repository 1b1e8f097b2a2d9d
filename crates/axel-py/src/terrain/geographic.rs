//! The entry point behind `Dem.from_rasterio` for a geographic (longitude/latitude) dataset:
//! its band becomes the [`GeoGrid`] the `GeoTIFF` reader builds (cell centres from the
//! north-up transform placed by `AffineFrame::from_gdal`, the mask as no-data, the body of
//! the CRS's ellipsoid by `Body::of_ellipsoid`) and is resampled by
//! [`GeoGrid::to_local_metric`], the code path `Dem.read` takes for a geographic file.
//!
//! Only converts and calls; errors name the dataset.
//! May touch: axel-terrain, the `Dem` wrapper (`dem`, its numpy conversion), the transform
//! order of `transform`, `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::{AffineFrame, Body, GeoGrid, LocalGrid, PixelAnchor, TerrainError};
use pyo3::prelude::*;

use crate::errors::{Error, Result};
use crate::progress;
use crate::terrain::dem::{Crs, PyDem};
use crate::terrain::lend::Take;
use crate::terrain::transform::gdal_order;

/// The body's ellipsoid as the CRS gives it: (semi-major m, semi-minor m, inverse
/// flattening), as `Body::of_ellipsoid` takes it.
type AxesIn = (Option<f64>, Option<f64>, Option<f64>);

/// What to resample: (window (lon_min, lat_min, lon_max, lat_max) degrees, cell m, radius m).
type RequestIn = (Option<(f64, f64, f64, f64)>, Option<f64>, Option<f64>);

/// What `Dem.from_rasterio` calls for a geographic CRS: band `band` of `dataset` (its name,
/// for errors) as `heights` with the `nodata` mask, placed by the rasterio (GDAL) transform
/// `(a, b, c, d, e, f)` (lon = a·col + b·row + c, lat = d·col + e·row + f at pixel corners,
/// degrees), on a body of the CRS's ellipsoid `axes`, resampled as `request` asks (see `Dem.read`).
/// `heights` is lent without a copy for the resampling where its layout allows, and made
/// read-only: pass only an array nothing else holds (as `axel.terrain._band_of`'s).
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
    // Placed as a metric grid is (in degrees here); only north-up grids are resampled.
    let grid = AffineFrame::from_gdal(gdal_order(transform), PixelAnchor::Corner)
        .map_err(|e| unsupported(format!("geographic transform {transform:?}: {e}")))?;
    if !grid.frame.is_north_up() {
        return Err(unsupported(format!(
            "rotated or sheared geographic transform {transform:?}: only north-up \
             longitude/latitude grids are resampled (columns east, rows south)"
        ))
        .into());
    }
    let samples = match PyDem::from_heights(
        heights,
        1.0,
        None,
        (0.0, 0.0),
        nodata,
        None,
        Crs::default(),
        Take::LendIfPossible,
    ) {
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
    let body = Body::of_ellipsoid(axes.0, axes.1, axes.2);
    // Cell (0, 0)'s centre (PixelIsArea: half a cell in): the north-up origin is (lon, −lat).
    let [lon0_deg, minus_lat0_deg] = grid.origin_m;
    let [dlon_deg, dlat_deg] = grid.cell_m;
    let grid = GeoGrid::new(samples, lon0_deg, -minus_lat0_deg, dlon_deg, dlat_deg, body)
        .map_err(named)?;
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
