//! Corridors on the boulder field (issue "Corridors and the tether on real terrain"): 300 small
//! snagging boulders, the shortest corridors cannot be driven, the feasible one wraps a far
//! block (crates/axel-plan/tests/common/boulder_field.rs). Target: the plan in ≤ 2 s.
//!
//! Side by side in the same run, the peer is today's enumeration: every homotopy class best
//! first (`SleeveSearchOptions::default()`, no corridors, no filters) — counted, up to a cap,
//! until it reaches the plan's SHP length; each of those sleeves the old loop would have had
//! to examine. Printed: the plan's time, the sleeves it examined and what the search pruned.
//! Run: `cargo bench --bench corridors`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

#[path = "../crates/axel-plan/tests/common/boulder_field.rs"]
mod boulder_field;

use std::hint::black_box;
use std::time::Instant;

use axel_plan::{PlanParams, Planner, traced_region};
use boulder_field::{ANCHOR, GOAL, dem};
use criterion::{Criterion, criterion_group, criterion_main};

/// How many sleeves the peer may enumerate before it is stopped.
const PEER_CAP: usize = 20_000;

fn bench(c: &mut Criterion) {
    let dem = dem();
    let t = Instant::now();
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let t_setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let plan = planner.plan(ANCHOR, GOAL).expect("plan");
    let t_plan = t.elapsed().as_secs_f64();
    let search = plan.search.expect("search counts");
    println!(
        "boulder field: setup (planes, detection, holes) {t_setup:.3} s, plan {t_plan:.3} s; \
         {} corridor(s) examined, SHP {:.1} m; search: {} expansions, pruned {} dominated, \
         {} through directions the rover cannot hold, {} ending where the goal cannot be held, \
         {} near-duplicates",
        plan.sleeves_considered,
        plan.shp_length_m,
        search.expansions,
        search.dominated,
        search.filtered,
        search.goal_unreachable,
        search.near_duplicates
    );
    // The peer: every homotopy class, best first, up to the plan's SHP length.
    let region = traced_region(
        planner.terrain(),
        planner.tether_holes(),
        ANCHOR,
        GOAL,
        planner.params().outline_tolerance_m,
        0.0,
    )
    .expect("region");
    let btm = region.triangulate().expect("btm");
    let t = Instant::now();
    let mut shorter = 0usize;
    let mut all = btm.sleeves(ANCHOR, GOAL).expect("search");
    for s in all.by_ref() {
        if s.shp_length_m >= plan.shp_length_m - 1e-6 || shorter >= PEER_CAP {
            break;
        }
        shorter += 1;
    }
    let t_peer = t.elapsed().as_secs_f64();
    println!(
        "peer (every homotopy class, best first): {shorter}{} sleeves shorter than the plan's \
         in {t_peer:.3} s ({} expansions{})",
        if shorter >= PEER_CAP {
            "+ (capped)"
        } else {
            ""
        },
        all.status().expansions,
        if all.status().capped {
            ", expansion cap hit"
        } else {
            ""
        }
    );
    let mut g = c.benchmark_group("corridors");
    g.sample_size(10);
    g.bench_function("plan_boulder_field", |b| {
        b.iter(|| {
            // From nothing: the grid a previous iteration chose would lend all its cells.
            planner.clear_memo();
            black_box(planner.plan(ANCHOR, GOAL).expect("plan"))
        });
    });
    g.bench_function("setup_and_plan_boulder_field", |b| {
        b.iter(|| {
            let p = Planner::new(&dem, PlanParams::default()).expect("planner");
            black_box(p.plan(ANCHOR, GOAL).expect("plan"))
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
