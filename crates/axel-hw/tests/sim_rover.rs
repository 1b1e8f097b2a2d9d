//! The real master against the simulated drives, load cell and anchor over the virtual bus,
//! with axel-dyn's Axel 2 as the plant: start-up by SDO, the tension loop on the plant, the
//! supervisor's reaction to each fault kind, restart only by fault reset.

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
            })
            .collect(),
        speed_m_s: 0.1,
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

#[test]
fn a_waypoint_off_the_fall_line_is_followed_along_it_and_its_offset_reported() {
    use axel_hw::executor::{PlanInput, Waypoint, execute};
    // A plan that turns across the slope (as `axel plan`'s do): 0.1 m down, then 0.3 m
    // across. The plant has no differential steering (one wheel mode for both wheels), so
    // the executor can only follow the down-slope coordinate: it arrives there and says how
    // far across it did not go, rather than claiming the turn.
    let plan = PlanInput {
        waypoints: vec![
            Waypoint {
                p_in_slope_m: [-0.1, 0.0],
                tension_n: 250.0,
            },
            Waypoint {
                p_in_slope_m: [-0.1, 0.3],
                tension_n: 250.0,
            },
        ],
        speed_m_s: 0.1,
    };
    let mut r = parked(6);
    let x0 = r.world.plant.output().x;
    let reports = execute(&mut r, &plan, 5.0).unwrap();
    assert_eq!(reports.len(), 2);
    assert!(reports.iter().all(|w| w.reached), "{reports:?}");
    assert_eq!(reports[0].y_not_followed_m, 0.0);
    assert_eq!(reports[1].y_not_followed_m, 0.3);
    let moved = r.world.plant.output().x - x0;
    assert!(
        (moved + 0.1).abs() < axel_hw::executor::ARRIVAL_M,
        "{moved}"
    );
}
