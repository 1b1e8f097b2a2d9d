//! Speed of missions (issue 22) on the embedded synthetic wall (1 km × 12 km, μ = 0.3),
//! anchor (550, 1100): 5 targets on one rappel (target ≤ 2 s), 8 targets (≤ 10 s), a campaign
//! of 20 targets from two candidate anchors (≤ 60 s) — each beside planning every target alone
//! (`Planner::plan`, anchor to target) in the same run. The planner (planes, detection) is
//! built once, outside the timings; each mission's figures are printed once. Run:
//! `cargo bench --bench mission`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::hint::black_box;
use std::time::Instant;

use axel_plan::{CampaignParams, MissionParams, PlanParams, Planner};
use axel_terrain::{WallParams, synthetic_wall};
use criterion::{Criterion, criterion_group, criterion_main};

const ANCHOR: [f64; 2] = [550.0, 1100.0];
/// The README's five targets, then three more for eight.
const EIGHT: [[f64; 2]; 8] = [
    [544.0, 1397.0],
    [600.0, 1250.0],
    [500.0, 1500.0],
    [560.0, 1650.0],
    [620.0, 1450.0],
    [580.0, 1550.0],
    [480.0, 1350.0],
    [640.0, 1600.0],
];

/// Twenty targets on a 5 × 4 grid over x 460–660, y 1250–1850 (seeded offsets of ±15 m).
fn twenty() -> Vec<[f64; 2]> {
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut out = Vec::new();
    for j in 0..4 {
        for i in 0..5 {
            out.push([
                460.0 + 50.0 * f64::from(i) + 30.0 * next(),
                1250.0 + 200.0 * f64::from(j) + 30.0 * next(),
            ]);
        }
    }
    out
}

/// Each target planned on its own (the peer), from nothing kept by an earlier iteration.
fn alone(planner: &Planner, targets: &[[f64; 2]]) -> usize {
    planner.clear_memo();
    targets
        .iter()
        .filter(|&&t| planner.plan(ANCHOR, t).is_ok())
        .count()
}

fn bench(c: &mut Criterion) {
    let dem = synthetic_wall(&WallParams::default()).expect("wall");
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let params = MissionParams::default();
    for n in [5, 8] {
        planner.clear_memo();
        let t = Instant::now();
        let m = planner
            .mission(ANCHOR, &EIGHT[..n], &params)
            .expect("mission");
        println!(
            "{n} targets: {} visited, order {:?}, {:.1} m, {:.2} h, {} states, {} legs asked, {:.2} s",
            m.totals.visited,
            m.order,
            m.totals.length_m,
            m.totals.time_s / 3600.0,
            m.search.states,
            m.search.legs_planned,
            t.elapsed().as_secs_f64()
        );
    }
    let targets = twenty();
    let anchors = [ANCHOR, [450.0, 1100.0]];
    let t = Instant::now();
    let camp = planner
        .campaign(&anchors, &targets, &CampaignParams::default())
        .expect("campaign");
    println!(
        "campaign of 20: {} rappel(s) {:?}, {} unreachable, {} missions, {:.2} s",
        camp.rappels.len(),
        camp.rappels
            .iter()
            .map(|r| (r.anchor_index, r.targets.len()))
            .collect::<Vec<_>>(),
        camp.unreachable.len(),
        camp.missions_planned,
        t.elapsed().as_secs_f64()
    );

    let mut g = c.benchmark_group("mission");
    g.sample_size(10);
    for n in [5, 8] {
        g.bench_function(format!("mission_{n}_targets"), |b| {
            b.iter(|| {
                planner.clear_memo();
                black_box(
                    planner
                        .mission(ANCHOR, &EIGHT[..n], &params)
                        .expect("mission"),
                )
            });
        });
        g.bench_function(format!("alone_{n}_targets"), |b| {
            b.iter(|| black_box(alone(&planner, &EIGHT[..n])));
        });
    }
    g.bench_function("campaign_20_targets", |b| {
        b.iter(|| {
            planner.clear_memo();
            black_box(
                planner
                    .campaign(&anchors, &targets, &CampaignParams::default())
                    .expect("campaign"),
            )
        });
    });
    g.bench_function("alone_20_targets", |b| {
        b.iter(|| black_box(alone(&planner, &targets)));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
