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
    /// The supervisor stopped the rover before it was ready: a cause present at start-up (an
    /// anchor that cannot hold the rover on this slope, a tension over the limit).
    #[error("the supervisor stopped {what}: {reason}")]
    SupervisorStop {
        /// What it stopped (the start-up).
        what: String,
        /// The cause, when, and the supervisor's limit it broke.
        reason: String,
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

/// The value of one field of an [`HwError`], as [`HwError::fields`] lists it.
#[derive(Debug, Clone, Copy)]
pub enum FieldValue<'a> {
    /// A node id, object index, code or duration.
    Uint(u64),
    /// A text (an address, a reason, a file).
    Text(&'a str),
    /// The operating system's error.
    Io(&'a std::io::Error),
    /// The axel-dyn error of the plant.
    Dyn(&'a axel_dyn::DynError),
}

impl HwError {
    /// The variant's name (`"SdoAbort"`): what the bindings show as `kind`.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::BadAddress { .. } => "BadAddress",
            Self::Io { .. } => "Io",
            Self::InvalidFrame(_) => "InvalidFrame",
            Self::BusOff { .. } => "BusOff",
            Self::Slcan { .. } => "Slcan",
            Self::SdoAbort { .. } => "SdoAbort",
            Self::Timeout { .. } => "Timeout",
            Self::Protocol { .. } => "Protocol",
            Self::InvalidParameter { .. } => "InvalidParameter",
            Self::Parse { .. } => "Parse",
            Self::SupervisorStop { .. } => "SupervisorStop",
            Self::Plant(_) => "Plant",
            Self::Mcap { .. } => "Mcap",
            Self::Unsupported(_) => "Unsupported",
        }
    }

    /// Every field of the variant as (name, value), in declaration order, named as the
    /// bindings show them: the subject is `what` (`context`, the bus of `Unsupported`), the
    /// cause `reason` (`message`, the text of `InvalidFrame`); `SdoAbort`'s `code` is the
    /// CiA 301 abort code; the OS error of `Io` is `source`, the plant's error `cause`.
    #[must_use]
    pub fn fields(&self) -> Vec<(&'static str, FieldValue<'_>)> {
        use FieldValue::{Text, Uint};
        match self {
            Self::BadAddress { address, reason } => {
                vec![("address", Text(address)), ("reason", Text(reason))]
            }
            Self::Io { context, source } => {
                vec![("what", Text(context)), ("source", FieldValue::Io(source))]
            }
            Self::InvalidFrame(reason) => vec![("reason", Text(reason))],
            Self::BusOff { bus } => vec![("bus", Text(bus))],
            Self::Slcan { line, reason } => vec![("line", Text(line)), ("reason", Text(reason))],
            Self::SdoAbort {
                node,
                index,
                subindex,
                code,
            } => vec![
                ("node", Uint(u64::from(*node))),
                ("index", Uint(u64::from(*index))),
                ("subindex", Uint(u64::from(*subindex))),
                ("code", Uint(u64::from(code.0))),
            ],
            Self::Timeout { what, timeout_ms } => {
                vec![("what", Text(what)), ("timeout_ms", Uint(*timeout_ms))]
            }
            Self::Protocol { node, reason } => {
                vec![("node", Uint(u64::from(*node))), ("reason", Text(reason))]
            }
            Self::InvalidParameter {
                name,
                value,
                reason,
            } => vec![
                ("name", Text(name)),
                ("value", Text(value)),
                ("reason", Text(reason)),
            ],
            Self::Parse { what, message } => vec![("what", Text(what)), ("reason", Text(message))],
            Self::SupervisorStop { what, reason } => {
                vec![("what", Text(what)), ("reason", Text(reason))]
            }
            Self::Plant(e) => vec![("cause", FieldValue::Dyn(e))],
            Self::Mcap { path, message } => vec![("path", Text(path)), ("reason", Text(message))],
            Self::Unsupported(what) => vec![("what", Text(what))],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{AbortCode, FieldValue, HwError as H};

    /// Checks `e`'s kind against its derived `Debug` (the variant's name comes first) and
    /// that its fields are `names`, each value the variant's own (found in its `Debug`).
    fn check(e: &H, names: &[&str]) {
        let debug = format!("{e:?}");
        let rest = debug
            .strip_prefix(e.kind())
            .unwrap_or_else(|| panic!("{debug}"));
        assert!(rest.starts_with([' ', '(']), "{debug}");
        let fields = e.fields();
        let got: Vec<&str> = fields.iter().map(|f| f.0).collect();
        assert_eq!(got, names, "{debug}");
        for (name, value) in fields {
            let text = match value {
                FieldValue::Uint(n) => n.to_string(),
                FieldValue::Text(s) => format!("{s:?}"),
                FieldValue::Io(io) => format!("{:?}", io.kind()),
                FieldValue::Dyn(inner) => format!("{inner:?}"),
            };
            assert!(debug.contains(&text), "{name} = {text} is not in {debug}");
        }
    }

    #[test]
    fn every_variant_lists_its_kind_and_all_its_fields() {
        let samples: Vec<(H, &[&str])> = vec![
            (
                H::BadAddress {
                    address: "tcp:can0".to_owned(),
                    reason: "unknown scheme".to_owned(),
                },
                &["address", "reason"],
            ),
            (
                H::io("opening can0", std::io::ErrorKind::NotFound.into()),
                &["what", "source"],
            ),
            (H::InvalidFrame("9 data bytes".to_owned()), &["reason"]),
            (
                H::BusOff {
                    bus: "can1".to_owned(),
                },
                &["bus"],
            ),
            (
                H::Slcan {
                    line: "t12".to_owned(),
                    reason: "too short",
                },
                &["line", "reason"],
            ),
            (
                H::SdoAbort {
                    node: 3,
                    index: 0x6040,
                    subindex: 2,
                    code: AbortCode::TOGGLE,
                },
                &["node", "index", "subindex", "code"],
            ),
            (
                H::Timeout {
                    what: "SDO upload".to_owned(),
                    timeout_ms: 250,
                },
                &["what", "timeout_ms"],
            ),
            (
                H::Protocol {
                    node: 7,
                    reason: "toggle bit".to_owned(),
                },
                &["node", "reason"],
            ),
            (
                H::InvalidParameter {
                    name: "node_id",
                    value: "200".to_owned(),
                    reason: "1..=127",
                },
                &["name", "value", "reason"],
            ),
            (
                H::Parse {
                    what: "fault spec".to_owned(),
                    message: "unknown leg".to_owned(),
                },
                &["what", "reason"],
            ),
            (
                H::SupervisorStop {
                    what: "the start-up".to_owned(),
                    reason: "operator stop at 0.050 s".to_owned(),
                },
                &["what", "reason"],
            ),
            (
                H::Plant(axel_dyn::DynError::Cancelled { time_s: 2.5 }),
                &["cause"],
            ),
            (
                H::Mcap {
                    path: "/logs/run.mcap".to_owned(),
                    message: "bad magic".to_owned(),
                },
                &["path", "reason"],
            ),
            (H::Unsupported("socketcan"), &["what"]),
        ];
        let mut kinds = std::collections::BTreeSet::new();
        for (e, names) in &samples {
            check(e, names);
            kinds.insert(e.kind());
        }
        assert_eq!(kinds.len(), 14, "one sample per variant: {kinds:?}");
    }
}
