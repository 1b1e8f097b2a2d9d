//! The tether load cell on the master side: raw counts → newtons by a calibration (two-point
//! or a least-squares polynomial), a first-order low-pass filter, and plausibility checks
//! (stuck value, out of range; the sensor's heartbeat is watched by the master).
//!
//! May touch: nothing outside this module.

use serde::{Deserialize, Serialize};

use crate::error::{HwError, Result};

/// A calibration counts → newtons: `T = Σ c_k (counts − offset)^k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Counts subtracted before the polynomial (for conditioning).
    pub offset_counts: f64,
    /// Polynomial coefficients, lowest order first \[N, N/count, N/count², …\].
    pub coefficients: Vec<f64>,
}

impl Calibration {
    /// The line through two (counts, newtons) points.
    pub fn two_point(a: (f64, f64), b: (f64, f64)) -> Result<Self> {
        if (b.0 - a.0).abs() < f64::EPSILON
            || !(a.0.is_finite() && b.0.is_finite() && a.1.is_finite() && b.1.is_finite())
        {
            return Err(HwError::InvalidParameter {
                name: "calibration points",
                value: format!("{a:?}, {b:?}"),
                reason: "need two finite points with different counts",
            });
        }
        let slope = (b.1 - a.1) / (b.0 - a.0);
        Ok(Self {
            offset_counts: a.0,
            coefficients: vec![a.1, slope],
        })
    }

    /// The least-squares polynomial of `degree` through (counts, newtons) points (normal
    /// equations on scaled counts, solved by Gaussian elimination with partial pivoting).
    pub fn fit(points: &[(f64, f64)], degree: usize) -> Result<Self> {
        if points.len() <= degree || degree > 5 {
            return Err(HwError::InvalidParameter {
                name: "calibration degree",
                value: format!("{degree} with {} points", points.len()),
                reason: "degree ≤ 5 and more points than the degree",
            });
        }
        let offset = points.iter().map(|p| p.0).sum::<f64>() / points.len() as f64;
        let scale = points
            .iter()
            .map(|p| (p.0 - offset).abs())
            .fold(0.0, f64::max)
            .max(1.0);
        let n = degree + 1;
        let mut a = vec![vec![0.0; n + 1]; n];
        for &(c, t) in points {
            let x = (c - offset) / scale;
            let pow: Vec<f64> = (0..=2 * degree).map(|k| x.powi(k as i32)).collect();
            for (i, row) in a.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().take(n).enumerate() {
                    *v += pow[i + j];
                }
                row[n] += pow[i] * t;
            }
        }
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
                .unwrap_or(col);
            a.swap(col, piv);
            if a[col][col].abs() < 1e-12 {
                return Err(HwError::InvalidParameter {
                    name: "calibration points",
                    value: format!("{} points", points.len()),
                    reason: "too few distinct counts for this degree",
                });
            }
            for r in 0..n {
                if r != col {
                    let f = a[r][col] / a[col][col];
                    let pivot_row = a[col].clone();
                    for (v, p) in a[r].iter_mut().zip(&pivot_row) {
                        *v -= f * p;
                    }
                }
            }
        }
        let coefficients = (0..n)
            .map(|i| a[i][n] / a[i][i] / scale.powi(i as i32))
            .collect();
        Ok(Self {
            offset_counts: offset,
            coefficients,
        })
    }

    /// Newtons at `counts`.
    pub fn newtons(&self, counts: f64) -> f64 {
        let x = counts - self.offset_counts;
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }
}

/// A first-order low-pass filter `y += α (x − y)`, `α = dt / (τ + dt)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    alpha: f64,
    y: Option<f64>,
}

impl LowPass {
    /// A filter with time constant `tau` at sample period `dt` \[s\].
    pub fn new(tau: f64, dt: f64) -> Self {
        Self {
            alpha: dt / (tau + dt),
            y: None,
        }
    }

    /// Filters one sample (the first sample initialises the state).
    pub fn update(&mut self, x: f64) -> f64 {
        let y = match self.y {
            Some(y) => y + self.alpha * (x - y),
            None => x,
        };
        self.y = Some(y);
        y
    }
}

/// Why a reading is not believed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Implausible {
    /// The same raw value too many samples in a row (a live bridge always has noise).
    Stuck,
    /// Raw counts at the ADC's rails or tension outside the physical range.
    OutOfRange,
}

/// Plausibility checks of the raw stream.
#[derive(Debug, Clone)]
pub struct Plausibility {
    /// Identical consecutive samples that count as stuck.
    pub stuck_samples: u32,
    /// Valid raw range (exclusive of the rails).
    pub raw_range: (i64, i64),
    /// Valid tension range \[N\].
    pub tension_range: (f64, f64),
    last: Option<i64>,
    repeats: u32,
}

impl Plausibility {
    /// Checks for a 24-bit ADC, stuck after `stuck_samples` repeats.
    pub fn new(stuck_samples: u32, tension_range: (f64, f64)) -> Self {
        Self {
            stuck_samples,
            raw_range: (0, 0xFF_FFFF),
            tension_range,
            last: None,
            repeats: 0,
        }
    }

    /// Checks one sample.
    pub fn check(&mut self, raw: i64, tension: f64) -> Option<Implausible> {
        if self.last == Some(raw) {
            self.repeats += 1;
        } else {
            self.repeats = 0;
        }
        self.last = Some(raw);
        if raw <= self.raw_range.0
            || raw >= self.raw_range.1
            || !(self.tension_range.0..=self.tension_range.1).contains(&tension)
        {
            return Some(Implausible::OutOfRange);
        }
        (self.repeats + 1 >= self.stuck_samples).then_some(Implausible::Stuck)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::sensors::LoadCellModel;

    #[test]
    fn two_point_inverts_a_linear_cell_exactly() {
        let cal = Calibration::two_point((8_388_608.0, 0.0), (9_388_608.0, 1000.0)).unwrap();
        assert!((cal.newtons(8_888_608.0) - 500.0).abs() < 1e-9);
        assert!(Calibration::two_point((1.0, 0.0), (1.0, 5.0)).is_err());
    }

    #[test]
    fn polynomial_fit_recovers_the_cell_model() {
        // Independent truth: the quadratic cell model, inverted analytically.
        let m = LoadCellModel::default();
        let pts: Vec<(f64, f64)> = (0..=20)
            .map(|k| k as f64 * 250.0)
            .map(|t| (m.counts(t), t))
            .collect();
        let cal = Calibration::fit(&pts, 3).unwrap();
        for t in [0.0, 123.0, 2500.0, 4999.0] {
            let c = m.counts(t);
            // Exact inverse of the quadratic: T = (−b + √(b² − 4a(o − c))) / 2a.
            let (a, b) = (m.quadratic, m.counts_per_n);
            let exact = (-b + (b * b - 4.0 * a * (m.offset_counts - c)).sqrt()) / (2.0 * a);
            assert!((exact - t).abs() < 1e-6);
            // A cubic fit of an inverse square root over 0–5 kN: residual ≪ 0.01 N.
            assert!(
                (cal.newtons(c) - exact).abs() < 1e-2,
                "{t}: {}",
                cal.newtons(c)
            );
        }
        // A least-squares line leaves the curvature: the sag a = 0.5 N at 5 kN of a parabola
        // a (T/L)² fitted by a line on [0, L] leaves a/12 at mid-range (continuous LS; the
        // 21 discrete points differ by < 0.01 N).
        let lin = Calibration::fit(&pts, 1).unwrap();
        let mid = lin.newtons(m.counts(2500.0)) - 2500.0;
        assert!((mid.abs() - 0.5 / 12.0).abs() < 0.01, "{mid}");
        assert!(Calibration::fit(&pts[..2], 3).is_err());
    }

    #[test]
    fn low_pass_step_matches_its_difference_equation() {
        let (tau, dt) = (0.02, 0.001);
        let mut f = LowPass::new(tau, dt);
        f.update(0.0);
        let alpha = dt / (tau + dt);
        for k in 1..=100 {
            let y = f.update(1.0);
            let exact = 1.0 - (1.0 - alpha).powi(k);
            assert!((y - exact).abs() < 1e-12);
        }
        // And ≈ the continuous 1 − e^{−t/τ} within the discretisation error.
        assert!((f.update(1.0) - (1.0 - (-0.101f64 / tau).exp())).abs() < 2e-3);
    }

    #[test]
    fn stuck_and_range() {
        let mut p = Plausibility::new(5, (-100.0, 6000.0));
        for k in 0..10 {
            assert_eq!(p.check(8_400_000 + k % 2, 10.0), None);
        }
        let verdicts: Vec<_> = (0..5).map(|_| p.check(8_400_000, 10.0)).collect();
        assert_eq!(verdicts[3], None);
        assert_eq!(verdicts[4], Some(Implausible::Stuck));
        assert_eq!(p.check(0xFF_FFFF, 10.0), Some(Implausible::OutOfRange));
        assert_eq!(p.check(8_400_001, 7000.0), Some(Implausible::OutOfRange));
    }
}
