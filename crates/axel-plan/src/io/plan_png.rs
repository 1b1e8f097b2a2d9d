//! The plan as a picture a person reads without the code, in the manner of Fig. 4.20:
//! hillshaded terrain, positive and negative obstacles in two colours, the sleeve, the anchor
//! reachable sets, the descent and the ascent, the anchors, a legend, a scale bar and axes in
//! metres.
//!
//! Entry points: [`PlanScene`] (what is drawn besides the plan), [`scene_png`] (PNG bytes);
//! `plan_png` and `write_plan_png` ([`super::plan_files`]) take the scene from a planner.
//! May touch: [`super::canvas`], [`crate::world`]'s `Terrain` and axel-terrain's obstacle
//! map (read only), [`crate::planner`]'s `ControllabilityChoice` (named in the legend).
//!
//! The page shows the DEM frame as the thesis draws it: x across to the right, y down the
//! slope down the page (the crest at the top). The hillshade is of the relief above each row's
//! plane (the wall's mean slope removed), lit from the upper left, so craters and boulders show
//! on a 30° wall.

use axel_terrain::{ObstacleClass, ObstacleMap};

use super::canvas::{Canvas, Rgb};
use crate::error::{PlanError, Result};
use crate::model::{Plan, ReachRaster};
use crate::planner::ControllabilityChoice;
use crate::world::Terrain;

/// What the picture of a plan draws besides the plan: the terrain (hillshade), the obstacles
/// (two colours), and the figures of the legend (the controllability test and its μ, the
/// tether's length).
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
}

const BG: Rgb = [255, 255, 255];
const INK: Rgb = [20, 20, 20];
const POSITIVE: Rgb = [255, 190, 40];
const NEGATIVE: Rgb = [60, 140, 255];
const ASCENT: Rgb = [220, 30, 30];
const ASCENT_ALT: Rgb = [150, 0, 40];
const DESCENT: Rgb = [255, 140, 170];
const UNSAFE: Rgb = [250, 250, 200];
const DESCENT_PATH: Rgb = [0, 150, 60];
const ASCENT_PATH: Rgb = [120, 0, 160];
const SHP: Rgb = [0, 0, 0];
const ANCHOR: Rgb = [40, 200, 60];
const GOAL: Rgb = [110, 200, 255];
const WAYPOINT_ANCHOR: Rgb = [255, 255, 255];

/// Left, top, right and bottom margins, pixels.
const MARGIN: (usize, usize, usize, usize) = (100, 60, 360, 80);
/// The largest plot side, pixels.
const MAX_PLOT_PX: f64 = 1800.0;

/// A "nice" tick step (1, 2 or 5 × 10ⁿ metres) giving about `n` ticks over `span`.
fn nice_step(span: f64, n: f64) -> f64 {
    let raw = span / n;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// The picture of `plan` over `scene`, PNG bytes; `px_per_m` pixels per metre (default: the
/// plot's longer side 1800 px).
pub fn scene_png(scene: &PlanScene<'_>, plan: &Plan, px_per_m: Option<f64>) -> Result<Vec<u8>> {
    let t = scene.terrain;
    let [ox, oy] = t.origin_m();
    let [cx, cy] = t.cell_m();
    let margin_y = 50.0;
    let x_lo = ox - 0.5 * cx;
    let x_hi = ox + (t.width() as f64 - 0.5) * cx;
    let y_lo = (plan.anchor[1].min(plan.goal[1]) - margin_y).max(oy - 0.5 * cy);
    let y_hi =
        (plan.anchor[1].max(plan.goal[1]) + margin_y).min(oy + (t.height() as f64 - 0.5) * cy);
    let (span_x, span_y) = (x_hi - x_lo, y_hi - y_lo);
    let scale = px_per_m.unwrap_or_else(|| (MAX_PLOT_PX / span_x.max(span_y)).min(4.0));
    if !(scale.is_finite() && scale > 0.0) || span_x * scale > 8192.0 || span_y * scale > 8192.0 {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: scale,
            reason: "must be > 0 and keep the plot within 8192 px a side",
        });
    }
    let (pw, ph) = (
        (span_x * scale).ceil() as usize,
        (span_y * scale).ceil() as usize,
    );
    let (ml, mt, mr, mb) = MARGIN;
    let mut cv = Canvas::new(
        pw + ml + mr,
        ph + mt + mb,
        BG,
        (ml as f64, mt as f64, x_lo, y_lo, scale),
    );
    paint_cells(&mut cv, scene, plan, (pw, ph), scale);
    draw_plan(&mut cv, plan, scale);
    axes(&mut cv, pw, ph, x_lo, y_lo, span_x, span_y);
    let below_legend = legend(&mut cv, scene, plan, pw);
    scale_bar(&mut cv, (ml + pw + 24) as i64, below_legend + 16, span_x);
    anchor_table(&mut cv, (ml + pw + 24) as i64, below_legend + 80, plan);
    cv.png()
}

/// The terrain's hillshade, the reachable sets and the obstacles, pixel by pixel over the
/// `pw × ph` plot (each pixel's footprint of cells, at `scale` pixels per metre).
fn paint_cells(
    cv: &mut Canvas,
    scene: &PlanScene<'_>,
    plan: &Plan,
    (pw, ph): (usize, usize),
    scale: f64,
) {
    let t = scene.terrain;
    let [cx, cy] = t.cell_m();
    let (ml, mt, _, _) = MARGIN;
    let map = scene.obstacles;
    let raster = &plan.reach_raster;
    let [rc0, rr0, rcols, rrows] = raster.window;
    let class_at = |c: usize, r: usize| {
        if c >= rc0 && r >= rr0 && c < rc0 + rcols && r < rr0 + rrows {
            raster.classes[(r - rr0) * rcols + (c - rc0)]
        } else {
            ReachRaster::OUTSIDE
        }
    };
    let foot = (0.5 / scale / cx.min(cy)).ceil() as i64;
    for py in 0..ph {
        for px in 0..pw {
            let m = cv.metres(px + ml, py + mt);
            let Some((c, r)) = t.cell_of(m) else { continue };
            let (c, r) = (c as i64, r as i64);
            let z = |dc: i64, dr: i64| {
                let cc = (c + dc).clamp(0, t.width() as i64 - 1) as usize;
                let rr = (r + dr).clamp(0, t.height() as i64 - 1) as usize;
                t.cell_height(cc, rr)
            };
            let gx = (z(1, 0) - z(-1, 0)) / (2.0 * cx);
            let gy = (z(0, 1) - z(0, -1)) / (2.0 * cy) - t.slope_rad(r as usize).tan();
            // Lambert shading of the relief, light from the upper left at 45° elevation.
            let n = [-gx, -gy, 1.0];
            let len = (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt();
            let l = [-0.5, -0.5, std::f64::consts::FRAC_1_SQRT_2];
            let shade = ((n[0] * l[0] + n[1] * l[1] + n[2] * l[2]) / len).clamp(0.0, 1.0);
            let g = (70.0 + 170.0 * shade) as u8;
            let (x, y) = ((px + ml) as i64, (py + mt) as i64);
            cv.set(x, y, [g, g, g]);
            let class = class_at(c as usize, r as usize);
            match class {
                ReachRaster::OUTSIDE => {}
                ReachRaster::SLEEVE => cv.blend(x, y, UNSAFE, 0.55),
                ReachRaster::DESCENT => cv.blend(x, y, DESCENT, 0.6),
                c if (c - ReachRaster::ASCENT).is_multiple_of(2) => cv.blend(x, y, ASCENT, 0.6),
                _ => cv.blend(x, y, ASCENT_ALT, 0.6),
            }
            // Any obstacle cell in the pixel's footprint shows (small ones must not vanish).
            let mut ob = None;
            'foot: for dr in -foot..=foot {
                for dc in -foot..=foot {
                    let (cc, rr) = (c + dc, r + dr);
                    if cc < 0 || rr < 0 {
                        continue;
                    }
                    let id = map.label(cc as usize, rr as usize).unwrap_or(0);
                    if let Some(o) = map.obstacle(id) {
                        ob = Some(o.class);
                        if o.class == ObstacleClass::Positive {
                            break 'foot;
                        }
                    }
                }
            }
            match ob {
                Some(ObstacleClass::Positive) => cv.blend(x, y, POSITIVE, 0.85),
                Some(ObstacleClass::Negative) => cv.blend(x, y, NEGATIVE, 0.85),
                None => {}
            }
        }
    }
}

/// The plan over the cells: the sleeve's border, the taut tether, the descent and the ascent,
/// the intermediate anchors (labelled), the anchor and the goal.
fn draw_plan(cv: &mut Canvas, plan: &Plan, scale: f64) {
    // The sleeve's border.
    for tri in &plan.sleeve_triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let shared = plan
                .sleeve_triangles
                .iter()
                .any(|u| !std::ptr::eq(u, tri) && u.contains(&a) && u.contains(&b));
            if !shared {
                cv.line(a, b, [170, 140, 0], 1, 0);
            }
        }
    }
    let thick = (2.5 + scale).round().clamp(3.0, 6.0) as i64;
    let path = |cv: &mut Canvas, pts: Vec<[f64; 2]>, c: Rgb, th: i64, dash: usize| {
        for s in pts.windows(2) {
            cv.line(s[0], s[1], c, th, dash);
        }
    };
    path(cv, plan.shp.clone(), SHP, 1, 6);
    path(
        cv,
        plan.descent.iter().map(|w| w.point).collect(),
        DESCENT_PATH,
        thick,
        0,
    );
    path(
        cv,
        plan.ascent.iter().map(|w| w.point).collect(),
        ASCENT_PATH,
        (thick - 1).max(1),
        8,
    );
    // Consecutive anchors closer on the picture than a label's height (two corners of one
    // obstacle a metre apart) share one label, "a4-a5", instead of printing over each other.
    let anchors = &plan.intermediate_anchors;
    let mut j = 0;
    while j < anchors.len() {
        let q = cv.px(anchors[j].point);
        let mut last = j;
        while last + 1 < anchors.len() {
            let r = cv.px(anchors[last + 1].point);
            if (r[0] - q[0]).hypot(r[1] - q[1]) >= 16.0 {
                break;
            }
            last += 1;
        }
        for a in &anchors[j..=last] {
            cv.dot(a.point, 5, WAYPOINT_ANCHOR);
        }
        let label = if last == j {
            format!("a{}", j + 1)
        } else {
            format!("a{}-a{}", j + 1, last + 1)
        };
        cv.text(q[0] as i64 + 8, q[1] as i64 - 8, &label, INK, 2);
        j = last + 1;
    }
    cv.diamond(plan.anchor, 9, ANCHOR);
    cv.diamond(plan.goal, 9, GOAL);
}

/// The intermediate anchors' wrap angle, height above the ground around them and snag risk
/// (see [`crate::PlanAnchor::snag_risk`]), one line each (the first 24).
fn anchor_table(cv: &mut Canvas, x: i64, mut y: i64, plan: &Plan) {
    if plan.intermediate_anchors.is_empty() {
        return;
    }
    cv.text(x, y, "tether wraps", INK, 2);
    y += 20;
    cv.text(x, y, "angle, height h above the ground,", INK, 1);
    y += 12;
    cv.text(x, y, "snag risk = 2 sin(angle/2)(1 - h_snag/h)", INK, 1);
    y += 16;
    for (j, a) in plan.intermediate_anchors.iter().enumerate().take(24) {
        let h = a
            .height_above_plane_m
            .map_or_else(|| "h ?".to_owned(), |h| format!("h {h:.1} m"));
        let risk = a
            .snag_risk
            .map_or_else(|| "risk ?".to_owned(), |r| format!("risk {r:.2}"));
        cv.text(
            x,
            y,
            &format!("a{} {:.0} deg {h} {risk}", j + 1, a.wrap_deg),
            INK,
            1,
        );
        y += 12;
    }
    if plan.intermediate_anchors.len() > 24 {
        cv.text(x, y, "...", INK, 1);
    }
}

/// The frame, ticks and labels in metres.
fn axes(cv: &mut Canvas, pw: usize, ph: usize, x_lo: f64, y_lo: f64, span_x: f64, span_y: f64) {
    let (ml, mt, _, _) = MARGIN;
    let (l, t, r, b) = (ml as i64, mt as i64, (ml + pw) as i64, (mt + ph) as i64);
    cv.line_px([l as f64, t as f64], [r as f64, t as f64], INK, 2, 0);
    cv.line_px([l as f64, b as f64], [r as f64, b as f64], INK, 2, 0);
    cv.line_px([l as f64, t as f64], [l as f64, b as f64], INK, 2, 0);
    cv.line_px([r as f64, t as f64], [r as f64, b as f64], INK, 2, 0);
    let sx = nice_step(span_x, 4.0);
    let mut x = (x_lo / sx).ceil() * sx;
    while x <= x_lo + span_x + 1e-9 {
        let p = cv.px([x, y_lo]);
        cv.line_px([p[0], b as f64], [p[0], b as f64 + 8.0], INK, 2, 0);
        let label = format!("{x:.0}");
        let w = Canvas::text_width(&label, 2);
        cv.text(p[0] as i64 - w / 2, b + 12, &label, INK, 2);
        x += sx;
    }
    let sy = nice_step(span_y, 8.0);
    let mut y = (y_lo / sy).ceil() * sy;
    while y <= y_lo + span_y + 1e-9 {
        let p = cv.px([x_lo, y]);
        cv.line_px([l as f64 - 8.0, p[1]], [l as f64, p[1]], INK, 2, 0);
        let label = format!("{y:.0}");
        let w = Canvas::text_width(&label, 2);
        cv.text(l - 12 - w, p[1] as i64 - 8, &label, INK, 2);
        y += sy;
    }
    let xt = "x across slope (m)";
    cv.text(
        i64::midpoint(l, r) - Canvas::text_width(xt, 2) / 2,
        b + 40,
        xt,
        INK,
        2,
    );
    cv.text(8, t - 24, "y down slope (m)", INK, 2);
}

/// A scale bar with its top-left corner at pixel (x, y), a nice length near a quarter of
/// `span_x` metres.
fn scale_bar(cv: &mut Canvas, x: i64, y: i64, span_x: f64) {
    let len_m = nice_step(span_x, 4.0);
    let len_px = (len_m * cv.scale).round() as i64;
    let label = format!("{len_m:.0} m");
    cv.text(x, y, &label, INK, 2);
    let y = y + 22;
    let half = x + len_px / 2;
    cv.rect(x, y, half, y + 8, INK);
    cv.rect(half, y, x + len_px, y + 8, [160, 160, 160]);
    cv.line_px(
        [x as f64, y as f64],
        [(x + len_px) as f64, y as f64],
        INK,
        1,
        0,
    );
    cv.line_px(
        [x as f64, (y + 8) as f64],
        [(x + len_px) as f64, (y + 8) as f64],
        INK,
        1,
        0,
    );
}

/// The legend and the plan's figures, right of the plot; returns the pixel row below them.
fn legend(cv: &mut Canvas, scene: &PlanScene<'_>, plan: &Plan, pw: usize) -> i64 {
    let (ml, mt, _, _) = MARGIN;
    let x = (ml + pw + 24) as i64;
    let mut y = mt as i64;
    cv.text(x, y, "axel plan", INK, 3);
    y += 40;
    let swatch = |cv: &mut Canvas, y: i64, c: Rgb, label: &str| {
        cv.rect(x, y, x + 28, y + 16, c);
        cv.line_px([x as f64, y as f64], [(x + 28) as f64, y as f64], INK, 1, 0);
        cv.line_px(
            [x as f64, (y + 16) as f64],
            [(x + 28) as f64, (y + 16) as f64],
            INK,
            1,
            0,
        );
        cv.text(x + 38, y, label, INK, 2);
    };
    let entries: [(Rgb, &str); 7] = [
        (POSITIVE, "positive obstacle"),
        (NEGATIVE, "negative obstacle"),
        (ASCENT, "reach set a0,a2.."),
        (ASCENT_ALT, "reach set a1,a3.."),
        (DESCENT, "descent safe set"),
        (UNSAFE, "sleeve, not safe"),
        ([150, 150, 150], "terrain relief"),
    ];
    for (c, label) in entries {
        swatch(cv, y, c, label);
        y += 26;
    }
    let line = |cv: &mut Canvas, y: i64, c: Rgb, th: i64, dash: usize, label: &str| {
        cv.line_px(
            [x as f64, (y + 8) as f64],
            [(x + 28) as f64, (y + 8) as f64],
            c,
            th,
            dash,
        );
        cv.text(x + 38, y, label, INK, 2);
    };
    line(cv, y, DESCENT_PATH, 4, 0, "descent path");
    y += 26;
    line(cv, y, ASCENT_PATH, 3, 8, "ascent path");
    y += 26;
    line(cv, y, SHP, 1, 6, "taut tether (SHP)");
    y += 26;
    line(cv, y, [170, 140, 0], 1, 0, "sleeve border");
    y += 30;
    let marker = |cv: &mut Canvas, y: i64, label: &str, kind: u8| {
        let p = cv.metres((x + 14) as usize, (y + 8) as usize);
        match kind {
            0 => cv.diamond(p, 8, ANCHOR),
            1 => cv.diamond(p, 8, GOAL),
            _ => cv.dot(p, 5, WAYPOINT_ANCHOR),
        }
        cv.text(x + 38, y, label, INK, 2);
    };
    marker(cv, y, "anchor a0", 0);
    y += 28;
    marker(cv, y, "goal", 1);
    y += 28;
    marker(cv, y, "intermediate aj", 2);
    y += 44;
    let facts = [
        format!("mu = {:.2}", scene.controllability.mu()),
        format!(
            "test: {}",
            match scene.controllability {
                ControllabilityChoice::Coulomb { .. } => "Eq. 4.41",
                ControllabilityChoice::QuasiStatic { .. } => "quasi-static",
            }
        ),
        format!("sleeve rank {}", plan.sleeve_rank),
        format!("anchors a1..a{}", plan.intermediate_anchors.len()),
        format!("descent {:.0} m", plan.descent_length_m),
        format!("ascent {:.0} m", plan.ascent_length_m),
        format!("max tension {:.0} N", plan.max_tension_n),
        format!("tether {:.0} m", scene.tether_length_m),
    ];
    for f in facts {
        cv.text(x, y, &f, INK, 2);
        y += 24;
    }
    y
}
