//! The controllable tether angles under one controllability test (§4.5.5), built once per
//! terrain and test: per cell of the reachable-set grids (the local slope, the tether's
//! in-plane angle and its elevation off the plane: axel-dyn's `coulomb_3d` in closed form for
//! Eq. 4.41, or the chosen test's in-plane limits per local slope with `coulomb_3d` for the
//! elevation), and per row for the sleeve search's filters.
//!
//! Entry points: [`AngleLimits::new`], [`AngleLimits::allows_cell`],
//! [`AngleLimits::limit_cell`], [`AngleLimits::allows`], [`AngleLimits::limit_toward`].
//!
//! The test is asked per distinct row slope in parallel (rayon); each answer depends only on
//! its slope, so the limits are the same for any number of threads.
//!
//! May touch: [`super::terrain`] (the row slopes, the local planes), axel-dyn
//! (`Controllability`, `CellQuery`, `coulomb_3d`).

use axel_dyn::{
    CellQuery, Controllability, TetherAtRover, coulomb_3d_holds, coulomb_3d_max_tether_angle,
    coulomb_on_plane_holds,
};
use rayon::prelude::*;

use super::terrain::Terrain;

/// Steps of the outward scan over the half-turn (5° each).
const ANGLE_SCAN_STEPS: u32 = 36;

/// Each row's controllable tether angles under one [`Controllability`] test: the interval
/// `[−neg, pos]` around the up-slope direction that the test accepts without a break, found
/// by a scan in 5° steps and bisection to the test's boundary.
///
/// The test is asked once per distinct row slope (rounded to `slope_step_rad` when that is
/// positive, so an expensive test is asked a few hundred times rather than once per row or
/// cell). The interval assumption — if the rover is controllable with its tether at θ it is
/// at every angle between θ and straight up-slope — holds for Eq. 4.41 by its closed form and
/// is checked for the quasi-static test against per-angle queries in the tests.
#[derive(Debug, Clone)]
pub struct AngleLimits {
    /// `(neg, pos)` per row, radians in `[0, π]`; `(−1, −1)` where not even θ = 0 is controllable.
    rows: Vec<(f64, f64)>,
    /// The per-cell test: Eq. 4.41's general 3-D form in closed form (Coulomb), or the
    /// in-plane limits of the chosen test per local slope (rounded) with the 3-D Coulomb
    /// test as a necessary condition for the tether's normal component.
    cells: CellLimits,
}

/// How [`AngleLimits`] answers for one cell (local slope, tether angle and elevation).
#[derive(Debug, Clone)]
enum CellLimits {
    /// axel-dyn's `coulomb_3d` with friction μ: exact, no table.
    Coulomb { mu: f64 },
    /// The test's in-plane limits per local slope (rounded to `step`), sorted by slope;
    /// and μ for the 3-D Coulomb condition.
    Table {
        mu: f64,
        step: f64,
        slopes: Vec<f64>,
        limits: Vec<(f64, f64)>,
    },
}

impl AngleLimits {
    /// The limits of every row of `terrain` under `test`; the cells answer by the 3-D Coulomb
    /// test with `mu` in closed form when `coulomb` (the test is Eq. 4.41), else by `test`'s
    /// in-plane limits at each local slope (rounded to `slope_step_rad`) and the 3-D Coulomb
    /// test with `mu` for the tether's elevation.
    pub fn new(
        terrain: &Terrain,
        test: &dyn Controllability,
        slope_step_rad: f64,
        coulomb: bool,
        mu: f64,
    ) -> Self {
        let key = |a: f64| {
            if slope_step_rad > 0.0 {
                (a.abs() / slope_step_rad).round() * slope_step_rad
            } else {
                a.abs()
            }
        };
        let mut keys: Vec<f64> = terrain.row_slopes_rad().iter().map(|&a| key(a)).collect();
        keys.sort_by(f64::total_cmp);
        keys.dedup();
        let scan = |alpha: f64| {
            let ok = |theta: f64| test.is_controllable(&CellQuery::facing_tether(alpha, theta));
            if !ok(0.0) {
                return (-1.0, -1.0);
            }
            // Outward from straight up-slope in coarse steps to the first angle the test
            // refuses, then bisection between the last accepted and that one.
            let side = |sign: f64| {
                let step = std::f64::consts::PI / f64::from(ANGLE_SCAN_STEPS);
                let mut lo = 0.0;
                for k in 1..=ANGLE_SCAN_STEPS {
                    let hi = f64::from(k) * step;
                    if !ok(sign * hi) {
                        let mut hi = hi;
                        for _ in 0..40 {
                            let mid = 0.5 * (lo + hi);
                            if ok(sign * mid) { lo = mid } else { hi = mid }
                        }
                        return lo;
                    }
                    lo = hi;
                }
                std::f64::consts::PI
            };
            (side(-1.0), side(1.0))
        };
        let limits: Vec<(f64, f64)> = keys.par_iter().map(|&a| scan(a)).collect();
        let cells = if coulomb {
            CellLimits::Coulomb { mu }
        } else {
            // Every local slope the terrain has, rounded (the step keeps the table to a few
            // hundred entries on a wall; each is a few hundred test queries).
            let step = if slope_step_rad > 0.0 {
                slope_step_rad
            } else {
                1e-4
            };
            // Which multiples of the step occur, marked per row in parallel (a slope is at
            // most π/2: a few thousand keys, where sorting every cell's slope took seconds).
            let planes = terrain.local_planes();
            let n_keys = (std::f64::consts::FRAC_PI_2 / step).ceil() as usize + 2;
            let seen = (0..terrain.height())
                .into_par_iter()
                .fold(
                    || vec![false; n_keys],
                    |mut seen, r| {
                        for c in 0..terrain.width() {
                            let a = planes
                                .slope_rad(c, r)
                                .unwrap_or_else(|| terrain.slope_rad(r).abs());
                            seen[((a / step).round() as usize).min(n_keys - 1)] = true;
                        }
                        seen
                    },
                )
                .reduce(
                    || vec![false; n_keys],
                    |mut a, b| {
                        a.iter_mut().zip(b).for_each(|(x, y)| *x |= y);
                        a
                    },
                );
            let slopes: Vec<f64> = seen
                .iter()
                .enumerate()
                .filter(|&(_, &s)| s)
                .map(|(k, _)| k as f64 * step)
                .collect();
            let limits = slopes.par_iter().map(|&a| scan(a)).collect();
            CellLimits::Table {
                mu,
                step,
                slopes,
                limits,
            }
        };
        let rows = terrain
            .row_slopes_rad()
            .iter()
            .map(|&a| {
                let k = key(a);
                let i = keys.partition_point(|&x| x < k);
                limits[i]
            })
            .collect();
        Self { rows, cells }
    }

    /// Whether the rover holds at a cell of local slope `alpha` (radians, a magnitude) with
    /// its tether at the in-plane angle `theta` from up the local fall line and the
    /// elevation `elevation` off the tangent plane (radians).
    pub fn allows_cell(&self, alpha: f64, theta: f64, elevation: f64) -> bool {
        let t = TetherAtRover {
            slope_rad: alpha,
            tether_angle_rad: theta,
            elevation_rad: elevation,
        };
        match &self.cells {
            CellLimits::Coulomb { mu } => coulomb_3d_holds(*mu, &t),
            CellLimits::Table { mu, .. } => {
                let (neg, pos) = self.table(alpha);
                theta >= -neg && theta <= pos && coulomb_3d_holds(*mu, &t)
            }
        }
    }

    /// [`AngleLimits::allows_cell`] for a tether lying on the ground (ε = 0), from the local
    /// slope `alpha` with its sine and cosine and the angle `theta` with its sine and cosine
    /// (the reachable-set grid has them from vectors: no trigonometry on the Coulomb test).
    pub fn allows_cell_on_ground(
        &self,
        alpha: f64,
        alpha_sin_cos: [f64; 2],
        theta: f64,
        theta_sin_cos: [f64; 2],
    ) -> bool {
        match &self.cells {
            CellLimits::Coulomb { mu } => coulomb_on_plane_holds(*mu, alpha_sin_cos, theta_sin_cos),
            CellLimits::Table { mu, .. } => {
                let (neg, pos) = self.table(alpha);
                theta >= -neg
                    && theta <= pos
                    && coulomb_on_plane_holds(*mu, alpha_sin_cos, theta_sin_cos)
            }
        }
    }

    /// The largest controllable |θ| at such a cell toward the side of `theta`, radians
    /// (negative when not even straight up-slope holds): θ_max there.
    pub fn limit_cell(&self, alpha: f64, theta: f64, elevation: f64) -> f64 {
        match &self.cells {
            CellLimits::Coulomb { mu } => coulomb_3d_max_tether_angle(*mu, alpha, elevation),
            CellLimits::Table { mu, .. } => {
                let (neg, pos) = self.table(alpha);
                let lim = if theta < 0.0 { neg } else { pos };
                lim.min(coulomb_3d_max_tether_angle(*mu, alpha, elevation))
            }
        }
    }

    fn table(&self, alpha: f64) -> (f64, f64) {
        match &self.cells {
            CellLimits::Coulomb { .. } => (f64::NAN, f64::NAN),
            CellLimits::Table {
                step,
                slopes,
                limits,
                ..
            } => {
                let k = (alpha.abs() / step).round() * step;
                let i = slopes.partition_point(|&x| x < k).min(slopes.len() - 1);
                // The nearest key (a slope absent from the table: a nearby one's limits).
                let j = if i > 0 && (slopes[i - 1] - k).abs() < (slopes[i] - k).abs() {
                    i - 1
                } else {
                    i
                };
                limits[j]
            }
        }
    }

    /// Whether the tether angle `theta` (radians, as [`Terrain::tether_angle_rad`]) is
    /// controllable on `row`.
    pub fn allows(&self, row: usize, theta: f64) -> bool {
        let (neg, pos) = self.rows[row.min(self.rows.len() - 1)];
        theta >= -neg && theta <= pos
    }

    /// The largest controllable |θ| on `row` toward the side of `theta`, radians (negative
    /// when not even straight up-slope is controllable).
    pub fn limit_toward(&self, row: usize, theta: f64) -> f64 {
        let (neg, pos) = self.rows[row.min(self.rows.len() - 1)];
        if theta < 0.0 { neg } else { pos }
    }
}
