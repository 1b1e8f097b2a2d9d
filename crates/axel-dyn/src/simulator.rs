//! Time simulation of the multiple-model Axel system (thesis §4.2): motors, the unilateral
//! tether (Eq. 4.29, spring–damper as suggested after Eq. 4.14, stiffness `EA / l_t` and a
//! damping ratio, its rating checked every step), the Axel 2 spool drum, the caster-tip contact
//! (Eq. 4.27), the no-slip constraints with Lagrange multipliers (Eq. 4.13) and the power
//! dissipation principle for slip (Eq. 4.18–4.19), integrated in time.
//!
//! Entry points: [`Simulator`] (built from a [`Rover`] and a [`Scenario`]; one
//! [`Simulator::evaluate`] is one PDP evaluation, one [`Simulator::step`] one integrator
//! step), [`State`], [`Evaluation`]. The set-up lives in `scenario.rs`, the recorded run
//! (`simulate` → `Trajectory`) in `trajectory.rs`.
//!
//! Integrator: classic fixed-step RK4 on `(q, q̇, l_t, l̇_t)` by default ([`Integrator`]; a
//! semi-implicit Euler with one evaluation per step is the fast alternative). Why: the model
//! is smooth between
//! mode switches, RK4 conserves energy to ~1e-9 relative over 10 s at `dt = 1 ms` (the energy
//! test), and a fixed step keeps runs deterministic and the cost per step constant. The
//! no-slip one-forms are imposed at acceleration level (Eq. 4.12) with Baumgarte velocity
//! stabilisation `J q̈ = −J̇ q̇ − γ J q̇` (γ = min(100, 0.5/dt) s⁻¹), which removes the drift
//! of the velocity constraints that RK4 would otherwise accumulate. The tether's slack↔taut
//! switch (where the damper force jumps) and the caster tip's touch-down are located by
//! event detection: a step that changes the sign of a switching function is split at the
//! crossing (regula falsi on the step fraction) so that no RK4 step straddles the kink.
//!
//! Eq. 4.27 as printed (`−r_w − (r_b + 2 l_c) sin(β + θ_c) ≥ 0`) is the tip's z coordinate of
//! Eq. 4.28 in the thesis frame (z into the slope), where "above the ground" is `z ≤ 0`; the
//! constraint applied here is the tip height `r_w + L_c sin ψ ≥ 0` (the printed sign flipped).
//!
//! The body winch reels where the tether leaves the drum, `l_t = l_t0 + r_b (θ_c − θ_c0)`
//! (not the printed `l_t0 − β r_b`; derivation in `constraints.rs`), so the drum torque loads
//! the caster motor and a rigid rotation of the rover reels nothing.
//!
//! Model choices the thesis leaves open (documented assumptions):
//! - Wheel normal loads (the thesis takes one `n` for both): their sum balances the forces
//!   across the slope, `n₁ + n₂ = m g cos θ_s + T u_z − N_tip` (weight, tether pull into the
//!   slope, minus what the caster tip carries), and their difference the roll moment about
//!   the heading line on the ground, `w_b (n₁ − n₂) = Σ hᵢ Fᵢ·â₁` over the in-plane forces
//!   `Fᵢ` along the axle `â₁` (toward wheel 1) at their heights `hᵢ` above the slope: the
//!   weight of the axle bodies at `r_w`, of the arm at `r_w + (r_b + l_c) sin ψ`, the tether
//!   at the tip `r_w + L_c sin ψ` (the arm and tip lie on the centre line, so their normal
//!   forces have no roll arm). Quasi-static: inertial load transfer is neglected. A load
//!   that would go negative is zero: the wheel has lifted off ([`EventKind::WheelLiftOff`]);
//!   when the other wheel still bears load the axle is rolling over it
//!   ([`EventKind::TipOver`]), which the planar model (axle in the slope plane, Eq. 4.20)
//!   cannot follow further — results after a tip-over event are outside the model.
//! - The caster tip contact is a stiff spring–damper normal to the slope (Eq. 4.27 as a
//!   penalty) with Coulomb drag `μ_c N_tip` against the tip's in-plane velocity, regularised
//!   below [`TIP_DRAG_SPEED`] (`F = −μ_c N v / √(|v|² + v₀²)`), not a multiple-model contact.
//! - The Axel 2 spool is a drum degree of freedom with a torque-limited motor (see
//!   `Simulator::spool_dynamics`).
//!
//! May touch: nalgebra, [`crate::lagrangian`], [`crate::constraints`], [`crate::slip`],
//! [`Scenario`] and [`Rover`] (read only), the crate error type.

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::constraints::{
    caster_tip, no_slip_jdot_qd, no_slip_one_forms, no_slip_times, tip_distance_gradient,
    winch_reel_gradient, winch_reeled,
};
use crate::error::{DynError, Result};
use crate::lagrangian::{
    IALPHA, IBETA, IPHI1, IPHI2, ITHETA_C, IX, IY, Mat7, Model, NQ, Trig, Vec7,
};
use serde::{Deserialize, Serialize};

use crate::rover::{MIN_TETHER_SPRING_M, Rover, TetherSpool};
use crate::scenario::{Integrator, MotorMode, OverloadPolicy, Scenario, SpoolDrive};
use crate::slip::{ContactProblem, SlipState, WheelForces};

/// The integrated state: coordinates, velocities and the unreeled tether length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Generalized coordinates `q` (Eq. 4.20).
    pub q: Vec7,
    /// Generalized velocities `q̇`.
    pub qd: Vec7,
    /// Axel 2: unreeled tether length `l_t` \[m\]; Axel 1: `l_t0` (then
    /// `l_t = l_t0 + r_b (θ_c − θ_c0)`, see [`Simulator::unreeled`]).
    pub tether_length: f64,
    /// Axel 2: reel speed `l̇_t` of the spool \[m/s\] (positive pays out); Axel 1: 0.
    pub reel_speed: f64,
}

/// Something that happened during a run (recorded by [`Simulator::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time of the step at whose start it was seen \[s\].
    pub time_s: f64,
    /// What happened.
    pub kind: EventKind,
}

/// The kinds of [`Event`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventKind {
    /// The tension exceeded the tether's rating (`tension_n` is the tension seen).
    TetherOverload {
        /// Tension \[N\].
        tension_n: f64,
    },
    /// The tether broke after an overload ([`crate::OverloadPolicy::Break`]); no tension after.
    TetherBroke,
    /// A wheel's normal load reached zero (0 left, 1 right).
    WheelLiftOff {
        /// Which wheel (0 left, 1 right).
        wheel: u8,
    },
    /// A lifted wheel bears load again.
    WheelTouchDown {
        /// Which wheel (0 left, 1 right).
        wheel: u8,
    },
    /// The roll moment lifted `wheel` while the other still bears load: the axle tips over
    /// the other wheel's contact (the planar model's validity ends here).
    TipOver {
        /// The wheel that lifted (0 left, 1 right).
        wheel: u8,
    },
}

/// One evaluation of the multiple-model dynamics at a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Accelerations `q̈` (Eq. 4.11 or 4.19).
    pub qdd: Vec7,
    /// Axel 2: acceleration of the spool `l̈_t` \[m/s²\] (positive pays out); Axel 1: 0.
    pub reel_accel: f64,
    /// Axel 2: spool motor torque at the drum after saturation \[N·m\] (positive pays out).
    pub spool_torque: f64,
    /// Tether tension \[N\] (zero when slack).
    pub tension: f64,
    /// Active slip state chosen by the power dissipation principle.
    pub slip: SlipState,
    /// Wheel friction forces \[N\].
    pub forces: WheelForces,
    /// Normal load of each wheel `nᵢ` \[N\] (left, right), zero when lifted off.
    pub normal: [f64; 2],
    /// Caster-tip normal force \[N\].
    pub tip_force: f64,
    /// Motor torques after saturation \[N·m\]: left wheel τ₁, right wheel τ₂, caster τ_c.
    pub motor_torque: [f64; 3],
}

/// Fixed-step simulator of one rover in one scenario.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    scenario: Scenario,
    spool: TetherSpool,
    wheel_friction: f64,
    caster_friction: f64,
    wheel_torque_max: f64,
    caster_torque_max: f64,
    /// Tether rigidity `EA` \[N\], damping ratio ζ, the rover's mass \[kg\] and rating \[N\].
    tether_rigidity: f64,
    tether_zeta: f64,
    total_mass: f64,
    tether_rating: f64,
    hold: [f64; 3],
    /// Each wheel motor's mode (left τ₁, right τ₂): the scenario's one mode for both unless
    /// [`Simulator::set_wheel_modes`] drives them apart (differential steering).
    wheel_modes: [MotorMode; 2],
    /// The spool command (changeable between steps, [`Simulator::set_spool`]).
    spool_drive: SpoolDrive,
    /// Whether the tether has broken ([`crate::OverloadPolicy::Break`]).
    broken: bool,
    /// What happened so far.
    events: Vec<Event>,
    /// Whether the tension was above the rating at the last step's start (an overload is
    /// recorded once, when it begins).
    overloaded: bool,
    /// Whether each wheel bore load at the last step's start (for lift-off events; a rover
    /// starts on its wheels, so a pose that cannot bear load reports at the first step).
    loaded: [bool; 2],
    /// Caster angle at t = 0, the body winch's reference (`l_t = l_t0` there).
    theta_c0: f64,
    /// `(sin θ_s, cos θ_s)` of the model's slope.
    slope_sin_cos: (f64, f64),
    /// The switching functions at the current state.
    switch_now: [f64; 2],
    dt: f64,
    gamma: f64,
    stick_speed: f64,
    time: f64,
    state: State,
}

/// Speed below which the caster tip's Coulomb drag is regularised \[m/s\] (module doc).
pub const TIP_DRAG_SPEED: f64 = 0.01;

/// Time constant of the spool's rate servo \[s\] (see `Simulator::spool_dynamics`).
pub const SPOOL_SERVO_S: f64 = 0.01;

/// Iterations of the regula-falsi event search.
const EVENT_ITERS: usize = 30;

impl Simulator {
    /// A simulator at the scenario's initial state with time step `dt` \[s\].
    pub fn new(rover: &Rover, scenario: &Scenario, dt: f64) -> Result<Self> {
        rover.validate()?;
        scenario.validate()?;
        if rover.caster_mass <= 0.0 {
            return Err(DynError::InvalidParameter {
                name: "caster_mass",
                value: rover.caster_mass,
                reason: "must be > 0 for the dynamic model (the mass matrix is singular otherwise)",
            });
        }
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(DynError::InvalidParameter {
                name: "dt",
                value: dt,
                reason: "must be finite, > 0 and <= 0.1 s",
            });
        }
        let q0 = Vec7::from(scenario.q0);
        let mut sim = Self {
            model: Model::new(rover, scenario.slope),
            scenario: scenario.clone(),
            spool: rover.spool,
            wheel_friction: rover.wheel_friction,
            caster_friction: rover.caster_friction,
            wheel_torque_max: rover.wheel_torque_max,
            caster_torque_max: rover.caster_torque_max,
            tether_rigidity: rover.tether_axial_rigidity,
            tether_zeta: rover.tether_damping_ratio,
            total_mass: rover.total_mass(),
            tether_rating: rover.tether_rating,
            hold: [q0[IPHI1], q0[IPHI2], q0[ITHETA_C]],
            wheel_modes: [scenario.wheels; 2],
            spool_drive: scenario.spool,
            broken: false,
            events: Vec::new(),
            overloaded: false,
            loaded: [true; 2],
            theta_c0: q0[ITHETA_C],
            slope_sin_cos: scenario.slope.sin_cos(),
            switch_now: [0.0; 2],
            dt,
            gamma: (0.5 / dt).min(100.0),
            stick_speed: (2.0 * rover.gravity * dt).max(1e-4),
            time: 0.0,
            state: State {
                q: q0,
                qd: Vec7::from(scenario.qd0),
                tether_length: scenario.tether_length,
                reel_speed: 0.0,
            },
        };
        sim.switch_now = sim.switching(&sim.state);
        Ok(sim)
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The current time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The time step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Replaces the spool command from the next step on (Axel 2's fourth motor: rate servo or
    /// drum torque; the tension-loop plant drives it step by step). Errors if not finite.
    pub fn set_spool(&mut self, drive: SpoolDrive) -> Result<()> {
        let v = match drive {
            SpoolDrive::Rate { rate } => rate,
            SpoolDrive::Torque { torque } => torque,
        };
        if !v.is_finite() {
            return Err(DynError::InvalidParameter {
                name: "spool",
                value: v,
                reason: "spool command must be finite",
            });
        }
        self.spool_drive = drive;
        Ok(())
    }

    /// Replaces the wheel motors' mode from the next step on (holds keep their t = 0 angles).
    pub fn set_wheels(&mut self, mode: MotorMode) -> Result<()> {
        let mut sc = self.scenario.clone();
        sc.wheels = mode;
        sc.validate()?;
        self.scenario.wheels = mode;
        self.wheel_modes = [mode; 2];
        Ok(())
    }

    /// Replaces the two wheel motors' modes separately from the next step on (left τ₁,
    /// right τ₂): differential steering. Equal modes are [`Simulator::set_wheels`].
    pub fn set_wheel_modes(&mut self, left: MotorMode, right: MotorMode) -> Result<()> {
        for mode in [left, right] {
            let mut sc = self.scenario.clone();
            sc.wheels = mode;
            sc.validate()?;
        }
        self.wheel_modes = [left, right];
        Ok(())
    }

    /// The wheel motors' modes (left, right).
    pub fn wheel_modes(&self) -> [MotorMode; 2] {
        self.wheel_modes
    }

    /// Moves the point the tether pulls from to `anchor_in_slope` (thesis frame) with
    /// `tether_length` \[m\] unreeled beyond it, from the next step on: the tether wraps an
    /// intermediate anchor (or unwraps). The reel speed is kept (the spool still pays out
    /// at its rate; only the free segment's start moves). Errors if not finite or negative.
    pub fn set_anchor(&mut self, anchor_in_slope: [f64; 3], tether_length: f64) -> Result<()> {
        let mut sc = self.scenario.clone();
        sc.anchor_in_slope = Some(anchor_in_slope);
        sc.tether_length = tether_length;
        sc.validate()?;
        self.scenario.anchor_in_slope = Some(anchor_in_slope);
        self.state.tether_length += tether_length - self.unreeled(&self.state);
        self.switch_now = self.switching(&self.state);
        Ok(())
    }

    /// The point the tether pulls from (thesis frame), if tethered.
    pub fn anchor_in_slope(&self) -> Option<[f64; 3]> {
        self.scenario.anchor_in_slope
    }

    /// Replaces the caster motor's mode from the next step on (holds keep their t = 0 angle).
    pub fn set_caster(&mut self, mode: MotorMode) -> Result<()> {
        let mut sc = self.scenario.clone();
        sc.caster = mode;
        sc.validate()?;
        self.scenario.caster = mode;
        Ok(())
    }

    /// Everything that happened so far (overloads, a broken tether), in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Whether the tether has broken.
    pub fn tether_broken(&self) -> bool {
        self.broken
    }

    /// Tether stiffness `k = EA / l_t` \[N/m\] and damping `2 ζ √(k m)` \[N·s/m\] at `l_t`.
    fn tether_spring(&self, unreeled: f64) -> (f64, f64) {
        let k = self.tether_rigidity / unreeled.max(MIN_TETHER_SPRING_M);
        (k, 2.0 * self.tether_zeta * (k * self.total_mass).sqrt())
    }

    /// The Lagrangian model in use.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Total energy `K + V` \[J\] of the current state (tether and tip springs excluded).
    pub fn energy(&self) -> f64 {
        self.model.energy(&self.state.q, &self.state.qd)
    }

    /// Caster tip position `ρ_c` at coordinates `q` (Eq. 4.28, thesis frame, z into the slope).
    pub fn caster_tip(&self, q: &Vec7) -> Vector3<f64> {
        self.tip(q)
    }

    /// Caster tip position `ρ_c` (Eq. 4.28, z into the slope).
    fn tip(&self, q: &Vec7) -> Vector3<f64> {
        caster_tip(&self.model, q[IX], q[IY], &Trig::of(q))
    }

    /// The unreeled tether length `l_t` at a state (Eq. 4.29; for the body winch
    /// `l_t = l_t0 + r_b (θ_c − θ_c0)`, reeled where the tether leaves the drum, constraints.rs).
    pub fn unreeled(&self, s: &State) -> f64 {
        match self.spool {
            TetherSpool::BodyWinch => {
                s.tether_length - winch_reeled(&self.model, s.q[ITHETA_C], self.theta_c0)
            }
            TetherSpool::Motorized { .. } => s.tether_length,
        }
    }

    /// Switching functions for event detection: tether stretch and caster-tip height.
    fn switching(&self, s: &State) -> [f64; 2] {
        let p = self.tip(&s.q);
        let stretch = match self.scenario.anchor_in_slope {
            Some(a) if !self.broken => (p - Vector3::from(a)).norm() - self.unreeled(s),
            _ => -1.0,
        };
        [stretch, -p[2]]
    }

    /// Motor torques `T = [0, 0, 0, 0, τ₁, τ₂, τ_c]` (§4.2.4), saturated at the limits.
    fn motor_torques(&self, q: &Vec7, qd: &Vec7) -> Vec7 {
        let drive = |mode: MotorMode, idx: usize, hold: f64, limit: f64| -> f64 {
            let t = match mode {
                MotorMode::Free => 0.0,
                MotorMode::Hold {
                    kp,
                    kd,
                    feedforward,
                } => feedforward - kp * (q[idx] - hold) - kd * qd[idx],
                MotorMode::Torque { torque } => torque,
            };
            t.clamp(-limit, limit)
        };
        let mut t = Vec7::zeros();
        t[IPHI1] = drive(
            self.wheel_modes[0],
            IPHI1,
            self.hold[0],
            self.wheel_torque_max,
        );
        t[IPHI2] = drive(
            self.wheel_modes[1],
            IPHI2,
            self.hold[1],
            self.wheel_torque_max,
        );
        t[ITHETA_C] = drive(
            self.scenario.caster,
            ITHETA_C,
            self.hold[2],
            self.caster_torque_max,
        );
        t
    }

    /// One evaluation of the multiple-model dynamics (one PDP step): forces, slip state and
    /// accelerations at state `s`.
    pub fn evaluate(&self, s: &State) -> Evaluation {
        let m = &self.model;
        let (q, qd) = (&s.q, &s.qd);
        let trig = Trig::of(q);
        let Trig { sp, cp, .. } = trig;
        let mass = m.mass_matrix_at(&trig);
        let motors = self.motor_torques(q, qd);
        let mut rhs =
            motors - m.coriolis_at(&trig, qd) - m.gravity_vector_at(&trig, self.slope_sin_cos);

        let l = m.tip_distance();
        let psid = qd[IBETA] + qd[ITHETA_C];
        let p = caster_tip(m, q[IX], q[IY], &trig);

        // Tether: unilateral spring–damper along the tether (Eq. 4.29, 4.14).
        let mut tension = 0.0;
        let mut tether_into_slope = 0.0;
        let mut tether_along_axle = 0.0;
        let anchor = self.scenario.anchor_in_slope.filter(|_| !self.broken);
        if let Some(a) = anchor {
            let d = p - Vector3::from(a);
            let dist = d.norm();
            let unreeled = self.unreeled(s);
            let stretch = dist - unreeled;
            if stretch > 0.0 && dist > 0.0 {
                let n = d / dist;
                // ∂e/∂q = n̂ · ∂ρ_c/∂q − ∂l_t/∂q (the winch reels with θ_c, constraints.rs).
                let mut de = tip_distance_gradient(m, &trig, &[n[0], n[1], n[2]]);
                if self.spool == TetherSpool::BodyWinch {
                    de -= winch_reel_gradient(m);
                }
                let mut rate = de.dot(qd);
                if let TetherSpool::Motorized { .. } = self.spool {
                    rate -= s.reel_speed;
                }
                let (k, c) = self.tether_spring(unreeled);
                tension = (k * stretch + c * rate).max(0.0);
                rhs -= de * tension;
                tether_into_slope = -tension * n[2];
                tether_along_axle = -tension * (n[0] * trig.sa - n[1] * trig.ca);
            }
        }

        // Caster-tip contact with the plane (Eq. 4.27 as a unilateral penalty).
        let height = m.r_w + l * sp;
        let mut tip_force = 0.0;
        if height < 0.0 {
            let hd = l * cp * psid;
            tip_force =
                (-self.scenario.tip_stiffness * height - self.scenario.tip_damping * hd).max(0.0);
            rhs[IBETA] += tip_force * l * cp;
            rhs[ITHETA_C] += tip_force * l * cp;
            if self.caster_friction > 0.0 {
                // Coulomb drag against the tip's in-plane velocity (regularised).
                let jx = tip_distance_gradient(m, &trig, &[1.0, 0.0, 0.0]);
                let jy = tip_distance_gradient(m, &trig, &[0.0, 1.0, 0.0]);
                let (vx, vy) = (jx.dot(qd), jy.dot(qd));
                let scale = self.caster_friction * tip_force
                    / (vx * vx + vy * vy + TIP_DRAG_SPEED * TIP_DRAG_SPEED).sqrt();
                rhs -= jx * (scale * vx) + jy * (scale * vy);
            }
        }

        let normal = self.wheel_loads(&trig, tether_into_slope, tether_along_axle, tip_force);

        // No-slip one-forms in the body frame (equivalent to Eq. 4.32).
        let jac = no_slip_one_forms(m, &trig);
        let jdot_qd = no_slip_jdot_qd(&trig, qd);

        let (qdd_free, minv_jt) = solve_mass(&mass, &rhs, &jac);
        let jm = |k: usize| no_slip_times(m, &trig, &minv_jt.column(k));
        let problem = ContactProblem {
            a: Matrix3::from_columns(&[jm(0), jm(1), jm(2)]),
            b: no_slip_times(m, &trig, &qdd_free) + jdot_qd,
            slip: no_slip_times(m, &trig, qd),
            mu_n: normal.map(|n| self.wheel_friction * n),
            gamma: self.gamma,
            stick_speed: self.stick_speed,
            horizon: self.dt,
        };
        let sol = problem.solve();
        let qdd = qdd_free + minv_jt * sol.forces.generalized();
        let (reel_accel, spool_torque) = self.spool_dynamics(s.reel_speed, tension);
        Evaluation {
            qdd,
            reel_accel,
            spool_torque,
            tension,
            slip: sol.state,
            forces: sol.forces,
            normal,
            tip_force,
            motor_torque: [motors[IPHI1], motors[IPHI2], motors[ITHETA_C]],
        }
    }

    /// Normal loads `(n₁, n₂)` from the force and roll balance across the slope (module doc),
    /// each clamped at zero (lifted off). `tether_into_slope` and `tether_along_axle` are the
    /// tether force's components into the slope and along the axle toward wheel 1 \[N\].
    fn wheel_loads(
        &self,
        t: &Trig,
        tether_into_slope: f64,
        tether_along_axle: f64,
        tip_force: f64,
    ) -> [f64; 2] {
        let m = &self.model;
        let (ss, cs) = self.slope_sin_cos;
        let total = m.total_mass() * m.g * cs + tether_into_slope - tip_force;
        // Gravity per kg along the axle toward wheel 1, â₁ = (sin α, −cos α, 0).
        let g_axle = -m.g * ss * t.sa;
        let h_arm = m.r_w + (m.r_b + m.l_c) * t.sp;
        let h_tip = m.r_w + m.tip_distance() * t.sp;
        let roll =
            g_axle * ((m.total_mass() - m.m_c) * m.r_w + m.m_c * h_arm) + tether_along_axle * h_tip;
        let diff = roll / m.w_b;
        [
            (0.5 * (total + diff)).max(0.0),
            (0.5 * (total - diff)).max(0.0),
        ]
    }

    /// Lift-off, touch-down and tip-over events from the loads at the step's start.
    fn record_wheel_events(&mut self, e: &Evaluation) {
        let now = e.normal.map(|n| n > 0.0);
        for w in 0..2 {
            if now[w] == self.loaded[w] {
                continue;
            }
            let wheel = w as u8;
            let kind = if now[w] {
                EventKind::WheelTouchDown { wheel }
            } else {
                EventKind::WheelLiftOff { wheel }
            };
            self.events.push(Event {
                time_s: self.time,
                kind,
            });
            if !now[w] && now[1 - w] {
                self.events.push(Event {
                    time_s: self.time,
                    kind: EventKind::TipOver { wheel },
                });
            }
        }
        self.loaded = now;
    }

    /// Axel 2's spool drum as a degree of freedom in length units: with `m_d = J_d / r_d²`,
    /// `m_d l̈_t = T + τ / r_d` (the tension pulls tether off the drum, the motor torque `τ`,
    /// positive paying out, saturates at `τ_max`). The rate servo commands
    /// `τ = r_d [−T + m_d (v_cmd − l̇_t) / τ_servo]`: the tension fed forward and a first-order
    /// approach to the commanded speed with time constant [`SPOOL_SERVO_S`], exact until
    /// `|τ|` reaches `τ_max`; beyond `T = τ_max / r_d` the drum pays out. The drum's inertia
    /// coupling to the body pitch (`J_d β̇ σ̇`) is neglected. Returns `(l̈_t, τ)`; Axel 1: zeros.
    fn spool_dynamics(&self, reel_speed: f64, tension: f64) -> (f64, f64) {
        let TetherSpool::Motorized {
            drum_radius: r,
            torque_max,
            rate_max,
            drum_inertia,
        } = self.spool
        else {
            return (0.0, 0.0);
        };
        let m_d = drum_inertia / (r * r);
        let torque = match self.spool_drive {
            SpoolDrive::Rate { rate } => {
                let v = rate.clamp(-rate_max, rate_max);
                r * (-tension + m_d * (v - reel_speed) / SPOOL_SERVO_S)
            }
            SpoolDrive::Torque { torque } => torque,
        }
        .clamp(-torque_max, torque_max);
        ((tension + torque / r) / m_d, torque)
    }

    /// State derivative at `s`.
    fn deriv(&self, s: &State) -> (State, Evaluation) {
        let e = self.evaluate(s);
        (
            State {
                q: s.qd,
                qd: e.qdd,
                tether_length: s.reel_speed,
                reel_speed: e.reel_accel,
            },
            e,
        )
    }

    /// One RK4 step of length `h` from `s`, with `k1` already known.
    fn rk4(&self, s: &State, k1: &State, h: f64) -> State {
        let add = |a: &State, k: &State, c: f64| State {
            q: a.q + k.q * c,
            qd: a.qd + k.qd * c,
            tether_length: a.tether_length + k.tether_length * c,
            reel_speed: a.reel_speed + k.reel_speed * c,
        };
        let avg = |a: f64, b1: f64, b2: f64, b3: f64, b4: f64| {
            a + (b1 + 2.0 * (b2 + b3) + b4) * (h / 6.0)
        };
        let (k2, _) = self.deriv(&add(s, k1, 0.5 * h));
        let (k3, _) = self.deriv(&add(s, &k2, 0.5 * h));
        let (k4, _) = self.deriv(&add(s, &k3, h));
        State {
            q: s.q + (k1.q + (k2.q + k3.q) * 2.0 + k4.q) * (h / 6.0),
            qd: s.qd + (k1.qd + (k2.qd + k3.qd) * 2.0 + k4.qd) * (h / 6.0),
            tether_length: avg(
                s.tether_length,
                k1.tether_length,
                k2.tether_length,
                k3.tether_length,
                k4.tether_length,
            ),
            reel_speed: avg(
                s.reel_speed,
                k1.reel_speed,
                k2.reel_speed,
                k3.reel_speed,
                k4.reel_speed,
            ),
        }
    }

    /// One step of length `h` from `s` with the scenario's integrator (`k1` = derivative at `s`).
    fn advance(&self, s: &State, k1: &State, h: f64) -> State {
        match self.scenario.integrator {
            Integrator::Rk4 => self.rk4(s, k1, h),
            Integrator::SemiImplicitEuler => {
                let qd = s.qd + k1.qd * h;
                let reel_speed = s.reel_speed + k1.reel_speed * h;
                State {
                    q: s.q + qd * h,
                    qd,
                    tether_length: s.tether_length + reel_speed * h,
                    reel_speed,
                }
            }
        }
    }

    /// Advances one time step `dt` (splitting it at tether or caster-tip events) and returns
    /// the evaluation at the step's start. A tension rising above the rating at a step's
    /// start is recorded as an [`Event`] ([`Simulator::events`]) once per overload; with
    /// [`crate::OverloadPolicy::Break`] the tether breaks there and pulls no more.
    pub fn step(&mut self) -> Evaluation {
        let s0 = self.state;
        let (mut k1, mut e0) = self.deriv(&s0);
        let over = !self.broken && e0.tension > self.tether_rating;
        if over && !self.overloaded {
            self.events.push(Event {
                time_s: self.time,
                kind: EventKind::TetherOverload {
                    tension_n: e0.tension,
                },
            });
            if self.scenario.on_overload == OverloadPolicy::Break {
                self.broken = true;
                self.events.push(Event {
                    time_s: self.time,
                    kind: EventKind::TetherBroke,
                });
                self.switch_now = self.switching(&s0);
                (k1, e0) = self.deriv(&s0);
            }
        }
        self.overloaded = over;
        self.record_wheel_events(&e0);
        let dt = self.dt;
        let mut s1 = self.advance(&s0, &k1, dt);
        let g0 = self.switch_now;
        let mut g1 = self.switching(&s1);
        let crossed = (0..2).find(|&i| (g0[i] > 0.0) != (g1[i] > 0.0));
        if let Some(i) = crossed {
            // Regula falsi (Illinois) on the fraction τ ∈ (0, 1) of the step.
            let (mut lo, mut hi) = (0.0, 1.0);
            let (mut glo, mut ghi) = (g0[i], g1[i]);
            let mut side = 0_i8;
            let mut tau = 0.5;
            for _ in 0..EVENT_ITERS {
                tau = if (ghi - glo).abs() > 0.0 {
                    (lo - glo * (hi - lo) / (ghi - glo)).clamp(lo, hi)
                } else {
                    0.5 * (lo + hi)
                };
                let g = self.switching(&self.advance(&s0, &k1, tau * dt))[i];
                if (g > 0.0) == (glo > 0.0) {
                    lo = tau;
                    glo = g;
                    if side == -1 {
                        ghi *= 0.5;
                    }
                    side = -1;
                } else {
                    hi = tau;
                    ghi = g;
                    if side == 1 {
                        glo *= 0.5;
                    }
                    side = 1;
                }
                if (hi - lo) < 1e-9 {
                    break;
                }
            }
            // Land just past the event, then finish the step with the new mode.
            let tau = hi.max(tau);
            let mid = self.advance(&s0, &k1, tau * dt);
            let rest = (1.0 - tau) * dt;
            s1 = if rest > 0.0 {
                let (km, _) = self.deriv(&mid);
                self.advance(&mid, &km, rest)
            } else {
                mid
            };
            g1 = self.switching(&s1);
        }
        self.state = s1;
        self.switch_now = g1;
        self.time += dt;
        e0
    }
}

/// The coordinates that couple to no other of their kind in `M(q)` (Eq. 4.21–4.25): the
/// wheel angles φ₁, φ₂ (coupled to β only) and the heading α (coupled to x and y only).
const LEAVES: [usize; 3] = [IPHI1, IPHI2, IALPHA];
/// The remaining coordinates, whose block of `M` is dense.
const CORE: [usize; 4] = [IX, IY, IBETA, ITHETA_C];

/// `(M⁻¹ rhs, M⁻¹ Jᵀ)` for the 7×7 mass matrix (symmetric positive definite for a validated
/// rover; the fast path of every evaluation). Uses the sparsity of `M`: the three [`LEAVES`]
/// are mutually uncoupled, so they are eliminated first (diagonal pivots) and the 4×4 Schur
/// complement over the [`CORE`] is factorised by an unrolled LDLᵀ; all four right-hand sides
/// (`rhs` and the rows of `J`) are solved together.
fn solve_mass(mass: &Mat7, rhs: &Vec7, jac: &SMatrix<f64, 3, NQ>) -> (Vec7, SMatrix<f64, NQ, 3>) {
    // Right-hand sides per coordinate: column 0 = rhs, columns 1..4 = Jᵀ.
    let b = |i: usize| [rhs[i], jac[(0, i)], jac[(1, i)], jac[(2, i)]];
    // Leaf pivots and couplings u_k = M[core, k], w_k = u_k / M_kk.
    let inv_leaf = LEAVES.map(|k| 1.0 / mass[(k, k)]);
    let u = LEAVES.map(|k| CORE.map(|c| mass[(c, k)]));
    let w: [[f64; 4]; 3] = std::array::from_fn(|k| u[k].map(|v| v * inv_leaf[k]));
    // Schur complement S = M_cc − Σ_k u_k w_kᵀ (lower triangle) and its LDLᵀ.
    let mut l = [[0.0_f64; 4]; 4];
    let mut d = [0.0_f64; 4];
    for j in 0..4 {
        let mut dj = mass[(CORE[j], CORE[j])];
        for k in 0..3 {
            dj -= u[k][j] * w[k][j];
        }
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        d[j] = dj;
        let inv = 1.0 / dj;
        for i in (j + 1)..4 {
            let mut v = mass[(CORE[i], CORE[j])];
            for k in 0..3 {
                v -= u[k][i] * w[k][j];
            }
            for k in 0..j {
                v -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = v * inv;
        }
    }
    // Reduced right-hand sides b_c − Σ_k u_k (b_k / M_kk).
    let bz = LEAVES.map(b);
    let mut x: [[f64; 4]; 4] = std::array::from_fn(|i| {
        let mut row = b(CORE[i]);
        for k in 0..3 {
            for (v, z) in row.iter_mut().zip(bz[k]) {
                *v -= w[k][i] * z;
            }
        }
        row
    });
    // Forward (L y = b), diagonal, backward (Lᵀ x = y) on the core.
    for i in 0..4 {
        for k in 0..i {
            let (lik, xk) = (l[i][k], x[k]);
            for (v, xv) in x[i].iter_mut().zip(xk) {
                *v -= lik * xv;
            }
        }
    }
    for (row, dk) in x.iter_mut().zip(d) {
        let inv = 1.0 / dk;
        for v in row.iter_mut() {
            *v *= inv;
        }
    }
    for i in (0..4).rev() {
        for k in (i + 1)..4 {
            let (lki, xk) = (l[k][i], x[k]);
            for (v, xv) in x[i].iter_mut().zip(xk) {
                *v -= lki * xv;
            }
        }
    }
    // Back to the leaves: x_k = (b_k − u_kᵀ x_c) / M_kk.
    let mut out = [[0.0_f64; 4]; NQ];
    for (i, &c) in CORE.iter().enumerate() {
        out[c] = x[i];
    }
    for (k, &z) in LEAVES.iter().enumerate() {
        let mut row = bz[k];
        for i in 0..4 {
            for (v, xv) in row.iter_mut().zip(x[i]) {
                *v -= u[k][i] * xv;
            }
        }
        out[z] = row.map(|v| v * inv_leaf[k]);
    }
    let qdd = Vec7::from_fn(|i, _| out[i][0]);
    let minv_jt = SMatrix::<f64, NQ, 3>::from_fn(|i, c| out[i][c + 1]);
    (qdd, minv_jt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_solve_matches_nalgebra_inverse_for_every_preset() {
        // The leaf elimination relies on the sparsity of M(q): check it on each preset at
        // several configurations against nalgebra's dense inverse.
        for rover in [Rover::axel1(), Rover::axel1_ledge(), Rover::axel2()] {
            let model = Model::new(&rover, 0.7);
            for k in 0..5 {
                let q = Vec7::from_fn(|i, _| ((3 * i + 7 * k) as f64).sin() * 2.5);
                let mass = model.mass_matrix(&q);
                let rhs = Vec7::from_fn(|i, _| ((i + k) as f64).cos() * 4.0);
                let jac = no_slip_one_forms(&model, &Trig::of(&q));
                let (x, mj) = solve_mass(&mass, &rhs, &jac);
                let inv = mass.try_inverse().unwrap();
                assert!((x - inv * rhs).amax() < 1e-9 * (1.0 + (inv * rhs).amax()));
                assert!((mj - inv * jac.transpose()).amax() < 1e-9);
            }
        }
    }

    #[test]
    fn ldlt_solve_matches_nalgebra_inverse() {
        let model = Model::new(&Rover::axel2(), 0.4);
        let q = Vec7::from_column_slice(&[0.1, 0.2, 0.9, -0.4, 0.3, 0.8, 1.7]);
        let mass = model.mass_matrix(&q);
        let rhs = Vec7::from_column_slice(&[1.0, -2.0, 0.5, 3.0, -1.0, 0.25, 2.0]);
        let jac = SMatrix::<f64, 3, NQ>::from_fn(|i, j| ((i * 7 + j) as f64).sin());
        let (x, mj) = solve_mass(&mass, &rhs, &jac);
        let inv = mass.try_inverse().unwrap();
        assert!((x - inv * rhs).amax() < 1e-10);
        assert!((mj - inv * jac.transpose()).amax() < 1e-10);
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn cross_slope_stick_slip_boundary_is_mu_equals_tan_slope_on_both_wheels(
            slope_deg in 5.0..40.0_f64, // below both presets' tip-over (≈ 49°, 58°)
            uphill_left in proptest::bool::ANY,
            preset in 0..2_usize,
        ) {
            // Heading across the slope at rest, untethered, arm straight up (so its weight
            // has no yaw moment): gravity's in-plane part lies along the axle, the free
            // wheels transmit nothing along the heading, so the wheels hold iff
            // μ (n₁ + n₂) ≥ m g sin θ_s, i.e. μ ≥ tan θ_s, whatever the (unequal) split of
            // the load; just below, both wheels slip together.
            let mut rover = [Rover::axel1(), Rover::axel2()][preset].clone();
            let slope = slope_deg.to_radians();
            let mut sc = Scenario::lateral_slope(slope);
            let half_pi = std::f64::consts::FRAC_PI_2;
            sc.q0[IALPHA] = if uphill_left { half_pi } else { -half_pi };
            let mu_star = slope.tan();
            let at = |rover: &Rover| {
                let sim = Simulator::new(rover, &sc, 1e-3).unwrap();
                sim.evaluate(sim.state())
            };
            rover.wheel_friction = mu_star * (1.0 + 1e-3);
            let hold = at(&rover);
            prop_assert_eq!(hold.slip, SlipState::NoSlip);
            let [n1, n2] = hold.normal;
            let weight_across = rover.weight() * slope.cos();
            prop_assert!((n1 + n2 - weight_across).abs() < 1e-9 * weight_across);
            // Load moves to the downhill wheel, and at the boundary BOTH wheels' forces fill
            // their own cones μ nᵢ (the uphill one with less): neither slips first.
            prop_assert!(if uphill_left { n1 < n2 } else { n1 > n2 }, "{n1} {n2}");
            let f = hold.forces;
            let mu = rover.wheel_friction;
            for (fx, fy, n) in [(f.f1x, f.f1y, n1), (f.f2x, f.f2y, n2)] {
                let used = fx.hypot(fy) / (mu * n);
                prop_assert!(used <= 1.0 + 1e-9 && used > 0.99, "cone use {used}");
            }
            rover.wheel_friction = mu_star * (1.0 - 1e-3);
            prop_assert_eq!(at(&rover).slip, SlipState::BothSlip);
        }
    }

    #[test]
    fn uphill_wheel_lifts_where_the_centre_of_mass_passes_the_downhill_contact() {
        // Static stability of the two-wheeled axle across the slope (arm straight up, high
        // friction, untethered): it tips when tan θ_s = w_b / h_cm, h_cm the height of the
        // centre of mass above the slope (axle bodies at r_w, arm at r_w + r_b + l_c).
        let mut rover = Rover::axel1();
        rover.wheel_friction = 5.0;
        let m = rover.total_mass();
        let h_arm = rover.wheel_radius + rover.body_radius + rover.caster_half_length();
        let h_cm = ((m - rover.caster_mass) * rover.wheel_radius + rover.caster_mass * h_arm) / m;
        let tip_deg = (rover.half_wheel_base() / h_cm).atan().to_degrees();
        let events = |slope_deg: f64| {
            let sc = Scenario::lateral_slope(slope_deg.to_radians());
            let mut sim = Simulator::new(&rover, &sc, 1e-3).unwrap();
            sim.step();
            sim.events().to_vec()
        };
        assert!(events(tip_deg - 0.2).is_empty());
        let over = events(tip_deg + 0.2);
        // α = π/2: the axle toward wheel 1 (left) points up the slope.
        assert_eq!(
            over.iter().map(|e| e.kind).collect::<Vec<_>>(),
            vec![
                EventKind::WheelLiftOff { wheel: 0 },
                EventKind::TipOver { wheel: 0 }
            ]
        );
    }

    #[test]
    fn caster_drag_decelerates_a_coasting_rover_by_mu_c_n_tip() {
        // Flat ground, free wheels rolling, caster held with its tip on the ground: without
        // drag the rover coasts; with drag μ_c the tip force μ_c N_tip brakes it, and the
        // loss of kinetic energy per metre equals μ_c N_tip (the tip slides at the axle's
        // speed when the chassis does not pitch).
        let psi = -(Rover::axel1().wheel_radius / Rover::axel1().caster_length).asin() - 0.002;
        let run = |mu_c: f64| {
            let mut rover = Rover::axel1();
            rover.caster_friction = mu_c;
            let mut sc = Scenario::lateral_slope(0.0);
            sc.q0[IALPHA] = 0.0;
            sc.q0[ITHETA_C] = psi;
            sc.qd0[IX] = 0.5;
            sc.qd0[IPHI1] = -0.5 / rover.wheel_radius;
            sc.qd0[IPHI2] = -0.5 / rover.wheel_radius;
            let j = rover.caster_inertia()
                + rover.caster_mass * (rover.body_radius + rover.caster_half_length()).powi(2);
            let w = 300.0_f64;
            sc.caster = MotorMode::Hold {
                kp: j * w * w,
                kd: 2.0 * j * w,
                feedforward: 0.0,
            };
            let mut sim = Simulator::new(&rover, &sc, 1e-4).unwrap();
            // Let the tip contact settle, then measure over 0.2 s.
            for _ in 0..2000 {
                sim.step();
            }
            let (e0, x0) = (sim.energy(), sim.state().q[IX]);
            let mut tip = 0.0;
            for _ in 0..2000 {
                tip += sim.step().tip_force;
            }
            let (e1, x1) = (sim.energy(), sim.state().q[IX]);
            ((e0 - e1) / (x1 - x0), tip / 2000.0, x1 - x0)
        };
        let (loss0, _, dx0) = run(0.0);
        assert!(
            dx0 > 0.05 && loss0.abs() < 1e-2,
            "frictionless coast lost {loss0} J/m"
        );
        let (loss, n_tip, dx) = run(0.5);
        assert!(dx > 0.0 && n_tip > 1.0);
        assert!(
            (loss / (0.5 * n_tip) - 1.0).abs() < 0.03,
            "{loss} J/m vs {}",
            0.5 * n_tip
        );
    }
}
