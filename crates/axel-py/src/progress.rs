//! Long calls from Python: run the job on another thread (its own, or one of rayon's pool for
//! the crates' parallel work) with the GIL released, report its progress to a Python
//! callback, and honour Ctrl-C.
//!
//! [`run`] is the one way a binding runs a long crate call (synthesis, detection, planning,
//! simulation); [`On`] says on which thread. The calling thread waits for the job with the
//! GIL released, wakes on every progress event (when there is a callback) or every 50 ms,
//! calls the user's `progress=` callback (or the text bar of `axel._progress` for
//! `progress=True`) and checks for signals: on Ctrl-C it raises `KeyboardInterrupt` at once
//! and tells the job through [`Sink::cancelled`] (or the hook [`Sink::hook`] hands a crate):
//! a job with a hook stops (synthesis, detection, simulation), one without finishes on its
//! thread, its result unused.
//! May touch: rayon's pool, std channels, pyo3.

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

/// Where a job runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum On {
    /// A thread of its own: for a long serial job (a simulation, following a plan), which
    /// would hold one of rayon's threads for its whole run.
    OwnThread,
    /// A thread of rayon's pool: for a job made of the crates' parallel loops (synthesis,
    /// detection, planning). Its loops then run on that thread and the pool's others,
    /// instead of each being handed from a thread outside the pool to the pool and waited
    /// for. With one planner thread, as on a Dask worker, every loop of a plan was such a
    /// hand-over; on a machine whose every core was busy, each woken thread could wait for a
    /// core while its own went idle (two planning processes on 2 cores: 0.55-0.73 s each for
    /// 32 plans, 0.42-0.59 s of it on a core; in the pool, 0.34-0.41 s, all of it on a core).
    Pool,
}

/// Runs `job` on its own thread or rayon's (`on`), the GIL released; `job` gets a [`Sink`]
/// for its progress. Returns its result, or raises what the callback raised, or
/// `KeyboardInterrupt`.
pub fn run<R, F>(py: Python<'_>, progress: Option<&Py<PyAny>>, on: On, job: F) -> PyResult<R>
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
    // A panic drops `tx` without a result, and the wait reports it (on the pool it must not
    // reach rayon's handler, which aborts the process).
    let body = move || {
        if let Ok(out) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(&sink))) {
            let _ = tx.send(Msg::Done(out));
        }
    };
    match on {
        On::Pool => rayon::spawn(body),
        On::OwnThread => {
            std::thread::Builder::new()
                .name("axel-job".into())
                .spawn(body)
                .map_err(|e| {
                    pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}"))
                })?;
        }
    }
    let waited = wait(py, progress, rx);
    if waited.is_err() {
        cancelled.store(true, Ordering::Relaxed);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_that_panics_is_an_error_on_either_thread_and_the_next_job_runs() {
        Python::initialize();
        Python::attach(|py| {
            for on in [On::Pool, On::OwnThread] {
                let failed: PyResult<u32> = run(py, None, on, |_| panic!("a job that panics"));
                let err = failed.expect_err("a panic is an error");
                assert!(err.to_string().contains("panicked"), "{on:?}: {err}");
                // The process (and rayon's pool) lives on.
                assert_eq!(run(py, None, on, |_| 7).expect("a job"), 7);
            }
        });
    }
}
