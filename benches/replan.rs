//! Speed of a replan (issue 9) on the embedded wall's §4.7 case (anchor (550, 1100), goal
//! (500, 4700), μ = 0.3): the rover a third of the way down its descent has seen one new
//! 10 m rock on the rest of its path.
//!
//! Target: the replan ≤ 50 ms (issue 26). Side by side in the same run: the same replan
//! without the plan's reachable-set grid to reuse (every cell computed), `Planner::replan`
//! with the BTM and grid the plan's call kept (Python's `axel.replan`), the same replan with
//! the BTM rebuilt (the region and its triangulation from the obstacle map, as a fresh plan
//! makes them), a whole plan from scratch (nothing reused), and the BTM alone both ways (the
//! local insertion against the full triangulation of the region with the rock). The machine's
//! load average is printed before and after (the figures are only comparable within one run).
//! The same rover's case (a replan with the planner in memory, what the plan kept) on the
//! issue's 600 m × 1200 m synthetic wall (anchor (300, 100), goal (300, 1100), the rock found
//! the same way), beside a whole plan from the same planner (the grid the last plan chose
//! lent), as `benches/py_replan.py` times it from Python.
//! Run: `cargo bench --bench replan`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::hint::black_box;

use axel_plan::{Plan, PlanParams, Planner, Region, RegionOptions, Replan};
use axel_terrain::{WallParams, synthetic_wall};
use criterion::{Criterion, criterion_group, criterion_main};

const ANCHOR: [f64; 2] = [550.0, 1100.0];
const GOAL: [f64; 2] = [500.0, 4700.0];
const SMALL_ANCHOR: [f64; 2] = [300.0, 100.0];
const SMALL_GOAL: [f64; 2] = [300.0, 1100.0];

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg").unwrap_or_else(|_| "unknown".into())
}

fn square(c: [f64; 2], s: f64) -> Vec<[f64; 2]> {
    let h = s / 2.0;
    vec![
        [c[0] - h, c[1] - h],
        [c[0] + h, c[1] - h],
        [c[0] + h, c[1] + h],
        [c[0] - h, c[1] + h],
    ]
}

/// The rover a third of the way down `plan`'s descent and the first 10 m rock on the rest of
/// its path that the BTM takes locally (one that touches a detected obstacle would be merged
/// by a rebuild instead), with that replan.
fn rover_case(
    planner: &Planner,
    btm: &axel_plan::Btm,
    plan: &Plan,
) -> ([f64; 2], Vec<[f64; 2]>, Replan) {
    let n = plan.descent.len();
    let at = plan.descent[n / 3].point;
    let (rock, first) = (n / 3 + 10..n - 10)
        .step_by(7)
        .find_map(|k| {
            let rock = square(plan.descent[k].point, 10.0);
            let r = planner
                .replan_in(btm, plan, at, std::slice::from_ref(&rock))
                .ok()?;
            r.btm_update.local.then_some((rock, r))
        })
        .expect("a rock on the path that the BTM takes locally");
    (at, rock, first)
}

/// The smaller wall: `Planner::replan` with what the plan kept, beside a whole plan
/// from the same planner.
fn small_wall(c: &mut Criterion) {
    let dem = synthetic_wall(&WallParams {
        width_m: 600.0,
        length_m: 1200.0,
        ..WallParams::default()
    })
    .expect("wall");
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let plan = planner.plan(SMALL_ANCHOR, SMALL_GOAL).expect("plan");
    let btm = planner.region_btm(SMALL_ANCHOR, SMALL_GOAL).expect("btm");
    let (at, rock, first) = rover_case(&planner, &btm, &plan);
    println!(
        "600 m x 1200 m wall: rover at ({:.1}, {:.1}); rock at ({:.1}, {:.1}); mode {}; sleeves considered {}; replan {:.3} s (update {:.4} s, sleeves {:.3} s)",
        at[0],
        at[1],
        rock[0][0] + 5.0,
        rock[0][1] + 5.0,
        first.mode.as_str(),
        first.plan.sleeves_considered,
        first.timings.total_s,
        first.timings.update_s,
        first.timings.sleeves_s,
    );
    let holes = vec![rock];
    planner.plan(SMALL_ANCHOR, SMALL_GOAL).expect("plan");
    let mut g = c.benchmark_group("replan_600x1200");
    g.sample_size(10);
    g.bench_function("planner_replan_with_what_the_plan_kept", |b| {
        b.iter(|| black_box(planner.replan(&plan, at, &holes).expect("replan")));
    });
    g.bench_function("whole_plan_same_planner", |b| {
        b.iter(|| black_box(planner.plan(SMALL_ANCHOR, SMALL_GOAL).expect("plan")));
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    println!("load average before: {}", loadavg().trim());
    let dem = synthetic_wall(&WallParams::default()).expect("wall");
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let plan = planner.plan(ANCHOR, GOAL).expect("plan");
    let btm = planner.region_btm(ANCHOR, GOAL).expect("btm");
    let (at, rock, first) = rover_case(&planner, &btm, &plan);
    println!(
        "rover at ({:.1}, {:.1}); rock at ({:.1}, {:.1}); mode {}; BTM {} triangles, {} removed, {} made, {} flips; sleeves considered {}; replan {:.3} s (update {:.4} s, sleeves {:.3} s)",
        at[0],
        at[1],
        rock[0][0] + 5.0,
        rock[0][1] + 5.0,
        first.mode.as_str(),
        first.btm_update.triangles,
        first.btm_update.insertion.triangles_removed,
        first.btm_update.insertion.triangles_added,
        first.btm_update.insertion.flips,
        first.plan.sleeves_considered,
        first.timings.total_s,
        first.timings.update_s,
        first.timings.sleeves_s,
    );
    let holes = vec![rock.clone()];
    // The region's rings, read back from the BTM, for the full triangulation.
    let (mut outer, mut rings) = (Vec::new(), vec![Vec::new(); btm.hole_count()]);
    for (v, p) in btm.points().iter().enumerate() {
        match btm.vertex_hole(v as u32) {
            None => outer.push(*p),
            Some(k) => rings[k].push(*p),
        }
    }
    rings.push(rock.clone());

    let mut g = c.benchmark_group("replan");
    g.sample_size(10);
    g.bench_function("replan_local_btm_update", |b| {
        b.iter(|| black_box(planner.replan_in(&btm, &plan, at, &holes).expect("replan")));
    });
    // The same replan with nothing kept from the plan: every cell of the new sleeve's
    // reachable-set grid computed (the plan's grid, which the replans above reuse where no
    // cell can differ, forgotten each time and then restored).
    g.bench_function("replan_local_no_grid_reuse", |b| {
        b.iter(|| {
            planner.clear_memo();
            black_box(planner.replan_in(&btm, &plan, at, &holes).expect("replan"))
        });
    });
    planner.plan(ANCHOR, GOAL).expect("plan");
    // `Planner::replan` (what Python's `axel.replan(planner, plan, …)` calls): the BTM and the
    // grid the plan's call kept.
    g.bench_function("planner_replan_with_what_the_plan_kept", |b| {
        b.iter(|| black_box(planner.replan(&plan, at, &holes).expect("replan")));
    });
    g.bench_function("replan_btm_rebuilt", |b| {
        b.iter(|| {
            let rebuilt = planner.region_btm(plan.anchor, plan.goal).expect("btm");
            black_box(
                planner
                    .replan_in(&rebuilt, &plan, at, &holes)
                    .expect("replan"),
            )
        });
    });
    g.bench_function("whole_plan_from_scratch", |b| {
        b.iter(|| {
            planner.clear_memo();
            black_box(planner.plan(ANCHOR, GOAL).expect("plan"))
        });
    });
    g.bench_function("btm_insert_one_hole", |b| {
        b.iter(|| {
            let mut t = btm.clone();
            black_box(t.insert_holes(&[(None, rock.clone())]).expect("insert"))
        });
    });
    g.bench_function("btm_clone_only", |b| b.iter(|| black_box(btm.clone())));
    g.bench_function("btm_full_triangulation_with_the_hole", |b| {
        b.iter(|| {
            black_box(
                Region::new(&outer, rings.clone(), RegionOptions::default())
                    .expect("region")
                    .triangulate()
                    .expect("btm"),
            )
        });
    });
    g.finish();
    small_wall(c);
    println!("load average after: {}", loadavg().trim());
}

criterion_group!(benches, bench);
criterion_main!(benches);
