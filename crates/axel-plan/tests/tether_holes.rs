//! Tether holes versus rover obstacles, and the region traced exactly on the grid (issue:
//! corridors and the tether on real terrain). Oracles: hand-built DEMs whose obstacles are known
//! by construction, and a brute-force flood fill of the free cells for the traced area.

use axel_plan::{PlanError, PlanParams, Planner, RegionFromObstacles};
use axel_terrain::Dem;

const SLOPE_DEG: f64 = 25.0;

/// A plane falling with y at 25° plus `bump(x, y)` metres, 1 m cells.
fn dem(w: usize, h: usize, bump: impl Fn(f64, f64) -> f64) -> Dem {
    sloped_dem(w, h, SLOPE_DEG, bump)
}

/// A plane falling with y at `slope_deg` plus `bump(x, y)` metres, 1 m cells.
fn sloped_dem(w: usize, h: usize, slope_deg: f64, bump: impl Fn(f64, f64) -> f64) -> Dem {
    let t = slope_deg.to_radians().tan();
    Dem::from_fn(w, h, 1.0, 1.0, |x, y| -y * t + bump(x, y)).unwrap()
}

fn in_box(x: f64, y: f64, b: [f64; 4]) -> bool {
    x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3]
}

fn exact() -> PlanParams {
    PlanParams {
        outline_tolerance_m: 0.0,
        ..PlanParams::default()
    }
}

/// The planner on `dem` with exact outlines and the snag height `snag_m`.
fn with_snag(dem: &Dem, snag_m: f64) -> Planner {
    Planner::new(
        dem,
        PlanParams {
            snag_height_m: snag_m,
            ..exact()
        },
    )
    .unwrap()
}

/// Free cells of the 4-connected component of `start` among rows `r0..=r1` (brute force).
fn free_component(planner: &Planner, start: (usize, usize), r0: usize, r1: usize) -> usize {
    let holes = planner.tether_holes();
    let w = holes.width();
    let mut seen = vec![false; w * (r1 - r0 + 1)];
    let mut stack = vec![start];
    let mut n = 0;
    while let Some((c, r)) = stack.pop() {
        if r < r0 || r > r1 || c >= w || holes.is_hole(c, r) || seen[(r - r0) * w + c] {
            continue;
        }
        seen[(r - r0) * w + c] = true;
        n += 1;
        stack.extend([
            (c + 1, r),
            (c.wrapping_sub(1), r),
            (c, r + 1),
            (c, r.wrapping_sub(1)),
        ]);
    }
    n
}

/// A U-shaped rock open down-slope whose arms cross the band's top border, the anchor in its
/// bay: a convex hull of the rock (clipped to the band) would swallow the anchor; the traced
/// region keeps the bay, and its area is exactly the anchor's free component.
#[test]
fn a_crescent_across_the_border_keeps_its_bay() {
    let u = |x: f64, y: f64| {
        let bar = in_box(x, y, [40.0, 60.0, 3.0, 6.0]);
        let left = in_box(x, y, [40.0, 43.0, 3.0, 16.0]);
        let right = in_box(x, y, [57.0, 60.0, 3.0, 16.0]);
        if bar || left || right { 2.0 } else { 0.0 }
    };
    let dem = dem(100, 80, u);
    let planner = Planner::new(&dem, exact()).unwrap();
    let (anchor, goal) = ([50.0, 10.0], [50.0, 70.0]);
    // What the convex hull of the border piece does (the polygon path, from the outlines): the
    // anchor falls inside the wedge. The traced region (also `Region::from_obstacles`) keeps it.
    let outlines = planner.obstacles().outlines(0.0).unwrap();
    let old = axel_plan::Region::from_outlines(
        planner.obstacles(),
        &outlines,
        anchor,
        goal,
        axel_plan::RegionOptions::default(),
    )
    .and_then(|r| Ok(r.triangulate()?));
    let traced = axel_plan::Region::from_obstacles(
        planner.obstacles(),
        0.0,
        anchor,
        goal,
        axel_plan::RegionOptions::default(),
    )
    .unwrap()
    .triangulate()
    .unwrap();
    assert!(traced.locate(anchor).is_some());
    assert!(
        old.as_ref().map_or(true, |b| b.locate(anchor).is_none()),
        "the hull region kept the bay"
    );
    let set = planner.sleeves(anchor, goal, 1).unwrap();
    assert_eq!(set.sleeves.len(), 1);
    // Band: rows 9..=71 (one row of margin each side).
    let cells = free_component(&planner, (50, 10), 9, 71);
    let area = set.btm.area();
    assert!(
        (area - cells as f64).abs() < 1e-6,
        "traced area {area} m² vs {cells} free cells"
    );
    assert!(set.region.merged_into_border >= 1);
    // The rock's arms are in the band, the rover obstacle mask agrees.
    assert!(planner.terrain().blocked(41, 12));
    assert!(planner.tether_holes().is_hole(41, 12));
}

/// Simplifying the traced rings only takes area away, and not more than the tolerance along
/// the boundary.
#[test]
fn simplification_only_shrinks_the_region() {
    let rocks = |x: f64, y: f64| {
        let d = ((x - 30.0).powi(2) + (y - 40.0).powi(2)).sqrt();
        let e = ((x - 70.0).powi(2) + (y - 30.0).powi(2)).sqrt();
        if d < 6.5 || e < 4.5 { 2.0 } else { 0.0 }
    };
    let dem = dem(100, 80, rocks);
    let (anchor, goal) = ([50.0, 5.0], [50.0, 70.0]);
    let exact_area = Planner::new(&dem, exact())
        .unwrap()
        .sleeves(anchor, goal, 1)
        .unwrap()
        .btm
        .area();
    let tol = 1.0;
    let params = PlanParams {
        outline_tolerance_m: tol,
        ..PlanParams::default()
    };
    let set = Planner::new(&dem, params)
        .unwrap()
        .sleeves(anchor, goal, 1)
        .unwrap();
    let area = set.btm.area();
    // The two discs' perimeters bound what a tolerance of 1 m can cut.
    let cut_bound = tol * 2.0 * std::f64::consts::PI * (7.5 + 5.5);
    assert!(area <= exact_area + 1e-9, "{area} > {exact_area}");
    assert!(
        area >= exact_area - cut_bound,
        "{area} < {exact_area} - {cut_bound}"
    );
    assert!(set.region.vertices_kept < set.region.vertices_traced);
}

/// A diagonal rock across the band's corner: the hull piece used to abort the plan
/// (ObstacleSplitsRegion); the traced region goes around it.
#[test]
fn a_diagonal_rock_across_a_corner_is_clipped_exactly() {
    let diag = |x: f64, y: f64| {
        let along = (x + y) / std::f64::consts::SQRT_2;
        let across = (x - y).abs() / std::f64::consts::SQRT_2;
        if across < 2.0 && along < 30.0 {
            2.0
        } else {
            0.0
        }
    };
    let dem = dem(60, 60, diag);
    let planner = Planner::new(&dem, exact()).unwrap();
    let (anchor, goal) = ([30.0, 3.0], [5.0, 50.0]);
    let set = planner.sleeves(anchor, goal, 1).unwrap();
    let cells = free_component(&planner, (30, 3), 2, 51);
    assert!((set.btm.area() - cells as f64).abs() < 1e-6);
}

/// A wall of rock across the whole band: the anchor and the goal are separated, and the
/// error names the wall's obstacle.
#[test]
fn a_wall_across_the_band_is_named() {
    let wall = |x: f64, y: f64| {
        if in_box(x, y, [-1.0, 100.0, 30.0, 33.0]) {
            2.0
        } else {
            0.0
        }
    };
    let dem = dem(60, 60, wall);
    let planner = Planner::new(&dem, exact()).unwrap();
    let id = planner
        .obstacles()
        .label(20, 31)
        .expect("the wall is an obstacle");
    match planner.plan([20.0, 5.0], [20.0, 50.0]) {
        Err(PlanError::RegionSeparated { obstacles, nodata }) => {
            assert_eq!(obstacles, vec![id]);
            assert!(!nodata);
        }
        other => panic!("expected RegionSeparated, got {other:?}"),
    }
}

/// A rock lower than the snag height: the tether rides over it (one homotopy class), the
/// rover still may not stand on it. Taller than the snag height: it holds the tether, and the
/// sleeves go either side of it.
#[test]
fn the_snag_height_decides_which_rocks_hold_the_tether() {
    // On level ground, where a box's footprint is detected exactly (on a slope, Definition 4.4
    // leaves a box's down-slope face out of the obstacle).
    let rock = |x: f64, y: f64| {
        if in_box(x, y, [25.0, 34.0, 25.0, 34.0]) {
            1.5
        } else {
            0.0
        }
    };
    let dem = sloped_dem(60, 60, 0.0, rock);
    let (anchor, goal) = ([30.0, 5.0], [30.0, 55.0]);
    let low = with_snag(&dem, 2.5);
    let id = low
        .obstacles()
        .label(30, 30)
        .expect("the rock is an obstacle");
    let peak = low.obstacles().obstacle(id).unwrap().peak_above_plane_m;
    assert!((peak - 1.5).abs() < 1e-6, "peak {peak}");
    assert_eq!(low.tether_holes().counts().ridden_over_positive, 1);
    assert_eq!(low.tether_holes().counts().snagging_positive, 0);
    let set = low.sleeves(anchor, goal, 5).unwrap();
    assert_eq!(
        set.sleeves.len(),
        1,
        "a rock the tether rides over is no hole"
    );
    assert!(set.search.exhausted);
    assert!(matches!(
        low.plan([30.0, 30.0], goal),
        Err(PlanError::PointBlocked { .. })
    ));
    let high = with_snag(&dem, 0.1);
    assert_eq!(high.tether_holes().counts().snagging_positive, 1);
    let set = high.sleeves(anchor, goal, 5).unwrap();
    assert_eq!(set.sleeves.len(), 2, "one sleeve each side of the rock");
}

/// A crater with a raised rim, classed negative by its mean height: its rim holds the tether
/// when it rises above the snag height, and the crater inside the rim goes with it.
#[test]
fn a_raised_rim_holds_the_tether() {
    let crater = |x: f64, y: f64| {
        let r = ((x - 30.0).powi(2) + (y - 30.0).powi(2)).sqrt();
        if r < 8.0 {
            -4.0 * (1.0 - (r / 8.0).powi(2))
        } else if r < 11.0 {
            1.0
        } else {
            0.0
        }
    };
    let dem = dem(60, 60, crater);
    let (anchor, goal) = ([30.0, 5.0], [30.0, 55.0]);
    let p = with_snag(&dem, 0.5);
    let id = p
        .obstacles()
        .label(30, 30)
        .expect("the crater is an obstacle");
    let o = p.obstacles().obstacle(id).unwrap();
    assert_eq!(o.class, axel_terrain::ObstacleClass::Negative, "{o:?}");
    let c = p.tether_holes().counts();
    assert_eq!(c.snagging_rims, 1, "{c:?}");
    let h = p.tether_holes().holding_height_m(id).unwrap();
    assert!((0.5..=1.5).contains(&h), "rim height {h}");
    assert_eq!(p.sleeves(anchor, goal, 5).unwrap().sleeves.len(), 2);
    // A snag height above the rim: no hole, one class.
    let q = with_snag(&dem, 3.0);
    assert_eq!(q.tether_holes().counts().snagging_rims, 0);
    assert_eq!(q.sleeves(anchor, goal, 5).unwrap().sleeves.len(), 1);
}

/// No-data is unknown ground: a tether hole, counted, and never reachable.
#[test]
fn no_data_is_a_tether_hole() {
    let (w, h) = (60, 60);
    let base = dem(w, h, |_, _| 0.0);
    let nodata: Vec<bool> = (0..w * h)
        .map(|i| (25..35).contains(&(i % w)) && (25..35).contains(&(i / w)))
        .collect();
    let dem = Dem::with_nodata(w, h, 1.0, 1.0, base.heights().to_vec(), Some(nodata)).unwrap();
    let planner = Planner::new(&dem, exact()).unwrap();
    assert_eq!(planner.tether_holes().counts().nodata_cells, 100);
    let set = planner.sleeves([30.0, 5.0], [30.0, 55.0], 5).unwrap();
    assert_eq!(set.sleeves.len(), 2, "the no-data patch splits the classes");
}

/// A tether wrapping a no-data hole rests on unknown ground: the anchors at its corners
/// say so (`on_nodata`), the plan warns, the summary's obstacle is none; the same block as a
/// 3 m rock holds the tether as an obstacle, with no such warning. A 30° wall, the block
/// across the straight line from the anchor to the goal.
#[test]
fn wraps_on_a_no_data_hole_are_flagged_and_warned() {
    let (w, h) = (120, 170);
    let block = |x: f64, y: f64| (40.0..=62.0).contains(&x) && (70.0..=85.0).contains(&y);
    let t = 30f64.to_radians().tan();
    let (anchor, goal) = ([60.0, 3.0], [55.0, 160.0]);

    let holed = {
        let base = Dem::from_fn(w, h, 1.0, 1.0, |_, y| -y * t).unwrap();
        let mask = (0..w * h)
            .map(|i| block((i % w) as f64, (i / w) as f64))
            .collect();
        Dem::with_nodata(w, h, 1.0, 1.0, base.heights().to_vec(), Some(mask)).unwrap()
    };
    let planner = Planner::new(&holed, PlanParams::default()).unwrap();
    let plan = planner.plan(anchor, goal).unwrap();
    // A mission to the same goal keeps the flag on its wraps.
    let mission = planner
        .mission(anchor, &[goal], &axel_plan::MissionParams::default())
        .unwrap();
    assert!(
        mission.totals.wraps.iter().any(|w| w.on_nodata),
        "{:?}",
        mission.totals.wraps
    );
    assert!(
        mission
            .totals
            .wraps
            .iter()
            .all(|w| w.on_nodata == w.obstacle_id.is_none())
    );
    let on_hole: Vec<usize> = (0..plan.intermediate_anchors.len())
        .filter(|&j| plan.intermediate_anchors[j].on_nodata)
        .collect();
    assert!(!on_hole.is_empty(), "{:?}", plan.intermediate_anchors);
    for &j in &on_hole {
        let a = &plan.intermediate_anchors[j];
        assert_eq!(a.obstacle_id, None);
        // A corner of the hole: within a cell's half-diagonal of the block's cell edges.
        let [x, y] = a.point;
        assert!(
            (39.5 - 0.01..=62.5 + 0.01).contains(&x) && (69.5 - 0.01..=85.5 + 0.01).contains(&y),
            "a{} at {:?}",
            j + 1,
            a.point
        );
    }
    let warned: Vec<&String> = plan
        .warnings
        .iter()
        .filter(|w| w.contains("no-data hole"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", plan.warnings);
    assert!(
        warned[0].contains(&format!("a{}", on_hole[0] + 1)),
        "{}",
        warned[0]
    );

    // The mission gives its one leg's warning once, visit 1; a leg given twice (the same plan
    // again as visit 2) gives it once, visits 1 and 2.
    let nodata_warning = |ws: &[axel_plan::mission::MissionWarning]| -> Vec<Vec<usize>> {
        ws.iter()
            .filter(|w| w.text == *warned[0])
            .map(|w| w.visits.clone())
            .collect()
    };
    assert_eq!(nodata_warning(&mission.warnings()), [vec![1]]);
    let mut twice = mission.clone();
    twice.legs.push(mission.legs[0].clone());
    assert_eq!(nodata_warning(&twice.warnings()), [vec![1, 2]]);
    assert!(
        twice.warnings()[0].labelled().starts_with("visits 1, 2: "),
        "{}",
        twice.warnings()[0].labelled()
    );
    // The report lists the plan's warnings for the page to show above the map (a mission's
    // with their visits).
    let report_warnings = |plan: Option<&axel_plan::Plan>, mission| -> Vec<String> {
        let html = axel_plan::plan_html(&axel_plan::ReportInput {
            plan,
            infeasibility: None,
            terrain: None,
            tether_holes: None,
            source: "holed",
            meta: serde_json::json!({}),
            replan: None,
            mission,
        })
        .unwrap();
        let tag = "type=\"application/json\">";
        let start = html.find(tag).unwrap() + tag.len();
        let end = start + html[start..].find("</script>").unwrap();
        let data: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        serde_json::from_value(data["warnings"].clone()).unwrap()
    };
    assert_eq!(report_warnings(Some(&plan), None), plan.warnings);
    let labelled: Vec<String> = twice
        .warnings()
        .iter()
        .map(axel_plan::mission::MissionWarning::labelled)
        .collect();
    assert!(labelled.contains(&format!("visits 1, 2: {}", warned[0])));
    assert_eq!(report_warnings(Some(&plan), Some(&twice)), labelled);

    let rock = Dem::from_fn(w, h, 1.0, 1.0, |x, y| {
        -y * t + if block(x, y) { 3.0 } else { 0.0 }
    })
    .unwrap();
    let plan = Planner::new(&rock, PlanParams::default())
        .unwrap()
        .plan(anchor, goal)
        .unwrap();
    assert!(!plan.intermediate_anchors.is_empty());
    assert!(plan.intermediate_anchors.iter().all(|a| !a.on_nodata));
    assert!(
        plan.warnings.iter().all(|w| !w.contains("no-data")),
        "{:?}",
        plan.warnings
    );
}
