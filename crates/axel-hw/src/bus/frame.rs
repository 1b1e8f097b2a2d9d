//! CAN frames (classic and FD, standard and extended identifiers, remote) and bus error
//! events, independent of any bus implementation.
//!
//! May touch: nothing outside this module.

use std::fmt;

use crate::error::{HwError, Result};

/// Largest standard (11-bit) identifier.
pub const MAX_STANDARD_ID: u32 = 0x7FF;
/// Largest extended (29-bit) identifier.
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;
/// Valid CAN FD payload lengths (the DLC table of ISO 11898-1).
pub const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// One CAN data or remote frame.
// The four flags are the frame format's own bits (IDE, RTR, FDF, BRS).
#[allow(clippy::struct_excessive_bools)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct CanFrame {
    id: u32,
    extended: bool,
    remote: bool,
    fd: bool,
    brs: bool,
    len: u8,
    data: [u8; 64],
}

impl CanFrame {
    /// A classic data frame with a standard id (≤ 0x7FF) and up to 8 bytes.
    pub fn new(id: u32, data: &[u8]) -> Result<Self> {
        Self::build(id, false, false, false, false, data, data.len())
    }

    /// A classic data frame with an extended (29-bit) id.
    pub fn new_extended(id: u32, data: &[u8]) -> Result<Self> {
        Self::build(id, true, false, false, false, data, data.len())
    }

    /// A remote (RTR) frame asking for `len` bytes.
    pub fn new_remote(id: u32, extended: bool, len: usize) -> Result<Self> {
        Self::build(id, extended, true, false, false, &[], len)
    }

    /// A CAN FD frame (payload length one of [`FD_LENGTHS`]), with or without bit-rate switch.
    pub fn new_fd(id: u32, extended: bool, data: &[u8], brs: bool) -> Result<Self> {
        Self::build(id, extended, false, true, brs, data, data.len())
    }

    #[allow(clippy::fn_params_excessive_bools)]
    fn build(
        id: u32,
        extended: bool,
        remote: bool,
        fd: bool,
        brs: bool,
        data: &[u8],
        len: usize,
    ) -> Result<Self> {
        let max_id = if extended {
            MAX_EXTENDED_ID
        } else {
            MAX_STANDARD_ID
        };
        if id > max_id {
            return Err(HwError::InvalidFrame(format!(
                "identifier {id:#x} exceeds {max_id:#x} for a {} frame",
                if extended { "extended" } else { "standard" }
            )));
        }
        if fd {
            if !FD_LENGTHS.contains(&len) {
                return Err(HwError::InvalidFrame(format!(
                    "{len} bytes is not a CAN FD length (0–8, 12, 16, 20, 24, 32, 48, 64)"
                )));
            }
        } else if len > 8 {
            return Err(HwError::InvalidFrame(format!(
                "{len} bytes in a classic CAN frame (at most 8)"
            )));
        }
        let mut buf = [0u8; 64];
        buf[..data.len()].copy_from_slice(data);
        Ok(Self {
            id,
            extended,
            remote,
            fd,
            brs,
            len: len as u8,
            data: buf,
        })
    }

    /// The identifier (11 or 29 bits).
    pub fn id(&self) -> u32 {
        self.id
    }
    /// Whether the identifier is extended (29-bit).
    pub fn is_extended(&self) -> bool {
        self.extended
    }
    /// Whether this is a remote-transmission request.
    pub fn is_remote(&self) -> bool {
        self.remote
    }
    /// Whether this is a CAN FD frame.
    pub fn is_fd(&self) -> bool {
        self.fd
    }
    /// CAN FD bit-rate switch.
    pub fn is_brs(&self) -> bool {
        self.brs
    }
    /// The payload (empty for remote frames).
    pub fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..self.len as usize]
        }
    }
    /// The data length (for remote frames: the requested length).
    pub fn len(&self) -> usize {
        self.len as usize
    }
    /// Whether the payload is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Bits on the wire of a classic frame with worst-case stuffing (for bus-load figures).
    pub fn classic_bits_worst_case(&self) -> usize {
        let header = if self.extended { 54 } else { 34 };
        let payload = 8 * self.data().len();
        let stuffed = header + payload;
        stuffed + (stuffed - 1) / 4 + 13
    }
}

impl fmt::Debug for CanFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self}")
    }
}

impl fmt::Display for CanFrame {
    /// candump style: `123#DEADBEEF`, `12345678#00`, `123#R2`, `123##1DEAD` (FD, flags 1 = BRS).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.extended {
            write!(f, "{:08X}#", self.id)?;
        } else {
            write!(f, "{:03X}#", self.id)?;
        }
        if self.remote {
            return write!(f, "R{}", self.len);
        }
        if self.fd {
            write!(f, "#{}", u8::from(self.brs))?;
        }
        for b in self.data() {
            write!(f, "{b:02X}")?;
        }
        Ok(())
    }
}

/// The state changes and errors a CAN controller reports besides frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BusError {
    /// The controller went bus-off (transmit error counter > 255): it neither sends nor
    /// receives until restarted.
    BusOff,
    /// Error-passive (an error counter > 127).
    ErrorPassive,
    /// Error warning (an error counter > 96).
    ErrorWarning,
    /// The controller restarted after bus-off and is error-active again.
    Restarted,
    /// A bit, stuff, form, CRC or acknowledgement error on the wire.
    Protocol,
    /// Another error class reported by the controller (raw SocketCAN error-class bits).
    Other(u32),
}

/// What a receive returns: a frame or an error event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BusEvent {
    /// A data or remote frame.
    Frame(CanFrame),
    /// An error frame / controller state change.
    Error(BusError),
}

/// An acceptance filter as SocketCAN has them: a frame passes if `frame.id & mask == id & mask`
/// and its id format (standard or extended) is the filter's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Filter {
    /// Identifier to match.
    pub id: u32,
    /// Bits of the identifier that must match.
    pub mask: u32,
    /// Whether the filter is for extended identifiers.
    pub extended: bool,
}

impl Filter {
    /// A filter for exactly one standard id.
    pub fn exact(id: u32) -> Self {
        Self {
            id,
            mask: MAX_STANDARD_ID,
            extended: false,
        }
    }

    /// Whether `frame` passes this filter.
    pub fn matches(&self, frame: &CanFrame) -> bool {
        frame.is_extended() == self.extended && (frame.id() & self.mask) == (self.id & self.mask)
    }
}

/// Whether a frame passes a filter list (an empty list passes everything).
pub fn passes(filters: &[Filter], frame: &CanFrame) -> bool {
    filters.is_empty() || filters.iter().any(|f| f.matches(frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_enforced() {
        assert!(CanFrame::new(0x800, &[]).is_err());
        assert!(CanFrame::new(0x7FF, &[0; 8]).is_ok());
        assert!(CanFrame::new(0x7FF, &[0; 9]).is_err());
        assert!(CanFrame::new_extended(0x2000_0000, &[]).is_err());
        assert!(CanFrame::new_fd(1, false, &[0; 12], true).is_ok());
        assert!(CanFrame::new_fd(1, false, &[0; 13], true).is_err());
    }

    #[test]
    fn display_is_candump_style() {
        let f = CanFrame::new(0x123, &[0xDE, 0xAD]).unwrap();
        assert_eq!(f.to_string(), "123#DEAD");
        let f = CanFrame::new_fd(0x1234, true, &[1; 12], true).unwrap();
        assert_eq!(f.to_string(), "00001234##1010101010101010101010101");
        assert_eq!(
            CanFrame::new_remote(0x701, false, 1).unwrap().to_string(),
            "701#R1"
        );
    }

    #[test]
    fn filters_mask() {
        let f = Filter {
            id: 0x580,
            mask: 0x780,
            extended: false,
        };
        assert!(f.matches(&CanFrame::new(0x585, &[]).unwrap()));
        assert!(!f.matches(&CanFrame::new(0x605, &[]).unwrap()));
        assert!(!f.matches(&CanFrame::new_extended(0x585, &[]).unwrap()));
        assert!(passes(&[], &CanFrame::new(1, &[]).unwrap()));
    }
}
