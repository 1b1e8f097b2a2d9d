//! CANopen (CiA 301) as a master needs it, plus the device side the simulated nodes use:
//! COB-IDs, NMT, SYNC, heartbeat and EMCY frames here; SDO ([`sdo`]), the object dictionary
//! ([`od`]), PDO mapping ([`pdo`]), the heartbeat consumer ([`heartbeat`]) and the CiA 402
//! drive profile ([`cia402`]) in their modules; Axel's own nodes' objects in [`profile`].
//!
//! May touch: the bus frame type only.

pub mod cia402;
pub mod heartbeat;
pub mod od;
pub mod pdo;
pub mod profile;
pub mod sdo;
pub mod sdo_abort;
pub mod value;

use crate::bus::CanFrame;
use crate::error::{HwError, Result};

/// COB-ID of NMT commands.
pub const NMT_ID: u32 = 0x000;
/// COB-ID of SYNC.
pub const SYNC_ID: u32 = 0x080;
/// EMCY base (`0x80 + node`).
pub const EMCY_BASE: u32 = 0x080;
/// TPDO1..4 bases (`0x180`, `0x280`, `0x380`, `0x480` + node).
pub const TPDO_BASE: [u32; 4] = [0x180, 0x280, 0x380, 0x480];
/// RPDO1..4 bases (`0x200`, `0x300`, `0x400`, `0x500` + node).
pub const RPDO_BASE: [u32; 4] = [0x200, 0x300, 0x400, 0x500];
/// SDO server → client base.
pub const SDO_TX_BASE: u32 = 0x580;
/// SDO client → server base.
pub const SDO_RX_BASE: u32 = 0x600;
/// Heartbeat / boot-up base.
pub const HEARTBEAT_BASE: u32 = 0x700;

/// Checks a node id is 1..=127.
pub fn check_node(node: u8) -> Result<u8> {
    if (1..=127).contains(&node) {
        Ok(node)
    } else {
        Err(HwError::InvalidParameter {
            name: "node id",
            value: node.to_string(),
            reason: "CANopen node ids are 1–127",
        })
    }
}

/// NMT commands (CiA 301 §7.2.8.3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NmtCommand {
    /// Start remote node → operational.
    Start = 0x01,
    /// Stop remote node → stopped.
    Stop = 0x02,
    /// Enter pre-operational.
    PreOperational = 0x80,
    /// Reset node (application).
    ResetNode = 0x81,
    /// Reset communication.
    ResetCommunication = 0x82,
}

impl NmtCommand {
    /// Parses `start`, `stop`, `pre-op`, `reset`, `reset-comm`.
    pub fn parse(s: &str) -> Result<Self> {
        Ok(match s {
            "start" => Self::Start,
            "stop" => Self::Stop,
            "pre-op" | "preop" | "pre-operational" => Self::PreOperational,
            "reset" | "reset-node" => Self::ResetNode,
            "reset-comm" | "reset-communication" => Self::ResetCommunication,
            _ => {
                return Err(HwError::Parse {
                    what: format!("NMT command {s:?}"),
                    message: "expected start, stop, pre-op, reset or reset-comm".into(),
                });
            }
        })
    }

    /// From the command byte.
    pub fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            0x01 => Self::Start,
            0x02 => Self::Stop,
            0x80 => Self::PreOperational,
            0x81 => Self::ResetNode,
            0x82 => Self::ResetCommunication,
            _ => return None,
        })
    }

    /// The NMT frame addressing `node` (0 = all nodes).
    pub fn frame(self, node: u8) -> CanFrame {
        CanFrame::new(NMT_ID, &[self as u8, node]).expect("NMT frame is valid")
    }
}

/// NMT states as heartbeats report them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NmtState {
    /// Boot-up message (0x00).
    BootUp,
    /// Stopped (0x04).
    Stopped,
    /// Operational (0x05).
    Operational,
    /// Pre-operational (0x7F).
    PreOperational,
}

impl NmtState {
    /// The heartbeat byte.
    pub fn byte(self) -> u8 {
        match self {
            Self::BootUp => 0x00,
            Self::Stopped => 0x04,
            Self::Operational => 0x05,
            Self::PreOperational => 0x7F,
        }
    }

    /// From a heartbeat byte (bit 7, the toggle of node guarding, ignored).
    pub fn from_byte(b: u8) -> Option<Self> {
        Some(match b & 0x7F {
            0x00 => Self::BootUp,
            0x04 => Self::Stopped,
            0x05 => Self::Operational,
            0x7F => Self::PreOperational,
            _ => return None,
        })
    }

    /// The heartbeat frame of `node` in this state.
    pub fn heartbeat(self, node: u8) -> CanFrame {
        CanFrame::new(HEARTBEAT_BASE + u32::from(node), &[self.byte()]).expect("valid")
    }
}

/// The SYNC frame (no counter).
pub fn sync_frame() -> CanFrame {
    CanFrame::new(SYNC_ID, &[]).expect("valid")
}

/// An emergency message (CiA 301 §7.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Emcy {
    /// Producer node.
    pub node: u8,
    /// Emergency error code (0x0000 = error reset / no error).
    pub code: u16,
    /// Error register (object 0x1001).
    pub register: u8,
    /// Manufacturer-specific bytes.
    pub manufacturer: [u8; 5],
}

impl Emcy {
    /// The EMCY frame.
    pub fn frame(&self) -> CanFrame {
        let c = self.code.to_le_bytes();
        let m = self.manufacturer;
        CanFrame::new(
            EMCY_BASE + u32::from(self.node),
            &[c[0], c[1], self.register, m[0], m[1], m[2], m[3], m[4]],
        )
        .expect("valid")
    }

    /// Decodes an EMCY frame (COB-ID 0x81..=0xFF, 8 bytes).
    pub fn decode(frame: &CanFrame) -> Option<Self> {
        let id = frame.id();
        if frame.is_extended() || !(0x81..=0xFF).contains(&id) || frame.data().len() != 8 {
            return None;
        }
        let d = frame.data();
        Some(Self {
            node: (id - EMCY_BASE) as u8,
            code: u16::from_le_bytes([d[0], d[1]]),
            register: d[2],
            manufacturer: [d[3], d[4], d[5], d[6], d[7]],
        })
    }

    /// The CiA 301 / 402 class of the error code.
    pub fn meaning(&self) -> &'static str {
        match self.code {
            0x0000 => "error reset or no error",
            0x2310 => "continuous over-current (device output side)",
            0x2300..=0x23FF => "current, device output side",
            0x3210 => "DC link over-voltage",
            0x3220 => "DC link under-voltage",
            0x3000..=0x3FFF => "voltage",
            0x4210 => "excess temperature device",
            0x4000..=0x4FFF => "temperature",
            0x7305 => "incremental sensor 1 fault",
            0x7000..=0x7FFF => "additional modules",
            0x8130 => "life guard error or heartbeat error",
            0x8611 => "following error",
            0x8100..=0x81FF => "communication",
            0x8000..=0x8FFF => "monitoring",
            0xFF00..=0xFFFF => "device specific",
            _ => "generic or unclassified error",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn emcy_round_trip_and_refusals() {
        let e = Emcy {
            node: 3,
            code: 0x2310,
            register: 0x03,
            manufacturer: [1, 2, 3, 4, 5],
        };
        let f = e.frame();
        assert_eq!(f.id(), 0x83);
        assert_eq!(Emcy::decode(&f), Some(e));
        assert_eq!(Emcy::decode(&sync_frame()), None);
        assert_eq!(e.meaning(), "continuous over-current (device output side)");
    }

    #[test]
    fn nmt_frames() {
        assert_eq!(NmtCommand::Start.frame(0).data(), &[1, 0]);
        assert_eq!(NmtCommand::parse("reset").unwrap(), NmtCommand::ResetNode);
        assert!(NmtCommand::parse("go").is_err());
        assert_eq!(NmtState::from_byte(0x85), Some(NmtState::Operational));
        assert_eq!(NmtState::PreOperational.heartbeat(5).to_string(), "705#7F");
        assert!(check_node(0).is_err() && check_node(128).is_err() && check_node(127).is_ok());
    }
}
