//! The CAN bus behind one trait, [`CanBus`], and its implementations: the in-process
//! [`virtual_bus`], SLCAN ([`slcan`]) over a serial port or TCP, SocketCAN
//! ([`socketcan_bus`], Linux), and the one address syntax that opens any of them
//! ([`address`]).
//!
//! May touch: std I/O, the socketcan and serialport crates (in their modules only).

pub mod address;
pub mod frame;
pub mod slcan;
pub mod slcan_gateway;
#[cfg(target_os = "linux")]
pub mod socketcan_bus;
pub mod virtual_bus;

use std::time::Duration;

pub use frame::{BusError, BusEvent, CanFrame, Filter};

use crate::error::Result;

/// A CAN interface: send frames, receive frames and error events, filter by identifier.
pub trait CanBus: Send {
    /// Queues one frame for transmission. Fails with [`crate::HwError::BusOff`] while the
    /// controller is bus-off.
    fn send(&mut self, frame: &CanFrame) -> Result<()>;

    /// The next frame or error event, waiting at most `timeout`; `Ok(None)` when none came.
    /// `Duration::ZERO` polls without waiting.
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>>;

    /// Replaces the acceptance filters (an empty list accepts every frame). Error events are
    /// always delivered.
    fn set_filters(&mut self, filters: &[Filter]) -> Result<()>;

    /// A human-readable name of the interface (its address).
    fn name(&self) -> String;
}

impl CanBus for Box<dyn CanBus> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        (**self).send(frame)
    }
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        (**self).receive(timeout)
    }
    fn set_filters(&mut self, filters: &[Filter]) -> Result<()> {
        (**self).set_filters(filters)
    }
    fn name(&self) -> String {
        (**self).name()
    }
}
