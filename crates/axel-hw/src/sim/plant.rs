//! The plant behind the simulated bus: axel-dyn's [`Simulator`] of Axel 2 on a slope,
//! tethered to an anchor, stepped at 1 ms with the drives' torques and the spool drive's
//! reel-rate command (axel-dyn's torque-limited rate servo: above `torque_max / r_drum` of
//! tension the drum slips and pays out).
//!
//! axel-dyn's scenario has one motor mode for both wheels, so the two wheel drives' torques
//! are averaged (no differential steering in this plant). The anchor is fixed in the plant:
//! an anchor-slip fault is what the anchor rover reports on the bus, not a moved anchor.
//!
//! May touch: axel-dyn.

use axel_dyn::{MotorMode, Rover, Scenario, Simulator, SpoolDrive, TetherSpool};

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
    sim: Simulator,
    out: PlantOutput,
    drum_radius: f64,
}

impl Plant {
    /// Axel 2 (`Rover::axel2`) on `slope` \[rad\] hanging on `tether_length` \[m\].
    pub fn axel2(slope: f64, tether_length: f64, dt: f64) -> Result<Self> {
        let rover = Rover::axel2();
        let scenario = Scenario::tethered_slope(&rover, slope, tether_length);
        Self::new(rover, &scenario, dt)
    }

    /// A plant from a rover (with a motorised spool) and a tethered scenario.
    pub fn new(rover: Rover, scenario: &Scenario, dt: f64) -> Result<Self> {
        let sim = Simulator::new(&rover, scenario, dt)?;
        let TetherSpool::Motorized { drum_radius, .. } = rover.spool else {
            return Err(crate::HwError::InvalidParameter {
                name: "rover.spool",
                value: "body_winch".into(),
                reason: "the hardware plant needs a motorised spool (Axel 2)",
            });
        };
        let mut p = Self {
            rover,
            sim,
            out: PlantOutput {
                tension: 0.0,
                wheels: [(0.0, 0.0); 2],
                caster: (0.0, 0.0),
                spool: (0.0, 0.0),
                x: 0.0,
                beta: 0.0,
            },
            drum_radius,
        };
        p.fill(0.0);
        Ok(p)
    }

    fn fill(&mut self, tension: f64) {
        let s = *self.sim.state();
        let (q, qd) = (&s.q, &s.qd);
        self.out = PlantOutput {
            tension,
            wheels: [(q[IPHI1], qd[IPHI1]), (q[IPHI2], qd[IPHI2])],
            caster: (q[ITHETA_C], qd[ITHETA_C]),
            spool: (s.tether_length, s.reel_speed),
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
        self.sim.time()
    }

    /// Settles the rover on its tether with the scenario's holds (before the bus starts),
    /// for `seconds`.
    pub fn settle(&mut self, seconds: f64) -> Result<()> {
        let mut tension = 0.0;
        for _ in 0..(seconds / self.sim.dt()).round() as usize {
            tension = self.sim.step().tension;
        }
        self.fill(tension);
        Ok(())
    }

    /// One step with wheel torque (both wheels), caster torque \[N·m\] and reel-rate
    /// command \[m/s\] (positive pays out).
    pub fn step(
        &mut self,
        wheel_torque: f64,
        caster_torque: f64,
        reel_rate: f64,
    ) -> Result<PlantOutput> {
        self.sim.set_wheels(MotorMode::Torque {
            torque: wheel_torque,
        })?;
        self.sim.set_caster(MotorMode::Torque {
            torque: caster_torque,
        })?;
        self.sim.set_spool(SpoolDrive::Rate { rate: reel_rate })?;
        // The tension at the step's start (the sensor's sample lags the state by one step).
        let tension = self.sim.step().tension;
        self.fill(tension);
        Ok(self.out)
    }
}
