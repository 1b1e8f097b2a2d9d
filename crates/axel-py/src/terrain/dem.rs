//! Python wrappers for DEMs, the synthetic crater wall and the terrain plane model.
//!
//! Entry points: `axel.Dem` (heights lent by numpy without a copy where the layout allows,
//! its georeference as a dict), `axel.synthetic_wall`, `axel.TerrainModel`.
//! May touch: axel-terrain, numpy conversion, the exception classes in `errors`.

use std::path::PathBuf;
use std::sync::Arc;

use axel_terrain::{
    Aeqd, AffineFrame, Dem, MapFrame, PlaneClass, PlaneParams, TerrainModel, WallParams,
};
use numpy::ndarray::ArrayView2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays;
use crate::errors::Result;
use crate::progress;

/// A float32 numpy array's buffer lent to a [`Dem`] without a copy: the array is held (so the
/// memory lives as long as the DEM) and was made read-only when it was lent.
struct NumpyHeights {
    /// The array whose memory this is (kept alive; dropping it without the GIL is deferred
    /// by pyo3).
    _array: Py<PyAny>,
    ptr: *const f32,
    len: usize,
}

#[allow(
    unsafe_code,
    reason = "the numpy buffer is shared between threads read-only"
)]
// SAFETY: the buffer is only read, and the array holding it is kept alive by `_array`;
// `Py<PyAny>` itself is Send + Sync.
unsafe impl Send for NumpyHeights {}
#[allow(
    unsafe_code,
    reason = "the numpy buffer is shared between threads read-only"
)]
// SAFETY: as for Send: shared reads only.
unsafe impl Sync for NumpyHeights {}

impl AsRef<[f32]> for NumpyHeights {
    fn as_ref(&self) -> &[f32] {
        #[allow(unsafe_code, reason = "a zero-copy view of a numpy array's buffer")]
        // SAFETY: `ptr` is the data of a C-contiguous, aligned, native float32 array of `len`
        // elements that owns its memory; `_array` keeps it alive, and numpy refuses to resize
        // an array while another reference to it is held (the contract numpy's own views
        // rely on: only `resize(refcheck=False)`, documented unsafe by numpy, breaks it).
        // It was made read-only when lent.
        unsafe {
            std::slice::from_raw_parts(self.ptr, self.len)
        }
    }
}

/// DEM heights from Python: (rows, cols) and their storage.
enum HeightsIn {
    /// A numpy array's own memory, lent (see [`lend`]).
    Shared(Arc<NumpyHeights>),
    /// A row-major float32 copy.
    Copied(Vec<f32>),
}

/// The buffer of `obj` when it can be lent without a copy: an exact `numpy.ndarray` of
/// native float32, 2-D, C-contiguous, aligned, writable, owning its memory (not a view of
/// another array, whose other views could write under the DEM). The array is made
/// read-only here.
fn lend(obj: &Bound<'_, PyAny>) -> PyResult<Option<((usize, usize), NumpyHeights)>> {
    let py = obj.py();
    let ndarray = py.import("numpy")?.getattr("ndarray")?;
    if !obj.get_type().is(&ndarray) || !arrays::is_float32(obj) {
        return Ok(None);
    }
    let flags = obj.getattr("flags")?;
    let flag = |name: &str| -> PyResult<bool> { flags.getattr(name)?.extract() };
    let native: bool = obj.getattr("dtype")?.getattr("isnative")?.extract()?;
    let ndim: usize = obj.getattr("ndim")?.extract()?;
    // Only a writable array is lent: a read-only one may be a buffer numpy cannot make
    // writable again if the DEM refuses it (the lent array is restored on refusal).
    let lendable = native
        && ndim == 2
        && flag("c_contiguous")?
        && flag("aligned")?
        && flag("owndata")?
        && flag("writeable")?;
    if !lendable {
        return Ok(None);
    }
    let array = obj.cast::<PyArray2<f32>>()?;
    let kw = PyDict::new(py);
    kw.set_item("write", false)?;
    obj.call_method("setflags", (), Some(&kw))?;
    let dims = array.dims();
    let ptr = array.data().cast_const();
    Ok(Some((
        (dims[0], dims[1]),
        NumpyHeights {
            _array: obj.clone().unbind(),
            ptr,
            len: dims[0] * dims[1],
        },
    )))
}

/// Heights from Python as (rows, cols) and row-major float32 values: a float32 array that
/// owns its memory (C order, aligned, native byte order) is lent as it is unless `copy`;
/// anything else 2-D (other float32 layouts, float64, float16, integers, nested lists) is
/// copied, through float64 for the other dtypes, rounded to the DEM's float32 storage.
fn heights_of(obj: &Bound<'_, PyAny>, copy: bool) -> PyResult<((usize, usize), HeightsIn)> {
    if !copy && let Some((dims, lent)) = lend(obj)? {
        return Ok((dims, HeightsIn::Shared(Arc::new(lent))));
    }
    if arrays::is_float32(obj) {
        let a = arrays::require_2d::<f32>(obj, "float32", "heights")?;
        let v = a.as_array();
        Ok((v.dim(), HeightsIn::Copied(v.iter().copied().collect())))
    } else {
        let a = arrays::require_2d::<f64>(obj, "float64", "heights")?;
        let v = a.as_array();
        Ok((
            v.dim(),
            HeightsIn::Copied(v.iter().map(|&h| h as f32).collect()),
        ))
    }
}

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
fn map_frame_of(d: &Bound<'_, PyDict>) -> Result<MapFrame> {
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

/// A digital elevation model: heights on a regular grid, metres (row index grows with y).
#[pyclass(name = "Dem", module = "axel._axel", frozen, weakref)]
pub struct PyDem {
    /// The grid (shared with the jobs that run on their own thread).
    pub inner: Arc<Dem>,
}

#[pymethods]
impl PyDem {
    /// A DEM from a 2-D array of heights (rows = y), with an optional boolean no-data mask
    /// and georeference (`map_frame`, a dict as `Dem.map_frame` gives; default north-up).
    ///
    /// No copy is made of a writable numpy float32 array that owns its memory, in C order,
    /// aligned and of native byte order (what `np.load`, `astype(np.float32)` and rasterio's
    /// `read` give): the DEM reads that memory and keeps the array alive, and the array is
    /// made read-only (writing to it raises), so that the DEM cannot change under you (if
    /// the DEM refuses the heights, the array is made writable again). Pass `copy=True` to
    /// keep your array writable. Every other input (float64 and other dtypes, Fortran order,
    /// views and slices of another array, read-only arrays, lists) is copied, converted to
    /// float32 (through float64 for other dtypes), the input untouched. Making a lent array
    /// writable again (`setflags(write=True)`), or writing through a view of it made
    /// before, changes the DEM's heights unchecked: don't.
    #[new]
    #[pyo3(signature = (heights, cell_x_m = 1.0, cell_y_m = None, origin_m = (0.0, 0.0), nodata = None, *, map_frame = None, copy = false))]
    pub(crate) fn new(
        heights: &Bound<'_, PyAny>,
        cell_x_m: f64,
        cell_y_m: Option<f64>,
        origin_m: (f64, f64),
        nodata: Option<&Bound<'_, PyAny>>,
        map_frame: Option<&Bound<'_, PyDict>>,
        copy: bool,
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
        let ((rows, cols), values) = heights_of(heights, copy)?;
        let mask = match mask {
            Some((dims, _)) if dims != (rows, cols) => {
                return Err(mask_shape_error(dims, (rows, cols)).into());
            }
            Some((_, m)) => Some(m),
            None => None,
        };
        let cell_y_m = cell_y_m.unwrap_or(cell_x_m);
        let dem = match values {
            HeightsIn::Shared(buf) => {
                let lent = Dem::from_shared(cols, rows, cell_x_m, cell_y_m, buf, mask);
                if lent.is_err() {
                    // Refused (a NaN, a bad cell size): the array is the caller's again.
                    let kw = PyDict::new(heights.py());
                    kw.set_item("write", true)?;
                    heights.call_method("setflags", (), Some(&kw))?;
                }
                lent
            }
            HeightsIn::Copied(v) => Dem::with_nodata(cols, rows, cell_x_m, cell_y_m, v, mask),
        }?
        .with_origin([origin_m.0, origin_m.1]);
        let dem = match frame {
            Some(f) => dem.with_map_frame(f),
            None => dem,
        };
        Ok(Self {
            inner: Arc::new(dem),
        })
    }

    /// Whether the heights are a numpy array's memory lent without a copy (see `Dem()`).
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
    /// the body's it names; `DemError` when neither is known).
    #[staticmethod]
    #[pyo3(signature = (path, *, window = None, body_radius_m = None, resample_cell_m = None))]
    fn read(
        py: Python<'_>,
        path: PathBuf,
        window: Option<(f64, f64, f64, f64)>,
        body_radius_m: Option<f64>,
        resample_cell_m: Option<f64>,
    ) -> Result<Self> {
        let opts = axel_terrain::LoadOptions {
            window: window.map(|(a, b, c, d)| [a, b, c, d]),
            cell_m: resample_cell_m,
            body_radius_m,
            ..axel_terrain::LoadOptions::default()
        };
        let dem = progress::run(py, None, progress::On::Pool, move |_| {
            axel_terrain::load_dem(&path, &opts).map(|l| l.dem)
        })??;
        Ok(Self {
            inner: Arc::new(dem),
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

    /// Pickles as its heights, cell sizes, origin, no-data mask and georeference.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<crate::Reduce<'py, Bound<'py, PyTuple>>> {
        let py = slf.py();
        let this = slf.get();
        let kw = PyDict::new(py);
        kw.set_item("map_frame", this.map_frame(py)?)?;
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

/// The nodata mask's shape differs from the heights'.
fn mask_shape_error(mask: (usize, usize), heights: (usize, usize)) -> PyErr {
    PyValueError::new_err(format!(
        "nodata mask shape {mask:?} differs from heights shape {heights:?}"
    ))
}

/// Unpickles a `Dem` (what `Dem.__reduce__` sends: the constructor's arguments with the
/// georeference as a keyword).
#[pyfunction]
#[pyo3(name = "_dem_from_pickle")]
fn dem_from_pickle(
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
    PyDem::new(
        heights,
        cell_x_m,
        Some(cell_y_m),
        origin_m,
        nodata,
        frame.as_ref(),
        false,
    )
}

/// `(cell_x_m, cell_y_m, origin_m, map_frame)`: a placed grid, as `Dem()` takes it.
type PlacedGrid<'py> = (f64, f64, (f64, f64), Bound<'py, PyDict>);

/// The grid of a rasterio (GDAL) affine transform `(a, b, c, d, e, f)`, map = (a·col + b·row
/// + c, d·col + e·row + f) at pixel corners: `(cell_x_m, cell_y_m, origin_m, map_frame)` as
/// `Dem()` takes them (`Dem.from_rasterio`); rotated grids of any positive cell sizes are
/// placed by their frame, sheared and mirrored ones refused.
#[pyfunction]
#[pyo3(name = "_grid_of_transform")]
fn grid_of_transform(
    py: Python<'_>,
    transform: (f64, f64, f64, f64, f64, f64),
) -> Result<PlacedGrid<'_>> {
    let (a, b, c, d, e, f) = transform;
    let centre00 = [c + 0.5 * (a + b), f + 0.5 * (d + e)];
    let grid = AffineFrame::of_pixel_axes([a, d], [b, e], centre00)?;
    let frame = map_frame_dict(py, &MapFrame::Affine(grid.frame))?;
    let [x0, y0] = grid.origin_m;
    Ok((grid.cell_m[0], grid.cell_m[1], (x0, y0), frame))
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
    let dem = progress::run(py, cb.as_ref(), progress::On::Pool, move |sink| {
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
    m.add_function(wrap_pyfunction!(dem_from_pickle, m)?)?;
    m.add_function(wrap_pyfunction!(grid_of_transform, m)?)?;
    Ok(())
}
