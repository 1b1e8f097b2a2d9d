//! The planner's region and sleeve search for one anchor and goal: the region traced on the
//! grid and its BTM, the sleeve search over it with this planner's filters (tether length, SHP
//! segments the rover can never hold, last tether vertices that cannot hold the goal), and
//! corridors (near-duplicates skipped).
//!
//! Entry points (crate-internal): `Planner::search`, `Planner::corridors`,
//! `Planner::region_and_btm`; public: [`Planner::region_btm`], [`Planner::region`].
//!
//! May touch: axel-geom (BTM, sleeve search, corridors), [`crate::world`] (the traced region,
//! the terrain's rows, local planes and tether surface, the angle limits), [`super::goal`] (the last-vertex filter).

use axel_geom::{Btm, Corridors, Pt, Region, SegmentFilter, SleeveSearch, SleeveSearchOptions};

use super::build::Planner;
use crate::error::Result;
use crate::world::{band_rows, traced_region};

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
    /// along it; if on every row that ray crosses inside the band (rows `r0..=r1`) the grid's
    /// per-cell test refuses that tether by more than a cell's worth of angle, no sleeve
    /// through a → b can be driven, and the search drops them all. The tether at the ray's
    /// point on each row is the grid's: the developed direction toward b read in that cell's
    /// local plane, taken lying on the ground (a span over a concave stretch only lowers the
    /// limit, so leaving it out drops fewer sleeves). The row planes with the row-lifted angle
    /// it replaced dropped sleeves on the low side of a cross slope that the grid passes.
    /// Verdicts are kept in the planner's memo per band ([`super::memo::SegmentVerdicts`]).
    fn segment_filter(&self, r0: usize, r1: usize) -> SegmentFilter {
        let t = std::sync::Arc::clone(&self.terrain);
        let limits = self.limits.clone();
        let (o, c) = (t.origin_m(), t.cell_m());
        let half_diag = 0.5 * c[0].hypot(c[1]);
        let (x_lo, x_hi) = (o[0] - 0.5 * c[0], o[0] + (t.width() as f64 - 0.5) * c[0]);
        let (y_lo, y_hi) = (
            o[1] + (r0 as f64 - 0.5) * c[1],
            o[1] + (r1 as f64 + 0.5) * c[1],
        );
        let row_of = move |y: f64| (((y - o[1]) / c[1] + 0.5).floor().max(0.0) as usize).min(r1);
        let verdicts = self.memo.segment_verdicts((r0, r1));
        std::sync::Arc::new(move |a: Pt, b: Pt| {
            verdicts.get_or(a, b, || {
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
                let surface = t.tether_surface();
                (lo..=hi).any(|row| {
                    // The ray's point on the row's centre line (a cell along it when it runs along
                    // the row), clamped to the band's part of the ray.
                    let y = o[1] + row as f64 * c[1];
                    let u = if dy.abs() > 1e-12 * len {
                        ((y - b[1]) / dy).clamp(0.0, s)
                    } else {
                        (c[0] / len).min(s)
                    };
                    let p = [b[0] + u * dx, b[1] + u * dy];
                    let col = (((p[0] - o[0]) / c[0]).round().max(0.0) as usize).min(t.width() - 1);
                    let frame = t.local_frame(col, row);
                    let theta = if u * len > 1e-9 {
                        surface.direction_at(p, b, None, &frame).theta_rad
                    } else {
                        frame.angle_of([-dx / len, -dy / len, 0.0])
                    };
                    let slack = (half_diag / len).atan() / frame.alpha_rad.cos() + 1e-6;
                    theta.abs() - limits.limit_cell(frame.alpha_rad, theta, 0.0) <= slack
                })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllabilityChoice, PlanParams};
    use axel_terrain::Dem;

    /// The plane, 30° down the rows and 15° across (rising to +x): true slope 32.47°,
    /// the fall line 24.9° off the rows toward +x, μ = 0.3: θ_max = asin(μ cot 32.47°) = 28.1°
    /// (on the 30° row plane 31.3°). A tether from the ray beyond b pointing back to b at 40°
    /// off the rows toward +x (the rover on the cross slope's low side) lies 12.9° from the
    /// true fall line: held; the row-lifted angle, atan(tan 40° cos 30°) = 36.0°, refused it.
    /// At 40° toward −x it lies 61° from the fall line: refused either way. Closed forms here:
    /// the direction along the plane `(e, g·e)` against up-slope `(g, |g|²)`.
    #[test]
    fn the_segment_filter_reads_the_cells_true_slope_and_fall_line() {
        let g = [15f64.to_radians().tan(), -(30f64.to_radians().tan())];
        let dem = Dem::from_fn(400, 600, 1.0, 1.0, |x, y| 600.0 + g[0] * x + g[1] * y).unwrap();
        let mu = 0.3;
        let planner = Planner::new(
            &dem,
            PlanParams {
                controllability: ControllabilityChoice::Coulomb { mu },
                ..PlanParams::default()
            },
        )
        .unwrap();
        let filter = planner.segment_filter(0, 599);
        let alpha = g[0].hypot(g[1]).atan();
        let theta_max = (mu / alpha.tan()).asin();
        let b = [200.0, 200.0];
        for (phi_deg, want_deg) in [(40.0f64, 12.9), (-40.0, 61.0)] {
            let phi = phi_deg.to_radians();
            let e = [phi.sin(), -phi.cos()];
            let a = [b[0] + 50.0 * e[0], b[1] + 50.0 * e[1]];
            let v = [e[0], e[1], g[0] * e[0] + g[1] * e[1]];
            let up = [g[0], g[1], g[0] * g[0] + g[1] * g[1]];
            let norm = |w: [f64; 3]| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let theta =
                ((v[0] * up[0] + v[1] * up[1] + v[2] * up[2]) / (norm(v) * norm(up))).acos();
            assert!(
                (theta.to_degrees() - want_deg).abs() < 0.1,
                "{}",
                theta.to_degrees()
            );
            let lifted = (e[0].abs() * 30f64.to_radians().cos()).atan2(e[1].abs());
            assert!(lifted > (mu / 30f64.to_radians().tan()).asin() + 2f64.to_radians());
            // A cell's slack at 50 m is under 1°: both verdicts are far from the edge.
            assert!((theta - theta_max).abs() > 10f64.to_radians());
            assert_eq!(filter(a, b), theta < theta_max, "phi {phi_deg}");
        }
    }
}
