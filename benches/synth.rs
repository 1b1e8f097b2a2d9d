//! Generation speed of the embedded crater wall: the whole thesis strip (1 km × 12 km at 1 m =
//! 12M points, Shackleton's north wall stand-in) from its default parameters.
//!
//! Target (issue 2, §4): ≤ 1 s on the project's 2-core machine.
//! Run: `cargo bench --bench synth`.

use std::hint::black_box;

use axel_terrain::{WallParams, synthetic_wall};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let params = WallParams::default();
    let mut g = c.benchmark_group("synth");
    g.sample_size(10);
    g.bench_function("shackleton_wall_12M", |b| {
        b.iter(|| black_box(synthetic_wall(black_box(&params)).expect("default parameters")));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
