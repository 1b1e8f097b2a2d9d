//! Replanning with new obstacles (`Planner::replan`) on a plane with one box: continue in the
//! laid tether's class, retreat when the rover's side is closed, the errors.
//!
//! Independent truths: the full tether (the path driven, then the new descent) pulled taut in
//! the updated region must lie in the new plan's sleeve (the triangles the plan reports), the
//! paths stay off the new obstacles, the side of the box each path passes is read from the
//! path's points, and the retreat point is a point of the path driven above the box.

mod common;

use axel_plan::{PlanError, PlanParams, Planner, Region, RegionOptions, ReplanMode};
use axel_terrain::Dem;
use common::geometry::inside;

type Pt = [f64; 2];

const SLOPE_DEG: f64 = 20.0;
/// The box: 2 m high, x 80–120, y 140–160 (its detected outline grows by a ring of cells).
const BOX: [f64; 4] = [80.0, 120.0, 140.0, 160.0];
const ANCHOR: Pt = [100.0, 10.0];
const GOAL: Pt = [100.0, 290.0];

fn dem() -> Dem {
    let t = SLOPE_DEG.to_radians().tan();
    Dem::from_fn(200, 300, 1.0, 1.0, |x, y| {
        let in_box = (BOX[0]..=BOX[1]).contains(&x) && (BOX[2]..=BOX[3]).contains(&y);
        -y * t + if in_box { 2.0 } else { 0.0 }
    })
    .unwrap()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Pt> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// x of a path where it crosses the row y (its first point at or below it).
fn x_at(path: &[Pt], y: f64) -> f64 {
    path.iter()
        .find(|p| p[1] >= y)
        .expect("the path crosses the row")[0]
}

/// The plan's sleeve as a set of triangles by their corner coordinates.
fn tri_key(t: [Pt; 3]) -> [(u64, u64); 3] {
    let mut k = t.map(|p| (p[0].to_bits(), p[1].to_bits()));
    k.sort_unstable();
    k
}

/// The leftmost and rightmost columns of the box's obstacle in the row of y = 150.
fn box_columns(planner: &Planner) -> (usize, usize) {
    let map = planner.obstacles();
    let cols: Vec<usize> = (0..200)
        .filter(|&c| map.label(c, 150).is_some_and(|l| l != 0))
        .collect();
    (cols[0], *cols.last().unwrap())
}

fn setup() -> (Planner, axel_plan::Plan) {
    let planner = Planner::new(&dem(), PlanParams::default()).unwrap();
    let plan = planner.plan(ANCHOR, GOAL).unwrap();
    (planner, plan)
}

/// The rover's position: the descent's waypoint nearest the row `y`.
fn rover_at(plan: &axel_plan::Plan, y: f64) -> Pt {
    plan.descent
        .iter()
        .map(|w| w.point)
        .min_by(|a, b| (a[1] - y).abs().total_cmp(&(b[1] - y).abs()))
        .unwrap()
}

/// The whole tether of a replan — the path driven to `from`, then the new descent — pulled
/// taut in the region rebuilt with the new obstacles lies in the new plan's sleeve.
fn assert_tether_in_sleeve(planner: &Planner, r: &axel_plan::Replan, driven: &[Pt]) {
    let btm = planner.region_btm(ANCHOR, GOAL).unwrap();
    let (mut outer, mut holes) = (Vec::new(), vec![Vec::new(); btm.hole_count()]);
    for (v, p) in btm.points().iter().enumerate() {
        match btm.vertex_hole(v as u32) {
            None => outer.push(*p),
            Some(k) => holes[k].push(*p),
        }
    }
    holes.extend(r.new_obstacles.iter().map(|o| o.ring.clone()));
    let rebuilt = Region::new(&outer, holes, RegionOptions::default())
        .unwrap()
        .triangulate()
        .unwrap();
    let mut tether = driven.to_vec();
    tether.extend(r.plan.descent.iter().map(|w| w.point));
    let (sleeve, _) = rebuilt
        .tether_sleeve(&tether)
        .expect("the whole tether has a sleeve");
    let got: std::collections::BTreeSet<_> = sleeve
        .triangles
        .iter()
        .map(|&t| tri_key(rebuilt.triangles()[t as usize].map(|v| rebuilt.points()[v as usize])))
        .collect();
    let want: std::collections::BTreeSet<_> = r
        .plan
        .sleeve_triangles
        .iter()
        .map(|&t| tri_key(t))
        .collect();
    assert_eq!(got, want, "the tether is not in the plan's sleeve");
}

#[test]
fn continues_past_a_new_rock_off_its_path() {
    let (planner, plan) = setup();
    let at = rover_at(&plan, 100.0);
    let side_x = x_at(
        &plan.descent.iter().map(|w| w.point).collect::<Vec<_>>(),
        150.0,
    );
    // A rock on the other side of the box, below the rover: it changes nothing for the laid
    // tether's class.
    let rock = if side_x < 100.0 {
        rect(150.0, 200.0, 156.0, 206.0)
    } else {
        rect(44.0, 200.0, 50.0, 206.0)
    };
    let r = planner
        .replan(&plan, at, std::slice::from_ref(&rock))
        .unwrap();
    assert_eq!(r.mode, ReplanMode::Continue);
    assert!(r.retreat_to.is_none() && r.retreat_path.is_empty());
    assert!(r.btm_update.local, "{:?}", r.btm_update);
    assert_eq!(
        r.new_obstacles[0].obstacle_id,
        planner.obstacles().len() as u32 + 1
    );
    assert_eq!(
        r.new_obstacles[0].blocked_cells, 49,
        "6 m on 1 m cells, touching counts"
    );
    let d0 = r.plan.descent[0].point;
    assert!(
        (d0[0] - at[0]).abs() <= 0.5 && (d0[1] - at[1]).abs() <= 0.5,
        "{d0:?} vs {at:?}"
    );
    let new_descent: Vec<Pt> = r.plan.descent.iter().map(|w| w.point).collect();
    assert!(
        (x_at(&new_descent, 150.0) < 100.0) == (side_x < 100.0),
        "same side of the box"
    );
    assert_eq!(r.plan.anchor, ANCHOR);
    assert_eq!(r.plan.goal, GOAL);
    let driven: Vec<Pt> = plan
        .descent
        .iter()
        .map(|w| w.point)
        .take_while(|p| *p != at)
        .collect();
    assert_tether_in_sleeve(&planner, &r, &driven);
    // The same with the BTM kept from planning.
    let btm = planner.region_btm(ANCHOR, GOAL).unwrap();
    let again = planner.replan_in(&btm, &plan, at, &[rock]).unwrap();
    assert_eq!(again.plan.descent, r.plan.descent);
}

#[test]
fn a_rock_on_the_way_is_avoided() {
    let (planner, plan) = setup();
    let at = rover_at(&plan, 60.0);
    let descent: Vec<Pt> = plan.descent.iter().map(|w| w.point).collect();
    // A rock right on the rest of the descent, 40 m below the rover.
    let p = rover_at(&plan, 100.0);
    let rock = rect(p[0] - 3.2, p[1] - 3.2, p[0] + 3.2, p[1] + 3.2);
    let r = planner
        .replan(&plan, at, std::slice::from_ref(&rock))
        .unwrap();
    assert_eq!(r.mode, ReplanMode::Continue);
    for w in r.plan.descent.iter().chain(&r.plan.ascent) {
        assert!(
            !inside(&rock, w.point),
            "waypoint {:?} on the new rock",
            w.point
        );
    }
    // Above the box the laid tether wraps nothing yet: either side of the box extends it.
    let driven: Vec<Pt> = descent.iter().copied().take_while(|q| *q != at).collect();
    assert_tether_in_sleeve(&planner, &r, &driven);
}

#[test]
fn retreats_when_the_rovers_side_is_closed() {
    let (planner, plan) = setup();
    let descent: Vec<Pt> = plan.descent.iter().map(|w| w.point).collect();
    let left = x_at(&descent, 150.0) < 100.0;
    // Beside the box: the laid tether is committed to its side.
    let at = rover_at(&plan, 150.0);
    let (c_lo, c_hi) = box_columns(&planner);
    // A wall from the border to 0.4 m short of the box's outline, below the rover: the tether
    // could still slip through the gap, the rover cannot (the gap's cells are blocked).
    let wall = if left {
        rect(-2.0, 154.0, c_lo as f64 - 0.5 - 0.4, 157.0)
    } else {
        rect(c_hi as f64 + 0.5 + 0.4, 154.0, 202.0, 157.0)
    };
    let r = planner
        .replan(&plan, at, std::slice::from_ref(&wall))
        .unwrap();
    assert_eq!(
        r.mode,
        ReplanMode::Retreat,
        "{:?} {:?}",
        r.plan.rejected,
        r.btm_update
    );
    assert!(
        !r.btm_update.local,
        "the wall crosses the border: the region is rebuilt"
    );
    assert!(
        r.btm_update
            .rebuilt_because
            .as_deref()
            .is_some_and(|s| s.contains("border")),
        "{:?}",
        r.btm_update
    );
    let to = r.retreat_to.unwrap();
    assert!(descent.contains(&to), "the retreat ends on the path driven");
    assert!(
        to[1] < BOX[2],
        "it goes back up above the box: {to:?} from {at:?}"
    );
    eprintln!("retreat from {at:?} to {to:?}, {:.1} m", r.retreat_length_m);
    assert_eq!(r.retreat_path.first(), Some(&at));
    assert_eq!(r.retreat_path.last(), Some(&to));
    let new_descent: Vec<Pt> = r.plan.descent.iter().map(|w| w.point).collect();
    assert_ne!(
        x_at(&new_descent, 150.0) < 100.0,
        left,
        "the other side of the box"
    );
    for w in r.plan.descent.iter().chain(&r.plan.ascent) {
        assert!(!inside(&wall, w.point));
    }
    let back: Vec<Pt> = descent.iter().copied().take_while(|q| *q != to).collect();
    assert_tether_in_sleeve(&planner, &r, &back);
}

/// The replan as JSON without its timings (the seconds differ from run to run).
fn replan_json(r: &axel_plan::Replan) -> serde_json::Value {
    let mut v = serde_json::to_value(r).unwrap();
    v.as_object_mut().unwrap().remove("timings");
    v["plan"].as_object_mut().unwrap().remove("timings");
    v
}

/// What a plan's call keeps for a replan of it (the region's BTM, the chosen sleeve's grid)
/// changes no answer: each replan here — past a rock on the path (continue) and before a wall
/// that closes the rover's side (retreat) — equals the same replan on the same planner with
/// nothing kept, the same replan on a planner that never planned, and the same replan after a
/// plan to another goal.
#[test]
fn what_the_plan_kept_changes_no_replan() {
    let (planner, plan) = setup();
    let descent: Vec<Pt> = plan.descent.iter().map(|w| w.point).collect();
    let p = rover_at(&plan, 100.0);
    let rock = rect(p[0] - 3.2, p[1] - 3.2, p[0] + 3.2, p[1] + 3.2);
    let (c_lo, c_hi) = box_columns(&planner);
    let wall = if x_at(&descent, 150.0) < 100.0 {
        rect(-2.0, 154.0, c_lo as f64 - 0.5 - 0.4, 157.0)
    } else {
        rect(c_hi as f64 + 0.5 + 0.4, 154.0, 202.0, 157.0)
    };
    let fresh = Planner::new(&dem(), PlanParams::default()).unwrap();
    for (at, new, mode) in [
        (rover_at(&plan, 60.0), &rock, ReplanMode::Continue),
        (rover_at(&plan, 150.0), &wall, ReplanMode::Retreat),
    ] {
        planner.plan(ANCHOR, GOAL).unwrap();
        let kept = planner
            .replan(&plan, at, std::slice::from_ref(new))
            .unwrap();
        assert_eq!(kept.mode, mode);
        planner.clear_memo();
        let cleared = planner
            .replan(&plan, at, std::slice::from_ref(new))
            .unwrap();
        let never = fresh.replan(&plan, at, std::slice::from_ref(new)).unwrap();
        // After a plan to a goal higher up, what is kept is that plan's (a shorter band).
        planner.plan(ANCHOR, [100.0, 250.0]).unwrap();
        let other = planner
            .replan(&plan, at, std::slice::from_ref(new))
            .unwrap();
        assert_eq!(replan_json(&kept), replan_json(&cleared), "{mode:?}");
        assert_eq!(replan_json(&kept), replan_json(&never), "{mode:?}");
        assert_eq!(replan_json(&kept), replan_json(&other), "{mode:?}");
    }
}

#[test]
fn errors_name_the_problem() {
    let (planner, plan) = setup();
    let at = rover_at(&plan, 100.0);
    let far = rect(10.0, 250.0, 14.0, 254.0);
    match planner.replan(&plan, [at[0] + 30.0, at[1]], std::slice::from_ref(&far)) {
        Err(PlanError::RoverOffTether { distance_m, .. }) => assert!(distance_m > 20.0),
        other => panic!("{:?}", other.map(|r| r.mode)),
    }
    assert!(matches!(
        planner.replan(&plan, [-50.0, 100.0], std::slice::from_ref(&far)),
        Err(PlanError::PointOffDem { what: "rover", .. })
    ));
    let on_rover = rect(at[0] - 2.0, at[1] + 0.3, at[0] + 2.0, at[1] + 4.0);
    match planner.replan(&plan, at, &[on_rover]) {
        Err(PlanError::PointBlocked {
            what: "rover", by, ..
        }) => {
            assert!(by.contains("new obstacle"), "{by}");
        }
        other => panic!("{:?}", other.map(|r| r.mode)),
    }
    let on_goal = rect(GOAL[0] - 3.0, GOAL[1] - 3.0, GOAL[0] + 3.0, GOAL[1] + 3.0);
    assert!(matches!(
        planner.replan(&plan, at, &[far.clone(), on_goal]),
        Err(PlanError::PointBlocked { what: "goal", .. })
    ));
    let p = rover_at(&plan, 40.0);
    let on_path = rect(p[0] - 2.0, p[1] - 2.0, p[0] + 2.0, p[1] + 2.0);
    assert!(matches!(
        planner.replan(&plan, at, &[on_path]),
        Err(PlanError::ObstacleOnLaidTether { .. })
    ));
    assert!(matches!(
        planner.replan(&plan, at, &[vec![[1.0, 1.0], [2.0, 2.0]]]),
        Err(PlanError::InvalidPolygon { .. })
    ));
}
