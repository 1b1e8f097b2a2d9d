//! Replanning on the way down (beyond the thesis: Tanner, Burdick & Nesnas, ICRA 2013, replan
//! as new obstacles appear): the rover, part way along a plan's descent, has seen new
//! obstacles; the tether laid from the anchor to the rover keeps its homotopy class.
//!
//! Entry points: [`Planner::replan`] (builds the plan's region BTM, then
//! [`Planner::replan_in`]), [`Planner::replan_in`] (on a BTM already built: what a rover keeps
//! between replans) → [`Replan`] with its [`ReplanMode`].
//!
//! Frames: every point in the DEM frame (x across, y down the rows, metres), as the plan's.
//!
//! The steps:
//! 1. the rover's position must lie on the plan's descent path (within one cell, the grid's
//!    resolution): the tether laid so far is that path from the anchor to the rover;
//! 2. the new obstacles (simple polygons) must not cover the rover, the goal or the path
//!    already driven; they are both rover obstacles (the cells they overlap, touching counts,
//!    leave every reachable-set grid's free ground) and tether holes: they are inserted into
//!    the BTM locally ([`Btm::insert_holes`]); one that touches a known obstacle or the border
//!    makes the region rebuilt with it instead (the region merges touching obstacles,
//!    [`crate::Region`]), and the report says so;
//! 3. the laid tether's sleeve in the updated BTM ([`Btm::tether_sleeve`]) and the reduced
//!    dual walk of every prefix of the driven path;
//! 4. continue: the corridors from the rover to the goal (the planner's search, best first),
//!    each joined to the laid tether's walk (backtracks cancel; one that would wind round an
//!    obstacle is skipped), so the whole tether's class extends the laid one by construction;
//!    the planner's checks (goal pre-check, reachable sets with the new cells blocked,
//!    passability walk, tension) with the descent starting at the rover:
//!    [`ReplanMode::Continue`] with the first that passes (at most `max_sleeves`);
//! 5. otherwise retreat: the corridors from the anchor, best first, each from the last point of
//!    the driven path whose walk is a prefix of that corridor's (at worst the anchor), reached by
//!    driving the path back (reeling the tether in): [`ReplanMode::Retreat`] with the first that
//!    passes (at most `max_sleeves` more).
//!
//! May touch: [`super::sleeve_loop`] (its per-sleeve check), [`super::search`] (the sleeve
//! search), [`super::build`], axel-geom (hole insertion, sleeves, the region, point helpers),
//! [`crate::model`].

use std::time::Instant;

use axel_geom::btm_update::clean_hole;
use axel_geom::geom::{bbox, dist, point_in_polygon, point_seg_distance, segments_intersect};
use axel_geom::{Btm, GeomError, HoleInsertion, Pt, Region, RegionOptions, Sleeve};
use serde::{Deserialize, Serialize};

use super::build::{Planner, off_grid};
use super::memo::LegMemo;
use super::sleeve_loop::SleeveOutcome;
use crate::error::{PlanError, Result};
use crate::model::{Failure, Infeasibility, Plan, SleeveVerdict};

/// A grid cell (col, row).
type Cell = (usize, usize);

/// Whether the replan keeps the laid tether's homotopy class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplanMode {
    /// The new plan continues from the rover in a sleeve that extends the laid tether.
    Continue,
    /// The rover drives back along the laid tether to `retreat_to`, then takes another sleeve.
    Retreat,
}

impl ReplanMode {
    /// `"continue"` or `"retreat"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Continue => "continue",
            Self::Retreat => "retreat",
        }
    }
}

/// A new obstacle as the replan used it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NewObstacle {
    /// Its obstacle id: after the detected ones (`obstacles().len() + 1 + k` for the `k`-th).
    pub obstacle_id: u32,
    /// Its ring, DEM frame (clockwise, as a BTM hole).
    pub ring: Vec<[f64; 2]>,
    /// Grid cells it takes from the rover's free ground.
    pub blocked_cells: usize,
}

/// How the BTM took the new obstacles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BtmUpdate {
    /// `true`: inserted locally; `false`: the region was rebuilt (see `rebuilt_because`).
    pub local: bool,
    /// The local insertion's figures (zero when rebuilt).
    pub insertion: HoleInsertion,
    /// Why the local update was not possible.
    pub rebuilt_because: Option<String>,
    /// Triangles of the updated BTM.
    pub triangles: usize,
}

/// Seconds spent in each part of a replan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ReplanTimings {
    /// Checks, rasterising the obstacles, updating the BTM, the laid tether's walks.
    pub update_s: f64,
    /// Sleeves and the planner's checks of each.
    pub sleeves_s: f64,
    /// The whole replan.
    pub total_s: f64,
}

/// The answer of a replan.
#[derive(Debug, Clone, Serialize)]
pub struct Replan {
    /// Continue or retreat.
    pub mode: ReplanMode,
    /// The rover's position, DEM frame.
    pub at: [f64; 2],
    /// Where a retreat goes to (a point of the path already driven), `None` on continue.
    pub retreat_to: Option<[f64; 2]>,
    /// The retreat: the path driven, backwards from the rover to `retreat_to` (empty on
    /// continue).
    pub retreat_path: Vec<[f64; 2]>,
    /// Length of the retreat, metres.
    pub retreat_length_m: f64,
    /// The laid tether pulled taut (its shortest homotopic path from the anchor to the rover in
    /// the updated BTM).
    pub laid_tether: Vec<[f64; 2]>,
    /// The new obstacles.
    pub new_obstacles: Vec<NewObstacle>,
    /// How the BTM was updated.
    pub btm_update: BtmUpdate,
    /// The new plan: the same anchor and goal, its descent from the rover (continue) or from
    /// `retreat_to` (retreat), its ascent back to the anchor.
    pub plan: Plan,
    /// Seconds.
    pub timings: ReplanTimings,
}

impl Planner {
    /// Replans `plan` (made by this planner) for a rover at `at` (DEM frame) on its descent that
    /// has seen `new_obstacles` (DEM-frame polygons): see the module doc.
    /// The region's BTM is the one the plan's call kept when this planner made it (the same
    /// BTM, not traced and triangulated again), else built anew.
    pub fn replan(&self, plan: &Plan, at: Pt, new_obstacles: &[Vec<[f64; 2]>]) -> Result<Replan> {
        if let Some(btm) = self.memo.region_btm(plan.anchor, plan.goal) {
            return self.replan_in(&btm, plan, at, new_obstacles);
        }
        let btm = self.region_btm(plan.anchor, plan.goal)?;
        self.replan_in(&btm, plan, at, new_obstacles)
    }

    /// [`Planner::replan`] on `btm`, the BTM of the plan's region ([`Planner::region_btm`])
    /// kept from planning: only the new obstacles' cavities are retriangulated.
    pub fn replan_in(
        &self,
        btm: &Btm,
        plan: &Plan,
        at: Pt,
        new_obstacles: &[Vec<[f64; 2]>],
    ) -> Result<Replan> {
        let t0 = Instant::now();
        let t = self.terrain();
        if t.cell_of(at).is_none() {
            return Err(off_grid(
                "rover",
                at,
                t.origin_m(),
                t.cell_m(),
                (t.width(), t.height()),
            ));
        }
        // 1. The path driven so far: the descent up to the rover.
        let descent: Vec<Pt> = plan.descent.iter().map(|w| w.point).collect();
        let laid = laid_path(&descent, at, t.cell_m()[0].max(t.cell_m()[1]))?;
        // 2. The new obstacles: checked, rasterised, ids after the detected ones; the BTM with
        //    them as holes.
        let (news, blocked) = self.new_obstacles(new_obstacles, at, plan.goal, &laid)?;
        let (updated, btm_update) = with_new_holes(btm, &news)?;
        // 3. The laid tether's class, and the walk of every prefix of the driven path.
        let laid_tether = LaidTether::new(&updated, &laid, btm_update.local)?;
        let update_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let (mode, back, mut new_plan) =
            self.continue_or_retreat(&updated, plan, at, &laid_tether, &blocked)?;
        let sleeves_s = t1.elapsed().as_secs_f64();
        let total_s = t0.elapsed().as_secs_f64();
        new_plan.timings.total_s = total_s;
        let retreat_path: Vec<Pt> = if mode == ReplanMode::Retreat {
            laid[back..].iter().rev().copied().collect()
        } else {
            Vec::new()
        };
        Ok(Replan {
            mode,
            at,
            retreat_to: (mode == ReplanMode::Retreat).then(|| laid[back]),
            retreat_length_m: retreat_path.windows(2).map(|w| dist(w[0], w[1])).sum(),
            retreat_path,
            laid_tether: laid_tether.shp_path,
            new_obstacles: news,
            btm_update,
            plan: new_plan,
            timings: ReplanTimings {
                update_s,
                sleeves_s,
                total_s,
            },
        })
    }

    /// Step 2 of the module doc: each new obstacle's ring cleaned, refused where it covers the
    /// rover, the goal or the path already driven (`laid`), with its id after the detected
    /// obstacles and the grid cells it takes from the rover's free ground (all of them, the
    /// second list).
    fn new_obstacles(
        &self,
        new_obstacles: &[Vec<[f64; 2]>],
        at: Pt,
        goal: Pt,
        laid: &[Pt],
    ) -> Result<(Vec<NewObstacle>, Vec<Cell>)> {
        let t = self.terrain();
        let first_id = self.obstacles().len() as u32 + 1;
        let mut news = Vec::with_capacity(new_obstacles.len());
        let mut blocked = Vec::new();
        for (k, ring) in new_obstacles.iter().enumerate() {
            let ring = clean_hole(ring, k)?;
            let obstacle_id = first_id + k as u32;
            for (what, p) in [("rover", at), ("goal", goal)] {
                if point_in_polygon(&ring, p) >= 0 {
                    return Err(PlanError::PointBlocked {
                        what,
                        x: p[0],
                        y: p[1],
                        by: format!("new obstacle {obstacle_id} (new obstacle {k} given)"),
                        obstacle_id: Some(obstacle_id),
                    });
                }
            }
            if crosses_polyline(&ring, laid) {
                return Err(PlanError::ObstacleOnLaidTether { obstacle_id });
            }
            let cells = self.cells_under(&ring);
            if let Some(&(c, r)) = cells.iter().find(|&&c| Some(c) == t.cell_of(at)) {
                let p = t.cell_centre(c, r);
                return Err(PlanError::PointBlocked {
                    what: "rover",
                    x: p[0],
                    y: p[1],
                    by: format!("new obstacle {obstacle_id} (its cell)"),
                    obstacle_id: Some(obstacle_id),
                });
            }
            news.push(NewObstacle {
                obstacle_id,
                ring,
                blocked_cells: cells.len(),
            });
            blocked.extend(cells);
        }
        Ok((news, blocked))
    }

    /// Steps 4 and 5 of the module doc in `updated` (the BTM with the new holes): the first
    /// sleeve that passes the planner's checks, continuing from the rover or retreating along
    /// the laid path; `(mode, index into the laid path where the descent starts, plan)`, the
    /// plan's `rejected` list holding every sleeve tried before; or the infeasibility.
    fn continue_or_retreat(
        &self,
        updated: &Btm,
        plan: &Plan,
        at: Pt,
        laid_tether: &LaidTether,
        blocked: &[(usize, usize)],
    ) -> Result<(ReplanMode, usize, Plan)> {
        let (anchor, goal) = (plan.anchor, plan.goal);
        let onward = self.continue_leg(updated, anchor, goal, at, laid_tether, blocked, 0, None)?;
        let mut verdicts = onward.verdicts;
        let (mode, back, mut new_plan) = if let Some((back, p)) = onward.chosen {
            (ReplanMode::Continue, back, p)
        } else {
            let back_leg = self.retreat_leg(
                updated,
                anchor,
                goal,
                laid_tether,
                blocked,
                onward.tried,
                None,
            )?;
            verdicts.extend(back_leg.verdicts);
            let Some((back, p)) = back_leg.chosen else {
                return Err(PlanError::Infeasible(Box::new(Infeasibility {
                    anchor,
                    goal,
                    sleeves_considered: verdicts.len(),
                    search_exhausted: onward.exhausted && back_leg.exhausted,
                    verdicts,
                    search: back_leg.search,
                    shortest: None,
                })));
            };
            let mode = if back == laid_tether.walks.len() - 1 {
                ReplanMode::Continue
            } else {
                ReplanMode::Retreat
            };
            (mode, back, p)
        };
        new_plan.rejected = verdicts;
        Ok((mode, back, new_plan))
    }

    /// Step 4 of the module doc (continue): the corridors from the rover at `at` to `goal`, best
    /// first, each joined to the laid tether's walk, the first of at most `max_sleeves` that
    /// passes the planner's checks with the descent from the rover; ranks from `first_rank`.
    /// With `memo` (a mission's, for `updated`) the search is the one kept there.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn continue_leg<'b>(
        &self,
        updated: &'b Btm,
        anchor: Pt,
        goal: Pt,
        at: Pt,
        laid_tether: &LaidTether,
        blocked: &[(usize, usize)],
        first_rank: usize,
        memo: Option<&LegMemo<'b>>,
    ) -> Result<LegTry> {
        let max = self.params().max_sleeves;
        let last = laid_tether.walks.len() - 1;
        let mut out = LegTry::new(first_rank);
        // Not filtered by the goal's last vertex: the rover is no tether vertex, the laid
        // tether's are.
        let mut onward = self.sleeves_from(updated, (at, goal), false, memo)?;
        while out.tried < first_rank + max {
            let Some(c) = onward.next_sleeve() else { break };
            let Some(triangles) = join_walks(updated, &laid_tether.sleeve.triangles, &c.triangles)
            else {
                continue; // the whole tether would wind round an obstacle
            };
            let mut sleeve = Sleeve {
                triangles,
                start: anchor,
                end: goal,
                shp_length_m: 0.0,
            };
            sleeve.shp_length_m = sleeve.shp(updated)?.length_m;
            match self.try_sleeve(updated, &sleeve, out.tried, at, blocked)? {
                SleeveOutcome::Passes(p) => {
                    out.chosen = Some((last, *p));
                    break;
                }
                SleeveOutcome::Fails(failure) => {
                    out.verdicts
                        .push(verdict(updated, &sleeve, out.tried, failure)?);
                }
            }
            out.tried += 1;
        }
        out.exhausted = onward.status().exhausted;
        out.search = Some(onward.status());
        Ok(out)
    }

    /// Step 5 of the module doc (retreat): the corridors from `anchor` to `goal`, best first,
    /// each from the last point of the laid path whose walk it extends (at worst the anchor),
    /// the first of at most `max_sleeves` that passes; ranks from `first_rank`. The index
    /// chosen may be the laid path's last (the rover's own point: no retreat after all).
    /// With `memo` (a mission's, for `updated`) the search is the one kept there, and with
    /// nothing `blocked` each sleeve's check from its point too when an earlier leg made it.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn retreat_leg<'b>(
        &self,
        updated: &'b Btm,
        anchor: Pt,
        goal: Pt,
        laid_tether: &LaidTether,
        blocked: &[(usize, usize)],
        first_rank: usize,
        memo: Option<&LegMemo<'b>>,
    ) -> Result<LegTry> {
        let max = self.params().max_sleeves;
        let LaidTether { walks, laid, .. } = laid_tether;
        let mut out = LegTry::new(first_rank);
        let mut search = self.sleeves_from(updated, (anchor, goal), true, memo)?;
        while out.tried < first_rank + max {
            let Some(sleeve) = search.next_sleeve() else {
                break;
            };
            let back = (0..walks.len())
                .rev()
                .find(|&i| sleeve.triangles.starts_with(&walks[i]))
                .unwrap_or(0);
            let check = || self.try_sleeve(updated, &sleeve, out.tried, laid[back], blocked);
            let outcome = match memo {
                Some(memo) if blocked.is_empty() => {
                    memo.tries
                        .get_or((&sleeve.triangles, goal, laid[back]), out.tried, check)?
                }
                _ => check()?,
            };
            match outcome {
                SleeveOutcome::Passes(p) => {
                    out.chosen = Some((back, *p));
                    break;
                }
                SleeveOutcome::Fails(failure) => {
                    out.verdicts
                        .push(verdict(updated, &sleeve, out.tried, failure)?);
                }
            }
            out.tried += 1;
        }
        out.exhausted = search.status().exhausted;
        out.search = Some(search.status());
        Ok(out)
    }

    /// The grid cells whose closed square meets the closed polygon `ring` (conservative: a
    /// cell the outline only touches counts), row-major.
    fn cells_under(&self, ring: &[Pt]) -> Vec<(usize, usize)> {
        let t = self.terrain();
        let ([ox, oy], [cx, cy]) = (t.origin_m(), t.cell_m());
        let bb = bbox(ring);
        let col = |x: f64| {
            ((x - ox) / cx + 0.5)
                .floor()
                .clamp(0.0, (t.width() - 1) as f64) as usize
        };
        let row = |y: f64| {
            ((y - oy) / cy + 0.5)
                .floor()
                .clamp(0.0, (t.height() - 1) as f64) as usize
        };
        let n = ring.len();
        let mut out = Vec::new();
        for r in row(bb[1])..=row(bb[3]) {
            for c in col(bb[0])..=col(bb[2]) {
                let [x, y] = t.cell_centre(c, r);
                let sq = [
                    [x - 0.5 * cx, y - 0.5 * cy],
                    [x + 0.5 * cx, y - 0.5 * cy],
                    [x + 0.5 * cx, y + 0.5 * cy],
                    [x - 0.5 * cx, y + 0.5 * cy],
                ];
                let meets = point_in_polygon(ring, [x, y]) >= 0
                    || ring.iter().any(|&v| point_in_polygon(&sq, v) >= 0)
                    || (0..n).any(|i| {
                        (0..4).any(|k| {
                            segments_intersect(ring[i], ring[(i + 1) % n], sq[k], sq[(k + 1) % 4])
                        })
                    });
                if meets {
                    out.push((c, r));
                }
            }
        }
        out
    }
}

/// The path driven from the anchor to a rover at `at` on the descent `descent`: the descent's
/// points up to the segment nearest `at`, the foot of `at` on it, then `at`; an error when
/// `at` is farther than `tolerance_m` from the descent.
fn laid_path(descent: &[Pt], at: Pt, tolerance_m: f64) -> Result<Vec<Pt>> {
    let off = |d: f64| PlanError::RoverOffTether {
        x: at[0],
        y: at[1],
        distance_m: d,
        tolerance_m,
    };
    if descent.len() < 2 {
        return Err(off(descent.first().map_or(f64::INFINITY, |&p| dist(p, at))));
    }
    let (i, d) = descent
        .windows(2)
        .enumerate()
        .map(|(i, s)| (i, point_seg_distance(at, s[0], s[1])))
        .fold((0, f64::INFINITY), |b, x| if x.1 < b.1 { x } else { b });
    if d > tolerance_m {
        return Err(off(d));
    }
    let (a, b) = (descent[i], descent[i + 1]);
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let s = if len2 > 0.0 {
        (((at[0] - a[0]) * ab[0] + (at[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let foot = [a[0] + s * ab[0], a[1] + s * ab[1]];
    let mut laid = descent[..=i].to_vec();
    for p in [foot, at] {
        if laid.last() != Some(&p) {
            laid.push(p);
        }
    }
    Ok(laid)
}

/// Whether the polyline meets the closed polygon `ring` (a vertex inside or on it, or a
/// segment crossing an edge).
fn crosses_polyline(ring: &[Pt], line: &[Pt]) -> bool {
    let n = ring.len();
    line.iter().any(|&p| point_in_polygon(ring, p) >= 0)
        || line
            .windows(2)
            .any(|s| (0..n).any(|i| segments_intersect(s[0], s[1], ring[i], ring[(i + 1) % n])))
}

/// The verdict of a sleeve that failed.
fn verdict(btm: &Btm, sleeve: &Sleeve, rank: usize, failure: Failure) -> Result<SleeveVerdict> {
    let shp = sleeve.shp(btm)?;
    Ok(SleeveVerdict {
        rank,
        shp_length_m: shp.length_m,
        anchors: shp.anchors.iter().map(|a| a.point).collect(),
        distinctness_m: None,
        failure,
    })
}

/// The reduced walk of the laid tether `laid` (anchor's triangle to the rover's) followed by
/// `onward` (the rover's triangle to the goal's): backtracks cancel; `None` when a step is not
/// to a neighbour or the result revisits a triangle (a tether winding round an obstacle).
fn join_walks(btm: &Btm, laid: &[u32], onward: &[u32]) -> Option<Vec<u32>> {
    let mut walk = laid.to_vec();
    for &t in onward {
        let top = *walk.last()?;
        if top == t {
            continue;
        }
        if walk.len() >= 2 && walk[walk.len() - 2] == t {
            walk.pop();
        } else if btm.neighbors()[top as usize].contains(&t) {
            walk.push(t);
        } else {
            return None;
        }
    }
    let mut seen = vec![false; btm.triangles().len()];
    walk.iter()
        .all(|&t| !std::mem::replace(&mut seen[t as usize], true))
        .then_some(walk)
}

/// The BTM of `btm`'s rings with `holes` added, rebuilt by the region (which merges touching
/// obstacles into one hole and border-crossing ones into the border). The border's obstacle
/// ids are not carried over (anchors on it are named without one).
fn rebuild_with(btm: &Btm, holes: &[(Option<u32>, Vec<Pt>)]) -> Result<Btm> {
    let mut outer = Vec::new();
    let mut rings: Vec<(u32, Vec<Pt>)> = (0..btm.hole_count())
        .map(|k| (btm.hole_obstacle_id(k).unwrap_or(u32::MAX), Vec::new()))
        .collect();
    for (v, p) in btm.points().iter().enumerate() {
        match btm.vertex_hole(v as u32) {
            None => outer.push(*p),
            Some(k) => rings[k].1.push(*p),
        }
    }
    rings.extend(
        holes
            .iter()
            .map(|(id, r)| (id.unwrap_or(u32::MAX), r.clone())),
    );
    Ok(Region::with_obstacle_ids(&outer, rings, RegionOptions::default())?.triangulate()?)
}

/// The BTM `btm` with the new obstacles as holes: inserted locally, or the region rebuilt with
/// them when one touches a known obstacle or the border (and the update says why).
fn with_new_holes(btm: &Btm, news: &[NewObstacle]) -> Result<(Btm, BtmUpdate)> {
    let holes: Vec<(Option<u32>, Vec<Pt>)> = news
        .iter()
        .map(|o| (Some(o.obstacle_id), o.ring.clone()))
        .collect();
    let mut updated = btm.clone();
    let btm_update = match updated.insert_holes(&holes) {
        Ok(insertion) => BtmUpdate {
            local: true,
            insertion,
            rebuilt_because: None,
            triangles: updated.triangles().len(),
        },
        Err(e @ GeomError::HoleTouches { .. }) => {
            updated = rebuild_with(btm, &holes)?;
            BtmUpdate {
                local: false,
                insertion: HoleInsertion::default(),
                rebuilt_because: Some(e.to_string()),
                triangles: updated.triangles().len(),
            }
        }
        Err(e) => return Err(e.into()),
    };
    Ok((updated, btm_update))
}

/// What one of the two leg searches found ([`Planner::continue_leg`],
/// [`Planner::retreat_leg`]): the sleeve that passed (the index into the laid path where its
/// descent starts, and the plan), the failures of the sleeves tried before, the rank after the
/// last one tried, and the search's state.
#[derive(Debug, Clone)]
pub(crate) struct LegTry {
    pub(crate) chosen: Option<(usize, Plan)>,
    pub(crate) verdicts: Vec<SleeveVerdict>,
    pub(crate) tried: usize,
    pub(crate) exhausted: bool,
    pub(crate) search: Option<axel_geom::SearchStatus>,
}

impl LegTry {
    fn new(first_rank: usize) -> Self {
        Self {
            chosen: None,
            verdicts: Vec::new(),
            tried: first_rank,
            exhausted: false,
            search: None,
        }
    }
}

/// The tether laid from the anchor to the rover in the updated BTM: the driven path, its
/// sleeve and taut tether, and the reduced dual walk of every prefix of the path.
#[derive(Debug, Clone)]
pub(crate) struct LaidTether {
    pub(crate) laid: Vec<Pt>,
    pub(crate) sleeve: Sleeve,
    pub(crate) shp_path: Vec<Pt>,
    pub(crate) walks: Vec<Vec<u32>>,
}

impl LaidTether {
    /// Step 3 of the module doc for the driven path `laid`; `local`: the new holes were
    /// inserted locally (a rebuilt region may have merged them over the path).
    pub(crate) fn new(updated: &Btm, laid: &[Pt], local: bool) -> Result<Self> {
        let (sleeve, shp) = updated.tether_sleeve(laid).map_err(|e| match e {
            GeomError::TetherLeavesRegion { .. } | GeomError::PointOutsideRegion { .. }
                if !local =>
            {
                PlanError::InvalidGeometry {
                    what: "the new obstacles, merged with the known obstacles they touch (their hull), cover the path already driven",
                }
            }
            GeomError::TetherLeavesRegion { segment } => PlanError::InvalidGeometry {
                what: if segment == 0 {
                    "the plan's descent does not start in this planner's region: was the plan made on another DEM or with other parameters?"
                } else {
                    "the plan's descent leaves this planner's region: was the plan made on another DEM or with other parameters?"
                },
            },
            other => other.into(),
        })?;
        let walks = updated.prefix_walks(laid)?;
        if walks.last() != Some(&sleeve.triangles) {
            return Err(PlanError::InvalidGeometry {
                what: "the laid tether's walk differs from its sleeve",
            });
        }
        Ok(Self {
            laid: laid.to_vec(),
            sleeve,
            shp_path: shp.path,
            walks,
        })
    }
}
