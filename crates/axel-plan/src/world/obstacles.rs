//! The region of a planning job from the terrain: the rows between the anchor's and the goal's
//! of an obstacle map, with its positive obstacles' outlines as holes (§4.4: negative obstacles
//! do not snag the tether; §4.7).
//!
//! Entry points: [`RegionFromObstacles::from_obstacles`] (traced on the label grid),
//! [`RegionFromObstacles::from_outlines`] (the polygon path): axel-geom's `Region` knows no
//! terrain, so these two constructors come with this trait (`use axel_plan::RegionFromObstacles`
//! to write `Region::from_obstacles(..)`).
//!
//! May touch: axel-terrain's `ObstacleMap`/`Outline`, [`super::free_region`], axel-geom's
//! `Region`.

use axel_geom::{Region, RegionOptions};
use axel_terrain::{ObstacleClass, ObstacleMap, Outline};

use super::free_region::{PositiveObstacles, traced_region_on};
use crate::error::{PlanError, Result};

/// The region of a planning job from an obstacle map: axel-geom's [`Region`] built from
/// axel-terrain's obstacles.
pub trait RegionFromObstacles: Sized {
    /// The tether-demand region between the anchor's row and the goal's row of `map` (the whole
    /// width, one row of margin each side) with the positive obstacles as holes, traced exactly
    /// on the label grid ([`crate::traced_region_on`]: obstacles across the band's border are
    /// notches of their own shape), simplified inward by `tolerance_m` (0: the cell edges);
    /// `opts.min_hole_area_m2` drops small holes.
    fn from_obstacles(
        map: &ObstacleMap,
        tolerance_m: f64,
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: RegionOptions,
    ) -> Result<Self>;

    /// The region from outlines already computed, the polygon way: the outlines as holes, and
    /// those crossing the band's border merged into it by their convex hull's piece (see
    /// `Region::between_rows`); [`RegionFromObstacles::from_obstacles`] traces the border
    /// exactly instead.
    fn from_outlines(
        map: &ObstacleMap,
        outlines: &[Outline],
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: RegionOptions,
    ) -> Result<Self>;
}

impl RegionFromObstacles for Region {
    fn from_obstacles(
        map: &ObstacleMap,
        tolerance_m: f64,
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: RegionOptions,
    ) -> Result<Self> {
        traced_region_on(
            &PositiveObstacles(map),
            anchor,
            goal,
            tolerance_m,
            opts.min_hole_area_m2,
        )
    }

    fn from_outlines(
        map: &ObstacleMap,
        outlines: &[Outline],
        anchor: [f64; 2],
        goal: [f64; 2],
        opts: RegionOptions,
    ) -> Result<Self> {
        // The grid's outer cell edges (origin_m is the centre of cell (0, 0)); outlines run
        // along the same cell edges.
        let [x_min, x_max, y_lo, y_hi] = map.extent_m();
        let cy = map.cell_m()[1];
        for (what, p) in [("anchor", anchor), ("goal", goal)] {
            if !(p[0] >= x_min && p[0] <= x_max && p[1] >= y_lo && p[1] <= y_hi) {
                return Err(PlanError::PointOutsideRegion {
                    what,
                    x: p[0],
                    y: p[1],
                });
            }
        }
        let row = |y: f64| {
            (((y - y_lo) / cy).floor().max(0.0) as usize).min(map.height().saturating_sub(1))
        };
        // One row of margin on each side (where the map has it) keeps the anchor and the goal
        // strictly inside the region when they sit on a row boundary, as (550, 1100) does.
        let (r0, r1) = (
            row(anchor[1].min(goal[1])).saturating_sub(1),
            (row(anchor[1].max(goal[1])) + 1).min(map.height().saturating_sub(1)),
        );
        let y_top = y_lo + r0 as f64 * cy;
        let y_bottom = y_lo + (r1 + 1) as f64 * cy;
        let holes: Vec<(u32, Vec<[f64; 2]>)> = outlines
            .iter()
            .filter(|o| o.class == ObstacleClass::Positive)
            .filter(|o| {
                let (lo, hi) = o
                    .vertices
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                        (l.min(p[1]), h.max(p[1]))
                    });
                hi > y_top && lo < y_bottom
            })
            .map(|o| (o.obstacle_id, o.vertices.clone()))
            .collect();
        Ok(Self::between_rows(
            x_min, x_max, y_top, y_bottom, holes, opts,
        )?)
    }
}
