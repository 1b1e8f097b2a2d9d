//! A mission's picture, in the visual language of the plan's ([`super::plan_png`]): a title
//! naming the DEM, the anchor, the targets visited, μ and the tether; the hillshade of the
//! shown area with the positive and negative obstacles; each leg's descent in its own colour
//! (the palette's corridor colours, in visit order, over a dark casing), a retreat dashed in
//! its leg's colour, the ascent home dashed over them; the tether's wraps, the anchor, the
//! targets as discs numbered in visit order (their leg's colour) and the unvisited ones as red
//! crosses labelled with their index, their reasons listed under the legend; axes in metres
//! (DEM frame), a scale bar, the tour's figures, and a legend naming every layer drawn. PNG and
//! SVG from one [`Figure`].
//!
//! Entry points: [`mission_png`], [`mission_svg`], [`write_mission_figures`]. May touch:
//! [`super::figure`], [`super::chart`], [`super::palette`], [`super::plan_png`]'s cells
//! (hillshade and obstacles), the planner's terrain and obstacles (read only), the mission
//! (read only), the files named by the caller.
//!
//! The page shows the DEM frame as the plan's picture does: x across to the right, y down the
//! slope down the page.

use std::path::{Path, PathBuf};

use super::chart::{self, Legend, MapView, SMALL_PX, TEXT_PX, wrap_text};
use super::figure::{Align, Figure};
use super::palette::{self, INK, Rgb};
use super::plan_files::plan_scene_named;
use super::plan_png::{cells, paint_cells};
use super::shown_frame::ShownFrame;
use crate::error::{PlanError, Result};
use crate::mission::Mission;
use crate::planner::{Planner, ReplanMode};

/// Left, top, right and bottom margins, pixels (the legend in the right one).
const MARGIN: (usize, usize, usize, usize) = (90, 90, 460, 70);
/// Radius of a target's numbered disc, pixels.
const DISC_PX: f64 = 11.0;
/// Half the size of an unvisited target's cross, pixels.
const CROSS_PX: f64 = 8.0;
/// Legs listed one by one in the legend (the rest summed up in a line).
const LEGS_LISTED: usize = 16;

/// The palette's corridor colours the legs take, in visit order (cycled): all but the two
/// oranges, which a dashed retreat would make read as the ascent home (orange, dashed) and
/// which the positive obstacles wear.
const LEG_CORRIDORS: [usize; 6] = [1, 2, 3, 5, 7, 6];

/// Leg `k`'s colour (0: the first leg).
pub(crate) fn leg_colour(k: usize) -> Rgb {
    palette::corridor_colour(LEG_CORRIDORS[k % LEG_CORRIDORS.len()])
}

/// The PNG of `mission` planned by `planner`, the plot's longer side `px` pixels (200–8192;
/// the title, axes and legend are added around it); the title names "the planner's DEM".
pub fn mission_png(planner: &Planner, mission: &Mission, px: usize) -> Result<Vec<u8>> {
    mission_figure(planner, mission, "the planner's DEM", px)?.png()
}

/// The same picture as SVG (each layer a `<g id="layer-KEY">`, the terrain one inlined PNG).
pub fn mission_svg(planner: &Planner, mission: &Mission, px: usize) -> Result<String> {
    mission_figure(planner, mission, "the planner's DEM", px)?.svg()
}

/// Writes `mission.png` and `mission.svg` into `dir`, the title naming the DEM `source`;
/// returns the paths written.
pub fn write_mission_figures(
    dir: &Path,
    planner: &Planner,
    mission: &Mission,
    source: &str,
    px: usize,
) -> Result<Vec<PathBuf>> {
    let fig = mission_figure(planner, mission, source, px)?;
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|source| PlanError::Io {
            path: p.display().to_string(),
            source,
        })?;
        Ok::<_, PlanError>(p)
    };
    Ok(vec![
        write("mission.png", &fig.png()?)?,
        write("mission.svg", fig.svg()?.as_bytes())?,
    ])
}

/// The shown area: the anchor, the targets and every path, with a margin of a tenth of the
/// larger span (at least 20 m), widened to at least half its height where the DEM allows, and
/// clipped to the DEM; `px` pixels along the longer side.
fn mission_view(planner: &Planner, mission: &Mission, px: usize) -> Result<MapView> {
    if !(200..=8192).contains(&px) {
        return Err(PlanError::InvalidParameter {
            name: "px",
            value: px as f64,
            reason: "must be 200 to 8192 (the plot's longer side, pixels)",
        });
    }
    let mut pts: Vec<[f64; 2]> = vec![mission.anchor];
    pts.extend(&mission.targets);
    for l in &mission.legs {
        pts.extend(l.plan.descent.iter().map(|w| w.point));
        pts.extend(&l.retreat_path);
    }
    pts.extend(mission.ascent.iter().map(|w| w.point));
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in pts.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let t = planner.terrain();
    let [ox, oy] = t.origin_m();
    let [cx, cy] = t.cell_m();
    let (dx0, dx1) = (ox - 0.5 * cx, ox + (t.width() as f64 - 0.5) * cx);
    let (dy0, dy1) = (oy - 0.5 * cy, oy + (t.height() as f64 - 0.5) * cy);
    let margin = (0.1 * (x1 - x0).max(y1 - y0)).max(20.0);
    let (mut x0, mut x1) = (x0 - margin, x1 + margin);
    let (y0, y1) = ((y0 - margin).max(dy0), (y1 + margin).min(dy1));
    let widen = (0.5 * (y1 - y0) - (x1 - x0)).max(0.0);
    x0 = (x0 - 0.5 * widen).max(dx0);
    x1 = (x1 + 0.5 * widen).min(dx1);
    let (span_x, span_y) = (x1 - x0, y1 - y0);
    if !(span_x > 0.0 && span_y > 0.0) {
        return Err(PlanError::InvalidParameter {
            name: "mission",
            value: span_x.min(span_y),
            reason: "its anchor, targets and paths span no area of the DEM",
        });
    }
    let scale = px as f64 / span_x.max(span_y);
    let (ml, mt, _, _) = MARGIN;
    Ok(MapView {
        left: ml as f64,
        top: mt as f64,
        x0,
        y0,
        scale,
        pw: ((span_x * scale).ceil() as usize).max(1),
        ph: ((span_y * scale).ceil() as usize).max(1),
    })
}

/// The figure of `mission` planned by `planner` on the DEM named `source`.
pub(crate) fn mission_figure(
    planner: &Planner,
    mission: &Mission,
    source: &str,
    px: usize,
) -> Result<Figure> {
    let scene = plan_scene_named(planner, source);
    let view = mission_view(planner, mission, px)?;
    let cl = cells(scene.terrain, scene.obstacles, None, &view).with_holes(
        scene.terrain,
        scene.tether_holes,
        &view,
    );
    let (ml, mt, mr, mb) = MARGIN;
    // Axes in map coordinates where the DEM is georeferenced, as plan.png's.
    let shown = ShownFrame::of(scene.terrain.dem());
    let to_map = |p: [f64; 2]| shown.shown(p);
    let axis_map = shown.axis_map(&to_map);
    let mut view = view;
    view.left = view.left_for_labels(axis_map.as_ref(), ml as f64);
    let mut fig = Figure::new(
        view.left.ceil() as usize + view.pw + mr,
        view.ph + mt + mb,
        palette::BACKGROUND,
    );
    let drawn = paint_cells(&mut fig, &cl, &view);
    draw_mission(&mut fig, mission, &view);
    view.axes_shown(&mut fig, axis_map.as_ref());
    let anchor = match &axis_map {
        Some(_) => format!(
            "anchor {} {}",
            shown.point(mission.anchor),
            shown.unit_note()
        ),
        None => format!("anchor {} m", shown.point(mission.anchor)),
    };
    chart::title(
        &mut fig,
        12.0,
        &format!("axel mission on {source}"),
        &format!(
            "{anchor} · {} of {} targets visited ({} order) · {} · tether {:.0} m",
            mission.totals.visited,
            mission.targets.len(),
            mission.search.method,
            scene.test_name(),
            mission.tether_length_m
        ),
    );
    let mut lg = Legend {
        x: view.right() + 24.0,
        y: mt as f64,
    };
    legend(
        &mut fig,
        &mut lg,
        (mission, &shown),
        &view,
        &drawn,
        mr as f64 - 40.0,
    );
    // The figure grows to hold the legend.
    fig.h = fig.h.max((lg.y + 20.0).ceil() as usize);
    Ok(fig)
}

/// The legs' descents (cased), the retreats (dashed), the ascent home, the wraps, the anchor,
/// the targets visited (numbered discs) and not visited (crosses).
fn draw_mission(fig: &mut Figure, mission: &Mission, view: &MapView) {
    let leg = palette::layer("leg");
    fig.layer(Some("leg"));
    for (k, l) in mission.legs.iter().enumerate() {
        let pts: Vec<[f64; 2]> = l.plan.descent.iter().map(|w| view.px(w.point)).collect();
        fig.stroke(pts.clone(), INK, leg.width_px + 2.0, None);
        fig.stroke(pts, leg_colour(k), leg.width_px, None);
    }
    let retreat = palette::layer("retreat");
    for (k, l) in mission.legs.iter().enumerate() {
        if l.retreat_path.len() < 2 {
            continue;
        }
        fig.layer(Some("retreat"));
        let pts: Vec<[f64; 2]> = l.retreat_path.iter().map(|&p| view.px(p)).collect();
        fig.stroke(pts.clone(), INK, retreat.width_px + 2.0, retreat.dash_px);
        fig.stroke(pts, leg_colour(k), retreat.width_px, retreat.dash_px);
    }
    let a = palette::layer("ascent");
    fig.layer(Some("ascent"));
    fig.stroke(
        mission.ascent.iter().map(|w| view.px(w.point)).collect(),
        a.rgb,
        a.width_px,
        a.dash_px,
    );
    if !mission.totals.wraps.is_empty() {
        fig.layer(Some("intermediate"));
        let inter = palette::layer("intermediate");
        for w in &mission.totals.wraps {
            fig.circle(view.px(w.point), 5.0, inter.rgb, INK);
        }
    }
    fig.layer(Some("anchor"));
    fig.diamond(
        view.px(mission.anchor),
        9.0,
        palette::layer("anchor").rgb,
        INK,
    );
    if !mission.visits.is_empty() {
        fig.layer(Some("target"));
    }
    for v in &mission.visits {
        numbered_disc(fig, view.px(v.point), v.visit);
    }
    if !mission.unvisited.is_empty() {
        fig.layer(Some("unvisited"));
    }
    for u in &mission.unvisited {
        let q = view.px(u.point);
        cross(fig, q);
        // The label on a white box, so it reads over any ground.
        let label = mission.target_label(u.target);
        let at = [q[0] + CROSS_PX + 5.0, q[1] - CROSS_PX];
        let w = Figure::text_width(&label, SMALL_PX, false);
        fig.fill(
            vec![
                [at[0] - 2.0, at[1] - SMALL_PX],
                [at[0] + w + 2.0, at[1] - SMALL_PX],
                [at[0] + w + 2.0, at[1] + 4.0],
                [at[0] - 2.0, at[1] + 4.0],
            ],
            [255; 3],
            0.8,
        );
        fig.text(
            at,
            &label,
            SMALL_PX,
            palette::layer("unvisited").rgb,
            Align::Start,
        );
    }
}

/// A disc in visit `visit`'s leg colour with the number on it (ink or white, whichever reads).
fn numbered_disc(fig: &mut Figure, c: [f64; 2], visit: usize) {
    let col = leg_colour(visit.saturating_sub(1));
    fig.circle(c, DISC_PX, col, INK);
    let luminance =
        0.299 * f64::from(col[0]) + 0.587 * f64::from(col[1]) + 0.114 * f64::from(col[2]);
    let ink = if luminance > 140.0 { INK } else { [255; 3] };
    let n = visit.to_string();
    let size = if n.len() > 2 {
        SMALL_PX - 3.0
    } else {
        SMALL_PX
    };
    fig.text_bold([c[0], c[1] + 0.36 * size], &n, size, ink, Align::Middle);
}

/// A red cross with a white border.
fn cross(fig: &mut Figure, q: [f64; 2]) {
    let r = CROSS_PX;
    let col = palette::layer("unvisited").rgb;
    for (w, c) in [(6.0, [255; 3]), (3.0, col)] {
        fig.stroke(vec![[q[0] - r, q[1] - r], [q[0] + r, q[1] + r]], c, w, None);
        fig.stroke(vec![[q[0] - r, q[1] + r], [q[0] + r, q[1] - r]], c, w, None);
    }
}

/// A legend row's text beside a sample drawn by the caller (as [`Legend`]'s own rows).
fn label(fig: &mut Figure, lg: &mut Legend, text: &str) {
    fig.text(
        [lg.x + 40.0, lg.y + 12.0 + 0.35 * TEXT_PX],
        text,
        TEXT_PX,
        INK,
        Align::Start,
    );
    lg.y += 24.0;
}

/// The legend (every layer drawn), the scale bar, the tour's figures and the reasons of the
/// targets not visited, in a column `width` pixels wide.
fn legend(
    fig: &mut Figure,
    lg: &mut Legend,
    (mission, shown): (&Mission, &ShownFrame),
    view: &MapView,
    drawn: &[&'static str],
    width: f64,
) {
    lg.heading(fig, "legend");
    lg.area(fig, "terrain", Some("terrain relief (hillshade)"));
    for key in ["positive", "negative", "tether_hole", "nodata_hole"] {
        if drawn.contains(&key) {
            lg.area(fig, key, None);
        }
    }
    let leg = palette::layer("leg");
    for (k, l) in mission.legs.iter().enumerate().take(LEGS_LISTED) {
        let how = match (l.mode, l.retreat_to) {
            (ReplanMode::Retreat, Some(p)) => format!(", retreat to {}", shown.point(p)),
            _ => String::new(),
        };
        lg.line_styled_wrapped(
            fig,
            "leg",
            leg_colour(k),
            leg.width_px,
            None,
            &format!(
                "leg {}: to {}, {:.0} m{how}",
                k + 1,
                mission.target_label(l.target),
                l.length_m
            ),
            width,
        );
    }
    if mission.legs.len() > LEGS_LISTED {
        lg.note(
            fig,
            &format!(
                "... and {} legs more (colours cycle)",
                mission.legs.len() - LEGS_LISTED
            ),
            SMALL_PX,
        );
    }
    if let Some(k) = mission.legs.iter().position(|l| l.retreat_path.len() >= 2) {
        lg.line_styled(
            fig,
            "retreat",
            leg_colour(k),
            palette::layer("retreat").width_px,
            palette::layer("retreat").dash_px,
            "retreat along the laid tether (leg's colour)",
        );
    }
    if mission.ascent.len() >= 2 {
        lg.line(
            fig,
            "ascent",
            None,
            &format!("ascent home, {:.0} m (dashed)", mission.ascent_length_m),
        );
    }
    if !mission.totals.wraps.is_empty() {
        lg.marker(
            fig,
            "intermediate",
            false,
            "tether wrap (a corner the taut tether holds)",
        );
    }
    lg.marker(fig, "anchor", true, "anchor a0");
    if !mission.visits.is_empty() {
        fig.layer(None);
        fig.legend_names("target");
        numbered_disc(fig, [lg.x + 15.0, lg.y + 12.0], 1);
        label(fig, lg, "target, numbered in visit order");
    }
    if !mission.unvisited.is_empty() {
        fig.layer(None);
        fig.legend_names("unvisited");
        cross(fig, [lg.x + 15.0, lg.y + 12.0]);
        label(fig, lg, "target not visited (reasons below)");
    }
    lg.gap(8.0);
    let y = view.scale_bar(fig, lg.x, lg.y);
    lg.y = y + 8.0;
    let t = &mission.totals;
    for f in [
        format!(
            "tour {:.0} m, {:.2} h ({:.2} h driving)",
            t.length_m,
            t.time_s / 3600.0,
            t.drive_s / 3600.0
        ),
        format!(
            "peak tension {:.0} N (rover), {:.0} N (anchor)",
            t.peak_tension_n, t.peak_anchor_tension_n
        ),
        format!(
            "longest tether {:.0} m of {:.0} m; {} wrap(s)",
            t.max_tether_length_m,
            mission.tether_length_m,
            t.wraps.len()
        ),
    ] {
        lg.note(fig, &f, TEXT_PX);
    }
    if !mission.unvisited.is_empty() {
        lg.gap(8.0);
        lg.heading(fig, "not visited");
        for u in &mission.unvisited {
            let text = format!(
                "{} {}: {}",
                mission.target_label(u.target),
                shown.point(u.point),
                u.reason.describe_in(&|p| shown.point_dm(p))
            );
            for line in wrap_text(&text, SMALL_PX, width).into_iter().take(6) {
                lg.note(fig, &line, SMALL_PX);
            }
            lg.gap(4.0);
        }
    }
    let warnings = mission.warnings();
    if !warnings.is_empty() {
        lg.gap(8.0);
        lg.heading(fig, "warnings");
        for w in &warnings {
            lg.wrapped_note(fig, &w.labelled(), SMALL_PX, width);
            lg.gap(4.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{MissionOrder, MissionParams};
    use crate::planner::PlanParams;
    use axel_terrain::Dem;

    /// A plane at 20° falling with y, 1 m cells, 200 m × 240 m, with a 2 m block over x 40–160,
    /// y 140–160 (the wide block of tests/mission.rs).
    fn planner() -> Planner {
        let t = 20f64.to_radians().tan();
        let dem = Dem::from_fn(200, 240, 1.0, 1.0, |x, y| {
            let block = (40.0..=160.0).contains(&x) && (140.0..=160.0).contains(&y);
            -y * t + if block { 2.0 } else { 0.0 }
        })
        .unwrap();
        Planner::new(&dem, PlanParams::default()).unwrap()
    }

    /// Left then right of the block in the given order (the second leg retreats above the
    /// block, the tether wrapping its corners), and a target on the block that no sleeve admits.
    fn mission(p: &Planner) -> Mission {
        let given = MissionParams {
            order: MissionOrder::Given,
            ..MissionParams::default()
        };
        p.mission(
            [100.0, 10.0],
            &[[20.0, 185.0], [180.0, 185.0], [100.0, 150.0]],
            &given,
        )
        .unwrap()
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
        let m = mission(&p);
        assert_eq!(m.order, vec![0, 1]);
        assert_eq!(m.legs[1].mode, ReplanMode::Retreat);
        assert_eq!(m.unvisited.len(), 1);
        let fig = mission_figure(&p, &m, "test wall (block)", 800).unwrap();
        let drawn = fig.layers_drawn();
        for key in [
            "terrain",
            "positive",
            "leg",
            "retreat",
            "ascent",
            "intermediate",
            "anchor",
            "target",
            "unvisited",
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
        for want in [
            "test wall (block)",
            "(100, 10) m",
            "2 of 3 targets",
            "μ = 0.30",
        ] {
            assert!(title.contains(want), "{want:?} not in the title {title:?}");
        }
        let svg = fig.svg().unwrap();
        assert!(svg.contains(">axel mission on test wall (block)</text>"));
        for key in ["leg", "retreat", "ascent", "target", "unvisited"] {
            assert!(svg.contains(&format!("id=\"layer-{key}\"")), "{key}");
        }
    }

    /// The PNG decodes at the figure's size; each visited target's disc shows its leg's colour
    /// 7 px left of its centre (inside the 11 px disc, clear of the number's glyph, about 8 px
    /// wide, and of the outline's anti-aliasing), and the unvisited target's centre is the
    /// cross's red (the 3 px stroke covers the whole pixel within 0.7 px of its line).
    #[test]
    fn the_png_shows_the_numbered_targets_and_the_cross() {
        let p = planner();
        let m = mission(&p);
        let fig = mission_figure(&p, &m, "test wall (block)", 800).unwrap();
        let (w, h, rgb) = decode(&fig.png().unwrap());
        assert_eq!((w, h), (fig.w, fig.h));
        let view = mission_view(&p, &m, 800).unwrap();
        assert_eq!(view.pw.max(view.ph), 800);
        let at = |q: [f64; 2]| {
            let i = 3 * (q[1].floor() as usize * w + q[0].floor() as usize);
            [rgb[i], rgb[i + 1], rgb[i + 2]]
        };
        let near = |a: [u8; 3], b: [u8; 3]| a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 3);
        for v in &m.visits {
            let c = view.px(v.point);
            let got = at([c[0] - 7.0, c[1]]);
            let want = leg_colour(v.visit - 1);
            assert!(near(got, want), "visit {}: {got:?} not {want:?}", v.visit);
        }
        assert_ne!(leg_colour(0), leg_colour(1), "two legs, two colours");
        let u = view.px(m.unvisited[0].point);
        let red = palette::layer("unvisited").rgb;
        assert!(near(at(u), red), "{:?} not {red:?}", at(u));
    }

    #[test]
    fn a_too_small_picture_is_refused_naming_px() {
        let p = planner();
        let m = mission(&p);
        let e = mission_png(&p, &m, 100).unwrap_err();
        assert!(e.to_string().contains("px"), "{e}");
    }
}
