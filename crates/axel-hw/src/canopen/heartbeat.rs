//! The heartbeat consumer (CiA 301 §7.2.8.3.2): per monitored node the last heartbeat time
//! and NMT state, and which nodes are overdue.
//!
//! May touch: nothing outside canopen.

use std::collections::BTreeMap;
use std::time::Duration;

use super::{HEARTBEAT_BASE, NmtState};
use crate::bus::CanFrame;

#[derive(Debug, Clone, Copy)]
struct Watch {
    timeout: Duration,
    last: Option<Duration>,
    state: Option<NmtState>,
    lost: bool,
}

/// Monitors heartbeats of the nodes it was told to watch.
#[derive(Debug, Clone, Default)]
pub struct HeartbeatConsumer {
    nodes: BTreeMap<u8, Watch>,
}

/// A change the consumer noticed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeartbeatEvent {
    /// The node sent nothing for longer than its timeout.
    Lost {
        /// The node.
        node: u8,
    },
    /// A boot-up message: the node (re)started.
    BootUp {
        /// The node.
        node: u8,
    },
}

impl HeartbeatConsumer {
    /// Watches `node` with `timeout` (monitoring starts at its first heartbeat, as CiA 301
    /// says, or at `start` if given).
    pub fn watch(&mut self, node: u8, timeout: Duration, start: Option<Duration>) {
        self.nodes.insert(
            node,
            Watch {
                timeout,
                last: start,
                state: None,
                lost: false,
            },
        );
    }

    /// Feeds a frame; returns a boot-up event for boot-up messages of watched nodes.
    pub fn on_frame(&mut self, frame: &CanFrame, now: Duration) -> Option<HeartbeatEvent> {
        let id = frame.id();
        if frame.is_extended()
            || !(HEARTBEAT_BASE + 1..=HEARTBEAT_BASE + 127).contains(&id)
            || frame.data().len() != 1
        {
            return None;
        }
        let node = (id - HEARTBEAT_BASE) as u8;
        let w = self.nodes.get_mut(&node)?;
        let state = NmtState::from_byte(frame.data()[0]);
        w.last = Some(now);
        w.state = state;
        w.lost = false;
        (state == Some(NmtState::BootUp)).then_some(HeartbeatEvent::BootUp { node })
    }

    /// Nodes newly overdue at `now` (each reported once until heard again).
    pub fn check(&mut self, now: Duration) -> Vec<HeartbeatEvent> {
        let mut out = Vec::new();
        for (&node, w) in &mut self.nodes {
            if let Some(last) = w.last
                && !w.lost
                && now.saturating_sub(last) > w.timeout
            {
                w.lost = true;
                out.push(HeartbeatEvent::Lost { node });
            }
        }
        out
    }

    /// The last NMT state heard from `node`.
    pub fn state(&self, node: u8) -> Option<NmtState> {
        self.nodes.get(&node).and_then(|w| w.state)
    }

    /// Whether `node` is currently overdue.
    pub fn is_lost(&self, node: u8) -> bool {
        self.nodes.get(&node).is_some_and(|w| w.lost)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_is_reported_once_and_cleared_by_a_heartbeat() {
        let ms = Duration::from_millis;
        let mut c = HeartbeatConsumer::default();
        c.watch(4, ms(10), None);
        assert!(
            c.check(ms(100)).is_empty(),
            "not monitored before the first heartbeat"
        );
        c.on_frame(&NmtState::Operational.heartbeat(4), ms(100));
        assert!(
            c.check(ms(110)).is_empty(),
            "exactly the timeout is not yet late"
        );
        assert_eq!(c.check(ms(111)), vec![HeartbeatEvent::Lost { node: 4 }]);
        assert!(c.check(ms(200)).is_empty());
        assert!(c.is_lost(4));
        assert_eq!(
            c.on_frame(&NmtState::BootUp.heartbeat(4), ms(201)),
            Some(HeartbeatEvent::BootUp { node: 4 })
        );
        assert!(!c.is_lost(4));
        assert_eq!(
            c.on_frame(&NmtState::Operational.heartbeat(9), ms(201)),
            None,
            "unwatched node"
        );
    }
}
