//! The round trip in a sleeve that passed the passability walk (Definition 4.5): the descent
//! inside the safe set (usable cells connected to the descent's start) and the ascent inside
//! the union of the anchor reachable sets the walk found, each a grid path with the chosen
//! [`crate::PathCost`] (where that is not steerable against the tether, the shortest that is:
//! `paths::steering`); waypoints with the taut tether and its predicted tension; the tether's
//! rating checked; the intermediate anchors with their wraps and snag risks; the reachable
//! sets as a raster; all of it as a [`Plan`].
//!
//! Entry point (crate-internal): `Planner::round_trip` → `SleeveOutcome`.
//!
//! May touch: axel-geom (BTM, sleeve, SHP), [`crate::reach`] (grid, walk, flood),
//! [`crate::paths`] (grid paths, waypoints, tether turning), [`crate::world`] (terrain, holes),
//! [`crate::model`], `super::sleeve_loop`'s `SleeveOutcome`.

use axel_geom::geom::dist;
use axel_geom::{Btm, Pt, Shp, Sleeve};
use rayon::prelude::*;

use super::build::Planner;
use super::sleeve_loop::SleeveOutcome;
use crate::error::{PlanError, Result};
use crate::model::{Failure, Plan, PlanAnchor, PlanTimings, ReachRaster, ReachSummary, snag_risk};
use crate::paths::{WaypointSpec, Window, find_path, first_unsteerable, steerable_path, waypoints};
use crate::reach::{IN_SLEEVE, ReachGrid, USABLE, Walk, flood_mask};

/// The two paths of a round trip, as polylines of cell centres (DEM frame).
struct Lines {
    descent: Vec<Pt>,
    ascent: Vec<Pt>,
}

/// The descent's safe set flooded from the anchor's own cell (where that cell is usable), and
/// its cell count: what [`Planner::anchor_flood`] makes beside the passability walk.
pub(super) type AnchorFlood = (Vec<bool>, usize);

impl Planner {
    /// The usable cells of `grid` connected to the anchor's own cell `anchor_cell`, where that
    /// cell is usable ([`Planner::round_trip`] floods from a docking cell otherwise): the
    /// descent's safe set, independent of the walk, so made beside it.
    pub(super) fn anchor_flood(
        grid: &ReachGrid,
        anchor_cell: (usize, usize),
    ) -> Option<AnchorFlood> {
        let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
        let a0 = grid.index(anchor_cell.0, anchor_cell.1)?;
        usable(a0).then(|| flood_mask(grid, &[a0], usable))
    }

    /// The descent and ascent in a sleeve that passed the walk, as a [`Plan`] (its `rejected`
    /// list left empty), or the tension's [`Failure::OverRating`], or the first point where the
    /// rover cannot steer against its tether, [`Failure::NotSteerable`]. `cells` are the anchor's,
    /// the descent's start (the anchor's, or a replanning rover's: [`super::replan`]) and the
    /// goal's.
    pub(super) fn round_trip(
        &self,
        btm: &Btm,
        sleeve: &Sleeve,
        shp: &Shp,
        grid: &ReachGrid,
        walked: &Walk,
        cells: [(usize, usize); 3],
        anchor_flood: Option<AnchorFlood>,
        rank: usize,
    ) -> Result<SleeveOutcome> {
        let [anchor_cell, from_cell, goal_cell] = cells;
        let a0 = grid.index(anchor_cell.0, anchor_cell.1).unwrap_or(0);
        let g = grid.index(goal_cell.0, goal_cell.1).unwrap_or(0);
        let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
        // The anchor's own cell, or where it is not usable (an anchor at a cell corner on a
        // steep plane), the walk's nearest cell within the docking distance; the descent's safe
        // set floods from it. With the anchor's own cell, the flood was made beside the walk.
        let (ascent_mask, (a, (descent_mask, descent_cells))) = if let Some(flood) = anchor_flood {
            (walked.union_mask(grid), (a0, flood))
        } else {
            // `anchor_flood` is `None` exactly where the anchor's cell is not usable: the grid's
            // window always holds the cell of the sleeve's start.
            let ascent_mask = walked.union_mask(grid);
            let centre = |i: usize| {
                let (c, r) = grid.cell(i);
                self.terrain.cell_centre(c, r)
            };
            let a = grid
                .dock
                .iter()
                .copied()
                .filter(|&d| ascent_mask[d])
                .min_by(|&x, &y| {
                    dist(centre(x), sleeve.start).total_cmp(&dist(centre(y), sleeve.start))
                })
                .unwrap_or(a0);
            (ascent_mask, (a, flood_mask(grid, &[a], usable)))
        };
        // The descent starts at the (docked) anchor, or where a replanning rover (or a
        // mission's next leg) is; outside the sleeve's window, or outside the anchor's safe
        // set, there is no descent from there.
        let from = if from_cell == anchor_cell {
            Some(a)
        } else {
            grid.index(from_cell.0, from_cell.1)
        };
        let Some(from) = from.filter(|&f| descent_mask[f]) else {
            return Ok(SleeveOutcome::Fails(Failure::NoReturn {
                reachable_cells: descent_cells,
                miss_deg: None,
            }));
        };
        let mut lines = self.grid_paths(grid, &descent_mask, &ascent_mask, [from, g, a])?;
        let mut warnings = Vec::new();
        let spec = WaypointSpec {
            terrain: &self.terrain,
            limits: &self.limits,
            rover: &self.params.rover,
            spacing_m: self.params.waypoint_spacing_m,
            tether_friction: self.params.tether_friction,
            mu: self.params.controllability.mu(),
            docking_m: self.params.docking_m(self.terrain.cell_m()),
        };
        // Every point of both paths within the steering bound: where the shortest path is
        // not, the shortest whose every step is; where none is, the sleeve fails at the
        // shortest path's first unsteerable point (the next sleeve may route elsewhere).
        let steer = spec.steer();
        let window = self.window_of(grid);
        // The two paths are independent: checked side by side, the descent's failure first.
        let fix = |line: &[Pt], mask: &[bool], (from, to): (usize, usize)| {
            let Some((point, at)) = first_unsteerable(&steer, grid, line) else {
                return Ok(None);
            };
            steerable_path(&steer, grid, &window, mask, from, to)
                .filter(|p| first_unsteerable(&steer, grid, p).is_none())
                .map(Some)
                .ok_or_else(|| Failure::NotSteerable {
                    point,
                    anchor_index: walked.chain.iter().position(|&x| x == at.node),
                    bearing_deg: at.bearing_in_plane_rad.to_degrees(),
                    bound_deg: at.bound_in_plane_rad.unwrap_or(0.0).to_degrees(),
                    slope_deg: at.slope_rad.to_degrees(),
                })
        };
        let (descent_fix, ascent_fix) = rayon::join(
            || fix(&lines.descent, &descent_mask, (from, g)),
            || fix(&lines.ascent, &ascent_mask, (g, a)),
        );
        for (line, fixed) in [
            (&mut lines.descent, descent_fix),
            (&mut lines.ascent, ascent_fix),
        ] {
            match fixed {
                Ok(Some(p)) => *line = p,
                Ok(None) => {}
                Err(failure) => return Ok(SleeveOutcome::Fails(failure)),
            }
        }
        let ((descent, descent_warnings), (ascent, ascent_warnings)) = rayon::join(
            || waypoints(&spec, grid, walked, &lines.descent),
            || waypoints(&spec, grid, walked, &lines.ascent),
        );
        warnings.extend(descent_warnings.into_iter().chain(ascent_warnings));
        let length = |p: &[Pt]| p.windows(2).map(|s| dist(s[0], s[1])).sum::<f64>();
        let both = || descent.iter().chain(&ascent);
        let max_tension_n = both().filter_map(|w| w.tension_n).fold(0.0, f64::max);
        let max_anchor_tension_n = both()
            .filter_map(|w| w.anchor_tension_n)
            .fold(0.0, f64::max);
        let rating_n = self.params.rover.tether_rating;
        let worst = max_tension_n.max(max_anchor_tension_n);
        if worst > rating_n {
            return Ok(SleeveOutcome::Fails(Failure::OverRating {
                max_tension_n: worst,
                rating_n,
            }));
        }
        let max_tether_length_m = both().map(|w| w.tether_length_m).fold(0.0, f64::max);
        let least = both().min_by(|x, y| x.margin_deg.total_cmp(&y.margin_deg));
        let (least_margin_deg, least_margin_at) =
            (least.map(|w| w.margin_deg), least.map(|w| w.point));
        let (classes, intermediate_anchors) = rayon::join(
            || reach_classes(grid, &descent_mask, walked),
            || self.intermediate_anchors(btm, sleeve, shp, grid, walked),
        );
        warnings.extend(nodata_wraps_warning(&intermediate_anchors));
        Ok(SleeveOutcome::Passes(Box::new(Plan {
            feasible: true,
            anchor: sleeve.start,
            goal: sleeve.end,
            sleeve_rank: rank,
            sleeves_considered: rank + 1,
            sleeve_triangles: sleeve.triangles.iter().map(|&t| btm.tri_pts(t)).collect(),
            shp: shp.path.clone(),
            shp_length_m: shp.length_m,
            intermediate_anchors,
            descent_length_m: length(&lines.descent),
            ascent_length_m: length(&lines.ascent),
            descent,
            ascent,
            max_tension_n,
            max_anchor_tension_n,
            tether_rating_n: rating_n,
            max_tether_length_m,
            least_margin_deg,
            least_margin_at,
            reach: ReachSummary {
                sleeve_cells: grid.cells_in_sleeve(),
                usable_cells: grid.usable_cells(),
                descent_cells,
                ascent_cells: ascent_mask
                    .par_iter()
                    .with_min_len(1 << 16)
                    .filter(|&&b| b)
                    .count(),
            },
            rejected: Vec::new(),
            search: None,
            warnings,
            timings: PlanTimings::default(),
            reach_raster: ReachRaster {
                window: grid.window(),
                classes,
            },
        })))
    }

    /// The descent from window cell `from` to the goal's `g` inside `descent_mask` and the
    /// ascent from `g` to the anchor's `a` inside `ascent_mask` (`cells` = `[from, g, a]`),
    /// found side by side (they are independent); an error when the walk connected a set
    /// the grid path cannot cross (it never should).
    fn grid_paths(
        &self,
        grid: &ReachGrid,
        descent_mask: &[bool],
        ascent_mask: &[bool],
        cells: [usize; 3],
    ) -> Result<Lines> {
        let [from, g, a] = cells;
        let window = self.window_of(grid);
        let cost = self.params.path_cost;
        let no_path = || PlanError::InvalidGeometry {
            what: "no grid path inside a reachable set the walk connected",
        };
        let (descent, ascent) = rayon::join(
            || find_path(&window, descent_mask, from, g, cost),
            || find_path(&window, ascent_mask, g, a, cost),
        );
        Ok(Lines {
            descent: descent.ok_or_else(no_path)?,
            ascent: ascent.ok_or_else(no_path)?,
        })
    }

    /// The cells of `grid` as the path searches see them.
    fn window_of(&self, grid: &ReachGrid) -> Window {
        Window {
            cols: grid.cols,
            rows: grid.rows,
            origin_m: self.terrain.cell_centre(grid.col0, grid.row0),
            cell_m: self.terrain.cell_m(),
        }
    }

    /// The intermediate anchors of the walk's chain (a₁ … a_k) with their obstacles, sides,
    /// reachable sets, the goal's taut tether's wrap at each, and its snag risk.
    fn intermediate_anchors(
        &self,
        btm: &Btm,
        sleeve: &Sleeve,
        shp: &Shp,
        grid: &ReachGrid,
        walked: &Walk,
    ) -> Vec<PlanAnchor> {
        // The goal's taut tether through the chain, for each anchor's wrap angle.
        let mut tether: Vec<Pt> = walked
            .chain
            .iter()
            .map(|&n| grid.map.node(n).point)
            .collect();
        tether.push(sleeve.end);
        walked.chain[1..]
            .iter()
            .zip(walked.sets().skip(1))
            .enumerate()
            .map(|(j, (&n, set))| {
                let node = grid.map.node(n);
                let known = shp.anchors.iter().find(|x| x.vertex == node.vertex);
                let obstacle_id = btm.vertex_obstacle_id(node.vertex);
                // On the surface the tether lies on (the developed plane), as the waypoints'.
                let wrap_rad = self.terrain.tether_surface().turning_rad(&tether[j..j + 3]);
                let height_m = obstacle_id.and_then(|id| self.holes.holding_height_m(id));
                PlanAnchor {
                    point: node.point,
                    obstacle_id,
                    side: known.map(|x| x.side),
                    reachable_cells: set.len(),
                    wrap_deg: wrap_rad.to_degrees(),
                    height_above_plane_m: height_m,
                    snag_risk: height_m.map(|h| snag_risk(wrap_rad, h, self.holes.snag_height_m())),
                    on_nodata: obstacle_id.is_none()
                        && self.holes.nodata_touches(&self.terrain, node.point),
                }
            })
            .collect()
    }
}

/// The warning a plan carries when its tether wraps a no-data hole: unknown ground is
/// assumed to hold it there (anchors named a1, a2, … as the plan's summaries name them).
fn nodata_wraps_warning(anchors: &[PlanAnchor]) -> Option<String> {
    let named: Vec<String> = anchors
        .iter()
        .enumerate()
        .filter(|(_, a)| a.on_nodata)
        .map(|(j, _)| format!("a{}", j + 1))
        .collect();
    (!named.is_empty()).then(|| {
        format!(
            "the tether wraps a no-data hole at {}: the plan assumes the unknown ground there holds it as an obstacle would (height and snag risk unknown); survey or fill the hole before trusting those wraps",
            named.join(", ")
        )
    })
}

/// The class of every cell of `grid`'s window for [`ReachRaster`]: outside the sleeve, in it,
/// in the descent's safe set, or the deepest ascent set holding it (the sets are nested:
/// C_j ⊆ C_{j−1}).
fn reach_classes(grid: &ReachGrid, descent_mask: &[bool], walked: &Walk) -> Vec<u8> {
    let mut classes = vec![ReachRaster::OUTSIDE; grid.flags.len()];
    classes
        .par_iter_mut()
        .zip(&grid.flags)
        .zip(descent_mask)
        .with_min_len(1 << 14)
        .for_each(|((c, &flags), &descent)| {
            if flags & IN_SLEEVE != 0 {
                *c = if descent {
                    ReachRaster::DESCENT
                } else {
                    ReachRaster::SLEEVE
                };
            }
        });
    // Each cell the deepest set's class: the sets are prefixes of one list, C_{j+1} of C_j,
    // so C_j's cells past C_{j+1}'s are the ones whose deepest set is C_j.
    let sets: Vec<&[usize]> = walked.sets().collect();
    for (j, set) in sets.iter().enumerate() {
        let deeper = sets.get(j + 1).map_or(0, |s| s.len());
        for &i in &set[deeper..] {
            classes[i] = ReachRaster::ascent(j);
        }
    }
    classes
}
