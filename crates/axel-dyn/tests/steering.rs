//! Differential steering in the full model (thesis Eq. 4.20: position, heading α, two wheels
//! driven separately, `Simulator::set_wheel_modes`) against independent truth: the
//! unicycle's exact circle on flat ground, a turn in place that keeps the position, and a
//! tethered rover across the slope from its anchor that swings to hang straight below it.
//!
//! Conventions (axel-dyn's no-slip one-forms, Eq. 4.32): the heading points along
//! `(cos α, sin α)`, wheel 1 (left) sits at `w_b (sin α, −cos α)` from the axle centre, and
//! a wheel's rim speed `uᵢ = r_w (β̇ + φ̇ᵢ)` rolls the rover BACKWARDS (−heading). Without
//! slip: `α̇ = (u₂ − u₁) / (2 w_b)` and the axle centre moves at `−(u₁ + u₂) / 2` along the
//! heading, so a circle of radius `R = w_b |u₁ + u₂| / |u₂ − u₁|` — the brief's
//! `R = (b/2)(v₁ + v₂)/(v₂ − v₁)` with `b = 2 w_b`.

use axel_dyn::{MotorMode, NQ, Rover, Scenario, Simulator};

const DT: f64 = 1e-3;
const IX: usize = 0;
const IY: usize = 1;
const IALPHA: usize = 2;
const IBETA: usize = 3;
const IPHI1: usize = 4;
const ITHETA_C: usize = 6;

/// Axel 2 on flat ground (slope 0), untethered, heading +x, the caster arm held with its tip
/// resting on the ground (the way Axel drives: the arm is the third contact).
fn flat_ground() -> (Rover, Scenario) {
    let rover = Rover::axel2();
    let mut sc = Scenario::lateral_slope(0.0);
    sc.q0 = [0.0; NQ];
    // Arm pitched down until its tip touches the plane (r_w + L_c sin ψ = 0), a little past.
    sc.q0[ITHETA_C] = -(rover.wheel_radius / rover.caster_length).asin() - 0.002;
    let j = rover.caster_inertia()
        + rover.caster_mass * (rover.body_radius + rover.caster_half_length()).powi(2);
    let w = 60.0_f64;
    sc.caster = MotorMode::Hold {
        kp: j * w * w,
        kd: 2.0 * j * w,
        feedforward: 0.0,
    };
    (rover, sc)
}

/// Steps `sim` for `seconds` with each wheel under a PI speed servo on its rim speed
/// `uᵢ = r_w (β̇ + φ̇ᵢ)` towards `u` \[m/s\] (the test's stand-in for the drives' loops);
/// calls `each` after every step.
fn drive(
    sim: &mut Simulator,
    rover: &Rover,
    u: [f64; 2],
    seconds: f64,
    mut each: impl FnMut(&Simulator),
) {
    let (kp, ki) = (200.0, 4000.0);
    let mut integral = [0.0; 2];
    for _ in 0..(seconds / DT).round() as usize {
        let s = *sim.state();
        let rim = |i: usize| rover.wheel_radius * (s.qd[IBETA] + s.qd[IPHI1 + i]);
        let tau = [0, 1].map(|i| {
            let e = (u[i] - rim(i)) / rover.wheel_radius;
            integral[i] += e * DT;
            kp * e + ki * integral[i]
        });
        sim.set_wheel_modes(
            MotorMode::Torque { torque: tau[0] },
            MotorMode::Torque { torque: tau[1] },
        )
        .unwrap();
        sim.step();
        each(sim);
    }
}

/// Circumcentre of three points.
fn circumcentre(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [f64; 2] {
    let d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]));
    let n = |p: [f64; 2]| p[0] * p[0] + p[1] * p[1];
    [
        (n(a) * (b[1] - c[1]) + n(b) * (c[1] - a[1]) + n(c) * (a[1] - b[1])) / d,
        (n(a) * (c[0] - b[0]) + n(b) * (a[0] - c[0]) + n(c) * (b[0] - a[0])) / d,
    ]
}

#[test]
fn unequal_wheel_speeds_on_flat_ground_drive_the_unicycles_circle() {
    // Both directions of turn and both of travel: the circle's radius and the yaw rate are
    // the unicycle's, exactly (no slip: the friction cones hold the caster's drag easily).
    for u in [[0.10, 0.20], [0.25, 0.05], [-0.15, -0.05]] {
        let (rover, sc) = flat_ground();
        let w = rover.half_wheel_base();
        let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
        // Servo transient first (the speeds reach their commands in ≈ 0.1 s).
        drive(&mut sim, &rover, u, 1.0, |_| {});
        let yaw_rate = (u[1] - u[0]) / (2.0 * w);
        let radius = w * (u[0] + u[1]).abs() / (u[1] - u[0]).abs();
        let period = std::f64::consts::TAU / yaw_rate.abs();
        let mut path = Vec::new();
        let a0 = sim.state().q[IALPHA];
        let t0 = sim.time();
        drive(&mut sim, &rover, u, 0.75 * period, |s| {
            let q = s.state().q;
            path.push([q[IX], q[IY]]);
            assert!(s.events().is_empty(), "{:?}", s.events());
        });
        let n = path.len();
        let c = circumcentre(path[0], path[n / 3], path[2 * n / 3]);
        // The speeds are those commanded to the servo's accuracy (checked), so the circle's
        // radius is exact to that accuracy times R/u: 1e-4 m/s → < 1 mm here.
        let s = sim.state();
        for (i, want) in u.iter().enumerate() {
            let rim = rover.wheel_radius * (s.qd[IBETA] + s.qd[IPHI1 + i]);
            assert!((rim - want).abs() < 1e-4, "wheel {i}: {rim} vs {want}");
        }
        for p in &path {
            let r = (p[0] - c[0]).hypot(p[1] - c[1]);
            assert!((r - radius).abs() < 1e-3, "{u:?}: r {r} vs R {radius}");
        }
        let rate = (s.q[IALPHA] - a0) / (sim.time() - t0);
        assert!(
            (rate - yaw_rate).abs() < 1e-3 * yaw_rate.abs(),
            "{u:?}: yaw rate {rate} vs {yaw_rate}"
        );
        // The centre lies to the side the heading turns to: the left of the travel when α
        // grows (CCW), and the axle centre moves along −heading at (u₁ + u₂) / 2.
        let q = s.q;
        let (ca, sa) = (q[IALPHA].cos(), q[IALPHA].sin());
        let v_along = s.qd[IX] * ca + s.qd[IY] * sa;
        assert!((v_along + 0.5 * (u[0] + u[1])).abs() < 1e-4, "{v_along}");
        let to_centre = [c[0] - q[IX], c[1] - q[IY]];
        // ω × v points to the centre: (0, 0, α̇) × (v cos α, v sin α) = α̇ v (−sin α, cos α).
        let inward = yaw_rate * v_along * (-sa * to_centre[0] + ca * to_centre[1]);
        assert!(inward > 0.0, "{u:?}: the centre is on the wrong side");
    }
}

#[test]
fn opposite_wheel_speeds_turn_in_place() {
    let (rover, sc) = flat_ground();
    let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
    let u = 0.1;
    let mut far: f64 = 0.0;
    drive(&mut sim, &rover, [u, -u], 6.0, |s| {
        let q = s.state().q;
        far = far.max(q[IX].hypot(q[IY]));
    });
    // α̇ = (u₂ − u₁) / (2 w_b) = −u / w_b; the axle centre stays put (no slip: exactly, up
    // to the integrator and the constraint stabilisation, ≪ 1 mm).
    let want = -u / rover.half_wheel_base();
    let rate = sim.state().qd[IALPHA];
    assert!((rate - want).abs() < 1e-3 * want.abs(), "{rate} vs {want}");
    assert!(
        sim.state().q[IALPHA] < -1.4,
        "it turned {}",
        sim.state().q[IALPHA]
    );
    assert!(far < 1e-4, "the axle centre wandered {far} m");
}

/// Axel 2 on a 30° slope hanging on 3 m of tether from an anchor whose tether line makes
/// `angle` with the fall line (anchor to +y), the arm pointing at it, wheels free (damped),
/// wheel and caster-tip friction `mu`. Returns the simulator and the anchor.
fn hanging_off_the_fall_line(angle: f64, mu: f64) -> (Simulator, [f64; 3]) {
    let mut rover = Rover::axel2();
    rover.wheel_friction = mu;
    rover.caster_friction = mu;
    let slope = 30_f64.to_radians();
    let mut sc = Scenario::tethered_slope(&rover, slope, 3.0);
    let a = sc.anchor_in_slope.unwrap();
    // Same anchor distance from the axle, rotated about it by `angle`: the arm points at it.
    let reach = a[0];
    let anchor = [reach * angle.cos(), reach * angle.sin(), a[2]];
    sc.anchor_in_slope = Some(anchor);
    sc.q0[IALPHA] = angle;
    (Simulator::new(&rover, &sc, DT).unwrap(), anchor)
}

/// The tether's angle from the fall line at the anchor (Eq. 4.41's θ; positive: the rover
/// lies to −y of the anchor's fall line).
fn tether_angle(sim: &Simulator, anchor: [f64; 3]) -> f64 {
    let tip = sim.caster_tip(&sim.state().q);
    (anchor[1] - tip[1]).atan2(anchor[0] - tip[0])
}

#[test]
fn a_tethered_rover_beyond_the_coulomb_angle_slides_towards_the_fall_line_and_rests_inside_it() {
    // The wheels cannot roll sideways: hanging with its arm along the tether, the rover is
    // held only by lateral friction, which bears the across-tether part of the weight while
    // |θ| ≤ asin(μ cot θ_s) (Eq. 4.41; the arm is off the ground, so the wheels carry all
    // of m g cos θ_s). Beyond it the rover slides towards the fall line below the anchor
    // (the pendulum's sign) and stops once inside the cone; inside it, nothing moves.
    let (mu, slope) = (0.2, 30_f64.to_radians());
    let limit = axel_dyn::coulomb_max_tether_angle(mu, slope);
    assert!(
        (limit.to_degrees() - 20.27).abs() < 0.01,
        "{}",
        limit.to_degrees()
    );
    let (mut sim, anchor) = hanging_off_the_fall_line(limit + 15_f64.to_radians(), mu);
    let y0 = sim.state().q[IY];
    for _ in 0..8000 {
        sim.step();
    }
    let s = *sim.state();
    let th = tether_angle(&sim, anchor);
    assert!(
        s.q[IY] > y0 + 0.3,
        "moved towards the fall line: {} → {}",
        y0,
        s.q[IY]
    );
    assert!(s.qd.iter().all(|v| v.abs() < 1e-3), "at rest: {:?}", s.qd);
    // At rest inside the cone (kinetic friction is the same μ: it stops at or inside the
    // limit, short of the fall line).
    assert!(
        th > 0.0 && th <= limit + 1e-3,
        "θ = {}° (limit {}°)",
        th.to_degrees(),
        limit.to_degrees()
    );

    let (mut held, anchor) = hanging_off_the_fall_line(limit - 5_f64.to_radians(), mu);
    let (q0, th0) = (held.state().q, tether_angle(&held, anchor));
    for _ in 0..3000 {
        held.step();
    }
    let q = held.state().q;
    assert!(
        (q[IX] - q0[IX]).hypot(q[IY] - q0[IY]) < 0.02,
        "{q0:?} → {q:?}"
    );
    assert!((tether_angle(&held, anchor) - th0).abs() < 1e-2);
}

#[test]
fn a_frictionless_tethered_rover_swings_through_the_fall_line_below_its_anchor() {
    // No friction: nothing holds it sideways, it is a pendulum about the fall line below the
    // anchor. It swings towards it, crosses it, and its far turning point lies no further
    // than the start's mirror image (energy can only be lost, to the tether's damper).
    let (mut sim, anchor) = hanging_off_the_fall_line(25_f64.to_radians(), 0.0);
    let th0 = tether_angle(&sim, anchor);
    let mut th_min = th0;
    let mut first_move = None;
    for k in 0..8000 {
        sim.step();
        let th = tether_angle(&sim, anchor);
        th_min = th_min.min(th);
        if k == 200 {
            first_move = Some(th - th0);
        }
    }
    assert!(
        first_move.unwrap() < 0.0,
        "it first swings towards the fall line"
    );
    assert!(
        th_min < -0.5 * th0,
        "it crosses the fall line: θ min {}°",
        th_min.to_degrees()
    );
    assert!(
        th_min > -th0 - 1e-3,
        "past its mirror image: {}°",
        th_min.to_degrees()
    );
}
