//! The `axel.Rover` class: a rover description of axel-dyn (presets, files, parameters).
//!
//! Entry points: [`PyRover`], [`register`]. Thin: parse, call `axel_dyn`, convert; errors
//! become `axel.DynError`.
//! May touch: axel-dyn's rover, pyo3.

use std::path::PathBuf;

use axel_dyn::Rover;
use pyo3::prelude::*;

use crate::errors::Result;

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

/// Adds `Rover` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_class::<PyRover>()?;
    Ok(())
}
