//! Python wrappers for sloped-terrain obstacle detection (§4.4, Definition 4.4).
//!
//! Entry points: `axel.detect_obstacles`, `axel.ObstacleMap` (its obstacle table also serves
//! `stream`).
//! May touch: axel-terrain, numpy conversion, the exception classes in `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::{
    DetectionParams, Obstacle, ObstacleClass, ObstacleMap, PlaneParams, TerrainModel,
    detect_obstacles_with,
};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

use crate::angles::Degrees;
use crate::arrays;
use crate::errors::Result;
use crate::progress;
use crate::terrain::dem::PyDem;
use crate::terrain::model::PyTerrainModel;

/// Obstacles of a DEM: labels, the obstacle table, outlines and the exports.
#[pyclass(name = "ObstacleMap", module = "axel._axel", frozen)]
pub struct PyObstacleMap {
    inner: ObstacleMap,
    dem: Py<PyDem>,
    /// What `detect_obstacles` was given (a Dem or a TerrainModel) and its parameters: what
    /// pickling sends (detection is rerun on unpickling; it is deterministic).
    source: Py<PyAny>,
    params: (f64, f64, f64),
    /// The label grid as a read-only numpy array, made on first access.
    labels: PyOnceLock<Py<PyArray2<u32>>>,
}

/// What unpickling passes to `detect_obstacles`: the input and (h_min_m, h_max_m, theta_max_deg).
type DetectArgs = (Py<PyAny>, f64, f64, f64);

/// One outline for Python: (obstacle id, class name, (n, 2) array of [x, y] metres).
type OutlineTuple<'py> = (u32, &'static str, Bound<'py, PyArray2<f64>>);

/// `"positive"` / `"negative"` / None into a class filter.
fn class_filter(only: Option<&str>) -> Result<Option<ObstacleClass>> {
    match only {
        None => Ok(None),
        Some("positive") => Ok(Some(ObstacleClass::Positive)),
        Some("negative") => Ok(Some(ObstacleClass::Negative)),
        Some(other) => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "only must be 'positive', 'negative' or None, not {other:?}"
        ))
        .into()),
    }
}

/// The obstacle table of `obs` as an `axel._table.ObstacleTable` over numpy columns (see
/// `ObstacleMap.obstacles`): `len()` the obstacles, indexing and iteration by row.
pub fn obstacle_table<'py>(py: Python<'py>, obs: &[Obstacle]) -> Result<Bound<'py, PyAny>> {
    let table = PyDict::new(py);
    macro_rules! column {
        ($name:literal, $f:expr) => {
            table.set_item(
                $name,
                obs.iter().map($f).collect::<Vec<_>>().into_pyarray(py),
            )?;
        };
    }
    column!("id", |o| o.id);
    column!("positive", |o| o.class == ObstacleClass::Positive);
    column!("cells", |o| o.cells as u64);
    column!("ring_cells", |o| o.ring_cells as u64);
    column!("centroid_x_m", |o| o.centroid_m[0]);
    column!("centroid_y_m", |o| o.centroid_m[1]);
    column!("peak_above_plane_m", |o| o.peak_above_plane_m);
    column!("mean_above_ring_m", |o| o.mean_above_ring_m);
    column!("col_min", |o| o.bbox.col_min as u64);
    column!("col_max", |o| o.bbox.col_max as u64);
    column!("row_min", |o| o.bbox.row_min as u64);
    column!("row_max", |o| o.bbox.row_max as u64);
    Ok(py
        .import("axel._table")?
        .getattr("ObstacleTable")?
        .call1((table,))?)
}

impl PyObstacleMap {
    /// The wrapped obstacle map.
    pub fn map(&self) -> &ObstacleMap {
        &self.inner
    }
}

#[pymethods]
impl PyObstacleMap {
    /// Obstacle id per cell as a (rows, cols) uint32 array, 0 = obstacle-free. Made once and
    /// read-only for good (numpy refuses to make it writable): every access returns the same
    /// array (`.copy()` it to edit).
    #[getter]
    fn labels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let array = self.labels.get_or_try_init(py, || -> PyResult<_> {
            let shape = (self.inner.height(), self.inner.width());
            Ok(arrays::read_only_2d(py, self.inner.labels().to_vec(), shape)?.unbind())
        })?;
        Ok(array.bind(py).clone())
    }

    /// Pickles as the detection's input and parameters; unpickling detects again.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<crate::Reduce<'py, DetectArgs>> {
        let py = slf.py();
        let this = slf.get();
        let detect = py.import("axel._axel")?.getattr("detect_obstacles")?;
        let (h_min, h_max, theta) = this.params;
        Ok((detect, (this.source.clone_ref(py), h_min, h_max, theta)))
    }

    /// The obstacle table (`axel._table.ObstacleTable`): one row per obstacle (`len()` the
    /// number of obstacles, `table[i]` a row, iteration by row) over numpy columns
    /// (`table["id"]`): id, positive, cells, ring_cells, centroid_x_m, centroid_y_m,
    /// peak_above_plane_m, mean_above_ring_m, and the bounding box in cells (col_min,
    /// col_max, row_min, row_max).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        obstacle_table(py, self.inner.obstacles())
    }

    /// Number of obstacle groups.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Number of positive obstacles (they snag the tether).
    #[getter]
    fn positive(&self) -> usize {
        self.inner.positive_count()
    }

    /// Number of negative obstacles (holes).
    #[getter]
    fn negative(&self) -> usize {
        self.inner.negative_count()
    }

    /// Each obstacle's outline: a list of (id, class, (n, 2) float64 array of [x, y] metres),
    /// counter-clockwise, simplified within `tolerance_m` without ever shrinking.
    #[pyo3(signature = (tolerance_m = 0.0, only = None))]
    fn outlines<'py>(
        &self,
        py: Python<'py>,
        tolerance_m: f64,
        only: Option<&str>,
    ) -> Result<Vec<OutlineTuple<'py>>> {
        let filter = class_filter(only)?;
        let outlines = self.inner.outlines(tolerance_m)?;
        outlines
            .into_iter()
            .filter(|o| filter.is_none_or(|c| o.class == c))
            .map(|o| {
                let n = o.vertices.len();
                let flat: Vec<f64> = o.vertices.into_iter().flatten().collect();
                let array = PyArray1::from_vec(py, flat).reshape([n, 2])?;
                Ok((o.obstacle_id, o.class.as_str(), array))
            })
            .collect()
    }

    /// The obstacles as a GeoJSON FeatureCollection string.
    #[pyo3(signature = (tolerance_m = 0.0))]
    fn to_geojson(&self, tolerance_m: f64) -> Result<String> {
        axel_terrain::obstacles_geojson(&self.inner, tolerance_m).map_err(Into::into)
    }

    /// Writes a PNG like Fig. 4.16 (`only="positive"` for Fig. 4.16b).
    #[pyo3(signature = (path, only = None))]
    fn write_png(&self, path: PathBuf, only: Option<&str>) -> Result<()> {
        axel_terrain::write_obstacles_png(&self.inner, class_filter(only)?, &path)
            .map_err(Into::into)
    }

    /// Writes the label grid as a GeoTIFF georeferenced like the DEM.
    fn write_labels(&self, py: Python<'_>, path: PathBuf) -> Result<()> {
        let dem = self.dem.bind(py).get();
        axel_terrain::write_labels(&self.inner, &dem.inner, &path).map_err(Into::into)
    }

    fn __repr__(&self) -> String {
        format!(
            "ObstacleMap({} obstacles: {} positive, {} negative)",
            self.inner.len(),
            self.inner.positive_count(),
            self.inner.negative_count()
        )
    }
}

/// Obstacles by sloped-terrain compatibility (Definition 4.4), connected, filled and classed.
///
/// `dem_or_model` is a `Dem` (planes built with the default tether-free threshold) or a
/// `TerrainModel`. `progress`: a callable `(stage, done, total)` or `True` for a text bar,
/// called at the planes and then as the bands of rows are scanned (`done / total` is the
/// fraction done, from 0 to 1). Ctrl-C (or an exception from the callback) stops the
/// detection within a band of rows.
#[pyfunction(name = "detect_obstacles")]
#[pyo3(signature = (dem_or_model, h_min_m = 0.1, h_max_m = 3.0, theta_max_deg = 40.0, *, progress = None))]
pub fn detect_obstacles_py(
    py: Python<'_>,
    dem_or_model: &Bound<'_, PyAny>,
    h_min_m: f64,
    h_max_m: f64,
    theta_max_deg: f64,
    progress: Option<&Bound<'_, PyAny>>,
) -> Result<PyObstacleMap> {
    // The angle checked in the unit it was given in (the crate checks its radians).
    let theta_max = Degrees::Acute.terrain_rad("theta_max_deg", theta_max_deg)?;
    let params = DetectionParams::new(h_min_m, h_max_m, theta_max)?;
    let (dem, model) = if let Ok(model) = dem_or_model.cast::<PyTerrainModel>() {
        (
            model.get().dem.clone_ref(py),
            Some(model.get().inner.clone()),
        )
    } else if let Ok(given) = dem_or_model.cast::<PyDem>() {
        (given.clone().unbind(), None)
    } else {
        return Err(PyTypeError::new_err(
            "detect_obstacles takes an axel.Dem or an axel.TerrainModel",
        )
        .into());
    };
    let grid = Arc::clone(&dem.bind(py).get().inner);
    let cb = progress::callback(py, progress, "detection")?;
    let map = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
        sink.send("planes", 0, Some(1));
        let model = match model {
            Some(m) => m,
            None => TerrainModel::new(&grid, &PlaneParams::default())?,
        };
        let map = detect_obstacles_with(&grid, &model, &params, Some(&sink.hook("obstacles")))?;
        sink.send("done", 1, Some(1));
        Ok::<_, axel_terrain::TerrainError>(map)
    })??;
    Ok(PyObstacleMap {
        inner: map,
        dem,
        source: dem_or_model.clone().unbind(),
        params: (h_min_m, h_max_m, theta_max_deg),
        labels: PyOnceLock::new(),
    })
}

/// Adds the detection classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyObstacleMap>()?;
    m.add_function(wrap_pyfunction!(detect_obstacles_py, m)?)?;
    Ok(())
}
