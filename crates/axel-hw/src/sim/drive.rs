//! A simulated CiA 402 servo drive (Elmo-like, thesis §6.1): the power state machine on
//! 0x6040/0x6041, modes 0x6060 (profile and cyclic synchronous velocity, cyclic torque),
//! targets 0x60FF/0x6071, actual values, a velocity PI loop with torque limit, quick stop
//! with its deceleration, a holding brake when not enabled, an RPDO watchdog, and faults
//! that raise an EMCY.
//!
//! Units on the bus (the drive's user units): velocity in mrad/s at the output shaft,
//! position in mrad, torque in per mille of the rated torque 0x6076 (mN·m).
//!
//! May touch: its [`DeviceCore`], the CiA 402 definitions.

use std::time::Duration;

use super::device::{DeviceCore, DeviceEvent};
use crate::bus::CanBus;
use crate::canopen::cia402::{self, Mode, State};
use crate::canopen::od::Access;

/// What a drive turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParams {
    /// Rated (and peak) torque at the output \[N·m\].
    pub rated_torque: f64,
    /// Velocity-loop proportional gain \[N·m per rad/s\].
    pub kp: f64,
    /// Velocity-loop integral gain \[N·m per rad\].
    pub ki: f64,
    /// Quick stop deceleration \[rad/s²\].
    pub quick_stop_decel: f64,
    /// Largest target acceleration in velocity modes \[rad/s²\].
    pub accel: f64,
    /// RPDO watchdog: quick stop when no RPDO arrived for this long while enabled.
    pub rpdo_timeout: Duration,
}

/// A simulated drive on the bus.
#[derive(Debug)]
pub struct SimDrive {
    /// CANopen side.
    pub core: DeviceCore,
    params: DriveParams,
    state: State,
    prev_cw: u16,
    integral: f64,
    ramp_velocity: f64,
    last_rpdo: Option<Duration>,
    /// Joint velocity and angle the plant reported last \[rad/s, rad\].
    velocity: f64,
    /// Torque the drive applies now \[N·m\].
    torque: f64,
    last_time: Option<Duration>,
    brake_angle: Option<f64>,
}

/// CiA 402 device type of a servo drive (0x1000).
const DEVICE_TYPE_DRIVE: u32 = 0x0002_0192;

impl SimDrive {
    /// A drive as node `node`, in switch-on disabled, profile velocity mode.
    pub fn new(
        node: u8,
        endpoint: impl CanBus + 'static,
        name: &str,
        params: DriveParams,
        heartbeat_ms: u16,
    ) -> Self {
        let mut core = DeviceCore::new(
            node,
            Box::new(endpoint),
            DEVICE_TYPE_DRIVE,
            name,
            heartbeat_ms,
        );
        let od = &mut core.od;
        od.insert(cia402::CONTROLWORD, 0, Access::Rw, &0u16.to_le_bytes());
        od.insert(
            cia402::STATUSWORD,
            0,
            Access::Ro,
            &State::SwitchOnDisabled.statusword_bits().to_le_bytes(),
        );
        od.insert(
            cia402::QUICK_STOP_OPTION,
            0,
            Access::Rw,
            &6i16.to_le_bytes(),
        );
        od.insert(cia402::MODES_OF_OPERATION, 0, Access::Rw, &[3]);
        od.insert(cia402::MODES_DISPLAY, 0, Access::Ro, &[3]);
        od.insert(cia402::POSITION_ACTUAL, 0, Access::Ro, &0i32.to_le_bytes());
        od.insert(cia402::VELOCITY_ACTUAL, 0, Access::Ro, &0i32.to_le_bytes());
        od.insert(cia402::TARGET_TORQUE, 0, Access::Rw, &0i16.to_le_bytes());
        od.insert(cia402::MAX_TORQUE, 0, Access::Rw, &1000u16.to_le_bytes());
        od.insert(
            cia402::RATED_TORQUE,
            0,
            Access::Ro,
            &((params.rated_torque * 1000.0) as u32).to_le_bytes(),
        );
        od.insert(cia402::TORQUE_ACTUAL, 0, Access::Ro, &0i16.to_le_bytes());
        od.insert(
            cia402::QUICK_STOP_DECELERATION,
            0,
            Access::Rw,
            &((params.quick_stop_decel * 1000.0) as u32).to_le_bytes(),
        );
        od.insert(cia402::TARGET_VELOCITY, 0, Access::Rw, &0i32.to_le_bytes());
        Self {
            core,
            params,
            state: State::SwitchOnDisabled,
            prev_cw: 0,
            integral: 0.0,
            ramp_velocity: 0.0,
            last_rpdo: None,
            velocity: 0.0,
            torque: 0.0,
            last_time: None,
            brake_angle: None,
        }
    }

    /// The power state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The torque the drive applies to its joint \[N·m\].
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// The commanded velocity after ramps and quick stop \[rad/s\] (what the loop tracks).
    pub fn velocity_command(&self) -> f64 {
        self.ramp_velocity
    }

    /// The mode of operation.
    pub fn mode(&self) -> Option<Mode> {
        Mode::from_i8(
            self.core
                .od
                .get(cia402::MODES_OF_OPERATION, 0)
                .map_or(0, |v| v[0] as i8),
        )
    }

    fn set_state(&mut self, s: State) {
        if s != self.state {
            self.state = s;
            if s == State::OperationEnabled {
                self.integral = 0.0;
                self.ramp_velocity = self.velocity;
            }
        }
        let sw = s.statusword_bits() | 0x0200; // bit 9: remote.
        self.core.od.set(cia402::STATUSWORD, 0, &sw.to_le_bytes());
    }

    /// Raises a drive fault (over-current, …): fault state and an EMCY with `code`.
    pub fn fault(&mut self, code: u16) {
        self.set_state(State::Fault);
        self.core.emcy(code, 0x01 | 0x02);
        self.core.send_tpdos(false);
    }

    /// Handles the bus: controlword writes drive the state machine; statusword changes go
    /// out at once by event-driven TPDO.
    pub fn poll(&mut self, now: Duration) {
        let events = self.core.poll(now);
        let mut sync = false;
        for e in events {
            match e {
                DeviceEvent::Written(cia402::CONTROLWORD, 0) => {
                    self.last_rpdo = Some(now);
                    let cw = self.core.od.get_u32(cia402::CONTROLWORD, 0).unwrap_or(0) as u16;
                    let next = cia402::transition(self.state, cw, self.prev_cw);
                    self.prev_cw = cw;
                    if self.state == State::Fault && next != State::Fault {
                        self.core.emcy(0x0000, 0);
                    }
                    self.set_state(next);
                }
                DeviceEvent::Written(cia402::MODES_OF_OPERATION, 0) => {
                    let m = self
                        .core
                        .od
                        .get(cia402::MODES_OF_OPERATION, 0)
                        .map_or(3, |v| v[0]);
                    self.core.od.set(cia402::MODES_DISPLAY, 0, &[m]);
                }
                DeviceEvent::Sync => sync = true,
                DeviceEvent::Written(..) => {}
            }
        }
        if self.state == State::OperationEnabled
            && self
                .last_rpdo
                .is_some_and(|t| now.saturating_sub(t) > self.params.rpdo_timeout)
        {
            // Communication lost: the drive stops by itself and says why (0x8130).
            self.set_state(State::QuickStopActive);
            self.core.emcy(0x8130, 0x11);
        }
        self.core.send_tpdos(sync);
    }

    /// The drive's control at `now` for joint velocity `velocity` \[rad/s\] and angle
    /// `angle` \[rad\]; returns the torque to apply \[N·m\]. `external_torque` is the load
    /// torque the drive sees (reported as torque actual for the spool).
    pub fn control(
        &mut self,
        now: Duration,
        velocity: f64,
        angle: f64,
        external_torque: Option<f64>,
    ) -> f64 {
        let dt = self
            .last_time
            .map_or(0.0, |t| now.saturating_sub(t).as_secs_f64());
        self.last_time = Some(now);
        self.velocity = velocity;
        let od = &self.core.od;
        let max_torque = self.params.rated_torque
            * f64::from(od.get_u32(cia402::MAX_TORQUE, 0).unwrap_or(1000) as u16)
            / 1000.0;
        let target_v =
            f64::from(od.get_u32(cia402::TARGET_VELOCITY, 0).unwrap_or(0) as i32) / 1000.0;
        let target_t = f64::from(od.get_u32(cia402::TARGET_TORQUE, 0).unwrap_or(0) as u16 as i16)
            / 1000.0
            * self.params.rated_torque;
        if matches!(self.state, State::OperationEnabled | State::QuickStopActive) {
            self.brake_angle = None;
        }
        let torque = match self.state {
            State::OperationEnabled | State::QuickStopActive => {
                let quick = self.state == State::QuickStopActive;
                if !quick && self.mode() == Some(Mode::CyclicTorque) {
                    target_t
                } else {
                    let (goal, a) = if quick {
                        (0.0, self.params.quick_stop_decel)
                    } else {
                        (target_v, self.params.accel)
                    };
                    let step = a * dt;
                    self.ramp_velocity += (goal - self.ramp_velocity).clamp(-step, step);
                    let err = self.ramp_velocity - velocity;
                    let unclamped =
                        self.params.kp * err + self.params.ki * (self.integral + err * dt);
                    if unclamped.abs() < max_torque {
                        self.integral += err * dt;
                    }
                    unclamped
                }
            }
            // Not enabled: the holding brake, a stiff hold of the angle where it engaged
            // (the velocity loop's gains on the angle error, so it is as stable as the loop).
            _ => {
                self.ramp_velocity = 0.0;
                let engaged = *self.brake_angle.get_or_insert(angle);
                -self.params.kp * velocity - self.params.ki * (angle - engaged)
            }
        };
        self.torque = torque.clamp(-max_torque, max_torque);
        let shown = external_torque.unwrap_or(self.torque);
        let od = &mut self.core.od;
        od.set(
            cia402::VELOCITY_ACTUAL,
            0,
            &((velocity * 1000.0).round() as i32).to_le_bytes(),
        );
        od.set(
            cia402::POSITION_ACTUAL,
            0,
            &((angle * 1000.0).round() as i32).to_le_bytes(),
        );
        let per_mille = (shown / self.params.rated_torque * 1000.0)
            .round()
            .clamp(-32768.0, 32767.0) as i16;
        od.set(cia402::TORQUE_ACTUAL, 0, &per_mille.to_le_bytes());
        self.torque
    }
}
