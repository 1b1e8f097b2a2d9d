//! The executor and the plant against the plan's own predictions: the simulated plant set up
//! as a real planner plan has it at one of its waypoints (the plan's rover under lunar
//! gravity, the slope of that waypoint's row, a₀ where the plan has it, the tether the plan
//! has there: `executor::plant_setup`). Checked: the plant, hanging at rest, carries the
//! tension the closed form of the plan's statics gives (the weight's component along the
//! heading, m g sin α cos θ, for a tether lying on the plane) — the plant's dynamics are an
//! independent model of the same physics; lowered by its spool alone at a steady rate (no
//! tension loop: the tension is the physics'), it carries the plan's prediction at the
//! plan's waypoints within 1 % on a plane, and on the crater wall within 1 % of the plane's
//! statics plus the plan's rows' bounded difference from the plant's one plane; and,
//! driven by the executor with the prediction as the tension loop's set-point, the measured
//! tension stays within the loop's band of it (that the loop tracks its set-point).

mod common;

use axel_hw::config::RoverConfig;
use axel_hw::executor::{Leg, PlanInput, WaypointReport, execute, plant_setup};
use axel_hw::sim::rover::{SimOptions, SimRover};

/// The plant set-up of `plan` at `start` for the planner's default rover.
fn setup_again(plan: &axel_plan::Plan, start: usize) -> axel_hw::sim::plant::PlantSetup {
    plant_setup(
        plan,
        Leg::Descent,
        start,
        &axel_plan::PlanParams::default().rover,
    )
    .unwrap()
}

/// The first descent waypoint whose tether from a₀ is at least `l` long.
fn start_with_tether(plan: &axel_plan::Plan, l: f64) -> usize {
    plan.descent
        .iter()
        .position(|w| w.tether_length_m >= l)
        .expect("a waypoint that far down")
}

/// The band the measured tension keeps around a prediction `t` \[N\] for a rover of mass
/// `m` \[kg\]: the tension loop's ±15 % (the band it keeps driving down a slope on the
/// plant it was tuned on, the other executor tests'), but at least ±2 N (the load cell's
/// 0.03 N noise is far below that), plus the rover's inertia at the executor's speed ramp,
/// `m · ACCEL_MAX.0` (the tether takes up the rover's acceleration until the spool, fed
/// forward by the wheels' measured speed, catches up: 45 kg × 0.2 m/s² = 9 N, the same in
/// newtons under lunar gravity as under Earth's, so ≈ 25 % of a lunar prediction).
fn band_n(t: f64, m: f64) -> f64 {
    (0.15 * t).max(2.0) + m * axel_hw::executor::ACCEL_MAX.0
}

/// Sets the plant up as `plan` has it at its descent waypoint `start`, checks it hangs there
/// as the closed form of the statics says, follows the next `metres` and returns the
/// reports. `one_plane`: the terrain from a₀ to the rover is the plant's one plane, so the
/// plan's tether length and prediction must be the plant's too (elsewhere the plan's tether
/// crosses rows of other slopes and may rise off the ground: reported, not asserted).
fn follow(
    plan: &axel_plan::Plan,
    start: usize,
    metres: f64,
    seed: u64,
    one_plane: bool,
) -> Vec<WaypointReport> {
    let rover = axel_plan::PlanParams::default().rover;
    let w0 = &plan.descent[start];
    let setup = plant_setup(plan, Leg::Descent, start, &rover).unwrap();
    let input = common::first_metres(
        &PlanInput::from_plan_at(plan, Leg::Descent, start, 0.1).unwrap(),
        metres,
    );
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
    eprintln!(
        "start {start}: tether out {} m, the plan's less the arm {want} m; predicted {:?} N",
        o.spool.0, w0.tension_n
    );
    assert!(
        !one_plane || (o.spool.0 - want).abs() < 0.01,
        "tether out {} m vs the plan's {} m less the arm",
        o.spool.0,
        w0.tether_length_m
    );
    // The plant's statics in closed form: the weight's component along the heading,
    // m g sin α cos θ, θ the tether's angle from up-slope in the plant (the rover faces its
    // anchor). On one plane that is the plan's prediction (its θ from the same geometry,
    // to the f32 heights: 1e-4).
    let setup = setup_again(plan, start);
    let pull = setup
        .immediate_in_slope_m
        .unwrap_or(setup.anchor0_in_slope_m);
    let closed = rover.weight() * setup.slope.sin() * pull[1].atan2(pull[0]).cos();
    let predicted = w0.tension_n.unwrap();
    eprintln!("closed form {closed} N, plan {predicted} N");
    assert!(
        !one_plane || (predicted - closed).abs() < 1e-4 * closed,
        "the plan's statics: {predicted} N vs {closed} N"
    );
    // The plant alone (no loop), settled until still: its tension is the closed form to the
    // settling's 1e-4 per second (the Earth-gravity twin of this set-up lands within 1.1e-5
    // of m g sin α); 1e-3.
    let mut alone = axel_hw::sim::plant::Plant::hanging(&setup, 1e-3).unwrap();
    alone.settle_until_still(10.0).unwrap();
    // Free-body check on the settled state itself: the free wheels roll along the heading
    // α, so there the tether's component balances gravity's, T cos b = m g sin α_s cos α
    // (b the tether's bearing from the arm); where the rover yawed while settling (off the
    // fall line the tether's pull at the arm's tip turns it), this is what it must hang at.
    let o = alone.output();
    let a = alone.anchor_in_slope().unwrap();
    let (sa, ca) = o.heading.sin_cos();
    let u = [
        a[0] - (o.x + rover.caster_length * ca),
        a[1] - (o.y + rover.caster_length * sa),
    ];
    let b = (ca * u[1] - sa * u[0]).atan2(ca * u[0] + sa * u[1]);
    let free_body = rover.weight() * setup.slope.sin() * ca / b.cos();
    let hanging = o.tension;
    eprintln!(
        "hanging {hanging} N, heading {:.3}°, bearing {:.3}°, free body {free_body} N",
        o.heading.to_degrees(),
        b.to_degrees()
    );
    assert!(
        (hanging - free_body).abs() < 1e-3 * free_body,
        "hanging: {hanging} N vs T cos b = m g sin α_s cos α: {free_body} N"
    );
    // And that is the plan's closed form to the yaw the settling took: within 1 %.
    assert!(
        (hanging - closed).abs() < 0.01 * closed,
        "hanging: {hanging} N vs m g sin α cos θ = {closed} N"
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
            (w.measured_n - w.predicted_n).abs() <= band_n(w.predicted_n, rover.total_mass()),
            "{w:?}"
        );
        assert!(
            w.max_error_n <= band_n(w.predicted_n, rover.total_mass()),
            "{w:?}"
        );
    }
    reports
}

/// What the spool-lowered plant measured where a plan's waypoint is.
#[derive(Debug, Clone, Copy)]
struct Lowered {
    /// The plan's prediction there \[N\].
    predicted_n: f64,
    /// The plant's tension when the rover was as far from its anchor as the waypoint \[N\].
    measured_n: f64,
    /// How far the rover then was from the waypoint (it goes straight down its tether, the
    /// waypoint lies on the plan's path) \[m\].
    off_m: f64,
    /// The plan's statics for the waypoint on the plant's one plane, m g sin α_plant cos θ
    /// (θ the tether's angle from up-slope at the waypoint) \[N\]: what the plan would
    /// predict there were its rows all the plant's plane.
    on_plane_n: f64,
}

/// Reel rate the spool lowers the rover at \[m/s\], and the time it ramps up over \[s\].
const LOWER_M_S: f64 = 0.2;
const LOWER_RAMP_S: f64 = 2.0;

/// The plan's prediction tested, the tension not servoed: the plant alone (no master, no
/// tension loop), set up hanging where `plan` has the rover at its descent waypoint `start`
/// and settled, is lowered by its spool alone at a steady reel rate (ramped up over 2 s) —
/// a winch lowering a rover that rolls freely: the wheels only damp their speed relative to
/// the reel rate (`τ = −k_d (φ̇ − l̇ / r_w)`, zero while the rover rolls at the rate the
/// spool pays out, so they carry no load then; they damp the body's pitch and the speed's
/// transient), the caster held where it settled (a stiff PD, as `Scenario::tethered_slope`
/// holds it), the spool a rate servo — for `metres` of tether. The tension is then what
/// gravity, rolling and the tether make of it; it is read where the rover is as far from
/// its anchor as each of the plan's waypoints over that stretch (the rover goes straight
/// down its tether: on a plan whose path runs straight from the anchor that is the
/// waypoint itself, `off_m` says how far it was).
fn lowered(plan: &axel_plan::Plan, start: usize, metres: f64) -> Vec<Lowered> {
    let rover = axel_plan::PlanParams::default().rover;
    let setup = plant_setup(plan, Leg::Descent, start, &rover).unwrap();
    let input = common::first_metres(
        &PlanInput::from_plan_at(plan, Leg::Descent, start, 0.1).unwrap(),
        metres,
    );
    let mut plant = axel_hw::sim::plant::Plant::hanging(&setup, 1e-3).unwrap();
    plant.settle_until_still(10.0).unwrap();
    let pull = setup
        .immediate_in_slope_m
        .unwrap_or(setup.anchor0_in_slope_m);
    let theta_c0 = plant.output().caster.0;
    let kp = rover.caster_torque_max / 0.05;
    let arm = rover.body_radius + rover.caster_half_length();
    let kd = 2.0 * (kp * (rover.caster_inertia() + rover.caster_mass * arm * arm)).sqrt();
    let wheel_kd = 0.2 * rover.wheel_torque_max;
    let dist = |p: [f64; 2]| (p[0] - pull[0]).hypot(p[1] - pull[1]);
    let mut last = plant.output();
    let mut prev_d = dist([last.x, last.y]);
    let mut targets: Vec<(usize, f64)> = input
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| (i, dist(w.p_in_slope_m)))
        .filter(|&(_, d)| d > prev_d + 0.5)
        .collect();
    assert!(!targets.is_empty(), "no waypoint to lower the rover to");
    let sa = setup.slope.sin();
    let mut out = Vec::new();
    let dt = 1e-3;
    let mut t = 0.0;
    while let Some(&(i, d_target)) = targets.first() {
        t += dt;
        let rate = LOWER_M_S * (t / LOWER_RAMP_S).min(1.0);
        let (th, thd) = last.caster;
        let tau_c = -kp * (th - theta_c0) - kd * thd;
        let wheel = |w: (f64, f64)| -wheel_kd * (w.1 - rate / rover.wheel_radius);
        last = plant
            .step([wheel(last.wheels[0]), wheel(last.wheels[1])], tau_c, rate)
            .unwrap();
        let d = dist([last.x, last.y]);
        if prev_d < d_target && d >= d_target {
            let w = &input.waypoints[i];
            let p = w.p_in_slope_m;
            let to_pull = [pull[0] - p[0], pull[1] - p[1]];
            let cos_theta = to_pull[0] / to_pull[0].hypot(to_pull[1]);
            out.push(Lowered {
                predicted_n: w.tension_n,
                measured_n: last.tension,
                off_m: (last.x - p[0]).hypot(last.y - p[1]),
                on_plane_n: rover.weight() * sa * cos_theta,
            });
            targets.remove(0);
        }
        prev_d = d;
        assert!(
            t < 600.0,
            "the rover did not reach {d_target} m from its anchor"
        );
    }
    for l in &out {
        eprintln!("{l:?}");
    }
    out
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
    follow(&plan, start, 3.0, 21, true);
}

#[test]
fn a_plan_on_the_synthetic_crater_wall_is_followed_at_its_predicted_tension() {
    // The embedded wall's generator (200 m × 1600 m, seed 1; as the CLI's sleeves test): the
    // planner's descent from (110, 1100) to (30, 1300), the plant set up where the tether is
    // 10 m long on that waypoint's row plane; 3 m followed. The plan's row planes vary over
    // the stretch, the plant's one plane does not: the set-point is the plan's at each
    // waypoint, so the loop holds the plan's tension and the wheels take up the difference
    // of the weight's component, m g |sin α_row − sin α_start| (reported below).
    let plan = common::crater_wall_plan();
    let start = start_with_tether(&plan, 10.0);
    let reports = follow(&plan, start, 3.0, 22, false);
    let rover = axel_plan::PlanParams::default().rover;
    let a0 = plan.descent[start].slope_deg.abs().to_radians().sin();
    let worst = plan.descent[start..start + reports.len()]
        .iter()
        .map(|w| rover.weight() * (w.slope_deg.abs().to_radians().sin() - a0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "rows vs the plant's plane over the stretch: ≤ {worst:.2} N of the weight's component"
    );
    // The plant's one plane stands in for the rows only while they differ little over the
    // stretch: at most 5 % of the start's prediction (here the rows steepen by ≈ 1.6°).
    let predicted = plan.descent[start].tension_n.unwrap();
    assert!(
        worst <= 0.05 * predicted,
        "the rows differ from the plant's plane by {worst} N over the stretch ({predicted} N predicted)"
    );
}

/// A small §4.6-like DEM (1 m cells, 50 m × 50 m): a 15° plane down to y = 16 m, 35° below,
/// and a 2 m box (x 17–24 m, y 8–12 m) on the 15° part. From a₀ = (10, 3) to the goal
/// (30, 40) the straight tether would reach the goal 28° off the fall line on 35°, beyond
/// θ_max = asin(0.3 / tan 35°) = 25.4° for μ = 0.3: the planner wraps the box's grown
/// corner ≈ 10.5 m from a₀.
fn wrap_plan() -> (axel_plan::Plan, axel_plan::PlanParams) {
    box_on_break_plan(BoxOnBreak {
        width: 50,
        break_y_m: 16.0,
        box_m: [17.0, 24.0, 8.0, 12.0],
        goal: [30.0, 40.0],
    })
}

/// A plan on the same kind of wall whose tether wraps a box's corner where the rover hangs:
/// 40 m wide, 15° above y = 6 m, 35° below, a 2 m box (x 12–18 m, y 20–24 m) on the 35° part
/// across the straight line from a₀ = (10, 3) to the goal (16, 45).
fn corner_plan() -> (axel_plan::Plan, axel_plan::PlanParams) {
    box_on_break_plan(BoxOnBreak {
        width: 40,
        break_y_m: 6.0,
        box_m: [12.0, 18.0, 20.0, 24.0],
        goal: [16.0, 45.0],
    })
}

/// A wall of 1 m cells, `width` × 50: 15° down to `break_y_m`, 35° below, a 2 m box over
/// x `box_m[0]..=box_m[1]`, y `box_m[2]..=box_m[3]`; the plan from a₀ = (10, 3) to `goal`.
#[derive(Clone, Copy)]
struct BoxOnBreak {
    width: usize,
    break_y_m: f64,
    box_m: [f64; 4],
    goal: [f64; 2],
}

/// The plan of a [`BoxOnBreak`] wall at μ = 0.3.
fn box_on_break_plan(wall: BoxOnBreak) -> (axel_plan::Plan, axel_plan::PlanParams) {
    let (a1, a2) = (15f64.to_radians().tan(), 35f64.to_radians().tan());
    let (bx, y0) = (wall.box_m, wall.break_y_m);
    let dem = axel_terrain::Dem::from_fn(wall.width, 50, 1.0, 1.0, |x, y| {
        let base = if y <= y0 {
            -y * a1
        } else {
            -y0 * a1 - (y - y0) * a2
        };
        let in_box = x >= bx[0] && x <= bx[1] && y >= bx[2] && y <= bx[3];
        base + if in_box { 2.0 } else { 0.0 }
    })
    .unwrap();
    let params = axel_plan::PlanParams {
        controllability: axel_plan::ControllabilityChoice::Coulomb { mu: 0.3 },
        ..axel_plan::PlanParams::default()
    };
    let planner = axel_plan::Planner::new(&dem, params.clone()).unwrap();
    (planner.plan([10.0, 3.0], wall.goal).unwrap(), params)
}

/// Follows `input` (a leg of `plan` from its waypoint `start`) on the plant set up there,
/// recording telemetry, and checks the run: no trip, every waypoint reached, the tension
/// inside its band all the way. Returns the rover and the reports.
fn run_leg(
    plan: &axel_plan::Plan,
    params: &axel_plan::PlanParams,
    leg: Leg,
    start: usize,
    input: &PlanInput,
    seed: u64,
) -> (SimRover, Vec<WaypointReport>) {
    let setup = plant_setup(plan, leg, start, &params.rover).unwrap();
    let mut cfg = RoverConfig::axel2();
    cfg.tension.setpoint_n = input.waypoints[0].tension_n;
    let opts = SimOptions {
        seed,
        drive_speed: 0.0,
        record: true,
        plant: Some(setup),
        ..SimOptions::default()
    };
    let mut r = SimRover::new(cfg, opts).unwrap();
    let reports = execute(&mut r, input, 120.0).unwrap();
    assert!(
        r.master.supervisor.tripped().is_none(),
        "{:?}",
        r.master.events()
    );
    let m = params.rover.total_mass();
    assert_eq!(reports.len(), input.waypoints.len(), "{reports:?}");
    for w in &reports {
        assert!(w.reached, "{w:?}");
        assert!(w.max_error_n <= band_n(w.predicted_n, m), "{w:?}");
    }
    (r, reports)
}

#[test]
fn a_planner_plan_along_a_box_corner_wraps_where_the_plan_does() {
    // Since the steering bound (15.2° on 35° at μ 0.3) the plan of `wrap_plan` goes round
    // its box's far side, wrapping two corners on the 15° part before the stretch followed
    // here; this wall's box stands on the 35° part, where the rover hangs.
    let (plan, params) = corner_plan();
    assert_eq!(
        plan.intermediate_anchors.len(),
        1,
        "{:?}",
        plan.intermediate_anchors
    );
    let a1 = plan.intermediate_anchors[0].point;
    let from_a0 = (a1[0] - plan.anchor[0]).hypot(a1[1] - plan.anchor[1]);
    assert!(
        (15.0..=30.0).contains(&from_a0),
        "a₁ {a1:?}, {from_a0} m from a₀"
    );
    assert!(a1[1] > 6.0, "a₁ {a1:?} is on the 15° part");
    // The plant set up at the first waypoint on the 35° part, still on a₀'s tether, then
    // followed through the wrap to the waypoint before the goal. The plan's last metre is a
    // step straight across the slope into the goal's cell (the grid path's last move), where
    // the rover heads 90° off its tether and its wheels' side grip carries part of the
    // weight: the plan's statics (the rover hanging on its tether) do not hold there, so the
    // run stops before it.
    let start = plan
        .descent
        .iter()
        .position(|w| w.slope_deg.abs() > 30.0)
        .unwrap();
    let wraps_at = plan.descent[start..]
        .iter()
        .position(|w| w.anchor_point == a1)
        .unwrap();
    assert!(wraps_at > 0, "the start already wraps a₁");
    assert!(
        plant_setup(&plan, Leg::Descent, start, &params.rover)
            .unwrap()
            .immediate_in_slope_m
            .is_none()
    );
    let goal_at = plan
        .descent
        .iter()
        .position(|w| w.point == plan.goal)
        .unwrap();
    let mut input = PlanInput::from_plan_at(&plan, Leg::Descent, start, 0.2).unwrap();
    input.waypoints.truncate(goal_at - start);
    assert!(
        input.waypoints.len() > wraps_at + 1,
        "{:?}",
        input.waypoints
    );
    let (mut r, reports) = run_leg(&plan, &params, Leg::Descent, start, &input, 23);
    // The plant's tether pulled from the anchor the plan's does (the executor reports the
    // anchor point, relative to a₀, as the plan's waypoint gives it): a₀ before the wrap,
    // a₁ from the waypoint where the plan's tether first turns round the box's grown corner
    // (the plant, told the side the tether turns to, wraps a₁ there at once: a corner
    // point alone would never be swept), nothing pending after it.
    assert_eq!(reports[0].anchor_in_slope_m, [0.0, 0.0]);
    for w in &reports[wraps_at..] {
        let want = input.waypoints[w.index - start].anchor_in_slope_m;
        assert!(
            want.is_some(),
            "{w:?}: the plan wraps a₁ from waypoint {wraps_at}"
        );
        assert!(
            common::same_anchor(w.anchor_in_slope_m, want.unwrap_or([0.0, 0.0])),
            "{w:?} vs {want:?}"
        );
        assert!(!w.wrap_pending && !w.unwrap_pending, "{w:?}");
    }
    // The tension is continuous through the wrap: no cycle-to-cycle change above 1 N
    // (≈ 2.5 % of the prediction; the wrap keeps the lying tether's strain, and meets the
    // box at the height the line passes; a wrap at the anchor's height added ≈ 60 N).
    // That holds for a wrap at contact. Waypoints are metres apart, so the plant is told of
    // the wrap when its straight tether from a₀ has already passed the corner: the wrap then
    // adds the excess length Δl = |a₁| + |p − a₁| − |p| at once, EA · Δl / |p| on the
    // tension (p the rover's position in the slope, relative to a₀, at the waypoint before
    // the wrap or at it; |p| the free tether's length, less than the whole).
    let a1_in_slope = input.waypoints[wraps_at].anchor_in_slope_m.unwrap();
    let norm = |v: [f64; 2]| v[0].hypot(v[1]);
    let excess_n = reports[wraps_at - 1..=wraps_at]
        .iter()
        .map(|w| {
            let p = w.p_in_slope_m;
            let dl =
                norm(a1_in_slope) + norm([p[0] - a1_in_slope[0], p[1] - a1_in_slope[1]]) - norm(p);
            params.rover.tether_axial_rigidity * dl.max(0.0) / norm(p)
        })
        .fold(0.0, f64::max);
    let (jump, at) = common::largest_tension_step(&r.drain_records().0);
    assert!(
        jump < 1.0 + excess_n,
        "largest change in a cycle {jump} N at {at} s (the late wrap's excess {excess_n:.2} N)"
    );
}

#[test]
#[ignore = "the plant is one plane: since the plan's tether lies on the surface over the 15°/35° break (issue 21), the a₀–a₁ segment on the 15° part is stretched onto the plant's 35° plane and the plant's tether never straightens past a₁'s line where the plan's does; needs a plant with the break"]
fn a_planner_plans_ascent_unwraps_the_box_where_the_plan_does() {
    // The ascent of the same plan, from the goal back up: the tether from a₀ wraps a₁ at
    // first, and the ascent crosses back over the line from a₀ through a₁ (the plan's
    // immediate anchor turns from a₁ to a₀). The plant set up at the ascent's last
    // waypoint on the 35° part on a tether at least 10 m past a₁ (wrapping it), then two
    // waypoints followed up the slope at 0.2 m/s: the plant's tether must straighten
    // there and unwrap by itself, with no cycle-to-cycle jump of the tension, and the
    // measured tension keep its band round the prediction.
    let (plan, params) = wrap_plan();
    let a1 = plan.intermediate_anchors[0].point;
    let start = plan
        .ascent
        .iter()
        .rposition(|w| {
            w.anchor_point == a1 && (w.point[0] - a1[0]).hypot(w.point[1] - a1[1]) > 10.0
        })
        .expect("an ascent waypoint wrapping a₁ 10 m past it");
    let unwraps_at = plan.ascent[start..]
        .iter()
        .position(|w| w.anchor_point == plan.anchor)
        .expect("the ascent unwraps a₁");
    assert!(
        plant_setup(&plan, Leg::Ascent, start, &params.rover)
            .unwrap()
            .immediate_in_slope_m
            .is_some()
    );
    let mut input = PlanInput::from_plan_at(&plan, Leg::Ascent, start, 0.2).unwrap();
    input.waypoints.truncate(unwraps_at + 1);
    assert!(input.waypoints.len() >= 2, "{:?}", input.waypoints);
    let (mut r, reports) = run_leg(&plan, &params, Leg::Ascent, start, &input, 24);
    // Wrapped at the start (a₁ relative to a₀, as the plan's waypoint has it), a₀ at the
    // waypoint where the plan's tether is straight from a₀, nothing pending.
    let want = input.waypoints[0].anchor_in_slope_m.unwrap();
    let first = &reports[0];
    assert!(
        common::same_anchor(first.anchor_in_slope_m, want),
        "{first:?} vs {want:?}"
    );
    let last = reports.last().unwrap();
    assert_eq!(last.anchor_in_slope_m, [0.0, 0.0], "{last:?}");
    assert!(!last.unwrap_pending && !last.wrap_pending, "{last:?}");
    assert_eq!(r.world.plant.wrap_points().count(), 0);
    // The tension is continuous through the unwrap: the lying tether's strain (the settled
    // tension's, ≈ 39 N) and the free segment's (within the loop's band of it) even out
    // over the joined tether: at most the lying share (≈ 12 of 16 m) of a few newtons. A
    // millimetre of tether lost or gained at the unwrap would jump by EA · 1 mm / 16 m ≈
    // 12 N; the lying part laid unstrained at the set-up dropped the tension by ≈ 8 N.
    let (jump, at) = common::largest_tension_step(&r.drain_records().0);
    assert!(jump < 5.0, "largest change in a cycle {jump} N at {at} s");
}

/// How close the lowered plant's tension comes to the statics it hangs at \[fraction\]. At a
/// steady reel rate the rover does not accelerate and the wheels' damper carries only the
/// speed the tether's growing stretch adds (`v T / EA`, ~10⁻⁵ of the speed: millinewtons);
/// the tether's own damping sees the same rate. What is left is geometry the closed form
/// leaves out: the arm pitched a few degrees below the plane by its weight (the tether
/// then leaves the tip at ~0.004 rad from the plane: 10⁻⁵), the heading's slow drift
/// (≈ 0.1 %, measured), and the settling's 10⁻⁴. 1 %.
const LOWERED_REL: f64 = 0.01;

#[test]
fn a_plan_on_a_plane_lowered_on_its_spool_hangs_at_its_predicted_tension() {
    // The same plan as above; the plant set up where the tether is 10 m long and lowered
    // 6 m at 0.2 m/s (its path straight from a₀, as the plan's). The prediction is
    // m g sin 30° cos θ with lunar g (≈ 36 N): the measured tension, not servoed, within 1 %.
    // A prediction off by the arm's weight, by lunar against Earth's gravity or by cos θ
    // would miss it by far more.
    let t = 30f64.to_radians().tan();
    let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    let plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
    let start = start_with_tether(&plan, 10.0);
    let lowered = lowered(&plan, start, 6.0);
    assert!(lowered.len() >= 2, "{lowered:?}");
    for l in &lowered {
        // The rover went down the plan's path (within the 5 cm the set-up's settling yawed
        // it): the comparison is at the waypoint.
        assert!(l.off_m < 0.05, "{l:?}");
        assert!(
            (l.measured_n - l.predicted_n).abs() <= LOWERED_REL * l.predicted_n,
            "{l:?}"
        );
    }
}

#[test]
fn a_plan_on_the_crater_wall_lowered_on_its_spool_hangs_at_its_predicted_tension() {
    // The embedded wall's plan as above, the plant set up where the tether is 10 m long on
    // that waypoint's row plane, lowered 6 m. The plant has that one plane; the plan's rows
    // vary: each waypoint's prediction differs from the plan's statics on the plant's plane
    // (m g sin α_plant cos θ at the waypoint) by `worst` at most, asserted small (≤ 5 % of
    // the prediction; here ≈ 4 %, the rows steepening by ≈ 1.6° over the stretch) so that
    // the comparison means something. The measured tension, not servoed, is the plane's
    // statics within 1 %, hence the prediction within 1 % plus that difference.
    let plan = common::crater_wall_plan();
    let start = start_with_tether(&plan, 10.0);
    let lowered = lowered(&plan, start, 6.0);
    assert!(lowered.len() >= 2, "{lowered:?}");
    let worst = lowered
        .iter()
        .map(|l| (l.predicted_n - l.on_plane_n).abs())
        .fold(0.0, f64::max);
    eprintln!("the plan's rows against the plant's plane: ≤ {worst:.3} N");
    for l in &lowered {
        assert!(worst <= 0.05 * l.predicted_n, "{worst} N against {l:?}");
        assert!(l.off_m < 0.1, "{l:?}");
        assert!(
            (l.measured_n - l.on_plane_n).abs() <= LOWERED_REL * l.on_plane_n,
            "{l:?}"
        );
        assert!(
            (l.measured_n - l.predicted_n).abs() <= LOWERED_REL * l.predicted_n + worst,
            "{l:?}"
        );
    }
}
