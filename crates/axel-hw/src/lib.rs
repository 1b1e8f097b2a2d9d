//! Axel's hardware layer: the CAN bus (SocketCAN and an in-process virtual bus behind one
//! trait), CANopen / CiA 402 drives, the tether load-cell node, tension control, the safety
//! supervisor, the plan executor, a simulated rover plant behind the bus and MCAP recording.
//!
//! Nothing is implemented yet: no issue has specified this layer so far, and this crate
//! deliberately exports nothing rather than pretend.
//!
//! May depend on: axel-dyn, axel-plan, socketcan, mcap.
