//! Python face of the rover dynamics (`axel-dyn`): the `axel.Rover` class and
//! `axel.simulate`, which returns the trajectory as numpy arrays.
//!
//! Entry points: [`PyRover`], [`simulate`], [`register`]. Thin wrappers only: parse,
//! call `axel_dyn`, convert; errors become `axel.DynamicsError`.
//! May touch: axel-dyn, pyo3, numpy.

use std::ops::ControlFlow;
use std::path::PathBuf;

use axel_dyn::{EventKind, Rover, Scenario};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::Result;
use crate::progress;

/// An Axel rover description (SI units): `Rover("axel1" | "axel1_ledge" | "axel2")`.
#[pyclass(name = "Rover", module = "axel._axel")]
#[derive(Clone)]
pub struct PyRover {
    /// The wrapped description.
    pub inner: Rover,
}

#[pymethods]
impl PyRover {
    /// The preset of this name (`axel1` §5.1, `axel1_ledge` §5.2, `axel2` ch. 6).
    #[new]
    #[pyo3(signature = (preset = "axel1"))]
    fn new(preset: &str) -> Result<Self> {
        let inner = Rover::preset(preset)?;
        Ok(Self { inner })
    }

    /// A rover from TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> Result<Self> {
        let inner = Rover::from_toml_str(text)?;
        Ok(Self { inner })
    }

    /// A rover from JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> Result<Self> {
        let inner = Rover::from_json_str(text)?;
        Ok(Self { inner })
    }

    /// A rover from a `.toml` or `.json` file.
    #[staticmethod]
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands over extracted arguments by value
    fn from_path(path: PathBuf) -> Result<Self> {
        let inner = Rover::from_path(&path)?;
        Ok(Self { inner })
    }

    /// This rover as TOML text.
    fn to_toml(&self) -> Result<String> {
        self.inner.to_toml_string().map_err(Into::into)
    }

    /// Pickles as its JSON (every field).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Result<(Bound<'py, PyAny>, (String,))> {
        let rebuild = slf.get_type().getattr("from_json")?;
        Ok((rebuild, (slf.borrow().inner.to_json_string()?,)))
    }

    /// This rover as JSON text (every field, SI units).
    fn to_json(&self) -> Result<String> {
        self.inner.to_json_string().map_err(Into::into)
    }

    /// Preset or file name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Total mass [kg].
    #[getter]
    fn total_mass_kg(&self) -> f64 {
        self.inner.total_mass()
    }

    /// Weight `m g` [N].
    #[getter]
    fn weight_n(&self) -> f64 {
        self.inner.weight()
    }

    /// Wheel radius `r_w` [m].
    #[getter]
    fn wheel_radius_m(&self) -> f64 {
        self.inner.wheel_radius
    }

    /// Caster length `L_c` from the body axis to the tip [m].
    #[getter]
    fn caster_length_m(&self) -> f64 {
        self.inner.caster_length
    }

    /// Tether rating (largest allowed tension) [N].
    #[getter]
    fn tether_rating_n(&self) -> f64 {
        self.inner.tether_rating
    }

    /// Coulomb friction coefficient μ of the wheels.
    #[getter]
    fn wheel_friction(&self) -> f64 {
        self.inner.wheel_friction
    }

    /// Sets μ (validated).
    #[setter]
    fn set_wheel_friction(&mut self, mu: f64) -> Result<()> {
        let mut r = self.inner.clone();
        r.wheel_friction = mu;
        r.validate()?;
        self.inner = r;
        Ok(())
    }

    /// Gravitational acceleration [m/s²].
    #[getter]
    fn gravity_m_s2(&self) -> f64 {
        self.inner.gravity
    }

    /// Sets gravity [m/s²] (validated).
    #[setter]
    fn set_gravity_m_s2(&mut self, g: f64) -> Result<()> {
        let r = self.inner.clone().with_gravity(g);
        r.validate()?;
        self.inner = r;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Rover(name={:?}, mass={:.3} kg, r_w={:.4} m, L_c={:.4} m, mu={})",
            self.inner.name,
            self.inner.total_mass(),
            self.inner.wheel_radius,
            self.inner.caster_length,
            self.inner.wheel_friction
        )
    }
}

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
        None => Scenario::tethered_slope(&rover, slope_deg.to_radians(), tether_length_m),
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

/// Adds `Rover` and `simulate` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyRover>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    Ok(())
}
