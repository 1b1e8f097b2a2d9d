//! What the axel-hw integration tests share: a real planner plan on the synthetic crater wall.

/// The planner's plan on the embedded wall's generator at the size of the CLI's sleeves test
/// (200 m × 1600 m, seed 1) from (110, 1100) to (30, 1300): a descent ≈ 20° off the fall
/// line.
pub fn crater_wall_plan() -> axel_plan::Plan {
    let params = axel_terrain::WallParams {
        width_m: 200.0,
        length_m: 1600.0,
        seed: 1,
        ..axel_terrain::WallParams::default()
    };
    let dem = axel_terrain::synthetic_wall(&params).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    planner.plan([110.0, 1100.0], [30.0, 1300.0]).unwrap()
}
