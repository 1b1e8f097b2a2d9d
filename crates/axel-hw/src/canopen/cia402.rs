//! The CiA 402 drive profile: the power state machine (statusword 0x6041 decoded,
//! controlword 0x6040 commands), its device-side transitions (what a drive does with a
//! controlword), modes of operation (0x6060) and the object indices both sides use.
//!
//! May touch: nothing outside canopen.

/// Controlword.
pub const CONTROLWORD: u16 = 0x6040;
/// Statusword.
pub const STATUSWORD: u16 = 0x6041;
/// Quick stop option code.
pub const QUICK_STOP_OPTION: u16 = 0x605A;
/// Modes of operation.
pub const MODES_OF_OPERATION: u16 = 0x6060;
/// Modes of operation display.
pub const MODES_DISPLAY: u16 = 0x6061;
/// Position actual value.
pub const POSITION_ACTUAL: u16 = 0x6064;
/// Velocity actual value.
pub const VELOCITY_ACTUAL: u16 = 0x606C;
/// Target torque.
pub const TARGET_TORQUE: u16 = 0x6071;
/// Max torque (per mille of rated).
pub const MAX_TORQUE: u16 = 0x6072;
/// Rated torque (mN·m).
pub const RATED_TORQUE: u16 = 0x6076;
/// Torque actual value (per mille of rated).
pub const TORQUE_ACTUAL: u16 = 0x6077;
/// Quick stop deceleration.
pub const QUICK_STOP_DECELERATION: u16 = 0x6085;
/// Target velocity.
pub const TARGET_VELOCITY: u16 = 0x60FF;

/// Modes of operation (0x6060 values) the rover uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Profile velocity (3).
    ProfileVelocity = 3,
    /// Cyclic synchronous velocity (9).
    CyclicVelocity = 9,
    /// Cyclic synchronous torque (10).
    CyclicTorque = 10,
}

impl Mode {
    /// From the 0x6060 value.
    pub fn from_i8(v: i8) -> Option<Self> {
        Some(match v {
            3 => Self::ProfileVelocity,
            9 => Self::CyclicVelocity,
            10 => Self::CyclicTorque,
            _ => return None,
        })
    }
}

/// The power states of the CiA 402 state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum State {
    /// Not ready to switch on.
    NotReadyToSwitchOn,
    /// Switch on disabled.
    SwitchOnDisabled,
    /// Ready to switch on.
    ReadyToSwitchOn,
    /// Switched on.
    SwitchedOn,
    /// Operation enabled.
    OperationEnabled,
    /// Quick stop active.
    QuickStopActive,
    /// Fault reaction active.
    FaultReactionActive,
    /// Fault.
    Fault,
}

impl State {
    /// The state's kebab-case name, as serde writes it (`"operation-enabled"`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NotReadyToSwitchOn => "not-ready-to-switch-on",
            Self::SwitchOnDisabled => "switch-on-disabled",
            Self::ReadyToSwitchOn => "ready-to-switch-on",
            Self::SwitchedOn => "switched-on",
            Self::OperationEnabled => "operation-enabled",
            Self::QuickStopActive => "quick-stop-active",
            Self::FaultReactionActive => "fault-reaction-active",
            Self::Fault => "fault",
        }
    }

    /// Decodes a statusword (bits 0–3, 5, 6; CiA 402 table 30).
    pub fn from_statusword(sw: u16) -> Self {
        match (sw & 0x4F, sw & 0x6F) {
            (0x00, _) => Self::NotReadyToSwitchOn,
            (0x40, _) => Self::SwitchOnDisabled,
            (_, 0x21) => Self::ReadyToSwitchOn,
            (_, 0x23) => Self::SwitchedOn,
            (_, 0x27) => Self::OperationEnabled,
            (_, 0x07) => Self::QuickStopActive,
            (0x0F, _) => Self::FaultReactionActive,
            (0x08, _) => Self::Fault,
            // Undefined patterns: treat as not ready (safe side).
            _ => Self::NotReadyToSwitchOn,
        }
    }

    /// The statusword bits 0–6 of this state (bit 4 voltage enabled set where power is on).
    pub fn statusword_bits(self) -> u16 {
        match self {
            Self::NotReadyToSwitchOn => 0x0000,
            Self::SwitchOnDisabled => 0x0040,
            Self::ReadyToSwitchOn => 0x0021,
            Self::SwitchedOn => 0x0033,
            Self::OperationEnabled => 0x0037,
            Self::QuickStopActive => 0x0017,
            Self::FaultReactionActive => 0x001F,
            Self::Fault => 0x0008,
        }
    }

    /// Whether the drive no longer drives its axis on command (a stop acknowledged): quick
    /// stop active, fault, fault reaction, or any non-enabled state.
    pub fn is_stopped(self) -> bool {
        !matches!(self, Self::OperationEnabled)
    }
}

/// Controlword commands (CiA 402 table 28).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Shutdown: → ready to switch on.
    Shutdown,
    /// Switch on: → switched on.
    SwitchOn,
    /// Enable operation: → operation enabled.
    EnableOperation,
    /// Disable voltage: → switch on disabled.
    DisableVoltage,
    /// Quick stop: → quick stop active.
    QuickStop,
    /// Fault reset (rising edge of bit 7).
    FaultReset,
}

impl Command {
    /// The controlword.
    pub fn controlword(self) -> u16 {
        match self {
            Self::Shutdown => 0x0006,
            Self::SwitchOn => 0x0007,
            Self::EnableOperation => 0x000F,
            Self::DisableVoltage => 0x0000,
            Self::QuickStop => 0x0002,
            Self::FaultReset => 0x0080,
        }
    }

    /// The command that takes a drive from `state` one step towards operation enabled.
    pub fn towards_enabled(state: State) -> Option<Self> {
        match state {
            State::SwitchOnDisabled => Some(Self::Shutdown),
            State::ReadyToSwitchOn => Some(Self::SwitchOn),
            State::SwitchedOn => Some(Self::EnableOperation),
            State::Fault => Some(Self::FaultReset),
            // Quick stop option 6 keeps the drive there: leave through switch on disabled.
            State::QuickStopActive => Some(Self::DisableVoltage),
            _ => None,
        }
    }
}

/// The device side: the next state after `controlword` in `state` (with the previous
/// controlword for the fault-reset edge). Quick stop option code 6 (stay in quick stop
/// active after stopping) is assumed; leaving it needs disable voltage.
pub fn transition(state: State, controlword: u16, previous: u16) -> State {
    let b = |n: u16| controlword & (1 << n) != 0;
    let fault_reset_edge = b(7) && previous & 0x80 == 0;
    match state {
        State::Fault => {
            if fault_reset_edge {
                State::SwitchOnDisabled
            } else {
                State::Fault
            }
        }
        State::FaultReactionActive | State::NotReadyToSwitchOn => state,
        _ if b(7) => state,
        State::SwitchOnDisabled => {
            if b(1) && b(2) && !b(0) {
                State::ReadyToSwitchOn
            } else {
                state
            }
        }
        State::ReadyToSwitchOn | State::SwitchedOn | State::OperationEnabled => {
            let disable_voltage = !b(1);
            let quick_stop = b(1) && !b(2);
            let shutdown = b(1) && b(2) && !b(0);
            let switch_on = b(0) && b(1) && b(2) && !b(3);
            let enable = b(0) && b(1) && b(2) && b(3);
            if disable_voltage {
                State::SwitchOnDisabled
            } else if quick_stop {
                if state == State::OperationEnabled {
                    State::QuickStopActive
                } else {
                    State::SwitchOnDisabled
                }
            } else if shutdown {
                State::ReadyToSwitchOn
            } else if switch_on {
                State::SwitchedOn
            } else if enable && state != State::ReadyToSwitchOn {
                State::OperationEnabled
            } else {
                state
            }
        }
        State::QuickStopActive => {
            if b(1) {
                state
            } else {
                State::SwitchOnDisabled
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_names_are_the_serde_names() {
        for state in [
            State::NotReadyToSwitchOn,
            State::SwitchOnDisabled,
            State::ReadyToSwitchOn,
            State::SwitchedOn,
            State::OperationEnabled,
            State::QuickStopActive,
            State::FaultReactionActive,
            State::Fault,
        ] {
            let name = serde_json::to_value(state).unwrap();
            assert_eq!(name.as_str(), Some(state.as_str()), "{state:?}");
        }
    }

    #[test]
    fn statusword_round_trip() {
        for s in [
            State::NotReadyToSwitchOn,
            State::SwitchOnDisabled,
            State::ReadyToSwitchOn,
            State::SwitchedOn,
            State::OperationEnabled,
            State::QuickStopActive,
            State::FaultReactionActive,
            State::Fault,
        ] {
            assert_eq!(State::from_statusword(s.statusword_bits()), s);
            // Manufacturer bits (8–15) and warning/remote bits do not change the state.
            assert_eq!(
                State::from_statusword(s.statusword_bits() | 0xFF80 | 0x0200),
                s
            );
        }
        // Known statuswords of real drives: 0x0637 enabled with remote and target reached.
        assert_eq!(State::from_statusword(0x0637), State::OperationEnabled);
        assert_eq!(State::from_statusword(0x0250), State::SwitchOnDisabled);
        assert_eq!(State::from_statusword(0x0218), State::Fault);
    }

    #[test]
    fn enable_sequence_quick_stop_and_fault_reset() {
        let mut s = State::SwitchOnDisabled;
        let mut prev = 0;
        let mut steps = 0;
        while let Some(c) = Command::towards_enabled(s) {
            let cw = c.controlword();
            s = transition(s, cw, prev);
            prev = cw;
            steps += 1;
        }
        assert_eq!((s, steps), (State::OperationEnabled, 3));
        s = transition(s, Command::QuickStop.controlword(), prev);
        assert_eq!(s, State::QuickStopActive);
        assert_eq!(
            transition(s, Command::EnableOperation.controlword(), 2),
            State::QuickStopActive
        );
        assert_eq!(
            transition(s, Command::DisableVoltage.controlword(), 2),
            State::SwitchOnDisabled
        );
        assert_eq!(
            transition(State::Fault, 0x0080, 0x0080),
            State::Fault,
            "needs an edge"
        );
        assert_eq!(
            transition(State::Fault, 0x0080, 0x0000),
            State::SwitchOnDisabled
        );
        assert_eq!(
            transition(State::ReadyToSwitchOn, 0x000F, 0x0006),
            State::ReadyToSwitchOn
        );
    }
}
