//! Speed of the multiple-model Axel dynamics (thesis §4.2): single-core PDP steps per second
//! for the full model with the tether taut on a 30° slope, against MuJoCo on the same scenario.
//!
//! Measured: `pdp_evaluate` (one evaluation of the multiple-model system: M, B, G, tether,
//! no-slip multipliers Eq. 4.13, Coulomb test, slip-state choice), `rk4_step` (one
//! integrator step = 4 evaluations + event check) and `semi_implicit_euler_step` (1 evaluation).
//! Since issue 10 an evaluation also carries the per-wheel roll balance, the tether spring
//! `k = EA / l_t` and the spool drum. Target (issue 4): ≥ 1,000,000 PDP evaluations/s; the
//! summary lines give medians of 5 repetitions.
//! The MuJoCo peer (benches/peers/mujoco_step.py via `common::peer_python`) runs in the same invocation and
//! the ratio is printed. Run: `cargo bench --bench dynamics`.

#![allow(
    clippy::print_stdout,
    reason = "a benchmark prints its side-by-side figures"
)]

mod common;

use std::hint::black_box;
use std::process::Command;
use std::time::Instant;

use axel_dyn::{Integrator, Rover, Scenario, Simulator};
use criterion::{Criterion, criterion_group, criterion_main};

/// The settled tethered Axel 1 on a 30° slope (RK4).
fn settled() -> Simulator {
    settled_with(Integrator::Rk4)
}

/// The settled tethered Axel 1 on a 30° slope with the given integrator.
fn settled_with(integrator: Integrator) -> Simulator {
    let rover = Rover::axel1();
    let mut sc = Scenario::tethered_slope(&rover, 30_f64.to_radians(), 5.0);
    sc.integrator = integrator;
    let mut sim = Simulator::new(&rover, &sc, 1e-3).expect("valid preset scenario");
    for _ in 0..5000 {
        sim.step();
    }
    assert!(sim.evaluate(sim.state()).tension > 0.0, "tether taut");
    sim
}

/// Median over 5 repetitions of the rate of `f` over `n` calls \[1/s\].
fn rate(n: u32, mut f: impl FnMut()) -> f64 {
    let mut rates: Vec<f64> = (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..n {
                f();
            }
            f64::from(n) / t0.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[2]
}

/// Runs the MuJoCo peer and returns its steps per second, or why it was skipped.
fn mujoco_rate(rover: &Rover) -> Result<f64, String> {
    let json = serde_json::to_value(rover).map_err(|e| e.to_string())?;
    let out = Command::new(common::peer_python())
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/benches/peers/mujoco_step.py"
        ))
        .arg(json.to_string())
        .arg("30")
        .output()
        .map_err(|e| format!("{}: {e}", common::peer_python().display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(text.trim()).map_err(|e| {
        format!(
            "peer output {text:?}: {e}; stderr {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })?;
    if let Some(r) = v.get("steps_per_s").and_then(serde_json::Value::as_f64) {
        println!("mujoco peer: {v}");
        Ok(r)
    } else {
        Err(v.to_string())
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dynamics");
    let sim = settled();
    let state = *sim.state();
    g.bench_function("pdp_evaluate_taut_30deg", |b| {
        b.iter(|| black_box(sim.evaluate(black_box(&state))));
    });
    let mut stepper = settled();
    g.bench_function("rk4_step_taut_30deg", |b| {
        b.iter(|| black_box(stepper.step()));
    });
    let mut euler = settled_with(Integrator::SemiImplicitEuler);
    g.bench_function("semi_implicit_euler_step_taut_30deg", |b| {
        b.iter(|| black_box(euler.step()));
    });
    g.finish();

    // Summary figures and the MuJoCo ratio, printed in the same run.
    let eval_rate = rate(1_000_000, || {
        black_box(sim.evaluate(black_box(&state)));
    });
    let mut s2 = settled();
    let step_rate = rate(200_000, || {
        black_box(s2.step());
    });
    let mut s3 = settled_with(Integrator::SemiImplicitEuler);
    let euler_rate = rate(500_000, || {
        black_box(s3.step());
    });
    println!("axel PDP evaluations/s (taut, 30°): {eval_rate:.0}  (target >= 1,000,000)");
    println!("axel RK4 steps/s (4 evaluations each): {step_rate:.0}");
    println!("axel semi-implicit Euler steps/s (1 evaluation each): {euler_rate:.0}");
    match mujoco_rate(&Rover::axel1()) {
        Ok(mj) => println!(
            "mujoco mj_step/s: {mj:.0}; ratio axel PDP evaluation / mj_step = {:.1}x, \
             axel RK4 step / mj_step = {:.1}x, axel Euler step / mj_step = {:.1}x",
            eval_rate / mj,
            step_rate / mj,
            euler_rate / mj
        ),
        Err(why) => println!("mujoco peer skipped: {why}"),
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
