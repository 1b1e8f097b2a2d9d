//! SocketCAN (Linux) through the `socketcan` crate: one CAN FD raw socket per bus, which
//! carries classic and FD frames, with kernel acceptance filters and error frames enabled.
//!
//! May touch: the socketcan crate, libc constants of the CAN error classes.

use std::io::ErrorKind;
use std::time::Duration;

use socketcan::{
    CanAnyFrame, CanDataFrame, CanErrorFrame, CanFdFrame, CanFdSocket, CanFilter, CanRemoteFrame,
    EmbeddedFrame, ExtendedId, Id, Socket, SocketOptions, StandardId, id::FdFlags,
};

use super::CanBus;
use super::frame::{BusError, BusEvent, CanFrame, Filter};
use crate::error::{HwError, Result};

// Linux <linux/can/error.h>.
const CAN_ERR_CRTL: u32 = 0x0000_0004;
const CAN_ERR_PROT: u32 = 0x0000_0008;
const CAN_ERR_BUSOFF: u32 = 0x0000_0040;
const CAN_ERR_BUSERROR: u32 = 0x0000_0080;
const CAN_ERR_RESTARTED: u32 = 0x0000_0100;
const CAN_ERR_MASK: u32 = 0x1FFF_FFFF;
const CAN_EFF_FLAG: u32 = 0x8000_0000;
const CAN_ERR_CRTL_PASSIVE: u8 = 0x10 | 0x20;
const CAN_ERR_CRTL_WARNING: u8 = 0x04 | 0x08;

/// A SocketCAN interface (`socketcan:can0`, `socketcan:vcan0`).
pub struct SocketCanBus {
    socket: CanFdSocket,
    iface: String,
}

impl std::fmt::Debug for SocketCanBus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SocketCanBus")
            .field("iface", &self.iface)
            .finish_non_exhaustive()
    }
}

impl SocketCanBus {
    /// Opens `iface` with FD frames and every error class enabled.
    pub fn open(iface: &str) -> Result<Self> {
        let ctx = |what: &str| format!("{what} on SocketCAN interface {iface}");
        let socket = CanFdSocket::open(iface).map_err(|e| HwError::io(ctx("opening"), e))?;
        socket
            .set_error_filter_accept_all()
            .map_err(|e| HwError::io(ctx("enabling error frames"), e))?;
        Ok(Self {
            socket,
            iface: iface.to_owned(),
        })
    }

    /// Writes an error frame with the given error-class bits and data (for tests on vcan,
    /// which forwards them like any frame).
    pub fn send_error_frame(&mut self, class_bits: u32, data: &[u8]) -> Result<()> {
        let f = CanErrorFrame::new_error(class_bits, data)
            .map_err(|e| HwError::InvalidFrame(format!("error frame: {e}")))?;
        self.socket
            .write_frame(&f)
            .map_err(|e| HwError::io(format!("writing an error frame to {}", self.iface), e))
    }
}

fn to_id(frame: &CanFrame) -> Result<Id> {
    let bad = || HwError::InvalidFrame(format!("identifier {:#x}", frame.id()));
    Ok(if frame.is_extended() {
        Id::Extended(ExtendedId::new(frame.id()).ok_or_else(bad)?)
    } else {
        Id::Standard(StandardId::new(frame.id() as u16).ok_or_else(bad)?)
    })
}

fn from_id(id: Id) -> (u32, bool) {
    match id {
        Id::Standard(s) => (u32::from(s.as_raw()), false),
        Id::Extended(e) => (e.as_raw(), true),
    }
}

/// Decodes a SocketCAN error frame's class bits and data into our event.
pub fn decode_error(bits: u32, data: &[u8]) -> BusError {
    let d1 = data.get(1).copied().unwrap_or(0);
    if bits & CAN_ERR_BUSOFF != 0 {
        BusError::BusOff
    } else if bits & CAN_ERR_RESTARTED != 0 {
        BusError::Restarted
    } else if bits & CAN_ERR_CRTL != 0 && d1 & CAN_ERR_CRTL_PASSIVE != 0 {
        BusError::ErrorPassive
    } else if bits & CAN_ERR_CRTL != 0 && d1 & CAN_ERR_CRTL_WARNING != 0 {
        BusError::ErrorWarning
    } else if bits & (CAN_ERR_PROT | CAN_ERR_BUSERROR) != 0 {
        BusError::Protocol
    } else {
        BusError::Other(bits)
    }
}

impl CanBus for SocketCanBus {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        let id = to_id(frame)?;
        let bad = |e: &dyn std::fmt::Display| HwError::InvalidFrame(format!("{frame}: {e}"));
        let any: CanAnyFrame = if frame.is_fd() {
            let flags = if frame.is_brs() {
                FdFlags::BRS
            } else {
                FdFlags::empty()
            };
            CanFdFrame::with_flags(id, frame.data(), flags)
                .ok_or_else(|| bad(&"FD frame"))?
                .into()
        } else if frame.is_remote() {
            CanRemoteFrame::new_remote(id, frame.len())
                .ok_or_else(|| bad(&"remote frame"))?
                .into()
        } else {
            CanDataFrame::new(id, frame.data())
                .ok_or_else(|| bad(&"data frame"))?
                .into()
        };
        match self.socket.write_frame(&any) {
            Ok(()) => Ok(()),
            Err(e) if e.raw_os_error() == Some(libc_enetdown()) => {
                Err(HwError::BusOff { bus: self.name() })
            }
            Err(e) => Err(HwError::io(format!("writing {frame} to {}", self.iface), e)),
        }
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        let read = if timeout.is_zero() {
            self.socket
                .set_nonblocking(true)
                .and_then(|()| self.socket.read_frame())
                .inspect(|_| {})
        } else {
            let _ = self.socket.set_nonblocking(false);
            self.socket.read_frame_timeout(timeout)
        };
        let _ = self.socket.set_nonblocking(false);
        let frame = match read {
            Ok(f) => f,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return Ok(None);
            }
            Err(e) => return Err(HwError::io(format!("reading from {}", self.iface), e)),
        };
        let event = match frame {
            CanAnyFrame::Normal(f) => {
                let (id, ext) = from_id(f.id());
                let data = f.data();
                BusEvent::Frame(if ext {
                    CanFrame::new_extended(id, data)?
                } else {
                    CanFrame::new(id, data)?
                })
            }
            CanAnyFrame::Remote(f) => {
                let (id, ext) = from_id(f.id());
                BusEvent::Frame(CanFrame::new_remote(id, ext, f.dlc())?)
            }
            CanAnyFrame::Fd(f) => {
                let (id, ext) = from_id(f.id());
                BusEvent::Frame(CanFrame::new_fd(id, ext, f.data(), f.is_brs())?)
            }
            CanAnyFrame::Error(f) => BusEvent::Error(decode_error(f.error_bits(), f.data())),
        };
        Ok(Some(event))
    }

    fn set_filters(&mut self, filters: &[Filter]) -> Result<()> {
        let kernel: Vec<CanFilter> = if filters.is_empty() {
            vec![CanFilter::new(0, 0)]
        } else {
            filters
                .iter()
                .map(|f| {
                    if f.extended {
                        CanFilter::new(f.id | CAN_EFF_FLAG, f.mask | CAN_EFF_FLAG)
                    } else {
                        // Match the EFF flag too, so standard filters refuse extended frames.
                        CanFilter::new(f.id, (f.mask & 0x7FF) | CAN_EFF_FLAG)
                    }
                })
                .collect()
        };
        let _ = CAN_ERR_MASK;
        self.socket
            .set_filters(&kernel)
            .map_err(|e| HwError::io(format!("setting filters on {}", self.iface), e))
    }

    fn name(&self) -> String {
        format!("socketcan:{}", self.iface)
    }
}

/// `ENETDOWN`, what a bus-off interface returns on write.
const fn libc_enetdown() -> i32 {
    100
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_classes_decode() {
        assert_eq!(decode_error(CAN_ERR_BUSOFF, &[0; 8]), BusError::BusOff);
        assert_eq!(
            decode_error(CAN_ERR_RESTARTED, &[0; 8]),
            BusError::Restarted
        );
        assert_eq!(
            decode_error(CAN_ERR_CRTL, &[0, 0x20, 0, 0, 0, 0, 0, 0]),
            BusError::ErrorPassive
        );
        assert_eq!(
            decode_error(CAN_ERR_CRTL, &[0, 0x08, 0, 0, 0, 0, 0, 0]),
            BusError::ErrorWarning
        );
        assert_eq!(decode_error(CAN_ERR_PROT, &[0; 8]), BusError::Protocol);
    }

    #[test]
    fn opening_a_missing_interface_names_it() {
        let err = SocketCanBus::open("axelnope0").unwrap_err().to_string();
        assert!(err.contains("axelnope0"), "{err}");
    }
}
