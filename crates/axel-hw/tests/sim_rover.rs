//! The real master against the simulated drives, load cell and anchor over the virtual bus,
//! with axel-dyn's Axel 2 as the plant: start-up by SDO, the tension loop on the plant, the
//! supervisor's reaction to each fault kind, restart only by fault reset.

mod common;

use axel_hw::HwError;
use axel_hw::canopen::cia402::State;
use axel_hw::canopen::sdo_abort::AbortCode;
use axel_hw::config::RoverConfig;
use axel_hw::control::supervisor::Cause;
use axel_hw::sim::fault::{ALL_KINDS, FaultKind, FaultSpec};
use axel_hw::sim::rover::{SimOptions, SimRover};

fn parked(seed: u64) -> SimRover {
    let opts = SimOptions {
        seed,
        drive_speed: 0.0,
        ..SimOptions::default()
    };
    SimRover::new(RoverConfig::axel2(), opts).unwrap()
}

#[test]
fn start_up_configures_the_nodes_by_sdo() {
    let mut r = parked(1);
    assert!(
        r.master
            .drives
            .iter()
            .all(|d| d.state == State::OperationEnabled)
    );
    // What the master wrote is in the devices' dictionaries: TPDO2 of the left wheel maps
    // velocity actual (0x606C, 32 bit) and torque actual (0x6077, 16 bit), every SYNC.
    let od = &r.world.drives[0].core.od;
    assert_eq!(od.get_u32(0x1A01, 0), Some(2));
    assert_eq!(od.get_u32(0x1A01, 1), Some(0x606C_0020));
    assert_eq!(od.get_u32(0x1A01, 2), Some(0x6077_0010));
    assert_eq!(od.get_u32(0x1801, 2), Some(1));
    assert_eq!(od.get_u32(0x1801, 1), Some(0x281));
    assert_eq!(
        od.get_u32(0x6060, 0),
        Some(9),
        "cyclic synchronous velocity"
    );
    // Segmented upload of the device name, and a decoded abort.
    assert_eq!(r.sdo_read(3, 0x1008, 0).unwrap(), b"caster");
    match r.sdo_read(3, 0x1234, 0) {
        Err(HwError::SdoAbort { code, .. }) => assert_eq!(code, AbortCode::NO_OBJECT),
        other => panic!("{other:?}"),
    }
    // Mapping a non-existent object is refused by the device as CiA 301 says.
    r.sdo_write(4, 0x1A03, 0, &[0]).unwrap();
    match r.sdo_write(4, 0x1A03, 1, &0x7777_0020u32.to_le_bytes()) {
        Err(HwError::SdoAbort { code, .. }) => assert_eq!(code, AbortCode::NOT_MAPPABLE),
        other => panic!("{other:?}"),
    }
}

#[test]
fn tension_step_response_settles_without_sustained_oscillation() {
    let mut r = parked(2);
    r.run(0.3).unwrap();
    r.set_setpoint(300.0);
    let mut samples = Vec::new();
    for _ in 0..2500 {
        r.run(1e-3).unwrap();
        samples.push(r.world.plant.output().tension);
    }
    // Settled: the last 0.5 s within ±5 % of the set-point (the loop's own error band;
    // noise of the plant tension is the rover–tether mode).
    let tail = &samples[2000..];
    let (lo, hi) = tail
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
    assert!(lo > 285.0 && hi < 315.0, "tail {lo:.1}..{hi:.1}");
    // No sustained oscillation: the error's amplitude in the last 0.5 s is below a fifth of
    // its amplitude in the first 0.5 s after the step.
    let amp = |s: &[f64]| s.iter().map(|t| (t - 300.0).abs()).fold(0.0, f64::max);
    assert!(
        amp(tail) < 0.2 * amp(&samples[..500]),
        "{} vs {}",
        amp(tail),
        amp(&samples[..500])
    );
    assert!(r.master.supervisor.tripped().is_none());
}

#[test]
fn tension_stays_in_band_while_driving_down_the_slope() {
    let opts = SimOptions {
        seed: 3,
        drive_speed: 0.1,
        drive_from_s: 0.0,
        ..SimOptions::default()
    };
    let mut r = SimRover::new(RoverConfig::axel2(), opts).unwrap();
    let x0 = r.world.plant.output().x;
    let (band_lo, band_hi) = RoverConfig::axel2().tension.band_n;
    r.run(0.5).unwrap(); // start transient
    let mut worst = (f64::MAX, f64::MIN);
    for _ in 0..2000 {
        r.run(1e-3).unwrap();
        let t = r.world.plant.output().tension;
        worst = (worst.0.min(t), worst.1.max(t));
    }
    let moved = x0 - r.world.plant.output().x;
    assert!(
        moved > 0.15,
        "the rover drove {moved:.3} m down-slope in 2.5 s at 0.1 m/s"
    );
    assert!(
        worst.0 > band_lo && worst.1 < band_hi,
        "tension {:.1}..{:.1} N outside {band_lo}..{band_hi}",
        worst.0,
        worst.1
    );
    assert!(r.master.supervisor.tripped().is_none());
}

#[test]
fn every_fault_kind_ends_in_a_quick_stop_within_20_ms() {
    for (k, kind) in ALL_KINDS.into_iter().enumerate() {
        for seed in 0..3 {
            let opts = SimOptions {
                seed: 100 * k as u64 + seed,
                drive_from_s: 0.0,
                ..SimOptions::default()
            };
            let mut r = SimRover::new(RoverConfig::axel2(), opts).unwrap();
            r.add_fault(FaultSpec { kind, at_s: 0.3 });
            r.run(0.4).unwrap();
            let o = &r.outcomes()[0];
            let e = o.event.expect("supervisor event");
            let expected = match kind {
                FaultKind::HeartbeatLoss => matches!(e.cause, Cause::HeartbeatLost { node: 10 }),
                FaultKind::BusOff => matches!(e.cause, Cause::BusOff),
                FaultKind::Emcy => matches!(e.cause, Cause::Emcy { code: 0x2310, .. }),
                FaultKind::SensorStuck => matches!(e.cause, Cause::SensorImplausible { .. }),
                FaultKind::TensionSpike => matches!(e.cause, Cause::TensionOverLimit { .. }),
                FaultKind::AnchorSlip => matches!(e.cause, Cause::AnchorMargin { .. }),
            };
            assert!(expected, "{kind}: {e:?}");
            assert!(o.all_drives_stopped, "{kind}: {o:?}");
            let latency = o.latency_ms.unwrap();
            assert!(latency > 0.0 && latency <= 20.0, "{kind}: {latency} ms");
            // And the plant stops: the wheels come to rest under the quick stop.
            r.run(0.4).unwrap();
            let v = r.world.plant.output().wheels[0].1;
            assert!(
                v.abs() < 0.05,
                "{kind} (seed {seed}): wheel still at {v} rad/s (driving: 0.3 rad/s), faulted {:?}",
                r.master.drives.map(|d| d.state)
            );
        }
    }
}

#[test]
fn restart_only_by_fault_reset() {
    let mut r = parked(4);
    r.operator_stop();
    r.run(0.05).unwrap();
    assert!(
        r.master
            .drives
            .iter()
            .all(|d| d.state == State::QuickStopActive)
    );
    r.run(0.2).unwrap();
    assert!(
        r.master
            .drives
            .iter()
            .all(|d| d.state == State::QuickStopActive),
        "no restart on its own"
    );
    assert!(r.fault_reset());
    r.run(0.05).unwrap();
    assert!(
        r.master
            .drives
            .iter()
            .all(|d| d.state == State::OperationEnabled)
    );
    // A silent node keeps the supervisor from re-arming.
    r.world.load_cell.core.silent = true;
    r.run(0.05).unwrap();
    assert!(r.master.supervisor.tripped().is_some());
    assert!(!r.fault_reset());
}

fn driving(seed: u64) -> SimRover {
    let opts = SimOptions {
        seed,
        drive_from_s: 0.0,
        ..SimOptions::default()
    };
    SimRover::new(RoverConfig::axel2(), opts).unwrap()
}

/// Each kind: the fault trips the supervisor; where the fault leaves a condition standing
/// (a silent load cell, a frozen reading, a slipping anchor), a fault reset is refused until
/// the device is repaired; after the repair a fault reset re-arms, the master's CiA 402 fault
/// reset and enable sequence bring every drive back to operation enabled within a few
/// cycles, and the rover drives on without tripping again.
#[test]
fn a_repaired_fault_re_arms_the_supervisor_and_the_drives_enable_again() {
    let cfg = RoverConfig::axel2();
    for (k, kind) in ALL_KINDS.into_iter().enumerate() {
        let mut r = driving(500 + k as u64);
        r.add_fault(FaultSpec { kind, at_s: 0.3 });
        r.run(0.5).unwrap();
        assert!(r.master.supervisor.tripped().is_some(), "{kind}");
        assert!(!r.drives_enabled(), "{kind}");
        let standing = matches!(
            kind,
            FaultKind::HeartbeatLoss | FaultKind::SensorStuck | FaultKind::AnchorSlip
        );
        if standing {
            assert!(!r.master.standing_causes().is_empty(), "{kind}");
            assert!(
                !r.fault_reset(),
                "{kind}: re-armed with the device still broken"
            );
            r.run(0.1).unwrap();
            assert!(!r.drives_enabled(), "{kind}");
        }
        // A spike is over after its 50 ms, and a drive's fault and bus-off leave nothing on the
        // devices to repair.
        assert_eq!(r.repair(kind), standing, "{kind}");
        // Heard again within a heartbeat period (5 ms) and sampled again within a cycle
        // (2 ms); 50 ms is ten heartbeats.
        r.run(0.05).unwrap();
        assert_eq!(r.master.standing_causes(), vec![], "{kind}");
        assert!(r.fault_reset(), "{kind}");
        assert!(r.master.supervisor.tripped().is_none(), "{kind}");
        // From quick stop active (or fault, then switch on disabled) to operation enabled:
        // four controlwords, one per 2 ms cycle, each answered within the bus latency.
        r.run(4.0 * cfg.cycle_ms * 1e-3 + 0.004).unwrap();
        assert!(
            r.drives_enabled(),
            "{kind}: {:?}",
            r.master.drives.map(|d| d.state)
        );
        let trip = r.master.trips()[0];
        assert!(trip.reset_s.is_some(), "{kind}: {trip:?}");
        // Driving again: after a second the wheels turn at the commanded 0.1 m/s (wheel
        // radius from the config), and nothing tripped.
        r.run(1.0).unwrap();
        assert!(
            r.master.supervisor.tripped().is_none(),
            "{kind}: {:?}",
            r.master.trips()
        );
        let want = 0.1 / cfg.wheel_radius_m;
        let v = r.world.plant.output().wheels[0].1;
        assert!(
            (v - want).abs() < 0.2 * want,
            "{kind}: wheel at {v} rad/s, commanded {want}"
        );
    }
}

/// Three faults in one run with a repair and a fault reset after the first two: each fault
/// is timed from its own injection to the last quick-stop acknowledgement of its own trip
/// (within the 20 ms requirement), and a fault that strikes while an earlier trip is still
/// latched is reported as already stopped, not timed by someone else's trip.
#[test]
fn each_fault_is_timed_by_its_own_trip() {
    let mut r = driving(77);
    r.add_fault(FaultSpec {
        kind: FaultKind::Emcy,
        at_s: 0.3,
    });
    r.add_fault(FaultSpec {
        kind: FaultKind::HeartbeatLoss,
        at_s: 1.5,
    });
    r.add_fault(FaultSpec {
        kind: FaultKind::TensionSpike,
        at_s: 2.0,
    });
    r.run(0.6).unwrap();
    assert!(r.fault_reset());
    r.run(1.1).unwrap(); // to 1.7 s: the second fault has tripped
    assert_eq!(r.master.trips().len(), 2);
    r.run(0.5).unwrap(); // to 2.2 s: the third struck while the second is latched
    let o = r.outcomes();
    assert_eq!(o.len(), 3);
    let trips = r.master.trips();
    assert_eq!(trips.len(), 2, "{trips:?}");
    for (f, t) in o[..2].iter().zip(trips) {
        let latency = f.latency_ms.unwrap();
        assert!(latency > 0.0 && latency <= 20.0, "{f:?}");
        assert_eq!(f.trip_s, Some(t.event.t_s), "{f:?}");
        let own = (t.all_stopped_s.unwrap() - f.injected_s) * 1e3;
        assert!((latency - own).abs() < 1e-9, "{f:?} vs {t:?}");
        assert!(f.all_drives_stopped && !f.already_stopped, "{f:?}");
    }
    assert!(matches!(trips[1].event.cause, Cause::HeartbeatLost { .. }));
    assert!(o[2].already_stopped && o[2].latency_ms.is_none() && o[2].trip_s.is_none());
    assert!(o[2].all_drives_stopped, "held by the second trip's stop");
}

#[test]
fn plan_executor_follows_waypoints_down_the_slope_and_compares_tension() {
    use axel_hw::executor::{PlanInput, Waypoint, execute};
    // The plan's prediction: the static tension of Eq. 5.1 (axel-dyn) for Axel 2 on the 30°
    // slope, caster along the slope (θ_c = 0), tether parallel to it (θ_t = θ_s); the
    // executor uses it as the tension set-point.
    let rover = axel_dyn::Rover::axel2();
    let slope = 30f64.to_radians();
    let predicted = axel_dyn::static_tension(&rover, slope, 0.0, slope)
        .unwrap()
        .tension_n;
    let plan = PlanInput {
        waypoints: (1..=3)
            .map(|k| Waypoint {
                p_in_slope_m: [-0.1 * f64::from(k), 0.0],
                tension_n: predicted,
                anchor_in_slope_m: None,
                anchor_turn_ccw: None,
                anchors_before: Vec::new(),
            })
            .collect(),
        speed_m_s: 0.1,
        first_index: 0,
    };
    let mut r = parked(5);
    let reports = execute(&mut r, &plan, 5.0).unwrap();
    assert_eq!(reports.len(), 3);
    for w in &reports {
        assert!(w.reached, "{w:?}");
        // On arrival, the measured tension is the plan's within the loop's band (±15 %).
        assert!(
            (w.measured_n - w.predicted_n).abs() < 0.15 * w.predicted_n,
            "{w:?}"
        );
    }
    assert!(r.master.supervisor.tripped().is_none());
}

/// A waypoint at `p` with the Eq. 5.1 tension of the fall line (Axel 2 on 30°).
fn wp(p: [f64; 2]) -> axel_hw::executor::Waypoint {
    let rover = axel_dyn::Rover::axel2();
    let slope = 30f64.to_radians();
    axel_hw::executor::Waypoint {
        p_in_slope_m: p,
        tension_n: axel_dyn::static_tension(&rover, slope, 0.0, slope)
            .unwrap()
            .tension_n,
        anchor_in_slope_m: None,
        anchor_turn_ccw: None,
        anchors_before: Vec::new(),
    }
}

/// Checks a run: every waypoint reached, each segment inside the pursuit's cross-track
/// bound, the supervisor quiet; returns the reports.
fn followed(
    r: &mut SimRover,
    plan: &axel_hw::executor::PlanInput,
) -> Vec<axel_hw::executor::WaypointReport> {
    use axel_hw::executor::{ARRIVAL_M, CROSS_TRACK_BOUND_M, execute};
    // A minute per waypoint: three times the longest segment here (2 m) at 0.1 m/s.
    let reports = execute(r, plan, 60.0).unwrap();
    assert_eq!(
        reports.len(),
        plan.waypoints.len(),
        "{reports:?} {:?} {:?}",
        r.master.events(),
        r.world.plant.output()
    );
    for (w, p) in reports.iter().zip(&plan.waypoints) {
        assert!(w.reached, "{w:?} {:?}", r.master.events());
        let d =
            (w.p_in_slope_m[0] - p.p_in_slope_m[0]).hypot(w.p_in_slope_m[1] - p.p_in_slope_m[1]);
        assert!(d < ARRIVAL_M, "{w:?}");
        assert!(w.max_cross_track_m <= CROSS_TRACK_BOUND_M, "{w:?}");
        assert!(w.rms_cross_track_m <= w.max_cross_track_m + 1e-12);
    }
    assert!(
        r.master.supervisor.tripped().is_none(),
        "{:?}",
        r.master.events()
    );
    reports
}

#[test]
fn the_executor_follows_an_l_shaped_plan_in_x_and_y() {
    use axel_hw::executor::PlanInput;
    // 0.3 m down the fall line, then 0.3 m at 30° across it (+y), then 0.2 m down again:
    // two 30° corners. The rover turns at each by the wheels' speed difference and keeps to
    // the polyline; the tension stays in the loop's band (±15 % of Eq. 5.1's: the tether to
    // the anchor 3.8 m up-slope leans ≤ 3° off the fall line here). (A 90° corner is out of
    // reach: heading across, the tether's pull at the arm's tip, ≈ 220 N × 0.8 m ≈ 176 N·m,
    // turns the rover back harder than the wheels' differential can hold, 2 × 60 N·m /
    // 0.33 m × 0.4 m ≈ 145 N·m: the heading stays within asin(145 / 176) ≈ 55° of the
    // tether.)
    let c = [
        -0.3 - 0.3 * 30f64.to_radians().cos(),
        0.3 * 30f64.to_radians().sin(),
    ];
    let plan = PlanInput {
        waypoints: vec![wp([-0.3, 0.0]), wp(c), wp([c[0] - 0.2, c[1]])],
        speed_m_s: 0.1,
        first_index: 0,
    };
    let mut r = parked(6);
    let x0 = r.world.plant.output().p_in_slope();
    let reports = followed(&mut r, &plan);
    let o = r.world.plant.output();
    let end = plan.waypoints[2].p_in_slope_m;
    assert!(
        (o.x - x0[0] - end[0]).hypot(o.y - x0[1] - end[1]) < 0.02,
        "{o:?}"
    );
    for w in &reports {
        assert!(
            (w.measured_n - w.predicted_n).abs() < 0.15 * w.predicted_n,
            "{w:?}"
        );
        // And all the way, corners included: the feed-forward pays out and reels in at the
        // arm tip's speed along the tether (its swing, L α̇ sin b, when the rover turns) and
        // the turns are ramped within what the spool can follow, so the tension stays in
        // the loop's ±15 % band plus the rover's inertia at the speed ramp (45 kg × 0.2
        // m/s² = 9 N). Without the swing term it dropped to 0 (slack) at the second
        // corner.
        let band = 0.15 * w.predicted_n + 45.0 * axel_hw::executor::ACCEL_MAX.0;
        assert!(w.max_error_n < band, "{w:?}");
    }
    // The twin without the swing term (the arm's length taken as nil in the feed-forward):
    // at the corners the tension leaves that band (it went to ≈ 100 N below).
    let mut cfg = RoverConfig::axel2();
    cfg.caster_length_m = 1e-9;
    let opts = SimOptions {
        seed: 6,
        drive_speed: 0.0,
        ..SimOptions::default()
    };
    let mut twin = SimRover::new(cfg, opts).unwrap();
    let reports = axel_hw::executor::execute(&mut twin, &plan, 60.0).unwrap();
    assert!(
        reports
            .iter()
            .any(|w| w.max_error_n > 0.15 * w.predicted_n + 45.0 * axel_hw::executor::ACCEL_MAX.0),
        "{reports:?}"
    );
}

#[test]
fn a_wrap_the_tether_never_sweeps_is_reported_pending() {
    use axel_hw::executor::PlanInput;
    // 0.2 m straight down with a wrap asked for 1 m to the side of the tether's line: the
    // line never sweeps over it, so every report says the wrap is pending and the tether
    // still pulls from a₀.
    let r0 = parked(11);
    let a0 = r0.world.plant.anchor0_in_slope().unwrap();
    let p0 = r0.world.plant.output().p_in_slope();
    let wrap = [p0[0] + 1.0 - a0[0], p0[1] + 1.0 - a0[1]];
    let mut w = wp([-0.2, 0.0]);
    w.anchor_in_slope_m = Some(wrap);
    let plan = PlanInput {
        waypoints: vec![w],
        speed_m_s: 0.1,
        first_index: 0,
    };
    let mut r = r0;
    let reports = followed(&mut r, &plan);
    let last = reports.last().unwrap();
    assert!(last.wrap_pending, "{last:?}");
    assert_eq!(last.anchor_in_slope_m, [0.0, 0.0]);
    assert!(r.world.plant.wrap_pending());
}

/// An arc of radius 1 m from the start, turning from down-slope towards +y by 30° in 7.5°
/// steps, then straight on; on the way the tether is to wrap an intermediate anchor (a
/// rock) 5 m above the start and 3 cm to −y of the fall line (placed relative to a₀): the
/// rover backs to +y heading to −y, so its arm tip swings to −y and the tether's line
/// sweeps over the rock. On 8 m of tether (a₀ 8.8 m up-slope), so that the free segment
/// after the wrap is as long as the 3 m the tension loop was tuned on (a short stiff
/// segment, EA / l, raises the loop's gain: on 0.8 m it oscillates and trips the anchor
/// margin). Returns the parked rover, the plan and the rock relative to a₀.
fn curved_wrap_plan(record: bool) -> (SimRover, axel_hw::executor::PlanInput, [f64; 2]) {
    use axel_hw::executor::PlanInput;
    let mut waypoints: Vec<_> = (1..=4)
        .map(|k| {
            let a = f64::from(k) * 7.5f64.to_radians();
            wp([-(a.sin()), 1.0 - a.cos()])
        })
        .collect();
    let last = waypoints[3].p_in_slope_m;
    let h = 30f64.to_radians();
    waypoints.push(wp([last[0] - 0.3 * h.cos(), last[1] + 0.3 * h.sin()]));
    let r0 = SimRover::new(
        RoverConfig::axel2(),
        SimOptions {
            seed: 7,
            drive_speed: 0.0,
            tether_length: 8.0,
            record,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let a0 = r0.world.plant.anchor0_in_slope().unwrap();
    let p0 = r0.world.plant.output().p_in_slope();
    let wrap = [p0[0] + 5.0 - a0[0], p0[1] - 0.03 - a0[1]];
    for w in &mut waypoints {
        w.anchor_in_slope_m = Some(wrap);
    }
    let plan = PlanInput {
        waypoints,
        speed_m_s: 0.1,
        first_index: 0,
    };
    (r0, plan, wrap)
}

#[test]
fn the_executor_follows_a_curved_plan_that_wraps_an_intermediate_anchor() {
    // The curved plan: the plant's anchor point moves to the rock on the way, and the
    // tension stays continuous and in its band.
    let (r0, plan, wrap) = curved_wrap_plan(false);
    let a0 = r0.world.plant.anchor0_in_slope().unwrap();
    let mut r = r0;
    let tether0 = r.world.plant.output().spool.0;
    let reports = followed(&mut r, &plan);
    assert!(!r.world.plant.wrap_pending());
    // The reports say which anchor point the tether pulled from: a₀ at first, the wrap
    // (relative to a₀) by the end, none pending then.
    assert_eq!(reports[0].anchor_in_slope_m, [0.0, 0.0]);
    let last = reports.last().unwrap();
    assert!(!last.wrap_pending, "{last:?}");
    assert!(
        (last.anchor_in_slope_m[0] - wrap[0]).abs() < 1e-12
            && (last.anchor_in_slope_m[1] - wrap[1]).abs() < 1e-12,
        "{last:?}"
    );
    let now = r.world.plant.anchor_in_slope().unwrap();
    assert!(
        (now[0] - (a0[0] + wrap[0])).abs() < 1e-12 && (now[1] - (a0[1] + wrap[1])).abs() < 1e-12
    );
    // Reeled-out length counts from a₀ over the wrap: it grew by what the spool paid out.
    assert!(
        r.world.plant.output().spool.0 > tether0,
        "{:?}",
        r.world.plant.output()
    );
    for w in &reports {
        assert!(
            (w.measured_n - w.predicted_n).abs() < 0.15 * w.predicted_n,
            "{w:?}"
        );
    }
}

#[test]
fn retracing_a_wrapped_path_unwraps_the_tether_and_gives_back_its_length() {
    // The curved plan that wraps the rock, then back along it to the start with a₀ as every
    // waypoint's anchor (the ascent): on the way up the arm's tip crosses the line from a₀
    // through the rock, beyond the rock, to the side opposite the turn — the tether
    // straightens there and the plant unwraps it by itself.
    let (mut r, mut plan, wrap) = curved_wrap_plan(true);
    let down = plan.waypoints.len();
    let back: Vec<_> = plan.waypoints[..down - 1]
        .iter()
        .rev()
        .map(|w| wp(w.p_in_slope_m))
        .chain([wp([0.0, 0.0])])
        .collect();
    plan.waypoints.extend(back);
    let a0 = r.world.plant.anchor0_in_slope().unwrap();
    let dist_from_a0 = |t: [f64; 3]| {
        ((t[0] - a0[0]).powi(2) + (t[1] - a0[1]).powi(2) + (t[2] - a0[2]).powi(2)).sqrt()
    };
    let (out0, tip0) = (r.world.plant.output(), r.world.plant.arm_tip_in_slope());
    let reports = followed(&mut r, &plan);
    // Down: the rock wrapped by the descent's last waypoint.
    let at_bottom = &reports[down - 1];
    assert!(
        common::same_anchor(at_bottom.anchor_in_slope_m, wrap),
        "{at_bottom:?}"
    );
    // Back: pulling from a₀ again, no wrap left, nothing pending.
    let last = reports.last().unwrap();
    assert_eq!(last.anchor_in_slope_m, [0.0, 0.0], "{last:?}");
    assert!(!last.unwrap_pending && !last.wrap_pending, "{last:?}");
    assert_eq!(r.world.plant.wrap_points().count(), 0);
    assert_eq!(r.world.plant.anchor_in_slope(), Some(a0));
    // The tether out: at the start and at the end the whole tether is one straight free
    // segment from a₀, so the spool's count changed by the change of the tip's distance
    // from a₀ and of the stretch, |ΔT| l / EA; the lying 3.8 m came back in full (a lost
    // or doubled lying length would be metres off; a strain mishandled at the wrap, mm).
    let (out1, tip1) = (r.world.plant.output(), r.world.plant.arm_tip_in_slope());
    let ea = r.world.plant.rover().tether_axial_rigidity;
    let geometric = dist_from_a0(tip1) - dist_from_a0(tip0);
    let stretch = (out1.tension - out0.tension).abs() * dist_from_a0(tip1) / ea;
    let counted = out1.spool.0 - out0.spool.0;
    eprintln!(
        "tether out {} → {} m: counted {counted} m, geometric {geometric} m, stretch ≤ {stretch} m",
        out0.spool.0, out1.spool.0
    );
    assert!(
        (counted - geometric).abs() <= stretch + 1e-4,
        "counted {counted} m vs geometric {geometric} m (stretch ≤ {stretch} m)"
    );
    // The tension through the wrap and the unwrap: no cycle-to-cycle change above 5 N. At
    // the unwrap the lying tether's strain (from the wrap, T ≈ 225 N) and the free
    // segment's (T ≈ 219 N) even out over the joined tether: the lying share of it, 3.8 m
    // of 8.8, times their difference, ≈ 2.6 N. A millimetre of tether lost or gained there
    // would jump by EA · 1 mm / 8.8 m ≈ 23 N.
    let (jump, at) = common::largest_tension_step(&r.drain_records().0);
    assert!(
        jump < 5.0,
        "the tension jumped by {jump} N in a cycle at {at} s"
    );
    for w in &reports {
        assert!(
            (w.measured_n - w.predicted_n).abs() < 0.15 * w.predicted_n,
            "{w:?}"
        );
    }
}

#[test]
fn a_reversal_at_speed_stops_at_the_turn() {
    // 0.6 m straight down at 0.3 m/s and back up to the start: the rover must brake in
    // time to stop at the bottom (at the speed ramp's 0.2 m/s² it needs 0.225 m), not
    // overshoot it and leave the return segment by more than the pursuit's bound.
    let mut r = parked(12);
    let plan = axel_hw::executor::PlanInput {
        waypoints: vec![
            wp([-0.3, 0.0]),
            wp([-0.6, 0.0]),
            wp([-0.3, 0.0]),
            wp([0.0, 0.0]),
        ],
        speed_m_s: 0.3,
        first_index: 0,
    };
    followed(&mut r, &plan);
}

#[test]
fn a_fault_while_following_returns_a_quick_stopped_rover() {
    // A drive fault (EMCY) 1 s into a 0.3 m descent: the executor stops following at the
    // trip and returns only when every drive has acknowledged the quick stop, within the
    // supervisor's 20 ms of the fault.
    let mut r = parked(0);
    r.add_fault("emcy@1.0".parse().unwrap());
    let plan = axel_hw::executor::PlanInput {
        waypoints: vec![wp([-0.3, 0.0])],
        speed_m_s: 0.1,
        first_index: 0,
    };
    let reports = axel_hw::executor::execute(&mut r, &plan, 60.0).unwrap();
    assert_eq!(reports.len(), 1);
    assert!(!reports[0].reached, "{reports:?}");
    let trip = r.master.supervisor.tripped().expect("tripped");
    let stopped = r
        .master
        .all_stopped_at()
        .expect("every drive quick-stopped");
    let fault_s = r.outcomes()[0].injected_s;
    assert!(
        trip.t_s >= fault_s && stopped - fault_s <= 0.020,
        "{trip:?} {stopped} {fault_s}"
    );
    // A timeout that is no time is refused, naming it.
    let e = axel_hw::executor::execute(&mut r, &plan, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("timeout per waypoint"), "{e}");
}

/// The first `metres` of a lifted plan's polyline (the last waypoint cut at that length),
/// with the plant's Eq. 5.1 tension as every set-point: the path is the plan's, its
/// tensions are not — the plan predicts ≈ 20–40 N for its tether from a₀ at the start,
/// while the plant's rover hangs on 3 m from its own a₀ 3.8 m up the slope (≈ 220 N; a
/// set-point of 36 N makes the loop fight the hanging rover and the tension swing up to the
/// anchor-margin limit). These tests check the path; `tests/plan_tension.rs` sets the plant
/// up as the plan has it and checks the plan's own tensions.
fn first_metres(full: &axel_hw::executor::PlanInput, metres: f64) -> axel_hw::executor::PlanInput {
    let mut cut = common::first_metres(full, metres);
    for w in &mut cut.waypoints {
        *w = wp(w.p_in_slope_m);
    }
    cut
}

/// Follows `input` from a parked rover and checks it ends where the plan does, after a
/// path that turns across the slope (following x alone would miss it by |y|).
fn follow_across(input: &axel_hw::executor::PlanInput, seed: u64) {
    use axel_hw::executor::{ARRIVAL_M, CROSS_TRACK_BOUND_M};
    let end = input.waypoints.last().unwrap().p_in_slope_m;
    assert!(end[1].abs() > 3.0 * CROSS_TRACK_BOUND_M, "{end:?}");
    let mut r = parked(seed);
    let p0 = r.world.plant.output().p_in_slope();
    followed(&mut r, input);
    let o = r.world.plant.output();
    assert!((o.x - p0[0] - end[0]).hypot(o.y - p0[1] - end[1]) < ARRIVAL_M);
}

#[test]
fn a_planner_plan_is_followed_in_x_and_y() {
    // `axel plan`'s descent on a plain 30° plane, 55 m down the rows and 10 m across
    // (lifted onto the slope by `PlanInput::from_plan`): its first 2 m.
    let t = 30f64.to_radians().tan();
    let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    let plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
    let full = axel_hw::executor::PlanInput::from_plan(&plan, 0.1).unwrap();
    follow_across(&first_metres(&full, 2.0), 8);
}

#[test]
fn a_planner_plan_on_the_synthetic_crater_wall_is_followed_in_x_and_y() {
    // The embedded wall's generator at the size of the CLI's sleeves test (200 m × 1600 m,
    // seed 1): the planner's descent from (110, 1100) to (30, 1300) runs ≈ 20° off the
    // fall line; its first 2 m, on the plant's 30° plane.
    let plan = common::crater_wall_plan();
    let full = axel_hw::executor::PlanInput::from_plan(&plan, 0.1).unwrap();
    follow_across(&first_metres(&full, 2.0), 9);
}

#[test]
fn two_close_corners_are_wrapped_in_turn_where_the_waypoints_name_only_the_second() {
    // The curved plan's arc (its first four waypoints: the arm's tip swings 0.27 m to -y),
    // its tether round two rocks: the first 5 m above the start and 3 cm to -y (the curved
    // plan's), the second 1 m below it and 6 cm to -y, beyond the line from a0 through the
    // first (3.8 cm to -y there) — a chain turning one way, as a plan's tether round two
    // corners of one obstacle. Every waypoint names the second as its anchor (none lies in
    // the first one's reachable set, the wedge between the two lines) and the first as the
    // anchor before it. The line from a0 sweeps the first (its slope to -y reaches 0.8 %
    // before the second's 1.25 %), then the line from the first sweeps the second (3 % off
    // the first's line, reached by 5 %): both wrapped, in that order, and both still held at
    // the end (the tether turns by 2.2 % at the first and 2.5 % at the second, to -y).
    let (r0, mut plan, first) = curved_wrap_plan(false);
    plan.waypoints.truncate(4);
    let second = [first[0] - 1.0, -0.06];
    for w in &mut plan.waypoints {
        w.anchor_in_slope_m = Some(second);
        w.anchors_before = vec![axel_hw::executor::ChainAnchor {
            anchor_in_slope_m: first,
            turn_ccw: None,
        }];
    }
    let a0 = r0.world.plant.anchor0_in_slope().unwrap();
    let held = |r: &SimRover| -> Vec<[f64; 2]> {
        r.world
            .plant
            .wrap_points()
            .map(|p| [p[0] - a0[0], p[1] - a0[1]])
            .collect()
    };
    let mut r = r0;
    let reports = followed(&mut r, &plan);
    let wraps = held(&r);
    assert_eq!(wraps.len(), 2, "{wraps:?}");
    assert!(common::same_anchor(wraps[0], first), "{wraps:?}");
    assert!(common::same_anchor(wraps[1], second), "{wraps:?}");
    assert!(!r.world.plant.wrap_pending());
    let last = reports.last().unwrap();
    assert!(
        common::same_anchor(last.anchor_in_slope_m, second),
        "{last:?}"
    );
    for w in &reports {
        assert!(
            (w.measured_n - w.predicted_n).abs() < 0.15 * w.predicted_n,
            "{w:?}"
        );
    }
    // Told the second alone, the line from a0 sweeps it (at 1.25 %) and the tether runs
    // from a0 straight to it, through the first rock: one wrap of the two.
    for w in &mut plan.waypoints {
        w.anchors_before.clear();
    }
    let mut twin = curved_wrap_plan(false).0;
    followed(&mut twin, &plan);
    let wraps = held(&twin);
    assert_eq!(wraps.len(), 1, "{wraps:?}");
    assert!(common::same_anchor(wraps[0], second), "{wraps:?}");
}
