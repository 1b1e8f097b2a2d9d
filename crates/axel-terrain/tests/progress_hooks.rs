//! The progress/cancel hooks of synthesis and detection: the reports are ordered, end at the
//! total, change nothing in the result; a `Break` stops the work early with `Cancelled`.

use std::ops::ControlFlow;
use std::sync::Mutex;

use axel_terrain::{
    DetectionParams, PlaneParams, TerrainError, TerrainModel, WallParams, detect_obstacles,
    detect_obstacles_with, synthetic_wall, synthetic_wall_with,
};

fn small_wall() -> WallParams {
    WallParams {
        width_m: 200.0,
        length_m: 1_000.0,
        crest_y_m: 100.0,
        depth_m: 300.0,
        ..WallParams::default()
    }
}

/// The reports a hook heard, checked: first (0, total), never decreasing, last (total, total).
fn check_reports(seen: &[(usize, usize)], expect_total: usize) {
    assert_eq!(seen.first(), Some(&(0, expect_total)), "{seen:?}");
    assert_eq!(seen.last(), Some(&(expect_total, expect_total)), "{seen:?}");
    assert!(seen.iter().all(|&(_, t)| t == expect_total));
    assert!(seen.windows(2).all(|w| w[0].0 <= w[1].0), "{seen:?}");
}

/// A hook that records every report.
fn recorder(seen: &Mutex<Vec<(usize, usize)>>) -> impl Fn(usize, usize) -> ControlFlow<()> + Sync {
    move |d, t| {
        seen.lock().unwrap().push((d, t));
        ControlFlow::Continue(())
    }
}

/// A hook that counts its calls and asks to stop once `done` reaches `at`.
fn stop_at(at: usize, calls: &Mutex<usize>) -> impl Fn(usize, usize) -> ControlFlow<()> + Sync {
    move |done, _| {
        *calls.lock().unwrap() += 1;
        if done >= at {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

#[test]
fn synthesis_reports_every_band_and_gives_the_same_bytes() {
    let params = small_wall();
    let seen = Mutex::new(Vec::new());
    let hook = recorder(&seen);
    let hooked = synthetic_wall_with(&params, Some(&hook)).unwrap();
    let plain = synthetic_wall(&params).unwrap();
    assert_eq!(hooked, plain);
    let seen = seen.lock().unwrap().clone();
    // 1,000 rows in bands of 64 = 16 bands, plus the feature layout.
    check_reports(&seen, 17);
    assert_eq!(seen.len(), 18);
}

#[test]
fn synthesis_stops_when_the_hook_breaks() {
    let params = WallParams {
        length_m: 20_000.0,
        ..small_wall()
    };
    let calls = Mutex::new(0usize);
    let hook = stop_at(3, &calls);
    let err = synthetic_wall_with(&params, Some(&hook)).unwrap_err();
    assert!(
        matches!(err, TerrainError::Cancelled { what: "synthesis" }),
        "{err}"
    );
    // 313 bands in all: after the break only the bands already running finish.
    let calls = *calls.lock().unwrap();
    assert!(
        calls < 4 + 2 * rayon::current_num_threads() + 2,
        "{calls} calls"
    );
}

#[test]
fn detection_reports_every_band_and_gives_the_same_map() {
    let dem = synthetic_wall(&small_wall()).unwrap();
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let params = DetectionParams::default();
    let seen = Mutex::new(Vec::new());
    let hook = recorder(&seen);
    let hooked = detect_obstacles_with(&dem, &model, &params, Some(&hook)).unwrap();
    let plain = detect_obstacles(&dem, &model, &params).unwrap();
    assert_eq!(hooked.labels(), plain.labels());
    assert_eq!(hooked.obstacles(), plain.obstacles());
    assert_eq!(hooked.stats(), plain.stats());
    let seen = seen.lock().unwrap().clone();
    // 1,000 rows in bands of 96 = 11 bands, then bridging, grouping, labelling.
    check_reports(&seen, 14);
    assert_eq!(seen.len(), 15);
}

#[test]
fn detection_stops_when_the_hook_breaks() {
    let dem = synthetic_wall(&WallParams {
        length_m: 6_000.0,
        ..small_wall()
    })
    .unwrap();
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let calls = Mutex::new(0usize);
    let hook = stop_at(2, &calls);
    let err =
        detect_obstacles_with(&dem, &model, &DetectionParams::default(), Some(&hook)).unwrap_err();
    assert!(
        matches!(
            err,
            TerrainError::Cancelled {
                what: "obstacle detection"
            }
        ),
        "{err}"
    );
    // 63 scan bands in all: after the break only the bands already running finish.
    let calls = *calls.lock().unwrap();
    assert!(
        calls < 3 + 2 * rayon::current_num_threads() + 2,
        "{calls} calls"
    );
}
