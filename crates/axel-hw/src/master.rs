//! The rover's CANopen master: configures the nodes by SDO (PDO mapping, modes, heartbeat
//! times), starts them by NMT, runs the cycle (SYNC, RPDOs with controlword and targets),
//! decodes what comes back (statuswords, velocities, load cell, anchor, EMCY, heartbeats,
//! bus errors), runs the tension loop and feeds the supervisor. When the supervisor trips it
//! quick-stops every drive at once and records each drive's acknowledgement.
//!
//! The same code drives hardware (any [`CanBus`]) and the simulated rover.
//!
//! May touch: the bus trait, canopen, control, config.

use std::time::Duration;

use serde::Serialize;

use crate::bus::{BusError, BusEvent, CanBus, CanFrame};
use crate::canopen::cia402::{self, Command, Mode, State};
use crate::canopen::heartbeat::{HeartbeatConsumer, HeartbeatEvent};
use crate::canopen::pdo::{Direction, PdoMapping};
use crate::canopen::profile::{ANCHOR_CAPACITY, ANCHOR_DISPLACEMENT, LOAD_CELL_RAW};
use crate::canopen::sdo::{self, Transport};
use crate::canopen::{Emcy, NmtCommand, NmtState, sync_frame};
use crate::config::RoverConfig;
use crate::control::load_cell::{Implausible, LowPass, Plausibility};
use crate::control::supervisor::{Cause, Event, Supervisor};
use crate::control::tension_loop::TensionLoop;
use crate::error::Result;

/// The largest down-slope speed, either way, a session may command \[m/s\] (`axel hw run`'s
/// `--speed`, the simulated rover's [`crate::sim::rover::SimOptions::drive_speed`]).
pub const DRIVE_SPEED_MAX_M_S: f64 = 1.0;

/// Checks a commanded down-slope speed `v` \[m/s\], named `name`: finite, within
/// ±[`DRIVE_SPEED_MAX_M_S`].
pub fn check_drive_speed(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v.abs() <= DRIVE_SPEED_MAX_M_S {
        Ok(())
    } else {
        Err(crate::HwError::InvalidParameter {
            name,
            value: v.to_string(),
            reason: "must be finite and within ±1 m/s",
        })
    }
}

/// Drive roles in order.
pub const DRIVE_NAMES: [&str; 4] = ["wheel_left", "wheel_right", "caster", "spool"];

/// What the master knows of one drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriveView {
    /// Node id.
    pub node: u8,
    /// Power state from the last statusword.
    pub state: State,
    /// Velocity actual \[rad/s\].
    pub velocity: f64,
    /// Torque actual \[per mille of rated\].
    pub torque_per_mille: i16,
    /// Target velocity sent last \[rad/s\].
    pub target: f64,
    /// When the drive acknowledged the last quick stop (master clock) \[s\].
    pub stop_ack_s: Option<f64>,
}

/// One trip of the supervisor as the master handled it: its first cause, when every drive
/// had acknowledged the quick stop, and when a fault reset re-armed the supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trip {
    /// The first cause, and when it was detected (master clock).
    pub event: Event,
    /// When the last drive acknowledged this trip's quick stop (master clock) \[s\], once
    /// every drive has.
    pub all_stopped_s: Option<f64>,
    /// When a fault reset re-armed the supervisor after it (master clock) \[s\].
    pub reset_s: Option<f64>,
}

/// A frame the master sent or received, for the recorder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRecord {
    /// Master clock.
    pub t: Duration,
    /// True if received.
    pub rx: bool,
    /// The frame.
    pub frame: CanFrame,
}

/// The master.
#[derive(Debug)]
pub struct Master {
    cfg: RoverConfig,
    heartbeat: HeartbeatConsumer,
    /// Drives: wheel left, wheel right, caster, spool.
    pub drives: [DriveView; 4],
    filter: LowPass,
    plausibility: Plausibility,
    /// Last raw load-cell counts.
    pub raw_counts: Option<i32>,
    /// Calibrated tension \[N\].
    pub tension_n: f64,
    /// Filtered tension \[N\].
    pub tension_filtered_n: f64,
    /// Anchor capacity \[N\] and displacement \[m\].
    pub anchor: Option<(f64, f64)>,
    /// The supervisor.
    pub supervisor: Supervisor,
    tension_loop: TensionLoop,
    /// Commanded rover speed along the tether, down-slope positive \[m/s\].
    pub drive_speed: f64,
    /// Commanded half difference of the wheels' rim speeds \[m/s\]: the left wheel runs at
    /// `drive_speed + steer_speed`, the right at `drive_speed − steer_speed` (differential
    /// steering; zero drives straight).
    pub steer_speed: f64,
    /// Tension set-point \[N\].
    pub setpoint_n: f64,
    /// The tether's direction in the slope plane relative to the caster arm's (tip →
    /// immediate anchor, counter-clockwise from the arm's heading) \[rad\]; 0 is straight
    /// on along the arm. It turns the feed-forward: the arm's tip moves along the tether by
    /// the rover's backing `v cos b` and by its swing `−L α̇ sin b` when turning. The
    /// executor sets it from the plan's anchor and the rover's pose.
    pub tether_bearing_rad: f64,
    /// Spool rate command \[m/s\].
    pub spool_rate: f64,
    bus_off: bool,
    enable: bool,
    trip_time: Option<Duration>,
    trips: Vec<Trip>,
    /// The last load-cell sample's plausibility verdict.
    load_cell_implausible: Option<Implausible>,
    record: Option<Vec<FrameRecord>>,
    last_cycle: Option<Duration>,
    /// EMCYs received.
    pub emcys: Vec<Emcy>,
    /// Whether the wheel drives' position actual is mapped ([`Master::map_wheel_positions`]).
    wheel_positions: bool,
    /// The wheel drives' last position actual (left, right) \[rad\], when mapped.
    pub wheel_angles_rad: [Option<f64>; 2],
}

impl Master {
    /// A master for `cfg`; `record` keeps every frame for the recorder.
    pub fn new(cfg: RoverConfig, record: bool) -> Self {
        let dt = cfg.cycle_ms * 1e-3;
        let drives = cfg.nodes.drives().map(|node| DriveView {
            node,
            state: State::NotReadyToSwitchOn,
            velocity: 0.0,
            torque_per_mille: 0,
            target: 0.0,
            stop_ack_s: None,
        });
        Self {
            heartbeat: HeartbeatConsumer::default(),
            drives,
            filter: LowPass::new(cfg.load_cell.filter_tau_s, dt),
            plausibility: Plausibility::new(cfg.load_cell.stuck_samples, cfg.load_cell.range_n),
            raw_counts: None,
            tension_n: 0.0,
            tension_filtered_n: 0.0,
            anchor: None,
            supervisor: Supervisor::new(cfg.supervisor),
            tension_loop: TensionLoop::new(cfg.tension.loop_params),
            drive_speed: 0.0,
            steer_speed: 0.0,
            setpoint_n: cfg.tension.setpoint_n,
            tether_bearing_rad: 0.0,
            spool_rate: 0.0,
            bus_off: false,
            enable: false,
            trip_time: None,
            trips: Vec::new(),
            load_cell_implausible: None,
            record: record.then(Vec::new),
            last_cycle: None,
            emcys: Vec::new(),
            wheel_positions: false,
            wheel_angles_rad: [None; 2],
            cfg,
        }
    }

    /// Maps the two wheel drives' position actual (0x6064) into their TPDO3, sent every
    /// SYNC, for wheel odometry (two more frames a cycle); call before
    /// [`Master::configure`]. What following a plan on a real bus needs: the rover has no
    /// other sense of where it is.
    pub fn map_wheel_positions(&mut self) {
        self.wheel_positions = true;
    }

    /// The configuration.
    pub fn config(&self) -> &RoverConfig {
        &self.cfg
    }

    /// The PDO layout the master configures: per drive RPDO1 = controlword + target velocity
    /// (applied on arrival), TPDO1 = statusword (sent on change, so a quick stop is
    /// acknowledged at once), TPDO2 = velocity + torque actual (every SYNC), and with
    /// [`Master::map_wheel_positions`] the wheels' TPDO3 = position actual (every SYNC);
    /// load cell TPDO1 = raw counts; anchor TPDO1 = displacement + capacity (every SYNC).
    pub fn pdo_layout(&self) -> Vec<(u8, PdoMapping)> {
        let mut v = Vec::new();
        if self.wheel_positions {
            for node in [self.cfg.nodes.wheel_left, self.cfg.nodes.wheel_right] {
                v.push((
                    node,
                    PdoMapping {
                        direction: Direction::Transmit,
                        number: 2,
                        transmission: 1,
                        entries: vec![(cia402::POSITION_ACTUAL, 0, 32)],
                    },
                ));
            }
        }
        for node in self.cfg.nodes.drives() {
            v.push((
                node,
                PdoMapping {
                    direction: Direction::Receive,
                    number: 0,
                    transmission: 255,
                    entries: vec![
                        (cia402::CONTROLWORD, 0, 16),
                        (cia402::TARGET_VELOCITY, 0, 32),
                    ],
                },
            ));
            v.push((
                node,
                PdoMapping {
                    direction: Direction::Transmit,
                    number: 0,
                    transmission: 255,
                    entries: vec![(cia402::STATUSWORD, 0, 16)],
                },
            ));
            v.push((
                node,
                PdoMapping {
                    direction: Direction::Transmit,
                    number: 1,
                    transmission: 1,
                    entries: vec![
                        (cia402::VELOCITY_ACTUAL, 0, 32),
                        (cia402::TORQUE_ACTUAL, 0, 16),
                    ],
                },
            ));
        }
        v.push((
            self.cfg.nodes.load_cell,
            PdoMapping {
                direction: Direction::Transmit,
                number: 0,
                transmission: 1,
                entries: vec![(LOAD_CELL_RAW.0, LOAD_CELL_RAW.1, 32)],
            },
        ));
        if let Some(a) = self.cfg.nodes.anchor {
            v.push((
                a,
                PdoMapping {
                    direction: Direction::Transmit,
                    number: 0,
                    transmission: 1,
                    entries: vec![
                        (ANCHOR_DISPLACEMENT.0, ANCHOR_DISPLACEMENT.1, 32),
                        (ANCHOR_CAPACITY.0, ANCHOR_CAPACITY.1, 32),
                    ],
                },
            ));
        }
        v
    }

    fn all_nodes(&self) -> Vec<u8> {
        let mut n = self.cfg.nodes.drives().to_vec();
        n.push(self.cfg.nodes.load_cell);
        n.extend(self.cfg.nodes.anchor);
        n
    }

    /// Start-up: identity check (0x1000), heartbeat times, PDO mapping and drive modes by
    /// SDO, then NMT start of every node and heartbeat monitoring.
    pub fn configure(&mut self, t: &mut dyn Transport) -> Result<()> {
        for node in self.all_nodes() {
            sdo::read(t, node, 0x1000, 0)?;
            sdo::write(t, node, 0x1017, 0, &self.cfg.heartbeat_ms.to_le_bytes())?;
        }
        for (node, m) in self.pdo_layout() {
            m.configure(t, node)?;
        }
        for node in self.cfg.nodes.drives() {
            sdo::write(
                t,
                node,
                cia402::MODES_OF_OPERATION,
                0,
                &[Mode::CyclicVelocity as u8],
            )?;
            sdo::write(t, node, cia402::QUICK_STOP_OPTION, 0, &6i16.to_le_bytes())?;
        }
        t.send(&NmtCommand::Start.frame(0))?;
        let now = t.now();
        let timeout = Duration::from_millis(u64::from(self.cfg.heartbeat_timeout_ms));
        for node in self.all_nodes() {
            self.heartbeat.watch(node, timeout, Some(now));
        }
        Ok(())
    }

    /// Asks the drives to go to operation enabled (step by step, one command per cycle).
    pub fn enable(&mut self) {
        self.enable = true;
    }

    /// Stops asking for operation enabled: zero speed, and from the next cycle on the
    /// drives are commanded to shut down (ready to switch on, power off the motors).
    pub fn disable(&mut self) {
        self.enable = false;
        self.drive_speed = 0.0;
        self.steer_speed = 0.0;
    }

    fn send(&mut self, bus: &mut dyn CanBus, now: Duration, frame: &CanFrame) {
        if let Some(r) = &mut self.record {
            r.push(FrameRecord {
                t: now,
                rx: false,
                frame: *frame,
            });
        }
        if bus.send(frame).is_err() {
            // Bus-off or a transmit error: the supervisor hears of bus-off by its error frame.
        }
    }

    /// Frames recorded since the last call.
    pub fn drain_frames(&mut self) -> Vec<FrameRecord> {
        self.record.as_mut().map(std::mem::take).unwrap_or_default()
    }

    fn rpdo(&self, i: usize, controlword: u16, target: f64) -> CanFrame {
        let mut d = [0u8; 6];
        d[..2].copy_from_slice(&controlword.to_le_bytes());
        d[2..].copy_from_slice(&((target * 1000.0).round() as i32).to_le_bytes());
        CanFrame::new(0x200 + u32::from(self.drives[i].node), &d).expect("valid")
    }

    fn quick_stop_all(&mut self, bus: &mut dyn CanBus, now: Duration) {
        for i in 0..4 {
            let f = self.rpdo(i, Command::QuickStop.controlword(), 0.0);
            self.send(bus, now, &f);
        }
    }

    fn trip(&mut self, bus: &mut dyn CanBus, now: Duration, cause: Cause) {
        if self.supervisor.report(now, cause) {
            self.trip_time = Some(now);
            self.trips.push(Trip {
                event: Event {
                    t_s: now.as_secs_f64(),
                    cause,
                },
                all_stopped_s: None,
                reset_s: None,
            });
            for d in &mut self.drives {
                d.stop_ack_s = None;
            }
            self.tension_loop.reset();
            if !self.bus_off {
                self.quick_stop_all(bus, now);
            }
            self.note_acks(now);
        }
    }

    fn note_acks(&mut self, now: Duration) {
        if self.trip_time.is_some() {
            for d in &mut self.drives {
                if d.stop_ack_s.is_none() && d.state.is_stopped() {
                    d.stop_ack_s = Some(now.as_secs_f64());
                }
            }
            let all = self.all_stopped_at();
            if let Some(t) = self.trips.last_mut()
                && t.all_stopped_s.is_none()
            {
                t.all_stopped_s = all;
            }
        }
    }

    /// Every trip so far, oldest first (the current one last, with no `reset_s`).
    pub fn trips(&self) -> &[Trip] {
        &self.trips
    }

    /// When every drive had acknowledged the quick stop \[s\], if they have.
    pub fn all_stopped_at(&self) -> Option<f64> {
        self.drives
            .iter()
            .map(|d| d.stop_ack_s)
            .try_fold(0.0f64, |m, a| a.map(|a| m.max(a)))
    }

    /// Handles everything the bus has for us now.
    pub fn poll(&mut self, bus: &mut dyn CanBus, now: Duration) -> Result<()> {
        while let Some(ev) = bus.receive(Duration::ZERO)? {
            self.on_event(bus, now, ev);
        }
        Ok(())
    }

    /// Handles one event.
    pub fn on_event(&mut self, bus: &mut dyn CanBus, now: Duration, ev: BusEvent) {
        let f = match ev {
            BusEvent::Error(BusError::BusOff) => {
                self.bus_off = true;
                self.trip(bus, now, Cause::BusOff);
                return;
            }
            BusEvent::Error(BusError::Restarted) => {
                self.bus_off = false;
                if self.supervisor.tripped().is_some() {
                    self.quick_stop_all(bus, now);
                }
                return;
            }
            BusEvent::Error(_) => return,
            BusEvent::Frame(f) => f,
        };
        if let Some(r) = &mut self.record {
            r.push(FrameRecord {
                t: now,
                rx: true,
                frame: f,
            });
        }
        if f.is_extended() {
            return;
        }
        if let Some(HeartbeatEvent::BootUp { node }) = self.heartbeat.on_frame(&f, now) {
            // A node that reboots mid-run has lost its configuration: stop.
            if self.enable {
                self.trip(bus, now, Cause::HeartbeatLost { node });
            }
        }
        let id = f.id();
        let d = f.data();
        if let Some(e) = Emcy::decode(&f) {
            self.emcys.push(e);
            if e.code != 0 {
                self.trip(
                    bus,
                    now,
                    Cause::Emcy {
                        node: e.node,
                        code: e.code,
                    },
                );
            }
            return;
        }
        for i in 0..4 {
            let node = u32::from(self.drives[i].node);
            if id == 0x180 + node && d.len() == 2 {
                let state = State::from_statusword(u16::from_le_bytes([d[0], d[1]]));
                self.drives[i].state = state;
                if state == State::Fault {
                    self.trip(bus, now, Cause::DriveFault { node: node as u8 });
                }
                self.note_acks(now);
            } else if id == 0x280 + node && d.len() == 6 {
                self.drives[i].velocity =
                    f64::from(i32::from_le_bytes([d[0], d[1], d[2], d[3]])) / 1000.0;
                self.drives[i].torque_per_mille = i16::from_le_bytes([d[4], d[5]]);
            } else if i < 2 && self.wheel_positions && id == 0x380 + node && d.len() == 4 {
                self.wheel_angles_rad[i] =
                    Some(f64::from(i32::from_le_bytes([d[0], d[1], d[2], d[3]])) / 1000.0);
            }
        }
        let lc = u32::from(self.cfg.nodes.load_cell);
        if id == 0x180 + lc && d.len() == 4 {
            let raw = i32::from_le_bytes([d[0], d[1], d[2], d[3]]);
            self.raw_counts = Some(raw);
            let t = self.cfg.load_cell.calibration.newtons(f64::from(raw));
            self.tension_n = t;
            self.tension_filtered_n = self.filter.update(t);
            self.load_cell_implausible = self.plausibility.check(i64::from(raw), t);
            if let Some(reason) = self.load_cell_implausible {
                self.trip(bus, now, Cause::SensorImplausible { reason });
            }
            if let Some(cause) = self.supervisor.tension_cause(t) {
                self.trip(bus, now, cause);
            }
        }
        if let Some(a) = self.cfg.nodes.anchor
            && id == 0x180 + u32::from(a)
            && d.len() == 8
        {
            let disp = f64::from(i32::from_le_bytes([d[0], d[1], d[2], d[3]])) * 1e-6;
            let cap = f64::from(u32::from_le_bytes([d[4], d[5], d[6], d[7]])) * 0.1;
            self.anchor = Some((cap, disp));
            if let Some(cause) = self.supervisor.anchor_cause(cap, self.tension_n, disp) {
                self.trip(bus, now, cause);
            }
        }
    }

    /// The operator's stop button.
    pub fn operator_stop(&mut self, bus: &mut dyn CanBus, now: Duration) {
        self.trip(bus, now, Cause::OperatorStop);
    }

    /// The causes that still stand now, each as the supervisor would report it: nodes whose
    /// heartbeat is lost, bus-off, the last load-cell sample implausible or above the tension
    /// limit, the anchor's last holding margin below its minimum (its motion is not a
    /// standing cause: a fault reset re-bases it). Empty when a fault reset can re-arm.
    pub fn standing_causes(&self) -> Vec<Cause> {
        let mut causes: Vec<Cause> = self
            .all_nodes()
            .into_iter()
            .filter(|&n| self.heartbeat.is_lost(n))
            .map(|node| Cause::HeartbeatLost { node })
            .collect();
        if self.bus_off {
            causes.push(Cause::BusOff);
        }
        if let Some(reason) = self.load_cell_implausible {
            causes.push(Cause::SensorImplausible { reason });
        }
        if self.raw_counts.is_some()
            && let Some(c) = self.supervisor.tension_cause(self.tension_n)
        {
            causes.push(c);
        }
        if let Some((capacity_n, displacement_m)) = self.anchor {
            let min = self.supervisor.params().anchor_margin_min;
            if self.tension_n > 1.0 && capacity_n / self.tension_n < min {
                causes.push(Cause::AnchorMargin {
                    margin: capacity_n / self.tension_n,
                    displacement_m,
                });
            }
        }
        causes
    }

    /// Explicit fault reset: re-arms the supervisor if no cause stands any more
    /// ([`Master::standing_causes`]), and sends the CiA 402 fault reset to every drive (a
    /// faulted drive goes to switch on disabled; the next cycles enable every drive again,
    /// step by step, while [`Master::enable`] holds).
    pub fn fault_reset(&mut self, bus: &mut dyn CanBus, now: Duration) -> bool {
        let ok = self
            .supervisor
            .fault_reset(self.standing_causes().is_empty());
        if ok {
            self.trip_time = None;
            if let Some(t) = self.trips.last_mut()
                && t.reset_s.is_none()
            {
                t.reset_s = Some(now.as_secs_f64());
            }
            for i in 0..4 {
                let f = self.rpdo(i, Command::FaultReset.controlword(), 0.0);
                self.send(bus, now, &f);
            }
        }
        ok
    }

    /// The measured speed of the caster arm's tip away from the immediate anchor along the
    /// tether \[m/s\], from the wheels: the mean rim speed `v` (positive backing away from
    /// the arm) and the yaw rate `α̇ = −(v_l − v_r) / (2 w_b)` move the tip, at `L` along the
    /// arm, by `−v h + L α̇ h⊥` (`h` the arm's direction, `h⊥` it turned by +90°); along the
    /// tether (at [`Master::tether_bearing_rad`] `b` from `h`) away from the anchor that is
    /// `v cos b − L α̇ sin b`.
    pub fn tip_speed_along_tether(&self) -> f64 {
        let r_w = self.cfg.wheel_radius_m;
        let (left, right) = (self.drives[0].velocity * r_w, self.drives[1].velocity * r_w);
        let v = 0.5 * (left + right);
        let yaw_rate = -0.5 * (left - right) / self.cfg.half_wheel_base_m;
        let b = self.tether_bearing_rad;
        v * b.cos() - self.cfg.caster_length_m * yaw_rate * b.sin()
    }

    /// One control cycle at `now`: heartbeat check, control law, SYNC, RPDOs.
    pub fn cycle(&mut self, bus: &mut dyn CanBus, now: Duration) {
        let dt = self.last_cycle.map_or(self.cfg.cycle_ms * 1e-3, |t| {
            now.saturating_sub(t).as_secs_f64()
        });
        self.last_cycle = Some(now);
        for e in self.heartbeat.check(now) {
            if let HeartbeatEvent::Lost { node } = e {
                self.trip(bus, now, Cause::HeartbeatLost { node });
            }
        }
        if self.bus_off {
            return;
        }
        let tripped = self.supervisor.tripped().is_some();
        let enabled = self
            .drives
            .iter()
            .all(|d| d.state == State::OperationEnabled);
        let r_w = self.cfg.wheel_radius_m;
        let (wheels, spool) = if !tripped && enabled && self.enable {
            // Wheel speeds commanded so the rover moves down-slope at drive_speed (in
            // axel-dyn's convention a positive wheel rate at α = 0 rolls towards −x, down
            // the slope), each wheel ± steer_speed; the feed-forward pays out at the speed
            // of the arm's tip away from the anchor along the tether.
            let v_ff = self.tip_speed_along_tether();
            self.spool_rate =
                self.tension_loop
                    .update(self.tension_filtered_n, self.setpoint_n, v_ff, dt);
            (
                [
                    (self.drive_speed + self.steer_speed) / r_w,
                    (self.drive_speed - self.steer_speed) / r_w,
                ],
                self.spool_rate / self.cfg.tension.loop_params.drum_radius,
            )
        } else {
            self.spool_rate = 0.0;
            ([0.0; 2], 0.0)
        };
        let targets = [wheels[0], wheels[1], 0.0, spool];
        self.send(bus, now, &sync_frame());
        for (i, &target) in targets.iter().enumerate() {
            let cw = if tripped {
                Command::QuickStop.controlword()
            } else if self.enable {
                Command::towards_enabled(self.drives[i].state)
                    .map_or(Command::EnableOperation.controlword(), Command::controlword)
            } else {
                Command::Shutdown.controlword()
            };
            self.drives[i].target = target;
            let f = self.rpdo(i, cw, target);
            self.send(bus, now, &f);
        }
    }

    /// The supervisor's log.
    pub fn events(&self) -> &[Event] {
        self.supervisor.log()
    }

    /// The last heartbeat state of a node.
    pub fn nmt_state(&self, node: u8) -> Option<NmtState> {
        self.heartbeat.state(node)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The feed-forward against the kinematics by finite differences: the rover at the
    /// origin heading α, its wheels at (ω_l, ω_r); the axle moves by −v h, the heading by
    /// α̇ = −(v_l − v_r) / (2 w_b); the arm's tip at L along h; the tether's length to an
    /// anchor is |tip − a|. Its rate by a central difference over ±1 µs must be
    /// `tip_speed_along_tether` with the bearing of a from the arm.
    #[test]
    fn the_feed_forward_is_the_tips_speed_along_the_tether() {
        let cfg = RoverConfig::axel2();
        let (r_w, w_b, l) = (
            cfg.wheel_radius_m,
            cfg.half_wheel_base_m,
            cfg.caster_length_m,
        );
        let mut m = Master::new(cfg, false);
        for (alpha, wheels, anchor) in [
            (0.0_f64, (0.3, 0.3), [5.0, 0.0]),
            (-0.5, (0.4, -0.2), [4.0, 0.5]),
            (1.0, (-0.6, 0.9), [-1.0, 3.0]),
            (2.5, (0.1, 0.7), [2.0, -4.0]),
        ] {
            m.drives[0].velocity = wheels.0;
            m.drives[1].velocity = wheels.1;
            let (vl, vr) = (wheels.0 * r_w, wheels.1 * r_w);
            let (v, yaw) = (0.5 * (vl + vr), -0.5 * (vl - vr) / w_b);
            let length = |t: f64| {
                let a = alpha + yaw * t;
                let p = [-v * t * alpha.cos(), -v * t * alpha.sin()];
                let tip = [p[0] + l * a.cos(), p[1] + l * a.sin()];
                (anchor[0] - tip[0]).hypot(anchor[1] - tip[1])
            };
            let h = 1e-6;
            let rate = (length(h) - length(-h)) / (2.0 * h);
            let tip = [l * alpha.cos(), l * alpha.sin()];
            let u = [anchor[0] - tip[0], anchor[1] - tip[1]];
            m.tether_bearing_rad = u[1].atan2(u[0]) - alpha;
            let ff = m.tip_speed_along_tether();
            // The translation −v h over ±h is a first-order approximation of the arc
            // (error O(v α̇ h²)), the central difference O(h²): 1e-8 m/s.
            assert!((ff - rate).abs() < 1e-8, "α {alpha}: {ff} vs {rate}");
        }
    }
}
