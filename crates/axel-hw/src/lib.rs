//! Axel's hardware layer (thesis §6.1–6.3, §7.1): the CAN bus behind one trait (SocketCAN,
//! SLCAN, an in-process virtual bus), the CANopen master and CiA 402 drives, the tether
//! load cell, the closed tension loop the thesis left as future work, a safety supervisor
//! independent of it, simulated devices on the bus with axel-dyn as the plant, and MCAP
//! telemetry.
//!
//! Entry points:
//! - [`bus`]: [`bus::CanBus`], [`bus::virtual_bus::VirtualBus`], [`bus::slcan::SlcanBus`],
//!   `bus::socketcan_bus::SocketCanBus` (Linux), [`bus::address::BusAddress`].
//! - [`canopen`]: NMT, SYNC, EMCY, heartbeat consumer, SDO client and server, PDO mapping,
//!   CiA 402.
//! - [`control`]: load-cell calibration and plausibility, the tension loop, the supervisor.
//! - [`sim`]: simulated drives, load cell and anchor rover on a virtual bus around
//!   axel-dyn's simulator, run by the same master ([`master`]) that drives hardware.
//! - [`executor`]: a plan followed on any [`executor::RoverIo`] — the simulated rover
//!   (`sim::follow`) or the master on a real bus ([`realtime::BusRover`], pose by wheel
//!   odometry).
//! - [`mcap_log`]: the one MCAP writer (hardware telemetry and `axel simulate`).
//! - [`realtime`]: the master on a real bus in wall-clock time (`axel hw run`, with a plan
//!   `run_plan_hardware`); [`scheduling`]: SCHED_FIFO for its cycle thread.
//!
//! May depend on: axel-dyn, axel-plan (the executor reads a `Plan`), socketcan, serialport,
//! mcap, serde, serde_json, toml, thiserror, fastrand, thread-priority.

pub mod bus;
pub mod canopen;
mod error;

pub use error::{FieldValue, HwError, Result};
pub mod config;
pub mod control;
pub mod executor;
pub mod master;
mod mcap_file;
pub mod mcap_log;
pub mod realtime;
pub mod scheduling;
pub mod sim;
