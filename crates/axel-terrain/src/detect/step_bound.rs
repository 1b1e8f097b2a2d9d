//! A bound that lets the pair scan skip whole chunks of a row before any pair test: the
//! largest height step between 4-adjacent cells near a point, measured on the plane of the
//! point's row.
//!
//! Why it is exact. On the plane of p1's row (slope α), let t = z − y tan α be the height off
//! that plane's trend; Definition 4.4's d is cos α · |t(p2) − t(p1)|, and a compatible pair
//! needs d > floor(offset) = max(H_min, sin θ_max · h), so |t(p2) − t(p1)| > floor / cos α.
//! Walk from p1 to p2 by n = |dc| + |dr| steps between 4-adjacent cells, staying inside their
//! bounding box: t telescopes, so some step changes t by more than floor / (n cos α). Hence a
//! p1 all of whose steps within its neighbourhood's box change t by at most τ / cos α, with
//! τ = min over offsets of floor / n (about sin θ_max / √2 = 0.45 m with the thesis's
//! values), has no compatible partner in the test that it is the p1 of (the other direction
//! is the other point's own test). A step touching a no-data
//! cell counts as infinite (the walk could not be made through it).
//!
//! Steps across rows r, r + 1 are measured on the plane of row r and widened by
//! |cell_y| · max |tan α_i − tan α_r| over the rows i within the neighbourhood's reach, so one
//! table serves every p1 row of the band; the f32 rounding of the steps is covered by a
//! bound (as in `compat`). It can only skip work, never pairs.
//!
//! May touch: the band's row cache and the row slopes (read only).

use super::compat::Neighbourhood;
use super::row_cache::{CHUNK, RowCache};

/// Per cached row and chunk of [`CHUNK`] columns: the largest step on the plane (see the
/// module doc) among the cells of the chunk and its column halo, and the threshold below
/// which a p1 row's chunk holds no compatible pair.
pub(super) struct StepBound {
    first_row: usize,
    rows: usize,
    chunks: usize,
    reach_rows: usize,
    /// Largest step per (row, chunk with halo), row-major.
    chunk_max: Vec<f32>,
    /// τ / cos α per cached row, m: a p1's chunk may hold a pair only where the largest
    /// step in its box reaches this (less the rounding bound).
    limit: Vec<f64>,
    /// Bound on the f32 rounding of the steps, m.
    eps: f64,
}

impl StepBound {
    /// The bound for the rows of `cache`, on a grid of `height` rows with row spacing
    /// `cell_y_m`, rows sloped `slopes` (rad, whole grid).
    pub(super) fn new(
        cache: &RowCache,
        slopes: &[f64],
        nb: &Neighbourhood,
        [cell_x_m, cell_y_m]: [f64; 2],
        theta_max_rad: f64,
        height: usize,
    ) -> Self {
        let (w, pad) = (cache.w, cache.pad());
        let (first, end) = (cache.first_row, cache.end_row());
        let rows = end - first;
        let chunks = w.div_ceil(CHUNK);
        let rr = nb.reach_rows;
        let rc = nb.reach_cols;
        // tan α of the rows whose planes the band's steps are measured on or widened for.
        let lo_row = first.saturating_sub(rr);
        let tan: Vec<f64> = slopes[lo_row..(end + rr).min(height)]
            .iter()
            .map(|a| a.tan())
            .collect();
        let tan_of = |r: usize| tan[r - lo_row];
        // Rounding: heights relative to the band's reference, one subtraction each, the trend
        // term, and the sum of the two; 8 ε of everything involved is a wide bound.
        let tan_max = (first..end).fold(0f64, |m, r| m.max(tan_of(r).abs()));
        let eps = 8.0
            * f64::from(f32::EPSILON)
            * (2.0 * cache.z_span + cell_y_m.abs() * (tan_max + 1.0) + 1.0);
        // τ / cos α per cached row (the same α gives the same value: reuse the last).
        let mut last: Option<(f64, f64)> = None;
        let limit = (first..end)
            .map(|r| {
                let a = slopes[r];
                match last {
                    Some((la, t)) if la == a => t,
                    _ => {
                        let t = tau(nb, a, cell_x_m, cell_y_m, theta_max_rad) / a.cos();
                        last = Some((a, t));
                        t
                    }
                }
            })
            .collect();

        let mut steps = vec![0f32; w];
        let mut chunk_max = vec![0f32; rows * chunks];
        for r in first..end {
            let z = &cache.row(r)[pad..pad + w];
            // Widening of the cross-row step for the p1 rows that read it.
            let lo = r.saturating_sub(rr);
            let hi = (r + rr + 1).min(height);
            let spread = (lo..hi).fold(0f64, |m, k| m.max((tan_of(k) - tan_of(r)).abs()));
            let trend = (cell_y_m * tan_of(r)) as f32;
            let widen = (cell_y_m.abs() * spread) as f32;
            // Along the row: between c and c + 1 (none after the last column).
            for (s, pair) in steps.iter_mut().zip(z.windows(2)) {
                *s = (pair[1] - pair[0]).abs();
            }
            steps[w - 1] = 0.0;
            // Across rows: between r and r + 1 (none after the last cached row: no p1 of the
            // band walks there).
            if r + 1 < end {
                let below = &cache.row(r + 1)[pad..pad + w];
                for ((s, &a), &b) in steps.iter_mut().zip(z).zip(below) {
                    let across = (b - a - trend).abs() + widen;
                    *s = if across > *s { across } else { *s };
                }
                // No-data: NaN stays NaN through the arithmetic; make it infinite.
                for ((s, &a), &b) in steps.iter_mut().zip(z).zip(below) {
                    if a.is_nan() || b.is_nan() {
                        *s = f32::INFINITY;
                    }
                }
            }
            for (s, pair) in steps.iter_mut().zip(z.windows(2)) {
                if pair[0].is_nan() || pair[1].is_nan() {
                    *s = f32::INFINITY;
                }
            }
            if z[w - 1].is_nan() {
                steps[w - 1] = f32::INFINITY;
            }
            let out = &mut chunk_max[(r - first) * chunks..][..chunks];
            for (k, m) in out.iter_mut().enumerate() {
                let c0 = (k * CHUNK).saturating_sub(rc);
                let c1 = ((k + 1) * CHUNK + rc).min(w);
                *m = steps[c0..c1]
                    .iter()
                    .fold(0f32, |m, &v| if v > m { v } else { m });
            }
        }
        Self {
            first_row: first,
            rows,
            chunks,
            reach_rows: rr,
            chunk_max,
            limit,
            eps,
        }
    }

    /// Flags per chunk of p1 row `i` (1: may hold a pair, 0: holds none) into `active`;
    /// returns whether any chunk may.
    pub(super) fn active(&self, i: usize, active: &mut [u8]) -> bool {
        let lo = i.saturating_sub(self.reach_rows).max(self.first_row) - self.first_row;
        let hi = (i + self.reach_rows + 1).min(self.first_row + self.rows) - self.first_row;
        // d = cos α · |Δt| must exceed the floor, so |Δt| > floor / cos α.
        let threshold = (self.limit[i - self.first_row] * (1.0 - 1e-6) - self.eps) as f32;
        let mut any = 0u8;
        for (k, a) in active.iter_mut().enumerate().take(self.chunks) {
            let m = (lo..hi)
                .map(|r| self.chunk_max[r * self.chunks + k])
                .fold(0f32, |m, v| if v > m { v } else { m });
            *a = u8::from(m >= threshold);
            any |= *a;
        }
        any != 0
    }
}

/// τ for a p1 row of slope `alpha` (rad): the least, over the neighbourhood's offsets, of the
/// smallest distance d off the row's plane a compatible pair at that offset can have, divided
/// by the offset's n = |dc| + |dr| steps.
///
/// That smallest d: the pair is compatible when d / ‖p2 − p1‖ > sin θ_max, i.e. d > tan θ_max · q
/// with q the pair's distance along the plane. q² = dx² + u², u the in-plane down-slope
/// component, u = (dy ± d sin α) / cos α, so q² ≥ dx² + ((|dy| − d |sin α|)₊ / cos α)². The
/// right side falls as d grows, so the d where the two sides meet is a floor: the root of
/// A d² + B d + C = 0 (A = 1 − T s² / c², B = 2 T |dy| s / c², C = −T (dx² + dy² / c²),
/// T = tan² θ_max, s = |sin α|, c = cos α) while d s ≤ |dy|, else tan θ_max · |dx|. Rows
/// steeper than 90° − θ_max (A ≤ 0) keep the plain floor sin θ_max · h, which holds always;
/// so does H_min. The floor used is the largest of these, less 1e-9 relative.
fn tau(nb: &Neighbourhood, alpha: f64, cell_x_m: f64, cell_y_m: f64, theta_max_rad: f64) -> f64 {
    let t2 = theta_max_rad.tan().powi(2);
    let (s, c) = (alpha.sin().abs(), alpha.cos());
    let a = 1.0 - t2 * s * s / (c * c);
    nb.offsets
        .iter()
        .map(|o| {
            let (dx, dy) = (
                (o.dc as f64 * cell_x_m).abs(),
                (o.dr as f64 * cell_y_m).abs(),
            );
            let exact = if a > 0.0 {
                let b = 2.0 * t2 * dy * s / (c * c);
                let cc = -t2 * (dx * dx + dy * dy / (c * c));
                let root = (-b + (b * b - 4.0 * a * cc).sqrt()) / (2.0 * a);
                if root * s <= dy {
                    root
                } else {
                    theta_max_rad.tan() * dx
                }
            } else {
                0.0
            };
            let floor = o.floor_m.max(exact * (1.0 - 1e-9));
            floor / (o.dc.unsigned_abs() + o.dr.unsigned_abs()) as f64
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::super::compat::{Neighbourhood, sloped_compatible};
    use super::super::grid::Rows;
    use super::*;
    use crate::{Dem, DetectionParams};

    /// Row slopes varying over the grid (rad), within ±`max`.
    fn slopes(h: usize, max: f64, seed: f64) -> Vec<f64> {
        (0..h)
            .map(|r| -max * (0.6 + 0.4 * (seed + r as f64 * 0.37).sin()))
            .collect()
    }

    /// A rough sloped DEM (rows follow their planes), with steps of every size near τ and a
    /// few holes; deterministic from `seed`.
    fn rough(w: usize, h: usize, slopes: &[f64], seed: u64, holes: bool) -> Dem {
        let mut s = seed | 1;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut y_trend = 0.0;
        let mut z = Vec::with_capacity(w * h);
        for &a in slopes.iter().take(h) {
            y_trend += a.tan();
            for _ in 0..w {
                // Mostly gentle ground, sometimes a step of up to 1.5 m.
                let bump = if rnd() < 0.03 {
                    1.5 * rnd()
                } else {
                    0.2 * rnd()
                };
                z.push((y_trend + bump) as f32);
            }
        }
        let mask = holes.then(|| (0..w * h).map(|_| rnd() < 0.02).collect());
        Dem::with_nodata(w, h, 1.0, 1.0, z, mask).unwrap()
    }

    /// Every directed compatible pair's p1 lies in a chunk the bound flags (brute force over
    /// the neighbourhood, Definition 4.4 against p1's row).
    #[test]
    fn no_chunk_with_a_pair_is_skipped() {
        let p = DetectionParams::default();
        let nb = Neighbourhood::new(1.0, 1.0, &p).unwrap();
        let (w, h) = (70, 60);
        let mut checked = 0;
        let mut skipped = 0;
        for seed in 1..8u64 {
            let sl = slopes(h, 0.6, seed as f64);
            let dem = rough(w, h, &sl, seed, seed % 2 == 0);
            let rows = Rows::of_dem(&dem);
            let cache = RowCache::new(&rows, 0, h, nb.reach_cols);
            let bound = StepBound::new(&cache, &sl, &nb, [1.0, 1.0], p.theta_max_rad, h);
            let mut active = vec![0u8; cache.chunks];
            for (r, &slope) in sl.iter().enumerate() {
                bound.active(r, &mut active);
                skipped += active.len() - active.iter().map(|&a| usize::from(a)).sum::<usize>();
                for c in 0..w {
                    let Some(z1) = dem.get(c, r) else { continue };
                    let p1 = [dem.x_m(c), dem.y_m(r), z1];
                    let paired = nb.offsets.iter().any(|o| {
                        let (c2, r2) = (c as isize + o.dc, r as isize + o.dr);
                        (0..w as isize).contains(&c2)
                            && (0..h as isize).contains(&r2)
                            && dem.get(c2 as usize, r2 as usize).is_some_and(|z2| {
                                let p2 = [dem.x_m(c2 as usize), dem.y_m(r2 as usize), z2];
                                sloped_compatible(p1, p2, slope, &p)
                            })
                    });
                    if paired {
                        checked += 1;
                        assert_eq!(
                            active[c / CHUNK],
                            1,
                            "seed {seed}: pair from ({c}, {r}) skipped"
                        );
                    }
                }
            }
        }
        // The terrains must exercise both outcomes.
        assert!(checked > 100, "only {checked} paired points");
        assert!(skipped > 0, "the bound never skipped a chunk");
    }

    /// Where the bound is tight: a uniform diagonal ramp on a plane, steepened until the
    /// diagonal neighbours just become compatible (bisection on Definition 4.4 itself); 2 %
    /// steeper, every row is flagged. A τ 5 % too large would skip these pairs.
    #[test]
    fn the_bound_is_tight_on_a_diagonal_ramp() {
        let p = DetectionParams::default();
        let nb = Neighbourhood::new(1.0, 1.0, &p).unwrap();
        let (w, h) = (40, 30);
        for deg in [0.0f64, 15.0, 30.0] {
            let a = -deg.to_radians();
            // Heights off the plane rise by g per step across and per step down.
            let diagonal =
                |g: f64| sloped_compatible([0.0, 0.0, 0.0], [1.0, 1.0, a.tan() + 2.0 * g], a, &p);
            let (mut lo, mut hi) = (0.0, 2.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if diagonal(mid) { hi = mid } else { lo = mid }
            }
            let g = hi * 1.02;
            let bound_for = |g: f64| {
                let z = (0..w * h)
                    .map(|i| ((i / w) as f64 * a.tan() + g * ((i % w) + i / w) as f64) as f32)
                    .collect();
                let dem = Dem::new(w, h, 1.0, 1.0, z).unwrap();
                let rows = Rows::of_dem(&dem);
                let cache = RowCache::new(&rows, 0, h, nb.reach_cols);
                let sl = vec![a; h];
                let bound = StepBound::new(&cache, &sl, &nb, [1.0, 1.0], p.theta_max_rad, h);
                let mut active = vec![0u8; cache.chunks];
                (0..h).all(|r| bound.active(r, &mut active))
            };
            assert!(diagonal(g));
            assert!(
                bound_for(g),
                "{deg} deg: a ramp with compatible diagonals skipped"
            );
            // And a ramp 10 % below the compatible one is skipped (the bound is that tight).
            assert!(
                !bound_for(hi * 0.9),
                "{deg} deg: a ramp without pairs flagged"
            );
        }
    }

    /// On a clean plane of any slope nothing is flagged: the steps are measured on the
    /// row's own plane (a wrong trend would flag every row of a 30° plane).
    #[test]
    fn a_clean_plane_is_skipped_whole() {
        let p = DetectionParams::default();
        let nb = Neighbourhood::new(1.0, 1.0, &p).unwrap();
        let (w, h) = (50, 40);
        for deg in [0.0f64, 20.0, 30.0, 38.0] {
            let a = -deg.to_radians();
            let sl = vec![a; h];
            let z = (0..w * h)
                .map(|i| ((i / w) as f64 * a.tan()) as f32)
                .collect();
            let dem = Dem::new(w, h, 1.0, 1.0, z).unwrap();
            let rows = Rows::of_dem(&dem);
            let cache = RowCache::new(&rows, 0, h, nb.reach_cols);
            let bound = StepBound::new(&cache, &sl, &nb, [1.0, 1.0], p.theta_max_rad, h);
            let mut active = vec![0u8; cache.chunks];
            for r in 0..h {
                assert!(!bound.active(r, &mut active), "{deg} deg: row {r} flagged");
            }
        }
    }
}
