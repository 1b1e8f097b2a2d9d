//! The simulated rover behind a virtual CAN bus: four CiA 402 drives, the load cell and the
//! DuAxel anchor rover as CANopen devices ([`drive`], [`sensors`], on the [`device`] core),
//! axel-dyn as the plant ([`plant`]), fault injection ([`fault`]), and [`rover::SimRover`],
//! which runs them in simulated time with the real [`crate::master::Master`], or
//! [`devices`], which serves them without a master to an external one in wall-clock time;
//! [`follow`]: the simulated rover as the executor's `RoverIo`, and a plan followed on it;
//! [`mission`]: a planner's mission followed on it, leg after leg.
//!
//! May touch: the virtual bus, canopen, the master, control, the executor (as its
//! `RoverIo`), axel-dyn (through [`plant`]).

pub mod campaign;
pub mod device;
pub mod devices;
pub mod drive;
pub mod fault;
pub mod follow;
pub mod mission;
pub mod plant;
pub mod rover;
pub mod sensors;
pub mod session;
