//! The one bus address syntax of the CLI, the config file and Python:
//! `socketcan:IFACE`, `slcan:/dev/PATH`, `slcan+tcp://HOST:PORT`, `virtual`
//! (an optional `@BITRATE` suffix on slcan addresses, default 1 Mbit/s).
//!
//! May touch: the bus implementations' constructors.

use std::fmt;
use std::str::FromStr;

use super::CanBus;
use super::slcan::{SlcanBus, bitrate_command};
use crate::error::{HwError, Result};

/// Default nominal bit rate of SLCAN adapters (Axel 2's drives run 1 Mbit/s).
pub const DEFAULT_BITRATE: u32 = 1_000_000;

/// A parsed bus address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BusAddress {
    /// A SocketCAN interface name.
    SocketCan(String),
    /// An SLCAN adapter on a serial device.
    SlcanSerial {
        /// Device path.
        path: String,
        /// Nominal bit rate.
        bitrate: u32,
    },
    /// An SLCAN adapter (or gateway) over TCP.
    SlcanTcp {
        /// `HOST:PORT`.
        host_port: String,
        /// Nominal bit rate.
        bitrate: u32,
    },
    /// The in-process virtual bus (the simulated rover).
    Virtual,
}

fn split_bitrate(address: &str, rest: &str) -> Result<(String, u32)> {
    match rest.rsplit_once('@') {
        Some((head, rate)) => {
            let bitrate: u32 = rate.parse().map_err(|_| HwError::BadAddress {
                address: address.to_owned(),
                reason: format!("bit rate {rate:?} is not a number"),
            })?;
            bitrate_command(bitrate).map_err(|_| HwError::BadAddress {
                address: address.to_owned(),
                reason: format!("SLCAN has no bit rate {bitrate}"),
            })?;
            Ok((head.to_owned(), bitrate))
        }
        None => Ok((rest.to_owned(), DEFAULT_BITRATE)),
    }
}

impl FromStr for BusAddress {
    type Err = HwError;

    fn from_str(address: &str) -> Result<Self> {
        let bad = |reason: &str| HwError::BadAddress {
            address: address.to_owned(),
            reason: reason.to_owned(),
        };
        if address == "virtual" {
            return Ok(Self::Virtual);
        }
        if let Some(iface) = address.strip_prefix("socketcan:") {
            let valid = !iface.is_empty()
                && iface.len() < 16
                && iface
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.');
            return if valid {
                Ok(Self::SocketCan(iface.to_owned()))
            } else {
                Err(bad(
                    "an interface name is 1–15 characters of [A-Za-z0-9_.-]",
                ))
            };
        }
        if let Some(rest) = address.strip_prefix("slcan+tcp://") {
            let (host_port, bitrate) = split_bitrate(address, rest)?;
            let Some((host, port)) = host_port.rsplit_once(':') else {
                return Err(bad("expected slcan+tcp://HOST:PORT"));
            };
            if host.is_empty() || port.parse::<u16>().is_err() {
                return Err(bad("expected slcan+tcp://HOST:PORT with a port 0–65535"));
            }
            return Ok(Self::SlcanTcp { host_port, bitrate });
        }
        if let Some(rest) = address.strip_prefix("slcan:") {
            let (path, bitrate) = split_bitrate(address, rest)?;
            if path.is_empty() {
                return Err(bad("expected slcan:/dev/DEVICE"));
            }
            return Ok(Self::SlcanSerial { path, bitrate });
        }
        Err(bad(
            "expected socketcan:IFACE, slcan:/dev/DEVICE, slcan+tcp://HOST:PORT or virtual",
        ))
    }
}

impl fmt::Display for BusAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rate = |b: u32| {
            if b == DEFAULT_BITRATE {
                String::new()
            } else {
                format!("@{b}")
            }
        };
        match self {
            Self::SocketCan(i) => write!(f, "socketcan:{i}"),
            Self::SlcanSerial { path, bitrate } => write!(f, "slcan:{path}{}", rate(*bitrate)),
            Self::SlcanTcp { host_port, bitrate } => {
                write!(f, "slcan+tcp://{host_port}{}", rate(*bitrate))
            }
            Self::Virtual => write!(f, "virtual"),
        }
    }
}

impl BusAddress {
    /// Opens a hardware bus. `virtual` has no meaning outside a simulation (the simulated
    /// rover owns its bus), so it is refused here with that reason.
    pub fn open(&self) -> Result<Box<dyn CanBus>> {
        match self {
            #[cfg(target_os = "linux")]
            Self::SocketCan(iface) => {
                Ok(Box::new(super::socketcan_bus::SocketCanBus::open(iface)?))
            }
            #[cfg(not(target_os = "linux"))]
            Self::SocketCan(_) => Err(HwError::Unsupported("SocketCAN")),
            Self::SlcanSerial { path, bitrate } => {
                Ok(Box::new(SlcanBus::open_serial(path, *bitrate)?))
            }
            Self::SlcanTcp { host_port, bitrate } => {
                Ok(Box::new(SlcanBus::connect_tcp(host_port, *bitrate)?))
            }
            Self::Virtual => Err(HwError::BadAddress {
                address: "virtual".into(),
                reason: "the virtual bus exists only inside `axel hw sim` (or SimRover); \
                         serve it with --serve-slcan to reach it from outside"
                    .into(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn examples_parse() {
        assert_eq!(
            "virtual".parse::<BusAddress>().unwrap(),
            BusAddress::Virtual
        );
        assert_eq!(
            "socketcan:can0".parse::<BusAddress>().unwrap(),
            BusAddress::SocketCan("can0".into())
        );
        assert_eq!(
            "slcan:/dev/ttyACM0".parse::<BusAddress>().unwrap(),
            BusAddress::SlcanSerial {
                path: "/dev/ttyACM0".into(),
                bitrate: 1_000_000
            }
        );
        assert_eq!(
            "slcan+tcp://127.0.0.1:2000@500000"
                .parse::<BusAddress>()
                .unwrap(),
            BusAddress::SlcanTcp {
                host_port: "127.0.0.1:2000".into(),
                bitrate: 500_000
            }
        );
        for bad in [
            "",
            "can0",
            "socketcan:",
            "slcan:",
            "slcan+tcp://host",
            "slcan+tcp://h:99999",
            "slcan:/dev/x@123",
            "socketcan:a/b",
            "Virtual",
        ] {
            let err = bad.parse::<BusAddress>().unwrap_err().to_string();
            assert!(err.contains(&format!("{bad:?}")), "{err}");
        }
    }

    proptest! {
        #[test]
        fn display_parses_back(iface in "[a-z][a-z0-9]{0,10}", port in 0u16..,
                               rate in proptest::sample::select(vec![125_000u32, 500_000, 1_000_000])) {
            for a in [BusAddress::SocketCan(iface.clone()),
                      BusAddress::SlcanSerial { path: format!("/dev/{iface}"), bitrate: rate },
                      BusAddress::SlcanTcp { host_port: format!("{iface}:{port}"), bitrate: rate }] {
                prop_assert_eq!(a.to_string().parse::<BusAddress>().unwrap(), a);
            }
        }

        #[test]
        fn never_panics(s in ".{0,40}") {
            let _ = s.parse::<BusAddress>();
        }
    }
}
