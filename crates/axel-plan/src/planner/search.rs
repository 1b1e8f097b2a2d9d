//! The planner's region and sleeve search for one anchor and goal: the region traced on the
//! grid and its BTM, the sleeve search over it with this planner's filters (tether length, SHP
//! segments the rover can never hold, last tether vertices that cannot hold the goal), and
//! corridors (near-duplicates skipped).
//!
//! Entry points (crate-internal): `Planner::search`, `Planner::corridors`,
//! `Planner::region_and_btm`; public: [`Planner::region_btm`], [`Planner::region`].
//!
//! May touch: axel-geom (BTM, sleeve search, corridors), [`crate::world`] (the traced region,
//! the terrain's rows, the angle limits), [`super::goal`] (the last-vertex filter).

use axel_geom::{Btm, Corridors, Pt, Region, SegmentFilter, SleeveSearch, SleeveSearchOptions};

use super::build::Planner;
use crate::error::Result;
use crate::world::{band_rows, tether_angle_on_slope, traced_region};

impl Planner {
    pub(super) fn region_and_btm(&self, anchor: Pt, goal: Pt) -> Result<(Region, Btm)> {
        let region = traced_region(
            &self.terrain,
            &self.holes,
            anchor,
            goal,
            self.params.outline_tolerance_m,
            self.params.min_hole_area_m2,
        )?;
        let btm = region.triangulate()?;
        Ok((region, btm))
    }

    /// The sleeve search of this planner over `btm`: corridors unless `all_classes`, no sleeve
    /// longer than the tether, and no SHP segment past whose far end the rover could never hold
    /// the tether's direction ([`Planner::segment_filter`]).
    ///
    /// For a plan (`for_plan`), sleeves whose last tether vertex cannot hold the goal are dropped
    /// inside the search too ([`LastVertexFilter`]): the planner would reject each of them, and
    /// their number grows exponentially with the small obstacles they pass.
    pub(crate) fn search<'b>(
        &self,
        btm: &'b Btm,
        anchor: Pt,
        goal: Pt,
        for_plan: bool,
    ) -> Result<SleeveSearch<&'b Btm>> {
        let opts = SleeveSearchOptions {
            max_expansions: self.params.max_expansions,
            corridors: !self.params.all_classes,
            max_length_m: self.params.tether_length_m,
        };
        let t = &self.terrain;
        let (r0, r1) = band_rows((t.origin_m()[1], t.cell_m()[1], t.height()), anchor, goal);
        let search = btm
            .sleeves_with(anchor, goal, opts)?
            .with_segment_filter(self.segment_filter(r0, r1));
        Ok(match self.last_vertex_filter(btm, anchor, goal) {
            Some(filter) if for_plan => search.with_last_vertex_filter(filter),
            _ => search,
        })
    }

    /// The corridors of `Planner::search` (every class with `all_classes`).
    pub(super) fn corridors<'b>(
        &self,
        btm: &'b Btm,
        anchor: Pt,
        goal: Pt,
        for_plan: bool,
    ) -> Result<Corridors<'b, &'b Btm>> {
        let gap = if self.params.all_classes {
            0.0
        } else {
            self.params.min_distinctness_m
        };
        Ok(Corridors::new(
            self.search(btm, anchor, goal, for_plan)?,
            btm,
            gap,
            self.distinctness_step_m(),
        ))
    }

    /// Sampling step of the distinctness (Hausdorff distance): half a cell.
    fn distinctness_step_m(&self) -> f64 {
        0.5 * self.terrain.cell_m()[0].min(self.terrain.cell_m()[1])
    }

    /// The test of an SHP segment a → b the search fixes: b becomes a tether vertex only when the
    /// rover crosses the ray from a through b beyond b, its tether then pointing straight back
    /// along it; if on every row that ray crosses inside the band (rows `r0..=r1`) Eq. 4.41 (or
    /// the chosen test) refuses that direction by more than a cell's worth of angle, no sleeve
    /// through a → b can be driven, and the search drops them all.
    fn segment_filter(&self, r0: usize, r1: usize) -> SegmentFilter {
        let t = &self.terrain;
        let limits = self.limits.clone();
        let slopes: Vec<f64> = (0..t.height()).map(|r| t.slope_rad(r)).collect();
        let (o, c) = (t.origin_m(), t.cell_m());
        let half_diag = 0.5 * c[0].hypot(c[1]);
        let (x_lo, x_hi) = (o[0] - 0.5 * c[0], o[0] + (t.width() as f64 - 0.5) * c[0]);
        let (y_lo, y_hi) = (
            o[1] + (r0 as f64 - 0.5) * c[1],
            o[1] + (r1 as f64 + 0.5) * c[1],
        );
        let row_of = move |y: f64| (((y - o[1]) / c[1] + 0.5).floor().max(0.0) as usize).min(r1);
        std::sync::Arc::new(move |a: Pt, b: Pt| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            if len == 0.0 {
                return true;
            }
            // Where the ray from b leaves the band.
            let exit = |p: f64, d: f64, lo: f64, hi: f64| {
                if d > 0.0 {
                    (hi - p) / d
                } else if d < 0.0 {
                    (lo - p) / d
                } else {
                    f64::INFINITY
                }
            };
            let s = exit(b[0], dx, x_lo, x_hi)
                .min(exit(b[1], dy, y_lo, y_hi))
                .max(0.0);
            let (ra, rb) = (row_of(b[1]).max(r0), row_of(b[1] + s * dy).max(r0));
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            (lo..=hi).any(|row| {
                let alpha = slopes[row];
                let theta = tether_angle_on_slope(alpha, [-dx, -dy]);
                let slack = (half_diag / len).atan() / alpha.cos() + 1e-6;
                theta.abs() - limits.limit_toward(row, theta) <= slack
            })
        })
    }

    /// The BTM of the region [`Planner::plan`] triangulates for `anchor` and `goal` (what a
    /// replan updates locally, [`Planner::replan_in`]).
    pub fn region_btm(&self, anchor: Pt, goal: Pt) -> Result<Btm> {
        Ok(self.region_and_btm(anchor, goal)?.1)
    }

    /// The region [`Planner::plan`] and [`Planner::sleeves`] search for `anchor` and `goal`:
    /// the band's free component traced on the grid with this planner's tether holes cut out
    /// (positive obstacles at least the snag height high, crater rims, no-data).
    pub fn region(&self, anchor: Pt, goal: Pt) -> Result<Region> {
        self.check_point(anchor, "anchor")?;
        self.check_point(goal, "goal")?;
        Ok(self.region_and_btm(anchor, goal)?.0)
    }
}
