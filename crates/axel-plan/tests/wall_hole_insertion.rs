//! The local BTM update (`Btm::insert_holes`) on the embedded wall's region, as the planner
//! builds it: squares along the straight line from the §4.7 anchor to the goal that touch a
//! detected obstacle are refused by name, the others inserted at once, and the result is the
//! CDT of a full rebuild (by the tie rule of axel-geom's `tests/btm_update.rs`, whose CDT
//! comparison this test shares).

#[path = "../../axel-geom/tests/common/cdt.rs"]
mod cdt;

use axel_plan::{GeomError, Region, RegionOptions};
use cdt::{Pt, assert_same_cdt, rect, rings_of};

#[test]
fn the_embedded_walls_region() {
    let dem = axel_terrain::synthetic_wall(&axel_terrain::WallParams::default()).unwrap();
    let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
    let set = planner
        .sleeves([550.0, 1100.0], [500.0, 4700.0], 1)
        .unwrap();
    let (outer, old) = rings_of(&set.btm);
    // Squares of 6 m along the straight line; those that touch a detected obstacle are refused
    // by name, the others inserted, all at once, and compared with a full rebuild.
    let mut fresh = Vec::new();
    let mut refused = 0;
    for k in 1..12 {
        let t = f64::from(k) / 12.0;
        let c = [550.0 - 50.0 * t + 0.37, 1100.0 + 3600.0 * t + 0.29];
        let sq = rect(c[0] - 3.0, c[1] - 3.0, c[0] + 3.0, c[1] + 3.0);
        let mut probe = set.btm.clone();
        match probe.insert_holes(&[(None, sq.clone())]) {
            Ok(_) => fresh.push(sq),
            Err(GeomError::HoleTouches { by, .. }) => {
                assert!(by.starts_with("obstacle "), "{by}");
                refused += 1;
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(
        fresh.len() >= 6,
        "only {} of 11 squares free ({refused} refused)",
        fresh.len()
    );
    let mut btm = set.btm.clone();
    let list: Vec<(Option<u32>, Vec<Pt>)> = fresh
        .iter()
        .enumerate()
        .map(|(i, h)| (Some(10_000 + i as u32), h.clone()))
        .collect();
    btm.insert_holes(&list).unwrap();
    let mut all = old;
    all.extend(fresh.iter().cloned());
    let rebuilt = Region::new(&outer, all, RegionOptions::default())
        .unwrap()
        .triangulate()
        .unwrap();
    assert_same_cdt(&btm, &rebuilt, false);
    assert_eq!(
        btm.hole_obstacle_id(btm.hole_count() - 1),
        Some(10_000 + fresh.len() as u32 - 1)
    );
}
