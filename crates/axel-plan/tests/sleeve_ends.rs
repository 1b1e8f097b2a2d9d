//! The cells of a sleeve's two ends, wherever in its cell an end lies: the reachable-set grid
//! holds the anchor's cell and the goal's, each tied to the taut tether's last vertex before
//! that end (the anchor itself for the anchor's; the SHP's last corner for the goal's), so a
//! goal off its cell's centre — on a cell corner, as whole-metre map coordinates are on a
//! corner-registered grid — is planned like the goal at that cell's centre.
//!
//! Truth here is the SHP (axel-geom's funnel, computed apart from the grid) and the terrain's
//! own cell lookup; the planner's verdicts for the centre and the corner of one cell are
//! compared with each other, not with counts the code printed.

mod common;

use axel_geom::Pt;
use axel_geom::geom::{dist, orient};
use axel_plan::{Failure, PlanParams, Planner};
use common::boulder_field;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::sync::OnceLock;

/// The boulder field's planner (built once: 240 k cells).
fn planner() -> &'static Planner {
    static PLANNER: OnceLock<Planner> = OnceLock::new();
    PLANNER.get_or_init(|| Planner::new(&boulder_field::dem(), PlanParams::default()).unwrap())
}

/// Goals on the field's 45° face and its 15° part, between the boulders.
const GOALS: [[f64; 2]; 4] = [
    boulder_field::GOAL,
    [120.0, 420.0],
    [250.0, 200.0],
    [60.0, 560.0],
];

/// Checks the grid of each of the first three sleeves from `anchor` to `goal` at the cells of
/// both ends: each is in the grid, tied to the taut tether's last vertex before the cell's
/// centre — a fresh funnel run ([`axel_geom::Btm::shp_through`]) through the sleeve's triangles
/// up to the first holding that centre — or, where no triangle of the sleeve holds it, to the
/// last vertex before the end itself (the anchor; the SHP's last corner). Returns how many
/// (sleeve, end) pairs had their cell's centre outside the sleeve.
fn check_ends(planner: &Planner, anchor: Pt, goal: Pt) -> Result<usize, TestCaseError> {
    let terrain = planner.terrain();
    let set = planner.sleeves(anchor, goal, 3).unwrap();
    prop_assert!(!set.sleeves.is_empty());
    let mut outside = 0;
    for (k, (sleeve, shp)) in set.sleeves.iter().zip(&set.shps).enumerate() {
        let grid = planner.reach_grid(&set, k).unwrap();
        let goal_last = shp.path[shp.path.len() - 2];
        for (end, last_at_end) in [(anchor, anchor), (goal, goal_last)] {
            let (c, r) = terrain.cell_of(end).unwrap();
            let [ox, oy] = terrain.origin_m();
            let [cx, cy] = terrain.cell_m();
            let centre = [ox + c as f64 * cx, oy + r as f64 * cy];
            let holder = sleeve.triangles.iter().position(|&t| {
                let [a, b, p] = set.btm.tri_pts(t);
                let o = [
                    orient(a, b, centre),
                    orient(b, p, centre),
                    orient(p, a, centre),
                ];
                o.iter().all(|&s| s >= 0) || o.iter().all(|&s| s <= 0)
            });
            let want = if let Some(i) = holder {
                let to_centre = set
                    .btm
                    .shp_through(&sleeve.triangles[..=i], anchor, centre)
                    .unwrap();
                to_centre.path[to_centre.path.len() - 2]
            } else {
                outside += 1;
                last_at_end
            };
            let got = grid.immediate_anchor(c, r);
            prop_assert!(
                got.is_some_and(|g| dist(g, want) < 1e-9),
                "sleeve {}: cell {:?} of the end {:?} (centre {} the sleeve): {:?}, not {:?}",
                k,
                (c, r),
                end,
                if holder.is_some() { "in" } else { "outside" },
                got,
                want
            );
        }
    }
    Ok(outside)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// The grids hold their ends' cells (an end anywhere in its cell, its corners included).
    #[test]
    fn each_grid_holds_its_ends_cells(
        which in 0..GOALS.len(),
        // The goal's and the anchor's offsets from their cells' centres, in cells; the
        // corners (±0.5) drawn on purpose as often as the rest.
        goal_off in prop_oneof![
            Just([0.5, 0.5]), Just([-0.5, 0.5]), Just([0.5, -0.5]), Just([-0.5, -0.5]),
            [-0.5f64..=0.5, -0.5f64..=0.5],
        ],
        anchor_off in [-0.5f64..=0.5, -0.5f64..=0.5],
    ) {
        let g = GOALS[which];
        let a = boulder_field::ANCHOR;
        check_ends(
            planner(),
            [a[0] + anchor_off[0], a[1] + anchor_off[1]],
            [g[0] + goal_off[0], g[1] + goal_off[1]],
        )?;
    }
}

/// The case the property is for, seen at least once: a goal on a cell corner whose cell's
/// centre no triangle of the sleeve holds (before, its cell was left out of the grid and every
/// sleeve failed "the goal's cell is an obstacle or has no data").
#[test]
fn a_corner_goal_whose_cells_centre_is_outside_the_sleeve() {
    let outside = check_ends(planner(), boulder_field::ANCHOR, [250.5, 200.5]).unwrap();
    assert!(
        outside >= 1,
        "every end cell's centre was inside its sleeve"
    );
}

/// A goal on each corner of a cell plans as the goal at the cell's centre does: a round trip
/// (the four corners and the centre are within 0.71 m of each other, far less than any
/// sleeve's margin on the field's 15° part, where friction alone holds the rover), and no
/// sleeve is rejected for the goal's cell.
#[test]
fn a_goal_on_a_cell_corner_plans_as_at_the_centre() {
    let planner = planner();
    let centre = [250.0, 200.0];
    let at_centre = planner.plan(boulder_field::ANCHOR, centre).unwrap();
    for (dx, dy) in [(0.5, 0.5), (-0.5, 0.5), (0.5, -0.5), (-0.5, -0.5)] {
        let goal = [centre[0] + dx, centre[1] + dy];
        let plan = planner
            .plan(boulder_field::ANCHOR, goal)
            .unwrap_or_else(|e| panic!("goal {goal:?}: {e}"));
        for v in &plan.rejected {
            assert!(
                !matches!(v.failure, Failure::GoalBlocked),
                "goal {goal:?}: sleeve {} rejected for the goal's cell",
                v.rank
            );
        }
        assert!(
            (plan.shp_length_m - at_centre.shp_length_m).abs() <= 1.0,
            "goal {goal:?}: SHP {} m against {} m at the centre",
            plan.shp_length_m,
            at_centre.shp_length_m
        );
    }
}
