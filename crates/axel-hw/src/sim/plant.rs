//! The plant behind the simulated bus: axel-dyn's [`Simulator`] of Axel 2 on a slope,
//! tethered to an anchor, stepped at 1 ms with the drives' torques and the spool's reel rate.
//!
//! axel-dyn's public API fixes the motor modes of a [`Scenario`] for a whole run, so each
//! step builds a simulator at the current state with the current commands (a zero-order
//! hold per step, as a drive's current loop would present). Its scenario has one mode for
//! both wheels, so the two wheel drives' torques are averaged (no differential steering in
//! this plant), and its spool is ideal (rate-commanded): the spool drive's torque limit is
//! imposed here — a drum asked to hold more than `torque_max / r_drum` is back-driven and
//! pays out at `rate_max`.
//!
//! May touch: axel-dyn.

use axel_dyn::{MotorMode, Rover, Scenario, Simulator, State, TetherSpool};

use crate::error::Result;

/// Indices into q (Eq. 4.20).
const IX: usize = 0;
const IBETA: usize = 3;
const IPHI1: usize = 4;
const IPHI2: usize = 5;
const ITHETA_C: usize = 6;

/// What the plant gives the drives and sensors after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutput {
    /// Tether tension \[N\].
    pub tension: f64,
    /// Wheel angles and rates \[rad, rad/s\].
    pub wheels: [(f64, f64); 2],
    /// Caster joint angle and rate \[rad, rad/s\].
    pub caster: (f64, f64),
    /// Reeled-out length \[m\] and its rate \[m/s\].
    pub spool: (f64, f64),
    /// Rover position along the slope (x up-slope, thesis frame) \[m\].
    pub x: f64,
    /// Body pitch β \[rad\].
    pub beta: f64,
}

/// The tethered rover.
#[derive(Debug, Clone)]
pub struct Plant {
    rover: Rover,
    scenario: Scenario,
    state: State,
    dt: f64,
    time: f64,
    out: PlantOutput,
    drum_radius: f64,
    torque_max: f64,
    rate_max: f64,
    /// Anchor displacement down-slope \[m\] (anchor slip).
    pub anchor_shift: f64,
    anchor0: [f64; 3],
}

impl Plant {
    /// Axel 2 (`Rover::axel2`) on `slope` \[rad\] hanging on `tether_length` \[m\].
    pub fn axel2(slope: f64, tether_length: f64, dt: f64) -> Result<Self> {
        let rover = Rover::axel2();
        let scenario = Scenario::tethered_slope(&rover, slope, tether_length);
        Self::new(rover, scenario, dt)
    }

    /// A plant from a rover (with a motorised spool) and a tethered scenario.
    pub fn new(rover: Rover, scenario: Scenario, dt: f64) -> Result<Self> {
        let sim = Simulator::new(&rover, &scenario, dt)?;
        let (drum_radius, torque_max, rate_max) = match rover.spool {
            TetherSpool::Motorized {
                drum_radius,
                torque_max,
                rate_max,
            } => (drum_radius, torque_max, rate_max),
            TetherSpool::BodyWinch => {
                return Err(crate::HwError::InvalidParameter {
                    name: "rover.spool",
                    value: "body_winch".into(),
                    reason: "the hardware plant needs a motorised spool (Axel 2)",
                });
            }
        };
        let anchor0 = scenario.anchor.unwrap_or([0.0; 3]);
        let state = *sim.state();
        let mut p = Self {
            rover,
            scenario,
            state,
            dt,
            time: 0.0,
            out: PlantOutput {
                tension: 0.0,
                wheels: [(0.0, 0.0); 2],
                caster: (0.0, 0.0),
                spool: (0.0, 0.0),
                x: 0.0,
                beta: 0.0,
            },
            drum_radius,
            torque_max,
            rate_max,
            anchor_shift: 0.0,
            anchor0,
        };
        p.fill(0.0, 0.0);
        Ok(p)
    }

    fn fill(&mut self, tension: f64, rate: f64) {
        let q = &self.state.q;
        let qd = &self.state.qd;
        self.out = PlantOutput {
            tension,
            wheels: [(q[IPHI1], qd[IPHI1]), (q[IPHI2], qd[IPHI2])],
            caster: (q[ITHETA_C], qd[ITHETA_C]),
            spool: (self.state.tether_length, rate),
            x: q[IX],
            beta: q[IBETA],
        };
    }

    /// The drum radius \[m\].
    pub fn drum_radius(&self) -> f64 {
        self.drum_radius
    }

    /// The rover model.
    pub fn rover(&self) -> &Rover {
        &self.rover
    }

    /// The latest output.
    pub fn output(&self) -> PlantOutput {
        self.out
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Settles the rover on its tether with wheels and caster held (before the bus starts),
    /// for `seconds`.
    pub fn settle(&mut self, seconds: f64) -> Result<()> {
        let sc = self.scenario.clone();
        let mut sim = Simulator::new(&self.rover, &sc, self.dt)?;
        let mut tension = 0.0;
        for _ in 0..(seconds / self.dt).round() as usize {
            tension = sim.step().tension;
        }
        self.state = *sim.state();
        self.scenario.q0 = self.state.q.into();
        self.scenario.qd0 = self.state.qd.into();
        self.scenario.tether_length = self.state.tether_length;
        self.fill(tension, 0.0);
        Ok(())
    }

    /// One step with wheel torque (both wheels), caster torque \[N·m\] and reel rate
    /// \[m/s\] (positive pays out).
    pub fn step(
        &mut self,
        wheel_torque: f64,
        caster_torque: f64,
        reel_rate: f64,
    ) -> Result<PlantOutput> {
        // The drum slips (pays out) when the tension exceeds what its motor can hold.
        let hold_limit = self.torque_max / self.drum_radius;
        let rate = if self.out.tension > hold_limit {
            self.rate_max
        } else {
            reel_rate.clamp(-self.rate_max, self.rate_max)
        };
        let mut sc = self.scenario.clone();
        sc.q0 = self.state.q.into();
        sc.qd0 = self.state.qd.into();
        sc.tether_length = self.state.tether_length;
        sc.reel_rate = rate;
        sc.wheels = MotorMode::Torque {
            torque: wheel_torque,
        };
        sc.caster = MotorMode::Torque {
            torque: caster_torque,
        };
        sc.anchor = Some([
            self.anchor0[0] - self.anchor_shift,
            self.anchor0[1],
            self.anchor0[2],
        ]);
        let mut sim = Simulator::new(&self.rover, &sc, self.dt)?;
        // The tension at the step's start (the sensor's sample lags the state by one step).
        let tension = sim.step().tension;
        self.state = *sim.state();
        self.time += self.dt;
        self.fill(tension, rate);
        Ok(self.out)
    }
}
