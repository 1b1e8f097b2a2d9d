//! The closed tension loop on the spool (thesis §6.1: keep the tether from going slack and
//! from "knifing"; §7.1: closed-loop tension control is future work there). The spool is
//! velocity-commanded (reel rate, positive pays out); the loop is
//!
//! `rate = v_ff + k_p (T − T_set) + k_i ∫(T − T_set) dt`
//!
//! where `v_ff` is the rover's own down-tether speed (from the wheel encoders), so the
//! integrator only carries what the feed-forward misses. Limits: the reel rate (the drive's
//! `rate_max`), its slew (reel acceleration) and the spool torque: the set-point is capped
//! so that `T_set · r_drum` stays within the spool's torque limit, and the integrator
//! stops winding while the output is saturated (conditional integration).
//!
//! May touch: nothing outside this module.

use serde::{Deserialize, Serialize};

/// Gains and limits of the tension loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensionLoopParams {
    /// Proportional gain \[m/s per N\].
    pub kp: f64,
    /// Integral gain \[m/s per N·s\].
    pub ki: f64,
    /// Largest reel rate either way \[m/s\].
    pub rate_max: f64,
    /// Largest change of the reel rate \[m/s²\].
    pub slew_max: f64,
    /// Spool drum radius \[m\].
    pub drum_radius: f64,
    /// Spool torque limit \[N·m\].
    pub torque_max: f64,
}

impl TensionLoopParams {
    /// Tuned on the simulated Axel 2 plant (axel-dyn with the spool as a torque-limited
    /// rate servo and the EA/l tether) by a sweep of `k_p ∈ {0.25, 0.5, 1}·10⁻³`,
    /// `k_i ∈ {0.5, 2, 4}·10⁻³` (step 250 → 300 N parked; driving down 30° at 0.1 m/s):
    /// this pair settled best (tail error ≈ 1 N, overshoot ≈ 10 %, in-band descent). The
    /// pair tuned on the earlier ideal-spool plant (`k_p = 2·10⁻³`) oscillated on this one
    /// until the anchor margin tripped.
    pub fn axel2() -> Self {
        Self {
            kp: 1.0e-3,
            ki: 2.0e-3,
            rate_max: 0.5,
            slew_max: 2.0,
            drum_radius: 0.12,
            torque_max: 250.0,
        }
    }
}

/// The tension controller.
#[derive(Debug, Clone)]
pub struct TensionLoop {
    params: TensionLoopParams,
    integral: f64,
    output: f64,
}

impl TensionLoop {
    /// A loop at rest.
    pub fn new(params: TensionLoopParams) -> Self {
        Self {
            params,
            integral: 0.0,
            output: 0.0,
        }
    }

    /// The set-point actually used: capped by the spool torque limit \[N\].
    pub fn capped_setpoint(&self, setpoint: f64) -> f64 {
        setpoint.clamp(0.0, self.params.torque_max / self.params.drum_radius)
    }

    /// One update: measured tension `t` \[N\], set-point \[N\], feed-forward reel rate
    /// \[m/s\], period `dt` \[s\]; returns the reel-rate command \[m/s\].
    pub fn update(&mut self, t: f64, setpoint: f64, feed_forward: f64, dt: f64) -> f64 {
        let p = self.params;
        let err = t - self.capped_setpoint(setpoint);
        let unsat = feed_forward + p.kp * err + p.ki * (self.integral + err * dt);
        let limited = unsat.clamp(-p.rate_max, p.rate_max);
        if (limited - unsat).abs() < 1e-12 {
            self.integral += err * dt;
        }
        let step = p.slew_max * dt;
        self.output += (limited - self.output).clamp(-step, step);
        self.output
    }

    /// Forgets the integral and output (after a stop).
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.output = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop on the linear tether model `dT/dt = k (v_rover − rate)` (independent of
    /// axel-dyn): first-order response with pole `k k_p` while unsaturated.
    #[test]
    fn step_on_a_linear_spring_is_first_order() {
        let p = TensionLoopParams {
            ki: 0.0,
            slew_max: 1e9,
            ..TensionLoopParams::axel2()
        };
        let k = 4.0e4;
        let mut lp = TensionLoop::new(p);
        let (dt, mut t) = (1e-4, 200.0);
        let target = 300.0;
        for _ in 0..1000 {
            let rate = lp.update(t, target, 0.0, dt);
            t += k * (0.0 - rate) * dt;
        }
        // After 0.1 s: error e^{-k kp t} = e^{-1}.
        let expected = target - 100.0 * (-k * p.kp * 0.1f64).exp();
        assert!((t - expected).abs() < 1.0, "{t} vs {expected}");
    }

    #[test]
    fn limits_hold() {
        let p = TensionLoopParams::axel2();
        let mut lp = TensionLoop::new(p);
        let r1 = lp.update(5000.0, 100.0, 0.0, 0.001);
        assert!(
            (r1 - p.slew_max * 0.001).abs() < 1e-12,
            "slew limited: {r1}"
        );
        for _ in 0..2000 {
            lp.update(5000.0, 100.0, 0.0, 0.001);
        }
        assert!((lp.update(5000.0, 100.0, 0.0, 0.001) - p.rate_max).abs() < 1e-12);
        assert_eq!(lp.capped_setpoint(1e6), p.torque_max / p.drum_radius);
    }
}
