//! Fault injection for the simulated rover: the kinds of the CLI's `--fault KIND@SECONDS`
//! and their parser.
//!
//! May touch: nothing outside this module.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{HwError, Result};

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// The load-cell node falls silent (its transmitter fails).
    HeartbeatLoss,
    /// The master's CAN controller goes bus-off for a few milliseconds.
    BusOff,
    /// A drive faults (over-current) and sends an EMCY.
    Emcy,
    /// The load cell's reading freezes.
    SensorStuck,
    /// The measured tension jumps by 1.5 kN for 50 ms (a snag).
    TensionSpike,
    /// The DuAxel anchor rover starts to slip down its slope.
    AnchorSlip,
}

/// Every kind, in CLI order.
pub const ALL_KINDS: [FaultKind; 6] = [
    FaultKind::HeartbeatLoss,
    FaultKind::BusOff,
    FaultKind::Emcy,
    FaultKind::SensorStuck,
    FaultKind::TensionSpike,
    FaultKind::AnchorSlip,
];

impl FaultKind {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::HeartbeatLoss => "heartbeat-loss",
            Self::BusOff => "bus-off",
            Self::Emcy => "emcy",
            Self::SensorStuck => "sensor-stuck",
            Self::TensionSpike => "tension-spike",
            Self::AnchorSlip => "anchor-slip",
        }
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A fault and when it strikes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultSpec {
    /// What.
    pub kind: FaultKind,
    /// When \[s\] of simulated time.
    pub at_s: f64,
}

impl FromStr for FaultSpec {
    type Err = HwError;

    fn from_str(s: &str) -> Result<Self> {
        let bad = |message: String| HwError::Parse {
            what: format!("fault {s:?}"),
            message,
        };
        let (kind, at) = s
            .split_once('@')
            .ok_or_else(|| bad("expected KIND@SECONDS, e.g. emcy@2.5".into()))?;
        let kind = ALL_KINDS
            .into_iter()
            .find(|k| k.name() == kind)
            .ok_or_else(|| {
                bad(format!(
                    "unknown kind {kind:?}; one of {}",
                    ALL_KINDS.map(FaultKind::name).join(", ")
                ))
            })?;
        let at_s: f64 = at
            .parse()
            .map_err(|_| bad(format!("{at:?} is not a number of seconds")))?;
        if !(at_s.is_finite() && at_s >= 0.0) {
            return Err(bad(format!("{at_s} s: must be ≥ 0")));
        }
        Ok(Self { kind, at_s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_kind_and_refuses_nonsense() {
        for k in ALL_KINDS {
            let f: FaultSpec = format!("{k}@1.5").parse().unwrap();
            assert_eq!(f, FaultSpec { kind: k, at_s: 1.5 });
        }
        for bad in ["emcy", "emcy@", "emcy@-1", "emcy@nan", "fire@1", "@1"] {
            let e = bad.parse::<FaultSpec>().unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
