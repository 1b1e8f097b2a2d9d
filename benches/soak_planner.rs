//! The planner's soak (issue 27): many plans on random anchor/goal pairs of the embedded
//! crater wall and of two walls no test was tuned on (a 30° plane strewn with random boxes,
//! and the same under a 10° cross slope), each planned on one thread and on two. Asserts: no
//! panic, every result (the plan without its timings, or the error's message) identical on 1
//! and 2 threads, and resident memory flat on each wall (the least-squares growth of RSS over
//! its plans after their first tenth, extrapolated over all of them, under 10 % of the RSS
//! then: a leak of one plan's ~100 kB of output per plan would grow RSS by 1 GB over 10,000
//! plans).
//! Prints a JSON summary; exits non-zero when a requirement fails.
//!
//! Run: `cargo bench --bench soak_planner` (10,000 plans; `AXEL_SOAK_PLANS=N` for another
//! count, `AXEL_SOAK_SEED` for other pairs).

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a soak prints its progress and summary"
)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use axel_plan::{PlanParams, Planner};
use axel_terrain::{Dem, WallParams, synthetic_wall};

/// SplitMix64: the pairs are reproducible from the seed.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A wall to soak on, and where its anchors and goals are drawn (DEM frame, metres).
struct Wall {
    name: &'static str,
    dem: Dem,
    anchor_y_m: (f64, f64),
    goal_below_m: (f64, f64),
    margin_m: f64,
}

/// A 300 m × 600 m plane falling at 30° down the rows, tilted by `cross_deg` across them,
/// with 40 boxes of 2–10 m sides and 1–4 m heights at random places.
fn boxes_wall(rng: &mut Rng, cross_deg: f64) -> Dem {
    let boxes: Vec<[f64; 5]> = (0..40)
        .map(|_| {
            let (x, y) = (rng.range(10.0, 290.0), rng.range(60.0, 590.0));
            let (a, b) = (rng.range(1.0, 5.0), rng.range(1.0, 5.0));
            [x, y, a, b, rng.range(1.0, 4.0)]
        })
        .collect();
    let (down, across) = (30f64.to_radians().tan(), cross_deg.to_radians().tan());
    Dem::from_fn(300, 600, 1.0, 1.0, move |x, y| {
        let lift: f64 = boxes
            .iter()
            .filter(|b| (x - b[0]).abs() <= b[2] && (y - b[1]).abs() <= b[3])
            .map(|b| b[4])
            .fold(0.0, f64::max);
        -y * down + x * across + lift
    })
    .expect("box wall")
}

/// Resident set size of this process \[KiB\] (Linux `/proc/self/statm`).
fn rss_kib() -> f64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: f64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .unwrap_or(f64::NAN);
    pages * 4.0
}

/// The least-squares slope of `ys` against `xs`.
fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// One plan's outcome as comparable text — the plan's JSON without its timings, or the
/// error's message — and the error's kind; `None` for a panic.
fn outcome(planner: &Planner, anchor: [f64; 2], goal: [f64; 2]) -> Option<(String, &'static str)> {
    catch_unwind(AssertUnwindSafe(|| match planner.plan(anchor, goal) {
        Ok(plan) => {
            let mut v = serde_json::to_value(&plan).expect("a plan serialises");
            if let Some(m) = v.as_object_mut() {
                m.remove("timings");
            }
            (format!("ok {v}"), "planned")
        }
        Err(e) => (format!("error {e}"), e.kind()),
    }))
    .ok()
}

fn main() {
    let total: usize = std::env::var("AXEL_SOAK_PLANS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let seed: u64 = std::env::var("AXEL_SOAK_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(27);
    let mut rng = Rng(seed);
    let walls = [
        Wall {
            name: "embedded crater wall",
            dem: synthetic_wall(&WallParams::default()).expect("wall"),
            anchor_y_m: (900.0, 1400.0),
            goal_below_m: (50.0, 1500.0),
            margin_m: 30.0,
        },
        Wall {
            name: "random boxes on a 30° plane",
            dem: boxes_wall(&mut rng, 0.0),
            anchor_y_m: (5.0, 100.0),
            goal_below_m: (30.0, 480.0),
            margin_m: 5.0,
        },
        Wall {
            name: "random boxes on a 30° plane, 10° cross slope",
            dem: boxes_wall(&mut rng, 10.0),
            anchor_y_m: (5.0, 100.0),
            goal_below_m: (30.0, 480.0),
            margin_m: 5.0,
        },
    ];
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let started = Instant::now();
    let (mut done, mut panics, mut mismatches, mut planned) = (0usize, 0usize, 0usize, 0usize);
    // RSS sampled about 200 times over the run.
    let every = (total / 200).max(1);
    let mut flat = true;
    let mut per_wall = Vec::new();
    for (w, wall) in walls.iter().enumerate() {
        let planner = Planner::new(&wall.dem, PlanParams::default()).expect("planner");
        let n = total / walls.len() + usize::from(w < total % walls.len());
        let (width, length) = (
            wall.dem.width() as f64 * wall.dem.cell_x_m(),
            wall.dem.height() as f64 * wall.dem.cell_y_m(),
        );
        let mut kinds: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
        let (mut at, mut rss) = (Vec::new(), Vec::new());
        for _ in 0..n {
            let m = wall.margin_m;
            let anchor = [
                rng.range(m, width - m),
                rng.range(wall.anchor_y_m.0, wall.anchor_y_m.1),
            ];
            let below = rng.range(wall.goal_below_m.0, wall.goal_below_m.1);
            let goal = [rng.range(m, width - m), (anchor[1] + below).min(length - m)];
            let a = one.install(|| outcome(&planner, anchor, goal));
            let b = two.install(|| outcome(&planner, anchor, goal));
            if let (Some(a), Some(b)) = (&a, &b) {
                if a.0 != b.0 {
                    mismatches += 1;
                    eprintln!("1 vs 2 threads differ: {} {anchor:?} → {goal:?}", wall.name);
                }
                *kinds.entry(a.1).or_default() += 1;
            } else {
                panics += 1;
                eprintln!("panic: {} {anchor:?} → {goal:?}", wall.name);
            }
            done += 1;
            if done % every == 0 {
                at.push(done as f64);
                rss.push(rss_kib());
            }
            if done % 500 == 0 {
                eprintln!(
                    "{done}/{total} plans, {:.0} s, RSS {:.0} MiB",
                    started.elapsed().as_secs_f64(),
                    rss_kib() / 1024.0
                );
            }
        }
        planned += kinds.get("planned").copied().unwrap_or(0);
        // This wall's RSS after its first tenth (warm caches); its least-squares growth
        // extrapolated over the wall's plans.
        let skip = at.len() / 10;
        let (xs, ys) = (&at[skip..], &rss[skip..]);
        let kib_per_plan = if xs.len() >= 3 { slope(xs, ys) } else { 0.0 };
        let warm_kib = ys.first().copied().unwrap_or(f64::NAN);
        let wall_flat = kib_per_plan * n as f64 <= 0.1 * warm_kib;
        flat &= wall_flat;
        per_wall.push(serde_json::json!({
            "wall": wall.name,
            "pairs": n,
            "outcomes": kinds,
            "rss_warm_mib": warm_kib / 1024.0,
            "rss_max_mib": ys.iter().copied().fold(0.0, f64::max) / 1024.0,
            "rss_slope_kib_per_1000_plans": kib_per_plan * 1000.0,
            "rss_flat": wall_flat,
        }));
    }
    let summary = serde_json::json!({
        "plans": done,
        "seed": seed,
        "walls": per_wall,
        "planned": planned,
        "panics": panics,
        "one_vs_two_threads_differ": mismatches,
        "rss_flat": flat,
        "seconds": started.elapsed().as_secs_f64(),
    });
    println!("{}", serde_json::to_string_pretty(&summary).expect("json"));
    if panics > 0 || mismatches > 0 || !flat {
        std::process::exit(1);
    }
}
