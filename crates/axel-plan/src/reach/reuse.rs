//! Reuse of a planner's last chosen reachable-set grid: a later grid of the same planner (a
//! replan's sleeve, the next sleeve or leg) takes each cell's tether from it where the cell
//! hangs from the same anchor point, and computes only the rest.
//!
//! In [`super::ReachGrid::new`] a cell's tether from its most immediate anchor — the 3-D
//! length from that anchor, θ, ε, the local slope and whether the rover holds there — is a
//! function of the cell, of the anchor's point and of whether the anchor is a₀ itself
//! (docking), given the planner's terrain and angle limits. So where the old grid's cell hangs
//! from a tree node at the same point (compared exactly: obstacle corners and a₀ are the
//! BTM's own vertices), that part is the answer; the whole tether's length from a₀ and the
//! FITS and FREE flags are then computed from the new tree, as they would be. Elsewhere (the
//! new obstacle's shadow, another corridor) the cell is computed. The grid is therefore the
//! same with or without a memo: `tests` check it array by array.
//!
//! The memo holds the last grid that a plan chose ([`ReachMemo::store`]) and the last grid each
//! thread built, whatever became of its sleeve ([`ReachMemo::store_recent`]: the next sleeve
//! a leg tries shares most of its anchors); it belongs to a planner and its parameters (a
//! planner with other parameters starts an empty one).
//!
//! May touch: [`super::grid`] (the grid's cells, read only).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::thread::ThreadId;

use super::grid::{CONTROLLABLE, CellTether, ReachGrid};

/// The last chosen reachable-set grid of a planner (see the module doc).
#[derive(Debug, Default)]
pub struct ReachMemo {
    last: Mutex<Option<Arc<ReachGrid>>>,
    /// The last grid each thread built.
    recent: Mutex<HashMap<ThreadId, Arc<ReachGrid>>>,
}

impl ReachMemo {
    /// The grids to reuse: this thread's last, then the last a plan chose (when another).
    pub(crate) fn get(&self) -> Vec<Arc<ReachGrid>> {
        let mut out: Vec<Arc<ReachGrid>> = Vec::with_capacity(2);
        if let Some(g) = self
            .recent
            .lock()
            .ok()
            .and_then(|m| m.get(&std::thread::current().id()).cloned())
        {
            out.push(g);
        }
        if let Some(g) = self.last.lock().ok().and_then(|g| g.clone())
            && !out.iter().any(|o| Arc::ptr_eq(o, &g))
        {
            out.push(g);
        }
        out
    }

    /// Forgets the grids kept.
    pub(crate) fn clear(&self) {
        if let Ok(mut g) = self.last.lock() {
            *g = None;
        }
        if let Ok(mut m) = self.recent.lock() {
            m.clear();
        }
    }

    /// Keeps `grid` as the last this thread built (any grid of the planner: the tethers it
    /// lends do not depend on the cells a replan's obstacles took).
    pub(crate) fn store_recent(&self, grid: Arc<ReachGrid>) {
        if let Ok(mut m) = self.recent.lock() {
            m.insert(std::thread::current().id(), grid);
        }
    }

    /// Keeps `grid` (a plan's chosen sleeve's, with no cells taken by a replan's obstacles).
    pub(crate) fn store(&self, grid: Arc<ReachGrid>) {
        if let Ok(mut g) = self.last.lock() {
            *g = Some(grid);
        }
    }
}

/// The tether `old` holds for DEM cell (col, row) when the cell hangs there from a tree node at
/// `node_point` that is a₀ or not as `is_anchor` says.
pub(crate) fn reused_tether(
    old: &ReachGrid,
    (col, row): (usize, usize),
    node_point: [f64; 2],
    is_anchor: bool,
) -> Option<CellTether> {
    let i = old.index(col, row)?;
    let c = old.at(i)?;
    if (c.node == 0) != is_anchor || old.map.node(c.node).point != node_point {
        return None;
    }
    Some(CellTether {
        from_node_m: c.from_node_m,
        theta_rad: c.angle,
        elevation_rad: c.elevation,
        alpha_rad: c.alpha,
        holds: old.flags[i] & CONTROLLABLE != 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllabilityChoice, PlanParams, Planner};
    use axel_terrain::Dem;
    use proptest::prelude::*;

    /// Every array of the grid, bit for bit (NaN outside the sleeve compares by its bits).
    fn same_grid(a: &ReachGrid, b: &ReachGrid) -> std::result::Result<(), String> {
        let bits = |g: &ReachGrid| {
            g.cells
                .iter()
                .map(|c| {
                    (
                        c.node,
                        c.tether_m.to_bits(),
                        c.angle.to_bits(),
                        c.elevation.to_bits(),
                        c.alpha.to_bits(),
                        c.from_node_m.to_bits(),
                    )
                })
                .collect::<Vec<_>>()
        };
        let checks = [
            ("window", a.window() == b.window()),
            ("slot", a.slot == b.slot),
            ("cells", bits(a) == bits(b)),
            ("flags", a.flags == b.flags),
            ("dock", a.dock == b.dock),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some((what, _)) => Err(format!("{what} differs")),
            None => Ok(()),
        }
    }

    /// A grid built lending the cells of another sleeve's grid (or another anchor's) is the
    /// grid built from nothing, array by array, on random box fields over a wall whose steep
    /// face meets a gentler apron (a concave break: tethers span through the air there, the
    /// 3-D test's other branch), for several μ. The test counts the cells actually lent and
    /// needs many: a reuse that lent nothing would pass vacuously.
    #[test]
    fn a_grid_lent_cells_is_the_grid_built_from_nothing() {
        use proptest::test_runner::{Config, TestRunner};
        const CASES: u32 = 24;
        let strategy = (
            proptest::collection::vec((10.0f64..100.0, 15.0f64..100.0, 3.0f64..12.0), 1..7),
            0.3f64..0.9,
            20.0f64..100.0,
        );
        let lent = std::cell::Cell::new((0usize, 0usize)); // (grids compared, cells lent)
        // A runner, unlike `proptest!`, knows no source file unless told: without it the
        // cases saved in proptest-regressions/ would never be read back (nor new ones saved).
        let config = Config {
            cases: CASES,
            source_file: Some(file!()),
            ..Config::default()
        };
        TestRunner::new(config)
            .run(&strategy, |(boxes, mu, gx)| {
                let (steep, gentle) = (35f64.to_radians().tan(), 15f64.to_radians().tan());
                let dem = Dem::from_fn(110, 120, 1.0, 1.0, |x, y| {
                    let up = boxes
                        .iter()
                        .any(|&(bx, by, s)| x >= bx && x <= bx + s && y >= by && y <= by + s);
                    let ground = if y < 50.0 {
                        -y * steep
                    } else {
                        -50.0 * steep - (y - 50.0) * gentle
                    };
                    ground + if up { 2.0 } else { 0.0 }
                })
                .unwrap();
                let params = PlanParams {
                    controllability: ControllabilityChoice::Coulomb { mu },
                    ..PlanParams::default()
                };
                let planner = Planner::new(&dem, params).unwrap();
                let goal = [gx.round(), 115.0];
                let sets: Vec<_> = [[55.0, 3.0], [30.0, 5.0]]
                    .iter()
                    .filter_map(|&a| planner.sleeves(a, goal, 4).ok())
                    .collect();
                let mut grids: Vec<(usize, usize, ReachGrid)> = Vec::new();
                for (s, set) in sets.iter().enumerate() {
                    for k in 0..set.sleeves.len() {
                        grids.push((s, k, planner.reach_grid(set, k).unwrap()));
                    }
                }
                for (s, k, fresh) in &grids {
                    for (s_old, k_old, old) in &grids {
                        if (s, k) == (s_old, k_old) {
                            continue;
                        }
                        let (set, sleeve) = (&sets[*s], &sets[*s].sleeves[*k]);
                        let lent_grid = ReachGrid::new(
                            &set.btm,
                            sleeve,
                            planner.terrain(),
                            planner.angle_limits(),
                            planner.params().tether_length_m,
                            planner.params().docking_m(planner.terrain().cell_m()),
                            // Two lenders, as a planner's memo gives (this thread's last
                            // grid, the last chosen): the first that can lends.
                            &[old, &grids[grids.len() - 1].2],
                        )
                        .unwrap();
                        let r = same_grid(&lent_grid, fresh);
                        prop_assert!(
                            r.is_ok(),
                            "{r:?}: sleeve {k} of set {s} lent {k_old} of {s_old}"
                        );
                        let cells = (0..fresh.flags.len())
                            .filter(|&i| {
                                fresh.at(i).is_some_and(|c| {
                                    let point = fresh.map.node(c.node).point;
                                    reused_tether(old, fresh.cell(i), point, c.node == 0).is_some()
                                })
                            })
                            .count();
                        let (g, c) = lent.get();
                        lent.set((g + 1, c + cells));
                    }
                }
                Ok(())
            })
            .unwrap();
        let (grids, cells) = lent.get();
        assert!(grids >= CASES as usize, "only {grids} grids compared");
        // Sleeves of one anchor share the cells above the first obstacle they part at.
        assert!(
            cells >= grids * 100,
            "{cells} cells lent over {grids} grids"
        );
        eprintln!("{grids} grids compared, {cells} cells lent");
    }
}
