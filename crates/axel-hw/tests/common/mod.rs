//! What the axel-hw integration tests share: a real planner plan on the synthetic crater
//! wall, the first metres of a plan to follow, and checks on a run's reports and telemetry.

use axel_hw::executor::PlanInput;

/// The planner's plan on the embedded wall's generator at the size of the CLI's sleeves test
/// (200 m × 1600 m, seed 1) from (110, 1100) to (30, 1300): a descent ≈ 20° off the fall
/// line.
pub fn crater_wall_plan() -> axel_plan::Plan {
    let params = axel_terrain::WallParams {
        width_m: 200.0,
        length_m: 1600.0,
        seed: 1,
        ..axel_terrain::WallParams::default()
    };
    let dem = axel_terrain::synthetic_wall(&params).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    planner.plan([110.0, 1100.0], [30.0, 1300.0]).unwrap()
}

/// The first `metres` of `full`'s polyline, the last waypoint cut at that length (with the
/// tension the plan predicts at the waypoint it cuts towards).
pub fn first_metres(full: &PlanInput, metres: f64) -> PlanInput {
    let mut waypoints = Vec::new();
    let (mut prev, mut run) = ([0.0, 0.0], 0.0);
    for w in &full.waypoints {
        let p = w.p_in_slope_m;
        let step = (p[0] - prev[0]).hypot(p[1] - prev[1]);
        let mut keep = w.clone();
        if run + step >= metres {
            let f = (metres - run) / step;
            keep.p_in_slope_m = [
                prev[0] + f * (p[0] - prev[0]),
                prev[1] + f * (p[1] - prev[1]),
            ];
            waypoints.push(keep);
            break;
        }
        if step > 0.0 {
            waypoints.push(keep);
        }
        run += step;
        prev = p;
    }
    PlanInput {
        waypoints,
        speed_m_s: full.speed_m_s,
        first_index: full.first_index,
    }
}

/// Whether two anchor points (thesis frame, relative to a₀) are the same, to rounding.
pub fn same_anchor(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
}

/// The largest change of the plant's tension from one cycle to the next \[N\], and when
/// \[s\].
pub fn largest_tension_step(tel: &[axel_hw::sim::rover::Telemetry]) -> (f64, f64) {
    tel.windows(2)
        .map(|p| ((p[1].tension_true_n - p[0].tension_true_n).abs(), p[1].t))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}
