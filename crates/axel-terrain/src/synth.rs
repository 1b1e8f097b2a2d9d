//! The embedded crater wall: a seeded synthetic DEM standing in for the thesis's LOLA strip of
//! Shackleton's north wall (Fig. 4.2, §4.3, §4.7).
//!
//! Entry points: [`synthetic_wall`] renders a [`WallParams`] into a [`Dem`];
//! [`WallParams::default`] is the thesis's strip, 1 km across (x) × 12 km down (y) at 1 m.
//!
//! The terrain is the sum of
//! 1. the macroscopic profile z₀(y) of §4.3's three planes: a gently rising rim, the crest
//!    near y = 1 km, the long ~30° wall and the flat floor, joined by linear slope bends;
//! 2. small impact craters (bowls with a flat floor, straight walls, raised rims and
//!    ejecta), with a power-law size–frequency distribution (the equilibrium exponent at a
//!    fraction of its density);
//! 3. boulders (half-ellipsoids) with the Golombek–Rapp size–frequency distribution;
//! 4. self-affine metre-scale roughness (octaves of value noise).
//!
//! Craters and boulders are laid out in the local slope frame (a circle on the slope, heights
//! normal to it), so on the wall they look to the sloped-terrain detector of Definition 4.4
//! as they would on flat ground. Every random draw comes from a counter-based hash of (seed,
//! stream, index), and rows are rendered in fixed bands with features applied in index
//! order, so the output depends on the seed alone, never on the number of threads.
//!
//! Calibration (thesis §4.7): the crater density and the rock cover are set so that the
//! crate's detector ([`crate::detect_obstacles`], H_min = 0.1 m, H_max = 3 m, θ_max = 40°, one
//! plane per row) finds in y ∈ [1, 5] km what the thesis found on the LOLA strip, almost
//! 1,500 obstacle groups, about 25 % positive. Measured on the default strip, seeds 0–4:
//! 1,377–1,504 groups, 22.6–26.5 % positive (seed 0: 1,394 and 26.5 %).
//!
//! May touch: [`Dem`] and this crate's error type.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dem::Dem;
use crate::error::{Result, TerrainError};

/// Parameters of the synthetic crater wall; [`Default`] is the thesis's Shackleton strip.
///
/// Lengths in metres, angles in radians. The defaults cite the figure each comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallParams {
    /// Seed of every random draw: same seed, same bytes.
    pub seed: u64,
    /// Width of the strip across the slope (x), m. Default 1 km (thesis Fig. 4.2).
    pub width_m: f64,
    /// Length of the strip down the slope (y), m. Default 12 km (thesis §4.4: 12,000 rows).
    pub length_m: f64,
    /// Cell size, m, square. Default 1 m (thesis §4.3: 1 m² resolution).
    pub cell_m: f64,
    /// y of the crest (the rim's high point, where the slope changes sign), m. Default 1 km
    /// (thesis §4.7: "starting from the crest (y = 1 km)").
    pub crest_y_m: f64,
    /// Slope of the rim rising towards the crest, rad (the "slight upslope just before the
    /// long descent", §4.7). Default atan(0.8 km / 10.5 km) ≈ 4.4°: a rim ≈ 0.8 km high
    /// (Pike 1977, hᵣ = 0.236 D^0.399 km for D = 21 km) over an outer flank about one
    /// crater radius (10.5 km) wide.
    pub rim_upslope_rad: f64,
    /// Slope of the inner wall, rad. Default 30° (Shackleton's inner wall, ≈ 30°: Zuber et
    /// al. 2012, Nature 486, 378; thesis Fig. 4.2).
    pub wall_slope_rad: f64,
    /// Drop from the crest to the floor, m. Default 4 km (Shackleton ≈ 4.2 km deep, Zuber et
    /// al. 2012). At 30° the wall then runs ≈ 7 km, from y ≈ 1 km to y ≈ 8 km: the thesis's
    /// "very consistent and steep slope over 7 km long" (§4.3); the floor (flat, §4.3) fills
    /// the rest of the strip, as Shackleton's ≈ 6.6 km floor spans radius 3.3 km.
    pub depth_m: f64,
    /// Length over which the slope turns at the crest and at the toe (linear in y), m.
    /// Default 200 m: a modelling choice, rounding the bends at the scale of LOLA's 225 m
    /// slope baseline.
    pub bend_m: f64,
    /// Crater density coefficient K of N(≥D) = K·D^−b per m² (D in m). Default 10^−2,
    /// an eighth (12.6 %) of the lunar equilibrium density 10^−1.1 (Gault 1970; Trask 1966:
    /// N = 10^−1.1 D^−2): a 30° wall sheds its regolith downslope and keeps few craters
    /// (Shackleton's walls are sparsely cratered: Zuber et al. 2012). The fraction is
    /// calibrated: with it the §4.7 detector finds the thesis's ~1,500 obstacle groups in
    /// y ∈ [1, 5] km.
    pub crater_density: f64,
    /// Exponent b of the cumulative crater size–frequency law. Default 2 (equilibrium).
    pub crater_exponent: f64,
    /// Smallest crater rendered, m. Default 2 m: two cells, the smallest a 1 m grid resolves.
    pub crater_min_diameter_m: f64,
    /// Largest crater rendered, m. Default 100 m: the upper end of the equilibrium range on
    /// lunar surfaces (Gault 1970: equilibrium holds below ~100 m on the maria).
    pub crater_max_diameter_m: f64,
    /// Lowest depth/diameter ratio d/D drawn. Default 0.10 (degraded small craters: Stopar
    /// et al. 2017, Icarus 298, 34, find small lunar craters between ≈ 0.1 and 0.2).
    pub crater_depth_ratio_min: f64,
    /// Highest depth/diameter ratio d/D drawn (d/D is uniform in between). Default 0.20
    /// (fresh simple craters, d = 0.196 D: Pike 1977).
    pub crater_depth_ratio_max: f64,
    /// Largest floor diameter over rim diameter; each crater draws its ratio uniformly in
    /// [0, this]. Default 0.6: small lunar craters in regolith over a stronger substrate
    /// grow flat floors, up to about half their diameter and more (Quaide & Oberbeck 1968,
    /// JGR 73, 5247). The wall runs straight from the floor's edge to the rim, so its slope is
    /// (d + hᵣ)/(R − floor radius): a floor steepens the wall.
    pub crater_floor_ratio_max: f64,
    /// Rim height over depth, hᵣ/d. Default 0.18 (fresh simple craters, Pike 1977:
    /// hᵣ = 0.036 D against d = 0.196 D).
    pub crater_rim_ratio: f64,
    /// Fraction k of the surface covered by rocks in the Golombek–Rapp law, cumulative area
    /// F(D) = k·exp(−q D), q = 1.79 + 0.152/k (Golombek & Rapp 1997, JGR 102, 4117).
    /// Default 0.055, a moderately rocky surface (the Viking 1 landing site is ≈ 7 %,
    /// Golombek & Rapp 1997), as steep fresh walls are where Diviner finds the Moon's
    /// highest rock abundance (Bandfield et al. 2011, JGR 116, E00H02). Calibrated: with it
    /// about a quarter of the obstacles the §4.7 detector finds are positive, as in the
    /// thesis (boulders of D ≳ 1.7 m, h ≳ 0.85 m, are the ones it sees).
    pub rock_cover: f64,
    /// Smallest boulder rendered, m. Default 1 m (one cell).
    pub boulder_min_diameter_m: f64,
    /// Largest boulder rendered, m. Default 10 m.
    pub boulder_max_diameter_m: f64,
    /// Boulder height over diameter. Default 0.5 (rocks stand about half their diameter
    /// high: Golombek et al. 2003, JGR 108, 8086).
    pub boulder_height_ratio: f64,
    /// RMS height difference of the roughness between points 1 m apart, m. Default 0.1 m,
    /// the ≈ 10 cm ranging precision of LOLA (Smith et al. 2010, GRL 37, L18204), which
    /// dominates the metre-scale texture of a LOLA-derived 1 m grid.
    pub roughness_m: f64,
    /// Hurst exponent H of the roughness (RMS height difference ∝ baseline^H, 1–64 m).
    /// Default 0.9, typical of the lunar highlands' deviograms (Rosenburg et al. 2011, JGR
    /// 116, E02001). With 0.1 m at 1 m it gives ≈ 4 m at 64 m, RMS slopes of a few degrees.
    pub roughness_hurst: f64,
}

impl Default for WallParams {
    fn default() -> Self {
        Self {
            seed: 0,
            width_m: 1_000.0,
            length_m: 12_000.0,
            cell_m: 1.0,
            crest_y_m: 1_000.0,
            rim_upslope_rad: (800.0f64 / 10_500.0).atan(),
            wall_slope_rad: 30f64.to_radians(),
            depth_m: 4_000.0,
            bend_m: 200.0,
            crater_density: 0.01,
            crater_exponent: 2.0,
            crater_min_diameter_m: 2.0,
            crater_max_diameter_m: 100.0,
            crater_depth_ratio_min: 0.10,
            crater_depth_ratio_max: 0.20,
            crater_floor_ratio_max: 0.6,
            crater_rim_ratio: 0.18,
            rock_cover: 0.055,
            boulder_min_diameter_m: 1.0,
            boulder_max_diameter_m: 10.0,
            boulder_height_ratio: 0.5,
            roughness_m: 0.1,
            roughness_hurst: 0.9,
        }
    }
}

/// The synthetic crater wall: a seeded, deterministic DEM of `params` (same seed, same
/// bytes, whatever the number of threads).
pub fn synthetic_wall(params: &WallParams) -> Result<Dem> {
    let layout = Layout::new(params)?;
    let profile = Profile::new(params)?;
    let craters = craters(params, &layout, &profile)?;
    let boulders = boulders(params, &layout, &profile)?;
    let roughness = Roughness::new(params, &layout)?;
    render(&layout, &profile, &roughness, &craters, &boulders)
}

/// Sums profile, roughness, craters and boulders on the grid, band by band in parallel.
fn render(
    layout: &Layout,
    profile: &Profile,
    roughness: &Roughness,
    craters: &[Feature],
    boulders: &[Feature],
) -> Result<Dem> {
    let (w, h) = (layout.width, layout.height);
    let bands = h.div_ceil(BAND_ROWS);
    let crater_bins = bin_by_band(craters, layout, bands);
    let boulder_bins = bin_by_band(boulders, layout, bands);
    let mut heights = vec![0f32; w * h];
    heights
        .par_chunks_mut(BAND_ROWS * w)
        .enumerate()
        .for_each(|(band, out)| {
            let r0 = band * BAND_ROWS;
            let rows = out.len() / w;
            let mut acc = vec![0f64; out.len()];
            for (i, row) in acc.chunks_exact_mut(w).enumerate() {
                row.fill(profile.z(layout.y(r0 + i)));
            }
            roughness.add(layout, r0, rows, &mut acc);
            for &k in &crater_bins[band] {
                craters[k].stamp(layout, r0, rows, &mut acc, crater_shape);
            }
            for &k in &boulder_bins[band] {
                boulders[k].stamp(layout, r0, rows, &mut acc, boulder_shape);
            }
            for (o, a) in out.iter_mut().zip(&acc) {
                *o = *a as f32;
            }
        });
    Dem::new(w, h, layout.cell, layout.cell, heights)
}

/// Rows per band of parallel work (fixed, so the work split never depends on threads).
const BAND_ROWS: usize = 64;

/// splitmix64's step and finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of one stream of draws: (seed, stream) mixed.
fn stream_key(seed: u64, stream: u64) -> u64 {
    mix(mix(seed) ^ stream)
}

/// Uniform in [0, 1) from the 53 high bits of a hash.
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Counter-based random numbers: uniform in [0, 1) from (seed, stream, a, b), splitmix64
/// chained over them.
fn uniform(seed: u64, stream: u64, a: u64, b: u64) -> f64 {
    unit(mix(mix(stream_key(seed, stream) ^ a) ^ b))
}

/// Streams of the random draws: one per kind of thing drawn.
mod stream {
    pub const CRATER: u64 = 1;
    pub const BOULDER: u64 = 2;
    pub const LATTICE: u64 = 3;
    pub const OFFSET: u64 = 4;
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> TerrainError {
    TerrainError::InvalidParameter {
        name,
        value,
        reason,
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "must be finite and > 0"))
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "must be finite and >= 0"))
    }
}

/// The grid: dimensions and cell size.
struct Layout {
    width: usize,
    height: usize,
    cell: f64,
}

impl Layout {
    fn new(p: &WallParams) -> Result<Self> {
        let cell = positive("cell_m", p.cell_m)?;
        let width_m = positive("width_m", p.width_m)?;
        let length_m = positive("length_m", p.length_m)?;
        let cells = |name, m: f64| -> Result<usize> {
            let n = (m / cell).round();
            if n < 1.0 {
                return Err(invalid(name, m, "must hold at least one cell"));
            }
            if n > Dem::MAX_POINTS as f64 {
                return Err(invalid(name, m, "too many cells"));
            }
            Ok(n as usize)
        };
        let width = cells("width_m", width_m)?;
        let height = cells("length_m", length_m)?;
        Dem::checked_len(width, height)?;
        Ok(Self {
            width,
            height,
            cell,
        })
    }

    fn x(&self, col: usize) -> f64 {
        col as f64 * self.cell
    }

    fn y(&self, row: usize) -> f64 {
        row as f64 * self.cell
    }

    /// Extent of the strip, m.
    fn extent(&self) -> (f64, f64) {
        (
            self.width as f64 * self.cell,
            self.height as f64 * self.cell,
        )
    }
}

/// The macroscopic profile z₀(y): rim, crest, wall, floor (§4.3's three planes), with the
/// slope dz₀/dy turning linearly over `bend` at the crest and at the toe.
struct Profile {
    rim: f64,
    /// Slope changes (of dz/dy) at the crest bend and the toe bend.
    turn: [f64; 2],
    /// Centres of the two bends, m.
    centre: [f64; 2],
    bend: f64,
    /// z₀ at the crest, subtracted so that the crest is at height 0.
    z_crest: f64,
}

impl Profile {
    fn new(p: &WallParams) -> Result<Self> {
        let right = std::f64::consts::FRAC_PI_2;
        if !(p.rim_upslope_rad.is_finite() && p.rim_upslope_rad > 0.0 && p.rim_upslope_rad < right)
        {
            return Err(invalid(
                "rim_upslope_rad",
                p.rim_upslope_rad,
                "must lie in (0, pi/2): the rim rises to the crest",
            ));
        }
        if !(p.wall_slope_rad.is_finite()
            && p.wall_slope_rad > 0.0
            && p.wall_slope_rad < right * (80.0 / 90.0))
        {
            return Err(invalid(
                "wall_slope_rad",
                p.wall_slope_rad,
                "must lie in (0, 80 degrees)",
            ));
        }
        if !p.crest_y_m.is_finite() {
            return Err(invalid("crest_y_m", p.crest_y_m, "must be finite"));
        }
        let depth = non_negative("depth_m", p.depth_m)?;
        let bend = positive("bend_m", p.bend_m)?;
        let rim = p.rim_upslope_rad.tan();
        let wall = -p.wall_slope_rad.tan();
        // Crest: where the crest bend's slope, rim + (wall - rim)·ramp, passes through 0.
        let f = rim / (rim - wall);
        let c1 = p.crest_y_m - bend * (f - 0.5);
        let mut profile = Self {
            rim,
            turn: [wall - rim, -wall],
            centre: [c1, f64::INFINITY],
            bend,
            z_crest: 0.0,
        };
        profile.z_crest = profile.z_raw(p.crest_y_m);
        // Floor level far down: z = rim·y + turn₀(y − c₁) + turn₁(y − c₂) = −turn₀c₁ − turn₁c₂
        // (the slopes sum to 0); solve c₂ for a floor `depth` below the crest.
        let c2 = (depth - profile.turn[0] * c1 - profile.z_crest) / profile.turn[1];
        if c2 - bend / 2.0 < p.crest_y_m || c2 - bend / 2.0 < c1 + bend / 2.0 {
            return Err(invalid(
                "depth_m",
                depth,
                "too shallow for the bends: the toe bend would start above the crest",
            ));
        }
        profile.centre[1] = c2;
        Ok(profile)
    }

    /// ∫ ramp from −∞ to t, ramp(t) = clamp(t + ½, 0, 1).
    fn ramp_integral(t: f64) -> f64 {
        if t <= -0.5 {
            0.0
        } else if t < 0.5 {
            0.5 * (t + 0.5) * (t + 0.5)
        } else {
            t
        }
    }

    fn z_raw(&self, y: f64) -> f64 {
        let mut z = self.rim * y;
        for (turn, centre) in self.turn.iter().zip(&self.centre) {
            if centre.is_finite() {
                z += turn * self.bend * Self::ramp_integral((y - centre) / self.bend);
            }
        }
        z
    }

    /// Height z₀(y), m, 0 at the crest.
    fn z(&self, y: f64) -> f64 {
        self.z_raw(y) - self.z_crest
    }

    /// Slope dz₀/dy at y.
    fn dzdy(&self, y: f64) -> f64 {
        let ramp = |t: f64| (t + 0.5).clamp(0.0, 1.0);
        let mut g = self.rim;
        for (turn, centre) in self.turn.iter().zip(&self.centre) {
            if centre.is_finite() {
                g += turn * ramp((y - centre) / self.bend);
            }
        }
        g
    }
}

/// A feature laid on the slope: centre, radius in the slope plane, shape heights, and the
/// cosine of the local slope that maps the slope frame to the map.
#[derive(Debug, Clone, Copy)]
struct Feature {
    x: f64,
    y: f64,
    radius: f64,
    /// Heights of the shape: craters (depth, rim height); boulders (height, unused).
    a: f64,
    b: f64,
    /// Craters: floor radius over rim radius.
    e: f64,
    /// Footprint radius in units of `radius`.
    reach: f64,
    cos_slope: f64,
}

impl Feature {
    /// Rows the footprint touches, clipped to the grid.
    fn rows(&self, layout: &Layout) -> Option<(usize, usize)> {
        let half = self.reach * self.radius * self.cos_slope;
        let lo = ((self.y - half) / layout.cell).ceil().max(0.0);
        let hi = ((self.y + half) / layout.cell).floor();
        (hi >= lo && lo < layout.height as f64).then(|| {
            (
                lo as usize,
                (hi as usize).min(layout.height.saturating_sub(1)),
            )
        })
    }

    /// Adds the feature to rows r0..r0 + rows of `acc` (row-major, layout.width wide). The
    /// shape gives the height normal to the slope at squared normalised radius ρ².
    fn stamp(
        &self,
        layout: &Layout,
        r0: usize,
        rows: usize,
        acc: &mut [f64],
        shape: fn(&Self, f64) -> f64,
    ) {
        let w = layout.width;
        let reach = self.reach * self.radius;
        let c_lo = ((self.x - reach) / layout.cell).ceil().max(0.0);
        let c_hi = ((self.x + reach) / layout.cell).floor();
        if c_hi < c_lo || c_lo >= w as f64 {
            return;
        }
        let (c_lo, c_hi) = (c_lo as usize, (c_hi as usize).min(w - 1));
        let Some((f_lo, f_hi)) = self.rows(layout) else {
            return;
        };
        let (lo, hi) = (f_lo.max(r0), f_hi.min(r0 + rows - 1));
        let inv_r2 = 1.0 / (self.radius * self.radius);
        let inv_cos = 1.0 / self.cos_slope;
        for r in lo..=hi {
            let v = (layout.y(r) - self.y) * inv_cos;
            let v2 = v * v;
            let row = &mut acc[(r - r0) * w..(r - r0 + 1) * w];
            for (c, z) in row.iter_mut().enumerate().take(c_hi + 1).skip(c_lo) {
                let u = layout.x(c) - self.x;
                let rho2 = (u * u + v2) * inv_r2;
                if rho2 < self.reach * self.reach {
                    *z += shape(self, rho2) * inv_cos;
                }
            }
        }
    }
}

/// Crater: flat floor −d out to ρ_f, straight wall up to the rim hᵣ at ρ = 1, ejecta
/// hᵣ(ρ⁻³ − ⅛)/(⅞) out to ρ = 2 (thickness ∝ r⁻³: McGetchin et al. 1973; continuous
/// ejecta about one radius beyond the rim).
#[allow(clippy::doc_markdown, reason = "an author's name, not code")]
fn crater_shape(f: &Feature, rho2: f64) -> f64 {
    let (d, h) = (f.a, f.b);
    if rho2 < 1.0 {
        let rho = rho2.sqrt();
        if rho <= f.e {
            -d
        } else {
            -d + (d + h) * (rho - f.e) / (1.0 - f.e)
        }
    } else {
        let inv = 1.0 / (rho2 * rho2.sqrt());
        h * (inv - 0.125) / 0.875
    }
}

/// Boulder: half-ellipsoid of height h, h·√(1 − ρ²).
fn boulder_shape(f: &Feature, rho2: f64) -> f64 {
    f.a * (1.0 - rho2).max(0.0).sqrt()
}

/// Most features accepted per grid point (guards against absurd parameter choices).
const MAX_FEATURES_PER_POINT: f64 = 4.0;

/// Number of features expected on the strip and its margin, checked against the cap.
fn feature_count(name: &'static str, value: f64, expected: f64, layout: &Layout) -> Result<usize> {
    let cap = MAX_FEATURES_PER_POINT * (layout.width * layout.height) as f64 + 1e4;
    if !expected.is_finite() || expected > cap {
        return Err(invalid(
            name,
            value,
            "gives more features than 4 per grid point",
        ));
    }
    Ok(expected.round() as usize)
}

/// Area over which feature centres are drawn: the strip and a margin all round, so that
/// features straddling the edges are as frequent as inside.
fn drawing_area(layout: &Layout, margin: f64) -> (f64, f64, f64) {
    let (w, l) = layout.extent();
    (margin, w + 2.0 * margin, l + 2.0 * margin)
}

/// The crater population: N(≥D) = K·D^−b per m², truncated to [`D_min`, `D_max`].
fn craters(p: &WallParams, layout: &Layout, profile: &Profile) -> Result<Vec<Feature>> {
    let k = non_negative("crater_density", p.crater_density)?;
    let b = positive("crater_exponent", p.crater_exponent)?;
    let d_min = positive("crater_min_diameter_m", p.crater_min_diameter_m)?;
    if d_min < layout.cell {
        return Err(invalid(
            "crater_min_diameter_m",
            d_min,
            "must be at least one cell: the grid cannot show smaller craters",
        ));
    }
    let d_max = positive("crater_max_diameter_m", p.crater_max_diameter_m)?;
    if d_max <= d_min {
        return Err(invalid(
            "crater_max_diameter_m",
            d_max,
            "must exceed crater_min_diameter_m",
        ));
    }
    let kappa_lo = positive("crater_depth_ratio_min", p.crater_depth_ratio_min)?;
    let kappa_hi = positive("crater_depth_ratio_max", p.crater_depth_ratio_max)?;
    if kappa_hi < kappa_lo || kappa_hi > 1.0 {
        return Err(invalid(
            "crater_depth_ratio_max",
            kappa_hi,
            "must lie in [crater_depth_ratio_min, 1]",
        ));
    }
    let rim_ratio = non_negative("crater_rim_ratio", p.crater_rim_ratio)?;
    let floor_max = non_negative("crater_floor_ratio_max", p.crater_floor_ratio_max)?;
    if floor_max >= 1.0 {
        return Err(invalid(
            "crater_floor_ratio_max",
            floor_max,
            "must be below 1: a crater needs a wall",
        ));
    }
    let (margin, aw, al) = drawing_area(layout, d_max);
    let (lo, hi) = (d_min.powf(-b), d_max.powf(-b));
    let n = feature_count("crater_density", k, aw * al * k * (lo - hi), layout)?;
    let seed = p.seed;
    Ok((0..n as u64)
        .into_par_iter()
        .map(|i| {
            let u = |j| uniform(seed, stream::CRATER, i, j);
            let x = u(0) * aw - margin;
            let y = u(1) * al - margin;
            // Inverse CDF of the truncated power law.
            let diameter = (lo - u(2) * (lo - hi)).powf(-1.0 / b);
            let depth = (kappa_lo + u(3) * (kappa_hi - kappa_lo)) * diameter;
            Feature {
                x,
                y,
                radius: diameter / 2.0,
                a: depth,
                b: rim_ratio * depth,
                e: floor_max * u(4),
                reach: 2.0,
                cos_slope: profile.dzdy(y).atan().cos(),
            }
        })
        .collect())
}

/// Golombek–Rapp number density of rocks of diameter D per m² per m:
/// n(D) = −dF/dD · 4/(πD²) = (4kq/π) e^(−qD)/D².
fn golombek_rapp_density(k: f64, q: f64, d: f64) -> f64 {
    4.0 * k * q / std::f64::consts::PI * (-q * d).exp() / (d * d)
}

/// Number of rocks per m² with D in [`d_min`, `d_max`]: Simpson's rule on ln D.
fn golombek_rapp_count(k: f64, q: f64, d_min: f64, d_max: f64) -> f64 {
    const STEPS: usize = 2048;
    let (a, b) = (d_min.ln(), d_max.ln());
    let h = (b - a) / STEPS as f64;
    let f = |t: f64| {
        let d = t.exp();
        golombek_rapp_density(k, q, d) * d
    };
    let inner: f64 = (1..STEPS)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// The boulder population: Golombek–Rapp, truncated to [`D_min`, `D_max`].
fn boulders(p: &WallParams, layout: &Layout, profile: &Profile) -> Result<Vec<Feature>> {
    let k = non_negative("rock_cover", p.rock_cover)?;
    if k >= 1.0 {
        return Err(invalid("rock_cover", k, "must be a fraction below 1"));
    }
    let d_min = positive("boulder_min_diameter_m", p.boulder_min_diameter_m)?;
    let d_max = positive("boulder_max_diameter_m", p.boulder_max_diameter_m)?;
    if d_max <= d_min {
        return Err(invalid(
            "boulder_max_diameter_m",
            d_max,
            "must exceed boulder_min_diameter_m",
        ));
    }
    let height_ratio = non_negative("boulder_height_ratio", p.boulder_height_ratio)?;
    if k == 0.0 {
        return Ok(Vec::new());
    }
    let q = 1.79 + 0.152 / k;
    let (margin, aw, al) = drawing_area(layout, d_max);
    let n = feature_count(
        "rock_cover",
        k,
        aw * al * golombek_rapp_count(k, q, d_min, d_max),
        layout,
    )?;
    let seed = p.seed;
    // Rejection sampling: proposal ∝ e^(−qD) on [D_min, D_max] (inverse CDF), accepted
    // with probability (D_min/D)², which leaves ∝ e^(−qD)/D². Acceptance ≥ (D_min/D_max)².
    let tail = 1.0 - (-q * (d_max - d_min)).exp();
    Ok((0..n as u64)
        .into_par_iter()
        .map(|i| {
            let u = |j| uniform(seed, stream::BOULDER, i, j);
            let mut diameter = d_min;
            for attempt in 0..10_000u64 {
                let j = 3 + 2 * attempt;
                let d = d_min - (1.0 - u(j) * tail).ln() / q;
                diameter = d;
                if u(j + 1) * d * d < d_min * d_min {
                    break;
                }
            }
            let y = u(1) * al - margin;
            Feature {
                x: u(0) * aw - margin,
                y,
                radius: diameter / 2.0,
                a: height_ratio * diameter,
                b: 0.0,
                e: 0.0,
                reach: 1.0,
                cos_slope: profile.dzdy(y).atan().cos(),
            }
        })
        .collect())
}

/// For each band of rows, the indices of the features whose footprint touches it, in
/// increasing order.
fn bin_by_band(features: &[Feature], layout: &Layout, bands: usize) -> Vec<Vec<usize>> {
    let mut bins = vec![Vec::new(); bands];
    for (k, f) in features.iter().enumerate() {
        if let Some((lo, hi)) = f.rows(layout) {
            for bin in &mut bins[lo / BAND_ROWS..=hi / BAND_ROWS] {
                bin.push(k);
            }
        }
    }
    bins
}

/// Self-affine roughness: octaves of value noise (smoothstep-interpolated lattices of
/// unit-variance values, spacings 1, 2, …, 64 m, random offsets), amplitude ∝ spacing^H,
/// scaled so that the RMS height difference between points 1 m apart along x is
/// `roughness_m` exactly in expectation.
struct Roughness {
    octaves: Vec<Octave>,
    seed: u64,
}

struct Octave {
    spacing: f64,
    amplitude: f64,
    offset: [f64; 2],
    /// Per column: lattice index to the left and smoothstep weight of the right node.
    col_index: Vec<i64>,
    col_weight: Vec<f64>,
}

/// Roughness octaves: spacing 2^k m for k in 0..OCTAVES.
const OCTAVES: u32 = 7;

fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// Interpolation kernel of the value noise: 1 − smoothstep(|t|) on |t| < 1.
fn kernel(t: f64) -> f64 {
    let a = t.abs();
    if a < 1.0 { 1.0 - smoothstep(a) } else { 0.0 }
}

/// Mean over a cell of Σᵢ kernel(x − i)², the variance factor of one axis (midpoint rule).
fn kernel_power() -> f64 {
    const N: usize = 1000;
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
fn kernel_difference_power(delta: f64) -> f64 {
    const N: usize = 1000;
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
    fn new(p: &WallParams, layout: &Layout) -> Result<Self> {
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
    fn node(key: u64, i: i64, j: i64) -> f64 {
        let u = unit(mix(mix(key ^ i as u64) ^ j as u64));
        (2.0 * u - 1.0) * 3f64.sqrt()
    }

    /// Adds the roughness to rows r0..r0 + rows of `acc`.
    fn add(&self, layout: &Layout, r0: usize, rows: usize, acc: &mut [f64]) {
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
    use crate::planes::{PlaneParams, TerrainModel};

    /// A small strip (200 m × 300 m): rim to y = 50 m, wall to y ≈ 223 m, then floor.
    fn small(seed: u64) -> WallParams {
        WallParams {
            seed,
            width_m: 200.0,
            length_m: 300.0,
            crest_y_m: 50.0,
            depth_m: 100.0,
            bend_m: 40.0,
            crater_max_diameter_m: 30.0,
            ..WallParams::default()
        }
    }

    /// Denser features than the default, so that every code path is exercised.
    fn busy(seed: u64) -> WallParams {
        WallParams {
            crater_density: 10f64.powf(-1.1),
            rock_cover: 0.15,
            ..small(seed)
        }
    }

    fn bytes(dem: &Dem) -> Vec<u8> {
        dem.heights().iter().flat_map(|h| h.to_le_bytes()).collect()
    }

    #[test]
    fn default_is_the_thesis_strip() {
        let layout = Layout::new(&WallParams::default()).unwrap();
        assert_eq!((layout.width, layout.height), (1000, 12_000));
        assert!((layout.cell - 1.0).abs() < 1e-15);
    }

    #[test]
    fn same_seed_same_bytes_whatever_the_threads() {
        let p = busy(7);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| synthetic_wall(&p).unwrap())
        };
        let one = bytes(&run(1));
        assert_eq!(one, bytes(&run(3)));
        assert_eq!(one, bytes(&synthetic_wall(&p).unwrap()));
        let other = bytes(&synthetic_wall(&busy(8)).unwrap());
        assert_ne!(one, other);
        // Different seeds differ almost everywhere (roughness), not in a few cells only.
        let same = one
            .chunks(4)
            .zip(other.chunks(4))
            .filter(|(a, b)| a == b)
            .count();
        assert!(same < one.len() / 4 / 100, "{same} equal heights");
    }

    /// Analytic profile: slope zero at the crest, crest at height 0, floor `depth` below,
    /// the rim and wall slopes away from the bends.
    #[test]
    fn profile_reaches_the_floor_at_the_documented_depth() {
        let p = WallParams::default();
        let profile = Profile::new(&p).unwrap();
        assert!(profile.dzdy(p.crest_y_m).abs() < 1e-12);
        assert!(profile.z(p.crest_y_m).abs() < 1e-9);
        assert!((profile.z(11_000.0) + p.depth_m).abs() < 1e-6);
        assert!((profile.dzdy(500.0) - p.rim_upslope_rad.tan()).abs() < 1e-12);
        assert!((profile.dzdy(4_000.0) + p.wall_slope_rad.tan()).abs() < 1e-12);
        assert!(profile.dzdy(9_000.0).abs() < 1e-12);
        // The wall runs the thesis's ~7 km: 4 km / tan 30° = 6.93 km plus the share of the
        // crest bend below the crest; the toe bend is centred near 8.0 km.
        assert!(
            (profile.centre[1] - 8_000.0).abs() < 50.0,
            "{}",
            profile.centre[1]
        );
        // z is the integral of dz/dy (midpoint rule across the bends).
        let mut z = profile.z(0.0);
        for i in 0..12_000 {
            z += profile.dzdy(f64::from(i) + 0.5);
        }
        assert!((z - profile.z(12_000.0)).abs() < 1e-6);
    }

    /// The generated strip, seen through the plane model, has the documented slopes: the
    /// wall's mean α ≈ −30°, the rim ≈ +4.4°, the floor ≈ 0.
    #[test]
    fn plane_slopes_of_the_generated_wall() {
        let p = WallParams {
            width_m: 50.0,
            length_m: 9_000.0,
            ..WallParams::default()
        };
        let dem = synthetic_wall(&p).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let mean_deg = |y0: usize, y1: usize| {
            { (y0..y1).map(|r| model.slope_rad(r)).sum::<f64>() / (y1 - y0) as f64 }.to_degrees()
        };
        let wall = mean_deg(1_300, 7_600);
        assert!((wall + 30.0).abs() < 0.5, "wall {wall}");
        let rim = mean_deg(100, 800);
        assert!(
            (rim - p.rim_upslope_rad.to_degrees()).abs() < 0.5,
            "rim {rim}"
        );
        let floor = mean_deg(8_200, 9_000);
        assert!(floor.abs() < 0.5, "floor {floor}");
        let row_mean = |r: usize| {
            dem.row(r)
                .unwrap()
                .iter()
                .map(|&z| f64::from(z))
                .sum::<f64>()
                / 50.0
        };
        assert!(row_mean(1_000).abs() < 5.0);
        assert!((row_mean(8_800) + p.depth_m).abs() < 5.0);
    }

    /// The crater sampler follows N(≥D) = K·D^−b: the exponent fitted to the cumulative
    /// counts is b, and the density inside the strip is K·D^−b at the smallest D.
    #[test]
    fn crater_counts_follow_the_power_law() {
        let p = WallParams {
            width_m: 1_000.0,
            length_m: 1_000.0,
            crater_density: 10f64.powf(-1.1),
            crater_max_diameter_m: 200.0,
            ..WallParams::default()
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let all = craters(&p, &layout, &profile).unwrap();
        let inside: Vec<f64> = all
            .iter()
            .filter(|c| (0.0..1_000.0).contains(&c.x) && (0.0..1_000.0).contains(&c.y))
            .map(|c| 2.0 * c.radius)
            .collect();
        let expected = 1e6 * p.crater_density * 2f64.powf(-2.0);
        let n = inside.len() as f64;
        assert!(
            (n - expected).abs() < 4.0 * expected.sqrt(),
            "{n} vs {expected}"
        );
        // Least-squares slope of ln N(≥D) against ln D over D = 2 … 16 m.
        let pts: Vec<(f64, f64)> = (0..7)
            .map(|i| {
                let d = 2.0 * 2f64.powf(f64::from(i) / 2.0);
                let count = inside.iter().filter(|&&x| x >= d).count() as f64;
                (d.ln(), count.ln())
            })
            .collect();
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / 7.0;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / 7.0;
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!(
            (slope + p.crater_exponent).abs() < 0.06,
            "fitted exponent {slope}"
        );
        for c in &all {
            let ratio = c.a / (2.0 * c.radius);
            assert!((0.1..=0.2).contains(&ratio), "{ratio}");
            assert!((c.b - 0.18 * c.a).abs() < 1e-12);
            assert!((0.0..0.6).contains(&c.e));
        }
    }

    /// The boulder sampler follows Golombek–Rapp: the cumulative fraction of area covered by
    /// rocks of diameter ≥ D is k·exp(−q D), q = 1.79 + 0.152/k.
    #[test]
    fn boulder_cover_follows_golombek_rapp() {
        let p = WallParams {
            width_m: 2_000.0,
            length_m: 2_000.0,
            rock_cover: 0.15,
            ..WallParams::default()
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let rocks: Vec<f64> = boulders(&p, &layout, &profile)
            .unwrap()
            .iter()
            .filter(|b| (0.0..2_000.0).contains(&b.x) && (0.0..2_000.0).contains(&b.y))
            .map(|b| 2.0 * b.radius)
            .collect();
        let q = 1.79 + 0.152 / p.rock_cover;
        let cover = |d: f64| {
            rocks
                .iter()
                .filter(|&&x| x >= d)
                .map(|x| std::f64::consts::PI * x * x / 4.0)
                .sum::<f64>()
                / 4e6
        };
        for (d, tol) in [(1.0, 0.05), (1.5, 0.08), (2.0, 0.12)] {
            let law = p.rock_cover * ((-q * d).exp() - (-q * p.boulder_max_diameter_m).exp());
            let got = cover(d);
            assert!((got / law - 1.0).abs() < tol, "D {d}: {got} vs {law}");
        }
        let q_fit = (cover(1.0) / cover(2.0)).ln();
        assert!((q_fit - q).abs() < 0.2, "q {q_fit} vs {q}");
        assert!(rocks.iter().all(|&d| (1.0..=10.0).contains(&d)));
    }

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

    /// A crater on the 30° wall is laid in the slope frame: its depth normal to the slope is
    /// d, and its footprint on the map is shortened down the slope by cos 30°.
    #[test]
    fn crater_on_the_wall_is_laid_in_the_slope_frame() {
        let p = WallParams {
            roughness_m: 0.0,
            ..small(1)
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let roughness = Roughness::new(&p, &layout).unwrap();
        let (xc, yc, radius, depth) = (100.0, 150.0, 30.0, 9.0);
        let cos = p.wall_slope_rad.cos();
        let crater = Feature {
            x: xc,
            y: yc,
            radius,
            a: depth,
            b: 0.18 * depth,
            e: 0.3,
            reach: 2.0,
            cos_slope: profile.dzdy(yc).atan().cos(),
        };
        assert!((crater.cos_slope - cos).abs() < 1e-12);
        let dem = render(&layout, &profile, &roughness, &[crater], &[]).unwrap();
        let rel = |c: usize, r: usize| dem.get(c, r).unwrap() - profile.z(layout.y(r));
        // Normal depth at the centre: d (vertical d / cos α).
        assert!(
            (rel(100, 150) * cos + depth).abs() < 1e-3,
            "{}",
            rel(100, 150)
        );
        // Untouched beyond the ejecta (ρ > 2).
        assert!(rel(100 + 61, 150).abs() < 1e-3);
        assert!(rel(100, 150 + 53).abs() < 1e-3);
        // Below-ground extent across (x) and down (y) the slope.
        let across = (0..200).filter(|&c| rel(c, 150) < -1e-3).count() as f64;
        let down = (0..300).filter(|&r| rel(100, r) < -1e-3).count() as f64;
        assert!((down / across - cos).abs() < 0.05, "{down} / {across}");
    }

    #[test]
    fn invalid_parameters_are_refused() {
        let bad: Vec<(&str, WallParams)> = vec![
            (
                "cell_m",
                WallParams {
                    cell_m: 0.0,
                    ..small(0)
                },
            ),
            (
                "width_m",
                WallParams {
                    width_m: -1.0,
                    ..small(0)
                },
            ),
            (
                "length_m",
                WallParams {
                    length_m: f64::NAN,
                    ..small(0)
                },
            ),
            (
                "width_m",
                WallParams {
                    width_m: 0.2,
                    ..small(0)
                },
            ),
            (
                "wall_slope_rad",
                WallParams {
                    wall_slope_rad: 1.5,
                    ..small(0)
                },
            ),
            (
                "rim_upslope_rad",
                WallParams {
                    rim_upslope_rad: -0.1,
                    ..small(0)
                },
            ),
            (
                "depth_m",
                WallParams {
                    depth_m: 1.0,
                    ..small(0)
                },
            ),
            (
                "bend_m",
                WallParams {
                    bend_m: 0.0,
                    ..small(0)
                },
            ),
            (
                "crater_min_diameter_m",
                WallParams {
                    crater_min_diameter_m: 0.5,
                    ..small(0)
                },
            ),
            (
                "crater_max_diameter_m",
                WallParams {
                    crater_max_diameter_m: 1.0,
                    ..small(0)
                },
            ),
            (
                "crater_depth_ratio_max",
                WallParams {
                    crater_depth_ratio_max: 0.05,
                    ..small(0)
                },
            ),
            (
                "crater_floor_ratio_max",
                WallParams {
                    crater_floor_ratio_max: 1.0,
                    ..small(0)
                },
            ),
            (
                "crater_density",
                WallParams {
                    crater_density: 1e9,
                    ..small(0)
                },
            ),
            (
                "rock_cover",
                WallParams {
                    rock_cover: 1.0,
                    ..small(0)
                },
            ),
            (
                "boulder_max_diameter_m",
                WallParams {
                    boulder_max_diameter_m: 0.5,
                    ..small(0)
                },
            ),
            (
                "roughness_hurst",
                WallParams {
                    roughness_hurst: 1.5,
                    ..small(0)
                },
            ),
            (
                "roughness_m",
                WallParams {
                    roughness_m: -0.1,
                    ..small(0)
                },
            ),
        ];
        for (name, p) in bad {
            match synthetic_wall(&p) {
                Err(TerrainError::InvalidParameter { name: got, .. }) => {
                    assert_eq!(got, name);
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}
