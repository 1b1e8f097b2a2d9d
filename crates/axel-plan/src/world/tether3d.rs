//! The taut tether in three dimensions: the surface it lies on, its direction where it
//! leaves the rover (in the rover's local tangent plane, with its elevation off that plane),
//! its length and its turning at the wraps.
//!
//! Entry points: [`TetherSurface::new`], [`TetherSurface::developed`],
//! [`TetherSurface::direction_at`], [`TetherSurface::rest_points`], [`LocalFrame`],
//! [`TetherAtCell`].
//!
//! # The method: unfolding a developable tether surface
//! The tether lies on a surface `Z(x, y) = A(y) + k·x`: `k` the DEM's one cross slope (the
//! median of the rows' least-squares slopes across x) and `A` the row profile (each row's
//! median of `z − k x` over its cells, linear between row centres); obstacle and no-data
//! cells are left out of both, and medians keep what stands on a few cells of a row (a box,
//! a crater) from bending the whole row. This surface is developable (`Z_xx = 0`,
//! `Z_xy = 0`: a general cylinder whose rulings run along `(1, 0, k)`), so it unfolds onto
//! the plane without stretching, in the coordinates
//!
//! * `ξ = x·√(1+k²) + A(y)·k/√(1+k²)` along the rulings,
//! * `η(y) = ∫ √(1 + A′(y)² / (1+k²)) dy` across them,
//!
//! and a taut tether lying on it is straight in `(ξ, η)`: the exact geodesic. With `k = 0`
//! this is the unfolding of the row planes (`dη = dy / cos α_row`); it is also exact
//! for one plane with a cross slope (the 3-D chord) and for two planes meeting at a break
//! parallel to the rows, convex or with a cross slope. Where the terrain has cross-slope
//! changes the row profile does not carry (a cone, a bowl), the surface is an approximation:
//! `tests/terrain_3d.rs` bounds the direction error against Dijkstra on a fine surface graph.
//! The developed direction is mapped back to 3-D at the rover (the rulings' unit vector and
//! the unit tangent across them) and projected on the rover's own local plane
//! ([`LocalFrame`], axel-terrain's least-squares plane over the footprint): the angle θ from
//! up its fall line that the controllability test reads.
//!
//! # Concave breaks: the tether spans through the air
//! Over a concave stretch of the profile (a steep wall above a gentler apron) the taut tether
//! leaves the ground at the last convex point it rests on and spans straight to the rover.
//! Along the tether's horizontal line the profile is `A(y) + k·x` with `x` affine in `y`, so
//! the points it rests on are the upper convex hull of `(y, A(y))` between the anchor and the
//! rover, whatever the cross slope ([`TetherSurface::rest_points`]: one monotone-chain pass
//! per anchor). When the hull vertex next to the rover is more than a row away the tether
//! spans: its direction is the 3-D chord from that vertex (on the developed line) to the
//! rover, and its elevation ε off the tether surface's tangent plane is what lifts the rover
//! (axel-dyn's `coulomb_3d`).
//!
//! The surface's rows are reduced in parallel (rayon), each from its own cells only: the same
//! surface for any number of threads.
//!
//! May touch: axel-terrain's `Dem` and `LocalPlanes` (read only), axel-geom's `Pt`, rayon.

use axel_geom::Pt;
use axel_terrain::Dem;
use rayon::prelude::*;

/// The developable surface the taut tether lies on (see the module doc).
#[derive(Debug, Clone)]
pub struct TetherSurface {
    oy: f64,
    cy: f64,
    /// Row profile `A_r`, metres.
    profile: Vec<f64>,
    /// `η` at each row centre, metres.
    eta: Vec<f64>,
    /// The cross slope k and `√(1 + k²)`.
    k: f64,
    q: f64,
}

/// The rover's local tangent plane at a cell: slope, upward normal, up-the-fall-line and across
/// unit vectors (DEM frame, 3-D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    /// Slope from the horizontal, radians (a magnitude).
    pub alpha_rad: f64,
    /// Upward unit normal.
    pub n: [f64; 3],
    /// Unit vector up the fall line, in the plane.
    pub up: [f64; 3],
    /// Unit vector across, `n × up`: toward +x where up-slope is −y (the planner's sign of θ).
    pub across: [f64; 3],
}

impl LocalFrame {
    /// The frame of a plane of gradient `(gx, gy)`; a level plane takes up-slope as −y (the
    /// crater wall's convention, as the row planes do).
    pub fn from_gradient(g: [f64; 2]) -> Self {
        let [gx, gy] = g;
        let m = (1.0 + gx * gx + gy * gy).sqrt();
        let n = [-gx / m, -gy / m, 1.0 / m];
        let s = (gx * gx + gy * gy).sqrt();
        let up = if s > 1e-12 {
            // ẑ − (ẑ·n) n, normalised: (gx, gy, gx² + gy²)/(s m).
            [gx / (s * m), gy / (s * m), s / m]
        } else {
            [0.0, -1.0, 0.0]
        };
        let across = cross(n, up);
        Self {
            alpha_rad: s.atan(),
            n,
            up,
            across,
        }
    }

    /// The in-plane angle from up-slope (positive toward `across`) of the 3-D direction `e`,
    /// radians in (−π, π].
    pub fn angle_of(&self, e: [f64; 3]) -> f64 {
        dot(e, self.across).atan2(dot(e, self.up))
    }

    /// The sine and cosine of [`LocalFrame::angle_of`]`(e)` (from the projections, no
    /// trigonometry); `[0, 1]` for a direction normal to the plane.
    pub fn sin_cos_of(&self, e: [f64; 3]) -> [f64; 2] {
        let (s, c) = (dot(e, self.across), dot(e, self.up));
        let r = (s * s + c * c).sqrt();
        if r > 0.0 { [s / r, c / r] } else { [0.0, 1.0] }
    }

    /// The sine and cosine of the slope `alpha_rad` (from the normal).
    pub fn slope_sin_cos(&self) -> [f64; 2] {
        [
            (self.n[0] * self.n[0] + self.n[1] * self.n[1]).sqrt(),
            self.n[2],
        ]
    }
}

/// The tether where it leaves the rover at a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherAtCell {
    /// Unit 3-D direction from the rover toward where the tether goes (DEM frame).
    pub dir: [f64; 3],
    /// θ in the rover's local plane from up its fall line, radians.
    pub theta_rad: f64,
    /// ε off the tether surface's tangent plane, radians (≥ 0; 0 lying on the ground).
    pub elevation_rad: f64,
    /// `[sin ε, cos ε]`, from the vectors (`[0, 1]` lying on the ground).
    pub elevation_sin_cos: [f64; 2],
    /// Length of the tether from the immediate anchor to the rover, metres (the developed
    /// geodesic, or the developed part to the last rest point plus the span).
    pub length_m: f64,
    /// Whether the tether spans through the air to the rover (a concave stretch).
    pub spans: bool,
}

/// The key under which integers order as [`f64::total_cmp`] orders the floats (an involution:
/// [`from_total_order_key`] undoes it); integer keys select faster than a comparison closure.
fn total_order_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

fn from_total_order_key(k: i64) -> f64 {
    f64::from_bits((k ^ ((((k >> 63) as u64) >> 1) as i64)) as u64)
}

/// The median of the floats whose [`total_order_key`]s are `keys` (the mean of the middle two
/// for an even count), `None` when empty. The median is a value of the set, so it does not
/// depend on how it is selected.
fn median_of_keys(keys: &mut [i64]) -> Option<f64> {
    if keys.is_empty() {
        return None;
    }
    let n = keys.len();
    let (lower, mid, _) = keys.select_nth_unstable(n / 2);
    let mid = from_total_order_key(*mid);
    Some(if n % 2 == 1 {
        mid
    } else {
        // The largest of the lower half: the other middle value.
        let below = lower
            .iter()
            .map(|&k| from_total_order_key(k))
            .fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + mid)
    })
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let m = dot(v, v).sqrt();
    if m > 0.0 {
        [v[0] / m, v[1] / m, v[2] / m]
    } else {
        v
    }
}

/// Whole rows whose slopes [`TetherSurface::new`] takes at once.
const ROWS_AT_ONCE: usize = 4;

/// Σ u_c (z_c − z̄) of each of `rows` (all of one width, no cell left out; `u` the columns'
/// x less their mean, `n` the width), each row's sums taken in column order as a row alone
/// would take them; the rows' additions interleave, so one does not wait on another's.
fn whole_rows_slopes<const N: usize>(rows: [&[f32]; N], u: &[f64], n: f64) -> [f64; N] {
    let rows = rows.map(|row| &row[..u.len()]);
    let mut sz = [0.0f64; N];
    for c in 0..u.len() {
        for (s, row) in sz.iter_mut().zip(&rows) {
            *s += f64::from(row[c]);
        }
    }
    let zm = sz.map(|s| s / n);
    let mut sxz = [0.0f64; N];
    for (c, &uc) in u.iter().enumerate() {
        for ((s, row), &zm) in sxz.iter_mut().zip(&rows).zip(&zm) {
            *s += uc * (f64::from(row[c]) - zm);
        }
    }
    sxz
}

impl TetherSurface {
    /// The tether surface of `dem` with the cells `blocked` marks left out (obstacles and
    /// no-data: the tether passes round an obstacle, not over it; row-major): a row with no
    /// cell left takes the profile of the nearest row above it that has one (the first such
    /// row's for those before it; 0 for a DEM with none).
    pub fn new(dem: &Dem, blocked: &[bool]) -> Self {
        let (w, h) = (dem.width(), dem.height());
        let z = dem.heights();
        let valid = |i: usize| !blocked.get(i).copied().unwrap_or(false);
        let (ox, cx) = (dem.origin_m()[0], dem.cell_x_m());
        let x_of = |c: usize| ox + c as f64 * cx;
        // A row with no cell left out (most rows) has the same count, mean x and Σ (x − x̄)²
        // as every other such row: taken once, by the same sums in the same order as a row's
        // own, so each row's slope is the same to the bit.
        let whole_row = |r: usize| {
            let span = (r * w).min(blocked.len())..((r + 1) * w).min(blocked.len());
            !blocked[span].contains(&true)
        };
        let whole = (w >= 2).then(|| {
            let (mut n, mut sx) = (0.0f64, 0.0f64);
            for c in 0..w {
                n += 1.0;
                sx += x_of(c);
            }
            let xm = sx / n;
            let u: Vec<f64> = (0..w).map(|c| x_of(c) - xm).collect();
            let mut sxx = 0.0f64;
            for &u in &u {
                sxx += u * u;
            }
            (n, u, sxx)
        });
        // k: the median of the rows' least-squares cross slopes (a box or a crater in a few
        // rows does not tilt the whole surface).
        // Rows in parallel (rayon): each row's numbers depend on the row only. Whole rows go
        // ROWS_AT_ONCE at a time through `whole_rows_slopes`, whose sums are each row's own in
        // the row's order (the same bits), interleaved so the additions do not wait on each
        // other.
        let row_slope = |r: usize| -> Option<f64> {
            let row = &z[r * w..(r + 1) * w];
            if let (true, Some((n, u, sxx))) = (whole_row(r), &whole) {
                let [sxz] = whole_rows_slopes([row], u, *n);
                return (*sxx > 0.0).then(|| sxz / sxx);
            }
            let (mut n, mut sx, mut sz) = (0.0f64, 0.0f64, 0.0f64);
            for c in (0..w).filter(|&c| valid(r * w + c)) {
                n += 1.0;
                sx += x_of(c);
                sz += f64::from(row[c]);
            }
            if n < 2.0 {
                return None;
            }
            let (xm, zm) = (sx / n, sz / n);
            let (mut sxx, mut sxz) = (0.0f64, 0.0f64);
            for c in (0..w).filter(|&c| valid(r * w + c)) {
                let u = x_of(c) - xm;
                sxx += u * u;
                sxz += u * (f64::from(row[c]) - zm);
            }
            (sxx > 0.0).then(|| sxz / sxx)
        };
        let slopes: Vec<f64> = (0..h.div_ceil(ROWS_AT_ONCE))
            .into_par_iter()
            .flat_map_iter(|g| {
                let rows = g * ROWS_AT_ONCE..((g + 1) * ROWS_AT_ONCE).min(h);
                let mut out = [None; ROWS_AT_ONCE];
                match &whole {
                    Some((n, u, sxx))
                        if rows.len() == ROWS_AT_ONCE && rows.clone().all(whole_row) =>
                    {
                        let group: [&[f32]; ROWS_AT_ONCE] = std::array::from_fn(|j| {
                            &z[(rows.start + j) * w..(rows.start + j + 1) * w]
                        });
                        let sxz = whole_rows_slopes(group, u, *n);
                        for (o, sxz) in out.iter_mut().zip(sxz) {
                            *o = (*sxx > 0.0).then(|| sxz / sxx);
                        }
                    }
                    _ => {
                        for (o, r) in out.iter_mut().zip(rows) {
                            *o = row_slope(r);
                        }
                    }
                }
                out.into_iter().flatten()
            })
            .collect();
        let mut slope_keys: Vec<i64> = slopes.into_iter().map(total_order_key).collect();
        let k = median_of_keys(&mut slope_keys).unwrap_or(0.0);
        // A_r: the median of z − k x over the row's cells (robust to what stands on the row).
        let kx: Vec<f64> = (0..w).map(|c| k * x_of(c)).collect();
        let mut profile: Vec<f64> = (0..h)
            .into_par_iter()
            .map_init(Vec::new, |keys: &mut Vec<i64>, r| {
                keys.clear();
                let row = &z[r * w..(r + 1) * w];
                if whole_row(r) {
                    keys.extend(
                        row.iter()
                            .zip(&kx)
                            .map(|(&zc, &kx)| total_order_key(f64::from(zc) - kx)),
                    );
                } else {
                    keys.extend(
                        (0..w)
                            .filter(|&c| valid(r * w + c))
                            .map(|c| total_order_key(f64::from(row[c]) - kx[c])),
                    );
                }
                median_of_keys(keys).unwrap_or(f64::NAN)
            })
            .collect();
        let first = profile.iter().copied().find(|a| !a.is_nan()).unwrap_or(0.0);
        let mut last = first;
        for a in &mut profile {
            if a.is_nan() {
                *a = last;
            }
            last = *a;
        }
        let q = (1.0 + k * k).sqrt();
        let cy = dem.cell_y_m();
        let mut eta = vec![0.0; h];
        for r in 1..h {
            let s = (profile[r] - profile[r - 1]) / cy;
            eta[r] = eta[r - 1] + cy * (1.0 + s * s / (q * q)).sqrt();
        }
        Self {
            oy: dem.origin_m()[1],
            cy,
            profile,
            eta,
            k,
            q,
        }
    }

    /// The DEM's cross slope k (∂Z/∂x of the tether surface).
    pub fn cross_slope(&self) -> f64 {
        self.k
    }

    /// The segment of rows `(r, t)` holding `y`: `y` between row centres `r` and `r + 1` at
    /// fraction `t` (extrapolated past the ends).
    fn segment(&self, y: f64) -> (usize, f64) {
        let n = self.profile.len();
        if n < 2 {
            return (0, 0.0);
        }
        let f = (y - self.oy) / self.cy;
        let r = (f.floor().max(0.0) as usize).min(n - 2);
        (r, f - r as f64)
    }

    fn slope_of_segment(&self, r: usize) -> f64 {
        if self.profile.len() < 2 {
            0.0
        } else {
            (self.profile[r + 1] - self.profile[r]) / self.cy
        }
    }

    /// The profile `A(y)`, metres.
    pub fn profile_at(&self, y: f64) -> f64 {
        if self.profile.len() < 2 {
            return self.profile.first().copied().unwrap_or(0.0);
        }
        let (r, t) = self.segment(y);
        self.profile[r] + t * (self.profile[r + 1] - self.profile[r])
    }

    /// The tether surface's height `Z(x, y) = A(y) + k x`, metres.
    pub fn height(&self, p: Pt) -> f64 {
        self.profile_at(p[1]) + self.k * p[0]
    }

    fn eta_at(&self, y: f64) -> f64 {
        if self.eta.len() < 2 {
            return y;
        }
        let (r, t) = self.segment(y);
        self.eta[r] + t * (self.eta[r + 1] - self.eta[r])
    }

    /// The developed coordinates `(ξ, η)` of the surface point over `p` (DEM frame): a taut
    /// tether lying on the surface is straight in them, and lengths and angles in them are
    /// those on the surface.
    pub fn developed(&self, p: Pt) -> Pt {
        [
            p[0] * self.q + self.profile_at(p[1]) * self.k / self.q,
            self.eta_at(p[1]),
        ]
    }

    /// The surface's unit tangent across the rulings at `y`, on the profile's segment toward
    /// `toward_y` where `y` is a row centre (the side the tether leaves by).
    fn across_rulings(&self, y: f64, toward_y: f64) -> [f64; 3] {
        let (mut r, t) = self.segment(y);
        if t.abs() < 1e-9 && toward_y < y && r > 0 {
            r -= 1;
        } else if (t - 1.0).abs() < 1e-9 && toward_y > y && r + 2 < self.profile.len() {
            r += 1;
        }
        let a1 = self.slope_of_segment(r);
        let q2 = self.q * self.q;
        unit([-a1 * self.k / q2, 1.0, a1 / q2])
    }

    /// The rulings' unit vector `(1, 0, k)/√(1+k²)`.
    fn along_rulings(&self) -> [f64; 3] {
        [1.0 / self.q, 0.0, self.k / self.q]
    }

    /// The points the taut tether from `from` rests on toward every row in `rows`: for each
    /// row `r` the `y` of the upper-hull vertex of the profile next to the row's centre on
    /// the side of `from` (its own `y` where the tether reaches the row lying on the ground
    /// from the previous row, `from[1]` where it spans from the anchor itself); see the module
    /// doc. One monotone-chain pass outward from `from` each way.
    pub fn rest_points(&self, from: Pt, rows: std::ops::RangeInclusive<usize>) -> Vec<f64> {
        let (r_lo, r_hi) = (*rows.start(), *rows.end());
        let mut out = vec![f64::NAN; r_hi + 1 - r_lo];
        let y0 = from[1];
        let z0 = self.profile_at(y0);
        let yc = |r: usize| self.oy + r as f64 * self.cy;
        let mut pass = |order: &mut dyn Iterator<Item = usize>| {
            let mut hull: Vec<(f64, f64)> = vec![(0.0, z0)];
            let mut prev_row: Option<usize> = None;
            for r in order {
                let d = (yc(r) - y0).abs();
                let z = self.profile[r];
                // Pop the vertices on or below the chord from the one before them to this row.
                while hull.len() >= 2 {
                    let (d1, z1) = hull[hull.len() - 2];
                    let (d2, z2) = hull[hull.len() - 1];
                    let on_chord = z1 + (z - z1) * (d2 - d1) / (d - d1).max(1e-12);
                    if z2 <= on_chord + 1e-9 * (1.0 + z2.abs()) {
                        hull.pop();
                    } else {
                        break;
                    }
                }
                let (dr, _) = hull[hull.len() - 1];
                // The row before (lying on the ground) or a vertex further back (spanning).
                let rest_y = if hull.len() == 1 {
                    y0
                } else if prev_row.is_some_and(|p| (yc(p) - y0).abs() == dr) {
                    yc(r)
                } else if y0 <= yc(r) {
                    y0 + dr
                } else {
                    y0 - dr
                };
                if (r_lo..=r_hi).contains(&r) {
                    out[r - r_lo] = rest_y;
                }
                hull.push((d, z));
                prev_row = Some(r);
            }
        };
        let f0 = (y0 - self.oy) / self.cy;
        let n = self.profile.len();
        let first_down = (f0.floor() + 1.0).max(0.0) as usize;
        let last_up = f0.ceil() - 1.0;
        pass(&mut (first_down..=r_hi.min(n - 1)));
        if last_up >= 0.0 {
            let last_up = (last_up as usize).min(n - 1);
            pass(&mut (r_lo.min(last_up + 1)..=last_up).rev());
        }
        // A row through the point itself: the tether lies on its row.
        for (i, v) in out.iter_mut().enumerate() {
            if v.is_nan() {
                *v = yc(r_lo + i);
            }
        }
        out
    }

    /// The tether from `from` (the most immediate anchor, whose own tether length is
    /// `from_len_m`) to the rover at `p`, read in the rover's local `frame`; `rest_y` is the
    /// [`TetherSurface::rest_points`] entry of the rover's row (`None`: lying on the ground).
    pub fn direction_at(
        &self,
        p: Pt,
        from: Pt,
        rest_y: Option<f64>,
        frame: &LocalFrame,
    ) -> TetherAtCell {
        let (dp, da) = (self.developed(p), self.developed(from));
        let (dxi, deta) = (da[0] - dp[0], da[1] - dp[1]);
        // A plain square root: metres on a DEM, far from overflow (hypot's care costs several
        // times as much, at every cell of a reachable-set grid).
        let developed_len = (dxi * dxi + deta * deta).sqrt();
        let far_rest = rest_y.is_some_and(|y| (y - p[1]).abs() > 1.5 * self.cy);
        let g = self.along_rulings();
        let t = self.across_rulings(p[1], from[1]);
        let (dir, elevation, elevation_sin_cos, length) = if far_rest && deta.abs() > 0.0 {
            let y_q = rest_y.unwrap_or(from[1]);
            // The rest point on the developed line from the rover to the anchor.
            let f = ((self.eta_at(y_q) - dp[1]) / deta).clamp(0.0, 1.0);
            let xi_q = dp[0] + f * dxi;
            let x_q = (xi_q - self.profile_at(y_q) * self.k / self.q) / self.q;
            let q3 = [x_q, y_q, self.height([x_q, y_q])];
            let p3 = [p[0], p[1], self.height(p)];
            let chord = [q3[0] - p3[0], q3[1] - p3[1], q3[2] - p3[2]];
            let span_len = dot(chord, chord).sqrt();
            let e = unit(chord);
            let n_t = unit(cross(g, t));
            let n_t = if n_t[2] < 0.0 {
                [-n_t[0], -n_t[1], -n_t[2]]
            } else {
                n_t
            };
            let sin_eps = dot(e, n_t).clamp(-1.0, 1.0);
            // Below 1e-6 rad the chord lies on the surface (a plane: the span is the geodesic);
            // below the surface (ε < 0, rounding) it lies on it too.
            let eps = sin_eps.asin();
            let (eps, sin_cos) = if eps < 1e-6 {
                (0.0, [0.0, 1.0])
            } else {
                (eps, [sin_eps, (1.0 - sin_eps * sin_eps).sqrt()])
            };
            (e, eps, sin_cos, (1.0 - f) * developed_len + span_len)
        } else {
            let e = unit([
                dxi * g[0] + deta * t[0],
                dxi * g[1] + deta * t[1],
                dxi * g[2] + deta * t[2],
            ]);
            (e, 0.0, [0.0, 1.0], developed_len)
        };
        TetherAtCell {
            dir,
            theta_rad: frame.angle_of(dir),
            elevation_rad: elevation,
            elevation_sin_cos,
            length_m: length,
            spans: elevation > 0.0,
        }
    }

    /// The tether's total turning at its interior vertices, radians, measured on the surface
    /// (in the developed plane, where the taut tether is straight between its vertices).
    pub fn turning_rad(&self, points: &[Pt]) -> f64 {
        let dev: Vec<Pt> = points.iter().map(|&p| self.developed(p)).collect();
        dev.windows(3)
            .map(|w| {
                let a = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
                let b = [w[2][0] - w[1][0], w[2][1] - w[1][1]];
                (a[0] * b[1] - a[1] * b[0])
                    .atan2(a[0] * b[0] + a[1] * b[1])
                    .abs()
            })
            .sum()
    }

    /// The `x` (DEM frame) where the taut tether lying on the surface from `a` to `b` (straight
    /// in the developed plane) crosses the row line at `y`, for `y` strictly between `a[1]` and
    /// `b[1]`; `None` elsewhere. Over a slope break it leaves the straight line `a b` of the
    /// map: the reachable-set grid adds the cells between the two (a sleeve's triangles are
    /// straight in the map, so its side along `a b` need not hold the tether itself).
    pub fn geodesic_x_at(&self, a: Pt, b: Pt, y: f64) -> Option<f64> {
        let (lo, hi) = (a[1].min(b[1]), a[1].max(b[1]));
        if !(y > lo && y < hi) {
            return None;
        }
        let (da, db) = (self.developed(a), self.developed(b));
        let deta = db[1] - da[1];
        if deta.abs() < 1e-12 {
            return None;
        }
        let t = (self.eta_at(y) - da[1]) / deta;
        let xi = da[0] + t * (db[0] - da[0]);
        Some((xi - self.profile_at(y) * self.k / self.q) / self.q)
    }

    /// The developed length of the straight tether from `a` to `b` on the surface, metres.
    pub fn length_m(&self, a: Pt, b: Pt) -> f64 {
        let (da, db) = (self.developed(a), self.developed(b));
        (da[0] - db[0]).hypot(da[1] - db[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The median by definition: the sorted values' middle one, or the mean of the middle two.
    fn sorted_median(v: &[f64]) -> Option<f64> {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        (n > 0).then(|| {
            if n % 2 == 1 {
                s[n / 2]
            } else {
                0.5 * (s[n / 2 - 1] + s[n / 2])
            }
        })
    }

    /// k and A_r by the definition, one row at a time: each row's least-squares slope over
    /// its cells left in (sums in column order), the median of those, then each row's median
    /// of z − k x (NaN for a row with none, filled as `TetherSurface::new` documents).
    fn surface_by_definition(dem: &Dem, blocked: &[bool]) -> (f64, Vec<f64>) {
        let (w, h) = (dem.width(), dem.height());
        let z = dem.heights();
        let x_of = |c: usize| dem.origin_m()[0] + c as f64 * dem.cell_x_m();
        let cells = |r: usize| (0..w).filter(move |&c| !blocked[r * w + c]);
        let slopes: Vec<f64> = (0..h)
            .filter_map(|r| {
                let n = cells(r).count() as f64;
                if n < 2.0 {
                    return None;
                }
                let (mut sx, mut sz) = (0.0, 0.0);
                for c in cells(r) {
                    sx += x_of(c);
                    sz += f64::from(z[r * w + c]);
                }
                let (xm, zm) = (sx / n, sz / n);
                let (mut sxx, mut sxz) = (0.0, 0.0);
                for c in cells(r) {
                    sxx += (x_of(c) - xm) * (x_of(c) - xm);
                    sxz += (x_of(c) - xm) * (f64::from(z[r * w + c]) - zm);
                }
                (sxx > 0.0).then(|| sxz / sxx)
            })
            .collect();
        let k = sorted_median(&slopes).unwrap_or(0.0);
        let mut profile: Vec<f64> = (0..h)
            .map(|r| {
                let v: Vec<f64> = cells(r)
                    .map(|c| f64::from(z[r * w + c]) - k * x_of(c))
                    .collect();
                sorted_median(&v).unwrap_or(f64::NAN)
            })
            .collect();
        let mut last = profile.iter().copied().find(|a| !a.is_nan()).unwrap_or(0.0);
        for a in &mut profile {
            if a.is_nan() {
                *a = last;
            }
            last = *a;
        }
        (k, profile)
    }

    proptest! {
        /// The cross slope and the row profile are the definition's to the bit, on grids
        /// whose rows are whole (taken several at a time), holed or wholly left out, in counts
        /// that do and do not fill the last group.
        #[test]
        fn the_surface_is_the_definitions_to_the_bit(
            (w, h) in (2usize..40, 1usize..23),
            seed in any::<u64>(),
            hole_rate in prop_oneof![Just(0.0), Just(0.02), 0.0..0.5],
            empty_row in prop::option::of(0usize..23),
        ) {
            let mut rng = crate::test_rng::XorShift::new(seed);
            let mut next = || rng.unit();
            let heights: Vec<f32> = (0..w * h)
                .map(|i| {
                    let (c, r) = ((i % w) as f64, (i / w) as f64);
                    (-0.4 * r + 0.03 * c + 2.0 * next() + if next() < 0.05 { 7.0 } else { 0.0 })
                        as f32
                })
                .collect();
            let blocked: Vec<bool> = (0..w * h)
                .map(|i| next() < hole_rate || empty_row == Some(i / w))
                .collect();
            let dem = Dem::new(w, h, 1.5, 0.75, heights).unwrap();
            let surface = TetherSurface::new(&dem, &blocked);
            let (k, profile) = surface_by_definition(&dem, &blocked);
            prop_assert_eq!(surface.k.to_bits(), k.to_bits(), "k {} vs {}", surface.k, k);
            for (r, (&got, &want)) in surface.profile.iter().zip(&profile).enumerate() {
                prop_assert_eq!(got.to_bits(), want.to_bits(), "row {}: {} vs {}", r, got, want);
            }
        }
    }

    proptest! {
        /// Selecting on integer keys gives the median of the sorted floats, negative ones,
        /// repeats and both zeros included; the keys order as `total_cmp` and undo exactly.
        #[test]
        fn the_median_of_keys_is_the_sorted_median(
            v in prop::collection::vec(
                prop_oneof![-1e6f64..1e6, Just(0.0), Just(-0.0), Just(-3.5), Just(3.5)],
                0..60,
            )
        ) {
            let mut keys: Vec<i64> = v.iter().map(|&x| total_order_key(x)).collect();
            for (&x, &k) in v.iter().zip(&keys) {
                prop_assert_eq!(from_total_order_key(k).to_bits(), x.to_bits());
            }
            for (a, b) in v.iter().zip(v.iter().skip(1)) {
                prop_assert_eq!(
                    total_order_key(*a).cmp(&total_order_key(*b)),
                    a.total_cmp(b)
                );
            }
            let got = median_of_keys(&mut keys);
            let want = sorted_median(&v);
            prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        }
    }
}
