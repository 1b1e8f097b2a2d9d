//! Statistics of a tension signal against its band (min, max, mean, fraction inside),
//! accumulated sample by sample: what the simulated sessions, the devices-only simulation
//! and the hardware run report.
//!
//! May touch: nothing outside this module.

use serde::Serialize;

/// Settling time after the drives are enabled before tension statistics count \[s\].
pub const SETTLE_S: f64 = 0.5;

/// Tension statistics over a run.
#[derive(Debug, Clone, Serialize)]
pub struct TensionStats {
    /// Smallest \[N\].
    pub min_n: f64,
    /// Largest \[N\].
    pub max_n: f64,
    /// Mean \[N\].
    pub mean_n: f64,
    /// The configured band \[N\].
    pub band_n: (f64, f64),
    /// Fraction of samples inside the band.
    pub in_band: f64,
}

/// Accumulates [`TensionStats`] sample by sample.
#[derive(Debug, Clone)]
pub struct TensionAccumulator {
    band: (f64, f64),
    min: f64,
    max: f64,
    sum: f64,
    n: usize,
    inside: usize,
}

impl TensionAccumulator {
    /// Empty, for the band `band` \[N\].
    pub fn new(band: (f64, f64)) -> Self {
        Self {
            band,
            min: f64::MAX,
            max: f64::MIN,
            sum: 0.0,
            n: 0,
            inside: 0,
        }
    }

    /// Adds one sample \[N\].
    pub fn add(&mut self, t: f64) {
        self.min = self.min.min(t);
        self.max = self.max.max(t);
        self.sum += t;
        self.n += 1;
        self.inside += usize::from(t >= self.band.0 && t <= self.band.1);
    }

    /// Samples so far.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The statistics (NaN where no sample came).
    pub fn stats(&self) -> TensionStats {
        let some = |v: f64| if self.n > 0 { v } else { f64::NAN };
        TensionStats {
            min_n: some(self.min),
            max_n: some(self.max),
            mean_n: some(self.sum / self.n.max(1) as f64),
            band_n: self.band,
            in_band: some(self.inside as f64 / self.n.max(1) as f64),
        }
    }
}
