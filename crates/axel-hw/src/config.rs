//! The rover description for the master (`rover.toml`): node ids, cycle and heartbeat
//! times, the load-cell calibration and checks, the tension loop and the supervisor limits.
//!
//! May touch: serde/toml only.

use serde::{Deserialize, Serialize};

use crate::control::load_cell::Calibration;
use crate::control::supervisor::SupervisorParams;
use crate::control::tension_loop::TensionLoopParams;
use crate::error::{HwError, Result};

/// Node ids on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nodes {
    /// Left wheel drive.
    pub wheel_left: u8,
    /// Right wheel drive.
    pub wheel_right: u8,
    /// Caster-arm drive.
    pub caster: u8,
    /// Tether-spool drive.
    pub spool: u8,
    /// Load-cell node.
    pub load_cell: u8,
    /// DuAxel anchoring rover, if any.
    pub anchor: Option<u8>,
}

impl Nodes {
    /// The four drives: wheel left, wheel right, caster, spool.
    pub fn drives(&self) -> [u8; 4] {
        [self.wheel_left, self.wheel_right, self.caster, self.spool]
    }
}

/// Load-cell settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCellConfig {
    /// Counts → newtons.
    pub calibration: Calibration,
    /// Low-pass time constant \[s\].
    pub filter_tau_s: f64,
    /// Identical samples that count as stuck.
    pub stuck_samples: u32,
    /// Plausible tension range \[N\].
    pub range_n: (f64, f64),
}

/// Tension regulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensionConfig {
    /// Set-point \[N\].
    pub setpoint_n: f64,
    /// Band the tension must stay in while driving \[N\] (for reporting).
    pub band_n: (f64, f64),
    /// Loop gains and limits.
    #[serde(rename = "loop")]
    pub loop_params: TensionLoopParams,
}

/// The whole rover description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoverConfig {
    /// Node ids.
    pub nodes: Nodes,
    /// Control cycle (SYNC period) \[ms\].
    pub cycle_ms: f64,
    /// Heartbeat producer time configured on every node \[ms\].
    pub heartbeat_ms: u16,
    /// Heartbeat consumer timeout \[ms\].
    pub heartbeat_timeout_ms: u16,
    /// Wheel radius \[m\] (wheel speed → rover speed for the feed-forward).
    pub wheel_radius_m: f64,
    /// Half the wheel separation, the thesis's `w_b` \[m\] (the wheels' speed difference →
    /// yaw rate, for the feed-forward of the arm tip's swing). Axel 2's 0.4 m if left out.
    #[serde(default = "axel2_half_wheel_base_m")]
    pub half_wheel_base_m: f64,
    /// Distance from the axle to the caster arm's tip, where the tether leaves \[m\] (the
    /// tip's swing when the rover turns, for the feed-forward). Axel 2's 0.8 m if left out.
    #[serde(default = "axel2_caster_length_m")]
    pub caster_length_m: f64,
    /// Load cell.
    pub load_cell: LoadCellConfig,
    /// Tension loop.
    pub tension: TensionConfig,
    /// Supervisor limits.
    pub supervisor: SupervisorParams,
}

/// Axel 2's half wheel base (axel-dyn's `Rover::axel2`) \[m\].
fn axel2_half_wheel_base_m() -> f64 {
    0.4
}

/// Axel 2's caster arm, axle to tip (axel-dyn's `Rover::axel2`) \[m\].
fn axel2_caster_length_m() -> f64 {
    0.8
}

impl RoverConfig {
    /// Axel 2 on its bus: drives 1–4, load cell 10, anchor rover 20; a 2 ms cycle (at 1 kHz
    /// the 11 frames of a cycle would need ≈ 128 % of a classic 1 Mbit/s bus with worst-case
    /// stuffing; at 500 Hz ≈ 65 %); 5 ms heartbeats watched with a 12 ms timeout; stuck
    /// after 6 identical load-cell samples; the simulated load cell's nominal line
    /// (1000 counts/N at offset 2²³); set-point 250 N; 1000 lb rating with the 5× factor.
    pub fn axel2() -> Self {
        Self {
            nodes: Nodes {
                wheel_left: 1,
                wheel_right: 2,
                caster: 3,
                spool: 4,
                load_cell: 10,
                anchor: Some(20),
            },
            cycle_ms: 2.0,
            heartbeat_ms: 5,
            heartbeat_timeout_ms: 12,
            wheel_radius_m: 0.33,
            half_wheel_base_m: axel2_half_wheel_base_m(),
            caster_length_m: axel2_caster_length_m(),
            load_cell: LoadCellConfig {
                calibration: Calibration {
                    offset_counts: 8_388_608.0,
                    coefficients: vec![0.0, 1e-3],
                },
                filter_tau_s: 0.005,
                stuck_samples: 6,
                range_n: (-200.0, 10_000.0),
            },
            tension: TensionConfig {
                setpoint_n: 250.0,
                band_n: (150.0, 400.0),
                loop_params: TensionLoopParams::axel2(),
            },
            supervisor: SupervisorParams {
                rating_n: 1000.0 * 4.448_221_615_260_5,
                safety_factor: 5.0,
                anchor_margin_min: 1.5,
                anchor_displacement_max: 0.02,
            },
        }
    }

    /// Parses TOML.
    pub fn from_toml(text: &str) -> Result<Self> {
        let c: Self = toml::from_str(text).map_err(|e| HwError::Parse {
            what: "rover config (TOML)".into(),
            message: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// As TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value: String, reason| {
            Err(HwError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        let mut ids: Vec<u8> = self.nodes.drives().to_vec();
        ids.push(self.nodes.load_cell);
        ids.extend(self.nodes.anchor);
        for &n in &ids {
            crate::canopen::check_node(n)?;
        }
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != ids.len() {
            return bad("nodes", format!("{ids:?}"), "node ids must be distinct");
        }
        for (name, v) in [
            ("wheel_radius_m", self.wheel_radius_m),
            ("half_wheel_base_m", self.half_wheel_base_m),
            ("caster_length_m", self.caster_length_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v.to_string(), "a length must be finite and > 0");
            }
        }
        if !(self.cycle_ms.is_finite() && (0.1..=100.0).contains(&self.cycle_ms)) {
            return bad("cycle_ms", self.cycle_ms.to_string(), "must be 0.1–100 ms");
        }
        if self.heartbeat_ms == 0 || self.heartbeat_timeout_ms <= self.heartbeat_ms {
            return bad(
                "heartbeat_timeout_ms",
                self.heartbeat_timeout_ms.to_string(),
                "must exceed heartbeat_ms > 0",
            );
        }
        if !(self.supervisor.safety_factor >= 1.0 && self.supervisor.rating_n > 0.0) {
            return bad(
                "supervisor",
                format!("{:?}", self.supervisor),
                "rating > 0 and safety factor ≥ 1",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_round_trip_and_errors() {
        let c = RoverConfig::axel2();
        assert_eq!(RoverConfig::from_toml(&c.to_toml()).unwrap(), c);
        let mut d = c.clone();
        d.nodes.caster = d.nodes.spool;
        assert!(d.validate().unwrap_err().to_string().contains("distinct"));
        let err = RoverConfig::from_toml("cycle_ms = 1")
            .unwrap_err()
            .to_string();
        assert!(err.contains("rover config"), "{err}");
    }

    #[test]
    fn the_geometry_is_axel_dyns_axel2_and_checked() {
        let (c, r) = (RoverConfig::axel2(), axel_dyn::Rover::axel2());
        assert_eq!(c.wheel_radius_m, r.wheel_radius);
        assert_eq!(c.half_wheel_base_m, r.half_wheel_base());
        assert_eq!(c.caster_length_m, r.caster_length);
        let mut d = c.clone();
        d.caster_length_m = -1.0;
        let e = d.validate().unwrap_err().to_string();
        assert!(e.contains("caster_length_m"), "{e}");
    }

    #[test]
    fn the_shipped_rover_toml_is_axel2() {
        let text = include_str!("../rover.toml");
        assert_eq!(RoverConfig::from_toml(text).unwrap(), RoverConfig::axel2());
    }
}
