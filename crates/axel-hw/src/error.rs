//! The crate's one error type: bus I/O, addresses, CANopen protocol failures (SDO aborts
//! decoded), configuration and recording errors.
//!
//! May touch: std::io, thiserror, the SDO abort-code table.

use crate::canopen::sdo_abort::AbortCode;

/// Everything that can go wrong in axel-hw.
#[derive(Debug, thiserror::Error)]
pub enum HwError {
    /// A bus address that does not parse (`socketcan:can0`, `slcan:/dev/ttyACM0`,
    /// `slcan+tcp://HOST:PORT`, `virtual`).
    #[error("bad bus address {address:?}: {reason}")]
    BadAddress {
        /// The address as given.
        address: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An operating-system I/O error on a bus, port or file.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A frame that cannot exist (too long, bad identifier).
    #[error("invalid CAN frame: {0}")]
    InvalidFrame(String),
    /// The controller is bus-off: nothing can be sent until it recovers.
    #[error("the CAN controller on {bus} is bus-off")]
    BusOff {
        /// The bus.
        bus: String,
    },
    /// A line of the SLCAN (Lawicel) protocol that does not parse.
    #[error("bad SLCAN line {line:?}: {reason}")]
    Slcan {
        /// The line, without its carriage return.
        line: String,
        /// Why it was refused.
        reason: &'static str,
    },
    /// The SDO server answered with an abort.
    #[error("SDO abort from node {node} at {index:#06x}:{subindex}: {code}")]
    SdoAbort {
        /// Server node id.
        node: u8,
        /// Object index.
        index: u16,
        /// Sub-index.
        subindex: u8,
        /// The decoded abort code.
        code: AbortCode,
    },
    /// No answer within the time allowed.
    #[error("timed out after {timeout_ms} ms waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// How long we waited.
        timeout_ms: u64,
    },
    /// A protocol violation by the peer (unexpected command specifier, toggle bit, size).
    #[error("CANopen protocol error with node {node}: {reason}")]
    Protocol {
        /// The peer node id.
        node: u8,
        /// What was wrong.
        reason: String,
    },
    /// A parameter out of range (node id, gain, limit ...).
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value as text.
        value: String,
        /// What is required.
        reason: &'static str,
    },
    /// A configuration or plan file that does not parse.
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was being parsed.
        what: String,
        /// The parser's message.
        message: String,
    },
    /// The dynamics plant refused its input.
    #[error("plant: {0}")]
    Plant(#[from] axel_dyn::DynError),
    /// The MCAP writer or reader failed.
    #[error("MCAP log {path}: {message}")]
    Mcap {
        /// The file.
        path: String,
        /// The library's message.
        message: String,
    },
    /// This build or platform lacks the requested bus.
    #[error("{0} is not available on this platform")]
    Unsupported(&'static str),
}

/// Result with [`HwError`].
pub type Result<T> = std::result::Result<T, HwError>;

impl HwError {
    /// An I/O error with its context.
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Self::Io {
            context: context.into(),
            source,
        }
    }
}
