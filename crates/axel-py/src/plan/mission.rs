//! Python wrapper of missions (several targets on one rappel): `axel.mission(dem, anchor,
//! goals, ...)` and `Planner.mission(anchor, goals, ...)` → `axel.Mission` (numpy columns per
//! leg, the reasons of the targets not visited, `to_json`, `to_geojson`, `write_png`); and
//! campaigns: `axel.campaign(dem, anchors, goals, ...)` and `Planner.campaign(...)` →
//! `axel.Campaign` (the rappels, each with its anchor, targets and `Mission`, the group
//! boundaries' reasons, the unreachable targets).
//!
//! Entry points: `axel.mission`, `axel.Mission`, `run` (what `Planner.mission` calls),
//! `axel.campaign`, `axel.Campaign`, `run_campaign` (what `Planner.campaign` calls). May
//! touch: axel-plan's `Planner::mission`, `check_mission` and the mission outputs, the planner
//! wrappers (`planner`), numpy conversion.

use std::sync::Arc;

use axel_plan::mission::Retreat;
use axel_plan::mission::{Campaign, Unvisited, UnvisitedReason};
use axel_plan::{CampaignParams, Mission, MissionCost, MissionOrder, MissionParams, Planner};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array_of, points_of};
use crate::errors::Result;
use crate::plan::planner::PyPlanner;
use crate::terrain::dem::PyDem;

/// A mission: the legs in visit order, the targets not visited with their reasons, the tour's
/// figures.
#[pyclass(name = "Mission", module = "axel._axel", frozen)]
pub struct PyMission {
    inner: Mission,
    planner: Arc<Planner>,
}

/// The mission's options from keyword arguments.
fn mission_params(
    order: &str,
    cost: &str,
    speed_m_s: f64,
    dwell_s: f64,
    retreat: &str,
    max_exact: usize,
) -> Result<MissionParams> {
    let retreat = match retreat {
        "never" => Retreat::Never,
        "when_stuck" => Retreat::WhenStuck,
        "always" => Retreat::Always,
        other => {
            return Err(PyValueError::new_err(format!(
                "retreat must be \"never\", \"when_stuck\" or \"always\", got {other:?}"
            ))
            .into());
        }
    };
    let order = match order {
        "best" => MissionOrder::Best,
        "given" => MissionOrder::Given,
        other => {
            return Err(PyValueError::new_err(format!(
                "order must be \"best\" or \"given\", got {other:?}"
            ))
            .into());
        }
    };
    let cost = match cost {
        "length" => MissionCost::Length,
        "time" => MissionCost::Time,
        other => {
            return Err(PyValueError::new_err(format!(
                "cost must be \"length\" or \"time\", got {other:?}"
            ))
            .into());
        }
    };
    Ok(MissionParams {
        order,
        cost,
        speed_m_s,
        dwell_s,
        retreat,
        max_exact,
    })
}

/// `names` checked against the `n` goals: one name per goal, or none.
fn checked_names(names: Option<Vec<String>>, n: usize) -> Result<Option<Vec<String>>> {
    match names {
        Some(v) if v.len() != n => Err(PyValueError::new_err(format!(
            "names holds {} names for {n} goals: one per goal (\"\" for one without)",
            v.len()
        ))
        .into()),
        other => Ok(other),
    }
}

/// `Planner.mission`: the mission of `planner` from `anchor` to the (n, 2) `goals`, the GIL
/// released while it plans.
#[allow(
    clippy::too_many_arguments,
    reason = "keyword arguments of the Python API"
)]
pub fn run(
    py: Python<'_>,
    planner: &Arc<Planner>,
    anchor: [f64; 2],
    goals: &Bound<'_, PyAny>,
    order: &str,
    cost: &str,
    speed_m_s: f64,
    dwell_s: f64,
    retreat: &str,
    max_exact: usize,
    names: Option<Vec<String>>,
) -> Result<PyMission> {
    let targets = points_of(goals, "goals")?;
    let names = checked_names(names, targets.len())?;
    let params = mission_params(order, cost, speed_m_s, dwell_s, retreat, max_exact)?;
    let p = Arc::clone(planner);
    let mut inner = py
        .detach(move || p.mission(anchor, &targets, &params))
        .map_err(|e| crate::errors::noted_map_point(py, e.into(), planner.terrain().dem()))?;
    if let Some(names) = names {
        inner = inner.with_target_names(names)?;
    }
    Ok(PyMission {
        inner,
        planner: Arc::clone(planner),
    })
}

#[pymethods]
impl PyMission {
    /// The targets' names as given (`names=`; "" for one without), or None.
    #[getter]
    fn target_names(&self) -> Option<Vec<String>> {
        let n = &self.inner.target_names;
        (!n.is_empty()).then(|| n.clone())
    }
    /// Visit order: indices into the goals given.
    #[getter]
    fn order(&self) -> Vec<usize> {
        self.inner.order.clone()
    }
    /// Targets visited.
    #[getter]
    fn visited(&self) -> usize {
        self.inner.totals.visited
    }
    /// Length driven (retreats, descents, the ascent home), metres.
    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.totals.length_m
    }
    /// Time (driving and dwelling), seconds.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.totals.time_s
    }
    /// Peak predicted tension at the rover, newtons.
    #[getter]
    fn peak_tension_n(&self) -> f64 {
        self.inner.totals.peak_tension_n
    }
    /// Peak predicted tension at the anchor (capstan), newtons.
    #[getter]
    fn peak_anchor_tension_n(&self) -> f64 {
        self.inner.totals.peak_anchor_tension_n
    }
    /// One numpy column per leg property, a row per leg in visit order: `target`, `length_m`,
    /// `retreat_length_m`, `descent_length_m`, `arrival_tension_n` (NaN without a static
    /// equilibrium), `margin_deg`, `tether_length_m`, `wraps`, `arrival_s`; `mode` is a list.
    fn legs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let (legs, visits) = (&self.inner.legs, &self.inner.visits);
        let col = |f: &dyn Fn(usize) -> f64| -> Bound<'py, PyArray1<f64>> {
            (0..legs.len()).map(f).collect::<Vec<_>>().into_pyarray(py)
        };
        d.set_item(
            "target",
            legs.iter()
                .map(|l| l.target as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "mode",
            legs.iter().map(|l| l.mode.as_str()).collect::<Vec<_>>(),
        )?;
        d.set_item("length_m", col(&|k| legs[k].length_m))?;
        d.set_item("retreat_length_m", col(&|k| legs[k].retreat_length_m))?;
        d.set_item("descent_length_m", col(&|k| legs[k].plan.descent_length_m))?;
        d.set_item(
            "arrival_tension_n",
            col(&|k| visits[k].arrival_tension_n.unwrap_or(f64::NAN)),
        )?;
        d.set_item("margin_deg", col(&|k| visits[k].margin_deg))?;
        d.set_item("tether_length_m", col(&|k| visits[k].tether_length_m))?;
        d.set_item(
            "wraps",
            visits
                .iter()
                .map(|v| v.wraps as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item("arrival_s", col(&|k| visits[k].arrival_s))?;
        Ok(d)
    }
    /// The descent of leg `k` (its retreat first), (n, 2) metres, DEM frame.
    fn leg_path<'py>(
        &self,
        py: Python<'py>,
        k: usize,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let leg = self.inner.legs.get(k).ok_or_else(|| {
            PyValueError::new_err(format!(
                "no leg {k}: the mission has {}",
                self.inner.legs.len()
            ))
        })?;
        let mut pts = leg.retreat_path.clone();
        pts.extend(leg.plan.descent.iter().map(|w| w.point));
        array_of(py, &pts)
    }
    /// The targets not visited: a list of dicts with `target`, `kind` (`point`, `not_alone`,
    /// `not_after`) and `message`.
    #[getter]
    fn unvisited<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .unvisited
            .iter()
            .map(|u| {
                let d = PyDict::new(py);
                d.set_item("target", u.target)?;
                let kind = match u.reason {
                    axel_plan::mission::UnvisitedReason::Point { .. } => "point",
                    axel_plan::mission::UnvisitedReason::NotAlone { .. } => "not_alone",
                    axel_plan::mission::UnvisitedReason::NotAfter { .. } => "not_after",
                };
                d.set_item("kind", kind)?;
                d.set_item("message", &u.message)?;
                Ok(d)
            })
            .collect()
    }
    /// The legs' plan warnings (a wrap on a no-data hole, waypoints without a static
    /// equilibrium), each once: a list of dicts with `text` and `visits` (1 for the first leg,
    /// in visit order).
    #[getter]
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .warnings()
            .into_iter()
            .map(|w| {
                let d = PyDict::new(py);
                d.set_item("text", w.text)?;
                d.set_item("visits", w.visits)?;
                Ok(d)
            })
            .collect()
    }
    /// The independent re-check's problems (empty: the tour holds).
    fn check(&self, py: Python<'_>) -> Result<Vec<String>> {
        let (p, m) = (Arc::clone(&self.planner), self.inner.clone());
        Ok(py
            .detach(move || axel_plan::check_mission(&p, &m))?
            .problems)
    }
    /// The mission as JSON (the `mission.json` of `axel mission`, without the re-check).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }
    /// The mission as GeoJSON in the DEM's map coordinates (each leg a feature).
    fn to_geojson(&self) -> Result<String> {
        Ok(axel_plan::mission_geojson(&self.inner, self.planner.map_frame())?.to_string())
    }
    /// Writes the mission's picture to `path` as PNG, its longer side `px` pixels.
    #[pyo3(signature = (path, px = 1600))]
    fn write_png(&self, path: std::path::PathBuf, px: usize) -> Result<()> {
        let bytes = axel_plan::mission_png(&self.planner, &self.inner, px)?;
        std::fs::write(&path, bytes).map_err(|source| axel_plan::PlanError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Ok(())
    }
    fn __repr__(&self) -> String {
        format!(
            "Mission(visited={} of {}, order={:?}, length_m={:.1})",
            self.inner.totals.visited,
            self.inner.targets.len(),
            self.inner.order,
            self.inner.totals.length_m
        )
    }
}

/// One rappel on `dem` from `anchor` visiting `goals` ((n, 2) metres, DEM frame) and back:
/// `mu`, `tether_length_m` as for `axel.plan`; `order` ("best" or "given"), `cost` ("length"
/// or "time"), `speed_m_s`, `dwell_s` (per target), `retreat` ("never", "when_stuck": only when no continuing leg passes,
/// "always"), `max_exact`; `names` (one str per goal, "" for one without) names the targets in
/// the mission's outputs (`target 3 "seep C"`). Targets that cannot be visited are in
/// `Mission.unvisited` with their reasons.
#[pyfunction]
#[pyo3(signature = (dem, anchor, goals, *, mu = 0.3, tether_length_m = axel_plan::DEFAULT_TETHER_LENGTH_M,
    order = "best", cost = "length", speed_m_s = 0.1, dwell_s = 600.0, retreat = "when_stuck", max_exact = 8,
    names = None))]
#[allow(
    clippy::too_many_arguments,
    reason = "keyword arguments of the Python API"
)]
fn mission(
    py: Python<'_>,
    dem: Bound<'_, PyDem>,
    anchor: [f64; 2],
    goals: Bound<'_, PyAny>,
    mu: f64,
    tether_length_m: f64,
    order: &str,
    cost: &str,
    speed_m_s: f64,
    dwell_s: f64,
    retreat: &str,
    max_exact: usize,
    names: Option<Vec<String>>,
) -> Result<PyMission> {
    let planner = PyPlanner::with_defaults(py, dem, mu, tether_length_m)?;
    run(
        py,
        &planner.inner,
        anchor,
        &goals,
        order,
        cost,
        speed_m_s,
        dwell_s,
        retreat,
        max_exact,
        names,
    )
}

/// A campaign: the rappels found, the reasons of the group boundaries, the targets no rappel
/// serves.
#[pyclass(name = "Campaign", module = "axel._axel", frozen)]
pub struct PyCampaign {
    inner: Campaign,
    planner: Arc<Planner>,
}

/// `{target, kind, message}` of a target left out.
fn unvisited_dict<'py>(py: Python<'py>, u: &Unvisited) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("target", u.target)?;
    let kind = match u.reason {
        UnvisitedReason::Point { .. } => "point",
        UnvisitedReason::NotAlone { .. } => "not_alone",
        UnvisitedReason::NotAfter { .. } => "not_after",
    };
    d.set_item("kind", kind)?;
    d.set_item("message", &u.message)?;
    Ok(d)
}

/// `Planner.campaign`: the campaign of `planner` from the (k, 2) `anchors` to the (n, 2)
/// `goals`, the GIL released while it plans.
#[allow(
    clippy::too_many_arguments,
    reason = "keyword arguments of the Python API"
)]
pub fn run_campaign(
    py: Python<'_>,
    planner: &Arc<Planner>,
    anchors: &Bound<'_, PyAny>,
    goals: &Bound<'_, PyAny>,
    order: &str,
    cost: &str,
    speed_m_s: f64,
    dwell_s: f64,
    retreat: &str,
    max_exact: usize,
    max_rappels: usize,
    names: Option<Vec<String>>,
) -> Result<PyCampaign> {
    let anchors = points_of(anchors, "anchors")?;
    let targets = points_of(goals, "goals")?;
    let names = checked_names(names, targets.len())?;
    let params = CampaignParams {
        mission: mission_params(order, cost, speed_m_s, dwell_s, retreat, max_exact)?,
        max_rappels,
    };
    let p = Arc::clone(planner);
    let mut inner = py
        .detach(move || p.campaign(&anchors, &targets, &params))
        .map_err(|e| crate::errors::noted_map_point(py, e.into(), planner.terrain().dem()))?;
    if let Some(names) = names {
        inner = inner.with_target_names(names)?;
    }
    Ok(PyCampaign {
        inner,
        planner: Arc::clone(planner),
    })
}

#[pymethods]
impl PyCampaign {
    /// The targets' names as given (`names=`; "" for one without), or None.
    #[getter]
    fn target_names(&self) -> Option<Vec<String>> {
        let n = &self.inner.target_names;
        (!n.is_empty()).then(|| n.clone())
    }
    /// The rappels in the order found: dicts with `anchor_index`, `anchor`, `targets` (the
    /// campaign's indices, in visit order) and `mission` (a `Mission` over the targets still
    /// unserved when it was planned: `offered` maps its indices to the campaign's).
    #[getter]
    fn rappels<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .rappels
            .iter()
            .map(|r| {
                let d = PyDict::new(py);
                d.set_item("anchor_index", r.anchor_index)?;
                d.set_item("anchor", (r.anchor[0], r.anchor[1]))?;
                d.set_item("targets", r.targets.clone())?;
                d.set_item("offered", r.offered.clone())?;
                d.set_item(
                    "mission",
                    Py::new(
                        py,
                        PyMission {
                            inner: r.mission.clone(),
                            planner: Arc::clone(&self.planner),
                        },
                    )?,
                )?;
                Ok(d)
            })
            .collect()
    }
    /// Why each rappel ends where it does: dicts with `after_rappel` and `left` (the targets
    /// it did not take: `target`, `kind`, `message`).
    #[getter]
    fn boundaries<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .boundaries
            .iter()
            .map(|b| {
                let d = PyDict::new(py);
                d.set_item("after_rappel", b.after_rappel)?;
                let left = b
                    .left
                    .iter()
                    .map(|u| unvisited_dict(py, u))
                    .collect::<PyResult<Vec<_>>>()?;
                d.set_item("left", left)?;
                Ok(d)
            })
            .collect()
    }
    /// The targets no rappel serves: dicts with `target`, `kind`, `message`.
    #[getter]
    fn unreachable<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .unreachable
            .iter()
            .map(|u| unvisited_dict(py, u))
            .collect()
    }
    /// Targets served by some rappel.
    #[getter]
    fn served(&self) -> usize {
        self.inner.rappels.iter().map(|r| r.targets.len()).sum()
    }
    /// Missions planned in the search.
    #[getter]
    fn missions_planned(&self) -> usize {
        self.inner.missions_planned
    }
    /// The campaign as JSON (the `campaign.json` of `axel campaign`, without the re-checks and
    /// the provenance).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }
    fn __len__(&self) -> usize {
        self.inner.rappels.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Campaign(rappels={}, served={} of {})",
            self.inner.rappels.len(),
            self.served(),
            self.inner.targets.len()
        )
    }
}

/// The campaign on `dem` serving `goals` ((n, 2) metres, DEM frame) from the candidate
/// `anchors` ((k, 2)): greedy set cover, each rappel a whole mission (the options as for
/// `axel.mission`, `names` too; `max_rappels` 0: no limit). Targets no rappel serves are in
/// `Campaign.unreachable` with their reasons.
#[pyfunction]
#[pyo3(signature = (dem, anchors, goals, *, mu = 0.3, tether_length_m = axel_plan::DEFAULT_TETHER_LENGTH_M,
    order = "best", cost = "length", speed_m_s = 0.1, dwell_s = 600.0, retreat = "when_stuck", max_exact = 8,
    max_rappels = 0, names = None))]
#[allow(
    clippy::too_many_arguments,
    reason = "keyword arguments of the Python API"
)]
fn campaign(
    py: Python<'_>,
    dem: Bound<'_, PyDem>,
    anchors: Bound<'_, PyAny>,
    goals: Bound<'_, PyAny>,
    mu: f64,
    tether_length_m: f64,
    order: &str,
    cost: &str,
    speed_m_s: f64,
    dwell_s: f64,
    retreat: &str,
    max_exact: usize,
    max_rappels: usize,
    names: Option<Vec<String>>,
) -> Result<PyCampaign> {
    let planner = PyPlanner::with_defaults(py, dem, mu, tether_length_m)?;
    run_campaign(
        py,
        &planner.inner,
        &anchors,
        &goals,
        order,
        cost,
        speed_m_s,
        dwell_s,
        retreat,
        max_exact,
        max_rappels,
        names,
    )
}

/// Adds `mission`, `Mission`, `campaign` and `Campaign` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMission>()?;
    m.add_function(wrap_pyfunction!(mission, m)?)?;
    m.add_class::<PyCampaign>()?;
    m.add_function(wrap_pyfunction!(campaign, m)?)?;
    Ok(())
}
