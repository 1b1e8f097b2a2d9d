use axel_hw::config::RoverConfig;
use axel_hw::sim::rover::{SimOptions, SimRover};

#[test]
fn explore() {
    let t0 = std::time::Instant::now();
    let mut r = SimRover::new(RoverConfig::axel2(), SimOptions::default()).unwrap();
    eprintln!("setup {:?} now {:?}", t0.elapsed(), r.now());
    for _ in 0..30 {
        r.run(0.1).unwrap();
        let s = r.sample();
        eprintln!("t={:.2} T={:.1} Ttrue={:.1} x={:.3} tether={:.3} rate={:.3} v={:?} st={:?} trip={:?}", s.t, s.tension_n, s.tension_true_n, s.x_m, s.tether_m, s.spool_rate, s.drive_velocities, s.drive_states[0], r.master.supervisor.tripped());
    }
    eprintln!("total {:?}", t0.elapsed());
}
