//! What an SHP alone proves at the goal, without a reachable-set grid: the taut tether longer
//! than the tether, or the goal's tether angle from the last tether vertex beyond the
//! controllable limit by more than half a cell can change. The sleeve loop prunes with it, the
//! search's last-vertex filter drops sleeves by it, and an infeasible plan whose search left
//! nothing to examine reports it for the shortest sleeve.
//!
//! Entry points: [`Planner::goal_failure`]; crate-internal `Planner::goal_check`,
//! `Planner::last_vertex_filter`, `Planner::shortest_failure`.
//!
//! May touch: axel-geom (SHP, BTM vertices, the sleeve search), [`crate::world`] (terrain,
//! angle limits), [`crate::model`] (`Failure`, `SleeveVerdict`).

use axel_geom::geom::{dist, norm};
use axel_geom::{Btm, LastVertexFilter, Pt, Shp, SleeveSearchOptions};

use super::build::Planner;
use crate::error::Result;
use crate::model::{Failure, SleeveVerdict};

impl Planner {
    /// The shortest sleeve over `btm` (no goal filter) with the failure its SHP alone proves at
    /// the goal, `None` when there is no sleeve or the grid would have to decide.
    pub(super) fn shortest_failure(
        &self,
        btm: &Btm,
        anchor: Pt,
        goal: Pt,
        goal_cell: (usize, usize),
    ) -> Result<Option<SleeveVerdict>> {
        let opts = SleeveSearchOptions {
            max_expansions: self.params.max_expansions,
            corridors: true,
            max_length_m: f64::INFINITY,
        };
        let Some(sleeve) = btm.sleeves_with(anchor, goal, opts)?.next() else {
            return Ok(None);
        };
        let shp = sleeve.shp(btm)?;
        Ok(self
            .goal_check(&shp, goal, goal_cell)
            .map(|failure| SleeveVerdict {
                rank: 0,
                shp_length_m: shp.length_m,
                anchors: shp.anchors.iter().map(|a| a.point).collect(),
                distinctness_m: None,
                failure,
            }))
    }

    /// The failure at the goal of a sleeve whose SHP is `shp` that its SHP alone proves (the
    /// goal's tether angle from the last tether vertex beyond the controllable limit, or the
    /// tether too short), without a grid — what the loop prunes with, and what the search's
    /// last-vertex filter drops sleeves for. `None`: the grid has to decide.
    pub fn goal_failure(&self, shp: &Shp, goal: Pt) -> Result<Option<Failure>> {
        let cell = self.check_point(goal, "goal")?;
        Ok(self.goal_check(shp, goal, cell))
    }

    /// [`Planner::goal_failure`] for a goal already located. Conservative: the grid answers for
    /// the goal's cell centre, up to half a cell from the goal, so a failure counts only when it
    /// exceeds what that half cell can change (the angle by atan(½ diagonal / distance to the
    /// last tether vertex), the length by the half diagonal); closer calls go to the grid.
    pub(super) fn goal_check(
        &self,
        shp: &Shp,
        goal: Pt,
        goal_cell: (usize, usize),
    ) -> Option<Failure> {
        let t = &self.terrain;
        let half_diag = 0.5 * t.cell_m()[0].hypot(t.cell_m()[1]);
        let mut z = t.height_at(shp.path[0]);
        let mut len3 = 0.0;
        for w in shp.path.windows(2) {
            let z1 = t.height_at(w[1]);
            len3 += norm(dist(w[0], w[1]), z1 - z);
            z = z1;
        }
        if len3 > self.params.tether_length_m + half_diag {
            return Some(Failure::TetherTooShort {
                needed_m: len3,
                limit_m: self.params.tether_length_m,
            });
        }
        let last = shp.path[shp.path.len() - 2];
        let (miss, theta, lim) = self.goal_miss(last, goal, goal_cell.1)?;
        (miss > 0.0).then(|| Failure::GoalNotControllable {
            anchor_index: shp.anchors.len(),
            tether_angle_deg: theta.to_degrees(),
            theta_max_deg: lim.to_degrees(),
            miss_deg: if lim < 0.0 {
                theta.abs().to_degrees()
            } else {
                (theta.abs() - lim).to_degrees()
            },
        })
    }

    /// How far the goal's tether angle from `last` (its last tether vertex) misses the
    /// controllable limit on the goal's row beyond what half a cell can change (the angle by
    /// atan(½ diagonal / distance), and the in-plane angle by 1 / cos α more): `(miss, θ, limit)`
    /// in radians, `miss > 0` a certain failure; `None` within two cells of the goal or within
    /// the docking distance of it, where the grid decides.
    fn goal_miss(&self, last: Pt, goal: Pt, row: usize) -> Option<(f64, f64, f64)> {
        let t = &self.terrain;
        let half_diag = 0.5 * t.cell_m()[0].hypot(t.cell_m()[1]);
        let d = dist(last, goal);
        // Within the docking distance (and half a cell) of the vertex the rover may be docked
        // at the anchor there whatever the angle: the grid decides.
        if d <= 4.0 * half_diag || d <= self.params.docking_m(t.cell_m()) + half_diag {
            return None;
        }
        // The 3-D tether of the grid (local plane, developed direction) at the goal, taken
        // lying on the ground: a span over a concave stretch only lowers θ_max (its lift), so
        // leaving it out can only make this filter drop fewer sleeves; the grid decides.
        let (col, _) = t.cell_of(goal)?;
        let surface = t.tether_surface();
        let frame = t.local_frame(col, row);
        let at = surface.direction_at(goal, last, None, &frame);
        let theta = at.theta_rad;
        let lim = self
            .limits
            .limit_cell(frame.alpha_rad, theta, at.elevation_rad);
        let slack = (half_diag / d).atan() / frame.alpha_rad.cos() + 1e-6;
        Some((theta.abs() - lim - slack, theta, lim))
    }

    /// The last tether vertices from which the goal can be held (see [`Planner::goal_miss`]).
    pub(super) fn last_vertex_filter(
        &self,
        btm: &Btm,
        anchor: Pt,
        goal: Pt,
    ) -> Option<LastVertexFilter> {
        let (_, row) = self.terrain.cell_of(goal)?;
        let ok = |p: Pt| {
            self.goal_miss(p, goal, row)
                .is_none_or(|(miss, _, _)| miss <= 0.0)
        };
        Some(LastVertexFilter {
            vertices: btm.points().iter().map(|&p| ok(p)).collect(),
            start: ok(anchor),
        })
    }
}
