//! The region from axel-terrain's obstacle map: a small synthetic wall through detection,
//! outlines, region, BTM and sleeves.

use axel_plan::{Region, RegionFromObstacles, RegionOptions};
use axel_terrain::{
    DetectionParams, ObstacleClass, PlaneParams, TerrainModel, WallParams, detect_obstacles,
    synthetic_wall,
};

#[test]
fn region_from_a_small_wall() {
    let dem = synthetic_wall(&WallParams {
        width_m: 200.0,
        length_m: 600.0,
        crest_y_m: 100.0,
        ..WallParams::default()
    })
    .unwrap();
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let map = detect_obstacles(&dem, &model, &DetectionParams::default()).unwrap();
    let (a, g) = ([110.0, 150.0], [90.0, 550.0]);
    let outlines = map.outlines(0.0).unwrap();
    let region = Region::from_outlines(&map, &outlines, a, g, RegionOptions::default()).unwrap();
    let rep = region.report();
    // Every positive outline meeting the band is given; none negative.
    let band = |o: &&axel_terrain::Outline| o.vertices.iter().any(|p| p[1] > 149.0 && p[1] < 551.0);
    let positive_in_band = outlines
        .iter()
        .filter(|o| o.class == ObstacleClass::Positive)
        .filter(band)
        .count();
    assert!(
        positive_in_band > 0,
        "the small wall has positive obstacles in the band"
    );
    assert!(
        rep.holes_given >= positive_in_band,
        "{rep:?} vs {positive_in_band}"
    );
    assert_eq!(
        rep.holes_kept + rep.merged_into_border + rep.dropped_outside,
        rep.holes_given - rep.holes_merged + rep.merged_groups
    );
    let ids: Vec<_> = region
        .hole_obstacle_ids()
        .iter()
        .map(|i| i.unwrap())
        .collect();
    assert!(ids.iter().all(|&id| {
        map.obstacle(id)
            .is_some_and(|o| o.class == ObstacleClass::Positive)
    }));
    let btm = region.triangulate().unwrap();
    assert!((btm.area() - region.area()).abs() <= 1e-9 * region.area());
    let mut search = btm.sleeves(a, g).unwrap();
    let s = search.next().expect("a sleeve");
    let shp = s.shp(&btm).unwrap();
    assert!(shp.length_m >= 400.0_f64.hypot(20.0) - 1e-9);
    assert!(
        shp.anchors
            .iter()
            .all(|x| x.obstacle_id.is_some() || x.hole.is_none())
    );
}
