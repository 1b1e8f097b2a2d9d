//! Long calls from Python: run the job on its own thread with the GIL released, report its
//! progress to a Python callback, and honour Ctrl-C.
//!
//! [`run`] is the one way a binding runs a long crate call (synthesis, detection, planning,
//! simulation). The calling thread waits for the job with the GIL released, wakes on every
//! progress event (when there is a callback) or every 50 ms, calls the user's `progress=` callback (or the text bar of
//! `axel._progress` for `progress=True`) and checks for signals: on Ctrl-C it raises
//! `KeyboardInterrupt` at once and tells the job through [`Sink::cancelled`] (or the hook
//! [`Sink::hook`] hands a crate): a job with a hook stops (synthesis, detection, simulation),
//! one without finishes on its thread, its result unused.
//! May touch: std threads and channels, pyo3.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyBool;

/// One progress report: the stage's name, and the units done of the total where known.
#[derive(Debug, Clone, Copy)]
pub struct Event {
    /// What the job is doing (`"region"`, `"sleeve"`, `"paths"`, `"done"` ...).
    pub stage: &'static str,
    /// Units done so far.
    pub done: usize,
    /// Units in all, when known.
    pub total: Option<usize>,
}

/// Where a job sends its progress events, and learns that the caller stopped waiting.
pub struct Sink {
    send: Box<dyn Fn(Event) + Send + Sync>,
    cancelled: Arc<AtomicBool>,
}

impl Sink {
    /// Reports one event (ignored once the caller stopped listening).
    pub fn send(&self, stage: &'static str, done: usize, total: Option<usize>) {
        (self.send)(Event { stage, done, total });
    }

    /// Whether the caller stopped waiting (Ctrl-C, or its callback raised): a job that can
    /// stop early should.
    pub fn cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// A crate's progress/cancel hook (`(done, total) -> ControlFlow`, called from its worker
    /// threads) that reports `stage` events and asks the crate to stop once the caller did.
    pub fn hook(&self, stage: &'static str) -> impl Fn(usize, usize) -> ControlFlow<()> + Sync {
        move |done, total| {
            self.send(stage, done, Some(total));
            if self.cancelled() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        }
    }
}

/// What the job's thread sends back: progress, then its result.
enum Msg<R> {
    Progress(Event),
    Done(R),
}

/// The Python side of `progress=`: `None`/`False`, a callable, or `True` for a text bar.
pub fn callback(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Option<Py<PyAny>>> {
    let Some(p) = progress else { return Ok(None) };
    if p.is_none() {
        return Ok(None);
    }
    if let Ok(flag) = p.cast::<PyBool>() {
        if !flag.is_true() {
            return Ok(None);
        }
        let bar = py
            .import("axel._progress")?
            .getattr("Bar")?
            .call1((what,))?;
        return Ok(Some(bar.unbind()));
    }
    if !p.is_callable() {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "progress must be None, a bool, or a callable taking (stage, done, total)",
        ));
    }
    Ok(Some(p.clone().unbind()))
}

/// Runs `job` on its own thread, the GIL released; `job` gets a [`Sink`] for its progress.
/// Returns its result, or raises what the callback raised, or `KeyboardInterrupt`.
pub fn run<R, F>(py: Python<'_>, progress: Option<&Py<PyAny>>, job: F) -> PyResult<R>
where
    R: Send + 'static,
    F: FnOnce(&Sink) -> R + Send + 'static,
{
    let (tx, rx) = mpsc::channel::<Msg<R>>();
    let progress_tx = tx.clone();
    let cancelled = Arc::new(AtomicBool::new(false));
    // With nobody listening, events are dropped on the job's thread: the waiting thread then
    // wakes only for the result and every 50 ms for signals, not for each event (taking the
    // GIL back each time, beside a Dask worker's own threads).
    let listening = progress.is_some();
    let sink = Sink {
        send: Box::new(move |e| {
            if listening {
                let _ = progress_tx.send(Msg::Progress(e));
            }
        }),
        cancelled: Arc::clone(&cancelled),
    };
    let worker = std::thread::Builder::new()
        .name("axel-job".into())
        .spawn(move || {
            let out = job(&sink);
            let _ = tx.send(Msg::Done(out));
        })
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}"))
        })?;
    let waited = wait(py, progress, rx);
    if waited.is_err() {
        cancelled.store(true, Ordering::Relaxed);
    } else {
        let _ = worker.join();
    }
    waited
}

/// Waits for the job's result, passing its progress to `progress` and checking for signals.
fn wait<R: Send>(
    py: Python<'_>,
    progress: Option<&Py<PyAny>>,
    rx: mpsc::Receiver<Msg<R>>,
) -> PyResult<R> {
    let mut rx = rx;
    loop {
        // The receiver travels into the GIL-free wait and back (it is Send, not Sync).
        let (back, msg) = py.detach(move || {
            let msg = rx.recv_timeout(Duration::from_millis(50));
            (rx, msg)
        });
        rx = back;
        match msg {
            Ok(Msg::Progress(e)) => {
                if let Some(cb) = progress {
                    cb.call1(py, (e.stage, e.done, e.total))?;
                }
            }
            Ok(Msg::Done(out)) => return Ok(out),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "the job's thread ended without a result (it panicked)",
                ));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        py.check_signals()?;
    }
}
