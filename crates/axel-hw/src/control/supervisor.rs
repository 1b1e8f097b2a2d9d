//! The safety supervisor, independent of the control loop: it sees raw facts (tension in
//! newtons, EMCYs, drive states, heartbeat losses, bus-off, sensor plausibility, the anchor's
//! capacity and motion, the operator's stop) and trips — once, latched — on the first cause.
//! The master then quick-stops every drive; only an explicit fault reset, with every cause
//! cleared, re-arms it.
//!
//! Limits: tension above the tether rating divided by the safety factor (the thesis kept
//! 5×, §5.3); anchor margin `capacity / tension` below its minimum, or the anchor moving.
//!
//! May touch: nothing outside this module.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::load_cell::Implausible;

/// Why the supervisor stopped the rover.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "cause", rename_all = "kebab-case")]
pub enum Cause {
    /// Tension above rating / safety factor.
    TensionOverLimit {
        /// Measured \[N\].
        tension_n: f64,
        /// Limit \[N\].
        limit_n: f64,
    },
    /// A drive or node sent an EMCY.
    Emcy {
        /// Node.
        node: u8,
        /// Error code.
        code: u16,
    },
    /// A drive reported the fault state.
    DriveFault {
        /// Node.
        node: u8,
    },
    /// A node's heartbeat stopped.
    HeartbeatLost {
        /// Node.
        node: u8,
    },
    /// The master's controller went bus-off.
    BusOff,
    /// The load cell's reading is not plausible.
    SensorImplausible {
        /// Why.
        reason: Implausible,
    },
    /// The anchor's holding margin is too small or it moves.
    AnchorMargin {
        /// Capacity / tension.
        margin: f64,
        /// Anchor displacement since start \[m\].
        displacement_m: f64,
    },
    /// The operator pressed stop.
    OperatorStop,
}

/// The class of a CiA 301 emergency error code (its high byte, or the whole code where CiA 301
/// names it), as the standard's table words it.
#[must_use]
pub fn emcy_class(code: u16) -> &'static str {
    match code {
        0x0000 => "error reset or no error",
        0x8110 => "communication: CAN overrun (objects lost)",
        0x8120 => "communication: CAN in error passive mode",
        0x8130 => "communication: life guard or heartbeat error",
        0x8140 => "communication: recovered from bus off",
        0x8150 => "communication: CAN-ID collision",
        _ => match code >> 8 {
            0x10 => "generic error",
            0x20 => "current",
            0x21 => "current, device input side",
            0x22 => "current inside the device",
            0x23 => "current, device output side",
            0x30 => "voltage",
            0x31 => "mains voltage",
            0x32 => "voltage inside the device",
            0x33 => "output voltage",
            0x40 => "temperature",
            0x41 => "ambient temperature",
            0x42 => "device temperature",
            0x50 => "device hardware",
            0x60 => "device software",
            0x61 => "internal software",
            0x62 => "user software",
            0x63 => "data set",
            0x70 => "additional modules",
            0x80 => "monitoring",
            0x81 => "communication",
            0x82 => "protocol error",
            0x90 => "external error",
            0xF0 => "additional functions",
            0xFF => "device specific",
            _ => "reserved",
        },
    }
}

impl std::fmt::Display for Cause {
    /// In CiA 301 / CiA 402 terms, codes in hex (`EMCY from node 1 (COB-ID 0x081): error
    /// code 0x2310, current, device output side`), not Rust's debug text.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Self::TensionOverLimit { tension_n, limit_n } => write!(
                f,
                "tether tension {tension_n:.1} N over the limit {limit_n:.1} N"
            ),
            Self::Emcy { node, code } => write!(
                f,
                "EMCY from node {node} (COB-ID 0x{:03X}): error code 0x{code:04X}, {}",
                0x80 + u16::from(node),
                emcy_class(code)
            ),
            Self::DriveFault { node } => {
                write!(f, "node {node}'s drive in the CiA 402 state Fault")
            }
            Self::HeartbeatLost { node } => write!(
                f,
                "heartbeat of node {node} lost (heartbeat consumer time exceeded)"
            ),
            Self::BusOff => f.write_str("the master's CAN controller went bus-off"),
            Self::SensorImplausible { reason } => write!(
                f,
                "load cell reading implausible: {}",
                match reason {
                    Implausible::Stuck => "stuck (the same raw value too long)",
                    Implausible::OutOfRange => "out of range",
                }
            ),
            Self::AnchorMargin {
                margin,
                displacement_m,
            } => write!(
                f,
                "anchor holding margin {margin:.3} (capacity / tension), moved {displacement_m:.3} m"
            ),
            Self::OperatorStop => f.write_str("operator stop"),
        }
    }
}

impl Cause {
    /// The cause's kebab-case name, as its serde tag (`"emcy"`, `"heartbeat-lost"`, ...).
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::TensionOverLimit { .. } => "tension-over-limit",
            Self::Emcy { .. } => "emcy",
            Self::DriveFault { .. } => "drive-fault",
            Self::HeartbeatLost { .. } => "heartbeat-lost",
            Self::BusOff => "bus-off",
            Self::SensorImplausible { .. } => "sensor-implausible",
            Self::AnchorMargin { .. } => "anchor-margin",
            Self::OperatorStop => "operator-stop",
        }
    }
}

/// Supervisor limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupervisorParams {
    /// Tether rating \[N\].
    pub rating_n: f64,
    /// Safety factor on the rating.
    pub safety_factor: f64,
    /// Smallest anchor margin (capacity / tension).
    pub anchor_margin_min: f64,
    /// Largest anchor displacement tolerated \[m\].
    pub anchor_displacement_max: f64,
}

impl SupervisorParams {
    /// The tension limit \[N\].
    pub fn tension_limit(&self) -> f64 {
        self.rating_n / self.safety_factor
    }
}

/// A logged supervisor event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// When it was detected (master clock) \[s\].
    pub t_s: f64,
    /// What.
    #[serde(flatten)]
    pub cause: Cause,
}

/// The supervisor.
#[derive(Debug, Clone)]
pub struct Supervisor {
    params: SupervisorParams,
    tripped: Option<Event>,
    log: Vec<Event>,
    /// Where the current trip's events begin in `log`.
    trip_log_start: usize,
    anchor_start: Option<f64>,
}

impl Supervisor {
    /// An armed supervisor.
    pub fn new(params: SupervisorParams) -> Self {
        Self {
            params,
            tripped: None,
            log: Vec::new(),
            trip_log_start: 0,
            anchor_start: None,
        }
    }

    /// The limits.
    pub fn params(&self) -> &SupervisorParams {
        &self.params
    }

    /// Reports a cause at `now`; returns true if this trips the supervisor (first cause).
    pub fn report(&mut self, now: Duration, cause: Cause) -> bool {
        let e = Event {
            t_s: now.as_secs_f64(),
            cause,
        };
        // Log each distinct cause once per trip.
        if self.tripped.is_none() {
            self.trip_log_start = self.log.len();
            self.log.push(e);
            self.tripped = Some(e);
            return true;
        }
        if !self.log[self.trip_log_start..]
            .iter()
            .any(|l| same_kind(&l.cause, &cause))
        {
            self.log.push(e);
        }
        false
    }

    /// The cause a tension reading \[N\] gives, if it is above the limit.
    pub fn tension_cause(&self, tension_n: f64) -> Option<Cause> {
        let limit_n = self.params.tension_limit();
        (tension_n > limit_n).then_some(Cause::TensionOverLimit { tension_n, limit_n })
    }

    /// The cause the anchor's capacity \[N\], the tension \[N\] and its displacement
    /// \[m\] (from the first reading) give, if the margin is too small or it moved.
    pub fn anchor_cause(
        &mut self,
        capacity_n: f64,
        tension_n: f64,
        displacement_m: f64,
    ) -> Option<Cause> {
        let start = *self.anchor_start.get_or_insert(displacement_m);
        let moved = (displacement_m - start).abs();
        let margin = if tension_n > 1.0 {
            capacity_n / tension_n
        } else {
            f64::INFINITY
        };
        (margin < self.params.anchor_margin_min || moved > self.params.anchor_displacement_max)
            .then_some(Cause::AnchorMargin {
                margin,
                displacement_m: moved,
            })
    }

    /// The first cause, if tripped.
    pub fn tripped(&self) -> Option<&Event> {
        self.tripped.as_ref()
    }

    /// Every event logged.
    pub fn log(&self) -> &[Event] {
        &self.log
    }

    /// Re-arms after an explicit fault reset, if `all_clear` (every cause gone).
    pub fn fault_reset(&mut self, all_clear: bool) -> bool {
        if all_clear {
            self.tripped = None;
            self.anchor_start = None;
        }
        all_clear
    }
}

fn same_kind(a: &Cause, b: &Cause) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cause_names_are_the_serde_tags() {
        let causes = [
            Cause::TensionOverLimit {
                tension_n: 900.0,
                limit_n: 800.0,
            },
            Cause::Emcy {
                node: 3,
                code: 0x2310,
            },
            Cause::DriveFault { node: 4 },
            Cause::HeartbeatLost { node: 5 },
            Cause::BusOff,
            Cause::SensorImplausible {
                reason: Implausible::Stuck,
            },
            Cause::AnchorMargin {
                margin: 1.2,
                displacement_m: 0.01,
            },
            Cause::OperatorStop,
        ];
        for cause in causes {
            let tag = serde_json::to_value(cause).unwrap()["cause"].clone();
            assert_eq!(tag.as_str(), Some(cause.as_str()), "{cause:?}");
        }
    }

    fn params() -> SupervisorParams {
        SupervisorParams {
            rating_n: 4448.2,
            safety_factor: 5.0,
            anchor_margin_min: 1.5,
            anchor_displacement_max: 0.01,
        }
    }

    #[test]
    fn trips_once_latches_and_needs_a_clear_reset() {
        let ms = Duration::from_millis;
        let mut s = Supervisor::new(params());
        assert!(s.tension_cause(889.0).is_none());
        assert!(
            s.report(ms(2), s.tension_cause(890.0).unwrap()),
            "4448.2 / 5 = 889.64 N"
        );
        assert!(
            !s.report(ms(3), s.tension_cause(2000.0).unwrap()),
            "latched: no second trip"
        );
        assert!(!s.report(ms(4), Cause::OperatorStop));
        assert_eq!(s.log().len(), 2);
        assert!(matches!(
            s.tripped().unwrap().cause,
            Cause::TensionOverLimit { .. }
        ));
        assert!(!s.fault_reset(false));
        assert!(s.tripped().is_some());
        assert!(s.fault_reset(true));
        assert!(s.tripped().is_none());
        // A second trip logs its own causes once each, whether or not an earlier trip had
        // them: an operator stop trips it, a tension cause follows (logged, as in this
        // trip it is new), and a second tension cause does not.
        assert!(s.report(ms(10), Cause::OperatorStop));
        assert!(!s.report(ms(11), s.tension_cause(900.0).unwrap()));
        assert!(!s.report(ms(12), s.tension_cause(950.0).unwrap()));
        let causes: Vec<&str> = s.log().iter().map(|e| e.cause.as_str()).collect();
        assert_eq!(
            causes,
            [
                "tension-over-limit",
                "operator-stop",
                "operator-stop",
                "tension-over-limit"
            ]
        );
    }

    #[test]
    fn anchor_margin_and_motion() {
        let mut s = Supervisor::new(params());
        assert!(s.anchor_cause(400.0, 200.0, 0.0).is_none());
        assert!(
            s.anchor_cause(290.0, 200.0, 0.0).is_some(),
            "margin 1.45 < 1.5"
        );
        let mut s = Supervisor::new(params());
        assert!(s.anchor_cause(400.0, 200.0, 0.100).is_none());
        assert!(s.anchor_cause(400.0, 200.0, 0.111).is_some(), "moved 11 mm");
    }
}

#[cfg(test)]
mod display_tests {
    use super::Cause;

    #[test]
    fn causes_read_in_cia_301_terms_with_hex_codes() {
        let e = Cause::Emcy {
            node: 1,
            code: 8976,
        };
        assert_eq!(
            e.to_string(),
            "EMCY from node 1 (COB-ID 0x081): error code 0x2310, current, device output side"
        );
        assert!(
            Cause::Emcy {
                node: 3,
                code: 0x8130
            }
            .to_string()
            .contains("0x8130, communication: life guard or heartbeat error")
        );
        assert!(!format!("{}", Cause::BusOff).contains('{'));
    }
}
