//! The loop of Fig. 4.8 over the sleeves of one anchor and goal: sleeves best first (the
//! corridors of [`super::search`], sleeves sharing a failed prefix deferred); for each, the
//! goal's pre-check from the SHP alone, the anchor reachable-set grid, the passability walk
//! from the goal back to the anchor, then the round trip ([`super::round_trip`]); the first
//! sleeve that passes is the plan's, the others' failures its `rejected` list (or the
//! [`Infeasibility`]). Also the sleeves and grids alone (`axel sleeves`).
//!
//! Entry points: [`Planner::plan`], [`Planner::plan_with_progress`], [`Planner::sleeves`] →
//! [`SleeveSet`], [`Planner::reach_grid`], [`Stage`]; crate-internal `Planner::try_sleeve` (one
//! sleeve for a replan) → `SleeveOutcome`.
//!
//! Frames: anchor, goal and every output point in the DEM frame (x across, y down the rows,
//! metres, cell centres at `origin + (col, row) · cell`).
//!
//! May touch: axel-geom (BTM, sleeves, SHPs, corridors), [`crate::reach`] (grid, walk,
//! deferral), [`crate::world`] (`HoleCounts`), [`crate::model`], [`super::build`],
//! [`super::search`], [`super::goal`], [`super::round_trip`].

use std::time::Instant;

use axel_geom::{Btm, Corridor, Corridors, Pt, RegionReport, SearchStatus, Shp, Sleeve};

use super::build::Planner;
use crate::error::{PlanError, Result};
use crate::model::{Failure, Infeasibility, Plan, PlanTimings, SleeveVerdict};
use crate::reach::{Deferrer, FREE, IN_SLEEVE, ReachGrid, Walk, walk};
use crate::world::HoleCounts;

/// A stage of a plan, reported to a progress callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Building the region and its BTM.
    Region,
    /// Examining sleeve `rank` (its reachable-set grid and passability walk).
    Sleeve {
        /// Best-first rank.
        rank: usize,
    },
    /// Descent and ascent paths in the chosen sleeve.
    Paths,
}

/// The sleeves from an anchor to a goal with their SHPs (what `axel sleeves` shows).
#[derive(Debug, Clone)]
pub struct SleeveSet {
    /// What region cleaning changed.
    pub region: RegionReport,
    /// What the tether-hole mask holds (the whole terrain).
    pub tether_holes: HoleCounts,
    /// The BTM.
    pub btm: Btm,
    /// The sleeves, best first.
    pub sleeves: Vec<Sleeve>,
    /// Their SHPs.
    pub shps: Vec<Shp>,
    /// Each one's distinctness: the Hausdorff distance of its SHP to the better ones' (the
    /// smallest), metres; `None` for the best.
    pub distinctness_m: Vec<Option<f64>>,
    /// The search's state after the last one.
    pub search: SearchStatus,
}

/// What the planner's checks of one sleeve found: a plan (its `rejected` list, search status
/// and timings left for the loop to fill in), or the first failure.
#[derive(Debug, Clone)]
pub(crate) enum SleeveOutcome {
    /// The sleeve admits a round trip.
    Passes(Box<Plan>),
    /// It does not, and why.
    Fails(Failure),
}

/// One sleeve to check ([`Planner::check_sleeve`]): the BTM it lies in, the sleeve and its
/// SHP, its rank, the cell the descent starts from (the anchor's, or a replanning rover's) and
/// cells taken from the rover's free ground (obstacles seen on the way).
#[derive(Clone, Copy)]
pub(super) struct SleeveCheck<'a> {
    pub(super) btm: &'a Btm,
    pub(super) sleeve: &'a Sleeve,
    pub(super) shp: &'a Shp,
    pub(super) rank: usize,
    pub(super) from_cell: (usize, usize),
    pub(super) extra_blocked: &'a [(usize, usize)],
}

impl Planner {
    /// One sleeve of the loop on its own, for a replan ([`super::replan`]): [`Planner::check_sleeve`]
    /// with the descent starting at `descent_from` (DEM frame) instead of the anchor and
    /// `extra_blocked` cells (obstacles seen on the way) taken from the rover's free ground.
    pub(crate) fn try_sleeve(
        &self,
        btm: &Btm,
        sleeve: &Sleeve,
        rank: usize,
        descent_from: Pt,
        extra_blocked: &[(usize, usize)],
    ) -> Result<SleeveOutcome> {
        let from_cell = self.check_point(descent_from, "rover")?;
        let shp = sleeve.shp(btm)?;
        let check = SleeveCheck {
            btm,
            sleeve,
            shp: &shp,
            rank,
            from_cell,
            extra_blocked,
        };
        self.check_sleeve(&check, &mut PlanTimings::default(), &mut |_| {})
    }

    /// The planner's checks of one sleeve, in order: the goal's pre-check from the SHP alone,
    /// the reachable-set grid, the passability walk, then the round trip with its tensions;
    /// the plan, or the first failure. Adds each stage's seconds to `timings`.
    fn check_sleeve(
        &self,
        check: &SleeveCheck<'_>,
        timings: &mut PlanTimings,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<SleeveOutcome> {
        let SleeveCheck {
            btm,
            sleeve,
            shp,
            rank,
            from_cell,
            extra_blocked,
        } = *check;
        let anchor_cell = self.check_point(sleeve.start, "anchor")?;
        let goal_cell = self.check_point(sleeve.end, "goal")?;
        let t1 = Instant::now();
        if let Some(failure) = self.goal_check(shp, sleeve.end, goal_cell) {
            timings.reach_s += t1.elapsed().as_secs_f64();
            return Ok(SleeveOutcome::Fails(failure));
        }
        let lenders = self.memo.reach.get();
        let lenders: Vec<&ReachGrid> = lenders.iter().map(std::sync::Arc::as_ref).collect();
        let mut grid = ReachGrid::new(
            btm,
            sleeve,
            &self.terrain,
            &self.limits,
            self.params.tether_length_m,
            self.params.docking_m(self.terrain.cell_m()),
            &lenders,
        )?;
        drop(lenders);
        for &(c, r) in extra_blocked {
            if let Some(i) = grid.index(c, r) {
                grid.flags[i] &= !FREE;
            }
        }
        let grid = std::sync::Arc::new(grid);
        // Whatever its sleeve's verdict, the grid lends its tethers to this thread's next.
        self.memo.reach.store_recent(std::sync::Arc::clone(&grid));
        // The descent's flood from the anchor needs the grid alone: made beside the walk (the
        // core it leaves idle), and dropped when the walk fails.
        let (walked, anchor_flood) = rayon::join(
            || self.walk_sleeve(&grid, anchor_cell, goal_cell),
            || Self::anchor_flood(&grid, anchor_cell),
        );
        timings.reach_s += t1.elapsed().as_secs_f64();
        let walked = match walked {
            Ok(w) => w,
            Err(failure) => return Ok(SleeveOutcome::Fails(failure)),
        };
        progress(Stage::Paths);
        let t2 = Instant::now();
        let trip = self.round_trip(
            btm,
            sleeve,
            shp,
            &grid,
            &walked,
            [anchor_cell, from_cell, goal_cell],
            anchor_flood,
            rank,
        );
        timings.paths_s += t2.elapsed().as_secs_f64();
        // A plan's chosen grid (not a replan's, whose cells the rover's new obstacles took) is
        // the one later plans' grids reuse.
        if extra_blocked.is_empty() && matches!(trip, Ok(SleeveOutcome::Passes(_))) {
            self.memo.reach.store(grid);
        }
        trip
    }

    /// The `k` best sleeves from `anchor` to `goal` with their SHPs (§4.5.3–4.5.4, Fig. 4.19).
    pub fn sleeves(&self, anchor: Pt, goal: Pt, k: usize) -> Result<SleeveSet> {
        self.check_point(anchor, "anchor")?;
        self.check_point(goal, "goal")?;
        let (region, btm) = self.region_and_btm(anchor, goal)?;
        let mut corridors = self.corridors(&btm, anchor, goal, false)?;
        let (mut sleeves, mut shps, mut distinctness_m) = (Vec::new(), Vec::new(), Vec::new());
        while sleeves.len() < k {
            let Some(c) = corridors.next_corridor()? else {
                break;
            };
            sleeves.push(c.sleeve);
            shps.push(c.shp);
            distinctness_m.push(c.distinctness_m);
        }
        let search = corridors.status();
        Ok(SleeveSet {
            distinctness_m,
            region: region.report(),
            tether_holes: self.holes.counts(),
            btm,
            sleeves,
            shps,
            search,
        })
    }

    /// The anchor reachable-set grid of sleeve `index` of `set` (from [`Planner::sleeves`]).
    pub fn reach_grid(&self, set: &SleeveSet, index: usize) -> Result<ReachGrid> {
        let sleeve = set.sleeves.get(index).ok_or(PlanError::InvalidParameter {
            name: "index",
            value: index as f64,
            reason: "no sleeve with that rank in the set",
        })?;
        ReachGrid::new(
            &set.btm,
            sleeve,
            &self.terrain,
            &self.limits,
            self.params.tether_length_m,
            self.params.docking_m(self.terrain.cell_m()),
            &[],
        )
    }

    /// A round trip from `anchor` to `goal` (DEM frame, metres), or
    /// [`PlanError::Infeasible`] with every sleeve's failure.
    pub fn plan(&self, anchor: Pt, goal: Pt) -> Result<Plan> {
        self.plan_with_progress(anchor, goal, &mut |_| {})
    }

    /// [`Planner::plan`], reporting each stage to `progress`.
    pub fn plan_with_progress(
        &self,
        anchor: Pt,
        goal: Pt,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Plan> {
        let t_start = Instant::now();
        let mut timings = PlanTimings::default();
        let anchor_cell = self.check_point(anchor, "anchor")?;
        let goal_cell = self.check_point(goal, "goal")?;
        progress(Stage::Region);
        // The band's local planes (every sleeve cell reads one) are fitted by the cores the
        // region's serial tracing leaves idle.
        let (r0, r1) = self.band_rows(anchor, goal);
        let (region, ()) = rayon::join(
            || self.region_and_btm(anchor, goal),
            || self.terrain.local_planes().prefit_rows(r0..r1 + 1),
        );
        let (_, btm) = region?;
        let btm = std::sync::Arc::new(btm);
        // Kept for a replan of this plan (`Planner::replan`), which updates it locally.
        self.memo
            .store_region_btm(anchor, goal, std::sync::Arc::clone(&btm));
        timings.region_s = t_start.elapsed().as_secs_f64();
        self.plan_on(
            &btm,
            [anchor_cell, goal_cell],
            (anchor, goal),
            t_start,
            timings,
            progress,
        )
    }

    /// [`Planner::plan`] in `btm`, a region's BTM holding both points (a mission's, which holds
    /// every target): the loop over sleeves without the region step.
    pub(crate) fn plan_in(&self, btm: &Btm, anchor: Pt, goal: Pt) -> Result<Plan> {
        let t_start = Instant::now();
        let anchor_cell = self.check_point(anchor, "anchor")?;
        let goal_cell = self.check_point(goal, "goal")?;
        self.plan_on(
            btm,
            [anchor_cell, goal_cell],
            (anchor, goal),
            t_start,
            PlanTimings::default(),
            &mut |_| {},
        )
    }

    /// The loop over sleeves of [`Planner::plan_with_progress`] in `btm`.
    fn plan_on(
        &self,
        btm: &Btm,
        [anchor_cell, goal_cell]: [(usize, usize); 2],
        (anchor, goal): (Pt, Pt),
        t_start: Instant,
        mut timings: PlanTimings,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Plan> {
        let mut search = self.corridors(btm, anchor, goal, true)?;
        let mut verdicts = Vec::new();
        let mut rank = 0;
        // Sleeves sharing the anchors where a better one's walk failed wait here until the
        // search has nothing else (`crate::reach`'s deferral).
        let mut order = Deferrer::default();
        let status_of = |search: &Corridors<'_, &Btm>, deferred: usize| SearchStatus {
            deferred_sharing_failure: deferred,
            ..search.status()
        };
        while rank < self.params.max_sleeves {
            let t0 = Instant::now();
            let next = order.next(|c: &Corridor| &c.shp, &mut || {
                search.next_corridor().map_err(PlanError::from)
            })?;
            let Some(Corridor {
                sleeve,
                shp,
                distinctness_m,
            }) = next
            else {
                break;
            };
            timings.sleeves_s += t0.elapsed().as_secs_f64();
            progress(Stage::Sleeve { rank });
            let verdict = |failure| SleeveVerdict {
                rank,
                shp_length_m: shp.length_m,
                anchors: shp.anchors.iter().map(|a| a.point).collect(),
                distinctness_m,
                failure,
            };
            let check = SleeveCheck {
                btm,
                sleeve: &sleeve,
                shp: &shp,
                rank,
                from_cell: anchor_cell,
                extra_blocked: &[],
            };
            match self.check_sleeve(&check, &mut timings, progress)? {
                SleeveOutcome::Passes(mut plan) => {
                    timings.total_s = t_start.elapsed().as_secs_f64();
                    plan.timings = timings;
                    plan.rejected = verdicts;
                    plan.search = Some(status_of(&search, order.deferred()));
                    return Ok(*plan);
                }
                SleeveOutcome::Fails(failure) => {
                    order.record(&shp, &failure);
                    verdicts.push(verdict(failure));
                }
            }
            rank += 1;
        }
        let status = status_of(&search, order.deferred());
        // When the search's filters left nothing to examine, say why the shortest sleeve fails.
        let shortest = if verdicts.is_empty() {
            drop(search);
            self.shortest_failure(btm, anchor, goal, goal_cell)?
        } else {
            None
        };
        Err(PlanError::Infeasible(Box::new(Infeasibility {
            anchor,
            goal,
            sleeves_considered: verdicts.len(),
            search_exhausted: status.exhausted,
            verdicts,
            search: Some(status),
            shortest,
        })))
    }

    /// The passability walk of one sleeve's grid.
    fn walk_sleeve(
        &self,
        grid: &ReachGrid,
        anchor_cell: (usize, usize),
        goal_cell: (usize, usize),
    ) -> std::result::Result<Walk, Failure> {
        let in_sleeve = |c: (usize, usize)| {
            grid.index(c.0, c.1)
                .filter(|&i| grid.flags[i] & IN_SLEEVE != 0)
        };
        let Some(g) = in_sleeve(goal_cell) else {
            return Err(Failure::GoalBlocked);
        };
        let Some(a) = in_sleeve(anchor_cell) else {
            return Err(Failure::NoReturn {
                reachable_cells: 0,
                miss_deg: None,
            });
        };
        walk(grid, &self.limits, g, a, self.params.tether_length_m)
    }
}
