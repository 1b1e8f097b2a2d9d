//! The `axel.Dem` class: a DEM's heights (copied from numpy, or lent without a copy on the
//! caller's promise: `lend`), grid, no-data mask and georeference (`map_frame`), reading,
//! writing and windows; `Dem.from_rasterio` and `to_xarray` hand over to `axel.terrain`. The
//! heights it hands back are read-only for good (numpy refuses to make them writable).
//!
//! May touch: axel-terrain's `Dem` and file formats, numpy conversion, the progress runner,
//! the exception classes in `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::Dem;
use numpy::ndarray::ArrayView2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays;
use crate::errors::Result;
use crate::progress;
use crate::terrain::lend::{HeightsIn, Take, heights_of};
use crate::terrain::map_frame::{map_frame_dict, map_frame_of};

/// The CRS a DEM's map coordinates are in, as a file names it: its EPSG code and its name
/// (either may be unknown).
#[derive(Debug, Clone, Default)]
pub(crate) struct Crs {
    pub(crate) epsg: Option<u16>,
    pub(crate) name: Option<String>,
}

/// A digital elevation model: heights on a regular grid, metres (row index grows with y).
#[pyclass(name = "Dem", module = "axel._axel", frozen, weakref)]
pub struct PyDem {
    /// The grid (shared with the jobs that run on their own thread).
    pub inner: Arc<Dem>,
}

impl PyDem {
    /// `Dem()` with the heights taken as `take` says (`Take::LendIfPossible` for the arrays
    /// only axel holds: unpickling's, a rasterio band's).
    #[allow(
        clippy::too_many_arguments,
        reason = "Dem()'s own arguments, passed on"
    )]
    pub(crate) fn from_heights(
        heights: &Bound<'_, PyAny>,
        cell_x_m: f64,
        cell_y_m: Option<f64>,
        origin_m: (f64, f64),
        nodata: Option<&Bound<'_, PyAny>>,
        map_frame: Option<&Bound<'_, PyDict>>,
        crs: Crs,
        take: Take,
    ) -> Result<Self> {
        let frame = map_frame.map(map_frame_of).transpose()?;
        let mask = match nodata {
            Some(mask) if !mask.is_none() => {
                let mask = arrays::require_2d::<bool>(mask, "bool", "nodata")?;
                let mask = mask.as_array();
                Some((mask.dim(), mask.iter().copied().collect::<Vec<bool>>()))
            }
            _ => None,
        };
        // The mask is checked before the heights are lent (and their array made read-only).
        let shape_of = |obj: &Bound<'_, PyAny>| -> Option<(usize, usize)> {
            obj.getattr("shape").ok()?.extract().ok()
        };
        if let (Some((mask_dims, _)), Some(dims)) = (&mask, shape_of(heights))
            && *mask_dims != dims
        {
            return Err(mask_shape_error(*mask_dims, dims).into());
        }
        let ((rows, cols), values) = heights_of(heights, take)?;
        let mask = match mask {
            Some((dims, _)) if dims != (rows, cols) => {
                return Err(mask_shape_error(dims, (rows, cols)).into());
            }
            Some((_, m)) => Some(m),
            None => None,
        };
        let cell_y_m = cell_y_m.unwrap_or(cell_x_m);
        let dem = match values {
            HeightsIn::Shared(buf, was_writable) => {
                let lent = Dem::from_shared(cols, rows, cell_x_m, cell_y_m, buf, mask);
                if lent.is_err() && was_writable {
                    // Refused (a NaN, a bad cell size): the array is the caller's again.
                    let kw = PyDict::new(heights.py());
                    kw.set_item("write", true)?;
                    heights.call_method("setflags", (), Some(&kw))?;
                }
                lent
            }
            HeightsIn::Copied(v) => Dem::with_nodata(cols, rows, cell_x_m, cell_y_m, v, mask),
        }?
        .with_origin([origin_m.0, origin_m.1])
        .with_crs_epsg(crs.epsg)
        .with_crs_name(crs.name);
        let dem = match frame {
            Some(f) => dem.with_map_frame(f),
            None => dem,
        };
        Ok(Self {
            inner: Arc::new(dem),
        })
    }
}

#[pymethods]
impl PyDem {
    /// A DEM from a 2-D array of heights (rows = y), with an optional boolean no-data mask
    /// and georeference (`map_frame`, a dict as `Dem.map_frame` gives; default north-up;
    /// `crs_epsg` and `crs_name`, the CRS those map coordinates are in, which `write` puts in
    /// a GeoTIFF).
    ///
    /// The heights are copied (to float32; through float64 for other dtypes): the array
    /// stays yours, and writing to it later changes neither the DEM nor any planner or
    /// detection built on it. `lend=True` lends a numpy float32 array without a copy instead
    /// (it must own its memory, in C order, aligned, of native byte order, as `np.load` of a
    /// float32 file and `astype(np.float32)` give; anything else raises `ValueError`
    /// saying why): the DEM reads that memory, keeps the array alive, and makes it read-only.
    /// With `lend=True` you promise never to make the array writable again
    /// (`a.flags.writeable = True`, `a.setflags(write=True)`) nor to write to it (or through
    /// a view of it made before) while the DEM, or anything built on it, lives: the
    /// planner's threads read the heights with the GIL released, so breaking the promise is
    /// a data race, and a planner already built keeps the obstacles it found on the old
    /// heights. If the DEM refuses the heights, a lent array is made writable again (when it
    /// was).
    #[new]
    #[pyo3(signature = (heights, cell_x_m = 1.0, cell_y_m = None, origin_m = (0.0, 0.0), nodata = None, *, map_frame = None, crs_epsg = None, crs_name = None, lend = false))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python constructor's arguments"
    )]
    fn new(
        heights: &Bound<'_, PyAny>,
        cell_x_m: f64,
        cell_y_m: Option<f64>,
        origin_m: (f64, f64),
        nodata: Option<&Bound<'_, PyAny>>,
        map_frame: Option<&Bound<'_, PyDict>>,
        crs_epsg: Option<u16>,
        crs_name: Option<String>,
        lend: bool,
    ) -> Result<Self> {
        let take = if lend { Take::Lend } else { Take::Copy };
        let crs = Crs {
            epsg: crs_epsg,
            name: crs_name,
        };
        Self::from_heights(
            heights, cell_x_m, cell_y_m, origin_m, nodata, map_frame, crs, take,
        )
    }

    /// The EPSG code of the CRS the map coordinates are in, `None` when unknown (the file
    /// names none, or the DEM was made without one).
    #[getter]
    fn crs_epsg(&self) -> Option<u16> {
        self.inner.crs_epsg()
    }

    /// The CRS's name as the file gives it ("WGS 84 / UTM zone 20S"), `None` when it gives
    /// none.
    #[getter]
    fn crs_name(&self) -> Option<String> {
        self.inner.crs_name().map(str::to_owned)
    }

    /// Whether the heights are a numpy array's memory lent without a copy (`lend=True`).
    #[getter]
    fn shares_heights(&self) -> bool {
        self.inner.shares_heights()
    }

    /// The georeference, how DEM-frame points lie in the file's CRS, as a dict: `kind`
    /// "affine" (a projected CRS: `map = origin_map + x * x_axis_map + y * y_axis_map`,
    /// metres; north-up is origin (0, 0), axes (1, 0) and (0, -1)) or "geographic"
    /// (longitude/latitude through the azimuthal equidistant projection centred at
    /// `lat0_rad`, `lon0_rad` on a sphere of `radius_m`).
    #[getter]
    fn map_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        map_frame_dict(py, self.inner.map_frame())
    }

    /// Map coordinates of the DEM-frame point `p_in_dem` (x, y metres): (E, N) metres, or
    /// (longitude, latitude) degrees for a geographic frame.
    fn dem_to_map(&self, p_in_dem: (f64, f64)) -> Result<(f64, f64)> {
        let [a, b] = self.inner.dem_to_map([p_in_dem.0, p_in_dem.1])?;
        Ok((a, b))
    }

    /// The DEM-frame point (x, y metres) of the map coordinates `p_in_map` (as
    /// `dem_to_map` gives them); what `Planner.plan` takes as anchor and goal.
    fn map_to_dem(&self, p_in_map: (f64, f64)) -> Result<(f64, f64)> {
        let [x, y] = self.inner.map_to_dem([p_in_map.0, p_in_map.1])?;
        Ok((x, y))
    }

    /// Reads a DEM file (GeoTIFF, ESRI ASCII grid, NumPy .npy, PDS3 .IMG/.LBL). `window`:
    /// (x_min, y_min, x_max, y_max) in the file's CRS (easting/northing metres, or
    /// longitude/latitude degrees for a geographic grid), only that part read. A geographic
    /// grid is resampled to a local metric grid (azimuthal equidistant about the window's
    /// centre; `map_frame` gives lon/lat back) with cells of `resample_cell_m` (default: the
    /// file's north-south cell) on a body of radius `body_radius_m` (default: the file's, or
    /// the body's it names; `DemError` when neither is known). `dem_cell_m`: the cell size,
    /// metres, of a file that gives none (a .npy, a TIFF without georeferencing tags; its
    /// first cell's centre at (0, 0), `window` in these metres); without it such a file is
    /// read with 1 m cells and a `UserWarning` says so; `DemError` for a file with its own.
    #[staticmethod]
    #[pyo3(signature = (path, *, window = None, body_radius_m = None, resample_cell_m = None, dem_cell_m = None))]
    fn read(
        py: Python<'_>,
        path: PathBuf,
        window: Option<(f64, f64, f64, f64)>,
        body_radius_m: Option<f64>,
        resample_cell_m: Option<f64>,
        dem_cell_m: Option<f64>,
    ) -> Result<Self> {
        let opts = axel_terrain::LoadOptions {
            window: window.map(|(a, b, c, d)| [a, b, c, d]),
            cell_m: resample_cell_m,
            body_radius_m,
            unplaced_cell_m: dem_cell_m,
            ..axel_terrain::LoadOptions::default()
        };
        let shown = path.display().to_string();
        let loaded = progress::run(py, None, progress::On::Pool, move |_| {
            axel_terrain::load_dem(&path, &opts)
        })??;
        if loaded.cell_source == axel_terrain::CellSource::Assumed {
            let message = std::ffi::CString::new(format!(
                "{shown} gives no cell size: read with 1 m cells; pass dem_cell_m= if its cells are not 1 m"
            ))
            .unwrap_or_default();
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            PyErr::warn(py, &category, &message, 1)?;
        }
        Ok(Self {
            inner: Arc::new(loaded.dem),
        })
    }

    /// A DEM from an open rasterio dataset (band `band`; its mask as no-data): metric,
    /// north-up or rotated with any positive cell sizes (kept in `map_frame`; sheared and
    /// mirrored transforms raise `DemError`), or geographic (north-up lon/lat), resampled to
    /// a local metric grid as `Dem.read` resamples a geographic file, by the same code:
    /// `window` (lon_min, lat_min, lon_max, lat_max) degrees, cells of `resample_cell_m`
    /// (default: the dataset's north-south cell), on a sphere of `body_radius_m` (default:
    /// the CRS's radius, or its ellipsoid's Gaussian mean radius at the window's centre).
    /// Needs rasterio only to open the dataset; see `axel.terrain`.
    #[staticmethod]
    #[pyo3(signature = (dataset, band = 1, *, body_radius_m = None, resample_cell_m = None, window = None))]
    fn from_rasterio<'py>(
        dataset: &Bound<'py, PyAny>,
        band: usize,
        body_radius_m: Option<f64>,
        resample_cell_m: Option<f64>,
        window: Option<(f64, f64, f64, f64)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = dataset.py();
        let kw = PyDict::new(py);
        kw.set_item("body_radius_m", body_radius_m)?;
        kw.set_item("resample_cell_m", resample_cell_m)?;
        kw.set_item("window", window)?;
        py.import("axel.terrain")?
            .getattr("_dem_from_rasterio")?
            .call((dataset, band), Some(&kw))
    }

    /// The DEM as an `xarray.DataArray` (dims ("y", "x"), coordinates in metres, DEM frame);
    /// needs xarray.
    fn to_xarray<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("axel.terrain")?
            .call_method1("_dem_to_xarray", (slf,))
    }

    /// Pickles as its heights, cell sizes, origin, no-data mask and georeference, rebuilt by
    /// `_dem_from_pickle` (`pickle`).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<crate::Reduce<'py, Bound<'py, PyTuple>>> {
        let py = slf.py();
        let this = slf.get();
        let kw = PyDict::new(py);
        kw.set_item("map_frame", this.map_frame(py)?)?;
        kw.set_item("crs_epsg", this.inner.crs_epsg())?;
        kw.set_item("crs_name", this.inner.crs_name())?;
        let args = (
            Self::heights(slf)?,
            this.inner.cell_x_m(),
            this.inner.cell_y_m(),
            this.origin_m(),
            this.nodata(py)?,
            kw,
        )
            .into_pyobject(py)?;
        Ok((py.import("axel._axel")?.getattr("_dem_from_pickle")?, args))
    }

    /// Writes the DEM; the format follows the extension.
    fn write(&self, py: Python<'_>, path: PathBuf) -> Result<()> {
        py.detach(|| axel_terrain::write_dem(&self.inner, &path))
            .map_err(Into::into)
    }

    /// Heights as a read-only (rows, cols) float32 array: a view of the DEM's own storage
    /// (no copy) when it has no no-data cells, else a copy with NaN in the no-data cells.
    /// Read-only for good: numpy refuses to make it writable (`.copy()` it to edit).
    #[getter]
    fn heights<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let py = slf.py();
        let dem = &slf.get().inner;
        let shape = (dem.height(), dem.width());
        if let Some(mask) = dem.nodata_mask() {
            let mut values = dem.heights().to_vec();
            for (h, &hole) in values.iter_mut().zip(mask) {
                if hole {
                    *h = f32::NAN;
                }
            }
            return arrays::read_only_2d(py, values, shape);
        }
        let view = ArrayView2::from_shape(shape, dem.heights())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        #[allow(unsafe_code, reason = "a zero-copy view of the DEM's heights")]
        // SAFETY: the memory is the heights inside the `Arc<Dem>` this frozen `Dem` holds
        // (its Vec, or the lent numpy buffer); nothing mutates or reallocates it while the
        // `Dem` lives, and the array keeps the `Dem` alive (its base). It is made read-only
        // just below, for good: its base is the `Dem`, neither an array nor a writable
        // buffer, so numpy refuses to make it writable again.
        let array = unsafe { PyArray2::borrow_from_array(&view, slf.clone().into_any()) };
        arrays::make_read_only(array.as_any())?;
        Ok(array)
    }

    /// The no-data mask as a (rows, cols) bool array (`True` = no data), or None.
    #[getter]
    pub(super) fn nodata<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<bool>>>> {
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
        let crs = match (self.inner.crs_epsg(), self.inner.crs_name()) {
            (Some(code), _) => format!(", EPSG:{code}"),
            (None, Some(name)) => format!(", CRS {name:?}"),
            (None, None) => String::new(),
        };
        format!(
            "Dem({} x {}, cell {} x {} m, {} no-data{crs})",
            self.inner.width(),
            self.inner.height(),
            self.inner.cell_x_m(),
            self.inner.cell_y_m(),
            self.inner.nodata_count()
        )
    }
}

/// The nodata mask's shape differs from the heights'.
fn mask_shape_error(mask: (usize, usize), heights: (usize, usize)) -> PyErr {
    PyValueError::new_err(format!(
        "nodata mask shape {mask:?} differs from heights shape {heights:?}"
    ))
}
