//! Speed of the planner (issue 8) on the thesis's §4.7 case: anchor (550, 1100), goal
//! (500, 4700) on the embedded 1 km × 12 km synthetic wall, μ = 0.3 (Eq. 4.41).
//!
//! Targets: the whole default job end to end (generate → planes → detect → BTM → sleeves →
//! reachable sets → plan) ≤ 2 s; the reachable-set grid of one sleeve over the 1 km × 3.6 km
//! band ≤ 0.3 s. The peer, in the same run: a funnel run per cell (the approach the
//! shortest-path map replaces), timed on a sample of the sleeve's cells, checked to agree with
//! the grid on every sampled cell, and scaled to the grid's cell count. The per-stage
//! breakdown of one plan is printed. Beside them: the planner for another μ built anew
//! against derived from the first (`Planner::with_params`, what a μ sweep does). Run:
//! `cargo bench --bench planner`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::hint::black_box;
use std::time::Instant;

use axel_plan::{ControllabilityChoice, PlanParams, Planner};
use axel_terrain::{WallParams, synthetic_wall};
use criterion::{Criterion, criterion_group, criterion_main};

const ANCHOR: [f64; 2] = [550.0, 1100.0];
const GOAL: [f64; 2] = [500.0, 4700.0];

fn whole_job() -> axel_plan::Plan {
    let dem = synthetic_wall(&WallParams::default()).expect("wall");
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    planner.plan(ANCHOR, GOAL).expect("plan")
}

fn bench(c: &mut Criterion) {
    // Per-stage breakdown of one run.
    let t = Instant::now();
    let dem = synthetic_wall(&WallParams::default()).expect("wall");
    let t_wall = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let t_setup = t.elapsed().as_secs_f64();
    let plan = planner.plan(ANCHOR, GOAL).expect("plan");
    let s = plan.timings;
    println!(
        "stages (one run): wall {t_wall:.3} s, planes+detection+outlines+angle table {t_setup:.3} s, region+BTM {:.3} s, sleeves+SHP {:.3} s, reachable sets+walk {:.3} s ({} sleeve(s)), paths+waypoints {:.3} s, plan total {:.3} s",
        s.region_s, s.sleeves_s, s.reach_s, plan.sleeves_considered, s.paths_s, s.total_s
    );

    let mut g = c.benchmark_group("planner");
    g.sample_size(10);
    g.bench_function("whole_default_job", |b| b.iter(|| black_box(whole_job())));

    let set = planner.sleeves(ANCHOR, GOAL, 1).expect("sleeves");
    let grid = planner.reach_grid(&set, 0).expect("grid");
    let cells = grid.cells_in_sleeve();
    g.bench_function("reach_grid_one_sleeve", |b| {
        b.iter(|| black_box(planner.reach_grid(&set, 0).expect("grid")));
    });
    // A μ sweep's planners: each built anew from the DEM (the peer), or derived from the
    // first one sharing its terrain and obstacles (`with_params`, what `axel.sweep` does).
    let other_mu = PlanParams {
        controllability: ControllabilityChoice::Coulomb { mu: 0.4 },
        ..PlanParams::default()
    };
    g.bench_function("planner_for_another_mu_built_anew", |b| {
        b.iter(|| black_box(Planner::new(&dem, other_mu.clone()).expect("planner")));
    });
    g.bench_function("planner_for_another_mu_derived", |b| {
        b.iter(|| black_box(planner.with_params(other_mu.clone()).expect("planner")));
    });
    g.finish();

    // The peer: one funnel run per cell, on a sample of cells spread over the sleeve.
    let sleeve = &set.sleeves[0];
    let [c0, r0, cols, rows] = grid.window();
    let tri_pts = |t: u32| {
        let tri = set.btm.triangles()[t as usize];
        tri.map(|v| set.btm.points()[v as usize])
    };
    let inside = |t: [[f64; 2]; 3], p: [f64; 2]| {
        let o = |a: [f64; 2], b: [f64; 2]| {
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        o(t[0], t[1]) >= 0.0 && o(t[1], t[2]) >= 0.0 && o(t[2], t[0]) >= 0.0
    };
    let mut sample = Vec::new();
    let stride = (cols * rows / 20_000).max(1) * 7 + 3;
    let mut k = 0usize;
    while sample.len() < 2000 && k < cols * rows {
        let (col, row) = (c0 + k % cols, r0 + k / cols);
        if grid.immediate_anchor(col, row).is_some() {
            let p = [col as f64, row as f64];
            if let Some(i) = sleeve.triangles.iter().position(|&t| inside(tri_pts(t), p)) {
                sample.push((col, row, p, i));
            }
        }
        k += stride;
    }
    let t = Instant::now();
    let mut disagree = 0usize;
    for &(col, row, p, i) in &sample {
        let shp = set
            .btm
            .shp_through(&sleeve.triangles[..=i], ANCHOR, p)
            .expect("funnel");
        let last = shp.path[shp.path.len() - 2];
        let got = grid.immediate_anchor(col, row).expect("in sleeve");
        if (last[0] - got[0]).hypot(last[1] - got[1]) > 1e-9 {
            disagree += 1;
        }
    }
    let per_cell = t.elapsed().as_secs_f64() / sample.len().max(1) as f64;
    let t = Instant::now();
    let _ = black_box(planner.reach_grid(&set, 0).expect("grid"));
    let ours = t.elapsed().as_secs_f64();
    println!(
        "peer: a funnel run per cell, {} sampled cells, {:.2} us per cell -> {:.1} s for the sleeve's {cells} cells; the shortest-path map grid {ours:.3} s ({:.0}x); {disagree} sampled cells disagree",
        sample.len(),
        per_cell * 1e6,
        per_cell * cells as f64,
        per_cell * cells as f64 / ours
    );
    assert_eq!(
        disagree, 0,
        "the grid disagrees with the funnel run per cell"
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
