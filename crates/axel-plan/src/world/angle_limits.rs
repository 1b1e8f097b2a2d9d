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
    CellQuery, Controllability, TetherAtRover, coulomb_3d_holds, coulomb_3d_holds_sin_cos,
    coulomb_3d_max_tether_angle, coulomb_on_plane_holds,
};
use rayon::prelude::*;

use super::terrain::Terrain;

/// Steps of the outward scan over the half-turn (5° each).
const ANGLE_SCAN_STEPS: u32 = 36;

/// Spacing of the per-cell table's slope nodes for a test without a closed form, radians
/// (0.25°). Linear between nodes: the error is h²/8·|θ_lim''|, about 1e-3° for the quasi-static
/// limits (checked against direct scans in the tests), below the nearest-key rounding of a
/// 0.05° table and with a fifth of its solver calls.
const CELL_TABLE_STEP_RAD: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// A change of the limits between two neighbouring nodes larger than this (2°) is a jump,
/// not a slope: continuous limits change by |dθ/dα|·0.25°, about 1.25° at the steepest seen.
const JUMP_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;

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
    /// The test's in-plane limits at the multiples `k·step` of the slope around the local
    /// slopes the terrain has (`None` elsewhere), linear between them; and μ for the 3-D
    /// Coulomb condition.
    Table {
        mu: f64,
        step: f64,
        limits: Vec<Option<(f64, f64)>>,
    },
}

/// The interval `(neg, pos)` of tether angles `test` accepts at slope `alpha` around straight
/// up-slope, radians: outward from θ = 0 in steps of π / [`ANGLE_SCAN_STEPS`] to the first
/// angle refused, then 30 bisections (to 1e-10 rad); π where no angle is refused, `(−1, −1)`
/// where not even θ = 0 is accepted.
fn scan_limits(test: &dyn Controllability, alpha: f64) -> (f64, f64) {
    let ok = |theta: f64| test.is_controllable(&CellQuery::facing_tether(alpha, theta));
    if !ok(0.0) {
        return (-1.0, -1.0);
    }
    let side = |sign: f64| {
        let step = std::f64::consts::PI / f64::from(ANGLE_SCAN_STEPS);
        let mut lo = 0.0;
        for k in 1..=ANGLE_SCAN_STEPS {
            let hi = f64::from(k) * step;
            if !ok(sign * hi) {
                let mut hi = hi;
                for _ in 0..30 {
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
        let scan = |alpha: f64| scan_limits(test, alpha);
        let limits: Vec<(f64, f64)> = keys.par_iter().map(|&a| scan(a)).collect();
        let cells = if coulomb {
            CellLimits::Coulomb { mu }
        } else {
            // The table's nodes: multiples of CELL_TABLE_STEP_RAD, the two around every local
            // slope the terrain has, marked per row in parallel (a slope is at most π/2: a
            // few hundred nodes, the limits between them linear).
            let step = CELL_TABLE_STEP_RAD.max(slope_step_rad);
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
                            let k = ((a / step).floor().max(0.0) as usize).min(n_keys - 2);
                            seen[k] = true;
                            seen[k + 1] = true;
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
            let limits: Vec<Option<(f64, f64)>> = seen
                .par_iter()
                .enumerate()
                .map(|(k, &s)| s.then(|| scan(k as f64 * step)))
                .collect();
            CellLimits::Table { mu, step, limits }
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

    /// [`AngleLimits::allows_cell`] from the sines and cosines of the local slope `alpha`, of
    /// the angle `theta` and of the elevation (the reachable-set grid has them from vectors:
    /// no trigonometry on the Coulomb test); a tether lying on the ground (`sin ε = 0`) takes
    /// Eq. 4.41's closed form.
    pub fn allows_cell_sin_cos(
        &self,
        alpha: f64,
        alpha_sin_cos: [f64; 2],
        theta: f64,
        theta_sin_cos: [f64; 2],
        elevation_sin_cos: [f64; 2],
    ) -> bool {
        let mu = match &self.cells {
            CellLimits::Coulomb { mu } => *mu,
            CellLimits::Table { mu, .. } => {
                let (neg, pos) = self.table(alpha);
                if !(theta >= -neg && theta <= pos) {
                    return false;
                }
                *mu
            }
        };
        if elevation_sin_cos[0] == 0.0 {
            coulomb_on_plane_holds(mu, alpha_sin_cos, theta_sin_cos)
        } else {
            coulomb_3d_holds_sin_cos(mu, alpha_sin_cos, theta_sin_cos, elevation_sin_cos)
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

    /// The in-plane limits at slope `alpha`: linear between the two table nodes around it;
    /// where either node's rover does not hold even straight up-slope (−1), or the limits
    /// jump between the nodes by more than [`JUMP_RAD`] (the quasi-static limits leap from
    /// about 86° to 126° at 17° of slope for Axel 2 at μ 0.3), the smaller of the two: the
    /// refusal reaches up to a node's width early, the safe side.
    fn table(&self, alpha: f64) -> (f64, f64) {
        match &self.cells {
            CellLimits::Coulomb { .. } => (f64::NAN, f64::NAN),
            CellLimits::Table { step, limits, .. } => {
                let x = alpha.abs() / step;
                let k = (x.floor().max(0.0) as usize).min(limits.len() - 2);
                let t = (x - k as f64).clamp(0.0, 1.0);
                // A slope the terrain does not have (asked by a caller off the grid): the
                // nearest node on either side that was built.
                let node = |i: usize| {
                    limits[i]
                        .or_else(|| limits[..i].iter().rev().flatten().next().copied())
                        .or_else(|| limits[i..].iter().flatten().next().copied())
                        .unwrap_or((-1.0, -1.0))
                };
                let (a, b) = (node(k), node(k + 1));
                let side = |u: f64, v: f64| {
                    if u < 0.0 || v < 0.0 || (u - v).abs() > JUMP_RAD {
                        u.min(v)
                    } else {
                        u + t * (v - u)
                    }
                };
                (side(a.0, b.0), side(a.1, b.1))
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

#[cfg(test)]
mod tests {
    use axel_dyn::{Posture, QuasiStaticControllability};
    use axel_terrain::Dem;

    use super::{CELL_TABLE_STEP_RAD, JUMP_RAD, scan_limits};
    use crate::{ControllabilityChoice, PlanParams, Planner};

    /// The quasi-static per-cell limits, linear between table nodes 0.25° apart, against the
    /// test's own boundary searched at each cell's exact local slope: within 0.05° where the
    /// limits are continuous (a cell's angle at 100 m is 0.6°), and never more permissive
    /// across a jump of the limits or where a node's rover does not hold at all.
    #[test]
    fn quasi_static_cell_limits_follow_the_exact_scan_between_nodes() {
        // A bowl: local slopes from 0 to about 25° (the jump of the limits at 17° inside),
        // every one of them different.
        let dem = Dem::from_fn(41, 41, 1.0, 1.0, |x, y| {
            let (u, v) = (x - 20.0, y - 20.0);
            0.012 * (u * u + v * v)
        })
        .unwrap();
        let mu = 0.3;
        let params = PlanParams {
            controllability: ControllabilityChoice::QuasiStatic { mu },
            ..PlanParams::default()
        };
        let planner = Planner::new(&dem, params.clone()).unwrap();
        let limits = planner.angle_limits();
        let mut rover = params.rover.clone();
        rover.wheel_friction = mu;
        let test = QuasiStaticControllability::new(&rover, Posture::default()).unwrap();
        let planes = planner.terrain().local_planes();
        let (mut worst, mut checked, mut jumps) = (0.0f64, 0, 0);
        let step = CELL_TABLE_STEP_RAD;
        // The table's node k as built (a scan at the slope k·step).
        let node = |k: usize| match &limits.cells {
            super::CellLimits::Table { limits, .. } => {
                limits[k].expect("a node around a slope the terrain has")
            }
            super::CellLimits::Coulomb { .. } => unreachable!("a quasi-static planner"),
        };
        for row in (0..41).step_by(4) {
            for col in (0..41).step_by(4) {
                let Some(alpha) = planes.slope_rad(col, row) else {
                    continue;
                };
                let (neg, pos) = scan_limits(&test, alpha);
                let (tneg, tpos) = limits.table(alpha);
                for (got, want) in [(tneg, neg), (tpos, pos)] {
                    if want < 0.0 {
                        assert!(
                            got < 0.0,
                            "alpha {alpha}: holds by the table, not by the test"
                        );
                        continue;
                    }
                    if got < 0.0 {
                        // A node's width early: the next node does not hold.
                        let next = node((alpha / step).floor() as usize + 1);
                        assert!(next.0 < 0.0, "alpha {alpha}: refused by the table only");
                        continue;
                    }
                    // The two nodes around α, as the table holds them (each a scan at its
                    // node's slope).
                    let k = (alpha / step).floor() as usize;
                    let (lo, hi) = (node(k), node(k + 1));
                    let jump = (lo.0 - hi.0).abs().max((lo.1 - hi.1).abs()) > JUMP_RAD;
                    if jump {
                        // Across a jump of the limits: the smaller node, never more permissive.
                        assert!(
                            got <= want + 1e-9,
                            "alpha {alpha}: {got} above {want} at a jump"
                        );
                        jumps += 1;
                        continue;
                    }
                    worst = worst.max((got - want).abs());
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 100 && jumps > 0,
            "{checked} smooth, {jumps} at a jump"
        );
        // The 0.05° nearest-node table this replaced erred by up to 0.025°·|dθ/dα|, about
        // 0.1° where the limits are steep (|dθ/dα| ≈ 5 near the jump at 17°): half of that.
        assert!(
            worst < 0.05f64.to_radians(),
            "worst {} deg",
            worst.to_degrees()
        );
    }
}
