//! The plan as a picture a person reads without the code, in the manner of Fig. 4.20:
//! a title naming the DEM, anchor, goal and the options that matter (μ, the test, the tether);
//! hillshaded terrain (its grey ramp stretched to the shown area), positive and negative
//! obstacles, the sleeve, the anchor reachable sets, the descent coloured by the rover's
//! tension with the ascent drawn over its middle (both seen), the taut tether, the anchors
//! (those that coincide on the page fanned out, each labelled), a legend naming every layer
//! drawn, a colour bar, a scale bar, axes in metres and the wrap table. PNG and SVG from one
//! [`Figure`].
//!
//! Entry points: [`PlanScene`] (what is drawn besides the plan), [`scene_png`], [`scene_svg`];
//! `plan_png` and `write_plan_png` ([`super::plan_files`]) take the scene from a planner.
//! May touch: [`super::figure`], [`super::chart`], [`super::palette`], [`crate::world`]'s
//! `Terrain` and axel-terrain's obstacle map (read only), [`crate::planner`]'s
//! `ControllabilityChoice` (named in the title).
//!
//! The page shows the DEM frame as the thesis draws it: x across to the right, y down the
//! slope down the page (the crest at the top). The hillshade is of the surface, lit from up
//! the slope and stretched to the shown area: craters and boulders show on a 30° wall, and a
//! slope break (a terrace, the crest) as a band.

use axel_terrain::{ObstacleClass, ObstacleMap};

use super::chart::{self, Legend, MapView, SMALL_PX, TEXT_PX};
use super::figure::{Align, Figure};
use super::palette::{self, INK};
use super::pixel_cells::PixelCells;
use super::shown_frame::ShownFrame;
use crate::error::{PlanError, Result};
use crate::model::{Plan, ReachRaster};
use crate::planner::ControllabilityChoice;
use crate::world::{NODATA_HOLE, Terrain, TetherHoles};

/// What the picture of a plan draws besides the plan: the terrain (hillshade), the obstacles
/// (two colours), and the facts of the title (the DEM's name, the controllability test and its
/// μ, the tether's length).
#[derive(Debug, Clone, Copy)]
pub struct PlanScene<'a> {
    /// The terrain the plan was made on.
    pub terrain: &'a Terrain,
    /// Its obstacles.
    pub obstacles: &'a ObstacleMap,
    /// The controllability test of the plan.
    pub controllability: ControllabilityChoice,
    /// The tether's length, metres.
    pub tether_length_m: f64,
    /// The DEM's name for the title (a file name, or the synthetic wall's description).
    pub source: &'a str,
    /// What holds a taut tether, drawn as a layer of its own where given.
    pub tether_holes: Option<&'a TetherHoles>,
}

impl PlanScene<'_> {
    /// "μ = 0.30 (Eq. 4.41 Coulomb)".
    pub fn test_name(&self) -> String {
        format!(
            "μ = {:.2} ({})",
            self.controllability.mu(),
            match self.controllability {
                ControllabilityChoice::Coulomb { .. } => "Eq. 4.41 Coulomb",
                ControllabilityChoice::QuasiStatic { .. } => "quasi-static",
            }
        )
    }
}

/// Left, top, right and bottom margins, pixels.
const MARGIN: (usize, usize, usize, usize) = (90, 90, 440, 70);
/// The largest plot side, pixels.
const MAX_PLOT_PX: f64 = 1800.0;
/// Anchors closer than this on the page are fanned out, pixels.
const CLUSTER_PX: f64 = 16.0;

/// The shown area and its scale: the DEM's width, the rows from 50 m above the higher of
/// anchor and goal to 50 m below the lower.
pub(crate) fn plan_view(
    terrain: &Terrain,
    (anchor, goal): ([f64; 2], [f64; 2]),
    px_per_m: Option<f64>,
) -> Result<MapView> {
    let t = terrain;
    let [ox, oy] = t.origin_m();
    let [cx, cy] = t.cell_m();
    let margin_y = 50.0;
    let x_lo = ox - 0.5 * cx;
    let x_hi = ox + (t.width() as f64 - 0.5) * cx;
    let y_lo = (anchor[1].min(goal[1]) - margin_y).max(oy - 0.5 * cy);
    let y_hi = (anchor[1].max(goal[1]) + margin_y).min(oy + (t.height() as f64 - 0.5) * cy);
    let (span_x, span_y) = (x_hi - x_lo, y_hi - y_lo);
    let scale = px_per_m.unwrap_or_else(|| (MAX_PLOT_PX / span_x.max(span_y)).min(4.0));
    if !(scale.is_finite() && scale > 0.0) || span_x * scale > 8192.0 || span_y * scale > 8192.0 {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: scale,
            reason: "must be > 0 and keep the plot within 8192 px a side",
        });
    }
    let (ml, mt, _, _) = MARGIN;
    Ok(MapView {
        left: ml as f64,
        top: mt as f64,
        x0: x_lo,
        y0: y_lo,
        scale,
        pw: ((span_x * scale).ceil() as usize).max(1),
        ph: ((span_y * scale).ceil() as usize).max(1),
    })
}

/// The picture of `plan` over `scene`, PNG bytes; `px_per_m` pixels per metre (default: the
/// plot's longer side 1800 px).
pub fn scene_png(scene: &PlanScene<'_>, plan: &Plan, px_per_m: Option<f64>) -> Result<Vec<u8>> {
    plan_figure(scene, plan, px_per_m)?.png()
}

/// The same picture as SVG (each layer a `<g id="layer-KEY">`, the terrain one inlined PNG).
pub fn scene_svg(scene: &PlanScene<'_>, plan: &Plan, px_per_m: Option<f64>) -> Result<String> {
    plan_figure(scene, plan, px_per_m)?.svg()
}

/// The figure of `plan` over `scene`.
pub(crate) fn plan_figure(
    scene: &PlanScene<'_>,
    plan: &Plan,
    px_per_m: Option<f64>,
) -> Result<Figure> {
    let view = plan_view(scene.terrain, (plan.anchor, plan.goal), px_per_m)?;
    let cl = cells(
        scene.terrain,
        scene.obstacles,
        Some(&plan.reach_raster),
        &view,
    )
    .with_holes(scene.terrain, scene.tether_holes, &view);
    Ok(plan_figure_on(scene, plan, &view, &cl))
}

/// The figure of `plan` over `scene` in `view`, its pixels' [`Cells`] given.
pub(crate) fn plan_figure_on(
    scene: &PlanScene<'_>,
    plan: &Plan,
    view: &MapView,
    cl: &Cells,
) -> Figure {
    let (ml, mt, mr, mb) = MARGIN;
    // Axes in map coordinates where the DEM is georeferenced; the left margin fits the
    // widest tick label either way.
    let shown = ShownFrame::of(scene.terrain.dem());
    let to_map = |p: [f64; 2]| shown.shown(p);
    let axis_map = shown.axis_map(&to_map);
    let mut view = *view;
    view.left = view.left_for_labels(axis_map.as_ref(), ml as f64);
    let mut fig = Figure::new(
        view.left.ceil() as usize + view.pw + mr,
        (view.ph + mt + mb).max(900),
        palette::BACKGROUND,
    );
    let drawn = paint_cells(&mut fig, cl, &view);
    let tension = draw_plan(&mut fig, plan, &view);
    let ends = match &axis_map {
        Some(_) => format!(
            "anchor {} → goal {} {}",
            shown.point(plan.anchor),
            shown.point(plan.goal),
            shown.unit_note()
        ),
        None => format!(
            "anchor {} m → goal {} m",
            shown.point(plan.anchor),
            shown.point(plan.goal)
        ),
    };
    view.axes_shown(&mut fig, axis_map.as_ref());
    chart::title(
        &mut fig,
        12.0,
        &format!("axel plan on {}", scene.source),
        &format!(
            "{ends} · {} · tether {:.0} m · sleeve rank {}",
            scene.test_name(),
            scene.tether_length_m,
            plan.sleeve_rank
        ),
    );
    let mut lg = Legend {
        x: view.right() + 24.0,
        y: mt as f64,
    };
    lg.heading(&mut fig, "legend");
    lg.area(&mut fig, "terrain", Some("terrain relief (hillshade)"));
    for key in [
        "positive",
        "negative",
        "tether_hole",
        "nodata_hole",
        "sleeve",
        "descent_set",
        "reach_even",
        "reach_odd",
    ] {
        if drawn.contains(&key) {
            lg.area(&mut fig, key, None);
        }
    }
    if !plan.sleeve_triangles.is_empty() {
        lg.line(&mut fig, "sleeve_border", None, "sleeve border");
    }
    if plan.shp.len() >= 2 {
        lg.line(&mut fig, "shp", None, "taut tether (SHP)");
    }
    if let Some((lo, hi)) = tension {
        lg.line(
            &mut fig,
            "descent",
            Some(palette::ramp(0.6)),
            "descent (colour: rover tension)",
        );
        lg.colour_bar(&mut fig, lo, hi, "tension at the rover, N");
    }
    if plan.ascent.len() >= 2 {
        lg.line(
            &mut fig,
            "ascent",
            None,
            "ascent (dashed, over the descent)",
        );
    }
    lg.marker(&mut fig, "anchor", true, "anchor a0");
    lg.marker(&mut fig, "goal", true, "goal");
    if !plan.intermediate_anchors.is_empty() {
        lg.marker(
            &mut fig,
            "intermediate",
            false,
            "intermediate anchor aj (fanned out if close)",
        );
    }
    lg.gap(8.0);
    let y = view.scale_bar(&mut fig, lg.x, lg.y);
    lg.y = y + 8.0;
    for f in [
        format!(
            "descent {:.0} m, ascent {:.0} m",
            plan.descent_length_m, plan.ascent_length_m
        ),
        format!(
            "max tension {:.1} N (rover), {:.1} N (anchor)",
            plan.max_tension_n, plan.max_anchor_tension_n
        ),
        format!(
            "tether rating {:.0} N; longest tether {:.0} m",
            plan.tether_rating_n, plan.max_tether_length_m
        ),
    ] {
        lg.note(&mut fig, &f, TEXT_PX);
    }
    lg.gap(8.0);
    anchor_table(&mut fig, &mut lg, plan, &to_map);
    if !plan.warnings.is_empty() {
        lg.gap(8.0);
        lg.heading(&mut fig, "warnings");
        for w in &plan.warnings {
            lg.wrapped_note(&mut fig, w, SMALL_PX, mr as f64 - 48.0);
        }
    }
    fig
}

/// The keys of the reach raster's classes 1–4 (class 0: outside the sleeve).
pub(crate) const REACH_KEYS: [&str; 4] = ["sleeve", "descent_set", "reach_even", "reach_odd"];
/// The keys of the obstacle classes 1–2.
pub(crate) const OBSTACLE_KEYS: [&str; 2] = ["positive", "negative"];

/// What each plot pixel shows: its hillshade grey (`None` off the DEM), its reach class
/// (0 none, else 1 + the index in [`REACH_KEYS`]) and its obstacle class (0 none, else 1 + the
/// index in [`OBSTACLE_KEYS`]; any obstacle cell in the pixel's footprint shows, so small ones
/// do not vanish, positive first).
pub(crate) struct Cells {
    pub grey: Vec<Option<u8>>,
    pub reach: Vec<u8>,
    pub obstacle: Vec<u8>,
    /// 1 where a tether-hole cell lies under the pixel; empty where the holes are not drawn.
    pub hole: Vec<u8>,
}

impl Cells {
    /// These cells with the tether holes' pixels (see [`hole_cells`]) where `holes` is given.
    pub(crate) fn with_holes(
        mut self,
        terrain: &Terrain,
        holes: Option<&TetherHoles>,
        view: &MapView,
    ) -> Self {
        if let Some(h) = holes {
            self.hole = hole_cells(terrain, h, view);
        }
        self
    }

    /// Sets each pixel's reach class from `raster` (see [`Cells`]; rows of pixels in parallel).
    pub(crate) fn paint_reach(&mut self, terrain: &Terrain, raster: &ReachRaster, view: &MapView) {
        use rayon::prelude::*;
        let [rc0, rr0, rcols, rrows] = raster.window;
        let class_at = |c: usize, r: usize| {
            if !(c >= rc0 && r >= rr0 && c < rc0 + rcols && r < rr0 + rrows) {
                return 0;
            }
            match raster
                .classes
                .get((r - rr0) * rcols + (c - rc0))
                .copied()
                .unwrap_or(ReachRaster::OUTSIDE)
            {
                ReachRaster::OUTSIDE => 0,
                ReachRaster::SLEEVE => 1,
                ReachRaster::DESCENT => 2,
                cl if (cl - ReachRaster::ASCENT).is_multiple_of(2) => 3,
                _ => 4,
            }
        };
        let px = PixelCells::new(terrain, view);
        self.reach
            .par_chunks_mut(view.pw)
            .enumerate()
            .for_each(|(j, row)| {
                for (i, reach) in row.iter_mut().enumerate() {
                    *reach = px.cell(i, j).map_or(0, |(c, r)| class_at(c, r));
                }
            });
    }
}

/// Per pixel of `view`: [`NODATA_CODE`] where a no-data hole cell lies under its footprint,
/// else [`HOLE_CODE`] where any other tether-hole cell does, else 0 (rows of pixels in
/// parallel).
pub(crate) fn hole_cells(terrain: &Terrain, holes: &TetherHoles, view: &MapView) -> Vec<u8> {
    use rayon::prelude::*;
    let px = PixelCells::new(terrain, view);
    let mut codes = vec![0u8; view.pw * view.ph];
    codes
        .par_chunks_mut(view.pw)
        .enumerate()
        .for_each(|(j, row)| {
            for (i, code) in row.iter_mut().enumerate() {
                let [c0, c1, r0, r1] = px.footprint(i, j);
                'footprint: for r in r0..=r1 {
                    for c in c0..=c1 {
                        match holes.label(c as usize, r as usize) {
                            Some(NODATA_HOLE) => {
                                *code = NODATA_CODE;
                                break 'footprint;
                            }
                            Some(_) => *code = HOLE_CODE,
                            None => {}
                        }
                    }
                }
            }
        });
    codes
}

/// [`hole_cells`]' code of a pixel over a tether hole (an obstacle that holds the tether).
pub(crate) const HOLE_CODE: u8 = 1;
/// [`hole_cells`]' code of a pixel over a no-data hole (unknown ground, assumed to hold it).
pub(crate) const NODATA_CODE: u8 = 2;

/// The [`Cells`] of `view` over `terrain` and `obstacles`, with `raster`'s reach classes
/// (rows of pixels in parallel).
pub(crate) fn cells(
    terrain: &Terrain,
    obstacles: &ObstacleMap,
    raster: Option<&ReachRaster>,
    view: &MapView,
) -> Cells {
    let mut cl = base_cells(terrain, obstacles, view);
    if let Some(raster) = raster {
        cl.paint_reach(terrain, raster, view);
    }
    cl
}

/// The [`Cells`] of `view` that no plan changes: the hillshade and the obstacles (rows of
/// pixels in parallel), no reach class yet.
pub(crate) fn base_cells(terrain: &Terrain, obstacles: &ObstacleMap, view: &MapView) -> Cells {
    use rayon::prelude::*;
    let t = terrain;
    // Each obstacle's class code, by label.
    let code: Vec<u8> = std::iter::once(0)
        .chain(obstacles.obstacles().iter().map(|o| match o.class {
            ObstacleClass::Positive => 1,
            ObstacleClass::Negative => 2,
        }))
        .collect();
    let px = PixelCells::new(t, view);
    let grey = chart::hillshade(t, view, &px);
    let n = view.pw * view.ph;
    let mut obstacle = vec![0u8; n];
    obstacle
        .par_chunks_mut(view.pw)
        .enumerate()
        .for_each(|(j, ob_row)| {
            for (i, ob) in ob_row.iter_mut().enumerate() {
                if px.cell(i, j).is_none() {
                    continue;
                }
                let [c0, c1, r0, r1] = px.footprint(i, j);
                let mut best = 0u8;
                'foot: for rr in r0..=r1 {
                    for cc in c0..=c1 {
                        let id = obstacles.label(cc as usize, rr as usize).unwrap_or(0);
                        match code.get(id as usize).copied().unwrap_or(0) {
                            1 => {
                                best = 1;
                                break 'foot;
                            }
                            2 => best = 2,
                            _ => {}
                        }
                    }
                }
                *ob = best;
            }
        });
    Cells {
        grey,
        reach: vec![0u8; n],
        obstacle,
        hole: Vec::new(),
    }
}

/// The classes a part of the raster shows: reach (by [`REACH_KEYS`]), obstacle (by
/// [`OBSTACLE_KEYS`]), tether hole and no-data hole (by [`HOLE_KEYS`]).
type Seen = ([bool; 4], [bool; 2], [bool; 2]);

/// The layers of [`hole_cells`]' codes 1 and 2.
pub(crate) const HOLE_KEYS: [&str; 2] = ["tether_hole", "nodata_hole"];

/// The terrain's hillshade, the reachable sets and the obstacles as one raster over the plot
/// (rows of pixels in parallel); returns the layers it shows.
pub(crate) fn paint_cells(fig: &mut Figure, cl: &Cells, view: &MapView) -> Vec<&'static str> {
    use rayon::prelude::*;
    let reach = REACH_KEYS.map(palette::layer);
    let obst = OBSTACLE_KEYS.map(palette::layer);
    let hole = HOLE_KEYS.map(palette::layer);
    let mut rgb = vec![255u8; 3 * view.pw * view.ph];
    // Rows of pixels in parallel, each with the classes it showed.
    let either = |a: Seen, b: Seen| -> Seen {
        (
            std::array::from_fn(|i| a.0[i] | b.0[i]),
            std::array::from_fn(|i| a.1[i] | b.1[i]),
            std::array::from_fn(|i| a.2[i] | b.2[i]),
        )
    };
    let none: Seen = ([false; 4], [false; 2], [false; 2]);
    let (seen_r, seen_o, seen_hole) = rgb
        .par_chunks_mut(3 * view.pw.max(1))
        .enumerate()
        .map(|(j, row)| {
            let mut seen = none;
            for (i, px) in row.chunks_exact_mut(3).enumerate() {
                let k = j * view.pw + i;
                let Some(g) = cl.grey[k] else { continue };
                px.copy_from_slice(&[g, g, g]);
                if let Some(r) = cl.reach[k].checked_sub(1) {
                    let l = reach[r as usize];
                    chart::blend(px, l.rgb, l.alpha);
                    seen.0[r as usize] = true;
                }
                if let Some(o) = cl.obstacle[k].checked_sub(1) {
                    let l = obst[o as usize];
                    chart::blend(px, l.rgb, l.alpha);
                    seen.1[o as usize] = true;
                }
                if let Some(h) = cl.hole.get(k).and_then(|h| h.checked_sub(1)) {
                    let l = hole[h as usize];
                    chart::blend(px, l.rgb, l.alpha);
                    seen.2[h as usize] = true;
                }
            }
            seen
        })
        .reduce(|| none, either);
    fig.layer(Some("terrain"));
    fig.raster(view.left, view.top, view.pw, view.ph, rgb);
    // The raster is one operation; the classes it shows are layers drawn all the same.
    let mut drawn = Vec::new();
    for (key, s) in OBSTACLE_KEYS
        .into_iter()
        .zip(seen_o)
        .chain(REACH_KEYS.into_iter().zip(seen_r))
        .chain(HOLE_KEYS.into_iter().zip(seen_hole))
    {
        if s {
            fig.mark_drawn(key);
            drawn.push(key);
        }
    }
    drawn
}

/// The tension range the descent's colours span, N (`None` without tensions).
fn tension_range(plan: &Plan) -> Option<(f64, f64)> {
    let ts: Vec<f64> = plan.descent.iter().filter_map(|w| w.tension_n).collect();
    let lo = ts.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi.max(lo + 1e-9)))
}

/// Where the ramp puts tension `t` within `(lo, hi)`.
pub(crate) fn ramp_at(t: f64, (lo, hi): (f64, f64)) -> f64 {
    (t - lo) / (hi - lo)
}

/// The plan over the cells: the sleeve's border, the taut tether, the descent (its segments
/// coloured by the rover's tension, over a dark casing) and the ascent dashed over its
/// middle, the intermediate anchors (labelled; coinciding ones fanned out), the anchor and
/// the goal. Returns the tension range of the colours.
fn draw_plan(fig: &mut Figure, plan: &Plan, view: &MapView) -> Option<(f64, f64)> {
    fig.layer(Some("sleeve_border"));
    let border = palette::layer("sleeve_border");
    let mut edges = std::collections::HashMap::new();
    for tri in &plan.sleeve_triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = if (a[0], a[1]) < (b[0], b[1]) {
                (
                    a[0].to_bits(),
                    a[1].to_bits(),
                    b[0].to_bits(),
                    b[1].to_bits(),
                )
            } else {
                (
                    b[0].to_bits(),
                    b[1].to_bits(),
                    a[0].to_bits(),
                    a[1].to_bits(),
                )
            };
            edges.entry(key).or_insert((a, b, 0)).2 += 1;
        }
    }
    let mut outer: Vec<_> = edges.into_values().filter(|e| e.2 == 1).collect();
    outer.sort_by(|p, q| p.0.partial_cmp(&q.0).unwrap_or(std::cmp::Ordering::Equal));
    for (a, b, _) in outer {
        fig.stroke(
            vec![view.px(a), view.px(b)],
            border.rgb,
            border.width_px,
            None,
        );
    }
    let shp = palette::layer("shp");
    fig.layer(Some("shp"));
    fig.stroke(
        plan.shp.iter().map(|&p| view.px(p)).collect(),
        shp.rgb,
        shp.width_px,
        shp.dash_px,
    );
    let range = tension_range(plan);
    let d = palette::layer("descent");
    fig.layer(Some("descent"));
    let pts: Vec<[f64; 2]> = plan.descent.iter().map(|w| view.px(w.point)).collect();
    fig.stroke(pts.clone(), INK, d.width_px + 2.0, None);
    for (k, s) in pts.windows(2).enumerate() {
        let t = plan.descent[k].tension_n.or(plan.descent[k + 1].tension_n);
        let c = match (t, range) {
            (Some(t), Some(r)) => palette::ramp(ramp_at(t, r)),
            _ => palette::ramp(0.0),
        };
        fig.stroke(s.to_vec(), c, d.width_px, None);
    }
    let a = palette::layer("ascent");
    fig.layer(Some("ascent"));
    fig.stroke(
        plan.ascent.iter().map(|w| view.px(w.point)).collect(),
        a.rgb,
        a.width_px,
        a.dash_px,
    );
    // Anchors: clusters of consecutive anchors closer than CLUSTER_PX on the page are fanned
    // out to the right of their point, each with a leader line and its own label.
    let anchors = &plan.intermediate_anchors;
    let inter = palette::layer("intermediate");
    if !anchors.is_empty() {
        fig.layer(Some("intermediate"));
    }
    let mut j = 0;
    while j < anchors.len() {
        let q = view.px(anchors[j].point);
        let mut last = j;
        while last + 1 < anchors.len() {
            let r = view.px(anchors[last + 1].point);
            if (r[0] - q[0]).hypot(r[1] - q[1]) >= CLUSTER_PX {
                break;
            }
            last += 1;
        }
        let n = last - j + 1;
        for (k, a) in anchors[j..=last].iter().enumerate() {
            let p = view.px(a.point);
            let label = format!("a{} {:.0}°", j + k + 1, a.wrap_deg);
            if n == 1 {
                fig.circle(p, 5.5, inter.rgb, INK);
                fig.text([p[0] + 9.0, p[1] + 5.0], &label, TEXT_PX, INK, Align::Start);
            } else {
                // Fanned: the k-th of n at 26 px right, spread 16 px apart vertically.
                let off = [26.0, 16.0 * (k as f64 - 0.5 * (n - 1) as f64)];
                let m = [p[0] + off[0], p[1] + off[1]];
                fig.stroke(vec![p, m], INK, 1.0, None);
                fig.circle(p, 2.0, INK, INK);
                fig.circle(m, 5.5, inter.rgb, INK);
                fig.text(
                    [m[0] + 9.0, m[1] + 5.0],
                    &if k == 0 {
                        label
                    } else {
                        format!(
                            "{label} ({:.1} m from a{})",
                            dist(a.point, anchors[j].point),
                            j + 1
                        )
                    },
                    SMALL_PX,
                    INK,
                    Align::Start,
                );
            }
        }
        j = last + 1;
    }
    fig.layer(Some("anchor"));
    fig.diamond(view.px(plan.anchor), 9.0, palette::layer("anchor").rgb, INK);
    fig.layer(Some("goal"));
    fig.diamond(view.px(plan.goal), 9.0, palette::layer("goal").rgb, INK);
    range
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The intermediate anchors' wrap angle, height above the ground around them and snag risk
/// (see [`crate::PlanAnchor::snag_risk`]), one line each (the first 20); positions through
/// `to_map` (the axes' coordinates: the map's where the axes show it, else the DEM frame).
fn anchor_table(
    fig: &mut Figure,
    lg: &mut Legend,
    plan: &Plan,
    to_map: &dyn Fn([f64; 2]) -> [f64; 2],
) {
    if plan.intermediate_anchors.is_empty() {
        return;
    }
    lg.heading(fig, "tether wraps");
    lg.note(fig, "wrap angle, height h above the ground,", SMALL_PX);
    lg.note(fig, "snag risk = 2 sin(angle/2)(1 − h_snag/h)", SMALL_PX);
    for (j, a) in plan.intermediate_anchors.iter().enumerate().take(20) {
        let h = match (a.height_above_plane_m, a.on_nodata) {
            (Some(h), _) => format!("h {h:.1} m"),
            (None, true) => "no-data hole".to_owned(),
            (None, false) => "h ?".to_owned(),
        };
        let risk = a
            .snag_risk
            .map_or_else(|| "risk ?".to_owned(), |r| format!("risk {r:.2}"));
        let p = to_map(a.point);
        lg.note(
            fig,
            &format!(
                "a{}  ({:.1}, {:.1})  {:.1}°  {h}  {risk}",
                j + 1,
                p[0],
                p[1],
                a.wrap_deg
            ),
            SMALL_PX,
        );
    }
    if plan.intermediate_anchors.len() > 20 {
        lg.note(fig, "...", SMALL_PX);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::{PlanParams, Planner};
    use axel_terrain::Dem;

    /// A 30° wall, 120 m × 170 m, with a 3 m block across the straight line from the anchor
    /// to the goal, so the tether wraps it.
    fn planner() -> Planner {
        let t = 30f64.to_radians().tan();
        let dem = Dem::from_fn(120, 170, 1.0, 1.0, |x, y| {
            let block = (40.0..=62.0).contains(&x) && (70.0..=85.0).contains(&y);
            -y * t + if block { 3.0 } else { 0.0 }
        })
        .unwrap();
        Planner::new(&dem, PlanParams::default()).unwrap()
    }

    fn scene(p: &Planner) -> PlanScene<'_> {
        crate::io::plan_scene_named(p, "test wall (block)")
    }

    fn decode(png: &[u8]) -> (usize, usize, Vec<u8>) {
        let dec = png::Decoder::new(std::io::Cursor::new(png));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        (info.width as usize, info.height as usize, buf)
    }

    #[test]
    fn every_layer_drawn_is_named_in_the_legend_and_the_title_names_the_dem() {
        let p = planner();
        let plan = p.plan([60.0, 3.0], [55.0, 160.0]).unwrap();
        assert!(
            !plan.intermediate_anchors.is_empty(),
            "the block is wrapped"
        );
        let fig = plan_figure(&scene(&p), &plan, None).unwrap();
        let drawn = fig.layers_drawn();
        // The block holds the tether (it is wrapped): a tether hole, drawn and listed.
        for key in [
            "terrain",
            "positive",
            "tether_hole",
            "descent",
            "ascent",
            "shp",
            "anchor",
            "goal",
        ] {
            assert!(drawn.contains(&key), "{key} not drawn: {drawn:?}");
        }
        for key in &drawn {
            assert!(
                fig.legend().contains(key),
                "{key} drawn but not in the legend {:?}",
                fig.legend()
            );
            assert_eq!(palette::layer(key).key, *key, "{key} is not in the palette");
        }
        let title = fig.title();
        for want in ["test wall (block)", "(60, 3) m", "(55, 160) m", "μ = 0.30"] {
            assert!(title.contains(want), "{want:?} not in the title {title:?}");
        }
        let svg = fig.svg().unwrap();
        assert!(svg.contains(">axel plan on test wall (block)</text>"));
        for key in ["descent", "ascent", "shp", "anchor", "goal"] {
            assert!(svg.contains(&format!("id=\"layer-{key}\"")), "{key}");
        }
    }

    /// The same block as a no-data hole: drawn in the no-data hole's colour (not the tether
    /// hole's), named in the legend, and the plan's warning about the wrap is printed under
    /// the wraps' table.
    #[test]
    fn a_no_data_hole_is_drawn_and_named_and_its_warning_printed() {
        let t = 30f64.to_radians().tan();
        let block = |x: f64, y: f64| (40.0..=62.0).contains(&x) && (70.0..=85.0).contains(&y);
        let base = Dem::from_fn(120, 170, 1.0, 1.0, |_, y| -y * t).unwrap();
        let mask = (0..120 * 170)
            .map(|i| block((i % 120) as f64, (i / 120) as f64))
            .collect();
        let dem =
            Dem::with_nodata(120, 170, 1.0, 1.0, base.heights().to_vec(), Some(mask)).unwrap();
        let p = Planner::new(&dem, PlanParams::default()).unwrap();
        let plan = p.plan([60.0, 3.0], [55.0, 160.0]).unwrap();
        let warning = plan
            .warnings
            .iter()
            .find(|w| w.contains("no-data hole"))
            .expect("the plan warns of its wrap on the hole");
        let sc = scene(&p);
        let fig = plan_figure(&sc, &plan, Some(4.0)).unwrap();
        let drawn = fig.layers_drawn();
        assert!(drawn.contains(&"nodata_hole"), "{drawn:?}");
        assert!(!drawn.contains(&"tether_hole"), "{drawn:?}");
        assert!(fig.legend().contains(&"nodata_hole"), "{:?}", fig.legend());
        // The block's centre cell: its colour over the hillshade is the no-data hole's.
        let (w, _, rgb) = decode(&fig.png().unwrap());
        let view = plan_view(sc.terrain, (plan.anchor, plan.goal), Some(4.0)).unwrap();
        let q = view.px([51.0, 77.5]);
        let i = 3 * (q[1].floor() as usize * w + q[0].floor() as usize);
        let l = palette::layer("nodata_hole");
        for k in 0..3 {
            // 0.9 of the layer's colour over a grey of 80..235: within 0.1 · 255 of 0.9 of it.
            let want = 0.9 * f64::from(l.rgb[k]);
            let got = f64::from(rgb[i + k]);
            assert!(
                got >= want - 0.5 && got <= want + 0.1 * 255.0 + 0.5,
                "channel {k}: {got} for {:?}",
                l.rgb
            );
        }
        // The warning, broken into lines of the legend's width, is in the picture's text.
        let svg = fig.svg().unwrap();
        assert!(svg.contains(">warnings</text>"));
        let words: Vec<&str> = warning.split_whitespace().collect();
        let shown: Vec<String> = svg
            .split("</text>")
            .filter_map(|t| t.rsplit('>').next())
            .map(str::to_owned)
            .collect();
        let joined = shown.join(" ");
        assert!(
            joined.contains(&words.join(" ")),
            "the warning {warning:?} is not printed whole"
        );
    }

    /// The descent (9 px, its tension's ramp colour) shows beside the ascent (3 px, dashed)
    /// along the whole path: 3 px off the descent's centre line is inside its line (4.5 px
    /// half-width, no anti-aliasing there), and the ascent, 3 px wide, can cover that pixel on
    /// one side at most, so one side is the descent's colour exactly (at nine points in ten:
    /// labels and the casing's joins take the rest); on the ascent's own centre line its
    /// colour shows where its dashes are (10 px on, 6 off: 5/8 of the points, at least half).
    #[test]
    fn descent_and_ascent_pixels_both_show() {
        let p = planner();
        let plan = p.plan([60.0, 3.0], [55.0, 160.0]).unwrap();
        let sc = scene(&p);
        let fig = plan_figure(&sc, &plan, Some(4.0)).unwrap();
        let (w, _, rgb) = decode(&fig.png().unwrap());
        let view = plan_view(sc.terrain, (plan.anchor, plan.goal), Some(4.0)).unwrap();
        let at = |q: [f64; 2]| {
            let i = 3 * (q[1].floor() as usize * w + q[0].floor() as usize);
            [rgb[i], rgb[i + 1], rgb[i + 2]]
        };
        let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 3);
        let range = tension_range(&plan).unwrap();
        let asc = palette::layer("ascent").rgb;
        let (mut desc_ok, mut asc_ok, mut n) = (0, 0, 0);
        let clear = |q: [f64; 2]| {
            // Away from the markers and labels at the ends and the anchors.
            let mut marks = vec![plan.anchor, plan.goal];
            marks.extend(plan.intermediate_anchors.iter().map(|a| a.point));
            marks.iter().all(|&m| {
                let m = view.px(m);
                (m[0] - q[0]).hypot(m[1] - q[1]) > 40.0
            })
        };
        let colour = |k: usize| {
            palette::ramp(ramp_at(
                plan.descent[k.min(plan.descent.len() - 1)]
                    .tension_n
                    .unwrap(),
                range,
            ))
        };
        // Every 2 px along each segment of the descent.
        for k in 0..plan.descent.len() - 1 {
            let (a, b) = (
                view.px(plan.descent[k].point),
                view.px(plan.descent[k + 1].point),
            );
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            let nrm = [-dy / len, dx / len];
            let wants = [colour(k.saturating_sub(1)), colour(k), colour(k + 1)];
            for step in 0..(len / 2.0) as usize {
                let u = 2.0 * step as f64 / len;
                let c = [a[0] + u * dx, a[1] + u * dy];
                if !clear(c) {
                    continue;
                }
                n += 1;
                let side = |s: f64| at([c[0] + s * 3.0 * nrm[0], c[1] + s * 3.0 * nrm[1]]);
                if [side(1.0), side(-1.0)]
                    .iter()
                    .any(|&px| wants.iter().any(|&w| near(px, w)))
                {
                    desc_ok += 1;
                }
            }
        }
        // Every 2 px along the ascent's own line: its colour where its dashes are.
        let mut m = 0;
        for s in plan.ascent.windows(2) {
            let (a, b) = (view.px(s[0].point), view.px(s[1].point));
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            for step in 0..(dx.hypot(dy) / 2.0) as usize {
                let u = 2.0 * step as f64 / dx.hypot(dy);
                let c = [a[0] + u * dx, a[1] + u * dy];
                if clear(c) {
                    m += 1;
                    if near(at(c), asc) {
                        asc_ok += 1;
                    }
                }
            }
        }
        assert!(n > 100, "{n} points checked");
        assert!(desc_ok * 10 >= n * 9, "descent seen at {desc_ok} of {n}");
        assert!(asc_ok * 2 >= m, "ascent seen at {asc_ok} of {m}");
    }
}
