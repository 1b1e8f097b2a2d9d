//! What the simulated rover reports, as Python sees it: a fault's outcome as a dict (the
//! supervisor's cause by its name, `Cause::as_str`).
//!
//! May touch: axel-hw's fault outcomes, pyo3.

use axel_hw::sim::rover::FaultOutcome;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A fault's outcome as a dict: `kind`, `injected_s`, `cause` (the supervisor's first event
/// after it, or `None`), `detection_ms` and `latency_ms` (to the last drive's quick-stop
/// acknowledgement; `None` before there is one), `trip_s` (when the supervisor tripped on
/// it, master clock; `None` when it did not), `all_drives_stopped`, `already_stopped`.
pub fn outcome_dict<'py>(py: Python<'py>, f: &FaultOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", f.kind.name())?;
    d.set_item("injected_s", f.injected_s)?;
    d.set_item("cause", f.event.map(|e| e.cause.as_str()))?;
    d.set_item("detection_ms", f.detection_ms)?;
    d.set_item("latency_ms", f.latency_ms)?;
    d.set_item("trip_s", f.trip_s)?;
    d.set_item("all_drives_stopped", f.all_drives_stopped)?;
    d.set_item("already_stopped", f.already_stopped)?;
    Ok(d)
}
