//! Corridors on the boulder field (tests/common/boulder_field.rs): the shortest corridors cannot
//! be driven (the goal's tether angle on the 45° face exceeds Eq. 4.41's limit), and the plan
//! found wraps the far block. The timing target is the `corridors` bench's, not a test's.

mod common;

use axel_plan::{ControllabilityChoice, PlanParams, Planner};
use common::boulder_field::{ANCHOR, BLOCK, GOAL, dem};

#[test]
fn the_feasible_corridor_wraps_the_far_block() {
    let planner = Planner::new(
        &dem(),
        PlanParams {
            controllability: ControllabilityChoice::Coulomb { mu: 0.3 },
            ..PlanParams::default()
        },
    )
    .unwrap();
    let holes = planner.tether_holes().counts();
    assert!(holes.snagging_positive >= 250, "{holes:?}");
    let plan = planner.plan(ANCHOR, GOAL).expect("a plan");
    let search = plan.search.expect("the search's counts");
    // The shorter corridors end with a tether the rover cannot hold at the goal: the search
    // drops them before the planner sees them.
    assert!(search.goal_unreachable >= 1, "{search:?}");
    let shortest = planner.sleeves(ANCHOR, GOAL, 1).unwrap();
    assert!(
        shortest.shps[0].length_m < plan.shp_length_m - 10.0,
        "the shortest corridor ({} m) is not the plan's ({} m)",
        shortest.shps[0].length_m,
        plan.shp_length_m
    );
    // The plan's tether wraps the block (an anchor on the block's obstacle).
    let centre = (
        (0.5 * (BLOCK[0] + BLOCK[1])) as usize,
        (0.5 * (BLOCK[2] + BLOCK[3])) as usize,
    );
    let block = planner
        .obstacles()
        .label(centre.0, centre.1)
        .filter(|&l| l != 0);
    assert!(block.is_some(), "the block is an obstacle");
    assert!(
        plan.intermediate_anchors
            .iter()
            .any(|a| a.obstacle_id == block),
        "anchors {:?}",
        plan.intermediate_anchors
            .iter()
            .map(|a| a.point)
            .collect::<Vec<_>>()
    );
}
