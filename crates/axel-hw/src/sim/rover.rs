//! [`SimRover`]: the master, its bus endpoint and the simulated world (devices + plant) run
//! together in simulated time, deterministic for a seed. Time advances in 100 µs ticks; the
//! plant steps and the master cycles every millisecond; frames take the virtual bus's
//! latency. Faults are injected at their time; each supervisor trip is measured from the
//! fault to the last drive's quick-stop acknowledgement as the master saw it.
//!
//! May touch: the virtual bus, the simulated devices, the plant, the master.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::drive::{DriveParams, SimDrive};
use super::fault::{FaultKind, FaultSpec};
use super::plant::{Plant, PlantOutput, PlantSetup};
use super::sensors::{LoadCellModel, SimAnchor, SimLoadCell};
use crate::bus::virtual_bus::{Impairments, VirtualBus, VirtualEndpoint};
use crate::bus::{BusEvent, CanBus, CanFrame};
use crate::canopen::sdo::{BusTransport, Transport};
use crate::config::RoverConfig;
use crate::control::supervisor::{Cause, Event, SupervisorParams};
use crate::error::Result;
use crate::master::{FrameRecord, Master};

/// Simulation tick.
pub const TICK: Duration = Duration::from_micros(100);

/// How long an enabled simulated drive waits for its next RPDO before it stops itself, on
/// the simulated rover's own bus (ten 2 ms cycles).
pub const RPDO_TIMEOUT: Duration = Duration::from_millis(20);

/// Largest seeded delay added to a fault's time.
pub const FAULT_JITTER: Duration = Duration::from_millis(10);

/// How the simulated rover is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Seed of noise, latency jitter and fault timing.
    pub seed: u64,
    /// Slope \[rad\].
    pub slope: f64,
    /// Tether length at start \[m\].
    pub tether_length: f64,
    /// Frame latency range on the virtual bus.
    pub latency: (Duration, Duration),
    /// Frame loss probability.
    pub loss: f64,
    /// Down-slope driving speed commanded after start-up \[m/s\].
    pub drive_speed: f64,
    /// When driving starts \[s\].
    pub drive_from_s: f64,
    /// Keep every frame for recording.
    pub record: bool,
    /// The plant set up as a plan has it at its start (its rover and gravity, slope, a₀,
    /// the wrap it starts on: [`crate::executor::plant_setup`]); replaces `slope` and
    /// `tether_length` (Axel 2 under Earth gravity, a₀ `tether_length` beyond its arm's
    /// tip straight up-slope) when given. The anchor rover stands under the same gravity.
    pub plant: Option<PlantSetup>,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            slope: 30f64.to_radians(),
            tether_length: 3.0,
            latency: (Duration::from_micros(50), Duration::from_micros(300)),
            loss: 0.0,
            drive_speed: 0.1,
            drive_from_s: 0.5,
            record: false,
            plant: None,
        }
    }
}

/// The simulated devices and the plant.
#[derive(Debug)]
pub struct World {
    bus: VirtualBus,
    /// The drives (wheel left, wheel right, caster, spool).
    pub drives: [SimDrive; 4],
    /// The load cell.
    pub load_cell: SimLoadCell,
    /// The anchor rover.
    pub anchor: Option<SimAnchor>,
    /// The plant.
    pub plant: Plant,
    ticks: u64,
    ticks_per_ms: u64,
}

impl World {
    /// The simulated devices of `cfg` (four drives, the load cell, the DuAxel anchor if
    /// configured) on a new simulated-time virtual bus with `options`' latency and loss, and
    /// the plant settled on its slope. No master is attached: [`SimRover`] adds one in
    /// simulated time, [`crate::sim::devices`] serves the bus to an external one.
    /// `rpdo_timeout`: how long an enabled drive waits for its next RPDO before it stops
    /// itself (communication lost).
    pub fn new(cfg: &RoverConfig, options: &SimOptions, rpdo_timeout: Duration) -> Result<Self> {
        cfg.validate()?;
        let bus = VirtualBus::simulated(options.seed);
        bus.set_impairments(Impairments {
            latency_min: options.latency.0,
            latency_max: options.latency.1,
            loss: options.loss,
        });
        let hb = cfg.heartbeat_ms;
        let n = cfg.nodes;
        let rover = options
            .plant
            .as_ref()
            .map_or_else(axel_dyn::Rover::axel2, |s| s.rover.clone());
        let params = |rated, kp, ki| drive_params(rated, kp, ki, rpdo_timeout);
        let drives = [
            SimDrive::new(
                n.wheel_left,
                bus.endpoint(),
                "wheel left",
                params(rover.wheel_torque_max, 150.0, 4000.0),
                hb,
            ),
            SimDrive::new(
                n.wheel_right,
                bus.endpoint(),
                "wheel right",
                params(rover.wheel_torque_max, 150.0, 4000.0),
                hb,
            ),
            SimDrive::new(
                n.caster,
                bus.endpoint(),
                "caster",
                params(rover.caster_torque_max, 100.0, 3000.0),
                hb,
            ),
            SimDrive::new(
                n.spool,
                bus.endpoint(),
                "spool",
                params(250.0, 10.0, 0.0),
                hb,
            ),
        ];
        let load_cell = SimLoadCell::new(
            n.load_cell,
            bus.endpoint(),
            LoadCellModel::default(),
            options.seed ^ 0x5EED,
            hb,
        );
        let anchor = n.anchor.map(|id| {
            SimAnchor::new(
                id,
                bus.endpoint(),
                90.0,
                5f64.to_radians(),
                0.8,
                rover.gravity,
                hb,
            )
        });
        let plant = if let Some(setup) = &options.plant {
            let mut p = Plant::hanging(setup, 1e-3)?;
            p.settle_until_still(10.0)?;
            p
        } else {
            let mut p = Plant::axel2(options.slope, options.tether_length, 1e-3)?;
            p.settle(2.0)?;
            p
        };
        Ok(Self {
            bus,
            drives,
            load_cell,
            anchor,
            plant,
            ticks: 0,
            ticks_per_ms: 10,
        })
    }

    /// The bus the devices are on.
    pub fn bus(&self) -> &VirtualBus {
        &self.bus
    }

    /// Injects a fault into the devices (every kind but bus-off, which is the master's
    /// controller's); false for bus-off. `rng` picks the faulting drive for `emcy`.
    pub fn inject_device_fault(&mut self, kind: FaultKind, rng: &mut fastrand::Rng) -> bool {
        match kind {
            FaultKind::HeartbeatLoss => self.load_cell.core.silent = true,
            FaultKind::BusOff => return false,
            FaultKind::Emcy => {
                let i = rng.usize(0..4);
                self.drives[i].fault(0x2310);
            }
            FaultKind::SensorStuck => self.load_cell.stuck = Some(self.load_cell.raw()),
            FaultKind::TensionSpike => {
                self.load_cell.spike = Some((1500.0, self.now() + Duration::from_millis(50)));
            }
            FaultKind::AnchorSlip => {
                if let Some(a) = &mut self.anchor {
                    a.slipping = Some(0.05);
                }
            }
        }
        true
    }

    /// Repairs what [`World::inject_device_fault`] broke for `kind`: the load cell heard
    /// again (heartbeat-loss), its reading live again (sensor-stuck), the spike gone
    /// (tension-spike, if it has not ended), the anchor holding again where it slipped to (anchor-slip). Nothing
    /// for emcy — the drive leaves its fault state on the CiA 402 fault reset the master
    /// sends ([`crate::master::Master::fault_reset`]) — nor for bus-off, from which the
    /// master's controller recovers by itself. Returns whether there was a device condition
    /// to clear. The master still needs its fault reset to re-arm.
    pub fn repair_device_fault(&mut self, kind: FaultKind) -> bool {
        match kind {
            FaultKind::HeartbeatLoss => {
                let was = self.load_cell.core.silent;
                self.load_cell.core.silent = false;
                was
            }
            FaultKind::SensorStuck => self.load_cell.stuck.take().is_some(),
            FaultKind::TensionSpike => {
                let now = self.now();
                self.load_cell
                    .spike
                    .take()
                    .is_some_and(|(_, until)| until > now)
            }
            FaultKind::AnchorSlip => self
                .anchor
                .as_mut()
                .is_some_and(|a| a.slipping.take().is_some()),
            FaultKind::Emcy | FaultKind::BusOff => false,
        }
    }

    /// Now.
    pub fn now(&self) -> Duration {
        self.bus.now()
    }

    /// One tick: plant and drives every millisecond, then every device handles its frames.
    pub fn tick(&mut self) -> Result<()> {
        let now = self.now();
        if self.ticks.is_multiple_of(self.ticks_per_ms) {
            let out = self.plant.output();
            let r = self.plant.drum_radius();
            let [wl, wr, caster, spool] = &mut self.drives;
            let tl = wl.control(now, out.wheels[0].1, out.wheels[0].0, None);
            let tr = wr.control(now, out.wheels[1].1, out.wheels[1].0, None);
            let tc = caster.control(now, out.caster.1, out.caster.0, None);
            spool.control(now, out.spool.1 / r, out.spool.0 / r, Some(out.tension * r));
            // The axel-dyn spool is rate-commanded: the drive's ramped velocity command is
            // the drum rate; not enabled, the brake holds it.
            let reel = if spool.state().is_stopped()
                && spool.state() != crate::canopen::cia402::State::QuickStopActive
            {
                0.0
            } else {
                spool.velocity_command() * r
            };
            self.plant.step([tl, tr], tc, reel)?;
        }
        let out = self.plant.output();
        for d in &mut self.drives {
            d.poll(now);
        }
        self.load_cell.poll(now, out.tension);
        if let Some(a) = &mut self.anchor {
            a.poll(now, TICK.as_secs_f64());
        }
        self.ticks += 1;
        self.bus.advance(TICK);
        Ok(())
    }
}

/// The measured outcome of one injected fault.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultOutcome {
    /// The fault.
    pub kind: FaultKind,
    /// When it was injected \[s\].
    pub injected_s: f64,
    /// The supervisor's first event after it, if any.
    pub event: Option<Event>,
    /// Fault → detection \[ms\].
    pub detection_ms: Option<f64>,
    /// Fault → last drive's quick-stop acknowledgement \[ms\].
    pub latency_ms: Option<f64>,
    /// When the supervisor tripped on it \[s\] (master clock; `None` when it did not, or
    /// when the rover was already stopped).
    #[serde(default)]
    pub trip_s: Option<f64>,
    /// Whether every drive acknowledged the stop that holds the rover for this fault (its
    /// own trip's, or the earlier one still latched).
    pub all_drives_stopped: bool,
    /// The rover was already stopped by an earlier cause when this fault struck (its
    /// event is logged; there is no new quick stop to time).
    pub already_stopped: bool,
}

/// One telemetry sample (every cycle).
#[derive(Debug, Clone, Serialize)]
pub struct Telemetry {
    /// Time \[s\].
    pub t: f64,
    /// Drive states.
    pub drive_states: [crate::canopen::cia402::State; 4],
    /// Drive velocities actual \[rad/s\].
    pub drive_velocities: [f64; 4],
    /// Drive targets \[rad/s\].
    pub drive_targets: [f64; 4],
    /// Measured tension \[N\] (calibrated, filtered).
    pub tension_n: f64,
    /// Plant tension (truth) \[N\].
    pub tension_true_n: f64,
    /// Set-point \[N\].
    pub setpoint_n: f64,
    /// Spool rate command \[m/s\].
    pub spool_rate: f64,
    /// Rover position up the slope (thesis frame) \[m\].
    pub x_m: f64,
    /// Rover position across the slope (thesis frame) \[m\].
    pub y_m: f64,
    /// Heading α (thesis frame, 0 = caster arm up-slope) \[rad\].
    pub heading_rad: f64,
    /// Tether out \[m\].
    pub tether_m: f64,
    /// Whether the supervisor is tripped.
    pub tripped: bool,
}

/// The simulated rover.
#[derive(Debug)]
pub struct SimRover {
    /// Devices and plant.
    pub world: World,
    endpoint: VirtualEndpoint,
    /// The master (the same code as on hardware).
    pub master: Master,
    faults: Vec<(FaultSpec, f64, bool)>,
    rng: fastrand::Rng,
    options: SimOptions,
    telemetry: Vec<Telemetry>,
    frames: Vec<FrameRecord>,
    keep_telemetry: bool,
    drive_started: bool,
}

struct SimTransport<'a> {
    endpoint: &'a mut VirtualEndpoint,
    world: &'a mut World,
}

impl Transport for SimTransport<'_> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        self.endpoint.send(frame)
    }
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        let deadline = self.world.now() + timeout;
        loop {
            if let Some(ev) = self.endpoint.receive(Duration::ZERO)? {
                return Ok(Some(ev));
            }
            if self.world.now() >= deadline {
                return Ok(None);
            }
            self.world.tick()?;
        }
    }
    fn now(&self) -> Duration {
        self.world.now()
    }
}

/// The simulated devices ([`World`]) as the bus of an external master in simulated time:
/// waiting on the bus runs the world (as [`SimRover`] runs it for its own master), so a
/// master driven by wall-clock code — [`crate::realtime::BusRover`] — runs deterministically
/// and as fast as the machine allows, whatever its load.
#[derive(Debug)]
pub struct SimulatedBus {
    /// The devices and the plant (their truth, for a test to compare with).
    pub world: World,
    endpoint: VirtualEndpoint,
}

impl SimulatedBus {
    /// `world`'s bus, with an endpoint of its own for the master.
    pub fn new(world: World) -> Self {
        let endpoint = world.bus.endpoint();
        Self { world, endpoint }
    }
}

impl Transport for SimulatedBus {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        SimTransport {
            endpoint: &mut self.endpoint,
            world: &mut self.world,
        }
        .send(frame)
    }
    /// Runs the world until a frame comes or `timeout` has passed — at least one tick: its
    /// clock moves only when the world runs, so a master polling until its next cycle's
    /// start (a zero timeout) still gets there.
    fn receive(&mut self, timeout: Duration) -> Result<Option<BusEvent>> {
        SimTransport {
            endpoint: &mut self.endpoint,
            world: &mut self.world,
        }
        .receive(timeout.max(TICK))
    }
    fn now(&self) -> Duration {
        self.world.now()
    }
}

impl BusTransport for SimulatedBus {
    type Bus = VirtualEndpoint;

    fn bus_mut(&mut self) -> &mut VirtualEndpoint {
        &mut self.endpoint
    }
}

/// Why the supervisor stopped the start-up: its event's cause and time, with the limit it
/// broke where the cause does not say it.
fn start_trip_reason(e: &Event, limits: &SupervisorParams) -> String {
    let limit = match e.cause {
        Cause::AnchorMargin { margin, .. } if margin < limits.anchor_margin_min => format!(
            " (below the smallest margin the supervisor allows, {:.3}: the anchor cannot hold \
             the rover on this slope with that margin)",
            limits.anchor_margin_min
        ),
        Cause::AnchorMargin { .. } => format!(
            " (the supervisor allows the anchor to move at most {:.3} m)",
            limits.anchor_displacement_max
        ),
        _ => String::new(),
    };
    format!("{} at {:.3} s{limit}", e.cause, e.t_s)
}

fn drive_params(rated: f64, kp: f64, ki: f64, rpdo_timeout: Duration) -> DriveParams {
    DriveParams {
        rated_torque: rated,
        kp,
        ki,
        quick_stop_decel: 50.0,
        accel: 10.0,
        rpdo_timeout,
    }
}

impl SimRover {
    /// Builds the rover on its bus, settles the plant, configures the nodes through the
    /// master (SDO, NMT) and enables the drives.
    ///
    /// # Errors
    /// [`crate::HwError::InvalidParameter`] for a `drive_speed` that is not finite or past
    /// ±[`crate::master::DRIVE_SPEED_MAX_M_S`]; [`crate::HwError::SupervisorStop`] when the
    /// supervisor trips before the drives are enabled (on a slope too steep for the anchor to
    /// hold the rover, say); [`crate::HwError::Timeout`] when they are not enabled in 200 ms.
    pub fn new(cfg: RoverConfig, options: SimOptions) -> Result<Self> {
        crate::master::check_drive_speed("drive_speed", options.drive_speed)?;
        let mut world = World::new(&cfg, &options, RPDO_TIMEOUT)?;
        let mut endpoint = world.bus.endpoint();
        let mut master = Master::new(cfg, options.record);
        master.configure(&mut SimTransport {
            endpoint: &mut endpoint,
            world: &mut world,
        })?;
        master.enable();
        let mut rover = Self {
            world,
            endpoint,
            master,
            faults: Vec::new(),
            rng: fastrand::Rng::with_seed(options.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            keep_telemetry: options.record,
            drive_started: false,
            options,
            telemetry: Vec::new(),
            frames: Vec::new(),
        };
        let t0 = rover.now();
        while !rover
            .master
            .drives
            .iter()
            .all(|d| d.state == crate::canopen::cia402::State::OperationEnabled)
        {
            if let Some(e) = rover.master.supervisor.tripped() {
                return Err(crate::HwError::SupervisorStop {
                    what: "the start-up, before the drives were enabled".to_owned(),
                    reason: start_trip_reason(e, rover.master.supervisor.params()),
                });
            }
            if rover.now().saturating_sub(t0) > Duration::from_millis(200) {
                return Err(crate::HwError::Timeout {
                    what: format!(
                        "the drives to reach operation enabled (states {:?}, supervisor {:?})",
                        rover.master.drives.map(|d| d.state),
                        rover.master.supervisor.tripped()
                    ),
                    timeout_ms: 200,
                });
            }
            rover.tick()?;
        }
        Ok(rover)
    }

    /// Simulated time.
    pub fn now(&self) -> Duration {
        self.world.now()
    }

    /// Schedules a fault; the injection time gets a seeded jitter of up to [`FAULT_JITTER`]
    /// (five 2 ms cycles, two 5 ms heartbeat periods) so that repeated runs sample every
    /// phase of the cycle and of the heartbeats.
    pub fn add_fault(&mut self, fault: FaultSpec) {
        let at = fault.at_s + self.rng.f64() * FAULT_JITTER.as_secs_f64();
        self.faults.push((fault, at, false));
    }

    /// Sets the commanded down-slope speed \[m/s\], straight on (no turn; from now on the
    /// caller's; the scheduled start in [`SimOptions`] is cancelled).
    pub fn set_drive_speed(&mut self, v: f64) {
        self.set_drive(v, 0.0);
    }

    /// Sets the commanded down-slope speed \[m/s\] and turn: each wheel's rim speed is
    /// `v ± steer` (left +, right −; positive rolls backwards, down-slope at α = 0), so the
    /// heading turns at `−steer / w_b` rad/s (`w_b` half the wheel base). From now on the
    /// caller's (the scheduled start in [`SimOptions`] is cancelled).
    pub fn set_drive(&mut self, v: f64, steer: f64) {
        // The caller takes over: the scheduled start of driving no longer applies.
        self.drive_started = true;
        self.master.drive_speed = v;
        self.master.steer_speed = steer;
    }

    /// Sets the tension set-point \[N\].
    pub fn set_setpoint(&mut self, t: f64) {
        self.master.setpoint_n = t;
    }

    fn inject(&mut self, kind: FaultKind) {
        if !self.world.inject_device_fault(kind, &mut self.rng) {
            let ms = 1.0 + 4.0 * self.rng.f64();
            self.world
                .bus
                .inject_bus_off(&self.endpoint, Duration::from_secs_f64(ms * 1e-3));
        }
    }

    /// One 100 µs tick: due faults, the master's reception and (each millisecond) its
    /// cycle, then the world.
    pub fn tick(&mut self) -> Result<()> {
        let now = self.now();
        let t = now.as_secs_f64();
        for k in 0..self.faults.len() {
            let (spec, at, done) = self.faults[k];
            if !done && t >= at {
                self.faults[k].1 = t;
                self.faults[k].2 = true;
                self.inject(spec.kind);
            }
        }
        if !self.drive_started && t >= self.options.drive_from_s {
            // The scheduled start of driving, once; later speeds are the caller's.
            self.drive_started = true;
            self.master.drive_speed = self.options.drive_speed;
        }
        self.master.poll(&mut self.endpoint, now)?;
        let per_cycle =
            ((self.master.config().cycle_ms * 1e-3 / TICK.as_secs_f64()).round() as u64).max(1);
        if self.world.ticks.is_multiple_of(per_cycle) {
            self.master.cycle(&mut self.endpoint, now);
            if self.keep_telemetry {
                self.telemetry.push(self.sample());
            }
        }
        if self.keep_telemetry {
            self.frames.extend(self.master.drain_frames());
        }
        self.world.tick()
    }

    /// Runs for `seconds` of simulated time.
    pub fn run(&mut self, seconds: f64) -> Result<()> {
        let n = (seconds / TICK.as_secs_f64()).round() as u64;
        for _ in 0..n {
            self.tick()?;
        }
        Ok(())
    }

    /// The current telemetry sample.
    pub fn sample(&self) -> Telemetry {
        let m = &self.master;
        let out: PlantOutput = self.world.plant.output();
        Telemetry {
            t: self.now().as_secs_f64(),
            drive_states: m.drives.map(|d| d.state),
            drive_velocities: m.drives.map(|d| d.velocity),
            drive_targets: m.drives.map(|d| d.target),
            tension_n: m.tension_filtered_n,
            tension_true_n: out.tension,
            setpoint_n: m.setpoint_n,
            spool_rate: m.spool_rate,
            x_m: out.x,
            y_m: out.y,
            heading_rad: out.heading,
            tether_m: out.spool.0,
            tripped: m.supervisor.tripped().is_some(),
        }
    }

    /// Telemetry and frames recorded since the last call (with `record`).
    pub fn drain_records(&mut self) -> (Vec<Telemetry>, Vec<FrameRecord>) {
        (
            std::mem::take(&mut self.telemetry),
            std::mem::take(&mut self.frames),
        )
    }

    /// The outcome of each injected fault, in the order they struck: its first supervisor
    /// event (before the next fault struck), and the quick stop it caused — its own trip, the
    /// first after it and before the next fault — timed from the fault to the last drive's
    /// acknowledgement of that trip; or, if an earlier trip was still latched (not yet reset)
    /// when it struck, `already_stopped`. Each fault of a run with fault resets between them
    /// is timed by its own trip.
    pub fn outcomes(&self) -> Vec<FaultOutcome> {
        let trips = self.master.trips();
        let mut struck: Vec<(FaultKind, f64)> = self
            .faults
            .iter()
            .filter(|f| f.2)
            .map(|&(spec, at, _)| (spec.kind, at))
            .collect();
        struck.sort_by(|a, b| a.1.total_cmp(&b.1));
        let after = |t: f64, at: f64| t + 1e-9 >= at;
        struck
            .iter()
            .enumerate()
            .map(|(k, &(kind, at))| {
                let next = struck.get(k + 1).map_or(f64::INFINITY, |&(_, t)| t);
                let before_next = |t: f64| !after(t, next);
                let event = self
                    .master
                    .events()
                    .iter()
                    .copied()
                    .find(|e| after(e.t_s, at) && before_next(e.t_s));
                let latched = trips
                    .iter()
                    .find(|t| !after(t.event.t_s, at) && t.reset_s.is_none_or(|r| after(r, at)));
                let own = trips
                    .iter()
                    .find(|t| after(t.event.t_s, at) && before_next(t.event.t_s))
                    .filter(|_| latched.is_none());
                FaultOutcome {
                    kind,
                    injected_s: at,
                    event,
                    detection_ms: event.map(|e| (e.t_s - at) * 1e3),
                    latency_ms: own.and_then(|t| t.all_stopped_s).map(|s| (s - at) * 1e3),
                    trip_s: own.map(|t| t.event.t_s),
                    all_drives_stopped: own.or(latched).is_some_and(|t| t.all_stopped_s.is_some()),
                    already_stopped: latched.is_some(),
                }
            })
            .collect()
    }

    /// Repairs the device condition a fault of `kind` set ([`World::repair_device_fault`]);
    /// whether there was one.
    pub fn repair(&mut self, kind: FaultKind) -> bool {
        self.world.repair_device_fault(kind)
    }

    /// Whether the master sees every drive in operation enabled.
    pub fn drives_enabled(&self) -> bool {
        self.master
            .drives
            .iter()
            .all(|d| d.state == crate::canopen::cia402::State::OperationEnabled)
    }

    /// The bus.
    pub fn bus(&self) -> &VirtualBus {
        &self.world.bus
    }

    /// The operator stop.
    pub fn operator_stop(&mut self) {
        let now = self.now();
        self.master.operator_stop(&mut self.endpoint, now);
    }

    /// An explicit fault reset (re-arms the supervisor only if every cause cleared).
    pub fn fault_reset(&mut self) -> bool {
        let now = self.now();
        self.master.fault_reset(&mut self.endpoint, now)
    }

    /// Runs a blocking SDO read as a tool would, with the world running meanwhile.
    pub fn sdo_read(&mut self, node: u8, index: u16, sub: u8) -> Result<Vec<u8>> {
        crate::canopen::sdo::read(
            &mut SimTransport {
                endpoint: &mut self.endpoint,
                world: &mut self.world,
            },
            node,
            index,
            sub,
        )
    }

    /// Runs a blocking SDO write, with the world running meanwhile.
    pub fn sdo_write(&mut self, node: u8, index: u16, sub: u8, data: &[u8]) -> Result<()> {
        crate::canopen::sdo::write(
            &mut SimTransport {
                endpoint: &mut self.endpoint,
                world: &mut self.world,
            },
            node,
            index,
            sub,
            data,
        )
    }
}
