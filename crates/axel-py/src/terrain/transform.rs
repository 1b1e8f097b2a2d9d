//! A rasterio (GDAL) affine transform as the grid of a `Dem` (`Dem.from_rasterio` on a
//! projected CRS): placed by axel-terrain's `AffineFrame::from_gdal`, converted here.
//!
//! May touch: axel-terrain's georeference, the map-frame dict (`map_frame`), pyo3.

use axel_terrain::{AffineFrame, MapFrame, PixelAnchor};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Result;
use crate::terrain::map_frame::map_frame_dict;

/// `(cell_x_m, cell_y_m, origin_m, map_frame)`: a placed grid, as `Dem()` takes it.
type PlacedGrid<'py> = (f64, f64, (f64, f64), Bound<'py, PyDict>);

/// The grid of a rasterio (GDAL) affine transform `(a, b, c, d, e, f)`, map = (a·col + b·row
/// + c, d·col + e·row + f) at pixel corners: `(cell_x_m, cell_y_m, origin_m, map_frame)` as
/// `Dem()` takes them (`Dem.from_rasterio`); rotated grids of any positive cell sizes are
/// placed by their frame, sheared and mirrored ones refused (`AffineFrame::from_gdal`).
#[pyfunction]
#[pyo3(name = "_grid_of_transform")]
pub fn grid_of_transform(
    py: Python<'_>,
    transform: (f64, f64, f64, f64, f64, f64),
) -> Result<PlacedGrid<'_>> {
    let grid = AffineFrame::from_gdal(gdal_order(transform), PixelAnchor::Corner)?;
    let frame = map_frame_dict(py, &MapFrame::Affine(grid.frame))?;
    let [x0, y0] = grid.origin_m;
    Ok((grid.cell_m[0], grid.cell_m[1], (x0, y0), frame))
}

/// rasterio's `Affine(a, b, c, d, e, f)` in GDAL's geotransform order `[c, a, b, f, d, e]`.
pub fn gdal_order(transform: (f64, f64, f64, f64, f64, f64)) -> [f64; 6] {
    let (a, b, c, d, e, f) = transform;
    [c, a, b, f, d, e]
}
