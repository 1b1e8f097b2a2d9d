//! Temporary: a Fig. 4.19-like picture of the synthetic wall's sleeves.
use axel_plan::*;
use axel_terrain::*;
fn main() {
    let dem = synthetic_wall(&WallParams { length_m: 5_000.0, ..WallParams::default() }).unwrap();
    let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
    let map = detect_obstacles(&dem, &model, &DetectionParams::default()).unwrap();
    let (a, g) = ([550.0, 1100.0], [500.0, 4700.0]);
    let region = Region::from_obstacles(&map, 0.0, a, g, RegionOptions::default()).unwrap();
    let btm = region.triangulate().unwrap();
    let sleeves: Vec<_> = btm.sleeves(a, g).unwrap().take(3).collect();
    let shps: Vec<_> = sleeves.iter().map(|s| s.shp(&btm).unwrap()).collect();
    write_png(std::path::Path::new("/tmp/fig419.png"), &btm, &sleeves[..1], &shps[..1], 0.25, true).unwrap();
    // A zoom: the region around the goal.
    let sub: Vec<_> = btm.triangles().iter().enumerate().filter(|(_, t)| t.iter().all(|&v| { let p = btm.points()[v as usize]; p[1] > 4400.0 })).count().to_string().chars().collect();
    println!("{} triangles near goal; anchors {:?}", sub.iter().collect::<String>(), shps[0].anchors);
}
