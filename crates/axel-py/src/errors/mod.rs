//! The one conversion from the axel crates' errors to Python exceptions.
//!
//! [`Error`] wraps each crate's error type (and `PyErr`) with a `From` impl, so a binding
//! returns `errors::Result<T>` and writes `?` on any crate call. `From<Error> for PyErr`
//! raises the class of `axel.errors` that matches (`DemError`, `PlanError`, `DynError`,
//! `HardwareError`, or their `OSError` subclasses for I/O, `HardwareValueError` for a bad
//! argument or text given to axel-hw) with the message (the whole cause chain), `kind` and
//! the variant's fields as attributes, all as each crate's error lists them (`kind()`,
//! `fields()`, beside its enum, where the compiler sees every variant): nothing here names
//! a variant's fields. The fields of a wrapped error (`BadDem`'s, `Plant`'s) come first,
//! with its kind as `cause_kind`; axel-plan's `Dyn` and `Terrain` are raised as their own.
//! `terrain(&e)`, `plan(&e)`, `dynamics(&e)`, `hardware(&e)` make the same exception from a
//! borrowed error (for `map_err` where an error is only borrowed).
//! The classes are defined in Python (`python/axel/errors.py`) because each also subclasses a
//! built-in (`ValueError`, `FileNotFoundError`, ...), which needs multiple inheritance.
//!
//! `samples` builds one error of every variant for the tests (`_error_samples`).
//!
//! May touch: the axel crates' error enums, serde_json (for `InfeasiblePlan.details`), pyo3.

use axel_dyn::DynError;
use axel_hw::HwError;
use axel_plan::PlanError;
use axel_terrain::TerrainError;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyException, PyRuntimeError};
use pyo3::prelude::*;

mod map_hint;
mod samples;

pub(crate) use map_hint::noted as noted_map_point;

/// Any error a binding returns: a Python error already made, or one of the crates' errors.
#[derive(Debug)]
pub enum Error {
    /// Already a Python exception (bad argument types, a callback that raised, Ctrl-C).
    Py(PyErr),
    /// axel-terrain, raised as `axel.DemError`.
    Terrain(TerrainError),
    /// axel-plan, raised as `axel.PlanError` (or `InfeasiblePlan`).
    Plan(PlanError),
    /// axel-dyn, raised as `axel.DynError`.
    Dyn(DynError),
    /// axel-hw, raised as `axel.HardwareError`.
    Hw(HwError),
}

/// The result of a binding.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Self::Py(e)
    }
}
impl From<TerrainError> for Error {
    fn from(e: TerrainError) -> Self {
        Self::Terrain(e)
    }
}
impl From<PlanError> for Error {
    fn from(e: PlanError) -> Self {
        Self::Plan(e)
    }
}
/// axel-geom's errors (the region, BTM and sleeve calls) as their namesake `PlanError`s.
impl From<axel_plan::GeomError> for Error {
    fn from(e: axel_plan::GeomError) -> Self {
        Self::Plan(e.into())
    }
}
impl From<DynError> for Error {
    fn from(e: DynError) -> Self {
        Self::Dyn(e)
    }
}
impl From<HwError> for Error {
    fn from(e: HwError) -> Self {
        Self::Hw(e)
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        match e {
            Error::Py(e) => e,
            Error::Terrain(e) => terrain(&e),
            Error::Plan(e) => plan(&e),
            Error::Dyn(e) => dynamics(&e),
            Error::Hw(e) => hardware(&e),
        }
    }
}

/// A crate error, borrowed: what [`raise`] reads.
#[derive(Clone, Copy)]
enum Crate<'e> {
    Terrain(&'e TerrainError),
    Plan(&'e PlanError),
    Dyn(&'e DynError),
    Hw(&'e HwError),
}

/// The exception for a borrowed axel-terrain error (what `?` on an [`Error`] raises).
pub fn terrain(err: &TerrainError) -> PyErr {
    to_pyerr(Crate::Terrain(err))
}

/// The exception for a borrowed axel-plan error.
pub fn plan(err: &PlanError) -> PyErr {
    to_pyerr(Crate::Plan(err))
}

/// The exception for a borrowed axel-dyn error.
pub fn dynamics(err: &DynError) -> PyErr {
    to_pyerr(Crate::Dyn(err))
}

/// The exception for a borrowed axel-hw error.
pub fn hardware(err: &HwError) -> PyErr {
    to_pyerr(Crate::Hw(err))
}

fn to_pyerr(err: Crate<'_>) -> PyErr {
    Python::attach(|py| {
        raise(py, err).unwrap_or_else(|failed| {
            // Building the exception runs Python code, where a pending Ctrl-C (a SIGINT that
            // came as the job ended) is raised: that is the caller's, not a failure to say.
            if !failed.is_instance_of::<PyException>(py) {
                return failed;
            }
            PyRuntimeError::new_err(format!(
                "{} (and raising it failed: {failed})",
                err.message()
            ))
        })
    })
}

impl Crate<'_> {
    fn message(self) -> String {
        match self {
            Self::Terrain(e) => chain(e),
            Self::Plan(e) => chain(e),
            Self::Dyn(e) => chain(e),
            Self::Hw(e) => chain(e),
        }
    }
}

/// The full cause chain of an error, one cause per `: `.
fn chain(err: &dyn std::error::Error) -> String {
    let mut msg = err.to_string();
    let mut source = err.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        source = cause.source();
    }
    msg
}

/// The attributes an exception gets, and the OS error that makes it an `OSError` subclass.
struct Attrs<'py, 'e> {
    py: Python<'py>,
    list: Vec<(&'static str, Bound<'py, PyAny>)>,
    io: Option<&'e std::io::Error>,
}

impl<'py, 'e> Attrs<'py, 'e> {
    fn set<T: IntoPyObject<'py>>(&mut self, name: &'static str, value: T) -> PyResult<()> {
        let value = value.into_bound_py_any(self.py)?;
        self.list.push((name, value));
        Ok(())
    }

    fn none(&mut self, name: &'static str) -> PyResult<()> {
        let none = self.py.None();
        self.set(name, none)
    }

    /// The fields of `inner` (an error this one wraps) and its kind as `cause_kind`; the
    /// outer error's own fields are set after, so they win.
    fn cause<E>(
        &mut self,
        inner: &'e E,
        kind: &'static str,
        add: fn(&'e E, &mut Self) -> PyResult<()>,
    ) -> PyResult<()> {
        add(inner, self)?;
        self.set("cause_kind", kind)
    }
}

/// The attributes of an axel-terrain error: its fields, a wrapped error's first.
fn terrain_attrs<'e>(e: &'e TerrainError, a: &mut Attrs<'_, 'e>) -> PyResult<()> {
    use axel_terrain::FieldValue as V;
    let fields = e.fields();
    for (_, value) in &fields {
        if let V::Cause(inner) = value {
            a.cause(*inner, inner.kind(), terrain_attrs)?;
        }
    }
    for (name, value) in fields {
        match value {
            V::Uint(n) => a.set(name, n)?,
            V::Float(x) => a.set(name, x)?,
            V::Text(s) => a.set(name, s)?,
            V::Path(p) => a.set(name, p.display().to_string())?,
            V::Absent => a.none(name)?,
            V::Io(io) => a.io = Some(io),
            V::Cause(_) => {}
        }
    }
    Ok(())
}

/// The attributes of an axel-dyn error.
fn dyn_attrs<'e>(e: &'e DynError, a: &mut Attrs<'_, 'e>) -> PyResult<()> {
    use axel_dyn::FieldValue as V;
    for (name, value) in e.fields() {
        match value {
            V::Float(x) => a.set(name, x)?,
            V::Text(s) => a.set(name, s)?,
            V::Path(p) => a.set(name, p.display().to_string())?,
            V::Io(io) => a.io = Some(io),
        }
    }
    Ok(())
}

/// The attributes of an axel-plan error: `details` (every sleeve's failure) of an
/// infeasible case as the dict its JSON gives.
fn plan_attrs<'e>(e: &'e PlanError, a: &mut Attrs<'_, 'e>) -> PyResult<()> {
    use axel_plan::FieldValue as V;
    let fields = e.fields();
    for (_, value) in &fields {
        match value {
            V::Dyn(inner) => a.cause(*inner, inner.kind(), dyn_attrs)?,
            V::Terrain(inner) => a.cause(*inner, inner.kind(), terrain_attrs)?,
            _ => {}
        }
    }
    for (name, value) in fields {
        match value {
            V::Uint(n) => a.set(name, n)?,
            V::Float(x) => a.set(name, x)?,
            V::Floats(v) => a.set(name, v.to_vec())?,
            V::Uints(v) => a.set(name, v.to_vec())?,
            V::Bool(b) => a.set(name, b)?,
            V::Text(s) => a.set(name, s)?,
            V::Absent => a.none(name)?,
            V::Infeasibility(why) => {
                let text = serde_json::to_string(why)
                    .map_err(|err| PyRuntimeError::new_err(format!("details as JSON: {err}")))?;
                let details = a.py.import("json")?.call_method1("loads", (text,))?;
                a.set(name, details)?;
            }
            V::Io(io) => a.io = Some(io),
            V::Dyn(_) | V::Terrain(_) => {}
        }
    }
    Ok(())
}

/// The attributes of an axel-hw error: the plant's error's fields for `Plant`.
fn hw_attrs<'e>(e: &'e HwError, a: &mut Attrs<'_, 'e>) -> PyResult<()> {
    use axel_hw::FieldValue as V;
    let fields = e.fields();
    for (_, value) in &fields {
        if let V::Dyn(inner) = value {
            a.cause(*inner, inner.kind(), dyn_attrs)?;
        }
    }
    for (name, value) in fields {
        match value {
            V::Uint(n) => a.set(name, n)?,
            V::Text(s) => a.set(name, s)?,
            V::Io(io) => a.io = Some(io),
            V::Dyn(_) => {}
        }
    }
    Ok(())
}

/// Builds the exception for a crate error: the class of `axel.errors` (its `OSError`
/// subclass for an I/O error), the message, `kind` and the fields as attributes.
fn raise(py: Python<'_>, err: Crate<'_>) -> PyResult<PyErr> {
    // axel-plan passes these on unchanged: they are raised as their own crate's.
    match err {
        Crate::Plan(PlanError::Terrain(e)) => return raise(py, Crate::Terrain(e)),
        Crate::Plan(PlanError::Dyn(e)) => return raise(py, Crate::Dyn(e)),
        _ => {}
    }
    let mut a = Attrs {
        py,
        list: Vec::new(),
        io: None,
    };
    let (class, kind) = match err {
        Crate::Terrain(e) => {
            terrain_attrs(e, &mut a)?;
            ("DemError", e.kind())
        }
        Crate::Dyn(e) => {
            dyn_attrs(e, &mut a)?;
            ("DynError", e.kind())
        }
        Crate::Plan(e) => {
            plan_attrs(e, &mut a)?;
            let class = if matches!(e, PlanError::Infeasible(_)) {
                "InfeasiblePlan"
            } else {
                "PlanError"
            };
            (class, e.kind())
        }
        Crate::Hw(e) => {
            hw_attrs(e, &mut a)?;
            // A bad argument or text given to axel-hw is also a ValueError.
            let class = if matches!(e, HwError::InvalidParameter { .. } | HwError::Parse { .. }) {
                "HardwareValueError"
            } else {
                "HardwareError"
            };
            (class, e.kind())
        }
    };
    a.set("kind", kind)?;
    let class = match (err, a.io.map(std::io::Error::kind)) {
        (Crate::Terrain(_), Some(std::io::ErrorKind::NotFound)) => "DemFileNotFoundError",
        (Crate::Terrain(_), Some(std::io::ErrorKind::PermissionDenied)) => "DemPermissionError",
        (Crate::Terrain(_), Some(_)) => "DemOSError",
        (Crate::Dyn(_), Some(std::io::ErrorKind::NotFound)) => "DynFileNotFoundError",
        (Crate::Dyn(_), Some(_)) => "DynOSError",
        (Crate::Plan(_), Some(_)) => "PlanOSError",
        _ => class,
    };
    let class = py.import("axel.errors")?.getattr(class)?;
    let message = err.message();
    let exc = class.call1((message.as_str(),))?;
    for (name, value) in a.list {
        exc.setattr(name, value)?;
    }
    if let Some(io) = a.io {
        // OSError's own fields (set, not passed: these classes are ValueErrors first, whose
        // constructor does not parse them); strerror is the whole message, so that
        // `[Errno 2] …: 'path'` keeps what was being done.
        // `errno` and `filename` only where there is one: OSError's `str` shows any it has
        // (`[Errno None]`, `: None`).
        if let Some(errno) = io.raw_os_error() {
            exc.setattr("errno", errno)?;
        }
        exc.setattr("strerror", message)?;
        if let Ok(path) = exc.getattr("path")
            && !path.is_none()
        {
            exc.setattr("filename", path)?;
        }
    }
    Ok(PyErr::from_value(exc))
}

/// Adds `_error_samples` (see `samples`) to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(samples::error_samples, m)?)
}
