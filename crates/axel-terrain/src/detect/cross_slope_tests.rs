//! Detection on cross-sloped ground (issue 21): Definition 4.4 measures against the row's
//! plane (slope ∂z/∂y only), so a plane that also rises across the rows is tilted against it.
//! Tests only.
//!
//! The analytic edge: a plane z = y tan α + x tan β makes the angle γ with the row plane of
//! slope α where tan γ = tan β cos α, and a segment lying in it makes at most γ with the row
//! plane, so d / ‖p2 − p1‖ ≤ sin γ for every pair of its points. Hence no pair of a clean
//! plane is compatible while γ < θ_max (β < 44.1° on a 30° wall with θ_max = 40°), and
//! x-adjacent points are compatible once sin β cos α > sin θ_max (β > 47.9° there): the row
//! plane then sees the whole plane as obstacles. Ground that steep across is steeper than
//! θ_max in truth (49° at β = 44.1°), so the rover cannot be on it in the first place.

use super::*;
use crate::{PlaneParams, TerrainModel};

/// A plane `down_deg` down the rows and `cross_deg` across them (rising with x), with an
/// optional box `height_m` tall on the cells [c0, c1) × [r0, r1).
fn cross_sloped(down_deg: f64, cross_deg: f64, block: Option<([usize; 4], f64)>) -> Dem {
    let (w, h) = (120, 90);
    let (ta, tb) = (-down_deg.to_radians().tan(), cross_deg.to_radians().tan());
    let z = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            let lift = block.map_or(0.0, |([c0, c1, r0, r1], dz)| {
                if (c0..c1).contains(&c) && (r0..r1).contains(&r) {
                    dz
                } else {
                    0.0
                }
            });
            (r as f64 * ta + c as f64 * tb + lift) as f32
        })
        .collect();
    Dem::new(w, h, 1.0, 1.0, z).unwrap()
}

fn detect(dem: &Dem) -> ObstacleMap {
    let model = TerrainModel::new(dem, &PlaneParams::default()).unwrap();
    detect_obstacles(dem, &model, &DetectionParams::default()).unwrap()
}

#[test]
fn clean_cross_sloped_planes_have_no_obstacles() {
    for cross_deg in [15.0, 30.0, 43.0] {
        let map = detect(&cross_sloped(30.0, cross_deg, None));
        assert!(
            map.is_empty(),
            "30 deg down, {cross_deg} deg across: {} obstacles, {} compatible points",
            map.len(),
            map.stats().compatible_points
        );
    }
}

#[test]
fn a_one_metre_box_on_cross_sloped_ground_is_found() {
    let block = [60, 61, 45, 46];
    for cross_deg in [15.0, 30.0] {
        let map = detect(&cross_sloped(30.0, cross_deg, Some((block, 1.0))));
        assert_eq!(map.len(), 1, "{cross_deg} deg across: {:?}", map.stats());
        let ob = &map.obstacles()[0];
        assert_eq!(ob.class, ObstacleClass::Positive, "{cross_deg} deg across");
        assert_eq!(map.label(60, 45), Some(ob.id), "{cross_deg} deg across");
        // The group is the box and cells next to it, not a swath of the plane.
        assert!(ob.cells <= 25, "{cross_deg} deg across: {} cells", ob.cells);
    }
}

#[test]
fn past_the_analytic_edge_the_row_plane_sees_the_whole_plane_as_obstacle() {
    let (a, t) = (30f64.to_radians(), 40f64.to_radians());
    let edge_deg = (t.tan() / a.cos()).atan().to_degrees();
    assert!((edge_deg - 44.1).abs() < 0.05, "edge {edge_deg}");
    let adjacent_deg = (t.sin() / a.cos()).asin().to_degrees();
    // Below the edge nothing (above); past the x-adjacent onset, every point is compatible.
    let map = detect(&cross_sloped(30.0, adjacent_deg + 1.0, None));
    let points = 120 * 90;
    assert!(
        map.stats().compatible_points > points * 9 / 10,
        "{} of {points} points compatible at {:.1} deg across",
        map.stats().compatible_points,
        adjacent_deg + 1.0
    );
}
