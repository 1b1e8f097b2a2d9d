//! The rows a band of the pair scan reads, as padded f32 copies with their sliding window
//! minima and maxima and per-chunk envelopes: what the scan's cheap rejections of flat
//! neighbourhoods are computed from (see `compat`).
//!
//! May touch: the rows it copies (read only).

use super::grid::Rows;

/// Columns screened together after the window test.
pub(super) const CHUNK: usize = 16;

/// Padded f32 copies of the rows a band reads: no-data and the margins are NaN, so that no
/// comparison with them holds; with each row's sliding minimum and maximum over the
/// neighbourhood's columns (NaN ignored), for the cheap rejection of flat neighbourhoods.
pub(super) struct RowCache {
    pub(super) w: usize,
    pub(super) stride: usize,
    pub(super) first_row: usize,
    data: Vec<f32>,
    win_min: Vec<f32>,
    win_max: Vec<f32>,
    /// Per row and chunk of [`CHUNK`] columns: the minimum of `win_min` and maximum of
    /// `win_max` over the chunk (the row's envelope over the chunk and its halo).
    env_min: Vec<f32>,
    env_max: Vec<f32>,
    pub(super) chunks: usize,
    /// Largest |z − z_ref| over the cached rows.
    pub(super) z_span: f64,
}

impl RowCache {
    pub(super) fn new(src: &Rows<'_>, first_row: usize, last_row: usize, pad: usize) -> Self {
        let w = src.grid.width;
        let stride = w + 2 * pad;
        let rows = last_row - first_row;
        let band = src.heights_of(first_row, last_row);
        let band_mask = src.nodata_of(first_row, last_row);
        // Reference height: the band's first valid height (only keeps the f32 values small).
        let first_valid = match band_mask {
            None => band.first().copied(),
            Some(m) => band
                .iter()
                .zip(m)
                .find(|&(_, &hole)| !hole)
                .map(|(&z, _)| z),
        };
        let z_ref = first_valid.unwrap_or(0.0);
        let mut data = vec![f32::NAN; stride * rows];
        for r in 0..rows {
            let out = &mut data[r * stride + pad..][..w];
            let hs = &band[r * w..(r + 1) * w];
            match band_mask {
                None => {
                    for (o, &z) in out.iter_mut().zip(hs) {
                        *o = z - z_ref;
                    }
                }
                Some(m) => {
                    for ((o, &z), &hole) in out.iter_mut().zip(hs).zip(&m[r * w..(r + 1) * w]) {
                        *o = if hole { f32::NAN } else { z - z_ref };
                    }
                }
            }
        }
        let mut win_min = vec![0f32; w * rows];
        let mut win_max = vec![0f32; w * rows];
        let mut scratch = vec![0f32; stride];
        let mut tmp = vec![0f32; stride];
        let len = 2 * pad + 1;
        for r in 0..rows {
            let row = &data[r * stride..(r + 1) * stride];
            // No-data never bounds a window: +inf for the minimum, −inf for the maximum.
            let no_holes = band_mask.is_none();
            for sign in [1.0f32, -1.0] {
                scratch.copy_from_slice(row);
                let fill = sign * f32::INFINITY;
                if no_holes {
                    scratch[..pad].fill(fill);
                    scratch[pad + w..].fill(fill);
                } else {
                    for s in &mut scratch {
                        if s.is_nan() {
                            *s = fill;
                        }
                    }
                }
                if sign > 0.0 {
                    sliding(
                        &mut scratch,
                        &mut tmp,
                        len,
                        &mut win_min[r * w..(r + 1) * w],
                        |a, b| if b < a { b } else { a },
                    );
                } else {
                    sliding(
                        &mut scratch,
                        &mut tmp,
                        len,
                        &mut win_max[r * w..(r + 1) * w],
                        |a, b| if b > a { b } else { a },
                    );
                }
            }
        }
        let chunks = w.div_ceil(CHUNK);
        let mut env_min = vec![f32::INFINITY; chunks * rows];
        let mut env_max = vec![f32::NEG_INFINITY; chunks * rows];
        for r in 0..rows {
            for (k, (mn, mx)) in win_min[r * w..(r + 1) * w]
                .chunks(CHUNK)
                .zip(win_max[r * w..(r + 1) * w].chunks(CHUNK))
                .enumerate()
            {
                env_min[r * chunks + k] = mn
                    .iter()
                    .fold(f32::INFINITY, |m, &v| if v < m { v } else { m });
                env_max[r * chunks + k] = mx
                    .iter()
                    .fold(f32::NEG_INFINITY, |m, &v| if v > m { v } else { m });
            }
        }
        // Largest |z − z_ref| over the valid values, from the envelopes (±inf: none).
        let mut z_span = 0f32;
        for (&mn, &mx) in env_min.iter().zip(&env_max) {
            for v in [-mn, mx] {
                if v.is_finite() && v > z_span {
                    z_span = v;
                }
            }
        }
        let z_span = f64::from(z_span);
        Self {
            w,
            stride,
            first_row,
            data,
            win_min,
            win_max,
            env_min,
            env_max,
            chunks,
            z_span,
        }
    }

    /// Columns of padding each side of a row.
    pub(super) fn pad(&self) -> usize {
        (self.stride - self.w) / 2
    }

    /// One past the last row held.
    pub(super) fn end_row(&self) -> usize {
        self.first_row + self.data.len() / self.stride
    }

    /// The padded row `r` (length width + 2 · pad).
    pub(super) fn row(&self, r: usize) -> &[f32] {
        &self.data[(r - self.first_row) * self.stride..][..self.stride]
    }

    /// Envelope (minimum, maximum) of row `r` per chunk, halo included.
    pub(super) fn envelope(&self, r: usize) -> (&[f32], &[f32]) {
        let k = (r - self.first_row) * self.chunks;
        (
            &self.env_min[k..k + self.chunks],
            &self.env_max[k..k + self.chunks],
        )
    }

    /// Minimum and maximum of row `r` over columns c − pad ..= c + pad, for each c.
    pub(super) fn window(&self, r: usize) -> (&[f32], &[f32]) {
        let k = (r - self.first_row) * self.w;
        (&self.win_min[k..k + self.w], &self.win_max[k..k + self.w])
    }
}

/// out[c] = op-reduction of row[c .. c + len] (len ≥ 1) by doubling spans; `row` and `tmp`
/// (same length) are overwritten.
fn sliding(
    row: &mut [f32],
    tmp: &mut [f32],
    len: usize,
    out: &mut [f32],
    op: impl Fn(f32, f32) -> f32,
) {
    let n = row.len();
    let mut span = 1;
    let (mut src, mut dst) = (row, tmp);
    while span * 2 <= len {
        for ((d, &a), &b) in dst[..n - span]
            .iter_mut()
            .zip(&src[..n - span])
            .zip(&src[span..])
        {
            *d = op(a, b);
        }
        std::mem::swap(&mut src, &mut dst);
        span *= 2;
    }
    let rest = len - span;
    for ((o, &a), &b) in out.iter_mut().zip(src.iter()).zip(&src[rest..]) {
        *o = op(a, b);
    }
}
