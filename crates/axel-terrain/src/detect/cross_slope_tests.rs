//! Detection on cross-sloped ground (issue 21): Definition 4.4 measures against the row's
//! plane (slope ∂z/∂y only), so a plane that also rises across the rows is tilted against it;
//! past the edge below the scan measures such rows against the ground's own plane
//! (`compat::cross_tilt`). Tests only.
//!
//! The analytic edge: a plane z = y tan α + x tan β makes the angle γ with the row plane of
//! slope α where tan γ = tan β cos α, and a segment lying in it makes at most γ with the row
//! plane, so d / ‖p2 − p1‖ ≤ sin γ for every pair of its points. Hence no pair of a clean
//! plane is compatible while γ < θ_max (β < 44.1° on a 30° wall with θ_max = 40°), and
//! x-adjacent points are compatible once sin β cos α > sin θ_max (β > 47.9° there): the row
//! plane then saw the whole plane as obstacles. Ground that steep across is steeper than
//! θ_max in truth (49° at β = 44.1°); the scan now measures such rows against the ground's own
//! plane, where a clean plane has no pair and a box's wall counts by its angle to that plane
//! (on 1 m cells a 1 m box on ground past the edge is no obstacle by the definition: its wall,
//! spread over a cell that itself rises most of a metre, leaves the plane at about 20°).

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

/// A plane `down_deg` down the rows and `cross_deg` across them on cells of `cell_m`, with an
/// optional box `height_m` tall on the cells [c0, c1) × [r0, r1).
fn cross_sloped_cells(
    down_deg: f64,
    cross_deg: f64,
    cell_m: f64,
    block: Option<([usize; 4], f64)>,
) -> Dem {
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
            ((r as f64 * ta + c as f64 * tb) * cell_m + lift) as f32
        })
        .collect();
    Dem::new(w, h, cell_m, cell_m, z).unwrap()
}

/// Past the edge (β > 44.1° on a 30° wall, θ_max = 40°) the row plane saw a clean plane as
/// obstacles (at β = 48.9° more than 90 % of its points compatible: x-adjacent points are,
/// once sin β cos α > sin θ_max); such rows are measured against their own plane with the
/// cross slope, and a clean plane has no compatible pair at all.
#[test]
fn past_the_analytic_edge_a_clean_plane_has_no_obstacles() {
    let (a, t) = (30f64.to_radians(), 40f64.to_radians());
    let edge_deg = (t.tan() / a.cos()).atan().to_degrees();
    assert!((edge_deg - 44.1).abs() < 0.05, "edge {edge_deg}");
    let adjacent_deg = (t.sin() / a.cos()).asin().to_degrees();
    for cross_deg in [edge_deg + 1.0, adjacent_deg + 1.0, 60.0] {
        let map = detect(&cross_sloped(30.0, cross_deg, None));
        assert!(
            map.is_empty() && map.stats().compatible_points == 0,
            "{cross_deg:.1} deg across: {} obstacles, {} compatible points",
            map.len(),
            map.stats().compatible_points
        );
    }
}

/// A box past the edge that Definition 4.4 counts against the ground's own plane is found. On
/// a plane 10° down the rows and 42° across (tan γ = tan 42° cos 10° = 0.887 > tan 40°: past
/// the edge; true slope 42.5°), with 0.1 m cells, a 1 m box's downhill wall joins the ground
/// cell before it to the box's top 0.1 m across: that segment leaves the plane at
/// asin(d / ‖p2 − p1‖) = 42.3° > θ_max with d = 0.74 m between H_min and H_max (closed form
/// below). (A 1 m box on 1 m cells there is no obstacle by the definition: its wall, spread
/// over a cell that itself rises 0.9 m, leaves the plane at 20°.)
#[test]
fn past_the_analytic_edge_a_box_the_definition_counts_is_found() {
    let (down, cross, cell) = (10f64, 42f64, 0.1);
    let (ta, tb) = (down.to_radians().tan(), cross.to_radians().tan());
    let params = DetectionParams::default();
    assert!(tb * down.to_radians().cos() > params.theta_max_rad.tan());
    // The wall's pair, from scratch: the plane's upward normal (−tan β, tan α, 1) (z falls with
    // y at α, rises with x at β), the segment (0.1, 0, 0.1 tan β + 1).
    let m = (1.0 + ta * ta + tb * tb).sqrt();
    let v = [cell, 0.0, cell * tb + 1.0];
    let d = (-tb * v[0] + ta * v[1] + v[2]) / m;
    let ratio = d / (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    assert!(d > params.h_min_m && d < params.h_max_m && ratio > params.theta_max_rad.sin());
    assert!(
        (ratio.asin().to_degrees() - 42.3).abs() < 0.1,
        "{}",
        ratio.asin().to_degrees()
    );
    let clean = detect(&cross_sloped_cells(down, cross, cell, None));
    assert!(clean.is_empty(), "{:?}", clean.stats());
    let block = [60, 70, 40, 50];
    let map = detect(&cross_sloped_cells(down, cross, cell, Some((block, 1.0))));
    assert_eq!(map.len(), 1, "{:?}", map.stats());
    let ob = &map.obstacles()[0];
    assert_eq!(ob.class, ObstacleClass::Positive);
    assert_eq!(map.label(60, 45), Some(ob.id));
    // The box and the ground round it that pairs with its top, not a swath of the plane: a
    // ground point compatible with a top point lies within d / sin θ_max = 1.15 m of it (3-D,
    // so also across the map), d = 0.74 m the top's height off the plane: inside the box grown
    // by 12 cells.
    let reach = (d / params.theta_max_rad.sin() / cell).ceil() as usize;
    assert_eq!(reach, 12);
    for r in 0..90 {
        for c in 0..120 {
            if map.label(c, r) == Some(ob.id) {
                assert!(
                    (block[0] - reach..block[1] + reach).contains(&c)
                        && (block[2] - reach..block[3] + reach).contains(&r),
                    "({c}, {r}) labelled, {} cells",
                    ob.cells
                );
            }
        }
    }
    assert!(ob.cells >= 100, "{} cells", ob.cells);
}
