//! The terrain plane model (§4.3, `axel.TerrainModel`): one plane per DEM row, each
//! tether-free or tether-demand.
//!
//! Degrees are the Python edge (`_deg`). May touch: axel-terrain's planes, the `Dem`
//! wrapper, numpy conversion.

use axel_terrain::{PlaneClass, PlaneParams, TerrainModel};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::angles::Degrees;
use crate::errors::Result;
use crate::terrain::dem::PyDem;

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
            max_tether_free_slope_rad: match max_tether_free_slope_deg {
                Some(deg) => Degrees::Acute.terrain_rad("max_tether_free_slope_deg", deg)?,
                None => PlaneParams::default().max_tether_free_slope_rad,
            },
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
