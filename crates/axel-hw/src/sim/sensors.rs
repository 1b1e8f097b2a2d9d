//! The simulated sensor nodes: the tether load cell (an ADC in counts, with noise, on a
//! TPDO every SYNC; faults: stuck, spike) and the DuAxel anchoring rover (§6.3), which
//! reports its displacement and its holding capacity on its slope.
//!
//! Their object dictionary entries are Axel's device profile ([`crate::canopen::profile`]).
//!
//! May touch: their [`DeviceCore`]s, the device profile's addresses, fastrand for the noise.

use std::time::Duration;

use super::device::{DeviceCore, DeviceEvent};
use crate::bus::CanBus;
use crate::canopen::od::Access;
use crate::canopen::profile::{ANCHOR_CAPACITY, ANCHOR_DISPLACEMENT, LOAD_CELL_RAW};

/// The load cell's transfer function: counts = offset + gain·T (+ noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadCellModel {
    /// Counts at zero tension.
    pub offset_counts: f64,
    /// Counts per newton.
    pub counts_per_n: f64,
    /// Second-order term \[counts/N²\] (non-linearity of the bridge).
    pub quadratic: f64,
    /// Noise standard deviation \[counts\].
    pub noise_counts: f64,
}

impl Default for LoadCellModel {
    fn default() -> Self {
        // A 24-bit bridge ADC: 8 388 608 counts at zero, 1000 counts/N, 0.01 % non-linearity
        // at 5 kN, 30 counts (0.03 N) noise.
        Self {
            offset_counts: 8_388_608.0,
            counts_per_n: 1000.0,
            quadratic: -1000.0 * 1e-4 / 5000.0,
            noise_counts: 30.0,
        }
    }
}

impl LoadCellModel {
    /// Noise-free counts at tension `t` \[N\].
    pub fn counts(&self, t: f64) -> f64 {
        self.offset_counts + self.counts_per_n * t + self.quadratic * t * t
    }
}

/// A simulated load-cell node.
#[derive(Debug)]
pub struct SimLoadCell {
    /// CANopen side.
    pub core: DeviceCore,
    model: LoadCellModel,
    rng: fastrand::Rng,
    /// Frozen reading (sensor-stuck fault).
    pub stuck: Option<i32>,
    /// Added tension until the given time (tension-spike fault) \[N\].
    pub spike: Option<(f64, Duration)>,
}

impl SimLoadCell {
    /// A load cell as node `node`.
    pub fn new(
        node: u8,
        endpoint: impl CanBus + 'static,
        model: LoadCellModel,
        seed: u64,
        heartbeat_ms: u16,
    ) -> Self {
        let mut core = DeviceCore::new(
            node,
            Box::new(endpoint),
            0x0004_0194,
            "axel load cell",
            heartbeat_ms,
        );
        core.od.insert(LOAD_CELL_RAW.0, 0, Access::Ro, &[1]);
        core.od.insert(
            LOAD_CELL_RAW.0,
            LOAD_CELL_RAW.1,
            Access::Ro,
            &0i32.to_le_bytes(),
        );
        Self {
            core,
            model,
            rng: fastrand::Rng::with_seed(seed),
            stuck: None,
            spike: None,
        }
    }

    /// Samples the tension `t` \[N\] of the plant into 0x2100:01 and handles the bus.
    pub fn poll(&mut self, now: Duration, tension: f64) {
        let events = self.core.poll(now);
        if events.contains(&DeviceEvent::Sync) {
            let extra = match self.spike {
                Some((dt, until)) if now < until => dt,
                _ => 0.0,
            };
            let raw = self.stuck.unwrap_or_else(|| {
                let noise = gaussian(&mut self.rng) * self.model.noise_counts;
                (self.model.counts(tension + extra) + noise)
                    .round()
                    .clamp(0.0, 16_777_215.0) as i32
            });
            self.core
                .od
                .set(LOAD_CELL_RAW.0, LOAD_CELL_RAW.1, &raw.to_le_bytes());
            self.core.send_tpdos(true);
        }
    }

    /// The last reading in counts.
    pub fn raw(&self) -> i32 {
        self.core
            .od
            .get_u32(LOAD_CELL_RAW.0, LOAD_CELL_RAW.1)
            .unwrap_or(0) as i32
    }
}

/// A standard normal sample (Box–Muller).
pub fn gaussian(rng: &mut fastrand::Rng) -> f64 {
    let u1 = rng.f64().max(1e-300);
    let u2 = rng.f64();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The DuAxel anchoring rover (§6.3) as seen on the bus.
#[derive(Debug)]
pub struct SimAnchor {
    /// CANopen side.
    pub core: DeviceCore,
    /// Its mass \[kg\].
    pub mass: f64,
    /// Its slope \[rad\] (it holds up-slope of the rappelling rover).
    pub slope: f64,
    /// Braked wheel–ground friction coefficient.
    pub friction: f64,
    /// Gravity \[m/s²\].
    pub gravity: f64,
    /// Displacement along its slope (down-slope positive) \[m\].
    pub displacement: f64,
    /// Slip velocity when slipping \[m/s\] (anchor-slip fault).
    pub slipping: Option<f64>,
}

impl SimAnchor {
    /// An anchor rover as node `node`.
    pub fn new(
        node: u8,
        endpoint: impl CanBus + 'static,
        mass: f64,
        slope: f64,
        friction: f64,
        gravity: f64,
        heartbeat_ms: u16,
    ) -> Self {
        let mut core = DeviceCore::new(
            node,
            Box::new(endpoint),
            0x0000_0000,
            "duaxel anchor",
            heartbeat_ms,
        );
        core.od.insert(0x2200, 0, Access::Ro, &[2]);
        core.od.insert(
            ANCHOR_DISPLACEMENT.0,
            ANCHOR_DISPLACEMENT.1,
            Access::Ro,
            &0i32.to_le_bytes(),
        );
        core.od.insert(
            ANCHOR_CAPACITY.0,
            ANCHOR_CAPACITY.1,
            Access::Ro,
            &0u32.to_le_bytes(),
        );
        Self {
            core,
            mass,
            slope,
            friction,
            gravity,
            displacement: 0.0,
            slipping: None,
        }
    }

    /// Holding capacity \[N\]: braked friction `μ m g cos θ` less the weight component
    /// `m g sin θ` it must hold itself (tether pull along its slope, assumed down-slope).
    pub fn capacity(&self) -> f64 {
        let w = self.mass * self.gravity;
        let c = self.friction * w * self.slope.cos() - w * self.slope.sin();
        if self.slipping.is_some() {
            0.0
        } else {
            c.max(0.0)
        }
    }

    /// Integrates slip over `dt` and handles the bus.
    pub fn poll(&mut self, now: Duration, dt: f64) {
        if let Some(v) = self.slipping {
            self.displacement += v * dt;
        }
        let events = self.core.poll(now);
        if events.contains(&DeviceEvent::Sync) {
            let d = (self.displacement * 1e6).round() as i32;
            let c = (self.capacity() * 10.0).round() as u32;
            self.core.od.set(
                ANCHOR_DISPLACEMENT.0,
                ANCHOR_DISPLACEMENT.1,
                &d.to_le_bytes(),
            );
            self.core
                .od
                .set(ANCHOR_CAPACITY.0, ANCHOR_CAPACITY.1, &c.to_le_bytes());
            self.core.send_tpdos(true);
        }
    }
}
