//! `axel.simulate`: the multiple-model dynamics of axel-dyn run on a thread of its own, the
//! trajectory returned as numpy arrays.
//!
//! Entry points: [`simulate`]. Thin: parse, call `axel_dyn`, convert.
//! May touch: axel-dyn's simulation, the `Rover` wrapper, the progress runner, numpy.

use std::ops::ControlFlow;

use axel_dyn::{EventKind, Scenario};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::angles::Degrees;
use crate::r#dyn::rover::PyRover;
use crate::errors::Result;
use crate::progress;

/// Simulates the multiple-model dynamics (thesis §4.2). Without `scenario_json` the scenario
/// is the tethered slope of chapter 5 (`Scenario::tethered_slope`). Returns a dict (it
/// pickles) of numpy arrays: `time_s` (N,), `q` (N, 7), `qd` (N, 7), `tension_n` (N,),
/// `tether_length_m` (N,), `slip` (N,) uint8 (0 none, 1 left, 2 right, 3 both), `forces_n`
/// (N, 4) (wheel contact forces f1x, f1y, f2x, f2y), `normal_n` (N, 2) (each wheel's load)
/// and `events`, a list of dicts (`time_s`, `event` and, per kind, `tension_n` or `wheel`).
/// `progress`: a callable `(stage, done, total)` (steps) or `True` for a text bar, about a
/// hundred times a run. Ctrl-C stops the run (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (rover, slope_deg = 30.0, seconds = 10.0, dt = 1e-3, tether_length_m = 5.0, scenario_json = None, *, progress = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    rover: &Bound<'py, PyRover>,
    slope_deg: f64,
    seconds: f64,
    dt: f64,
    tether_length_m: f64,
    scenario_json: Option<&str>,
    progress: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyDict>> {
    let rover = rover.borrow().inner.clone();
    let scenario = match scenario_json {
        Some(text) => Scenario::from_json_str(text)?,
        None => Scenario::tethered_slope(
            &rover,
            Degrees::Signed.dyn_rad("slope_deg", slope_deg)?,
            tether_length_m,
        ),
    };
    let cb = progress::callback(py, progress, "simulation")?;
    let traj = progress::run(py, cb.as_ref(), progress::On::OwnThread, move |sink| {
        let mut next = 0;
        let traj =
            axel_dyn::simulate_with_progress(&rover, &scenario, seconds, dt, &mut |done, total| {
                // About a hundred reports per run, and a stop when the caller left.
                if done >= next {
                    sink.send("simulation", done, Some(total));
                    next = done + total.div_ceil(100).max(1);
                    if sink.cancelled() {
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            });
        if let Ok(t) = &traj {
            sink.send(
                "done",
                t.len().saturating_sub(1),
                Some(t.len().saturating_sub(1)),
            );
        }
        traj
    })??;
    let n = traj.len();
    let shape_err = |e: numpy::ndarray::ShapeError| PyValueError::new_err(e.to_string());
    let q = Array2::from_shape_vec((n, 7), traj.q.iter().flatten().copied().collect())
        .map_err(shape_err)?;
    let qd = Array2::from_shape_vec((n, 7), traj.qd.iter().flatten().copied().collect())
        .map_err(shape_err)?;
    let forces = Array2::from_shape_vec(
        (n, 4),
        traj.forces
            .iter()
            .flat_map(|f| [f.f1x, f.f1y, f.f2x, f.f2y])
            .collect(),
    )
    .map_err(shape_err)?;
    let normal = Array2::from_shape_vec((n, 2), traj.normal.iter().flatten().copied().collect())
        .map_err(shape_err)?;
    let slip: Vec<u8> = traj.slip.iter().map(|s| s.code()).collect();
    let events = PyList::empty(py);
    for e in &traj.events {
        let d = PyDict::new(py);
        d.set_item("time_s", e.time_s)?;
        let (name, tension, wheel) = match e.kind {
            EventKind::TetherOverload { tension_n } => ("tether_overload", Some(tension_n), None),
            EventKind::TetherBroke => ("tether_broke", None, None),
            EventKind::WheelLiftOff { wheel } => ("wheel_lift_off", None, Some(wheel)),
            EventKind::WheelTouchDown { wheel } => ("wheel_touch_down", None, Some(wheel)),
            EventKind::TipOver { wheel } => ("tip_over", None, Some(wheel)),
        };
        d.set_item("event", name)?;
        if let Some(t) = tension {
            d.set_item("tension_n", t)?;
        }
        if let Some(w) = wheel {
            d.set_item("wheel", w)?;
        }
        events.append(d)?;
    }
    let out = PyDict::new(py);
    out.set_item("time_s", traj.time.into_pyarray(py))?;
    out.set_item("q", q.into_pyarray(py))?;
    out.set_item("qd", qd.into_pyarray(py))?;
    out.set_item("tension_n", traj.tension.into_pyarray(py))?;
    out.set_item("tether_length_m", traj.tether_length.into_pyarray(py))?;
    out.set_item("slip", slip.into_pyarray(py))?;
    out.set_item("forces_n", forces.into_pyarray(py))?;
    out.set_item("normal_n", normal.into_pyarray(py))?;
    out.set_item("events", events)?;
    Ok(out)
}
