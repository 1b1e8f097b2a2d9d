//! [`BusRover`]: the master on a real bus as the executor's [`RoverIo`] — one control step
//! is one cycle of [`Cycler`] in wall-clock time; the pose is wheel odometry from the wheel
//! drives' position actual ([`Master::map_wheel_positions`], [`WheelOdometry`]), starting
//! at the origin of the thesis frame facing the rover's most immediate anchor where the plan
//! says where that is (the rover hangs on its tether, its arm towards it), else up-slope.
//! A real rover does not sense where its tether wraps: the anchor point it pulls from is
//! taken from the plan (for the spool's feed-forward, and in the reports, marked as not
//! measured).
//!
//! May touch: the bus trait, the master, the odometry, the MCAP writer.

use std::time::Duration;

use super::SHUTDOWN_CYCLES;
use super::cycle::Cycler;
use crate::bus::CanBus;
use crate::canopen::cia402::State;
use crate::canopen::sdo::{BusTransport, RealTime};
use crate::config::RoverConfig;
use crate::control::odometry::WheelOdometry;
use crate::error::{HwError, Result};
use crate::executor::{AnchorReport, PlantSetup, Pose, RoverIo};
use crate::master::Master;
use crate::mcap_log::McapLog;

/// How long [`BusRover::start`] waits for the drives to reach operation enabled and for
/// the wheels' first positions.
pub const ENABLE_TIMEOUT: Duration = Duration::from_secs(3);

/// The master on a bus, driven one cycle per step (on the wall clock by default).
pub struct BusRover<'a, T: BusTransport = RealTime<Box<dyn CanBus>>> {
    /// The master.
    pub master: Master,
    t: T,
    cycler: Cycler,
    log: Option<&'a mut McapLog>,
    odometry: WheelOdometry,
    /// a₀ relative to the start \[m\], where the plan says.
    a0_from_start: Option<[f64; 2]>,
    /// The anchor point the plan says the tether pulls from, relative to a₀ \[m\].
    expected_from_a0: [f64; 2],
    /// When the last cycle started (master clock).
    last: Duration,
    /// When all four drives first reported operation enabled (master clock).
    enabled_at: Duration,
}

impl<T: BusTransport> std::fmt::Debug for BusRover<'_, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BusRover")
            .field("odometry", &self.odometry)
            .field("a0_from_start", &self.a0_from_start)
            .finish_non_exhaustive()
    }
}

impl<'a> BusRover<'a> {
    /// [`BusRover::start`] on `bus` in wall-clock time.
    pub fn on_bus(
        bus: Box<dyn CanBus>,
        cfg: RoverConfig,
        start: Option<&PlantSetup>,
        log: Option<&'a mut McapLog>,
    ) -> Result<Self> {
        BusRover::start(RealTime::new(bus), cfg, start, log)
    }
}

impl<'a, T: BusTransport> BusRover<'a, T> {
    /// Configures `cfg`'s rover on `t` (the wheels' positions mapped for odometry),
    /// enables the drives and cycles until all four report operation enabled and both
    /// wheels' positions have come (at most [`ENABLE_TIMEOUT`]). `start`: the plan's
    /// situation where following starts (a₀ and the immediate anchor relative to the
    /// rover), if the plan says.
    pub fn start(
        mut t: T,
        cfg: RoverConfig,
        start: Option<&PlantSetup>,
        mut log: Option<&'a mut McapLog>,
    ) -> Result<Self> {
        let (r_w, w_b) = (cfg.wheel_radius_m, cfg.half_wheel_base_m);
        let mut master = Master::new(cfg, log.is_some());
        master.map_wheel_positions();
        master.configure(&mut t)?;
        master.enable();
        let mut cycler = Cycler::new(&master, t.now(), ENABLE_TIMEOUT.as_secs_f64());
        let deadline = t.now() + ENABLE_TIMEOUT;
        let ready = |m: &Master| {
            m.drives.iter().all(|d| d.state == State::OperationEnabled)
                && m.wheel_angles_rad.iter().all(Option::is_some)
                && m.supervisor.tripped().is_none()
        };
        let mut last = t.now();
        while !ready(&master) {
            if t.now() > deadline || master.supervisor.tripped().is_some() {
                return Err(HwError::Timeout {
                    what: format!(
                        "the drives to reach operation enabled and report their positions \
                         (states {:?}, wheel positions {:?}, supervisor {:?})",
                        master.drives.map(|d| d.state),
                        master.wheel_angles_rad,
                        master.supervisor.tripped()
                    ),
                    timeout_ms: ENABLE_TIMEOUT.as_millis() as u64,
                });
            }
            last = cycler.cycle(&mut master, &mut t, log.as_deref_mut(), &mut |_, _, _| {})?;
        }
        let a0 = start.map(|s| s.anchor0_in_slope_m);
        let immediate = start.map(|s| s.immediate_in_slope_m.unwrap_or(s.anchor0_in_slope_m));
        let heading = immediate.map_or(0.0, |a| a[1].atan2(a[0]));
        let mut odometry = WheelOdometry::new(r_w, w_b, [0.0, 0.0], heading);
        if let [Some(l), Some(r)] = master.wheel_angles_rad {
            odometry.update([l, r]);
        }
        let expected_from_a0 = match (a0, immediate) {
            (Some(a0), Some(i)) => [i[0] - a0[0], i[1] - a0[1]],
            _ => [0.0, 0.0],
        };
        Ok(Self {
            master,
            t,
            cycler,
            log,
            odometry,
            a0_from_start: a0,
            expected_from_a0,
            last,
            enabled_at: last,
        })
    }

    /// When all four drives first reported operation enabled (master clock) \[s\].
    pub fn enabled_at_s(&self) -> f64 {
        self.enabled_at.as_secs_f64()
    }

    /// The transport (and what is behind it: simulated devices' truth, in a test).
    pub fn transport(&self) -> &T {
        &self.t
    }

    /// Each cycle's lateness so far.
    pub fn lateness(&self) -> &[Duration] {
        self.cycler.lateness()
    }

    /// Disables the drives and runs [`SHUTDOWN_CYCLES`] more cycles with them commanded to
    /// shut down; returns the master and every cycle's lateness.
    pub fn shut_down(mut self) -> Result<(Master, Vec<Duration>)> {
        self.master.disable();
        for _ in 0..SHUTDOWN_CYCLES {
            self.cycler.cycle(
                &mut self.master,
                &mut self.t,
                self.log.as_deref_mut(),
                &mut |_, _, _| {},
            )?;
        }
        Ok((self.master, self.cycler.into_lateness()))
    }
}

impl<T: BusTransport> RoverIo for BusRover<'_, T> {
    /// When the last cycle started (master clock).
    fn now_s(&self) -> f64 {
        self.last.as_secs_f64()
    }

    /// Wheel odometry from the start.
    fn pose(&self) -> Pose {
        Pose {
            p_in_slope_m: self.odometry.p_in_slope_m(),
            heading_rad: self.odometry.heading_rad(),
        }
    }

    fn half_wheel_base_m(&self) -> f64 {
        self.master.config().half_wheel_base_m
    }

    fn caster_length_m(&self) -> f64 {
        self.master.config().caster_length_m
    }

    fn set_drive(&mut self, v: f64, steer: f64) {
        self.master.drive_speed = v;
        self.master.steer_speed = steer;
    }

    fn set_setpoint(&mut self, tension_n: f64) {
        self.master.setpoint_n = tension_n;
    }

    fn set_tether_bearing(&mut self, bearing_rad: f64) {
        self.master.tether_bearing_rad = bearing_rad;
    }

    #[allow(
        clippy::misnamed_getters,
        reason = "the measured tension the executor compares is the filtered one"
    )]
    fn tension_n(&self) -> f64 {
        self.master.tension_filtered_n
    }

    fn tripped(&self) -> bool {
        self.master.supervisor.tripped().is_some()
    }

    fn all_stopped(&self) -> bool {
        self.master.all_stopped_at().is_some()
    }

    /// One cycle (waiting for its start), then the odometry from the wheels' newest
    /// positions; the time since the last cycle started.
    fn step(&mut self) -> Result<f64> {
        let now = self.cycler.cycle(
            &mut self.master,
            &mut self.t,
            self.log.as_deref_mut(),
            &mut |_, _, _| {},
        )?;
        if let [Some(l), Some(r)] = self.master.wheel_angles_rad {
            self.odometry.update([l, r]);
        }
        let dt = now.saturating_sub(self.last).as_secs_f64();
        self.last = now;
        Ok(dt)
    }

    /// The plan's anchor point (a₀ placed from the start, then the waypoint's anchor);
    /// unknown where the plan does not place a₀.
    fn anchor_in_slope(&self) -> Option<[f64; 2]> {
        let a0 = self.a0_from_start?;
        let e = self.expected_from_a0;
        Some([a0[0] + e[0], a0[1] + e[1]])
    }

    /// Takes the plan's word: from now on the tether pulls from `want`.
    fn expect_anchor(
        &mut self,
        want: Option<[f64; 2]>,
        _turn_ccw: Option<bool>,
        _before: &[crate::executor::ChainAnchor],
        _start: [f64; 2],
    ) -> Result<()> {
        self.expected_from_a0 = want.unwrap_or([0.0, 0.0]);
        Ok(())
    }

    fn anchor_report(&self, _want: Option<[f64; 2]>) -> AnchorReport {
        AnchorReport {
            anchor_in_slope_m: self.expected_from_a0,
            wrap_pending: false,
            unwrap_pending: false,
            measured: false,
        }
    }
}
