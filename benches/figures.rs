//! Speed of the main job's pictures (issue 26): on the thesis's §4.7 plan (anchor (550, 1100),
//! goal (500, 4700) on the embedded wall), `profile.png`, `plan.png` (its base — hillshade,
//! obstacles, tether holes — made per run, as `scene_png` does), the map's base alone
//! (`PlanFigureBase::new`, made beside planning in the main job), and every picture and the
//! report written as the main job writes them (`write_plan_figures` with the base made
//! beforehand). Compare a change with criterion's baselines: `cargo bench --bench figures --
//! --save-baseline before` on the old tree, then `-- --baseline before` on the new.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

use std::hint::black_box;

use axel_plan::io::{plan_scene_named, profile_png, scene_png};
use axel_plan::{PlanFigureBase, PlanParams, Planner, write_plan_figures};
use axel_terrain::{WallParams, synthetic_wall};
use criterion::{Criterion, criterion_group, criterion_main};

const ANCHOR: [f64; 2] = [550.0, 1100.0];
const GOAL: [f64; 2] = [500.0, 4700.0];
const SOURCE: &str = "synthetic crater wall (seed 0)";

fn bench(c: &mut Criterion) {
    let dem = synthetic_wall(&WallParams::default()).expect("wall");
    let planner = Planner::new(&dem, PlanParams::default()).expect("planner");
    let plan = planner.plan(ANCHOR, GOAL).expect("plan");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let scene = plan_scene_named(&planner, SOURCE);

    let mut g = c.benchmark_group("figures");
    g.sample_size(20);
    g.bench_function("profile_png", |b| {
        b.iter(|| black_box(profile_png(&plan, SOURCE).expect("profile.png")));
    });
    g.bench_function("plan_png_with_its_base", |b| {
        b.iter(|| black_box(scene_png(&scene, &plan, None).expect("plan.png")));
    });
    g.bench_function("plan_base", |b| {
        b.iter(|| black_box(PlanFigureBase::new(&planner, ANCHOR, GOAL, None).expect("base")));
    });
    g.bench_function("main_job_pictures_and_report", |b| {
        b.iter_batched(
            || PlanFigureBase::new(&planner, ANCHOR, GOAL, None).expect("base"),
            |base| {
                black_box(
                    write_plan_figures(
                        dir.path(),
                        &planner,
                        &plan,
                        SOURCE,
                        None,
                        Some(serde_json::json!({})),
                        Some(base),
                    )
                    .expect("the pictures"),
                )
            },
            criterion::BatchSize::LargeInput,
        );
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
