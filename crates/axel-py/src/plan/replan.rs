//! Python wrapper of replanning on the way down: `axel.replan(planner, plan, at, ...)` →
//! `axel.Replan` (continue in the laid tether's class, or retreat along it).
//!
//! Entry points: `axel.replan`, `axel.Replan`. May touch: axel-plan's `Planner::replan` and
//! GeoJSON reader, the planner wrappers (`planner`), numpy conversion (`plan`).

use std::sync::Arc;

use axel_plan::Replan;
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{array_of, points_of};
use crate::errors;
use crate::plan::planner::{PyPlan, PyPlanner};

/// A replan: `mode` ("continue" or "retreat"), where a retreat goes, the new plan.
#[pyclass(name = "Replan", module = "axel._axel", frozen)]
pub struct PyReplan {
    inner: Replan,
    plan: Py<PyPlan>,
}

#[pymethods]
impl PyReplan {
    /// "continue" (the laid tether's class admits a plan from the rover) or "retreat".
    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.mode.as_str()
    }
    /// The rover's position, (x, y) metres, DEM frame.
    #[getter]
    fn at(&self) -> (f64, f64) {
        (self.inner.at[0], self.inner.at[1])
    }
    /// Where a retreat goes (a point of the path driven), `None` on continue.
    #[getter]
    fn retreat_to(&self) -> Option<(f64, f64)> {
        self.inner.retreat_to.map(|p| (p[0], p[1]))
    }
    /// The retreat, from the rover back along the path driven, (n, 2) metres (empty on continue).
    #[getter]
    fn retreat_path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, &self.inner.retreat_path)
    }
    /// Length of the retreat, metres.
    #[getter]
    fn retreat_length_m(&self) -> f64 {
        self.inner.retreat_length_m
    }
    /// The laid tether pulled taut, anchor to rover, (n, 2) metres.
    #[getter]
    fn laid_tether<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_of(py, &self.inner.laid_tether)
    }
    /// Obstacle ids given to the new obstacles (after the detected ones).
    #[getter]
    fn new_obstacle_ids(&self) -> Vec<u32> {
        self.inner
            .new_obstacles
            .iter()
            .map(|o| o.obstacle_id)
            .collect()
    }
    /// Whether the BTM took the new obstacles locally (False: the region was rebuilt).
    #[getter]
    fn btm_local(&self) -> bool {
        self.inner.btm_update.local
    }
    /// The new plan (its descent from the rover, or from `retreat_to`).
    #[getter]
    fn plan(&self, py: Python<'_>) -> Py<PyPlan> {
        self.plan.clone_ref(py)
    }
    /// The replan as JSON (the `replan.json` of `axel replan`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }
    fn __repr__(&self) -> String {
        format!(
            "Replan(mode={:?}, retreat_to={:?}, descent_length_m={:.1})",
            self.inner.mode.as_str(),
            self.inner.retreat_to,
            self.inner.plan.descent_length_m
        )
    }
}

/// Replans `plan` (made by `planner`) for a rover at `at` ((x, y) metres, DEM frame) on its
/// descent that has seen new obstacles: `obstacles`, a list of (n, 2) arrays in the DEM frame,
/// and/or `geojson`, a GeoJSON string of polygons in the DEM's map coordinates. Raises
/// `InfeasiblePlan` when neither continuing nor retreating admits a plan, `PlanError` for a
/// rover off the laid tether, an obstacle on the rover, malformed GeoJSON.
#[pyfunction]
#[pyo3(signature = (planner, plan, at, *, obstacles = Vec::new(), geojson = None))]
fn replan(
    py: Python<'_>,
    planner: &PyPlanner,
    plan: &PyPlan,
    at: [f64; 2],
    obstacles: Vec<Bound<'_, PyAny>>,
    geojson: Option<&str>,
) -> PyResult<PyReplan> {
    let mut rings = Vec::with_capacity(obstacles.len());
    for (k, a) in obstacles.iter().enumerate() {
        rings.push(points_of(a, &format!("obstacles[{k}]"))?);
    }
    let inner = Arc::clone(&planner.inner);
    if let Some(text) = geojson {
        let read = axel_plan::obstacles_from_geojson(text, inner.map_frame())
            .map_err(|e| errors::plan(&e))?;
        rings.extend(read.into_iter().map(|o| o.ring_in_dem));
    }
    let old = Arc::clone(&plan.inner);
    let result = py
        .detach(|| inner.replan(&old, at, &rings))
        .map_err(|e| errors::plan(&e))?;
    let new_plan = PyPlan {
        inner: Arc::new(result.plan.clone()),
        planner: Some(inner),
    };
    Ok(PyReplan {
        inner: result,
        plan: Py::new(py, new_plan)?,
    })
}

/// Adds `replan` and `Replan` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyReplan>()?;
    m.add_function(wrap_pyfunction!(replan, m)?)?;
    Ok(())
}
