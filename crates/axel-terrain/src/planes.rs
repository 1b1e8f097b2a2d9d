//! Terrain planes (thesis §4.3, §4.7): one plane per DEM row, its slope αᵢ, and its class,
//! tether-free or tether-demand.
//!
//! Entry points: [`TerrainModel::new`] builds the model from a [`Dem`] and [`PlaneParams`];
//! [`TerrainModel::planes`], [`TerrainModel::slope_rad`], [`TerrainModel::runs`] (and each
//! run's [`TerrainModel::mean_slope_rad`]), [`TerrainModel::slope_histogram_deg`] read it.
//!
//! The slope of plane i is the α of Definition 4.4: αᵢ = atan(mean over the row's valid points
//! of ∂z/∂y), signed, negative where the terrain descends as y grows (down the crater wall).
//! ∂z/∂y at a point is the central difference over the rows above and below when both hold
//! data, else the one-sided difference that does; a point with neither gives no sample.
//!
//! May touch: [`Dem`] (read only) and this crate's error type.

use std::ops::Range;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dem::Dem;
use crate::error::{Result, TerrainError};

/// Class of a terrain plane (§4.3): whether the rover can travel it without its tether.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PlaneClass {
    /// Tether-free: gentle enough for the rover to travel without the aid of its tether.
    TetherFree,
    /// Tether-demand: so steep that tether forces are essential for mobility.
    TetherDemand,
}

/// One terrain plane: a 1-row strip of the DEM (one cell down × the width) and its slope αᵢ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TerrainPlane {
    /// DEM row of the plane.
    pub row: usize,
    /// y of the row's centre, metres.
    pub y_m: f64,
    /// Slope angle αᵢ of Definition 4.4, radians, signed (negative descending with y).
    pub slope_rad: f64,
    /// Tether-free or tether-demand, by |αᵢ| against [`PlaneParams::max_tether_free_slope_rad`].
    pub class: PlaneClass,
    /// Number of the row's points that gave a slope sample (0: αᵢ taken from the nearest row).
    pub valid_points: usize,
}

/// Parameters of the plane model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaneParams {
    /// Steepest slope the rover climbs without its tether, radians: planes with |αᵢ| above
    /// it are tether-demand.
    pub max_tether_free_slope_rad: f64,
}

impl PlaneParams {
    /// Default tether-free limit, degrees: a solo Axel 2 climbed 20° but not 30° in the
    /// thesis's field tests (`DuAxel`, 35°, climbs with its second half as anchor, not alone).
    /// 20° is the steepest slope a solo rover is known to climb, so the conservative limit.
    pub const DEFAULT_MAX_TETHER_FREE_SLOPE_DEG: f64 = 20.0;
}

impl Default for PlaneParams {
    fn default() -> Self {
        Self {
            max_tether_free_slope_rad: Self::DEFAULT_MAX_TETHER_FREE_SLOPE_DEG.to_radians(),
        }
    }
}

/// A maximal run of consecutive planes of one class: the alternating tether-free /
/// tether-demand sequence of §4.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlaneRun {
    /// Class shared by every plane of the run.
    pub class: PlaneClass,
    /// First row of the run.
    pub first_row: usize,
    /// Last row of the run (inclusive).
    pub last_row: usize,
}

impl PlaneRun {
    /// Number of planes in the run.
    pub fn len(&self) -> usize {
        self.last_row - self.first_row + 1
    }

    /// Always false: a run holds at least one plane.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The terrain model of §4.3: the DEM as a sequence of planes, one per row (at least two:
/// only [`TerrainModel::new`] builds one, so it is serialisable but not deserialisable).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TerrainModel {
    planes: Vec<TerrainPlane>,
    params: PlaneParams,
}

impl TerrainModel {
    /// One plane per row of `dem`, sloped by the mean ∂z/∂y of the row's valid points and
    /// classed by `params`.
    ///
    /// A row without any slope sample (all no-data, or no valid neighbour above or below)
    /// takes the slope of the nearest row that has one (the lower-index row on a tie); a DEM
    /// without any slope sample (a single row, or holes everywhere) is an error.
    pub fn new(dem: &Dem, params: &PlaneParams) -> Result<Self> {
        check_params(*params)?;
        let means = row_means(dem, 0, 0..dem.height());
        Self::from_row_means(&means, dem.width(), |r| dem.y_m(r), *params)
    }

    /// The model from each row's mean ∂z/∂y and sample count ([`row_means`], gathered band
    /// by band by a streaming reader): the same model [`TerrainModel::new`] builds.
    pub(crate) fn from_row_means(
        means: &[(Option<f64>, usize)],
        width: usize,
        y_m: impl Fn(usize) -> f64,
        params: PlaneParams,
    ) -> Result<Self> {
        check_params(params)?;
        let limit = params.max_tether_free_slope_rad;
        let Some(filled) = fill_from_nearest(means) else {
            return Err(TerrainError::NoSlopeSample {
                width,
                height: means.len(),
            });
        };
        let planes = filled
            .iter()
            .zip(means)
            .enumerate()
            .map(|(row, (&dzdy, &(_, valid_points)))| {
                let slope_rad = dzdy.atan();
                TerrainPlane {
                    row,
                    y_m: y_m(row),
                    slope_rad,
                    class: classify(slope_rad, limit),
                    valid_points,
                }
            })
            .collect();
        Ok(Self { planes, params })
    }

    /// Every plane, row 0 first.
    pub fn planes(&self) -> &[TerrainPlane] {
        &self.planes
    }

    /// Plane of `row`, `None` past the last row.
    pub fn plane(&self, row: usize) -> Option<&TerrainPlane> {
        self.planes.get(row)
    }

    /// Slope angle α of `row`'s plane, radians, signed (Definition 4.4). Rows past the end
    /// take the last plane's slope, as rows without samples take the nearest plane's.
    pub fn slope_rad(&self, row: usize) -> f64 {
        let last = self.planes.len() - 1;
        self.planes[row.min(last)].slope_rad
    }

    /// Parameters the model was built with.
    pub fn params(&self) -> &PlaneParams {
        &self.params
    }

    /// Rows whose plane is tether-demand, in increasing order.
    pub fn tether_demand_rows(&self) -> Vec<usize> {
        self.rows_of(PlaneClass::TetherDemand)
    }

    /// Rows whose plane is tether-free, in increasing order.
    pub fn tether_free_rows(&self) -> Vec<usize> {
        self.rows_of(PlaneClass::TetherFree)
    }

    /// Number of planes of `class`.
    pub fn count(&self, class: PlaneClass) -> usize {
        self.planes.iter().filter(|p| p.class == class).count()
    }

    /// Maximal runs of consecutive same-class planes, row 0 first (§4.3's alternating
    /// sequence of tether-free and tether-demand regions).
    pub fn runs(&self) -> Vec<PlaneRun> {
        let mut runs: Vec<PlaneRun> = Vec::new();
        for p in &self.planes {
            match runs.last_mut() {
                Some(run) if run.class == p.class => run.last_row = p.row,
                _ => runs.push(PlaneRun {
                    class: p.class,
                    first_row: p.row,
                    last_row: p.row,
                }),
            }
        }
        runs
    }

    /// The mean signed slope of a run's planes \[rad\]: the mean of their αᵢ (each row
    /// weighted alike, as the rows are the planes of §4.3). NaN for a run outside the
    /// model's rows (a run of [`TerrainModel::runs`] always lies inside).
    pub fn mean_slope_rad(&self, run: &PlaneRun) -> f64 {
        let Some(members) = self.planes.get(run.first_row..=run.last_row) else {
            return f64::NAN;
        };
        members.iter().map(|p| p.slope_rad).sum::<f64>() / members.len() as f64
    }

    /// Histogram of the signed plane slopes in degrees: `(lower bin edge, count)` for bins
    /// of `bin_deg` from the bin holding the lowest slope to the one holding the highest,
    /// empty bins included. Bin k holds slopes in [k·bin, (k+1)·bin).
    pub fn slope_histogram_deg(&self, bin_deg: f64) -> Result<Vec<(f64, usize)>> {
        if !(bin_deg.is_finite() && bin_deg > 0.0) {
            return Err(TerrainError::InvalidParameter {
                name: "bin_deg",
                value: bin_deg,
                reason: "must be finite and > 0",
            });
        }
        let bin_of = |p: &TerrainPlane| (p.slope_rad.to_degrees() / bin_deg).floor() as i64;
        let lo = self.planes.iter().map(bin_of).min().unwrap_or(0);
        let hi = self.planes.iter().map(bin_of).max().unwrap_or(0);
        let mut counts = vec![0usize; (hi - lo + 1) as usize];
        for p in &self.planes {
            counts[(bin_of(p) - lo) as usize] += 1;
        }
        Ok(counts
            .into_iter()
            .enumerate()
            .map(|(k, n)| ((lo + k as i64) as f64 * bin_deg, n))
            .collect())
    }

    fn rows_of(&self, class: PlaneClass) -> Vec<usize> {
        self.planes
            .iter()
            .filter(|p| p.class == class)
            .map(|p| p.row)
            .collect()
    }
}

/// Errors unless the tether-free limit lies strictly between 0 and π/2.
fn check_params(params: PlaneParams) -> Result<()> {
    let limit = params.max_tether_free_slope_rad;
    if !(limit.is_finite() && limit > 0.0 && limit < std::f64::consts::FRAC_PI_2) {
        return Err(TerrainError::InvalidParameter {
            name: "max_tether_free_slope_rad",
            value: limit,
            reason: "must lie strictly between 0 and pi/2",
        });
    }
    Ok(())
}

/// Mean ∂z/∂y and sample count of the grid rows `rows`, from `band`: grid rows `first ..`
/// (it must hold the rows just above and below `rows` where the grid has them).
pub(crate) fn row_means(band: &Dem, first: usize, rows: Range<usize>) -> Vec<(Option<f64>, usize)> {
    rows.into_par_iter()
        .map(|row| row_mean_dzdy(band, row - first))
        .collect()
}

/// Tether-free when |α| ≤ limit, tether-demand above.
fn classify(slope_rad: f64, limit: f64) -> PlaneClass {
    if slope_rad.abs() > limit {
        PlaneClass::TetherDemand
    } else {
        PlaneClass::TetherFree
    }
}

/// Mean ∂z/∂y over the row's points that give a sample, and the number of such points.
fn row_mean_dzdy(dem: &Dem, row: usize) -> (Option<f64>, usize) {
    let dy = dem.cell_y_m();
    let mut sum = 0.0;
    let mut n = 0usize;
    if dem.nodata_mask().is_none() {
        // Every cell has data: the rows above and below as slices (the same samples, summed
        // in the same order, as the cell-by-cell loop below).
        let this = dem.row(row).unwrap_or_default();
        let above = row.checked_sub(1).and_then(|r| dem.row(r));
        let below = dem.row(row + 1);
        // Each sample is (upper − lower) / spacing: the central difference, or one-sided at
        // the grid's first and last rows.
        let (lower, upper, spacing) = match (above, below) {
            (Some(a), Some(b)) => (a, b, 2.0 * dy),
            (None, Some(b)) => (this, b, dy),
            (Some(a), None) => (a, this, dy),
            (None, None) => return (None, 0),
        };
        for (&lo, &hi) in lower.iter().zip(upper) {
            sum += (f64::from(hi) - f64::from(lo)) / spacing;
        }
        let n = this.len();
        return ((n > 0).then(|| sum / n as f64), n);
    }
    for col in 0..dem.width() {
        let Some(z) = dem.get(col, row) else {
            continue;
        };
        let above = row.checked_sub(1).and_then(|r| dem.get(col, r));
        let below = dem.get(col, row + 1);
        let sample = match (above, below) {
            (Some(a), Some(b)) => (b - a) / (2.0 * dy),
            (None, Some(b)) => (b - z) / dy,
            (Some(a), None) => (z - a) / dy,
            (None, None) => continue,
        };
        sum += sample;
        n += 1;
    }
    ((n > 0).then(|| sum / n as f64), n)
}

/// Each row's mean slope, rows without one taking the nearest row's (lower row on a tie);
/// `None` when no row has one.
fn fill_from_nearest(means: &[(Option<f64>, usize)]) -> Option<Vec<f64>> {
    let n = means.len();
    // Nearest sampled row at or before / at or after each row.
    let mut before: Vec<Option<usize>> = vec![None; n];
    let mut last = None;
    for (i, (m, _)) in means.iter().enumerate() {
        if m.is_some() {
            last = Some(i);
        }
        before[i] = last;
    }
    let mut after: Vec<Option<usize>> = vec![None; n];
    let mut next = None;
    for i in (0..n).rev() {
        if means[i].0.is_some() {
            next = Some(i);
        }
        after[i] = next;
    }
    (0..n)
        .map(|i| {
            let src = match (before[i], after[i]) {
                (Some(b), Some(a)) => {
                    if i - b <= a - i {
                        b
                    } else {
                        a
                    }
                }
                (Some(b), None) => b,
                (None, Some(a)) => a,
                (None, None) => return None,
            };
            means[src].0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(x: f64) -> f64 {
        x.to_radians()
    }

    #[test]
    fn inclined_plane_gives_its_angle_on_every_row() {
        let t = deg(30.0).tan();
        let dem = Dem::from_fn(50, 40, 1.0, 1.0, |_, y| -t * y).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        assert_eq!(model.planes().len(), 40);
        for p in model.planes() {
            assert!((p.slope_rad - deg(-30.0)).abs() < 1e-5, "{p:?}");
            assert_eq!(p.class, PlaneClass::TetherDemand);
            assert_eq!(p.valid_points, 50);
        }
        assert_eq!(model.tether_demand_rows(), (0..40).collect::<Vec<_>>());
    }

    /// A run's mean slope against the analytic one: on the inclined plane z = −tan 30° · y
    /// every row's αᵢ is −30°, so the one run's mean is −30°; on z = a y² (∂z/∂y = 2 a y,
    /// exact by central differences) rows 1 ..= h−2 have αᵢ = atan(2 a yᵢ), and a run of
    /// interior rows means the mean of those. A run outside the model is NaN.
    #[test]
    fn a_runs_mean_slope_is_the_mean_of_its_planes_slopes() {
        let t = deg(30.0).tan();
        let dem = Dem::from_fn(20, 30, 1.0, 1.0, |_, y| -t * y).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let runs = model.runs();
        assert_eq!(runs.len(), 1);
        assert!((model.mean_slope_rad(&runs[0]) - deg(-30.0)).abs() < 1e-5);
        let a = 0.01;
        let dem = Dem::from_fn(10, 60, 1.0, 0.5, |_, y| a * y * y).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let run = PlaneRun {
            class: PlaneClass::TetherFree,
            first_row: 5,
            last_row: 40,
        };
        let want = (5..=40)
            .map(|r| (2.0 * a * 0.5 * f64::from(r)).atan())
            .sum::<f64>()
            / 36.0;
        // f32 heights up to 9 m: their rounding over a 1 m central difference, ~1e-6.
        assert!((model.mean_slope_rad(&run) - want).abs() < 1e-5);
        let outside = PlaneRun {
            first_row: 50,
            last_row: 70,
            ..run
        };
        assert!(model.mean_slope_rad(&outside).is_nan());
    }

    #[test]
    fn rectangular_cells_use_the_y_cell_size() {
        // z = 0.5 y with cells 3 m across and 0.5 m down.
        let dem = Dem::from_fn(7, 30, 3.0, 0.5, |x, y| 0.5 * y + 0.01 * x).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        for p in model.planes() {
            assert!((p.slope_rad - 0.5f64.atan()).abs() < 1e-5);
            assert!((p.y_m - 0.5 * p.row as f64).abs() < 1e-12);
        }
    }

    /// Rim (flat) for y < 20, wall at −30° for 20 ≤ y < 50, floor (flat) after: the kink rows
    /// average the two slopes by central difference (analytic: −tan30°/2 at the top kink,
    /// i.e. 16.1° < 20°, tether-free).
    #[test]
    fn three_plane_model_classes_and_transitions() {
        let t = deg(30.0).tan();
        let z = |y: f64| -> f64 {
            if y < 20.0 {
                0.0
            } else if y < 50.0 {
                -t * (y - 20.0)
            } else {
                -t * 30.0
            }
        };
        let dem = Dem::from_fn(10, 80, 1.0, 1.0, |_, y| z(y)).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let runs = model.runs();
        assert_eq!(
            runs,
            vec![
                PlaneRun {
                    class: PlaneClass::TetherFree,
                    first_row: 0,
                    last_row: 20
                },
                PlaneRun {
                    class: PlaneClass::TetherDemand,
                    first_row: 21,
                    last_row: 49
                },
                PlaneRun {
                    class: PlaneClass::TetherFree,
                    first_row: 50,
                    last_row: 79
                },
            ]
        );
        assert!((model.slope_rad(20) - (-t / 2.0).atan()).abs() < 1e-6);
        assert!((model.slope_rad(50) - (-t / 2.0).atan()).abs() < 1e-6);
        assert!((model.slope_rad(30) - deg(-30.0)).abs() < 1e-6);
        assert!(model.slope_rad(10).abs() < 1e-9);
        assert_eq!(model.count(PlaneClass::TetherDemand), 29);
        assert_eq!(model.count(PlaneClass::TetherFree), 51);
        assert_eq!(runs.iter().map(PlaneRun::len).sum::<usize>(), 80);
        // A stricter rover (10°) also counts the kink rows as tether-demand.
        let strict = PlaneParams {
            max_tether_free_slope_rad: deg(10.0),
        };
        let model = TerrainModel::new(&dem, &strict).unwrap();
        assert_eq!(model.tether_demand_rows(), (20..=50).collect::<Vec<_>>());
    }

    #[test]
    fn holes_do_not_change_a_plane_slope() {
        let t = deg(25.0).tan();
        let (w, h) = (20, 30);
        let heights: Vec<f32> = (0..w * h)
            .map(|i| (-t * (i / w) as f64 + 0.1 * (i % w) as f64) as f32)
            .collect();
        // Holes in a pattern, and one row entirely missing.
        let mask: Vec<bool> = (0..w * h)
            .map(|i| (i * 7919) % 5 == 0 || i / w == 12)
            .collect();
        let mut poisoned = heights.clone();
        for (z, &hole) in poisoned.iter_mut().zip(&mask) {
            if hole {
                *z = f32::NAN;
            }
        }
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, poisoned, Some(mask)).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        for p in model.planes() {
            assert!((p.slope_rad - (-t).atan()).abs() < 1e-5, "{p:?}");
        }
        assert_eq!(model.plane(12).unwrap().valid_points, 0);
        assert!(model.plane(11).unwrap().valid_points < w);
    }

    #[test]
    fn rows_without_samples_take_the_nearest_row() {
        // Rows 0..4 slope 0.1, rows 5.. slope 0.3; rows 3..=5 are holes.
        let (w, h) = (4, 12);
        let z = |r: usize| {
            if r < 5 {
                0.1 * r as f64
            } else {
                0.5 + 0.3 * (r - 5) as f64
            }
        };
        let heights: Vec<f32> = (0..w * h).map(|i| z(i / w) as f32).collect();
        let mask: Vec<bool> = (0..w * h).map(|i| (3..=5).contains(&(i / w))).collect();
        let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(mask)).unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let s = |r| model.slope_rad(r).tan();
        // Row 2 has only a backward difference (row 3 is a hole): 0.1. Row 6: forward 0.3.
        assert!((s(2) - 0.1).abs() < 1e-6);
        assert!((s(6) - 0.3).abs() < 1e-6);
        // Row 3 is nearer row 2, row 4 ties (2 from rows 2 and 6) and takes row 2, row 5 is
        // nearer row 6.
        for (r, expected) in [(3, 0.1), (4, 0.1), (5, 0.3)] {
            assert!((s(r) - expected).abs() < 1e-6, "row {r}");
            assert_eq!(model.plane(r).unwrap().valid_points, 0);
        }
        assert!((model.slope_rad(1000) - model.slope_rad(h - 1)).abs() < 1e-15);
    }

    proptest::proptest! {
        /// Any tilted plane z = a·y + b·x + c, with any pattern of holes, gives α = atan(a)
        /// on every row, and the class follows |α| against the limit.
        #[test]
        fn any_tilted_plane_with_holes_gives_its_slope(
            a in -2.0f64..2.0,
            b in -1.0f64..1.0,
            c in -100.0f64..100.0,
            holes in proptest::collection::vec(proptest::bool::weighted(0.3), 8 * 12),
        ) {
            let (w, h) = (8, 12);
            let dem = Dem::from_fn(w, h, 1.0, 1.0, |x, y| a * y + b * x + c).unwrap();
            let (heights, _) = dem.into_parts();
            let dem = Dem::with_nodata(w, h, 1.0, 1.0, heights, Some(holes.clone())).unwrap();
            match TerrainModel::new(&dem, &PlaneParams::default()) {
                Ok(model) => {
                    for p in model.planes() {
                        proptest::prop_assert!((p.slope_rad - a.atan()).abs() < 1e-4);
                        let margin = a.atan().abs() - deg(20.0);
                        if margin.abs() > 1e-3 {
                            let demand = p.class == PlaneClass::TetherDemand;
                            proptest::prop_assert_eq!(demand, margin > 0.0);
                        }
                    }
                }
                Err(e) => {
                    let no_sample = matches!(e, TerrainError::NoSlopeSample { .. });
                    proptest::prop_assert!(no_sample, "{:?}", e);
                }
            }
        }
    }

    #[test]
    fn no_slope_sample_or_bad_params_is_an_error() {
        let one_row = Dem::from_fn(5, 1, 1.0, 1.0, |x, _| x).unwrap();
        assert!(matches!(
            TerrainModel::new(&one_row, &PlaneParams::default()),
            Err(TerrainError::NoSlopeSample {
                width: 5,
                height: 1
            })
        ));
        let dem = Dem::from_fn(5, 5, 1.0, 1.0, |_, y| y).unwrap();
        for bad in [0.0, -0.1, f64::NAN, 2.0] {
            let params = PlaneParams {
                max_tether_free_slope_rad: bad,
            };
            assert!(matches!(
                TerrainModel::new(&dem, &params),
                Err(TerrainError::InvalidParameter { .. })
            ));
        }
    }

    #[test]
    fn histogram_counts_every_plane_in_its_bin() {
        let t = deg(30.0).tan();
        let dem = Dem::from_fn(3, 40, 1.0, 1.0, |_, y| {
            if y < 20.0 { 0.0 } else { -t * (y - 20.0) }
        })
        .unwrap();
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let hist = model.slope_histogram_deg(5.0).unwrap();
        assert_eq!(hist.iter().map(|&(_, n)| n).sum::<usize>(), 40);
        // Brute force: planes whose degrees fall in each bin.
        for &(lo, n) in &hist {
            let expected = model
                .planes()
                .iter()
                .filter(|p| {
                    let d = p.slope_rad.to_degrees();
                    d >= lo && d < lo + 5.0
                })
                .count();
            assert_eq!(n, expected, "bin {lo}");
        }
        assert!((hist[0].0 + 30.0).abs() < 1e-9 || (hist[0].0 + 35.0).abs() < 1e-9);
        assert!(model.slope_histogram_deg(0.0).is_err());
    }
}
