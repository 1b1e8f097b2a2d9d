//! A simulated run recorded sample by sample ([`Trajectory`], with CSV output) and
//! [`simulate`], which runs a [`Simulator`] for a fixed time and records every step.
//!
//! Entry points: [`simulate`] → [`Trajectory`] ([`Trajectory::write_csv`]).
//!
//! May touch: [`Simulator`], [`Scenario`], [`Rover`] (read only), `std::io`, the crate error type.

use std::io::Write;
use std::ops::ControlFlow;

use crate::error::{DynError, Result};
use crate::lagrangian::NQ;
use crate::rover::Rover;
use crate::scenario::OverloadPolicy;
use crate::scenario::Scenario;
use crate::simulator::{Evaluation, Event, EventKind, Simulator, State};
use crate::slip::{SlipState, WheelForces};

/// A simulated run: per sample the time, state, tether tension and slip state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Coordinates `q` per sample.
    pub q: Vec<[f64; NQ]>,
    /// Velocities `q̇` per sample.
    pub qd: Vec<[f64; NQ]>,
    /// Tether tension per sample \[N\].
    pub tension: Vec<f64>,
    /// Unreeled tether length `l_t` per sample \[m\].
    pub tether_length: Vec<f64>,
    /// Active slip state per sample.
    pub slip: Vec<SlipState>,
    /// Wheel friction forces per sample \[N\].
    pub forces: Vec<WheelForces>,
    /// Normal load of each wheel per sample \[N\] (left, right; zero when lifted off).
    pub normal: Vec<[f64; 2]>,
    /// Events of the run (tether overload, broken tether), in time order.
    pub events: Vec<Event>,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Writes the trajectory as CSV: `t, q (7), q̇ (7), tension_n, tether_length_m, slip,
    /// f1x, f1y, f2x, f2y, n1, n2` (SI units, the slip state by name).
    pub fn write_csv<W: Write>(&self, mut w: W) -> Result<()> {
        let io = |source| DynError::Write { source };
        writeln!(
            w,
            "t,x,y,alpha,beta,phi1,phi2,theta_c,xd,yd,alphad,betad,phi1d,phi2d,theta_cd,\
             tension_n,tether_length_m,slip,f1x_n,f1y_n,f2x_n,f2y_n,n1_n,n2_n"
        )
        .map_err(io)?;
        for k in 0..self.len() {
            write!(w, "{}", self.time[k]).map_err(io)?;
            for v in self.q[k].iter().chain(&self.qd[k]) {
                write!(w, ",{v}").map_err(io)?;
            }
            let f = self.forces[k];
            let [n1, n2] = self.normal[k];
            writeln!(
                w,
                ",{},{},{},{},{},{},{},{n1},{n2}",
                self.tension[k],
                self.tether_length[k],
                self.slip[k].as_str(),
                f.f1x,
                f.f1y,
                f.f2x,
                f.f2y
            )
            .map_err(io)?;
        }
        w.flush().map_err(io)
    }
}

/// The most steps [`simulate`] records: every step keeps about 170 bytes, so 1e7 steps hold
/// about 1.7 GB; longer runs are refused before anything is allocated.
const MAX_RECORDED_STEPS: f64 = 1e7;

/// Simulates `rover` in `scenario` for `seconds` with fixed step `dt` \[s\] (RK4 with event
/// detection); the trajectory holds the initial state and every step. A tension above the
/// tether's rating stops the run with [`DynError::TetherOverload`] unless the scenario's
/// `on_overload` is `break` (then the trajectory goes on with a broken tether and records
/// both events).
pub fn simulate(rover: &Rover, scenario: &Scenario, seconds: f64, dt: f64) -> Result<Trajectory> {
    simulate_with_progress(rover, scenario, seconds, dt, &mut |_, _| {
        ControlFlow::Continue(())
    })
}

/// [`simulate`] reporting `(steps done, steps in all)` after every step to `progress`, which
/// may stop the run by returning `ControlFlow::Break(())` ([`DynError::Cancelled`]).
pub fn simulate_with_progress(
    rover: &Rover,
    scenario: &Scenario,
    seconds: f64,
    dt: f64,
    progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
) -> Result<Trajectory> {
    if !(seconds.is_finite() && seconds >= 0.0) {
        return Err(DynError::InvalidParameter {
            name: "seconds",
            value: seconds,
            reason: "must be finite and >= 0",
        });
    }
    let mut sim = Simulator::new(rover, scenario, dt)?;
    let steps_f = (seconds / dt).round();
    if steps_f > MAX_RECORDED_STEPS {
        return Err(DynError::InvalidParameter {
            name: "seconds",
            value: seconds,
            reason: "more than 1e7 recorded steps (about 1.7 GB); raise dt or shorten the run",
        });
    }
    let steps = steps_f as usize;
    let mut traj = Trajectory::default();
    let cap = steps + 1;
    traj.time.reserve(cap);
    traj.q.reserve(cap);
    traj.qd.reserve(cap);
    let record = |traj: &mut Trajectory, sim: &Simulator, s: &State, e: &Evaluation, t: f64| {
        traj.time.push(t);
        traj.q.push(s.q.into());
        traj.qd.push(s.qd.into());
        traj.tension.push(e.tension);
        traj.tether_length.push(sim.unreeled(s));
        traj.slip.push(e.slip);
        traj.forces.push(e.forces);
        traj.normal.push(e.normal);
    };
    for k in 0..steps {
        let before = *sim.state();
        let e = sim.step();
        record(&mut traj, &sim, &before, &e, k as f64 * dt);
        if progress(k + 1, steps).is_break() {
            return Err(DynError::Cancelled {
                time_s: (k + 1) as f64 * dt,
            });
        }
        if scenario.on_overload == OverloadPolicy::Stop
            && let Some(&Event {
                time_s,
                kind: EventKind::TetherOverload { tension_n },
            }) = sim.events().first()
        {
            return Err(DynError::TetherOverload {
                time_s,
                tension_n,
                rating_n: rover.tether_rating,
            });
        }
    }
    traj.events = sim.events().to_vec();
    let last = *sim.state();
    let e = sim.evaluate(&last);
    record(&mut traj, &sim, &last, &e, steps as f64 * dt);
    Ok(traj)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_sees_every_step_and_can_stop_the_run() {
        let rover = Rover::axel1();
        let scenario = Scenario::tethered_slope(&rover, 0.5, 5.0);
        let mut seen = Vec::new();
        let traj = simulate_with_progress(&rover, &scenario, 0.02, 1e-3, &mut |k, n| {
            seen.push((k, n));
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(seen, (1..=20).map(|k| (k, 20)).collect::<Vec<_>>());
        let plain = simulate(&rover, &scenario, 0.02, 1e-3).unwrap();
        assert_eq!(traj.tension, plain.tension);
        let err = simulate_with_progress(&rover, &scenario, 0.02, 1e-3, &mut |k, _| {
            if k == 7 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap_err();
        assert!(
            matches!(err, DynError::Cancelled { time_s } if (time_s - 7e-3).abs() < 1e-12),
            "{err}"
        );
    }
}
