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

// --- Near-duplicates (corridor.rs) ---------------------------------------------------------
// A 60 m × 100 m region, anchor (30, 2), goal (30, 98), a block B = [18, 40] × [40, 60] across
// the way and a pebble P = [12, 13] × [49.5, 50.5] 5 m left of it. The classes, shortest first:
// right of B (corners (40, 40), (40, 60): 2·√(10² + 38²) + 20 = 98.59 m); left of B between
// B and P (corners (18, 40), (18, 60): 2·√(12² + 38²) + 20 = 99.70 m), which lies 22 m from
// the first (every point of its edge x = 18 is 22 m from the other's x = 40); left of P
// (corners (12, 49.5), (12, 50.5): 2·√(18² + 47.5²) + 1 = 102.59 m), which lies only about
// 6 m from the one between B and P (P's corners to B's edge): a near-duplicate at 10 m.

use axel_plan::{Corridors, Region, RegionOptions, SleeveSearchOptions};

type Pt = [f64; 2];

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Pt> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// Distance from `p` to the segment a–b, exactly.
fn to_segment(p: Pt, a: Pt, b: Pt) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Brute-force Hausdorff distance of two polylines: every point of each sampled every 1 mm
/// (and at the vertices), its exact distance to the other; the largest. Exact to 0.5 mm.
fn hausdorff_brute(a: &[Pt], b: &[Pt]) -> f64 {
    let directed = |a: &[Pt], b: &[Pt]| {
        let to_b = |p: Pt| {
            b.windows(2)
                .map(|s| to_segment(p, s[0], s[1]))
                .fold(f64::INFINITY, f64::min)
        };
        let mut worst = to_b(a[0]);
        for s in a.windows(2) {
            let n = ((s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]) / 1e-3).ceil() as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                worst = worst.max(to_b([
                    s[0][0] + t * (s[1][0] - s[0][0]),
                    s[0][1] + t * (s[1][1] - s[0][1]),
                ]));
            }
        }
        worst
    };
    directed(a, b).max(directed(b, a))
}

#[test]
fn near_duplicate_corridors_are_skipped_and_the_rest_are_distinct() {
    let region = Region::new(
        &rect(0.0, 0.0, 60.0, 100.0),
        vec![rect(18.0, 40.0, 40.0, 60.0), rect(12.0, 49.5, 13.0, 50.5)],
        RegionOptions::default(),
    )
    .unwrap();
    let btm = region.triangulate().unwrap();
    let (a, g) = ([30.0, 2.0], [30.0, 98.0]);
    let opts = SleeveSearchOptions {
        corridors: true,
        ..SleeveSearchOptions::default()
    };
    let (min_m, step_m) = (10.0, 0.05);
    let mut corridors = Corridors::new(btm.sleeves_with(a, g, opts).unwrap(), &btm, min_m, step_m);
    let mut got = Vec::new();
    while let Some(c) = corridors.next_corridor().unwrap() {
        got.push(c);
    }
    let status = corridors.status();
    assert!(status.exhausted, "{status:?}");

    // The three classes above: the first two kept, the third skipped.
    let length = |p: &[Pt]| -> f64 {
        p.windows(2)
            .map(|s| (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]))
            .sum()
    };
    let right = 2.0 * 10f64.hypot(38.0) + 20.0;
    let between = 2.0 * 12f64.hypot(38.0) + 20.0;
    let left_of_p = 2.0 * 18f64.hypot(47.5) + 1.0;
    assert!(
        (got[0].shp.length_m - right).abs() < 1e-9,
        "{}",
        got[0].shp.length_m
    );
    assert!(
        (got[1].shp.length_m - between).abs() < 1e-9,
        "{}",
        got[1].shp.length_m
    );
    assert_eq!(got[0].distinctness_m, None);
    let d1 = got[1].distinctness_m.expect("the second's distinctness");
    assert!((d1 - 22.0).abs() <= step_m / 2.0 + 1e-9, "{d1}");
    assert!(
        got.iter()
            .all(|c| (c.shp.length_m - left_of_p).abs() > 1e-6),
        "the class left of the pebble is a near-duplicate"
    );

    // Every corridor as the spec says, against the whole listing with brute-force distances:
    // in best-first order, a sleeve is kept when its SHP lies at least `min_m` from every kept
    // one's, else counted and skipped.
    let listing: Vec<Vec<Pt>> = btm
        .sleeves_with(a, g, opts)
        .unwrap()
        .map(|s| s.shp(&btm).unwrap().path)
        .collect();
    let mut kept: Vec<(Vec<Pt>, Option<f64>)> = Vec::new();
    let mut skipped = 0;
    for path in listing {
        let d = kept
            .iter()
            .map(|(k, _)| hausdorff_brute(&path, k))
            .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))));
        // Near the threshold the sampled distance may fall either side: no such case here.
        assert!(d.is_none_or(|d| (d - min_m).abs() > step_m), "{d:?}");
        if d.is_some_and(|d| d < min_m) {
            skipped += 1;
        } else {
            kept.push((path, d));
        }
    }
    assert!(skipped >= 1, "the field holds a near-duplicate");
    assert_eq!(status.near_duplicates, skipped, "skip count");
    assert_eq!(got.len(), kept.len());
    for (c, (path, d)) in got.iter().zip(&kept) {
        assert_eq!(&c.shp.path, path);
        assert!((c.shp.length_m - length(path)).abs() < 1e-9);
        match (c.distinctness_m, d) {
            (None, None) => {}
            (Some(x), Some(y)) => {
                assert!(x >= min_m, "distinctness {x} below {min_m}");
                assert!(
                    (x - y).abs() <= step_m / 2.0 + 1e-6,
                    "{x} vs brute force {y}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
}
