//! Sloped-terrain compatibility (Definition 4.4) and the parallel scan that finds every
//! compatible pair of a DEM.
//!
//! Entry points: [`sloped_compatible`] (the definition, exact, f64), [`Neighbourhood::new`]
//! (the grid offsets a compatible pair can have) and [`scan`] (every compatible pair, marked
//! with its joining segment into the obstacle mask).
//!
//! How the scan stays exact: a pair can only be compatible if d > sin θ_max · ‖p2 − p1‖ ≥
//! sin θ_max · h, with h the horizontal distance, and d < H_max; so h < H_max / sin θ_max for
//! every compatible pair whatever α is, and the neighbourhood holds every grid offset with
//! sin θ_max · h < H_max. Per row of p1, with α hoisted, d = cos α · |z1 − z2 + (y2 − y1) tan α|
//! is screened in f32 over whole rows (a loop the compiler vectorises) against the offset's
//! floor max(H_min, sin θ_max · h) and H_max, widened by a bound on the f32 rounding error;
//! the pairs that pass go through a conservative f32 pre-check of d / ‖p2 − p1‖ > sin θ_max
//! (`steep_enough`, with the same error bound and a relative margin), and only those are
//! decided by the f64 definition. No pair is found that the definition rejects, none is
//! missed that it accepts.
//!
//! Flat neighbourhoods are rejected before the screen, in two steps that can only skip
//! work, never pairs: per chunk of 16 columns, the envelopes (min/max over the chunk and
//! its column halo) of the rows of p1 and p2; then per point, the sliding min/max of the
//! p2 row over the neighbourhood's columns. |a − b| ≤ max(a − min, max − a) holds for every
//! b in the window, also in f32 (rounding is monotonic). On the crater wall about 90 % of
//! the (row, row offset, chunk) triples are skipped.
//!
//! Past the cross-slope edge (a row whose cross slope k tilts the ground by γ > θ_max against
//! the row plane, tan γ = |k| cos α: there the row plane sees a clean plane as obstacles) the
//! row is measured against its own plane with the cross slope instead, every pair of the row
//! decided by the f64 definition without the screen (`cross_tilt`; no row of the thesis's
//! wall is such a row, so its scan is unchanged).
//!
//! May touch: the [`Dem`] (read only), the row slopes, the mask it is given.

use rayon::prelude::*;

use super::DetectionParams;
use super::grid::Rows;
use super::row_cache::{CHUNK, RowCache};
use super::step_bound::StepBound;
use crate::Dem;
use crate::error::{Result, TerrainError};
use crate::progress::Progress;

/// The largest neighbourhood radius, in cells, the scan accepts.
pub(crate) const MAX_REACH_CELLS: usize = 64;

/// Sloped-terrain compatibility, Definition 4.4: whether `p2` is compatible with `p1` on
/// terrain of slope `slope_rad` (signed, the plane through `p1` is z − z1 = tan α (y − y1)).
///
/// Points are [x, y, z] in metres. d = |(z1 − z2) cos α − (y1 − y2) sin α| is the distance of
/// `p2` from that plane; `p2` is compatible when H_min < d < H_max and d / ‖p2 − p1‖ >
/// sin θ_max. With a single α the relation is symmetric in `p1` and `p2`.
pub fn sloped_compatible(
    p1: [f64; 3],
    p2: [f64; 3],
    slope_rad: f64,
    params: &DetectionParams,
) -> bool {
    compatible_with(
        p1,
        p2,
        slope_rad.cos(),
        slope_rad.sin(),
        params.theta_max_rad.sin(),
        params,
    )
}

/// [`sloped_compatible`] with cos α, sin α and sin θ_max computed by the caller.
#[inline]
pub(crate) fn compatible_with(
    p1: [f64; 3],
    p2: [f64; 3],
    cos_a: f64,
    sin_a: f64,
    sin_theta: f64,
    params: &DetectionParams,
) -> bool {
    let d = ((p1[2] - p2[2]) * cos_a - (p1[1] - p2[1]) * sin_a).abs();
    let dx = p2[0] - p1[0];
    let dy = p2[1] - p1[1];
    let dz = p2[2] - p1[2];
    let dist = (dx * dx + dy * dy + dz * dz).sqrt();
    params.h_min_m < d && d < params.h_max_m && d / dist > sin_theta
}

/// One grid offset (columns, rows) from p1 to a p2 that can be compatible with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Offset {
    pub dc: isize,
    pub dr: isize,
    /// max(H_min, sin θ_max · h): d must exceed this for any compatible pair at this offset.
    pub floor_m: f64,
}

/// Every grid offset at which a compatible pair can lie (Definition 4.4 bounds).
#[derive(Debug, Clone)]
pub(crate) struct Neighbourhood {
    pub offsets: Vec<Offset>,
    /// Largest |dc|.
    pub reach_cols: usize,
    /// Largest |dr|.
    pub reach_rows: usize,
}

impl Neighbourhood {
    /// Offsets (dc, dr) ≠ (0, 0) whose horizontal distance h satisfies sin θ_max · h < H_max
    /// (with a relative slack of 1e-9 so that rounding can never drop a compatible pair).
    pub fn new(cell_x_m: f64, cell_y_m: f64, params: &DetectionParams) -> Result<Self> {
        let sin_t = params.theta_max_rad.sin();
        let reach_m = params.h_max_m / sin_t * (1.0 + 1e-9);
        let reach_cols = (reach_m / cell_x_m).floor();
        let reach_rows = (reach_m / cell_y_m).floor();
        let limit = MAX_REACH_CELLS as f64;
        if reach_cols > limit || reach_rows > limit {
            return Err(TerrainError::InvalidParameter {
                name: "h_max_m",
                value: params.h_max_m,
                reason: "H_max / sin(theta_max) spans more than 64 cells: coarsen the DEM or lower H_max",
            });
        }
        let (rc, rr) = (reach_cols as isize, reach_rows as isize);
        let mut offsets = Vec::new();
        for dr in -rr..=rr {
            for dc in -rc..=rc {
                if dc == 0 && dr == 0 {
                    continue;
                }
                let h = (dc as f64 * cell_x_m).hypot(dr as f64 * cell_y_m);
                if sin_t * h < params.h_max_m * (1.0 + 1e-9) {
                    offsets.push(Offset {
                        dc,
                        dr,
                        floor_m: params.h_min_m.max(sin_t * h),
                    });
                }
            }
        }
        Ok(Self {
            offsets,
            reach_cols: rc as usize,
            reach_rows: rr as usize,
        })
    }
}

/// What the pair scan found.
#[derive(Debug)]
pub(crate) struct PairScan {
    /// 1 where a cell is an end of a compatible pair or on the segment joining one.
    pub mask: Vec<u8>,
    /// Unordered compatible pairs (a pair found in both directions counts once).
    pub pairs: usize,
    /// Cells that are an end of at least one compatible pair.
    pub endpoints: usize,
    /// Cells set in the mask (ends and segments).
    pub marked: usize,
    /// Connected components of the graph whose vertices are the compatible points and
    /// whose edges are the compatible pairs: Definition 4.3's obstacles, before segments,
    /// bridging and the fill merge them into groups.
    pub components: usize,
}

/// Rows of p1 handled by one parallel task.
pub(crate) const BAND_ROWS: usize = 96;

/// Every compatible pair of `dem` (Definition 4.4, each pair against the plane of its p1's
/// row, both directions), marked into a mask with the 4-connected segment joining its ends.
/// One unit of `progress` per band of [`BAND_ROWS`] rows; errs once it stopped.
pub(crate) fn scan(
    dem: &Dem,
    slopes: &[f64],
    params: &DetectionParams,
    progress: &Progress<'_>,
) -> Result<PairScan> {
    let nb = Neighbourhood::new(dem.cell_x_m(), dem.cell_y_m(), params)?;
    let (w, h) = (dem.width(), dem.height());
    let mut mask = vec![0u8; w * h];
    let trig = row_trig(slopes);
    let rows = Rows::of_dem(dem);
    let bands = scan_rows(
        &rows,
        slopes,
        &trig,
        params,
        &nb,
        (0, h),
        &mut mask,
        progress,
    );
    progress.check()?;
    let pairs = bands.iter().map(|b| b.pairs).sum();
    let components = pair_components(&bands);
    let (endpoints, marked) = settle_mask(&mut mask);
    Ok(PairScan {
        mask,
        pairs,
        endpoints,
        marked,
        components,
    })
}

/// (sin α, cos α) per row, computed once.
pub(crate) fn row_trig(slopes: &[f64]) -> Vec<(f64, f64)> {
    slopes.iter().map(|a| (a.sin(), a.cos())).collect()
}

/// Scans the p1 rows `row0 .. row1` (`row0` a multiple of [`BAND_ROWS`], so that the bands
/// and their f32 reference heights are those of a whole-grid scan) into `mask` (the whole
/// grid's, w × h): bit 1 on every segment cell, bit 2 on every endpoint. `rows` must hold
/// the rows `row0 − reach .. row1 + reach` (clamped to the grid). Returns each band's pairs.
/// Each band done is one unit of `progress`; once it stopped, the bands not begun are
/// skipped (found empty): the caller must then discard the result.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scan_rows(
    rows: &Rows<'_>,
    slopes: &[f64],
    trig: &[(f64, f64)],
    params: &DetectionParams,
    nb: &Neighbourhood,
    (row0, row1): (usize, usize),
    mask: &mut [u8],
    progress: &Progress<'_>,
) -> Vec<BandOut> {
    let w = rows.grid.width;
    debug_assert_eq!(row0 % BAND_ROWS, 0);
    debug_assert!(rows.first <= row0.saturating_sub(nb.reach_rows));
    debug_assert!(rows.end() >= (row1 + nb.reach_rows).min(rows.grid.height));
    let bands: Vec<BandOut> = mask[row0 * w..row1 * w]
        .par_chunks_mut(BAND_ROWS * w)
        .enumerate()
        .map(|(b, band_mask)| {
            if progress.stopped() {
                return BandOut::default();
            }
            let out = scan_band(
                rows,
                slopes,
                trig,
                params,
                nb,
                row0 + b * BAND_ROWS,
                band_mask,
            );
            progress.advance(1);
            out
        })
        .collect();
    for band in &bands {
        for &cell in &band.spill {
            mask[cell as usize] |= 1;
        }
        for &cell in &band.endpoint_spill {
            mask[cell as usize] |= 2;
        }
    }
    bands
}

/// Counts the endpoints (bit 2) and marked cells (any bit) of a scanned mask and leaves it
/// 0/1. An endpoint can be found from another band, hence the count after every band.
/// Eight cells at a time (a cell holds 0..=3).
pub(crate) fn settle_mask(mask: &mut [u8]) -> (usize, usize) {
    const LOW: u64 = 0x0101_0101_0101_0101;
    mask.par_chunks_mut(1 << 16)
        .map(|chunk| {
            let (mut e, mut m) = (0usize, 0usize);
            let mut words = chunk.chunks_exact_mut(8);
            for word in &mut words {
                let v = u64::from_le_bytes((&*word).try_into().expect("8 bytes"));
                let any = (v | v >> 1) & LOW;
                e += (v >> 1 & LOW).count_ones() as usize;
                m += any.count_ones() as usize;
                word.copy_from_slice(&any.to_le_bytes());
            }
            for v in words.into_remainder() {
                e += usize::from(*v >> 1 & 1);
                m += usize::from(*v != 0);
                *v = u8::from(*v != 0);
            }
            (e, m)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// Connected components of the compatible-pair graph (Definition 4.3: two points belong to
/// the same obstacle when a chain of compatible pairs links them), by union–find over the
/// distinct endpoints, numbered as first met through an open-addressing table (no sort of
/// the endpoints). The count does not depend on the order the pairs were found in.
fn pair_components(bands: &[BandOut]) -> usize {
    /// Root of `i`, halving the path on the way.
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    let edges = bands.iter().map(|b| b.edges.len()).sum::<usize>();
    let mut ids = CellIds::with_room(2 * edges);
    let mut parent: Vec<u32> = Vec::with_capacity(2 * edges);
    let mut merges = 0;
    for e in bands.iter().flat_map(|b| &b.edges) {
        let [a, b] = e.map(|cell| {
            let (id, new) = ids.id(cell);
            if new {
                parent.push(id);
            }
            id
        });
        let (a, b) = (root(&mut parent, a), root(&mut parent, b));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
            merges += 1;
        }
    }
    parent.len() - merges
}

/// Dense ids 0, 1, … for cell indices, in the order first asked: an open-addressing table
/// (linear probing, at most half full, multiplicative hash).
struct CellIds {
    /// Cell index per slot, `u32::MAX` when empty.
    keys: Vec<u32>,
    /// Id per slot.
    values: Vec<u32>,
    /// Ids given so far.
    len: u32,
    /// 32 − log2(slots), for the hash's shift.
    shift: u32,
}

impl CellIds {
    /// A table for up to `n` distinct cells.
    fn with_room(n: usize) -> Self {
        let slots = (2 * n).next_power_of_two().max(16);
        Self {
            keys: vec![u32::MAX; slots],
            values: vec![0; slots],
            len: 0,
            shift: 32 - slots.trailing_zeros(),
        }
    }

    /// The id of `cell`, and whether it was new.
    #[inline]
    fn id(&mut self, cell: u32) -> (u32, bool) {
        let mask = self.keys.len() - 1;
        let mut k = (cell.wrapping_mul(0x9E37_79B1) >> self.shift) as usize;
        loop {
            match self.keys[k] {
                c if c == cell => return (self.values[k], false),
                u32::MAX => {
                    self.keys[k] = cell;
                    self.values[k] = self.len;
                    self.len += 1;
                    return (self.len - 1, true);
                }
                _ => k = (k + 1) & mask,
            }
        }
    }
}

/// One band's results: pairs counted there, mask cells outside the band.
#[derive(Default)]
pub(crate) struct BandOut {
    /// Unordered pairs counted in the band.
    pub pairs: usize,
    /// The counted pairs, as cell indices (each unordered pair once).
    pub edges: Vec<[u32; 2]>,
    /// Segment cells that fall outside the band's rows.
    spill: Vec<u32>,
    /// Endpoint cells outside the band's rows.
    endpoint_spill: Vec<u32>,
}

/// Scans the p1 rows `row0 ..` of one band.
///
/// Long (about 150 lines) on purpose: the hot loop nest of Definition 4.4's pair scan (rows ×
/// the neighbourhood's offsets × cells over one shifted row), whose per-band state (row
/// cache, shifted row, spills of pairs that leave the band) the loop bodies update together;
/// the reference it must equal is `reference_tests.rs`.
fn scan_band(
    src: &Rows<'_>,
    slopes: &[f64],
    trig: &[(f64, f64)],
    params: &DetectionParams,
    nb: &Neighbourhood,
    row0: usize,
    band_mask: &mut [u8],
) -> BandOut {
    let (w, h) = (src.grid.width, src.grid.height);
    let rows = band_mask.len() / w;
    let row1 = row0 + rows;
    let first = row0.saturating_sub(nb.reach_rows);
    let last = (row1 + nb.reach_rows).min(h);
    let pad = nb.reach_cols;
    let cache = RowCache::new(src, first, last, pad);
    let bound = StepBound::new(&cache, slopes, nb, src.grid.cell_m, params.theta_max_rad, h);
    let mut active = vec![0u8; cache.chunks];
    let sin_t = params.theta_max_rad.sin();
    let cell_y_f64 = src.grid.cell_m[1];
    let cell_y = cell_y_f64 as f32;
    let eps_rel = 8.0 * f64::from(f32::EPSILON);
    let mut out = BandOut {
        pairs: 0,
        edges: Vec::new(),
        spill: Vec::new(),
        endpoint_spill: Vec::new(),
    };
    let mut shifted = vec![0f32; w];
    // Per chunk of columns: whether its envelope test passed (for one row and row offset).
    let mut pass = vec![0u8; cache.chunks];
    // Screening floors of the offsets of one row offset (reused from row to row).
    let mut lows: Vec<f32> = Vec::with_capacity(2 * pad + 1);
    // Horizontal distance squared of each offset, for the slope pre-check.
    let h2: Vec<f32> = nb
        .offsets
        .iter()
        .map(|o| {
            let (x, y) = (o.dc as f64 * src.grid.cell_m[0], o.dr as f64 * cell_y_f64);
            (x * x + y * y) as f32
        })
        .collect();
    let sin2_t = (sin_t * sin_t) as f32;
    // Offsets grouped by row offset dr, for the per-dr shift.
    // (dr, its offsets, their index of the first one in `nb.offsets`).
    let mut by_dr: Vec<(isize, Vec<Offset>, usize)> = Vec::new();
    for (k, off) in nb.offsets.iter().enumerate() {
        match by_dr.last_mut() {
            Some((dr, v, _)) if *dr == off.dr => v.push(*off),
            _ => by_dr.push((off.dr, vec![*off], k)),
        }
    }
    // Rows past the cross-slope edge, with their cross slope (see [`cross_tilt`]): measured
    // against their own plane with the cross slope, pair by pair, instead of the screen.
    let tilt: Vec<Option<[f64; 2]>> = (first..last)
        .map(|r| cross_tilt(src, r, (first, last), slopes[r], params.theta_max_rad))
        .collect();
    let ctx = Decide {
        src,
        trig,
        params,
        sin_t,
        row0,
        row1,
        tilt: &tilt,
        first,
    };
    for (i, &alpha) in slopes.iter().enumerate().take(row1).skip(row0) {
        if let Some(g) = tilt[i - first] {
            let n = tilted_normal(g);
            for c in (0..w).filter(|&c| !src.hole(c, i)) {
                for off in &nb.offsets {
                    ctx.decide(i, c, off, Plane::Tilted(n), band_mask, &mut out);
                }
            }
            continue;
        }
        let (sin_a, cos_a) = trig[i];
        let tan_a = alpha.tan();
        let zi = cache.row(i);
        let zi_core = &zi[pad..pad + w];
        if !bound.active(i, &mut active) || zi_core.iter().all(|z| z.is_nan()) {
            continue;
        }
        let hi_scaled = params.h_max_m / cos_a;
        let (emin_i, emax_i) = cache.envelope(i);
        // Screening thresholds per offset, in units of d / cos α, widened by the f32 error.
        let cos_f = cos_a as f32;
        for (dr, offs, k0) in &by_dr {
            let j = i as isize + dr;
            if j < 0 || j >= h as isize {
                continue;
            }
            let zj = cache.row(j as usize);
            let s_k = (*dr as f64 * f64::from(cell_y) * tan_a) as f32;
            let eps = (eps_rel * (cache.z_span + f64::from(s_k.abs()) + hi_scaled) + 1e-12) as f32;
            let hi = hi_scaled as f32 + eps;
            lows.clear();
            lows.extend(offs.iter().map(|off| (off.floor_m / cos_a) as f32 - eps));
            let lo_min = lows
                .iter()
                .copied()
                .fold(f32::INFINITY, |m, v| if v < m { v } else { m });
            let (win_min, win_max) = cache.window(j as usize);
            // Chunks of columns where no partner in row j can be far enough from the plane
            // through p1 are skipped: |a − b| ≤ max(a − min, max − a) for every b in the
            // window, also after f32 rounding (it is monotonic).
            let (emin_j, emax_j) = cache.envelope(j as usize);
            // First the chunks' envelopes (both with halo, so a superset): no pair can pass
            // when the whole chunk of row i and the window of row j are close. Tested for
            // all chunks at once, branch-free (vectorised), then only the chunks that pass.
            for ((((p, &act), (&mn_i, &mx_i)), &mn_j), &mx_j) in pass
                .iter_mut()
                .zip(&active)
                .zip(emin_i.iter().zip(emax_i))
                .zip(emin_j)
                .zip(emax_j)
            {
                let (zmin, zmax) = (mn_i + s_k, mx_i + s_k);
                *p = act & (u8::from(zmax - mn_j > lo_min) | u8::from(mx_j - zmin > lo_min));
            }
            for ch in pass
                .iter()
                .enumerate()
                .filter(|&(_, &p)| p != 0)
                .map(|(ch, _)| ch)
            {
                let c0 = ch * CHUNK;
                let c1 = (c0 + CHUNK).min(w);
                for (s, &z) in shifted[c0..c1].iter_mut().zip(&zi_core[c0..c1]) {
                    *s = z + s_k;
                }
                let mut need = 0u32;
                for ((&a, &mn), &mx) in shifted[c0..c1]
                    .iter()
                    .zip(&win_min[c0..c1])
                    .zip(&win_max[c0..c1])
                {
                    need |= u32::from(a - mn > lo_min) | u32::from(mx - a > lo_min);
                }
                if need == 0 {
                    continue;
                }
                for ((off, &lo), &h2_off) in offs.iter().zip(&lows).zip(&h2[*k0..]) {
                    let start = (pad as isize + off.dc) as usize;
                    let mut hit = [0u32; CHUNK];
                    let hit = &mut hit[..c1 - c0];
                    screen(&shifted[c0..c1], &zj[start + c0..start + c1], lo, hi, hit);
                    if hit.iter().fold(0, |acc, &x| acc | x) == 0 {
                        continue;
                    }
                    for (q, &x) in hit.iter().enumerate() {
                        let c = c0 + q;
                        if x != 0
                            && steep_enough(
                                shifted[c],
                                zj[start + c],
                                zi_core[c],
                                eps,
                                cos_f,
                                h2_off,
                                sin2_t,
                            )
                        {
                            ctx.decide(
                                i,
                                c0 + q,
                                off,
                                Plane::Row { cos_a, sin_a },
                                band_mask,
                                &mut out,
                            );
                        }
                    }
                }
            }
        }
    }
    out
}

/// What deciding a screened pair needs.
struct Decide<'a> {
    src: &'a Rows<'a>,
    trig: &'a [(f64, f64)],
    params: &'a DetectionParams,
    sin_t: f64,
    row0: usize,
    row1: usize,
    /// [`cross_tilt`] of the rows `first ..` the band reads.
    tilt: &'a [Option<[f64; 2]>],
    first: usize,
}

/// The plane a pair is measured against: its p1's row plane (Definition 4.4), or, on a row
/// past the cross-slope edge, that row's plane with its cross slope (upward unit normal).
#[derive(Clone, Copy)]
enum Plane {
    Row { cos_a: f64, sin_a: f64 },
    Tilted([f64; 3]),
}

/// The ground's gradient `(∂z/∂x, ∂z/∂y)` at row `r` when the row lies past the cross-slope
/// edge, else `None`. A plane of cross slope k and down-slope α makes the angle γ with the row
/// plane of slope α where tan γ = |k| cos α (see `cross_slope_tests.rs`); once γ > θ_max
/// every pair of the clean plane far enough from the row plane is also steep enough against
/// it, and the row plane sees the ground itself as obstacles. Such a row is measured against
/// the ground's own plane: its gradient the medians over the row's cells of the central
/// differences across x and along y (rows `window` = `first .. last` the band reads; one-sided
/// at their ends), so that what stands on a few cells (a box, whose steps also bend the row's
/// mean slope) does not tilt it. The row's data and the band's window alone decide it, as the
/// same for a streamed band as for the whole grid. A cheap least-squares cross slope (every fourth
/// cell) screens the rows first (`alpha_rad` the row's slope): on a wall without a steep cross slope, as the
/// thesis's, no row goes further and the scan is exactly Definition 4.4.
pub(super) fn cross_tilt(
    src: &Rows<'_>,
    r: usize,
    (first, last): (usize, usize),
    alpha_rad: f64,
    theta_max_rad: f64,
) -> Option<[f64; 2]> {
    let (w, [cx, cy]) = (src.grid.width, src.grid.cell_m);
    let valid = |c: usize, r: usize| !src.hole(c, r);
    let z = |c: usize, r: usize| f64::from(src.z(c, r));
    // The screen: one pass over every fourth cell (what it must catch is a cross slope of half
    // the edge's over the whole row, not a detail).
    let (mut n, mut sx, mut sz, mut sxx, mut sxz) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for c in (0..w).step_by(4).filter(|&c| valid(c, r)) {
        let (x, zc) = (c as f64 * cx, z(c, r));
        n += 1.0;
        sx += x;
        sz += zc;
        sxx += x * x;
        sxz += x * zc;
    }
    let den = n * sxx - sx * sx;
    if n < 2.0 || den <= 0.0 {
        return None;
    }
    let tan_t = theta_max_rad.tan();
    if ((n * sxz - sx * sz) / den).abs() * alpha_rad.cos() <= 0.5 * tan_t {
        return None;
    }
    // The robust gradient: medians of the central (one-sided at the ends) differences.
    let diff = |a: Option<f64>, b: Option<f64>, z0: f64, h: f64| match (a, b) {
        (Some(a), Some(b)) => Some((b - a) / (2.0 * h)),
        (None, Some(b)) => Some((b - z0) / h),
        (Some(a), None) => Some((z0 - a) / h),
        (None, None) => None,
    };
    let mut gx = Vec::with_capacity(w);
    let mut gy = Vec::with_capacity(w);
    for c in (0..w).filter(|&c| valid(c, r)) {
        let z0 = z(c, r);
        let left = (c > 0 && valid(c - 1, r)).then(|| z(c - 1, r));
        let right = (c + 1 < w && valid(c + 1, r)).then(|| z(c + 1, r));
        gx.extend(diff(left, right, z0, cx));
        let up = (r > first && valid(c, r - 1)).then(|| z(c, r - 1));
        let down = (r + 1 < last && valid(c, r + 1)).then(|| z(c, r + 1));
        gy.extend(diff(up, down, z0, cy));
    }
    let median = |v: &mut Vec<f64>| {
        let k = v.len() / 2;
        v.select_nth_unstable_by(k, f64::total_cmp);
        v[k]
    };
    if gx.is_empty() || gy.is_empty() {
        return None;
    }
    let g = [median(&mut gx), median(&mut gy)];
    (g[0].abs() * g[1].atan().cos() > tan_t).then_some(g)
}

/// Upward unit normal of the plane of gradient `g` = (∂z/∂x, ∂z/∂y).
fn tilted_normal(g: [f64; 2]) -> [f64; 3] {
    let m = (1.0 + g[0] * g[0] + g[1] * g[1]).sqrt();
    [-g[0] / m, -g[1] / m, 1.0 / m]
}

/// Definition 4.4 against the plane of upward unit normal `n` through `p1`.
fn compatible_tilted(
    p1: [f64; 3],
    p2: [f64; 3],
    n: [f64; 3],
    sin_theta: f64,
    params: &DetectionParams,
) -> bool {
    let v = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
    let d = (n[0] * v[0] + n[1] * v[1] + n[2] * v[2]).abs();
    let dist = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    params.h_min_m < d && d < params.h_max_m && d / dist > sin_theta
}

impl Decide<'_> {
    /// Decides the screened directed pair p1 = (c, i), p2 = p1 + `off` by Definition 4.4
    /// against p1's plane; marks and counts it when compatible.
    #[inline(never)]
    fn decide(
        &self,
        i: usize,
        c: usize,
        off: &Offset,
        plane: Plane,
        band_mask: &mut [u8],
        out: &mut BandOut,
    ) {
        let src = self.src;
        let (w, h) = (src.grid.width, src.grid.height);
        let c2 = c as isize + off.dc;
        let r2 = i as isize + off.dr;
        if c2 < 0 || c2 >= w as isize || r2 < 0 || r2 >= h as isize {
            return;
        }
        let (c2, r2) = (c2 as usize, r2 as usize);
        let (idx1, idx2) = (i * w + c, r2 * w + c2);
        if src.hole(c2, r2) || src.hole(c, i) {
            return;
        }
        let g = &src.grid;
        let p1 = [g.x_m(c), g.y_m(i), f64::from(src.z(c, i))];
        let p2 = [g.x_m(c2), g.y_m(r2), f64::from(src.z(c2, r2))];
        if !self.holds(p1, p2, plane) {
            return;
        }
        // Count each unordered pair once: from the lower index, or from the upper one when
        // the lower does not see it.
        let counted = idx1 < idx2 || {
            let back = if let Some(g) = self.tilt[r2 - self.first] {
                Plane::Tilted(tilted_normal(g))
            } else {
                let (sin_a, cos_a) = self.trig[r2];
                Plane::Row { cos_a, sin_a }
            };
            !self.holds(p2, p1, back)
        };
        if counted {
            out.pairs += 1;
            out.edges.push([idx1 as u32, idx2 as u32]);
        }
        let (row0, row1) = (self.row0, self.row1);
        mark_segment(c, i, c2, r2, w, row0, row1, band_mask, out);
        band_mask[(i - row0) * w + c] |= 2;
        if r2 < row0 || r2 >= row1 {
            out.endpoint_spill.push(idx2 as u32);
        } else {
            band_mask[(r2 - row0) * w + c2] |= 2;
        }
    }
}

impl Decide<'_> {
    /// Definition 4.4 for the directed pair against `plane` through `p1`.
    #[inline]
    fn holds(&self, p1: [f64; 3], p2: [f64; 3], plane: Plane) -> bool {
        match plane {
            Plane::Row { cos_a, sin_a } => {
                compatible_with(p1, p2, cos_a, sin_a, self.sin_t, self.params)
            }
            Plane::Tilted(n) => compatible_tilted(p1, p2, n, self.sin_t, self.params),
        }
    }
}

/// Conservative f32 pre-check of d / ‖p2 − p1‖ > sin θ_max for a screened pair: `a` is p1's
/// height shifted onto p2's row of the plane, `b` p2's height, `z1` p1's height (all
/// relative to the band's reference), `eps` the bound on their f32 error. With
/// d ≤ cos α (|a − b| + eps) and ‖p2 − p1‖² ≥ h² + (|b − z1| − eps)², false only where the
/// definition is false too (the relative margin 1e-4 covers the f32 rounding of the products).
#[inline]
fn steep_enough(a: f32, b: f32, z1: f32, eps: f32, cos_a: f32, h2: f32, sin2_t: f32) -> bool {
    let d_hi = ((a - b).abs() + eps) * cos_a;
    let dz_lo = ((b - z1).abs() - eps).max(0.0);
    d_hi * d_hi * (1.0 + 1e-4) >= sin2_t * (h2 + dz_lo * dz_lo)
}

/// flags[c] |= (lo < |a[c] − b[c]| < hi), vectorised by the compiler.
#[inline]
fn screen(a: &[f32], b: &[f32], lo: f32, hi: f32, flags: &mut [u32]) {
    for ((f, &x), &y) in flags.iter_mut().zip(a).zip(b) {
        let t = (x - y).abs();
        *f |= u32::from(t > lo) & u32::from(t < hi);
    }
}

/// Marks the 4-connected digital segment between cells (c1, r1) and (c2, r2), ends included.
fn mark_segment(
    c1: usize,
    r1: usize,
    c2: usize,
    r2: usize,
    w: usize,
    row0: usize,
    row1: usize,
    band_mask: &mut [u8],
    out: &mut BandOut,
) {
    for_segment_cells([c1, r1], [c2, r2], |c, r| {
        if r >= row0 && r < row1 {
            band_mask[(r - row0) * w + c] |= 1;
        } else {
            out.spill.push((r * w + c) as u32);
        }
    });
}

/// Visits the cells of the 4-connected digital segment joining cells `a` and `b` ([col, row]):
/// walking from the one first in raster order, one axis step at a time, the step taken is
/// along the axis whose next cell boundary the straight line between the centres crosses
/// first (the row step on a tie). Both ends are visited; the result does not depend on the
/// order of `a` and `b`.
pub(crate) fn for_segment_cells(a: [usize; 2], b: [usize; 2], mut visit: impl FnMut(usize, usize)) {
    let (a, b) = if (a[1], a[0]) <= (b[1], b[0]) {
        (a, b)
    } else {
        (b, a)
    };
    let ax = a[0].abs_diff(b[0]) as i64;
    let ay = a[1].abs_diff(b[1]) as i64;
    let sx: isize = if b[0] >= a[0] { 1 } else { -1 };
    let (mut c, mut r) = (a[0] as isize, a[1] as isize);
    visit(c as usize, r as usize);
    let (mut ix, mut iy) = (0i64, 0i64);
    while ix < ax || iy < ay {
        // Next x boundary at t = (ix + ½) / ax, next y boundary at (iy + ½) / ay.
        let x_first = iy >= ay || (ix < ax && (2 * ix + 1) * ay < (2 * iy + 1) * ax);
        if x_first {
            c += sx;
            ix += 1;
        } else {
            r += 1;
            iy += 1;
        }
        visit(c as usize, r as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbourhood_is_the_disk_of_h_max_over_sin_theta() {
        let p = DetectionParams::default();
        let nb = Neighbourhood::new(1.0, 1.0, &p).unwrap();
        // H_max / sin 40° = 4.667 m: rows ±4, columns ±4, h² < 21.78.
        assert_eq!(nb.reach_rows, 4);
        assert_eq!(nb.reach_cols, 4);
        let expect = (-4isize..=4)
            .flat_map(|dr| (-4isize..=4).map(move |dc| (dc, dr)))
            .filter(|&(dc, dr)| (dc, dr) != (0, 0) && ((dc * dc + dr * dr) as f64) < 21.78)
            .count();
        assert_eq!(nb.offsets.len(), expect);
        assert!(nb.offsets.iter().all(|o| o.floor_m >= p.h_min_m));
    }

    #[test]
    fn tiny_cells_are_refused() {
        let p = DetectionParams::default();
        assert!(Neighbourhood::new(0.01, 1.0, &p).is_err());
    }

    #[test]
    fn segment_is_four_connected_and_symmetric() {
        for (a, b) in [
            ([0, 0], [3, 4]),
            ([5, 1], [2, 3]),
            ([2, 2], [2, 6]),
            ([0, 3], [4, 3]),
        ] {
            let mut fwd = Vec::new();
            for_segment_cells(a, b, |c, r| fwd.push([c, r]));
            let mut back = Vec::new();
            for_segment_cells(b, a, |c, r| back.push([c, r]));
            assert_eq!(fwd, back);
            assert_eq!(fwd.len(), a[0].abs_diff(b[0]) + a[1].abs_diff(b[1]) + 1);
            for pair in fwd.windows(2) {
                let step = pair[0][0].abs_diff(pair[1][0]) + pair[0][1].abs_diff(pair[1][1]);
                assert_eq!(step, 1);
            }
        }
    }

    #[test]
    fn vertical_step_on_flat_ground() {
        let p = DetectionParams::default();
        // 1 m step, 1 m apart: d = 1, ‖Δ‖ = √2, d/‖Δ‖ = 0.707 > sin 40°.
        assert!(sloped_compatible([0.0, 0.0, 0.0], [1.0, 0.0, 1.0], 0.0, &p));
        // 5 cm step: below H_min.
        assert!(!sloped_compatible(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.05],
            0.0,
            &p
        ));
        // 4 m step: above H_max.
        assert!(!sloped_compatible(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 4.0],
            0.0,
            &p
        ));
        // On a 30° plane the plane itself is not an obstacle.
        let a = -30f64.to_radians();
        assert!(!sloped_compatible(
            [0.0, 0.0, 0.0],
            [0.0, 3.0, 3.0 * a.tan()],
            a,
            &p
        ));
    }
}
