//! Missions (`Planner::mission`): several targets on one rappel, on planes at 20° with boxes.
//!
//! Independent truths: targets in a line straight below the anchor are visited by depth and
//! the tour is the column down and back (the rows between the anchor and the deepest target,
//! twice); a brute force over every order and every leg choice (continue or retreat, each
//! planned by `Planner::leg_options`) finds no cheaper tour than the optimiser; every tour
//! passes `check_mission` (the laid tether rebuilt from the legs, its class against the plan's
//! sleeve, the grids and the walks back recomputed); the one-target mission is
//! `Planner::plan`'s plan; a target beside a wide block is reachable alone but not in the
//! other side's tether class (the wrap's angle is beyond any controllable limit).

use axel_plan::mission::{LegOption, MissionRegion, Retreat, TetherState, UnvisitedReason};
use axel_plan::{
    MissionCost, MissionOrder, MissionParams, PlanParams, Planner, ReplanMode, check_mission,
};
use axel_terrain::Dem;

type Pt = [f64; 2];

const SLOPE_DEG: f64 = 20.0;

/// A plane at 20° falling with y, 1 m cells, `w` × `h`, with 2 m boxes [x0, x1, y0, y1].
fn dem(w: usize, h: usize, boxes: &[[f64; 4]]) -> Dem {
    let t = SLOPE_DEG.to_radians().tan();
    let boxes = boxes.to_vec();
    Dem::from_fn(w, h, 1.0, 1.0, move |x, y| {
        let bump = boxes
            .iter()
            .any(|b| (b[0]..=b[1]).contains(&x) && (b[2]..=b[3]).contains(&y));
        -y * t + if bump { 2.0 } else { 0.0 }
    })
    .unwrap()
}

fn assert_checks(planner: &Planner, m: &axel_plan::Mission) {
    let c = check_mission(planner, m).unwrap();
    assert!(c.problems.is_empty(), "re-check: {:?}", c.problems);
    assert_eq!(c.legs_checked, m.legs.len());
    assert_eq!(c.walks_recomputed, m.legs.len());
}

#[test]
fn targets_in_a_line_below_the_anchor_go_by_depth() {
    let planner = Planner::new(&dem(120, 260, &[]), PlanParams::default()).unwrap();
    let anchor = [60.0, 10.0];
    let targets = [[60.0, 150.0], [60.0, 230.0], [60.0, 70.0]];
    let m = planner
        .mission(anchor, &targets, &MissionParams::default())
        .unwrap();
    assert!(m.unvisited.is_empty(), "{:?}", m.unvisited);
    assert_eq!(m.order, vec![2, 0, 1], "by depth");
    assert_eq!(m.search.method, "exact");
    // Straight down the column and back: 220 m each way (the points are cell centres, the
    // grid path runs along the column).
    assert!(
        (m.totals.length_m - 440.0).abs() < 1e-6,
        "length {}",
        m.totals.length_m
    );
    assert!(m.legs.iter().all(|l| l.mode == ReplanMode::Continue));
    // Tether paid out at each target: the slope distance from the anchor (no wraps); the
    // reachable-set grid stores lengths as f32 (relative 2^-24: 1.4e-5 m at 234 m).
    let cos = SLOPE_DEG.to_radians().cos();
    for v in &m.visits {
        let want = (v.point[1] - anchor[1]) / cos;
        assert!((v.tether_length_m - want).abs() < 1e-4, "{v:?}");
        assert_eq!(v.wraps, 0);
        assert!(v.margin_deg >= 0.0);
    }
    // Time: the length at the speed plus the dwells.
    let p = MissionParams::default();
    assert!((m.totals.time_s - (440.0 / p.speed_m_s + 3.0 * p.dwell_s)).abs() < 1e-6);
    assert_checks(&planner, &m);
    // Every order going down then up (the deepest target between) drives the same column
    // down and back, the same 440 m (by depth wins the tie: its targets are reached sooner);
    // an order going down again after going up is longer by the stretch driven twice more.
    let depth = |i: usize| targets[i][1];
    for order in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 1, 0]] {
        let t: Vec<Pt> = order.iter().map(|&i| targets[i]).collect();
        let given = planner
            .mission(
                anchor,
                &t,
                &MissionParams {
                    order: MissionOrder::Given,
                    ..MissionParams::default()
                },
            )
            .unwrap();
        assert_eq!(given.totals.visited, 3);
        let deepest = order.iter().position(|&i| i == 1).unwrap();
        let down_then_up = order[..=deepest]
            .windows(2)
            .all(|w| depth(w[0]) < depth(w[1]))
            && order[deepest..]
                .windows(2)
                .all(|w| depth(w[0]) > depth(w[1]));
        // Down again after going up: 2 × (the rise from the shallower target back up, to
        // the deeper one it then goes to) more.
        let extra = if down_then_up {
            0.0
        } else {
            let d: Vec<f64> = std::iter::once(anchor[1])
                .chain(order.iter().map(|&i| depth(i)))
                .chain(std::iter::once(anchor[1]))
                .collect();
            d.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() - 440.0
        };
        assert!(
            (given.totals.length_m - (m.totals.length_m + extra)).abs() < 1e-6,
            "order {order:?}: {} vs {} + {extra}",
            given.totals.length_m,
            m.totals.length_m
        );
        if !down_then_up {
            assert!(extra > 100.0, "order {order:?}");
        }
        assert_checks(&planner, &given);
    }
}

#[test]
fn the_one_target_mission_is_the_plan() {
    let planner = Planner::new(
        &dem(200, 300, &[[80.0, 120.0, 140.0, 160.0]]),
        PlanParams::default(),
    )
    .unwrap();
    let (anchor, goal) = ([100.0, 10.0], [100.0, 290.0]);
    let plan = planner.plan(anchor, goal).unwrap();
    let m = planner
        .mission(anchor, &[goal], &MissionParams::default())
        .unwrap();
    assert_eq!(m.legs.len(), 1);
    let leg = &m.legs[0].plan;
    assert_eq!(leg.descent, plan.descent);
    assert_eq!(leg.ascent, plan.ascent);
    assert_eq!(leg.max_tension_n, plan.max_tension_n);
    assert_eq!(leg.max_anchor_tension_n, plan.max_anchor_tension_n);
    assert_eq!(leg.sleeve_triangles, plan.sleeve_triangles);
    assert_eq!(
        m.totals.length_m,
        plan.descent_length_m + plan.ascent_length_m
    );
    assert_checks(&planner, &m);
}

/// The wide block of the snag cases: x 40–160, y 140–160.
const WIDE: [f64; 4] = [40.0, 160.0, 140.0, 160.0];
const LEFT: Pt = [20.0, 185.0];
const RIGHT: Pt = [180.0, 185.0];

#[test]
fn a_target_reachable_alone_but_not_in_the_other_sides_class() {
    let planner = Planner::new(&dem(200, 240, &[WIDE]), PlanParams::default()).unwrap();
    let anchor = [100.0, 10.0];
    // Each alone: a plan.
    for g in [LEFT, RIGHT] {
        planner.plan(anchor, g).expect("reachable alone");
    }
    // Left, then right, continuing only: the tether round the block's lower left corner
    // reaches the right target almost horizontally — not controllable.
    let no_retreat = MissionParams {
        order: MissionOrder::Given,
        retreat: Retreat::Never,
        ..MissionParams::default()
    };
    let m = planner
        .mission(anchor, &[LEFT, RIGHT], &no_retreat)
        .unwrap();
    assert_eq!(m.order, vec![0]);
    assert_eq!(m.unvisited.len(), 1);
    let u = &m.unvisited[0];
    assert_eq!(u.target, 1);
    match &u.reason {
        UnvisitedReason::NotAfter { after, failures } => {
            assert_eq!(after, &vec![0]);
            assert!(
                failures.iter().any(|f| matches!(
                    f,
                    axel_plan::Failure::GoalNotControllable { .. }
                        | axel_plan::Failure::Impassable { .. }
                )),
                "{failures:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_checks(&planner, &m);
    // With retreat: the second leg goes back above the block and says why.
    let given = MissionParams {
        order: MissionOrder::Given,
        ..MissionParams::default()
    };
    let m = planner.mission(anchor, &[LEFT, RIGHT], &given).unwrap();
    assert_eq!(m.order, vec![0, 1]);
    let second = &m.legs[1];
    assert_eq!(second.mode, ReplanMode::Retreat);
    assert!(!second.continue_failures.is_empty());
    let back_to = second.retreat_to.unwrap();
    assert!(
        back_to[1] < WIDE[2],
        "retreats above the block: {back_to:?}"
    );
    // The tether at the right target passes right of the block: no wrap on its left side.
    for a in &second.plan.intermediate_anchors {
        assert!(a.point[0] > 100.0, "wrapped on the wrong side: {a:?}");
    }
    assert_checks(&planner, &m);
}

/// The cheapest complete tour by brute force: every order, every leg choice `retreat` admits.
#[allow(clippy::too_many_arguments)]
fn brute(
    retreat: Retreat,
    planner: &Planner,
    region: &MissionRegion,
    targets: &[Pt],
    state: &TetherState,
    left: &[usize],
    so_far: f64,
    last: Option<&LegOption>,
) -> f64 {
    if left.is_empty() {
        return so_far + last.map_or(0.0, |l| l.plan.ascent_length_m);
    }
    let mut best = f64::INFINITY;
    for (i, &j) in left.iter().enumerate() {
        let opts = planner
            .leg_options(region, state, targets[j], retreat)
            .unwrap();
        let mut rest = left.to_vec();
        rest.remove(i);
        for o in &opts.options {
            let c = brute(
                retreat,
                planner,
                region,
                targets,
                &o.after,
                &rest,
                so_far + o.length_m(),
                Some(o),
            );
            best = best.min(c);
        }
    }
    best
}

#[test]
fn the_optimiser_equals_the_brute_force() {
    let boxes = [[30.0, 60.0, 60.0, 72.0], [90.0, 120.0, 110.0, 122.0]];
    let planner = Planner::new(&dem(150, 200, &boxes), PlanParams::default()).unwrap();
    let anchor = [75.0, 8.0];
    let targets = [
        [40.0, 100.0],
        [110.0, 90.0],
        [75.0, 150.0],
        [20.0, 180.0],
        [130.0, 170.0],
    ];
    let region = planner.mission_region(anchor, &targets).unwrap();
    // Both retreat policies: retreating beside every continue (every leg choice), and only
    // when stuck (the default).
    for retreat in [Retreat::Always, Retreat::WhenStuck] {
        let m = planner
            .mission(
                anchor,
                &targets,
                &MissionParams {
                    cost: MissionCost::Length,
                    retreat,
                    ..MissionParams::default()
                },
            )
            .unwrap();
        assert_eq!(m.totals.visited, targets.len(), "{:?}", m.unvisited);
        let all: Vec<usize> = (0..targets.len()).collect();
        let b = brute(
            retreat,
            &planner,
            &region,
            &targets,
            &TetherState::at_anchor(anchor),
            &all,
            0.0,
            None,
        );
        assert!(
            (m.totals.length_m - b).abs() < 1e-9,
            "{retreat:?}: optimiser {} vs brute force {b}",
            m.totals.length_m
        );
        assert_checks(&planner, &m);
    }
}

#[test]
fn bad_input_is_an_error_naming_it() {
    let planner = Planner::new(&dem(60, 80, &[]), PlanParams::default()).unwrap();
    let e = planner
        .mission([30.0, 5.0], &[], &MissionParams::default())
        .unwrap_err();
    assert!(e.to_string().contains("targets"), "{e}");
    let e = planner
        .mission([30.0, 5.0], &[[30.0, 500.0]], &MissionParams::default())
        .unwrap_err();
    assert!(e.to_string().contains("target"), "{e}");
    let e = planner
        .mission(
            [30.0, 5.0],
            &[[30.0, 50.0]],
            &MissionParams {
                speed_m_s: 0.0,
                ..MissionParams::default()
            },
        )
        .unwrap_err();
    assert!(e.to_string().contains("speed_m_s"), "{e}");
}

#[test]
fn a_campaign_splits_what_one_rappel_cannot_serve() {
    let planner = Planner::new(&dem(200, 240, &[WIDE]), PlanParams::default()).unwrap();
    let anchor = [100.0, 10.0];
    let no_retreat = MissionParams {
        retreat: Retreat::Never,
        ..MissionParams::default()
    };
    let params = axel_plan::CampaignParams {
        mission: no_retreat,
        max_rappels: 0,
    };
    // The two sides of the wide block: without retreats, two rappels.
    let c = planner
        .campaign(&[anchor], &[LEFT, RIGHT], &params)
        .unwrap();
    assert_eq!(c.rappels.len(), 2, "{:?}", c.boundaries);
    let mut served: Vec<usize> = c.rappels.iter().flat_map(|r| r.targets.clone()).collect();
    served.sort_unstable();
    assert_eq!(served, vec![0, 1]);
    assert!(c.unreachable.is_empty());
    // The boundary says why: the other side is not reachable after the first.
    let b = &c.boundaries[0];
    assert_eq!(b.after_rappel, 0);
    assert!(
        matches!(b.left[0].reason, UnvisitedReason::NotAfter { .. }),
        "{:?}",
        b.left
    );
    for r in &c.rappels {
        assert_checks(&planner, &r.mission);
    }
    // With retreats one rappel serves both.
    let one = planner
        .campaign(
            &[anchor],
            &[LEFT, RIGHT],
            &axel_plan::CampaignParams::default(),
        )
        .unwrap();
    assert_eq!(one.rappels.len(), 1);
    assert!(one.boundaries.is_empty());
}

#[test]
fn the_dp_keeps_the_cheaper_of_two_partial_tours_in_one_state() {
    // Four targets in a row 100 m below the anchor (60, 5): a pair on the left, 27 m and 23 m
    // left of it, then 10 m and 44 m right. The nearest-neighbour tour (10 m right first, then
    // the pair: 33 m against 34 m to the far right one, then all the way back right) is long;
    // the best goes along the row from the pair's outer one. The state (the pair and the 10 m
    // one visited, last the 10 m one, the open plane's one class) is reached by (outer, inner,
    // 10 m) and (inner, outer, 10 m), 3 m apart in straight lines, both within the search's
    // bound (the greedy tour); only the DP's keeping the cheaper of the two gives the brute
    // force's tour — the greedy tour (the bound and the fallback) is not it, so a merge that
    // kept the dearer one would report a longer tour.
    let planner = Planner::new(&dem(120, 120, &[]), PlanParams::default()).unwrap();
    let anchor = [60.0, 5.0];
    let targets = [[33.0, 105.0], [37.0, 105.0], [70.0, 105.0], [104.0, 105.0]];
    let region = planner.mission_region(anchor, &targets).unwrap();
    let all: Vec<usize> = (0..targets.len()).collect();
    let exact = planner
        .mission(anchor, &targets, &MissionParams::default())
        .unwrap();
    assert_eq!(exact.search.method, "exact");
    assert_eq!(exact.totals.visited, 4, "{:?}", exact.unvisited);
    let greedy = planner
        .mission(
            anchor,
            &targets,
            &MissionParams {
                max_exact: 0,
                ..MissionParams::default()
            },
        )
        .unwrap();
    assert_eq!(greedy.search.method, "heuristic");
    assert_eq!(greedy.totals.visited, 4);
    let b = brute(
        Retreat::WhenStuck,
        &planner,
        &region,
        &targets,
        &TetherState::at_anchor(anchor),
        &all,
        0.0,
        None,
    );
    // The two partial tours into the shared state, each planned as given: the one starting
    // at the outer target is the cheaper (by about the 4 m the inner start saves less the
    // 4 m more it drives to the 10 m one: straight lines 140.6 m against 143.6 m).
    let given = |order: [usize; 3]| {
        let t: Vec<Pt> = order.iter().map(|&i| targets[i]).collect();
        let m = planner
            .mission(
                anchor,
                &t,
                &MissionParams {
                    order: MissionOrder::Given,
                    ..MissionParams::default()
                },
            )
            .unwrap();
        assert_eq!(m.totals.visited, 3);
        m.totals.length_m - m.ascent_length_m
    };
    let (outer_first, inner_first) = (given([0, 1, 2]), given([1, 0, 2]));
    assert!(
        inner_first > outer_first + 1.0,
        "{inner_first} vs {outer_first}"
    );
    // The case is one where the merge matters: the greedy tour is longer by metres, far
    // beyond the DP's 1e-9 relative tie (straight lines: 317.8 m against 283.9 m).
    assert!(
        greedy.totals.length_m > b + 10.0,
        "greedy {} vs brute force {b}",
        greedy.totals.length_m
    );
    assert!(
        (exact.totals.length_m - b).abs() < 1e-9,
        "DP {} (order {:?}) vs brute force {b}",
        exact.totals.length_m,
        exact.order
    );
    assert_eq!(exact.order, vec![0, 1, 2, 3]);
    assert_checks(&planner, &exact);
}

/// The taut tether from `a` to `b` round the tether holes of `planner`, by an oracle of its
/// own: the shortest path in the plane minus the open hole cells (squares of side 1 about
/// the integer cell centres), found by Dijkstra over the visibility graph of the holes'
/// convex corners (a lattice point with exactly one hole cell of the four round it). Its
/// interior vertices are where a taut tether bends; returns them with the turn there on
/// the unrolled plane of `slope_deg` (a DEM step (dx, dy) is (dx, dy / cos α) on it),
/// degrees. The shortest path over both sides of every hole: the caller's goal must make
/// its side the shorter one.
fn taut_string(planner: &Planner, a: Pt, b: Pt, slope_deg: f64) -> Vec<(Pt, f64)> {
    let holes = planner.tether_holes();
    let (w, h) = (holes.width() as i64, holes.height() as i64);
    let hole = |c: i64, r: i64| {
        (0..w).contains(&c) && (0..h).contains(&r) && holes.is_hole(c as usize, r as usize)
    };
    let cells: Vec<(i64, i64)> = (0..h)
        .flat_map(|r| (0..w).map(move |c| (c, r)))
        .filter(|&(c, r)| hole(c, r))
        .collect();
    let mut nodes = vec![a, b];
    for c in 0..=w {
        for r in 0..=h {
            let round = [(c - 1, r - 1), (c, r - 1), (c - 1, r), (c, r)];
            if round.iter().filter(|&&(i, j)| hole(i, j)).count() == 1 {
                nodes.push([c as f64 - 0.5, r as f64 - 0.5]);
            }
        }
    }
    // Whether the segment p q runs through the open square of cell (c, r): the part of it
    // inside the closed square (Liang–Barsky) has length and its middle is inside.
    let crosses = |p: Pt, q: Pt, (c, r): (i64, i64)| {
        let (lo, hi) = (
            [c as f64 - 0.5, r as f64 - 0.5],
            [c as f64 + 0.5, r as f64 + 0.5],
        );
        let d = [q[0] - p[0], q[1] - p[1]];
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for k in 0..2 {
            if d[k].abs() < 1e-15 {
                if p[k] <= lo[k] || p[k] >= hi[k] {
                    return false;
                }
            } else {
                let (u, v) = ((lo[k] - p[k]) / d[k], (hi[k] - p[k]) / d[k]);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
        }
        let m = 0.5 * (t0 + t1);
        let mid = [p[0] + m * d[0], p[1] + m * d[1]];
        t1 - t0 > 1e-12 && (0..2).all(|k| mid[k] > lo[k] + 1e-12 && mid[k] < hi[k] - 1e-12)
    };
    let visible = |p: Pt, q: Pt| !cells.iter().any(|&cell| crosses(p, q, cell));
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    while let Some(i) = (0..n)
        .filter(|&i| !done[i] && dist[i].is_finite())
        .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))
    {
        done[i] = true;
        for j in 0..n {
            let l = (nodes[j][0] - nodes[i][0]).hypot(nodes[j][1] - nodes[i][1]);
            if !done[j] && dist[i] + l < dist[j] && visible(nodes[i], nodes[j]) {
                dist[j] = dist[i] + l;
                prev[j] = i;
            }
        }
    }
    let mut path = vec![1];
    while *path.last().unwrap() != 0 {
        path.push(prev[*path.last().unwrap()]);
    }
    path.reverse();
    let c = slope_deg.to_radians().cos();
    let unrolled = |p: Pt, q: Pt| [q[0] - p[0], (q[1] - p[1]) / c];
    path.windows(3)
        .map(|k| {
            let (u, v) = (
                unrolled(nodes[k[0]], nodes[k[1]]),
                unrolled(nodes[k[1]], nodes[k[2]]),
            );
            let turn = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]);
            (nodes[k[1]], turn.abs().to_degrees())
        })
        .collect()
}

#[test]
fn the_retreat_legs_wraps_are_the_taut_tether_round_the_blocks_hole() {
    // tests/cli_hw_mission.rs's retreat tour: a 2 m block 31 × 6 cells on the 20° plane,
    // the left target, then the right one from the anchor again. Each leg's plan turns at
    // the corners where the taut tether round the block's tether hole (the detected
    // obstacle: the block and the flat cells its steps flag, two up-slope and two across)
    // bends, by the same angles: on the right, two close corners of the hole's stepped
    // outline (its rows 18–19 end a cell short of rows 20–25), (51.5, 17.5) by 21.75° and
    // (52.5, 19.5) by 4.85° here (cell centres on integers; the CLI test's grid has its
    // cell edges on integers and the goal half a cell further: (52, 18) by 21.6°, (53, 20)
    // by 5.8°) — two wraps, not one: the line from a₀ to the second runs through the hole's
    // cell (51, 18); the left leg mirrors it. Corners are lattice points, so they agree
    // exactly; the angles to 1e-3° (the heights are f32, ≈ 1e-6 m at these depths, which
    // tilts the plane by ≈ 1e-7 rad; seen: 4e-7°).
    let planner = Planner::new(
        &dem(70, 50, &[[20.0, 50.0, 20.0, 25.0]]),
        PlanParams::default(),
    )
    .unwrap();
    let anchor = [35.0, 3.0];
    let targets = [[11.0, 36.0], [59.0, 36.0]];
    let m = planner
        .mission(
            anchor,
            &targets,
            &MissionParams {
                order: MissionOrder::Given,
                ..MissionParams::default()
            },
        )
        .unwrap();
    assert!(m.unvisited.is_empty(), "{:?}", m.unvisited);
    assert_eq!(m.legs[1].mode, ReplanMode::Retreat);
    for leg in &m.legs {
        let goal = targets[leg.target];
        let want = taut_string(&planner, anchor, goal, SLOPE_DEG);
        let got: Vec<(Pt, f64)> = leg
            .plan
            .intermediate_anchors
            .iter()
            .map(|a| (a.point, a.wrap_deg))
            .collect();
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for ((p, turn), (q, oracle)) in got.iter().zip(&want) {
            assert!(
                (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9,
                "{got:?} vs {want:?}"
            );
            assert!((turn - oracle).abs() < 1e-3, "{got:?} vs {want:?}");
        }
    }
    let right = taut_string(&planner, anchor, targets[1], SLOPE_DEG);
    assert_eq!(right.len(), 2, "{right:?}");
}
