//! The plant behind the simulated bus: axel-dyn's [`Simulator`] of Axel 2 on a slope,
//! tethered to an anchor, stepped at 1 ms with each drive's own torque and the spool drive's
//! reel-rate command (axel-dyn's torque-limited rate servo: above `torque_max / r_drum` of
//! tension the drum slips and pays out).
//!
//! The model is axel-dyn's whole multiple-model system (thesis §4.2, Eq. 4.20): the rover is
//! a body on the slope plane with position `(x, y)` (thesis frame: x up-slope, y across, z
//! into the slope), heading α, body pitch β, the two wheel angles and the caster arm. Each
//! wheel drive's torque goes to its own wheel ([`Simulator::set_wheel_modes`]), so unequal
//! torques steer (differential steering). What that model assumes, in its own docs
//! (`simulator.rs`): the wheels roll without slipping while the friction cones allow (the
//! no-slip one-forms of Eq. 4.32: two longitudinal, one lateral), and slip by the power
//! dissipation principle (Coulomb friction `μ nᵢ` per wheel, lateral included) when they
//! do not; gravity's in-plane part `m g sin θ_s` acts down-slope (−x); the caster tip drags
//! on the ground with Coulomb friction; the tether is a unilateral spring–damper from the
//! caster tip along the unit vector to its anchor point. Straight down the fall line with
//! equal torques, that is the sagittal model the plant was before (same physics, same state).
//!
//! The anchor point is a₀ until [`Plant::wrap`] moves it to an intermediate anchor the
//! tether wraps (the plan's): the tether from a₀ to the wrap point then lies still on the
//! ground (no friction or stretch on it), and the free segment beyond pulls the rover. An
//! anchor-slip fault is what the anchor rover reports on the bus, not a moved anchor.
//!
//! May touch: axel-dyn.

use axel_dyn::{MotorMode, Rover, Scenario, Simulator, SpoolDrive, TetherSpool};

use crate::error::Result;

/// Indices into q (Eq. 4.20).
const IX: usize = 0;
const IY: usize = 1;
const IALPHA: usize = 2;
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
    /// Reeled-out length \[m\] (from a₀, wraps included) and its rate \[m/s\].
    pub spool: (f64, f64),
    /// Rover (axle centre) position up the slope, thesis frame \[m\].
    pub x: f64,
    /// Rover (axle centre) position across the slope, thesis frame \[m\].
    pub y: f64,
    /// Heading α \[rad\]: the caster arm points along `(cos α, sin α)` in the slope plane
    /// (α = 0 up-slope); positive wheel rates roll the rover the other way (backwards).
    pub heading: f64,
    /// Body pitch β \[rad\].
    pub beta: f64,
}

impl PlantOutput {
    /// The rover's position in the slope plane, thesis frame (x up-slope, y across) \[m\].
    pub fn p_in_slope(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// The tethered rover.
#[derive(Debug, Clone)]
pub struct Plant {
    rover: Rover,
    sim: Simulator,
    out: PlantOutput,
    drum_radius: f64,
    /// Tether lying from a₀ to the current anchor point over the wraps \[m\].
    wrapped_m: f64,
    /// The first anchor a₀ (slope frame).
    anchor0: Option<[f64; 3]>,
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
                y: 0.0,
                heading: 0.0,
                beta: 0.0,
            },
            drum_radius,
            wrapped_m: 0.0,
            anchor0: scenario.anchor_in_slope,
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
            spool: (s.tether_length + self.wrapped_m, s.reel_speed),
            x: q[IX],
            y: q[IY],
            heading: q[IALPHA],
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

    /// The point the tether pulls from now (a₀ or the last wrap), slope frame, if tethered.
    pub fn anchor_in_slope(&self) -> Option<[f64; 3]> {
        self.sim.anchor_in_slope()
    }

    /// The first anchor a₀ (slope frame), if tethered.
    pub fn anchor0_in_slope(&self) -> Option<[f64; 3]> {
        self.anchor0
    }

    /// The tether wraps an intermediate anchor at `point_in_slope` (slope frame, on the
    /// ground: z = −r_w like a₀): from the next step the free segment starts there, and the
    /// tether from the previous anchor point to it (their straight distance) lies still. The
    /// reeled-out length is kept. Errors if untethered, not finite, or if the tether out
    /// does not reach the point.
    pub fn wrap(&mut self, point_in_slope: [f64; 2]) -> Result<()> {
        let bad = |value: String, reason| crate::HwError::InvalidParameter {
            name: "wrap point",
            value,
            reason,
        };
        let Some(prev) = self.sim.anchor_in_slope() else {
            return Err(bad(
                format!("{point_in_slope:?}"),
                "the plant has no tether",
            ));
        };
        let p = [point_in_slope[0], point_in_slope[1], prev[2]];
        let lie = (p[0] - prev[0]).hypot(p[1] - prev[1]);
        let free = self.sim.unreeled(self.sim.state()) - lie;
        if !(lie.is_finite() && free > 0.0) {
            return Err(bad(
                format!("{point_in_slope:?}"),
                "the wrap point must be finite and within the tether out",
            ));
        }
        self.sim.set_anchor(p, free)?;
        self.wrapped_m += lie;
        Ok(())
    }

    /// One step with each wheel's torque (left, right), the caster torque \[N·m\] and the
    /// reel-rate command \[m/s\] (positive pays out).
    pub fn step(
        &mut self,
        wheel_torques: [f64; 2],
        caster_torque: f64,
        reel_rate: f64,
    ) -> Result<PlantOutput> {
        let [left, right] = wheel_torques.map(|torque| MotorMode::Torque { torque });
        self.sim.set_wheel_modes(left, right)?;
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
