//! Python wrapper of the simulated rover on its CAN bus (`axel.hw.SimRover`): the same
//! master, drives, load cell and supervisor as `axel hw sim`; read tension and drive states,
//! command the driving speed and tension set-point, inject faults. (Following a plan with
//! it: `follow`.)
//!
//! Degrees are the Python edge (`_deg`). May touch: axel-hw, the exception classes in
//! `errors`.

use axel_hw::config::RoverConfig;
use axel_hw::master::check_drive_speed;
use axel_hw::sim::fault::FaultSpec;
use axel_hw::sim::rover::{SimOptions, SimRover};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::angles::Degrees;
use crate::errors::Result;
use crate::hw::report::outcome_dict;

/// The simulated Axel 2 on a virtual CAN bus, with axel-dyn as the plant.
#[pyclass(name = "SimRover", module = "axel._axel", unsendable)]
pub struct PySimRover {
    inner: SimRover,
}

impl From<SimRover> for PySimRover {
    fn from(inner: SimRover) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PySimRover {
    /// Builds, configures (SDO, NMT) and enables the rover, parked on the slope.
    #[new]
    #[pyo3(signature = (seed = 0, slope_deg = 30.0, tether_length_m = 3.0))]
    fn new(seed: u64, slope_deg: f64, tether_length_m: f64) -> Result<Self> {
        let opts = SimOptions {
            seed,
            slope: Degrees::Signed.hw_rad("slope_deg", slope_deg)?,
            tether_length: tether_length_m,
            drive_speed: 0.0,
            ..SimOptions::default()
        };
        let inner = SimRover::new(RoverConfig::axel2(), opts)?;
        Ok(Self { inner })
    }

    /// Runs `seconds` of simulated time.
    fn run(&mut self, seconds: f64) -> Result<()> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "seconds = {seconds}: must be finite and >= 0"
            ))
            .into());
        }
        self.inner.run(seconds).map_err(Into::into)
    }

    /// Simulated time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.now().as_secs_f64()
    }

    /// Tension the master measures (load cell, calibrated and filtered), N.
    #[getter]
    #[allow(
        clippy::misnamed_getters,
        reason = "the measured tension is the filtered one"
    )]
    fn tension_n(&self) -> f64 {
        self.inner.master.tension_filtered_n
    }

    /// Tension in the plant (simulation truth), N.
    #[getter]
    fn true_tension_n(&self) -> f64 {
        self.inner.world.plant.output().tension
    }

    /// Rover position up the slope (thesis frame), m.
    #[getter]
    fn x_m(&self) -> f64 {
        self.inner.world.plant.output().x
    }

    /// Rover position across the slope (thesis frame), m.
    #[getter]
    fn y_m(&self) -> f64 {
        self.inner.world.plant.output().y
    }

    /// Heading (thesis frame: 0 = caster arm up-slope, positive towards +y), rad.
    #[getter]
    fn heading_rad(&self) -> f64 {
        self.inner.world.plant.output().heading
    }

    /// CiA 402 states of wheel left, wheel right, caster, spool (as the master sees them).
    #[getter]
    fn drive_states(&self) -> Vec<&'static str> {
        self.inner
            .master
            .drives
            .iter()
            .map(|d| d.state.as_str())
            .collect()
    }

    /// Velocities actual of the four drives, rad/s.
    #[getter]
    fn drive_velocities_rad_s(&self) -> Vec<f64> {
        self.inner
            .master
            .drives
            .iter()
            .map(|d| d.velocity)
            .collect()
    }

    /// Commands the down-slope driving speed, m/s (negative: up-slope; finite, within ±1; the
    /// spool follows by the tension loop).
    fn set_drive_speed(&mut self, speed_m_s: f64) -> Result<()> {
        check_drive_speed("speed_m_s", speed_m_s)?;
        self.inner.set_drive_speed(speed_m_s);
        Ok(())
    }

    /// Commands the down-slope speed and a turn: the left wheel's rim speed is
    /// `speed + steer`, the right's `speed − steer`, m/s (each finite, within ±1); the heading
    /// turns at `−steer / (wheel base / 2)` rad/s.
    fn set_drive(&mut self, speed_m_s: f64, steer_m_s: f64) -> Result<()> {
        check_drive_speed("speed_m_s", speed_m_s)?;
        check_drive_speed("steer_m_s", steer_m_s)?;
        check_drive_speed("speed_m_s + steer_m_s", speed_m_s + steer_m_s)?;
        check_drive_speed("speed_m_s - steer_m_s", speed_m_s - steer_m_s)?;
        self.inner.set_drive(speed_m_s, steer_m_s);
        Ok(())
    }

    /// Sets the tension set-point, N (finite, at least 0).
    fn set_setpoint(&mut self, tension_n: f64) -> Result<()> {
        if !(tension_n.is_finite() && tension_n >= 0.0) {
            return Err(axel_hw::HwError::InvalidParameter {
                name: "tension_n",
                value: tension_n.to_string(),
                reason: "must be finite and at least 0",
            }
            .into());
        }
        self.inner.set_setpoint(tension_n);
        Ok(())
    }

    /// Injects a fault now: heartbeat-loss, bus-off, emcy, sensor-stuck, tension-spike,
    /// anchor-slip.
    fn inject_fault(&mut self, kind: &str) -> Result<()> {
        let spec: FaultSpec = format!("{kind}@{}", self.inner.now().as_secs_f64()).parse()?;
        self.inner.add_fault(spec);
        Ok(())
    }

    /// The operator's stop.
    fn operator_stop(&mut self) {
        self.inner.operator_stop();
    }

    /// Explicit fault reset; true if the supervisor re-armed.
    fn fault_reset(&mut self) -> bool {
        self.inner.fault_reset()
    }

    /// Each injected fault that has struck, as a dict: `kind`, `injected_s`, `cause` (the
    /// supervisor's first event after it, or `None`), `detection_ms`, `latency_ms` (fault to
    /// the last drive's quick-stop acknowledgement; `None` before there is one),
    /// `all_drives_stopped`, `already_stopped`.
    fn fault_outcomes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .outcomes()
            .iter()
            .map(|f| outcome_dict(py, f))
            .collect()
    }

    /// Supervisor events as (time_s, cause).
    fn events(&self) -> Vec<(f64, String)> {
        self.inner
            .master
            .events()
            .iter()
            .map(|e| (e.t_s, e.cause.as_str().to_owned()))
            .collect()
    }
}

/// Adds the hardware classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimRover>()?;
    Ok(())
}
