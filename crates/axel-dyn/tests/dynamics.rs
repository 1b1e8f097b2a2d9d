//! End-to-end checks of the multiple-model dynamics (thesis §4.2) against independent truth:
//! energy conservation, the analytic no-slip threshold μ = tan θ_s and sliding acceleration,
//! the thesis's own multipliers (Eq. 4.13, 4.32–4.35) computed plainly here, the static
//! tension of a tethered rover solved by hand here, and the unilateral tether.

use axel_dyn::{
    DynError, EventKind, Integrator, MotorMode, NQ, OverloadPolicy, Rover, SPOOL_SERVO_S, Scenario,
    Simulator, SlipState, SpoolDrive, State, TetherSpool, Vec7, simulate,
};
use nalgebra::{Matrix3, SMatrix, Vector3};

const DT: f64 = 1e-3;

/// Caster-tip height above the plane, `r_w + L_c sin(β + θ_c)` (Eq. 4.27–4.28, height = −z).
fn tip_height(rover: &Rover, q: &[f64; NQ]) -> f64 {
    rover.wheel_radius + rover.caster_length * (q[3] + q[6]).sin()
}

/// Caster-tip position (Eq. 4.28 with the tip at L_c from the axis; z into the slope).
fn tip(rover: &Rover, q: &[f64; NQ]) -> Vector3<f64> {
    let (l, psi) = (rover.caster_length, q[3] + q[6]);
    Vector3::new(
        q[0] + l * psi.cos() * q[2].cos(),
        q[1] + l * psi.cos() * q[2].sin(),
        -rover.wheel_radius - l * psi.sin(),
    )
}

#[test]
fn frictionless_unactuated_untethered_conserves_energy() {
    let mut rover = Rover::axel1();
    rover.wheel_friction = 0.0;
    let mut sc = Scenario::lateral_slope(20_f64.to_radians());
    sc.qd0 = [0.3, -0.2, 0.4, 1.0, -2.0, 1.5, -0.3];
    // The pure Lagrangian system: the caster-tip contact is switched off.
    sc.tip_stiffness = 0.0;
    sc.tip_damping = 0.0;
    let k_tip = 0.0;
    let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
    let energy = |sim: &Simulator| {
        let s = sim.state();
        let q: [f64; NQ] = s.q.into();
        let pen = tip_height(&rover, &q).min(0.0);
        sim.energy() + 0.5 * k_tip * pen * pen
    };
    let e0 = energy(&sim);
    let scale = e0.abs().max(1.0);
    let mut worst = 0.0_f64;
    for _ in 0..10_000 {
        let e = sim.step();
        assert_eq!(e.slip, SlipState::BothSlip);
        worst = worst.max((energy(&sim) - e0).abs() / scale);
    }
    assert!(worst < 1e-6, "relative energy drift {worst}");
    // It slid down the slope (x decreases under g sin θ_s along −x).
    assert!(sim.state().q[0] < -1.0);
}

#[test]
fn rolling_without_slip_conserves_energy_and_the_constraints() {
    let rover = Rover::axel1();
    let mut sc = Scenario::lateral_slope(15_f64.to_radians());
    // Head down the slope (α = π), rolling at 0.5 m/s: u_i = cos α ẋ + r_w (β̇ + φ̇_i) = 0.
    sc.q0[2] = std::f64::consts::PI;
    let v = 0.5;
    sc.qd0 = [
        -v,
        0.0,
        0.0,
        0.0,
        -v / rover.wheel_radius,
        -v / rover.wheel_radius,
        0.0,
    ];
    sc.tip_stiffness = 0.0;
    sc.tip_damping = 0.0;
    let k_tip = 0.0;
    let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
    let energy = |sim: &Simulator| {
        let q: [f64; NQ] = sim.state().q.into();
        let pen = tip_height(&rover, &q).min(0.0);
        sim.energy() + 0.5 * k_tip * pen * pen
    };
    let e0 = energy(&sim);
    for _ in 0..3000 {
        let e = sim.step();
        assert_eq!(e.slip, SlipState::NoSlip);
    }
    let rel = (energy(&sim) - e0).abs() / e0.abs();
    assert!(rel < 1e-6, "relative energy drift {rel}");
    // Rolling contact: the lateral velocity stays zero and the wheel-contact speed too.
    let s = sim.state();
    let (sa, ca) = s.q[2].sin_cos();
    let lateral = -sa * s.qd[0] + ca * s.qd[1];
    let u1 = ca * s.qd[0]
        + sa * s.qd[1]
        + rover.half_wheel_base() * s.qd[2]
        + rover.wheel_radius * (s.qd[3] + s.qd[4]);
    assert!(lateral.abs() < 1e-8 && u1.abs() < 1e-8, "{lateral} {u1}");
    assert!(s.qd[0] < -v, "it accelerated down the slope");
}

#[test]
fn no_slip_threshold_is_tan_slope() {
    for slope_deg in [10.0_f64, 30.0, 45.0] {
        let slope = slope_deg.to_radians();
        let sc = Scenario::lateral_slope(slope);
        let state_at = |mu: f64| {
            let mut rover = Rover::axel1();
            rover.wheel_friction = mu;
            let sim = Simulator::new(&rover, &sc, DT).unwrap();
            sim.evaluate(sim.state()).slip
        };
        let tan = slope.tan();
        assert_eq!(state_at(1.01 * tan), SlipState::NoSlip, "{slope_deg}°");
        assert_eq!(state_at(0.99 * tan), SlipState::BothSlip, "{slope_deg}°");
        // Bisection for the switching μ: within 1 % of tan θ_s (analytically exact here).
        let (mut lo, mut hi) = (0.5 * tan, 1.5 * tan);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if state_at(mid) == SlipState::NoSlip {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        assert!((hi / tan - 1.0).abs() < 0.01, "threshold {hi} vs tan {tan}");
    }
}

#[test]
fn holding_and_sliding_match_the_analytic_block_on_a_slope() {
    let slope = 30_f64.to_radians();
    let sc = Scenario::lateral_slope(slope);
    for (factor, slides) in [(1.01, false), (0.9, true), (0.99, true)] {
        let mut rover = Rover::axel1();
        rover.wheel_friction = factor * slope.tan();
        let traj = simulate(&rover, &sc, 1.0, DT).unwrap();
        let last = traj.len() - 1;
        let (x, xd) = (traj.q[last][0], traj.qd[last][0]);
        if slides {
            // Sliding block: ẍ = −g (sin θ − μ cos θ) along −x, independent of the inertias.
            let a = rover.gravity * (slope.sin() - rover.wheel_friction * slope.cos());
            assert!((-xd / a - 1.0).abs() < 0.01, "v {xd} vs {}", -a);
            assert!((-x / (0.5 * a) - 1.0).abs() < 0.02, "x {x} vs {}", -0.5 * a);
            // Sliding friction opposes the slip velocity (v = −ẋ at α = π/2), at μn per wheel.
            for k in (traj.len() / 2)..traj.len() {
                let lateral_slip = -traj.qd[k][0];
                let f = traj.forces[k];
                assert!(lateral_slip > 0.0 && f.f1y + f.f2y < 0.0, "sample {k}");
            }
        } else {
            assert!(x.abs() < 1e-6 && xd.abs() < 1e-6, "held: x {x}, ẋ {xd}");
            assert!(traj.slip.iter().all(|s| *s == SlipState::NoSlip));
        }
    }
}

#[test]
fn multipliers_match_eq_4_13_with_the_thesis_one_forms() {
    let rover = Rover::axel1();
    let mut sc = Scenario::lateral_slope(25_f64.to_radians());
    sc.q0 = [0.2, -0.3, 0.7, 0.4, 0.1, -0.2, 1.1];
    sc.wheels = MotorMode::Torque { torque: 3.0 };
    sc.caster = MotorMode::Torque { torque: -2.0 };
    let mut rover_hi = rover.clone();
    rover_hi.wheel_friction = 50.0; // no slip
    let sim = Simulator::new(&rover_hi, &sc, DT).unwrap();
    let s = State {
        q: Vec7::from(sc.q0),
        qd: Vec7::zeros(),
        tether_length: 0.0,
        reel_speed: 0.0,
    };
    let e = sim.evaluate(&s);
    assert_eq!(e.slip, SlipState::NoSlip);
    // Eq. 4.13 with C of Eq. 4.32, written out here.
    let m = sim.model();
    let a = s.q[2];
    let (sa, ca) = a.sin_cos();
    let (w, r) = (rover.half_wheel_base(), rover.wheel_radius);
    let c = SMatrix::<f64, 3, NQ>::from_row_slice(&[
        1.0,
        0.0,
        w * ca,
        r * ca,
        r * ca,
        0.0,
        0.0, //
        1.0,
        0.0,
        -w * ca,
        r * ca,
        0.0,
        r * ca,
        0.0, //
        0.0,
        1.0,
        w * sa,
        r * sa,
        r * sa,
        0.0,
        0.0,
    ]);
    let minv = m.mass_matrix(&s.q).try_inverse().unwrap();
    let mut t = Vec7::zeros();
    t[4] = 3.0;
    t[5] = 3.0;
    t[6] = -2.0;
    let rhs = t - m.coriolis(&s.q, &s.qd) - m.gravity_vector(&s.q);
    let cmc: Matrix3<f64> = c * minv * c.transpose();
    let lambda = cmc.try_inverse().unwrap() * (c * minv * rhs); // Ċ q̇ = 0 at rest
    // Eq. 4.33–4.35 (the thesis's multipliers enter as +CᵀΛ, so the forces ON the rover are −F).
    let f1x = lambda[0] * ca + lambda[2] * sa;
    let f2x = lambda[1] * ca;
    let fy = lambda[2] * ca - (lambda[0] + lambda[1]) * sa;
    let g = e.forces.generalized();
    assert!((g[0] + f1x).abs() < 1e-9, "{} vs {}", g[0], -f1x);
    assert!((g[1] + f2x).abs() < 1e-9, "{} vs {}", g[1], -f2x);
    assert!((g[2] + fy).abs() < 1e-9, "{} vs {}", g[2], -fy);
    // And the resulting accelerations satisfy Eq. 4.12.
    assert!((c * e.qdd).amax() < 1e-9);
}

/// Static tension of a rover hanging on its tether with free wheels, solved by hand:
/// the wheels transmit no longitudinal force, so along the slope `T u_x = m g sin θ_s`;
/// the arm settles where its weight moment balances the tether's (free wheels: no torque
/// reaches the body through them); the body winch reels where the tether leaves the drum,
/// `l_t = l_t0 + r_b (θ_c − θ_c0)`, so the drum torque `T r_b` loads the caster motor alone
/// and its PD hold deflects by `θ_c − θ_c0 = T r_b / k_p`; the stretch is `T / k`.
fn static_tension(rover: &Rover, slope: f64, anchor: Vector3<f64>, l_t0: f64, kp: f64) -> f64 {
    let m_total = rover.total_mass();
    let (l, r_b, g) = (rover.caster_length, rover.body_radius, rover.gravity);
    let d = rover.body_radius + rover.caster_half_length();
    let winch = matches!(rover.spool, TetherSpool::BodyWinch);
    let (mut x, mut psi, mut t) = (0.0_f64, 0.0_f64, m_total * g * slope.sin());
    for _ in 0..200 {
        let p = Vector3::new(x + l * psi.cos(), 0.0, -rover.wheel_radius - l * psi.sin());
        let u = (anchor - p).normalize();
        t = m_total * g * slope.sin() / u[0];
        // Caster moment balance in ψ by bisection (u frozen within the outer iteration).
        let f = |ps: f64| {
            let g_psi =
                rover.caster_mass * d * g * (ps.cos() * slope.cos() - ps.sin() * slope.sin());
            let dp = Vector3::new(-l * ps.sin(), 0.0, -l * ps.cos());
            g_psi - t * u.dot(&dp)
        };
        let (mut lo, mut hi) = (-1.2, 1.2);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if (f(lo) > 0.0) == (f(mid) > 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        psi = 0.5 * (lo + hi);
        // Unreeled length: the caster motor's PD deflection θ_c − θ_c0 = T r_b / k_p.
        let l_t = if winch {
            l_t0 + r_b * (t * r_b / kp)
        } else {
            l_t0
        };
        let stretch = t / rover.tether_stiffness_at(l_t); // k = EA / l_t
        // |a − p| = l_t + stretch fixes x (anchor straight up-slope).
        let pz = -rover.wheel_radius - l * psi.sin();
        let dz = anchor[2] - pz;
        let dx = ((l_t + stretch).powi(2) - dz * dz).sqrt();
        x = anchor[0] - dx - l * psi.cos();
    }
    t
}

#[test]
fn tethered_rover_settles_at_the_static_tension() {
    let slope = 30_f64.to_radians();
    for rover in [Rover::axel1(), Rover::axel2()] {
        let sc = Scenario::tethered_slope(&rover, slope, 5.0);
        let MotorMode::Hold { kp, .. } = sc.caster else {
            panic!("caster held");
        };
        let traj = simulate(&rover, &sc, 8.0, DT).unwrap();
        let t_sim = *traj.tension.last().unwrap();
        let a = sc.anchor_in_slope.unwrap();
        let t_static = static_tension(&rover, slope, Vector3::from(a), 5.0, kp);
        let mg_sin = rover.weight() * slope.sin();
        assert!(
            (t_sim / t_static - 1.0).abs() < 1e-4,
            "{}: sim {t_sim} vs static {t_static} (m g sin θ = {mg_sin})",
            rover.name
        );
        // The anchor is far and at axle height: within 0.5 % of m g sin θ_s.
        assert!((t_sim / mg_sin - 1.0).abs() < 5e-3);
        // Settled: the wheels hold without friction demand along the heading.
        let f = traj.forces.last().unwrap();
        assert!(f.f1x.abs() < 1e-3 * mg_sin && f.f2x.abs() < 1e-3 * mg_sin);
        assert!(traj.tension.iter().all(|t| *t <= rover.tether_rating));
    }
}

#[test]
fn semi_implicit_euler_settles_at_the_same_static_tension() {
    let slope = 30_f64.to_radians();
    let rover = Rover::axel1();
    let mut sc = Scenario::tethered_slope(&rover, slope, 5.0);
    sc.integrator = Integrator::SemiImplicitEuler;
    let MotorMode::Hold { kp, .. } = sc.caster else {
        panic!("caster held");
    };
    let traj = simulate(&rover, &sc, 8.0, DT).unwrap();
    let t_sim = *traj.tension.last().unwrap();
    let t_static = static_tension(
        &rover,
        slope,
        Vector3::from(sc.anchor_in_slope.unwrap()),
        5.0,
        kp,
    );
    assert!(
        (t_sim / t_static - 1.0).abs() < 1e-4,
        "{t_sim} vs {t_static}"
    );
}

#[test]
fn slack_tether_never_pulls_and_taut_tether_never_pushes() {
    let rover = Rover::axel1();
    let slope = 40_f64.to_radians();
    // 0.3 m of slack: the rover rolls down, the tether snaps taut, it may bounce slack again.
    let sc = Scenario::tethered_slope(&rover, slope, 5.3);
    let traj = simulate(&rover, &sc, 4.0, DT).unwrap();
    let a = Vector3::from(sc.anchor_in_slope.unwrap());
    let mut saw_slack = false;
    let mut saw_taut = false;
    for k in 0..traj.len() {
        let stretch = (tip(&rover, &traj.q[k]) - a).norm() - traj.tether_length[k];
        assert!(traj.tension[k] >= 0.0);
        if stretch <= 0.0 {
            assert_eq!(traj.tension[k], 0.0, "slack tether pulled at sample {k}");
            saw_slack = true;
        } else if traj.tension[k] > 0.0 {
            saw_taut = true;
        }
    }
    assert!(saw_slack && saw_taut);
    // Body winch: l_t = l_t0 + r_b (θ_c − θ_c0), as recorded (θ_c0 = 0 here).
    for k in 0..traj.len() {
        let l_t = 5.3 + traj.q[k][6] * rover.body_radius;
        assert!((traj.tether_length[k] - l_t).abs() < 1e-12);
    }
}

#[test]
fn taut_snap_converges_with_the_step_thanks_to_event_detection() {
    // The slack→taut switch is located inside the step, so a 1 ms run matches a 0.1 ms
    // reference at the tension peak (independent truth: the converged fine-step solution).
    let rover = Rover::axel1();
    let sc = Scenario::tethered_slope(&rover, 40_f64.to_radians(), 5.3);
    let peak = |dt: f64| {
        let traj = simulate(&rover, &sc, 0.8, dt).unwrap();
        traj.tension.iter().copied().fold(0.0_f64, f64::max)
    };
    let (coarse, fine) = (peak(1e-3), peak(1e-4));
    assert!(fine > rover.weight() * 40_f64.to_radians().sin());
    assert!((coarse / fine - 1.0).abs() < 1e-4, "{coarse} vs {fine}");
}

#[test]
fn axel2_spool_follows_its_rate_servo_as_a_first_order_lag() {
    // Independent truth: with the tension fed forward the drum obeys l̈ = (v − l̇)/τ, so from
    // rest l(t) = l₀ + v (t − τ (1 − e^(−t/τ))) whatever the rover does (RK4: ~1e-9).
    let rover = Rover::axel2();
    let mut sc = Scenario::tethered_slope(&rover, 30_f64.to_radians(), 5.0);
    let lag = |v: f64, t: f64| v * (t - SPOOL_SERVO_S * (1.0 - (-t / SPOOL_SERVO_S).exp()));
    sc.spool = SpoolDrive::Rate { rate: 0.1 };
    let traj = simulate(&rover, &sc, 1.0, DT).unwrap();
    let last = traj.len() - 1;
    assert!((traj.tether_length[last] - 5.0 - lag(0.1, 1.0)).abs() < 1e-7);
    // Too fast a command is limited to the spool's rate.
    sc.spool = SpoolDrive::Rate { rate: 10.0 };
    let traj = simulate(&rover, &sc, 1.0, DT).unwrap();
    let TetherSpool::Motorized { rate_max, .. } = rover.spool else {
        panic!("axel2 has a spool");
    };
    assert!((traj.tether_length[traj.len() - 1] - 5.0 - lag(rate_max, 1.0)).abs() < 1e-7);
}

#[test]
fn axel2_spool_slips_above_its_torque_limit_over_the_drum_radius() {
    // Hanging on its tether (free wheels, far anchor at axle height) Axel 2 needs
    // T ≈ m g sin θ_s (the settled-tension test); the run starts with the tether just taut,
    // so the load comes on suddenly and peaks below twice that. A spool motor whose
    // τ_max / r_d is 2.5 × m g sin θ_s holds still; at 0.9 × the drum turns and pays out
    // with τ pinned at −τ_max, and the (light) drum passes on no more than τ_max / r_d.
    let slope = 30_f64.to_radians();
    let need = Rover::axel2().weight() * slope.sin();
    let run = |factor: f64| {
        let mut rover = Rover::axel2();
        let TetherSpool::Motorized {
            ref mut torque_max,
            drum_radius,
            ..
        } = rover.spool
        else {
            panic!("axel2 has a spool");
        };
        *torque_max = factor * need * drum_radius;
        let limit = *torque_max;
        let sc = Scenario::tethered_slope(&rover, slope, 5.0);
        let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
        let mut last = sim.step();
        let mut tension = Vec::new();
        for _ in 0..4000 {
            last = sim.step();
            tension.push(last.tension);
        }
        let late = &tension[3000..];
        let mean = late.iter().sum::<f64>() / late.len() as f64;
        (
            sim.state().tether_length - 5.0,
            last.spool_torque,
            limit,
            mean,
        )
    };
    let (held, _, _, _) = run(2.5);
    let (paid, torque, limit, mean) = run(0.9);
    let TetherSpool::Motorized { drum_radius, .. } = Rover::axel2().spool else {
        panic!("axel2 has a spool");
    };
    assert!(held.abs() < 1e-4, "a strong spool pays out {held} m");
    assert!(paid > 0.05, "a weak spool pays out only {paid} m");
    assert!((torque + limit).abs() < 1e-9, "{torque} vs −{limit}");
    // m_d l̈ = T − τ_max / r_d with the drum accelerating at most a few m/s²: T within
    // m_d · l̈ ≈ 3.5 kg × 1 m/s² of the slip threshold (2 % of it).
    let threshold = limit / drum_radius;
    assert!(
        (mean / threshold - 1.0).abs() < 0.02,
        "{mean} vs {threshold}"
    );
}

#[test]
fn overload_stops_the_run_or_breaks_the_tether_by_option() {
    // A rating below the static tension (≈ m g sin θ_s) is exceeded as the tether takes the
    // load. `stop`: an error naming the tension; `break`: both events recorded, no tension
    // after, and the untethered rover (wheels rolling) runs away down the slope.
    let slope = 30_f64.to_radians();
    let mut rover = Rover::axel2();
    rover.tether_rating = 0.5 * rover.weight() * slope.sin();
    let mut sc = Scenario::tethered_slope(&rover, slope, 5.0);
    match simulate(&rover, &sc, 3.0, DT) {
        Err(DynError::TetherOverload {
            tension_n,
            rating_n,
            ..
        }) => assert!(tension_n > rating_n),
        other => panic!("{other:?}"),
    }
    // Driven step by step (the hardware plant's way) with `stop`, the simulator keeps going
    // and records the overload once, when it begins.
    let mut sim = Simulator::new(&rover, &sc, DT).unwrap();
    let mut above = 0;
    for _ in 0..2000 {
        if sim.step().tension > rover.tether_rating {
            above += 1;
        }
    }
    assert!(above > 10, "{above}");
    let overloads = sim
        .events()
        .iter()
        .filter(|e| matches!(e.kind, EventKind::TetherOverload { .. }))
        .count();
    assert!(
        overloads >= 1 && overloads * 10 < above,
        "{overloads} for {above} steps"
    );
    sc.on_overload = OverloadPolicy::Break;
    let traj = simulate(&rover, &sc, 3.0, DT).unwrap();
    // (Later wheel events, the arm bouncing as the rover runs off, are not asserted.)
    let tether = traj
        .events
        .iter()
        .filter(|e| {
            matches!(
                e.kind,
                EventKind::TetherOverload { .. } | EventKind::TetherBroke
            )
        })
        .count();
    assert_eq!(tether, 2, "{:?}", traj.events);
    assert!(matches!(
        traj.events[0].kind,
        EventKind::TetherOverload { .. }
    ));
    assert_eq!(traj.events[1].kind, EventKind::TetherBroke);
    let t_break = traj.events[1].time_s;
    for (k, &t) in traj.time.iter().enumerate() {
        if t > t_break {
            assert_eq!(traj.tension[k], 0.0, "a broken tether pulled at {t} s");
        }
    }
    let last = traj.len() - 1;
    assert!(traj.qd[last][0] < -0.5, "{:?}", traj.qd[last]);
}

#[test]
fn csv_has_a_header_and_one_row_per_sample() {
    let rover = Rover::axel1();
    let sc = Scenario::tethered_slope(&rover, 0.5, 5.0);
    let traj = simulate(&rover, &sc, 0.01, DT).unwrap();
    let mut buf = Vec::new();
    traj.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), traj.len() + 1);
    assert!(lines[0].starts_with("t,x,y,alpha"));
    let cols = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == cols));
    assert_eq!(traj.len(), 11);
}

#[test]
fn bad_inputs_are_errors() {
    let rover = Rover::axel1();
    let sc = Scenario::tethered_slope(&rover, 0.5, 5.0);
    assert!(simulate(&rover, &sc, 1.0, 0.0).is_err());
    assert!(simulate(&rover, &sc, f64::NAN, 1e-3).is_err());
    let mut bad = sc.clone();
    bad.slope = 2.0;
    assert!(simulate(&rover, &bad, 1.0, 1e-3).is_err());
}

#[test]
fn runs_too_long_to_record_are_refused_before_allocating() {
    let rover = Rover::axel2();
    let scenario = Scenario::tethered_slope(&rover, 30f64.to_radians(), 5.0);
    // 1e8 steps would need about 17 GB of trajectory: refused at once, not attempted.
    let err = simulate(&rover, &scenario, 1000.0, 1e-5).unwrap_err();
    assert!(err.to_string().contains("seconds"), "{err}");
    assert!(simulate(&rover, &scenario, f64::NAN, 1e-3).is_err());
}
