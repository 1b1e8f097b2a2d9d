//! Self-affine metre-scale roughness: octaves of value noise.
//!
//! Entry point: [`Roughness`]; where the CPU has AVX-512 (F and DQ, checked at run time) it
//! runs a build of itself for it, the same bits (`add_avx512`). May touch: the accumulator
//! rows it is given.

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
    /// The columns by the lattice interval they fall in: `(first, end, interval)` with the
    /// interval counted from `col_index[0]` (columns in order, so each interval's are a run).
    runs: Vec<(usize, usize, usize)>,
}

impl Octave {
    /// Adds this octave's noise, `amplitude · (a + w_x (b − a))` between the nodes `line`
    /// left and right of each column, to the row `out`: a run of columns at a time (or, with
    /// one column per interval, as shifted slices), so the loops are plain and vectorise.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
    )]
    #[inline(always)]
    fn add_row(&self, line: &[f64], out: &mut [f64]) {
        let amp = self.amplitude;
        let (first, last) = (self.runs.first(), self.runs.last());
        if let (Some(&(_, _, k)), Some(&(_, _, end))) = (first, last)
            && self.runs.len() == out.len()
            && end - k + 1 == out.len()
        {
            // Interval c + k at column c: the nodes left and right are two shifted slices.
            let (left, right) = (&line[k..k + out.len()], &line[k + 1..k + 1 + out.len()]);
            for (((z, &wx), &a), &b) in out.iter_mut().zip(&self.col_weight).zip(left).zip(right) {
                *z += amp * (a + wx * (b - a));
            }
            return;
        }
        for &(c0, c1, i) in &self.runs {
            let (a, b) = (line[i], line[i + 1]);
            for (z, &wx) in out[c0..c1].iter_mut().zip(&self.col_weight[c0..c1]) {
                *z += amp * (a + wx * (b - a));
            }
        }
    }
}

/// The runs of equal lattice intervals in `col_index` (see [`Octave::runs`]).
fn interval_runs(col_index: &[i64]) -> Vec<(usize, usize, usize)> {
    let mut runs: Vec<(usize, usize, usize)> = Vec::new();
    let Some(&i0) = col_index.first() else {
        return runs;
    };
    for (c, &i) in col_index.iter().enumerate() {
        let interval = (i - i0) as usize;
        match runs.last_mut() {
            Some(run) if run.2 == interval => run.1 = c + 1,
            _ => runs.push((c, c + 1, interval)),
        }
    }
    runs
}

/// Roughness octaves: spacing 2^k m for k in 0..OCTAVES.
pub(super) const OCTAVES: u32 = 7;

#[allow(
    clippy::inline_always,
    reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
)]
#[inline(always)]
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
                let (col_index, col_weight): (Vec<i64>, Vec<f64>) = (0..layout.width)
                    .map(|c| {
                        let t = (layout.x(c) + offset[0]) / spacing;
                        let i = t.floor();
                        (i as i64, smoothstep(t - i))
                    })
                    .unzip();
                Octave {
                    runs: interval_runs(&col_index),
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

    /// The part of a lattice node's hash that depends on its column `i` only (taken once per
    /// column, not once per node): `mix(key ^ i)`, `key` the octave's.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
    )]
    #[inline(always)]
    fn column_hash(key: u64, i: i64) -> u64 {
        mix(key ^ i as u64)
    }

    /// The unit-variance lattice value at node (i, j), uniform × √3, from its column's
    /// [`Roughness::column_hash`]: `unit(mix(mix(key ^ i) ^ j))`.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
    )]
    #[inline(always)]
    fn node_of_column(column_hash: u64, j: i64) -> f64 {
        let u = unit(mix(column_hash ^ j as u64));
        (2.0 * u - 1.0) * 3f64.sqrt()
    }

    /// Adds the roughness to rows r0..r0 + rows of `acc`: row by row, each row taking every
    /// octave in turn while it is in cache (a cell's sum is taken in octave order, as one
    /// octave at a time over the band would).
    pub(super) fn add(
        &self,
        layout: &Layout,
        band: (usize, usize),
        acc: &mut [f64],
        scratch: &mut RoughnessScratch,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            // SAFETY: the CPU has AVX-512F and AVX-512DQ, checked just above.
            #[allow(unsafe_code)]
            unsafe {
                self.add_avx512(layout, band, acc, scratch);
            }
            return;
        }
        self.add_portable(layout, band, acc, scratch);
    }

    /// [`Roughness::add`] compiled for AVX-512 (8 lanes of the lattice hashes' 64-bit
    /// multiplies and of the interpolations): the same operations in the same order, so the
    /// same bits (no fused multiply-add: Rust never contracts).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn add_avx512(
        &self,
        layout: &Layout,
        band: (usize, usize),
        acc: &mut [f64],
        scratch: &mut RoughnessScratch,
    ) {
        self.add_portable(layout, band, acc, scratch);
    }

    /// The body of [`Roughness::add`], inlined into each build of it.
    #[allow(
        clippy::inline_always,
        reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
    )]
    #[inline(always)]
    fn add_portable(
        &self,
        layout: &Layout,
        (r0, rows): (usize, usize),
        acc: &mut [f64],
        scratch: &mut RoughnessScratch,
    ) {
        let w = layout.width;
        let mut spare = std::mem::take(&mut scratch.nodes);
        // A plain loop, not a closure: a closure would be compiled without the target
        // features of the build it sits in (`add_avx512`).
        let mut lattices: Vec<BandLattice<'_>> = Vec::with_capacity(self.octaves.len());
        for (k, oct) in self.octaves.iter().enumerate() {
            if oct.amplitude != 0.0 {
                let nodes = spare.pop().unwrap_or_default();
                lattices.push(BandLattice::new(
                    oct,
                    (self.seed, k),
                    layout,
                    (r0, rows),
                    nodes,
                ));
            }
        }
        let line = &mut scratch.line;
        line.clear();
        line.resize(lattices.iter().map(|l| l.ni).max().unwrap_or(0), 0.0);
        for (r, out) in acc.chunks_exact_mut(w).take(rows).enumerate() {
            let y = layout.y(r0 + r);
            for lat in &lattices {
                let oct = lat.octave;
                let t = (y + oct.offset[1]) / oct.spacing;
                let j = t.floor();
                let wy = smoothstep(t - j);
                let base = (j as i64 - lat.j0) as usize * lat.ni;
                let top = &lat.nodes[base..base + lat.ni];
                let bottom = &lat.nodes[base + lat.ni..base + 2 * lat.ni];
                let line = &mut line[..lat.ni];
                for ((l, a), b) in line.iter_mut().zip(top).zip(bottom) {
                    *l = a + wy * (b - a);
                }
                oct.add_row(line, out);
            }
        }
        scratch.nodes = lattices.into_iter().map(|l| l.nodes).collect();
    }
}

/// Buffers [`Roughness::add`] reuses from band to band (one thread's): fresh ones per band
/// would be fresh pages, faulted in, each time.
#[derive(Default)]
pub(super) struct RoughnessScratch {
    nodes: Vec<Vec<f64>>,
    line: Vec<f64>,
}

/// One octave's lattice nodes over a band of rows: the rows of nodes the band's rows fall
/// between, every column's.
struct BandLattice<'a> {
    octave: &'a Octave,
    /// The first lattice row held (its first column is the octave's `col_index[0]`).
    j0: i64,
    /// Nodes per lattice row.
    ni: usize,
    nodes: Vec<f64>,
}

impl<'a> BandLattice<'a> {
    #[allow(
        clippy::inline_always,
        reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
    )]
    #[inline(always)]
    fn new(
        octave: &'a Octave,
        (seed, k): (u64, usize),
        layout: &Layout,
        (r0, rows): (usize, usize),
        mut nodes: Vec<f64>,
    ) -> Self {
        let key = stream_key(seed, stream::LATTICE + k as u64);
        let lattice_row = |r: usize| ((layout.y(r) + octave.offset[1]) / octave.spacing).floor();
        let j0 = lattice_row(r0) as i64;
        let j1 = lattice_row(r0 + rows - 1) as i64 + 1;
        let i0 = octave.col_index[0];
        let i1 = octave.col_index[layout.width - 1] + 1;
        let columns: Vec<u64> = (i0..=i1).map(|i| Roughness::column_hash(key, i)).collect();
        nodes.clear();
        nodes.resize(columns.len() * (j1 - j0 + 1) as usize, 0.0);
        // Row by row over plain slices (a loop the compiler vectorises, 64-bit multiplies
        // and all, where `extend` through an iterator stayed scalar).
        for (row, j) in nodes.chunks_exact_mut(columns.len()).zip(j0..=j1) {
            for (node, &h) in row.iter_mut().zip(&columns) {
                *node = Roughness::node_of_column(h, j);
            }
        }
        Self {
            octave,
            j0,
            ni: (i1 - i0 + 1) as usize,
            nodes,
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

    /// The row-by-row sum (runs of columns, shifted slices) equals the noise written out per
    /// cell — Σ_k a_k · lerp_y(lerp_x(nodes)) with the smoothstep weights — on cells finer
    /// than, equal to and coarser than the finest lattice (2, 1 and ½ cells per node).
    #[test]
    fn the_avx512_build_gives_the_portable_builds_bits() {
        // Where the CPU has AVX-512 `add` runs `add_avx512`; it must give every bit the
        // portable build gives (the wall's bytes do not depend on the machine). On a CPU
        // without it both calls run the portable build and the test checks nothing more.
        for cell_m in [0.5, 1.0, 2.0] {
            let p = WallParams {
                width_m: 61.0,
                length_m: 40.0,
                cell_m,
                ..WallParams::default()
            };
            let layout = Layout::new(&p).unwrap();
            let rough = Roughness::new(&p, &layout).unwrap();
            let (w, rows, r0) = (layout.width, 9, 3);
            let run = |portable: bool| {
                let mut acc: Vec<f64> = (0..w * rows).map(|i| i as f64 * 0.25).collect();
                let mut scratch = RoughnessScratch::default();
                if portable {
                    rough.add_portable(&layout, (r0, rows), &mut acc, &mut scratch);
                } else {
                    rough.add(&layout, (r0, rows), &mut acc, &mut scratch);
                }
                acc.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
            };
            assert_eq!(run(false), run(true), "cell {cell_m} m");
        }
    }

    #[test]
    fn the_row_sums_equal_the_noise_cell_by_cell() {
        for cell_m in [0.5, 1.0, 2.0] {
            let p = WallParams {
                width_m: 40.0,
                length_m: 30.0,
                cell_m,
                ..WallParams::default()
            };
            let layout = Layout::new(&p).unwrap();
            let rough = Roughness::new(&p, &layout).unwrap();
            let (w, rows, r0) = (layout.width, 7, 5);
            let mut acc = vec![0.0; w * rows];
            rough.add(
                &layout,
                (r0, rows),
                &mut acc,
                &mut RoughnessScratch::default(),
            );
            for r in 0..rows {
                for c in 0..w {
                    let want: f64 = rough
                        .octaves
                        .iter()
                        .enumerate()
                        .map(|(k, o)| {
                            let key = stream_key(p.seed, stream::LATTICE + k as u64);
                            let tx = (layout.x(c) + o.offset[0]) / o.spacing;
                            let ty = (layout.y(r0 + r) + o.offset[1]) / o.spacing;
                            let (i, j) = (tx.floor(), ty.floor());
                            let (wx, wy) = (smoothstep(tx - i), smoothstep(ty - j));
                            let node = |di: i64, dj: i64| {
                                let h = Roughness::column_hash(key, i as i64 + di);
                                Roughness::node_of_column(h, j as i64 + dj)
                            };
                            let lerp = |a: f64, b: f64, t: f64| a + t * (b - a);
                            let top = lerp(node(0, 0), node(0, 1), wy);
                            let bottom = lerp(node(1, 0), node(1, 1), wy);
                            o.amplitude * lerp(top, bottom, wx)
                        })
                        .sum();
                    let got = acc[r * w + c];
                    assert!(
                        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                        "cell {cell_m} m, ({c}, {r}): {got} vs {want}"
                    );
                }
            }
        }
    }
}
