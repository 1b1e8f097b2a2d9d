//! Progress reports and cancellation for the long computations (synthesis, detection).
//!
//! A caller hands a [`ProgressHook`]: it is called with (units done, units in all) as the
//! work advances, first with (0, total) and, when the work runs to its end, last with
//! (total, total); the values it sees never decrease. Returning [`ControlFlow::Break`] asks
//! the computation to stop: the bands not yet begun are skipped and the call returns
//! [`TerrainError::Cancelled`]. Without a hook nothing is counted, locked or called.
//!
//! May touch: std only (a mutex that orders the reports across rayon's threads).

use std::ops::ControlFlow;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Result, TerrainError};

/// A progress/cancel hook: `(done, total)` in the computation's own units (bands of rows),
/// `ControlFlow::Break(())` to stop it. Called from worker threads, one call at a time.
pub type ProgressHook<'a> = &'a (dyn Fn(usize, usize) -> ControlFlow<()> + Sync);

/// The state behind a hook while one computation runs.
pub(crate) struct Progress<'a> {
    hook: Option<ProgressHook<'a>>,
    total: usize,
    /// Units done; the lock also orders the calls so that `done` is seen increasing.
    done: Mutex<usize>,
    stopped: AtomicBool,
    what: &'static str,
}

impl<'a> Progress<'a> {
    /// A run of `total` units of `what` (named in the error when stopped), reporting to `hook`
    /// (which hears (0, total) at once).
    pub(crate) fn new(hook: Option<ProgressHook<'a>>, total: usize, what: &'static str) -> Self {
        let p = Self {
            hook,
            total,
            done: Mutex::new(0),
            stopped: AtomicBool::new(false),
            what,
        };
        p.advance(0);
        p
    }

    /// No hook: never stops, reports nothing (the tests' runs without a hook).
    #[cfg(test)]
    pub(crate) fn none() -> Self {
        Self::new(None, 0, "")
    }

    /// Counts `units` more as done and tells the hook; a `Break` from it stops the run.
    pub(crate) fn advance(&self, units: usize) {
        let Some(hook) = self.hook else { return };
        // A poisoned lock only means a hook panicked on another thread: keep counting.
        let mut done = self
            .done
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        *done = (*done + units).min(self.total);
        if hook(*done, self.total).is_break() {
            self.stopped.store(true, Ordering::Relaxed);
        }
    }

    /// Whether the hook asked to stop (cheap: one relaxed load).
    pub(crate) fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` once the hook asked to stop.
    pub(crate) fn check(&self) -> Result<()> {
        if self.stopped() {
            Err(TerrainError::Cancelled { what: self.what })
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_in_order_and_stops_on_break() {
        let seen = Mutex::new(Vec::new());
        let hook = |d: usize, t: usize| {
            seen.lock().unwrap().push((d, t));
            if d >= 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let p = Progress::new(Some(&hook), 5, "test");
        assert!(p.check().is_ok());
        p.advance(1);
        assert!(!p.stopped());
        p.advance(1);
        assert!(p.stopped());
        assert!(matches!(
            p.check(),
            Err(TerrainError::Cancelled { what: "test" })
        ));
        p.advance(10); // clamped to the total
        assert_eq!(*seen.lock().unwrap(), vec![(0, 5), (1, 5), (2, 5), (5, 5)]);
        let quiet = Progress::none();
        quiet.advance(3);
        assert!(quiet.check().is_ok());
    }
}
