//! Each row's controllable tether angles under one controllability test (§4.5.5): built once
//! per terrain and test, read by the reachable-set grids and the sleeve search's filters.
//!
//! Entry points: [`AngleLimits::new`], [`AngleLimits::allows`], [`AngleLimits::limit_toward`].
//!
//! The test is asked per distinct row slope in parallel (rayon); each answer depends only on
//! its slope, so the limits are the same for any number of threads.
//!
//! May touch: [`super::terrain`] (the row slopes), axel-dyn (`Controllability`, `CellQuery`).

use axel_dyn::{CellQuery, Controllability};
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
}

impl AngleLimits {
    /// The limits of every row of `terrain` under `test`.
    pub fn new(terrain: &Terrain, test: &dyn Controllability, slope_step_rad: f64) -> Self {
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
        let limits: Vec<(f64, f64)> = keys
            .par_iter()
            .map(|&alpha| {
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
            })
            .collect();
        let rows = terrain
            .row_slopes_rad()
            .iter()
            .map(|&a| {
                let k = key(a);
                let i = keys.partition_point(|&x| x < k);
                limits[i]
            })
            .collect();
        Self { rows }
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
