//! Python wrappers for DEMs, the synthetic crater wall and the terrain plane model.
//!
//! Entry points: `axel.Dem`, `axel.synthetic_wall`, `axel.TerrainModel`.
//! May touch: axel-terrain, numpy conversion, the exception classes in `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::{Dem, PlaneClass, PlaneParams, TerrainModel, WallParams};
use numpy::ndarray::ArrayView2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays;
use crate::errors::Result;
use crate::progress;

/// Heights from Python as (rows, cols) and row-major float32 values: a float32 array as it
/// is, anything else 2-D (float64, float16, integers, nested lists) through float64, rounded
/// to the DEM's float32 storage.
fn heights_of(obj: &Bound<'_, PyAny>) -> PyResult<((usize, usize), Vec<f32>)> {
    if arrays::is_float32(obj) {
        let a = arrays::require_2d::<f32>(obj, "float32", "heights")?;
        let v = a.as_array();
        Ok((v.dim(), v.iter().copied().collect()))
    } else {
        let a = arrays::require_2d::<f64>(obj, "float64", "heights")?;
        let v = a.as_array();
        Ok((v.dim(), v.iter().map(|&h| h as f32).collect()))
    }
}

/// A digital elevation model: heights on a regular grid, metres (row index grows with y).
#[pyclass(name = "Dem", module = "axel._axel", frozen)]
pub struct PyDem {
    /// The grid (shared with the jobs that run on their own thread).
    pub inner: Arc<Dem>,
}

#[pymethods]
impl PyDem {
    /// A DEM from a 2-D array of heights (rows = y), with an optional boolean no-data mask.
    #[new]
    #[pyo3(signature = (heights, cell_x_m = 1.0, cell_y_m = None, origin_m = (0.0, 0.0), nodata = None))]
    fn new(
        heights: &Bound<'_, PyAny>,
        cell_x_m: f64,
        cell_y_m: Option<f64>,
        origin_m: (f64, f64),
        nodata: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let ((rows, cols), values) = heights_of(heights)?;
        let mask = match nodata {
            Some(mask) if !mask.is_none() => {
                let mask = arrays::require_2d::<bool>(mask, "bool", "nodata")?;
                let mask = mask.as_array();
                if mask.dim() != (rows, cols) {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "nodata mask shape {:?} differs from heights shape {:?}",
                        mask.dim(),
                        (rows, cols)
                    ))
                    .into());
                }
                Some(mask.iter().copied().collect())
            }
            _ => None,
        };
        let dem = Dem::with_nodata(
            cols,
            rows,
            cell_x_m,
            cell_y_m.unwrap_or(cell_x_m),
            values,
            mask,
        )?
        .with_origin([origin_m.0, origin_m.1]);
        Ok(Self {
            inner: Arc::new(dem),
        })
    }

    /// Reads a DEM file (GeoTIFF, ESRI ASCII grid, NumPy .npy, PDS3 .IMG/.LBL).
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> Result<Self> {
        let dem = progress::run(py, None, move |_| axel_terrain::read_dem(&path))??;
        Ok(Self {
            inner: Arc::new(dem),
        })
    }

    /// A DEM from an open rasterio dataset (north-up; band `band`; its mask as no-data).
    /// Needs rasterio only to open the dataset; see `axel.terrain`.
    #[staticmethod]
    #[pyo3(signature = (dataset, band = 1))]
    fn from_rasterio<'py>(dataset: &Bound<'py, PyAny>, band: usize) -> PyResult<Bound<'py, PyAny>> {
        let py = dataset.py();
        py.import("axel.terrain")?
            .call_method1("_dem_from_rasterio", (dataset, band))
    }

    /// The DEM as an `xarray.DataArray` (dims ("y", "x"), coordinates in metres, DEM frame);
    /// needs xarray.
    fn to_xarray<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("axel.terrain")?
            .call_method1("_dem_to_xarray", (slf,))
    }

    /// Pickles as its heights, cell sizes, origin and no-data mask (a georeference other
    /// than the default north-up one is not kept).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let args = (
            Self::heights(slf)?,
            this.inner.cell_x_m(),
            this.inner.cell_y_m(),
            this.origin_m(),
            this.nodata(py)?,
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }

    /// Writes the DEM; the format follows the extension.
    fn write(&self, py: Python<'_>, path: PathBuf) -> Result<()> {
        py.detach(|| axel_terrain::write_dem(&self.inner, &path))
            .map_err(Into::into)
    }

    /// Heights as a read-only (rows, cols) float32 array: a view of the DEM's own storage
    /// (no copy) when it has no no-data cells, else a copy with NaN in the no-data cells.
    /// `.copy()` it to edit.
    #[getter]
    fn heights<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let py = slf.py();
        let dem = &slf.get().inner;
        let shape = (dem.height(), dem.width());
        let array = if let Some(mask) = dem.nodata_mask() {
            let mut values = dem.heights().to_vec();
            for (h, &hole) in values.iter_mut().zip(mask) {
                if hole {
                    *h = f32::NAN;
                }
            }
            values.into_pyarray(py).reshape([shape.0, shape.1])?
        } else {
            let view = ArrayView2::from_shape(shape, dem.heights())
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            #[allow(unsafe_code, reason = "a zero-copy view of the DEM's heights")]
            // SAFETY: the memory is the heights Vec inside the `Arc<Dem>` this frozen `Dem`
            // holds; nothing mutates or reallocates it while the `Dem` lives, and the array
            // keeps the `Dem` alive (its base). It is made read-only just below.
            unsafe {
                PyArray2::borrow_from_array(&view, slf.clone().into_any())
            }
        };
        let kw = PyDict::new(py);
        kw.set_item("write", false)?;
        array.call_method("setflags", (), Some(&kw))?;
        Ok(array)
    }

    /// The no-data mask as a (rows, cols) bool array (`True` = no data), or None.
    #[getter]
    fn nodata<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<bool>>>> {
        self.inner
            .nodata_mask()
            .map(|mask| {
                mask.to_vec()
                    .into_pyarray(py)
                    .reshape([self.inner.height(), self.inner.width()])
            })
            .transpose()
    }

    /// Number of columns (x).
    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }

    /// Number of rows (y).
    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }

    /// (rows, cols), as numpy.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.height(), self.inner.width())
    }

    /// Cell size across the slope, metres.
    #[getter]
    fn cell_x_m(&self) -> f64 {
        self.inner.cell_x_m()
    }

    /// Cell size down the slope, metres.
    #[getter]
    fn cell_y_m(&self) -> f64 {
        self.inner.cell_y_m()
    }

    /// Centre of cell (0, 0), metres.
    #[getter]
    fn origin_m(&self) -> (f64, f64) {
        let [x, y] = self.inner.origin_m();
        (x, y)
    }

    /// Number of no-data cells.
    #[getter]
    fn nodata_count(&self) -> usize {
        self.inner.nodata_count()
    }

    /// The sub-grid of `width` columns from `col0` and `height` rows from `row0`.
    fn window(&self, col0: usize, row0: usize, width: usize, height: usize) -> Result<Self> {
        let inner = self.inner.window(col0, row0, width, height)?;
        Ok(Self {
            inner: Arc::new(inner),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Dem({} x {}, cell {} x {} m, {} no-data)",
            self.inner.width(),
            self.inner.height(),
            self.inner.cell_x_m(),
            self.inner.cell_y_m(),
            self.inner.nodata_count()
        )
    }
}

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
    let dem = progress::run(py, cb.as_ref(), move |sink| {
        let dem = axel_terrain::synthetic_wall_with(&params, Some(&sink.hook("synthesis")))?;
        sink.send("done", 1, Some(1));
        Ok::<_, axel_terrain::TerrainError>(dem)
    })??;
    Ok(PyDem {
        inner: Arc::new(dem),
    })
}

/// Terrain planes (§4.3): one per DEM row, each tether-free or tether-demand.
#[pyclass(name = "TerrainModel", module = "axel._axel", frozen)]
pub struct PyTerrainModel {
    pub inner: TerrainModel,
    /// The DEM the planes were built on (obstacle detection needs both).
    pub dem: Py<PyDem>,
}

#[pymethods]
impl PyTerrainModel {
    /// Builds the planes of `dem`; planes steeper than the threshold are tether-demand.
    #[new]
    #[pyo3(signature = (dem, max_tether_free_slope_deg = None))]
    fn new(dem: Bound<'_, PyDem>, max_tether_free_slope_deg: Option<f64>) -> Result<Self> {
        let params = PlaneParams {
            max_tether_free_slope_rad: max_tether_free_slope_deg.map_or(
                PlaneParams::default().max_tether_free_slope_rad,
                f64::to_radians,
            ),
        };
        let inner = TerrainModel::new(&dem.get().inner, &params)?;
        Ok(Self {
            inner,
            dem: dem.unbind(),
        })
    }

    /// Signed slope α of each row's plane, radians (Definition 4.4's α).
    #[getter]
    fn slopes_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let slopes: Vec<f64> = self.inner.planes().iter().map(|p| p.slope_rad).collect();
        slopes.into_pyarray(py)
    }

    /// y of each plane's row, metres.
    #[getter]
    fn y_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let ys: Vec<f64> = self.inner.planes().iter().map(|p| p.y_m).collect();
        ys.into_pyarray(py)
    }

    /// True where the plane is tether-demand.
    #[getter]
    fn tether_demand<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let demand: Vec<bool> = self
            .inner
            .planes()
            .iter()
            .map(|p| p.class == PlaneClass::TetherDemand)
            .collect();
        demand.into_pyarray(py)
    }

    /// The threshold between tether-free and tether-demand, degrees.
    #[getter]
    fn max_tether_free_slope_deg(&self) -> f64 {
        self.inner.params().max_tether_free_slope_rad.to_degrees()
    }

    /// The DEM the planes were built on.
    #[getter]
    fn dem(&self, py: Python<'_>) -> Py<PyDem> {
        self.dem.clone_ref(py)
    }

    fn __len__(&self) -> usize {
        self.inner.planes().len()
    }

    /// Pickles as its DEM and threshold (the planes are rebuilt on unpickling).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> crate::Reduce<'py, (Py<PyDem>, f64)> {
        let this = slf.get();
        (
            slf.get_type().into_any(),
            (
                this.dem.clone_ref(slf.py()),
                this.max_tether_free_slope_deg(),
            ),
        )
    }
}

/// Adds the terrain classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyDem>()?;
    m.add_class::<PyTerrainModel>()?;
    m.add_function(wrap_pyfunction!(synthetic_wall, m)?)?;
    Ok(())
}
