//! Calibration of the embedded crater wall against the thesis (§4.7, Fig. 4.16): with the
//! thesis's parameters (H_min = 0.1 m, H_max = 3 m, θ_max = 40°) the region y ∈ [1 km, 5 km]
//! holds 1,000–2,000 obstacle groups, 15–35 % of them positive (the thesis found almost
//! 1,500, about 25 % positive). Issues 2 (generator) and 3 (detection) meet here.
//!
//! What this test is, honestly: a REGRESSION GUARD, not an independent check against the
//! thesis. The generator's crater density and rock cover were tuned until this very count
//! landed in this band, so passing it says the generator and the detector have not drifted
//! from that tuning; it does not say the synthetic wall is Shackleton. The count checked is
//! the merged obstacle groups (Fig. 4.16's "distinct obstacle groups"); Definition 4.3's
//! components (chains of compatible pairs, before segments, bridging and the fill merge
//! touching ones) are printed beside it: every chain lies in one group and every group
//! holds a chain, so there are at least as many components as groups, and the two are
//! different figures: never compare one with the other's number in the thesis.
//!
//! The whole default wall is generated (12M points) and its rows from y = 1 km to 5 km
//! detected, as `axel detect --y-range 1000:5000` does. About 10 s in a debug build.

use axel_terrain::{
    DetectionParams, PlaneParams, TerrainModel, WallParams, detect_obstacles, synthetic_wall,
};

#[test]
fn wall_from_1_to_5_km_holds_the_thesis_obstacle_groups() {
    let dem = synthetic_wall(&WallParams::default()).expect("default wall");
    let row = |y_m: f64| ((y_m - dem.origin_m()[1]) / dem.cell_y_m()).round() as usize;
    let (r0, r1) = (row(1000.0), row(5000.0));
    let band = dem
        .window(0, r0, dem.width(), r1 - r0)
        .expect("rows 1-5 km");
    let model = TerrainModel::new(&band, &PlaneParams::default()).expect("planes");
    let map = detect_obstacles(&band, &model, &DetectionParams::default()).expect("detect");
    let groups = map.len();
    let positive = map.positive_count() as f64 / groups.max(1) as f64;
    eprintln!(
        "y in [1, 5] km: {groups} obstacle groups ({} Definition 4.3 components), {:.1} % positive, {} obstacle cells",
        map.pair_components(),
        100.0 * positive,
        map.obstacle_cells()
    );
    assert!((1000..=2000).contains(&groups), "{groups} groups");
    assert!(map.pair_components() >= groups);
    assert!(
        (0.15..=0.35).contains(&positive),
        "{:.1} % positive",
        100.0 * positive
    );
}
