//! The georeference of a `Dem` as Python sees it: `MapFrame` to and from its dict (`kind`
//! "affine" or "geographic"), the axes of an affine one checked.
//!
//! May touch: axel-terrain's `MapFrame`, pyo3, the exception classes in `errors`.

use axel_terrain::{Aeqd, AffineFrame, MapFrame};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Result;

/// `(x, y)` of a Python pair, for the map frame's dict.
fn pair(d: &Bound<'_, PyDict>, key: &str) -> PyResult<[f64; 2]> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("map_frame has no {key:?}")))?;
    let (a, b): (f64, f64) = v.extract().map_err(|e| {
        PyValueError::new_err(format!("map_frame[{key:?}] is not a pair of floats: {e}"))
    })?;
    Ok([a, b])
}

/// A float of the map frame's dict.
fn number(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    d.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("map_frame has no {key:?}")))?
        .extract()
        .map_err(|e| PyValueError::new_err(format!("map_frame[{key:?}] is not a float: {e}")))
}

/// The georeference from its dict (what `Dem.map_frame` gives): `kind` "affine" with
/// `origin_map`, `x_axis_map`, `y_axis_map` (orthonormal, the DEM's handedness), or
/// "geographic" with `lat0_rad`, `lon0_rad`, `radius_m`.
pub fn map_frame_of(d: &Bound<'_, PyDict>) -> Result<MapFrame> {
    let kind: String = d
        .get_item("kind")?
        .ok_or_else(|| PyValueError::new_err("map_frame has no \"kind\""))?
        .extract()?;
    match kind.as_str() {
        "affine" => {
            let frame = AffineFrame {
                origin_map: pair(d, "origin_map")?,
                x_axis_map: pair(d, "x_axis_map")?,
                y_axis_map: pair(d, "y_axis_map")?,
            };
            let [xa, ya] = [frame.x_axis_map, frame.y_axis_map];
            let finite = [frame.origin_map, xa, ya]
                .iter()
                .flatten()
                .all(|v| v.is_finite());
            let unit = |a: [f64; 2]| (a[0].hypot(a[1]) - 1.0).abs() < 1e-9;
            let orthogonal = (xa[0] * ya[0] + xa[1] * ya[1]).abs() < 1e-9;
            // The DEM frame (x across, y down the rows) is left-handed in the map's (E, N),
            // as NORTH_UP's (1, 0), (0, -1).
            let handed = xa[0] * ya[1] - xa[1] * ya[0] < 0.0;
            if !(finite && unit(xa) && unit(ya) && orthogonal && handed) {
                return Err(PyValueError::new_err(format!(
                    "map_frame axes x_axis_map {xa:?}, y_axis_map {ya:?} must be finite, unit, \
                     orthogonal and of the north-up handedness ((1, 0), (0, -1) rotated)"
                ))
                .into());
            }
            Ok(MapFrame::Affine(frame))
        }
        "geographic" => Ok(MapFrame::Geographic(Aeqd::new(
            number(d, "lat0_rad")?,
            number(d, "lon0_rad")?,
            number(d, "radius_m")?,
        )?)),
        other => Err(PyValueError::new_err(format!(
            "map_frame kind must be \"affine\" or \"geographic\", not {other:?}"
        ))
        .into()),
    }
}

/// The georeference as a dict (see [`map_frame_of`]).
pub fn map_frame_dict<'py>(py: Python<'py>, frame: &MapFrame) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match frame {
        MapFrame::Affine(a) => {
            d.set_item("kind", "affine")?;
            d.set_item("origin_map", (a.origin_map[0], a.origin_map[1]))?;
            d.set_item("x_axis_map", (a.x_axis_map[0], a.x_axis_map[1]))?;
            d.set_item("y_axis_map", (a.y_axis_map[0], a.y_axis_map[1]))?;
        }
        MapFrame::Geographic(g) => {
            d.set_item("kind", "geographic")?;
            d.set_item("lat0_rad", g.lat0_rad)?;
            d.set_item("lon0_rad", g.lon0_rad)?;
            d.set_item("radius_m", g.radius_m)?;
        }
    }
    Ok(d)
}
