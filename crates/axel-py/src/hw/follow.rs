//! Python wrapper of the plan executor (`axel.hw.follow_plan`, `axel.hw.PlanRun`): a leg of
//! an `axel.Plan` followed by the simulated rover set up as the plan has it there — the same
//! path as `axel hw sim --plan plan.json --leg … --plan-start … --plan-speed-m-s …`
//! (`PlanInput::with_plant_of` with the planner's default rover, `sim::follow::rover_to_follow`,
//! `executor::execute_with`), on its own thread with the GIL released.
//!
//! Frames: the reports are in the thesis frame (x up-slope, y across) of the plant's
//! one plane, relative to the start waypoint (positions) or to a₀ (anchors).
//! May touch: axel-hw's executor, its simulated rover and fault specs, the `SimRover` and
//! `Plan` wrappers, the exception classes in `errors`.

use std::str::FromStr;

use axel_hw::config::RoverConfig;
use axel_hw::executor::{self, Leg, PlanInput, WaypointReport};
use axel_hw::sim::fault::FaultSpec;
use axel_hw::sim::rover::{FaultOutcome, SimOptions};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::array_of;
use crate::errors::Result;
use crate::hw::report::outcome_dict;
use crate::hw::sim_rover::PySimRover;
use crate::plan::planner::PyPlan;
use crate::progress;

/// How following a leg of a plan went: one entry per waypoint followed (numpy columns, in
/// the order driven; a run that stopped early — a waypoint not reached in time, or the
/// supervisor's stop — ends with the waypoint it did not reach), the supervisor's events,
/// the injected faults' outcomes, and the rover itself (a `SimRover` to keep driving or read).
/// It pickles without its rover (a simulation in progress does not travel): an unpickled
/// run has the same reports, events and faults, and `rover` None.
#[pyclass(name = "PlanRun", module = "axel._axel", frozen)]
pub struct PyPlanRun {
    record: RunRecord,
    rover: Option<Py<PySimRover>>,
}

/// What a `PlanRun` holds besides its rover, as it pickles (JSON).
#[derive(serde::Serialize, serde::Deserialize)]
struct RunRecord {
    reports: Vec<WaypointReport>,
    waypoints_to_follow: usize,
    events: Vec<(f64, String)>,
    faults: Vec<FaultOutcome>,
}

/// Rebuilds a pickled `PlanRun` (see `PlanRun.__reduce__`), without its rover.
#[pyfunction]
fn _plan_run_from_json(text: &str) -> PyResult<PyPlanRun> {
    let record = serde_json::from_str(text)
        .map_err(|e| PyValueError::new_err(format!("a pickled PlanRun: {e}")))?;
    Ok(PyPlanRun {
        record,
        rover: None,
    })
}

impl PyPlanRun {
    fn column<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        f: impl Fn(&WaypointReport) -> T,
    ) -> Bound<'py, PyArray1<T>> {
        self.record
            .reports
            .iter()
            .map(f)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// A point of each report as an (N, 2) array.
    fn points<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&WaypointReport) -> [f64; 2],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p: Vec<[f64; 2]> = self.record.reports.iter().map(f).collect();
        array_of(py, &p)
    }
}

#[pymethods]
impl PyPlanRun {
    /// Index of each waypoint along the plan's leg (the first is the leg's waypoint `start`).
    #[getter]
    fn index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        self.column(py, |w| w.index as u64)
    }

    /// Whether the axle centre came within the executor's `ARRIVAL_M` (0.02 m) of it.
    #[getter]
    fn reached<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |w| w.reached)
    }

    /// Whether every waypoint of the leg (from `start`, at most `count`) was reached.
    #[getter]
    fn all_reached(&self) -> bool {
        self.record.reports.len() == self.record.waypoints_to_follow
            && self.record.reports.iter().all(|w| w.reached)
    }

    /// Simulated time at arrival (or when the run gave up on it), s.
    #[getter]
    fn t_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.t_s)
    }

    /// Where the rover was then, (N, 2): thesis frame (x up-slope, y across) relative to its
    /// start, m.
    #[getter]
    fn p_in_slope_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.points(py, |w| w.p_in_slope_m)
    }

    /// The plan's predicted tension at each waypoint, N.
    #[getter]
    fn predicted_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.predicted_n)
    }

    /// Measured (load cell, filtered) tension on arrival, N.
    #[getter]
    fn measured_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.measured_n)
    }

    /// Largest |measured − predicted| on the way to each waypoint, N.
    #[getter]
    fn max_error_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.max_error_n)
    }

    /// Largest distance of the axle centre from the segment to each waypoint, m.
    #[getter]
    fn max_cross_track_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.max_cross_track_m)
    }

    /// RMS of that distance over the control cycles on the way, m.
    #[getter]
    fn rms_cross_track_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |w| w.rms_cross_track_m)
    }

    /// The anchor point the plant's tether pulled from then, (N, 2): thesis frame relative to
    /// a₀ (`[0, 0]` for a₀ itself), m.
    #[getter]
    fn anchor_in_slope_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.points(py, |w| w.anchor_in_slope_m)
    }

    /// A wrap the plan asked for that the plant's tether had not yet taken then.
    #[getter]
    fn wrap_pending<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |w| w.wrap_pending)
    }

    /// An unwrap the plan asked for that had not yet happened then.
    #[getter]
    fn unwrap_pending<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |w| w.unwrap_pending)
    }

    /// The supervisor's events as (time_s, cause), as `SimRover.events()` gives them.
    #[getter]
    fn events(&self) -> Vec<(f64, String)> {
        self.record.events.clone()
    }

    /// Each injected fault that struck by the run's end, as `SimRover.fault_outcomes()` gives
    /// them. A run the supervisor stops returns once every drive has acknowledged the quick
    /// stop (at most 0.1 s after the trip), so `latency_ms` times it.
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.record
            .faults
            .iter()
            .map(|f| outcome_dict(py, f))
            .collect()
    }

    /// The simulated rover after the run (the same object every time); None for a run
    /// that was unpickled.
    #[getter]
    fn rover(&self, py: Python<'_>) -> Option<Py<PySimRover>> {
        self.rover.as_ref().map(|r| r.clone_ref(py))
    }

    /// Pickles its reports, events and faults as JSON (not its rover).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<crate::Reduce<'py, (String,)>> {
        let py = slf.py();
        let rebuild = py.import("axel._axel")?.getattr("_plan_run_from_json")?;
        let text = serde_json::to_string(&slf.get().record)
            .map_err(|e| PyValueError::new_err(format!("a PlanRun as JSON: {e}")))?;
        Ok((rebuild, (text,)))
    }

    /// The number of waypoint reports.
    fn __len__(&self) -> usize {
        self.record.reports.len()
    }

    fn __repr__(&self) -> String {
        let reached = self.record.reports.iter().filter(|w| w.reached).count();
        format!(
            "PlanRun({reached} of {} waypoints reached, {} supervisor events)",
            self.record.waypoints_to_follow,
            self.record.events.len()
        )
    }
}

/// The checked per-waypoint time limit, s.
fn check_timeout(timeout_per_waypoint_s: f64) -> PyResult<f64> {
    if timeout_per_waypoint_s.is_finite() && timeout_per_waypoint_s > 0.0 {
        Ok(timeout_per_waypoint_s)
    } else {
        Err(PyValueError::new_err(format!(
            "timeout_per_waypoint_s = {timeout_per_waypoint_s}: must be finite and > 0"
        )))
    }
}

/// Follows the `leg` of `plan` from its waypoint `start` on in the simulated rover set up as
/// the plan has it there, as `axel hw sim --plan` does: the planner's default rover (Axel 2
/// under lunar gravity), that waypoint's slope, a₀ and any wrap where the plan has them, the
/// tension loop's set-point at the first waypoint's prediction and then each waypoint's.
///
/// `leg`: `"descent"`, `"ascent"` or `"round-trip"`. `start`: the index of the leg's waypoint
/// to start at (default: on the descent and the round trip the first whose tether from a₀ is
/// at least 3 m long, on the ascent its first). `count`: follow at most this many waypoints
/// (default: to the leg's end). `speed_m_s`: driving speed, 0 < v ≤ 0.5. `faults`: specs
/// `KIND@SECONDS` as the CLI's `--fault` (heartbeat-loss, bus-off, emcy, sensor-stuck,
/// tension-spike, anchor-slip), seconds of simulated time. The run stops at the first
/// waypoint not reached within `timeout_per_waypoint_s` or at the supervisor's stop (once
/// every drive has acknowledged the quick stop).
/// `progress`: a callable `(stage, done, total)` (waypoints) or `True` for a text bar, after
/// each waypoint. Runs with the GIL released; Ctrl-C raises `KeyboardInterrupt` at once and
/// stops the run at its next waypoint.
#[pyfunction]
#[pyo3(
    signature = (plan, *, leg = "descent", start = None, count = None, speed_m_s = 0.1, timeout_per_waypoint_s = 60.0, seed = 0, faults = Vec::new(), progress = None),
    text_signature = "(plan, *, leg='descent', start=None, count=None, speed_m_s=0.1, timeout_per_waypoint_s=60.0, seed=0, faults=(), progress=None)"
)]
#[allow(
    clippy::too_many_arguments,
    reason = "the keyword options of the Python signature"
)]
pub fn follow_plan(
    py: Python<'_>,
    plan: &Bound<'_, PyPlan>,
    leg: &str,
    start: Option<usize>,
    count: Option<usize>,
    speed_m_s: f64,
    timeout_per_waypoint_s: f64,
    seed: u64,
    faults: Vec<String>,
    progress: Option<&Bound<'_, PyAny>>,
) -> Result<PyPlanRun> {
    let leg = Leg::from_str(leg)?;
    let timeout_s = check_timeout(timeout_per_waypoint_s)?;
    if count == Some(0) {
        return Err(PyValueError::new_err("count = 0: follow at least one waypoint").into());
    }
    let faults = faults
        .iter()
        .map(|f| FaultSpec::from_str(f))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    // The plan and its plant as `axel hw sim --plan` takes them from its file.
    let rover = axel_plan::PlanParams::default().rover;
    let (mut input, setup) =
        PlanInput::with_plant_of(&plan.get().inner, speed_m_s, leg, start, &rover)?;
    if let Some(k) = count {
        input.waypoints.truncate(k);
    }
    let waypoints_to_follow = input.waypoints.len();
    let cb = progress::callback(py, progress, "waypoints")?;
    let (sim, reports) = progress::run(
        py,
        cb.as_ref(),
        progress::On::OwnThread,
        move |sink| -> Result<_, axel_hw::HwError> {
            let mut sim = axel_hw::sim::follow::rover_to_follow(
                RoverConfig::axel2(),
                &input,
                Some(setup),
                SimOptions::default().slope,
                seed,
                faults,
            )?;
            let reports =
                executor::execute_with(&mut sim, &input, timeout_s, &sink.hook("waypoints"))?;
            Ok((sim, reports))
        },
    )??;
    let events = sim
        .master
        .events()
        .iter()
        .map(|e| (e.t_s, e.cause.as_str().to_owned()))
        .collect();
    let faults = sim.outcomes();
    Ok(PyPlanRun {
        record: RunRecord {
            reports,
            waypoints_to_follow,
            events,
            faults,
        },
        rover: Some(Py::new(py, PySimRover::from(sim))?),
    })
}

/// Adds `follow_plan` and `PlanRun` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlanRun>()?;
    m.add_function(wrap_pyfunction!(_plan_run_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(follow_plan, m)?)
}
