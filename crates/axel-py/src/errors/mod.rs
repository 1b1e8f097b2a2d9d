//! The one conversion from the axel crates' errors to Python exceptions.
//!
//! [`Error`] wraps each crate's error type (and `PyErr`) with a `From` impl, so a binding
//! returns `errors::Result<T>` and writes `?` on any crate call. `From<Error> for PyErr`
//! raises the class of `axel.errors` that matches (`DemError`, `PlanError`, `DynError`,
//! `HardwareError`, or their `OSError` subclasses for I/O, `HardwareValueError` for a bad
//! argument or text given to axel-hw) with the message (the whole cause
//! chain), `kind` (the Rust variant's name) and the variant's fields as attributes.
//! `terrain(&e)`, `plan(&e)`, `dynamics(&e)`, `hardware(&e)` make the same exception from a
//! borrowed error (for `map_err` where an error is only borrowed).
//! The classes are defined in Python (`python/axel/errors.py`) because each also subclasses a
//! built-in (`ValueError`, `FileNotFoundError`, ...), which needs multiple inheritance.
//!
//! May touch: the axel crates' error enums, serde_json (for `InfeasiblePlan.details`), pyo3.

use axel_dyn::DynError;
use axel_hw::HwError;
use axel_plan::PlanError;
use axel_terrain::TerrainError;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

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

/// The variant's name, from its `Debug` form (`NotFormat { .. }` → `NotFormat`).
fn kind_of(err: &dyn std::fmt::Debug) -> String {
    let text = format!("{err:?}");
    text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .next()
        .unwrap_or_default()
        .to_owned()
}

/// What to raise: the class in `axel.errors`, the attributes, and an I/O error if any.
struct Raise<'py, 'e> {
    class: &'static str,
    attrs: Vec<(&'static str, Bound<'py, PyAny>)>,
    io: Option<&'e std::io::Error>,
}

impl<'py, 'e> Raise<'py, 'e> {
    fn new(class: &'static str) -> Self {
        Self {
            class,
            attrs: Vec::new(),
            io: None,
        }
    }
    fn set<T: IntoPyObject<'py>>(&mut self, py: Python<'py>, name: &'static str, value: T) {
        if let Ok(v) = value.into_bound_py_any(py) {
            self.attrs.push((name, v));
        }
    }
    /// The fields of an `InvalidParameter` variant (every crate has one).
    fn parameter<T: IntoPyObject<'py>>(
        &mut self,
        py: Python<'py>,
        name: &'static str,
        value: T,
        reason: &'static str,
    ) {
        self.set(py, "name", name);
        self.set(py, "value", value);
        self.set(py, "reason", reason);
    }
    /// Marks an I/O error: the class becomes its `OSError` subclass (`stem` + `FileNotFoundError`
    /// etc.) and `errno`, `strerror` (the whole message), `filename` are set.
    fn io(&mut self, stem: &'static str, source: &'e std::io::Error) {
        self.io = Some(source);
        self.class = match (stem, source.kind()) {
            ("Dem", std::io::ErrorKind::NotFound) => "DemFileNotFoundError",
            ("Dem", std::io::ErrorKind::PermissionDenied) => "DemPermissionError",
            ("Dem", _) => "DemOSError",
            ("Dyn", std::io::ErrorKind::NotFound) => "DynFileNotFoundError",
            ("Dyn", _) => "DynOSError",
            ("Plan", _) => "PlanOSError",
            _ => "HardwareError",
        };
    }
}

/// Builds the exception for a crate error.
fn raise(py: Python<'_>, err: Crate<'_>) -> PyResult<PyErr> {
    let (mut r, kind) = match err {
        Crate::Terrain(e) | Crate::Plan(PlanError::Terrain(e)) => {
            (terrain_fields(py, e), kind_of(e))
        }
        Crate::Plan(PlanError::Dyn(e)) | Crate::Dyn(e) => (dyn_fields(py, e), kind_of(e)),
        Crate::Plan(e) => (plan_fields(py, e), kind_of(e)),
        Crate::Hw(e) => (hw_fields(py, e), kind_of(e)),
    };
    r.set(py, "kind", kind);
    let class = py.import("axel.errors")?.getattr(r.class)?;
    let message = err.message();
    let exc = class.call1((message.as_str(),))?;
    for (name, value) in r.attrs {
        exc.setattr(name, value)?;
    }
    if let Some(io) = r.io {
        // OSError's own fields (set, not passed: these classes are ValueErrors first, whose
        // constructor does not parse them); strerror is the whole message, so that
        // `[Errno 2] …: 'path'` keeps what was being done.
        exc.setattr("errno", io.raw_os_error())?;
        exc.setattr("strerror", message)?;
        if let Ok(path) = exc.getattr("path") {
            exc.setattr("filename", path)?;
        }
    }
    if let Crate::Plan(PlanError::Infeasible(why)) = err
        && let Ok(text) = serde_json::to_string(&**why)
    {
        let details = py.import("json")?.call_method1("loads", (text,))?;
        exc.setattr("details", details)?;
    }
    Ok(PyErr::from_value(exc))
}

fn path_str(p: &std::path::Path) -> String {
    p.display().to_string()
}

#[allow(
    clippy::too_many_lines,
    reason = "one arm per TerrainError variant, each listing its fields"
)]
fn terrain_fields<'py, 'e>(py: Python<'py>, e: &'e TerrainError) -> Raise<'py, 'e> {
    use TerrainError as T;
    let mut r = Raise::new("DemError");
    match e {
        T::InvalidDims {
            width,
            height,
            reason,
        } => {
            r.set(py, "width", *width);
            r.set(py, "height", *height);
            r.set(py, "reason", *reason);
        }
        T::TooLarge { width, height, max } => {
            r.set(py, "width", *width);
            r.set(py, "height", *height);
            r.set(py, "max", *max);
        }
        T::LengthMismatch {
            width,
            height,
            expected,
            got,
        } => {
            r.set(py, "width", *width);
            r.set(py, "height", *height);
            r.set(py, "expected", *expected);
            r.set(py, "got", *got);
        }
        T::InvalidCellSize { cell_x, cell_y } => {
            r.set(py, "cell_x_m", *cell_x);
            r.set(py, "cell_y_m", *cell_y);
        }
        T::NonFiniteHeight { col, row, value } => {
            r.set(py, "col", *col);
            r.set(py, "row", *row);
            r.set(py, "value", *value);
        }
        T::WindowOutOfRange {
            col0,
            col1,
            row0,
            row1,
            width,
            height,
        } => {
            r.set(py, "col0", *col0);
            r.set(py, "col1", *col1);
            r.set(py, "row0", *row0);
            r.set(py, "row1", *row1);
            r.set(py, "width", *width);
            r.set(py, "height", *height);
        }
        T::InvalidParameter {
            name,
            value,
            reason,
        } => r.parameter(py, name, *value, reason),
        T::NoSlopeSample { width, height } => {
            r.set(py, "width", *width);
            r.set(py, "height", *height);
        }
        T::Io { path, source } => {
            r.set(py, "path", path_str(path));
            r.io("Dem", source);
        }
        T::UnknownFormat { path } => r.set(py, "path", path_str(path)),
        T::NotFormat {
            path,
            format,
            found,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "found", found.clone());
        }
        T::Truncated {
            path,
            format,
            needed,
            available,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "needed", *needed);
            r.set(py, "available", *available);
        }
        T::Malformed {
            path,
            format,
            reason,
        }
        | T::CannotWrite {
            path,
            format,
            reason,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "reason", reason.clone());
        }
        T::UnsupportedSample {
            path,
            format,
            sample,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "sample", sample.clone());
        }
        T::UnsupportedCompression {
            path,
            compression,
            code,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", "TIFF");
            r.set(py, "compression", compression.clone());
            r.set(py, "code", *code);
        }
        T::Unsupported {
            path,
            format,
            feature,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "feature", feature.clone());
        }
        T::DataMismatch {
            path,
            format,
            width,
            height,
            expected,
            got,
        } => {
            r.set(py, "path", path_str(path));
            r.set(py, "format", *format);
            r.set(py, "width", *width);
            r.set(py, "height", *height);
            r.set(py, "expected", *expected);
            r.set(py, "got", *got);
        }
        T::BadDem { path, source } => {
            // The inner validation error's fields, then the file it came from.
            let inner = terrain_fields(py, source);
            r.attrs = inner.attrs;
            r.set(py, "cause_kind", kind_of(source));
            r.set(py, "path", path_str(path));
        }
        T::NoBodyRadius { body } => r.set(py, "body", body.clone()),
        T::ModelMismatch {
            dem_rows,
            model_rows,
        } => {
            r.set(py, "dem_rows", *dem_rows);
            r.set(py, "model_rows", *model_rows);
        }
        _ => {}
    }
    r
}

fn plan_fields<'py, 'e>(py: Python<'py>, e: &'e PlanError) -> Raise<'py, 'e> {
    use PlanError as P;
    let mut r = Raise::new("PlanError");
    match e {
        P::InvalidParameter {
            name,
            value,
            reason,
        } => r.parameter(py, name, *value, reason),
        P::InvalidPolygon { which, reason } => {
            r.set(py, "what", which.clone());
            r.set(py, "reason", *reason);
        }
        P::InvalidGeometry { what } => r.set(py, "what", *what),
        P::PointOutsideRegion { what, x, y } | P::PointOffDem { what, x, y, .. } => {
            r.set(py, "what", *what);
            r.set(py, "x", *x);
            r.set(py, "y", *y);
            if let P::PointOffDem { extent, .. } = e {
                r.set(py, "extent_m", extent.to_vec());
            }
        }
        P::PointBlocked {
            what,
            x,
            y,
            by,
            obstacle_id,
        } => {
            r.set(py, "what", *what);
            r.set(py, "x", *x);
            r.set(py, "y", *y);
            r.set(py, "reason", by.clone());
            r.set(py, "obstacle_id", *obstacle_id);
        }
        P::TetherLeavesRegion { segment } => r.set(py, "segment", *segment),
        P::TetherWindsAround { triangle } => r.set(py, "triangle", *triangle),
        P::ObstacleSplitsRegion { hole } => r.set(py, "hole", *hole),
        P::Infeasible(_) => r.class = "InfeasiblePlan",
        P::Io { path, source } => {
            r.set(py, "path", path.clone());
            r.io("Plan", source);
        }
        _ => {}
    }
    r
}

fn dyn_fields<'py, 'e>(py: Python<'py>, e: &'e DynError) -> Raise<'py, 'e> {
    use DynError as D;
    let mut r = Raise::new("DynError");
    match e {
        D::InvalidParameter {
            name,
            value,
            reason,
        } => r.parameter(py, name, *value, reason),
        D::Parse { format, message } => {
            r.set(py, "format", *format);
            r.set(py, "reason", message.clone());
        }
        D::Io { path, source } => {
            r.set(py, "path", path_str(path));
            r.io("Dyn", source);
        }
        D::UnknownPreset { name } => r.set(py, "name", name.clone()),
        D::Write { source } => r.io("Dyn", source),
        D::NoStaticEquilibrium { scenario, reason } => {
            r.set(py, "what", *scenario);
            r.set(py, "reason", *reason);
        }
        D::TetherOverload {
            time_s,
            tension_n,
            rating_n,
        } => {
            r.set(py, "time_s", *time_s);
            r.set(py, "tension_n", *tension_n);
            r.set(py, "rating_n", *rating_n);
        }
        D::Cancelled { time_s } => r.set(py, "time_s", *time_s),
        D::Solver { problem, status } => {
            r.set(py, "what", *problem);
            r.set(py, "reason", status.clone());
        }
        _ => {}
    }
    r
}

fn hw_fields<'py, 'e>(py: Python<'py>, e: &'e HwError) -> Raise<'py, 'e> {
    use HwError as H;
    let mut r = Raise::new("HardwareError");
    match e {
        H::BadAddress { address, reason } => {
            r.set(py, "address", address.clone());
            r.set(py, "reason", reason.clone());
        }
        H::Io { context, source } => {
            r.set(py, "what", context.clone());
            r.io("Hw", source);
        }
        H::BusOff { bus } => r.set(py, "bus", bus.clone()),
        H::SdoAbort {
            node,
            index,
            subindex,
            ..
        } => {
            r.set(py, "node", *node);
            r.set(py, "index", *index);
            r.set(py, "subindex", *subindex);
        }
        H::Timeout { what, timeout_ms } => {
            r.set(py, "what", what.clone());
            r.set(py, "timeout_ms", *timeout_ms);
        }
        H::Protocol { node, reason } => {
            r.set(py, "node", *node);
            r.set(py, "reason", reason.clone());
        }
        H::InvalidParameter {
            name,
            value,
            reason,
        } => {
            r.class = "HardwareValueError";
            r.parameter(py, name, value.clone(), reason);
        }
        H::Parse { what, message } => {
            r.class = "HardwareValueError";
            r.set(py, "what", what.clone());
            r.set(py, "reason", message.clone());
        }
        _ => {}
    }
    r
}
