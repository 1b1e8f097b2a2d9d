//! Python wrapper for obstacle detection on a DEM file too large for memory, read band by
//! band (what `axel detect --stream` runs).
//!
//! Entry points: `axel.terrain.detect_obstacles_streaming`, `axel.StreamedObstacles`.
//! May touch: axel-terrain (the file it is pointed at, the labels file it is asked to write),
//! the obstacle table of `detect`, the progress runner, the exception classes in `errors`.

use std::path::PathBuf;

use axel_terrain::{
    DemFileRows, DetectionParams, NoLabels, ObstacleClass, PlaneParams, StreamOptions,
    StreamedObstacles, detect_obstacles_streaming_to_with, detect_obstacles_streaming_with,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::angles::Degrees;
use crate::errors::Result;
use crate::progress;
use crate::terrain::detect::obstacle_table;
use crate::terrain::map_frame::map_frame_dict;

/// Obstacles of a DEM file detected band by band: the obstacle table and counts of
/// `ObstacleMap`, without the label grid in memory (it went to `labels_path`, if asked).
#[pyclass(name = "StreamedObstacles", module = "axel._axel", frozen)]
pub struct PyStreamedObstacles {
    inner: StreamedObstacles,
    band_rows: usize,
    labels_path: Option<PathBuf>,
}

#[pymethods]
impl PyStreamedObstacles {
    /// The obstacle table (rows of obstacles over numpy columns), as `ObstacleMap.obstacles`
    /// gives it.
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
        self.inner.count(ObstacleClass::Positive)
    }

    /// Number of negative obstacles (holes).
    #[getter]
    fn negative(&self) -> usize {
        self.inner.count(ObstacleClass::Negative)
    }

    /// Labelled (obstacle) cells.
    #[getter]
    fn obstacle_cells(&self) -> usize {
        self.inner.obstacle_cells()
    }

    /// Definition 4.3 obstacles (chains of compatible pairs) before any merging.
    #[getter]
    fn pair_components(&self) -> usize {
        self.inner.pair_components()
    }

    /// Counts gathered while detecting, as a dict: compatible_pairs, compatible_points,
    /// segment_cells, bridged_cells, filled_cells, pair_components.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("compatible_pairs", s.compatible_pairs)?;
        d.set_item("compatible_points", s.compatible_points)?;
        d.set_item("segment_cells", s.segment_cells)?;
        d.set_item("bridged_cells", s.bridged_cells)?;
        d.set_item("filled_cells", s.filled_cells)?;
        d.set_item("pair_components", s.pair_components)?;
        Ok(d)
    }

    /// Bands each pass read.
    #[getter]
    fn bands(&self) -> usize {
        self.inner.bands()
    }

    /// Rows per band the run used (the request rounded up to a multiple of 96).
    #[getter]
    fn band_rows(&self) -> usize {
        self.band_rows
    }

    /// Wall-clock seconds of the four passes (slopes; pair scan with bridging, fill and
    /// grouping; labels; heights above the planes), reads included.
    #[getter]
    fn pass_seconds(&self) -> (f64, f64, f64, f64) {
        let [a, b, c, d] = self.inner.pass_seconds();
        (a, b, c, d)
    }

    /// Where the label grid was written (a u32 GeoTIFF, 0 free, else obstacle id), or None.
    #[getter]
    fn labels_path(&self) -> Option<PathBuf> {
        self.labels_path.clone()
    }

    /// (rows, cols) of the grid, as numpy.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.height(), self.inner.width())
    }

    /// Cell size across the slope, metres.
    #[getter]
    fn cell_x_m(&self) -> f64 {
        self.inner.cell_m()[0]
    }

    /// Cell size down the slope, metres.
    #[getter]
    fn cell_y_m(&self) -> f64 {
        self.inner.cell_m()[1]
    }

    /// Centre of cell (0, 0), metres (DEM frame, as `Dem.origin_m`).
    #[getter]
    fn origin_m(&self) -> (f64, f64) {
        let [x, y] = self.inner.origin_m();
        (x, y)
    }

    /// The file's georeference, as `Dem.map_frame` gives it.
    #[getter]
    fn map_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        map_frame_dict(py, self.inner.map_frame())
    }

    /// Pickles as its table, statistics, grid and georeference (JSON), band height and labels
    /// path: a plain result, rebuilt as it was.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<crate::Reduce<'py, (String, usize, Option<PathBuf>)>> {
        let this = slf.get();
        let json = serde_json::to_string(&this.inner)
            .map_err(|e| PyValueError::new_err(format!("StreamedObstacles: {e}")))?;
        let rebuild = slf.get_type().getattr("_from_pickle")?;
        Ok((rebuild, (json, this.band_rows, this.labels_path.clone())))
    }

    /// Rebuilds a pickled `StreamedObstacles` (see `__reduce__`).
    #[staticmethod]
    fn _from_pickle(json: &str, band_rows: usize, labels_path: Option<PathBuf>) -> PyResult<Self> {
        let inner = serde_json::from_str(json)
            .map_err(|e| PyValueError::new_err(format!("StreamedObstacles pickle: {e}")))?;
        Ok(Self {
            inner,
            band_rows,
            labels_path,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "StreamedObstacles({} obstacles: {} positive, {} negative; {} x {} in {} bands)",
            self.inner.len(),
            self.positive(),
            self.negative(),
            self.inner.width(),
            self.inner.height(),
            self.inner.bands()
        )
    }
}

/// Obstacles of the DEM file at `path` (GeoTIFF, PDS3, .npy, ESRI ASCII; metric grids),
/// read band by band, never whole: the same obstacle table, counts and labels as
/// `detect_obstacles(Dem.read(path), ...)`, in about 1 byte per point (the in-memory run
/// needs about 10).
///
/// The label grid is not returned (for a grid larger than memory it cannot be): with
/// `labels_out` it is written there as a u32 GeoTIFF as the bands are done (0 free, else
/// obstacle id), georeferenced like the DEM. `band_rows` sets the rows per band (rounded up
/// to a multiple of 96; default 960); `memory_budget_mb` instead picks the longest bands
/// whose estimated peak (the mask, one band of heights with its halo and one of labels)
/// fits, and raises `DemError` when not even 96 rows fit; give one or the other. The
/// estimate leaves out what does not grow with the grid (threads, the reader's buffers: a
/// few MB) and the obstacles' own records.
/// `progress`: a callable `(stage, done, total)` or `True` for a text bar, called as the
/// bands of each pass are done (`done / total` is the fraction done, from 0 to 1). Ctrl-C
/// (or an exception from the callback) stops it within a band, leaving no labels file.
#[pyfunction(name = "detect_obstacles_streaming")]
#[pyo3(signature = (path, h_min_m = 0.1, h_max_m = 3.0, theta_max_deg = 40.0, *, band_rows = None, memory_budget_mb = None, labels_out = None, progress = None))]
#[allow(clippy::too_many_arguments, reason = "the Python signature")]
pub fn detect_obstacles_streaming_py(
    py: Python<'_>,
    path: PathBuf,
    h_min_m: f64,
    h_max_m: f64,
    theta_max_deg: f64,
    band_rows: Option<usize>,
    memory_budget_mb: Option<f64>,
    labels_out: Option<PathBuf>,
    progress: Option<&Bound<'_, PyAny>>,
) -> Result<PyStreamedObstacles> {
    let theta_max = Degrees::Acute.terrain_rad("theta_max_deg", theta_max_deg)?;
    let params = DetectionParams::new(h_min_m, h_max_m, theta_max)?;
    let budget_bytes = match (band_rows, memory_budget_mb) {
        (Some(_), Some(_)) => {
            return Err(
                PyValueError::new_err("give band_rows or memory_budget_mb, not both").into(),
            );
        }
        (_, Some(mb)) if !(mb.is_finite() && mb > 0.0) => {
            return Err(PyValueError::new_err(format!(
                "memory_budget_mb must be finite and > 0, not {mb}"
            ))
            .into());
        }
        (_, Some(mb)) => Some((mb * f64::from(1u32 << 20)) as u64),
        (_, None) => None,
    };
    let opts = band_rows.map(StreamOptions::new).transpose()?;
    if let Some(out) = &labels_out
        && let (Ok(a), Ok(b)) = (std::fs::canonicalize(out), std::fs::canonicalize(&path))
        && a == b
    {
        return Err(PyValueError::new_err(format!(
            "labels_out {} is the DEM being read",
            out.display()
        ))
        .into());
    }
    let cb = progress::callback(py, progress, "streaming detection")?;
    let labels_path = labels_out.clone();
    let (found, opts) = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
        let mut src = DemFileRows::open(&path)?;
        let opts = match (opts, budget_bytes) {
            (Some(o), _) => o,
            (None, Some(b)) => StreamOptions::within_budget(&mut src, &params, b)?,
            (None, None) => StreamOptions::default(),
        };
        let hook = sink.hook("obstacles");
        let planes = PlaneParams::default();
        let found = match &labels_out {
            Some(out) => detect_obstacles_streaming_to_with(
                &mut src,
                &planes,
                &params,
                &opts,
                out,
                Some(&hook),
            ),
            None => detect_obstacles_streaming_with(
                &mut src,
                &planes,
                &params,
                &opts,
                &mut NoLabels,
                Some(&hook),
            ),
        }?;
        sink.send("done", 1, Some(1));
        Ok::<_, axel_terrain::TerrainError>((found, opts))
    })??;
    Ok(PyStreamedObstacles {
        inner: found,
        band_rows: opts.block_rows(),
        labels_path,
    })
}

/// Adds the streaming detection to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyStreamedObstacles>()?;
    m.add_function(wrap_pyfunction!(detect_obstacles_streaming_py, m)?)?;
    Ok(())
}
