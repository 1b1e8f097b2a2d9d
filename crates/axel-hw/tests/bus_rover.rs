//! The master on a bus as the executor's `RoverIo` ([`BusRover`], pose by wheel odometry)
//! driving the simulated devices over CANopen, in simulated time ([`SimulatedBus`]): the
//! code of `axel hw run --plan`, deterministic and independent of the machine's load.
//! Checked against the plant's own wheels and truth, which the master never sees.

use axel_hw::config::RoverConfig;
use axel_hw::executor::{self, ARRIVAL_M, CROSS_TRACK_BOUND_M, PlanInput, RoverIo};
use axel_hw::realtime::BusRover;
use axel_hw::sim::rover::{RPDO_TIMEOUT, SimOptions, SimulatedBus, World};

/// The plan of `cli_hw`'s `sim_follows_a_plan_and_compares_tension`: 10 cm down-slope,
/// then 10 cm more and 5 cm across.
const PLAN: &str = r#"{"speed_m_s": 0.1, "waypoints": [
    {"p_in_slope_m": [-0.1, 0.0], "tension_n": 230.0},
    {"p_in_slope_m": [-0.2, 0.05], "tension_n": 260.0}]}"#;

#[test]
fn the_master_follows_a_plan_by_wheel_odometry_on_the_simulated_devices() {
    let cfg = RoverConfig::axel2();
    let world = World::new(&cfg, &SimOptions::default(), RPDO_TIMEOUT).unwrap();
    let p0 = world.plant.output().p_in_slope();
    let plan = PlanInput::from_json(PLAN).unwrap();
    let mut rover = BusRover::start(SimulatedBus::new(world), cfg, None, None).unwrap();
    let reports = executor::execute(&mut rover, &plan, 20.0).unwrap();
    assert_eq!(reports.len(), 2, "{reports:?}");
    for (k, w) in reports.iter().zip(&plan.waypoints) {
        // Reached by odometry, followed within the pure pursuit's bound, the tension loop
        // within the ±15 % of the simulated rover's test.
        assert!(k.reached, "{k:?}");
        let (p, at) = (k.p_in_slope_m, w.p_in_slope_m);
        assert!((p[0] - at[0]).hypot(p[1] - at[1]) < ARRIVAL_M, "{k:?}");
        assert!(k.max_cross_track_m <= CROSS_TRACK_BOUND_M, "{k:?}");
        assert!(
            (k.measured_n - w.tension_n).abs() < 0.15 * w.tension_n,
            "{k:?}"
        );
        // A real rover does not sense its wraps: the plan's word, a₀, not measured.
        assert_eq!(k.anchor_in_slope_m, [0.0, 0.0]);
        assert!(!k.anchor_measured);
    }
    assert!(
        rover.master.events().is_empty(),
        "{:?}",
        rover.master.events()
    );
    // The odometry is the plant's own wheels: the angles that came over CANopen (position
    // actual, 1 mrad) are the plant's, and so is the pose they integrate to.
    let truth = rover.transport().world.plant.output();
    for (i, got) in rover.master.wheel_angles_rad.iter().enumerate() {
        let got = got.expect("wheel positions came");
        assert!(
            (got - truth.wheels[i].0).abs() < 2e-3,
            "wheel {i}: {got} vs {truth:?}"
        );
    }
    // Against the plant's truth, which the master never sees: the rover went down-slope past
    // the first waypoint and across to +y. (Not where the odometry says: turning while the
    // tether pulls, the plant's wheels slip — its power-dissipation model — and wheel
    // odometry cannot see it; on this plan it drifted by about 7 cm and 0.15 rad.)
    let t = [truth.x - p0[0], truth.y - p0[1]];
    let o = rover.pose().p_in_slope_m;
    assert!(
        t[0] < plan.waypoints[0].p_in_slope_m[0],
        "odometry {o:?}, truth {t:?}"
    );
    assert!(t[1] > 0.0, "odometry {o:?}, truth {t:?}");
    // Shut down at the end: the drives' own states.
    let (master, _) = rover.shut_down().unwrap();
    assert!(
        master
            .drives
            .iter()
            .all(|d| d.state == axel_hw::canopen::cia402::State::ReadyToSwitchOn),
        "{:?}",
        master.drives
    );
}
