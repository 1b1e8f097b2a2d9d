//! Self-affine metre-scale roughness: octaves of value noise.
//!
//! Entry point: [`Roughness`]. May touch: the accumulator rows it is given.

use super::random::{mix, stream, stream_key, uniform, unit};
use super::{Layout, WallParams, invalid, non_negative};
use crate::error::Result;

/// Self-affine roughness: octaves of value noise (smoothstep-interpolated lattices of
/// unit-variance values, spacings 1, 2, …, 64 m, random offsets), amplitude ∝ spacing^H,
/// scaled so that the RMS height difference between points 1 m apart along x is
/// `roughness_m` exactly in expectation.
pub(super) struct Roughness {
    octaves: Vec<Octave>,
    seed: u64,
}

pub(super) struct Octave {
    spacing: f64,
    amplitude: f64,
    offset: [f64; 2],
    /// Per column: lattice index to the left and smoothstep weight of the right node.
    col_index: Vec<i64>,
    col_weight: Vec<f64>,
}

/// Roughness octaves: spacing 2^k m for k in 0..OCTAVES.
pub(super) const OCTAVES: u32 = 7;

pub(super) fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// Interpolation kernel of the value noise: 1 − smoothstep(|t|) on |t| < 1.
pub(super) fn kernel(t: f64) -> f64 {
    let a = t.abs();
    if a < 1.0 { 1.0 - smoothstep(a) } else { 0.0 }
}

/// Mean over a cell of Σᵢ kernel(x − i)², the variance factor of one axis (midpoint rule).
pub(super) fn kernel_power() -> f64 {
    pub(super) const N: usize = 1000;
    (0..N)
        .map(|s| {
            let x = (s as f64 + 0.5) / N as f64;
            kernel(x).powi(2) + kernel(x - 1.0).powi(2)
        })
        .sum::<f64>()
        / N as f64
}

/// Mean over a cell of Σᵢ (kernel(x + δ − i) − kernel(x − i))²: variance factor of a
/// difference at lag δ (in lattice units) along one axis.
pub(super) fn kernel_difference_power(delta: f64) -> f64 {
    pub(super) const N: usize = 1000;
    let span = delta.ceil() as i64 + 2;
    (0..N)
        .map(|s| {
            let x = (s as f64 + 0.5) / N as f64;
            (-span..=span)
                .map(|i| (kernel(x + delta - i as f64) - kernel(x - i as f64)).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>()
        / N as f64
}

impl Roughness {
    pub(super) fn new(p: &WallParams, layout: &Layout) -> Result<Self> {
        let hurst = p.roughness_hurst;
        if !(hurst.is_finite() && hurst > 0.0 && hurst <= 1.0) {
            return Err(invalid("roughness_hurst", hurst, "must lie in (0, 1]"));
        }
        non_negative("roughness_m", p.roughness_m)?;
        // Variance of the difference at 1 m along x, per unit amplitude squared:
        // Σ_k s_k^2H · P_y · D_x(1/s_k).
        let py = kernel_power();
        let raw: Vec<(f64, f64)> = (0..OCTAVES)
            .map(|k| {
                let s = f64::from(1u32 << k);
                (s, s.powf(hurst))
            })
            .collect();
        let var: f64 = raw
            .iter()
            .map(|&(s, a)| a * a * py * kernel_difference_power(1.0 / s))
            .sum();
        let scale = if var > 0.0 {
            p.roughness_m / var.sqrt()
        } else {
            0.0
        };
        let octaves = raw
            .iter()
            .enumerate()
            .map(|(k, &(spacing, a))| {
                let offset = [
                    uniform(p.seed, stream::OFFSET, k as u64, 0) * spacing,
                    uniform(p.seed, stream::OFFSET, k as u64, 1) * spacing,
                ];
                let (col_index, col_weight) = (0..layout.width)
                    .map(|c| {
                        let t = (layout.x(c) + offset[0]) / spacing;
                        let i = t.floor();
                        (i as i64, smoothstep(t - i))
                    })
                    .unzip();
                Octave {
                    spacing,
                    amplitude: scale * a,
                    offset,
                    col_index,
                    col_weight,
                }
            })
            .collect();
        Ok(Self {
            octaves,
            seed: p.seed,
        })
    }

    /// Unit-variance lattice value of the octave keyed `key` at node (i, j): uniform × √3.
    pub(super) fn node(key: u64, i: i64, j: i64) -> f64 {
        let u = unit(mix(mix(key ^ i as u64) ^ j as u64));
        (2.0 * u - 1.0) * 3f64.sqrt()
    }

    /// Adds the roughness to rows r0..r0 + rows of `acc`.
    pub(super) fn add(&self, layout: &Layout, r0: usize, rows: usize, acc: &mut [f64]) {
        let w = layout.width;
        for (k, oct) in self.octaves.iter().enumerate() {
            if oct.amplitude == 0.0 {
                continue;
            }
            let key = stream_key(self.seed, stream::LATTICE + k as u64);
            let lattice_row = |r: usize| ((layout.y(r) + oct.offset[1]) / oct.spacing).floor();
            let j0 = lattice_row(r0) as i64;
            let j1 = lattice_row(r0 + rows - 1) as i64 + 1;
            let i0 = oct.col_index[0];
            let i1 = oct.col_index[w - 1] + 1;
            let ni = (i1 - i0 + 1) as usize;
            let nodes: Vec<f64> = (j0..=j1)
                .flat_map(|j| (i0..=i1).map(move |i| (i, j)))
                .map(|(i, j)| Self::node(key, i, j))
                .collect();
            let mut line = vec![0.0; ni];
            for r in 0..rows {
                let t = (layout.y(r0 + r) + oct.offset[1]) / oct.spacing;
                let j = t.floor();
                let wy = smoothstep(t - j);
                let base = (j as i64 - j0) as usize * ni;
                let (top, bottom) = (&nodes[base..base + ni], &nodes[base + ni..base + 2 * ni]);
                for ((l, a), b) in line.iter_mut().zip(top).zip(bottom) {
                    *l = a + wy * (b - a);
                }
                let out = &mut acc[r * w..(r + 1) * w];
                for ((z, &ci), &wx) in out.iter_mut().zip(&oct.col_index).zip(&oct.col_weight) {
                    let c = (ci - i0) as usize;
                    *z += oct.amplitude * (line[c] + wx * (line[c + 1] - line[c]));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::synthetic_wall;

    /// The roughness has the documented RMS height difference at 1 m and grows with the
    /// baseline roughly as baseline^H.
    #[test]
    fn roughness_amplitude_and_scaling() {
        let p = WallParams {
            width_m: 400.0,
            length_m: 400.0,
            crest_y_m: 2_000.0,
            crater_density: 0.0,
            rock_cover: 0.0,
            ..WallParams::default()
        };
        let dem = synthetic_wall(&p).unwrap();
        let rms = |lag: usize| {
            let mut s = 0.0;
            let mut n = 0.0;
            for r in 0..dem.height() {
                let row = dem.row(r).unwrap();
                for c in 0..dem.width() - lag {
                    s += (f64::from(row[c + lag]) - f64::from(row[c])).powi(2);
                    n += 1.0;
                }
            }
            (s / n).sqrt()
        };
        let nu1 = rms(1);
        assert!((nu1 / p.roughness_m - 1.0).abs() < 0.1, "nu(1 m) = {nu1}");
        let hurst = (rms(16) / nu1).ln() / 16f64.ln();
        assert!((hurst - p.roughness_hurst).abs() < 0.15, "H = {hurst}");
    }
}
