//! Real-time scheduling of the control cycle's thread: SCHED_FIFO at a chosen priority, so
//! that the 1 kHz cycle preempts every normally scheduled thread (compilers, loggers, the
//! rest of the machine) instead of waiting for its time slice. Where the OS refuses (no
//! CAP_SYS_NICE, no RLIMIT_RTPRIO, another OS), the thread keeps normal time sharing and the
//! refusal is reported, never hidden: the cycle still runs, with the jitter the OS gives.
//!
//! Entry point: [`schedule_current_thread`] → [`Scheduling`] (what the thread got).
//!
//! May touch: the calling thread's scheduling policy only (through the `thread-priority`
//! crate's pthread calls).

use serde::Serialize;
use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id, thread_schedule_policy_param,
};

use crate::error::{HwError, Result};

/// The highest SCHED_FIFO priority Linux accepts.
pub const MAX_RT_PRIORITY: u8 = 99;

/// How a thread is scheduled.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "policy", rename_all = "snake_case")]
pub enum Scheduling {
    /// SCHED_FIFO at `priority` (1–99).
    Fifo {
        /// The real-time priority.
        priority: u8,
    },
    /// The OS's normal time sharing: asked for (priority 0), or SCHED_FIFO refused
    /// (`refused` says why).
    Normal {
        /// Why SCHED_FIFO was not granted, when it was asked for.
        refused: Option<String>,
    },
}

impl Scheduling {
    /// One line for people: "SCHED_FIFO priority 50", "normal (SCHED_FIFO refused: …)".
    pub fn describe(&self) -> String {
        match self {
            Self::Fifo { priority } => format!("SCHED_FIFO priority {priority}"),
            Self::Normal { refused: None } => "normal time sharing".to_owned(),
            Self::Normal { refused: Some(why) } => {
                format!("normal time sharing (SCHED_FIFO refused: {why})")
            }
        }
    }
}

/// Puts the calling thread on SCHED_FIFO at `priority` (1–99), or leaves it as it is for 0;
/// an error only for a priority above 99. The answer is read back from the OS.
pub fn schedule_current_thread(priority: u8) -> Result<Scheduling> {
    if priority > MAX_RT_PRIORITY {
        return Err(HwError::InvalidParameter {
            name: "rt_priority",
            value: priority.to_string(),
            reason: "a SCHED_FIFO priority is 1..=99 (0: normal scheduling)",
        });
    }
    if priority == 0 {
        return Ok(Scheduling::Normal { refused: None });
    }
    let value = ThreadPriorityValue::try_from(priority).map_err(|e| HwError::InvalidParameter {
        name: "rt_priority",
        value: format!("{priority} ({e})"),
        reason: "a SCHED_FIFO priority is 1..=99 (0: normal scheduling)",
    })?;
    let fifo = ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo);
    let id = thread_native_id();
    if let Err(e) = set_thread_priority_and_policy(id, ThreadPriority::Crossplatform(value), fifo) {
        return Ok(Scheduling::Normal {
            refused: Some(format!("{e:?}")),
        });
    }
    // What the OS now says the thread has.
    Ok(match thread_schedule_policy_param(id) {
        Ok((policy, params)) if policy == fifo => Scheduling::Fifo {
            priority: u8::try_from(params.sched_priority).unwrap_or(priority),
        },
        Ok((policy, _)) => Scheduling::Normal {
            refused: Some(format!("the OS reports {policy:?} after the change")),
        },
        Err(e) => Scheduling::Normal {
            refused: Some(format!("the policy could not be read back: {e:?}")),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_keeps_normal_scheduling_and_above_99_is_refused() {
        assert_eq!(
            schedule_current_thread(0).unwrap(),
            Scheduling::Normal { refused: None }
        );
        assert!(matches!(
            schedule_current_thread(100),
            Err(HwError::InvalidParameter {
                name: "rt_priority",
                ..
            })
        ));
    }

    #[test]
    fn fifo_is_granted_or_its_refusal_reported() {
        // On a thread of its own, so the test runner's threads keep their scheduling.
        let got = std::thread::spawn(|| {
            let asked = schedule_current_thread(10).unwrap();
            // Read back independently of the function under test.
            let (policy, params) = thread_schedule_policy_param(thread_native_id()).unwrap();
            (asked, policy, params.sched_priority)
        })
        .join()
        .unwrap();
        let fifo = ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo);
        match got {
            (Scheduling::Fifo { priority }, policy, p) => {
                assert_eq!((priority, policy, p), (10, fifo, 10));
            }
            (Scheduling::Normal { refused }, policy, _) => {
                assert!(refused.is_some_and(|r| !r.is_empty()));
                assert_ne!(policy, fifo);
            }
        }
    }
}
