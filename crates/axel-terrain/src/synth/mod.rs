//! The embedded crater wall: a seeded synthetic DEM standing in for the thesis's LOLA strip of
//! Shackleton's north wall (Fig. 4.2, §4.3, §4.7).
//!
//! Entry points: [`synthetic_wall`] renders a [`WallParams`] into a [`Dem`]
//! ([`synthetic_wall_with`] with a progress/cancel hook); [`planted_features`] lists what it
//! planted where (for checking a detector against ground truth);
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
//! Craters and boulders are laid out in the local slope plane (a circle on the slope, heights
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
//! Files: `profile` (z₀), `craters`, `boulders`, `roughness`, `random` (the counter-based
//! draws), `feature` (stamping a radial feature on the slope), `planted` (the ground truth:
//! [`planted_features`] lists every crater and boulder drawn, with its centre, size and
//! relief); this module holds the parameters, the grid layout and the renderer.
//!
//! May touch: [`Dem`] and this crate's error type.

mod boulders;
mod craters;
mod feature;
mod planted;
mod profile;
mod random;
mod roughness;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::progress::{Progress, ProgressHook};
use boulders::{boulder_shape, boulders};
use craters::{crater_shape, craters};
use feature::{Feature, bin_by_band};
use profile::Profile;
use roughness::{Roughness, RoughnessScratch};

pub use planted::{FeatureKind, PlantedFeature, planted_features};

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
    synthetic_wall_with(params, None)
}

/// [`synthetic_wall`] reporting to `progress` (see [`ProgressHook`]): one unit for laying
/// out the craters and boulders, then one per band of 64 rendered rows; a `Break` from the
/// hook stops it with [`TerrainError::Cancelled`]. The DEM is the same bytes with or
/// without a hook.
pub fn synthetic_wall_with(params: &WallParams, progress: Option<ProgressHook<'_>>) -> Result<Dem> {
    let layout = Layout::new(params)?;
    let progress = Progress::new(progress, 1 + layout.height.div_ceil(BAND_ROWS), "synthesis");
    let profile = Profile::new(params)?;
    let craters = craters(params, &layout, &profile)?;
    progress.check()?;
    let boulders = boulders(params, &layout, &profile)?;
    let roughness = Roughness::new(params, &layout)?;
    progress.advance(1);
    progress.check()?;
    render(
        &layout, &profile, &roughness, &craters, &boulders, &progress,
    )
}

/// Sums profile, roughness, craters and boulders on the grid, band by band in parallel
/// (bands not begun when `progress` stops are skipped, and the call errs).
fn render(
    layout: &Layout,
    profile: &Profile,
    roughness: &Roughness,
    craters: &[Feature],
    boulders: &[Feature],
    progress: &Progress<'_>,
) -> Result<Dem> {
    let (w, h) = (layout.width, layout.height);
    let bands = h.div_ceil(BAND_ROWS);
    let crater_bins = bin_by_band(craters, layout, bands);
    let boulder_bins = bin_by_band(boulders, layout, bands);
    let mut heights = vec![0f32; w * h];
    heights
        .par_chunks_mut(BAND_ROWS * w)
        .enumerate()
        // Each thread's accumulator and scratch serve all its bands.
        .for_each_init(
            || (Vec::new(), RoughnessScratch::default()),
            |(acc, scratch), (band, out)| {
                if progress.stopped() {
                    return;
                }
                let r0 = band * BAND_ROWS;
                let rows = out.len() / w;
                acc.clear();
                acc.resize(out.len(), 0f64);
                for (i, row) in acc.chunks_exact_mut(w).enumerate() {
                    row.fill(profile.z(layout.y(r0 + i)));
                }
                roughness.add(layout, (r0, rows), acc, scratch);
                for &k in &crater_bins[band] {
                    craters[k].stamp(layout, r0, rows, acc, crater_shape);
                }
                for &k in &boulder_bins[band] {
                    boulders[k].stamp(layout, r0, rows, acc, boulder_shape);
                }
                for (o, a) in out.iter_mut().zip(acc.iter()) {
                    *o = *a as f32;
                }
                progress.advance(1);
            },
        );
    progress.check()?;
    Dem::new(w, h, layout.cell, layout.cell, heights)
}

/// Rows per band of parallel work (fixed, so the work split never depends on threads).
const BAND_ROWS: usize = 64;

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

/// Parameter sets and byte views the generator's tests share.
#[cfg(test)]
pub(crate) mod test_support {
    use super::{Dem, WallParams};

    /// A small strip (200 m × 300 m): rim to y = 50 m, wall to y ≈ 223 m, then floor.
    pub(crate) fn small(seed: u64) -> WallParams {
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
    pub(crate) fn busy(seed: u64) -> WallParams {
        WallParams {
            crater_density: 10f64.powf(-1.1),
            rock_cover: 0.15,
            ..small(seed)
        }
    }

    pub(crate) fn bytes(dem: &Dem) -> Vec<u8> {
        dem.heights().iter().flat_map(|h| h.to_le_bytes()).collect()
    }

    /// FNV-1a (64-bit) of the heights' little-endian bytes.
    pub(crate) fn fnv1a(dem: &Dem) -> u64 {
        bytes(dem).iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planes::{PlaneParams, TerrainModel};
    use crate::synth::test_support::{busy, small};
    use crate::synth::test_support::{bytes, fnv1a};

    /// The generator's output is the same bytes it was before the generator was split
    /// into one file per model: FNV-1a hashes of the heights taken from the single-file
    /// `synth.rs` at commit 4e5fd09 (default wall seed 0, `busy(7)`, `small(3)`).
    #[test]
    fn output_is_byte_identical_to_the_single_file_generator() {
        let cases = [
            (WallParams::default(), 0x080c_b44a_2179_756a_u64),
            (busy(7), 0x61f8_0cd1_284f_5975),
            (small(3), 0x89d6_015b_f789_84a9),
        ];
        for (p, want) in cases {
            let got = fnv1a(&synthetic_wall(&p).unwrap());
            assert_eq!(got, want, "seed {}: {got:#018x}", p.seed);
        }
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
