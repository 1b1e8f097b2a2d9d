//! The executor against the plan's own predictions: the simulated plant set up as a real
//! planner plan has it at one of its waypoints (the plan's rover under lunar gravity, the
//! slope of that waypoint's row, a₀ where the plan has it, the tether the plan has there:
//! `executor::plant_setup`), then a stretch of the plan followed with the plan's predicted
//! tension as the set-point. Checked: the plant, hanging at rest, carries the tension the
//! closed form of the plan's statics gives (the weight's component along the heading,
//! m g sin α cos θ, for a tether lying on the plane) — the plant's dynamics are an
//! independent model of the same physics — and, driving, the measured tension stays within
//! the tension loop's band of the prediction.

use axel_hw::config::RoverConfig;
use axel_hw::executor::{PlanInput, WaypointReport, execute, plant_setup};
use axel_hw::sim::rover::{SimOptions, SimRover};

/// The first `metres` of `full`'s polyline, the last waypoint cut at that length (with the
/// tension the plan predicts at the waypoint it cuts towards).
fn first_metres(full: &PlanInput, metres: f64) -> PlanInput {
    let mut waypoints = Vec::new();
    let (mut prev, mut run) = ([0.0, 0.0], 0.0);
    for w in &full.waypoints {
        let p = w.p_in_slope_m;
        let step = (p[0] - prev[0]).hypot(p[1] - prev[1]);
        let mut keep = *w;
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
    }
}

/// The first descent waypoint whose tether from a₀ is at least `l` long.
fn start_with_tether(plan: &axel_plan::Plan, l: f64) -> usize {
    plan.descent
        .iter()
        .position(|w| w.tether_length_m >= l)
        .expect("a waypoint that far down")
}

/// The tension loop's band around a prediction `t` \[N\]: ±15 % (the band the loop keeps
/// while driving down a slope on the plant it was tuned on, the other executor tests'), but
/// at least ±2 N (the load cell's 0.03 N noise is far below; what is left at a few newtons is
/// the rover–tether mode the wheels' steps excite, ≈ 1 N on the tuned plant).
fn loop_band_n(t: f64) -> f64 {
    (0.15 * t).max(2.0)
}

/// Sets the plant up as `plan` has it at its descent waypoint `start`, checks it hangs there
/// as the plan's statics say, follows the next `metres` and returns the reports.
fn follow(plan: &axel_plan::Plan, start: usize, metres: f64, seed: u64) -> Vec<WaypointReport> {
    let rover = axel_plan::PlanParams::default().rover;
    let w0 = &plan.descent[start];
    let setup = plant_setup(plan, start, &rover).unwrap();
    let input = first_metres(&PlanInput::from_plan_at(plan, start, 0.1).unwrap(), metres);
    let mut cfg = RoverConfig::axel2();
    cfg.tension.setpoint_n = input.waypoints[0].tension_n;
    let opts = SimOptions {
        seed,
        drive_speed: 0.0,
        plant: Some(setup),
        ..SimOptions::default()
    };
    let mut r = SimRover::new(cfg, opts).unwrap();
    let o = r.world.plant.output();
    // The tether out: the plan's (a₀ to the rover, 3-D) less the arm (the plant's tether ends
    // at the arm's tip, the arm pointing at the anchor), stretched by T l / EA (≤ 2 mm here);
    // within 1 cm (the plan's f32 heights, its row planes lifted as one).
    let want = w0.tether_length_m - rover.caster_length;
    assert!(
        (o.spool.0 - want).abs() < 0.01,
        "tether out {} m vs the plan's {} m less the arm",
        o.spool.0,
        w0.tether_length_m
    );
    // At rest (settled 2 s, then the drives enabled holding still), the tension is the
    // weight's component along the heading: m g sin α cos θ (θ the plan's tether angle).
    let closed = rover.weight()
        * w0.slope_deg.abs().to_radians().sin()
        * w0.tether_angle_deg.to_radians().cos();
    let predicted = w0.tension_n.unwrap();
    assert!(
        (predicted - closed).abs() < 1e-6 * closed,
        "the plan's statics: {predicted} N vs {closed} N"
    );
    // The plant's settle leaves a residual of its rover–tether mode and the tip's contact;
    // 1 % of the tension (the wheels' viscous damping decays it by e^-several in 2 s).
    assert!(
        (o.tension - closed).abs() < 0.01 * closed,
        "hanging: {} N vs m g sin α cos θ = {closed} N",
        o.tension
    );
    let reports = execute(&mut r, &input, 60.0).unwrap();
    assert_eq!(reports.len(), input.waypoints.len(), "{reports:?}");
    assert!(
        r.master.supervisor.tripped().is_none(),
        "{:?}",
        r.master.events()
    );
    for w in &reports {
        assert!(w.reached, "{w:?}");
        assert!(
            (w.measured_n - w.predicted_n).abs() <= loop_band_n(w.predicted_n),
            "{w:?}"
        );
        assert!(w.max_error_n <= loop_band_n(w.predicted_n), "{w:?}");
    }
    reports
}

#[test]
fn a_plan_on_a_plane_is_followed_at_its_predicted_tension() {
    // `axel plan`'s descent on a plain 30° plane, 55 m down the rows and 10 m across; the
    // plant set up where the tether is 10 m long, 2 m of the plan followed. On one plane the
    // plan and the plant agree but for the loop: the prediction is m g sin 30° cos θ with
    // lunar g (≈ 36 N), against the ≈ 222 N the plant hung at under Earth's.
    let t = 30f64.to_radians().tan();
    let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    let plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
    let start = start_with_tether(&plan, 10.0);
    let reports = follow(&plan, start, 2.0, 21);
    eprintln!("{reports:#?}");
}
