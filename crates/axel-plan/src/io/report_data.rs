//! The data the plan report's viewer reads (`plan.html`, `replan.html`, `mission.html`): one
//! JSON object inlined in the page. The map's rasters (the hillshade scaled to the shown area,
//! one RGBA image per obstacle class and reach set drawn, the tether holes) as PNG data URLs,
//! the plan's legs with every waypoint field (rounded to 0.01, decimated beyond
//! [`MAX_WAYPOINTS`]), the sleeve's border, the failing sleeves of an infeasible case, the
//! profile's panels, the palette, and, for a replan, the rover's position, the mode and the new
//! obstacles; for a mission, each leg (its descent, its retreat, its colour as in
//! `mission.png`), the ascent home, the targets numbered in visit order, the unvisited with
//! their reasons and the tour's figures; the warnings the page shows above the map (the plan's,
//! or a mission's legs' with their visits).
//!
//! Entry points: [`ReportInput`], [`data`]. May touch: [`super::plan_png`] (the view and the
//! cells), [`super::mission_png`] (the legs' colours), [`super::palette`], [`super::profile`]
//! (the panels), crate::mission and crate::planner's replan (read only), png, base64, rayon,
//! serde_json.

use rayon::prelude::*;
use serde_json::{Value, json};

use super::chart::MapView;
use super::figure::{data_uri, encode_png_with};
use super::palette;
use super::plan_png::{Cells, HOLE_KEYS, OBSTACLE_KEYS, REACH_KEYS, cells, hole_cells, plan_view};
use super::profile::{PANELS, distances};
use super::shown_frame::ShownFrame;
use crate::error::{PlanError, Result};
use crate::mission::{Mission, MissionWarning};
use crate::model::{Infeasibility, Plan, Waypoint};
use crate::planner::Replan;
use crate::world::{Terrain, TetherHoles};
use axel_terrain::ObstacleMap;

/// What the report shows.
pub struct ReportInput<'a> {
    /// The plan, where one was found.
    pub plan: Option<&'a Plan>,
    /// Why none was, otherwise.
    pub infeasibility: Option<&'a Infeasibility>,
    /// The terrain and its obstacles (the map's rasters); without them the map shows vectors
    /// only.
    pub terrain: Option<(&'a Terrain, &'a ObstacleMap)>,
    /// What holds a taut tether (drawn as a layer of its own where given).
    pub tether_holes: Option<&'a TetherHoles>,
    /// The DEM's name.
    pub source: &'a str,
    /// The options and provenance, shown as tables (any JSON object).
    pub meta: Value,
    /// A replan (its `plan` is the one shown): the rover's position, the mode, the retreat and
    /// the new obstacles are drawn too.
    pub replan: Option<&'a Replan>,
    /// A mission, shown instead of a plan: each leg its own layer, the targets, the tour.
    pub mission: Option<&'a Mission>,
}

impl ReportInput<'_> {
    /// The frame the report shows points in: the terrain's map frame where it has one, else
    /// the DEM frame (also without a terrain).
    pub(crate) fn shown_frame(&self) -> ShownFrame {
        self.terrain
            .map_or_else(ShownFrame::dem_frame, |(t, _)| ShownFrame::of(t.dem()))
    }
}

/// Largest raster side in the report, pixels (the eye sees no more on a screen).
const MAX_RASTER_PX: f64 = 1600.0;
/// Largest number of waypoints per leg kept in the report (decimated evenly beyond it).
const MAX_WAYPOINTS: usize = 2000;

/// The grey hillshade (8-bit greyscale) as a PNG data URI.
fn encode_grey(w: usize, h: usize, grey: &[u8]) -> Result<String> {
    let png = encode_png_with(w, h, grey, |enc| {
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_filter(png::Filter::Up);
    })?;
    Ok(data_uri(&png))
}

/// One class layer as a PNG data URI: the pixels whose code is `code` in colour `rgb` with
/// opacity `alpha`, the others transparent. Two colours, so one bit a pixel with a palette and
/// its transparency (`tRNS`): the same RGBA pixels decoded as an 8-bit RGBA image, from a
/// 32nd of the bytes to compress.
fn encode_layer(
    w: usize,
    h: usize,
    codes: &[u8],
    code: u8,
    rgb: [u8; 3],
    alpha: u8,
) -> Result<String> {
    let row_bytes = w.div_ceil(8);
    let mut bits = vec![0u8; row_bytes * h];
    if row_bytes > 0 {
        bits.par_chunks_mut(row_bytes)
            .zip(codes.par_chunks(w))
            .for_each(|(out, row)| {
                for (i, _) in row.iter().enumerate().filter(|&(_, &c)| c == code) {
                    out[i / 8] |= 0x80 >> (i % 8);
                }
            });
    }
    let png = encode_png_with(w, h, &bits, |enc| {
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::One);
        enc.set_palette(vec![0, 0, 0, rgb[0], rgb[1], rgb[2]]);
        enc.set_trns(vec![0, alpha]);
        enc.set_filter(png::Filter::NoFilter);
    })?;
    Ok(data_uri(&png))
}

/// The view and cells of the map's rasters (at most [`MAX_RASTER_PX`] a side).
fn raster_cells(
    terrain: &Terrain,
    obstacles: &ObstacleMap,
    plan: Option<&Plan>,
    ends: ([f64; 2], [f64; 2]),
) -> Result<(MapView, Cells)> {
    let view0 = plan_view(terrain, ends, None)?;
    let longest = view0.pw.max(view0.ph) as f64;
    let view = plan_view(
        terrain,
        ends,
        Some(view0.scale * (MAX_RASTER_PX / longest).min(1.0)),
    )?;
    let cl = cells(terrain, obstacles, plan.map(|p| &p.reach_raster), &view);
    Ok((view, cl))
}

/// The rasters of the map: the hillshade (grey), then one RGBA image per class layer drawn,
/// and the tether holes where given (any hole cell under a pixel).
fn rasters(view: &MapView, cl: &Cells, holes: Option<(&Terrain, &TetherHoles)>) -> Result<Value> {
    let MapView {
        x0,
        y0,
        scale,
        pw,
        ph,
        ..
    } = *view;
    let holes_codes = holes.map(|(t, holes)| {
        // The picture's, where it made them; else made here.
        if cl.hole.is_empty() {
            std::borrow::Cow::Owned(hole_cells(t, holes, view))
        } else {
            std::borrow::Cow::Borrowed(cl.hole.as_slice())
        }
    });
    // The layers in the viewer's order (each its codes and its code), encoded side by side.
    let mut layers: Vec<(&str, &[u8], u8)> = Vec::new();
    for (i, key) in REACH_KEYS.iter().enumerate() {
        layers.push((key, &cl.reach, i as u8 + 1));
    }
    for (i, key) in OBSTACLE_KEYS.iter().enumerate() {
        layers.push((key, &cl.obstacle, i as u8 + 1));
    }
    if let Some(codes) = &holes_codes {
        for (i, key) in HOLE_KEYS.iter().enumerate() {
            layers.push((key, codes, i as u8 + 1));
        }
    }
    let layer_image = |&(key, codes, code): &(&str, &[u8], u8)| -> Result<Option<Value>> {
        if !codes.contains(&code) {
            return Ok(None);
        }
        let l = palette::layer(key);
        let a = (l.alpha * 255.0).round() as u8;
        Ok(Some(object([
            ("key", json!(key)),
            (
                "src",
                Value::String(encode_layer(pw, ph, codes, code, l.rgb, a)?),
            ),
        ])))
    };
    let (terrain, layers) = rayon::join(
        || {
            let grey: Vec<u8> = cl.grey.iter().map(|g| g.unwrap_or(255)).collect();
            encode_grey(pw, ph, &grey)
        },
        || {
            layers
                .par_iter()
                .map(layer_image)
                .collect::<Result<Vec<_>>>()
        },
    );
    let mut images = vec![object([
        ("key", json!("terrain")),
        ("src", Value::String(terrain?)),
    ])];
    images.extend(layers?.into_iter().flatten());
    Ok(object([
        ("x0", json!(x0)),
        ("y0", json!(y0)),
        ("width_m", json!(pw as f64 / scale)),
        ("height_m", json!(ph as f64 / scale)),
        ("images", Value::Array(images)),
    ]))
}

fn r2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// The waypoints of one leg, every field (rounded to 0.01), decimated to [`MAX_WAYPOINTS`].
fn leg(ws: &[Waypoint], dist: &[f64]) -> Vec<Value> {
    let step = ws.len().div_ceil(MAX_WAYPOINTS).max(1);
    ws.iter()
        .zip(dist)
        .enumerate()
        .filter(|(i, _)| i % step == 0 || *i + 1 == ws.len())
        .map(|(i, (w, &d))| {
            let mut v = serde_json::to_value(w).unwrap_or(Value::Null);
            round_all(&mut v);
            v["distance_m"] = json!(r2(d));
            v["index"] = json!(i);
            v
        })
        .collect()
}

fn round_all(v: &mut Value) {
    match v {
        Value::Number(n) => {
            if let Some(f) = n.as_f64()
                && !n.is_i64()
                && !n.is_u64()
            {
                *v = json!(r2(f));
            }
        }
        Value::Array(a) => a.iter_mut().for_each(round_all),
        Value::Object(o) => o.values_mut().for_each(round_all),
        _ => {}
    }
}

/// The sleeve's border as segments (edges of one triangle only).
fn sleeve_border(plan: &Plan) -> Vec<[[f64; 2]; 2]> {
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
            edges.entry(key).or_insert(([a, b], 0)).1 += 1;
        }
    }
    let mut out: Vec<_> = edges
        .into_values()
        .filter(|e| e.1 == 1)
        .map(|e| e.0.map(|p| p.map(r2)))
        .collect();
    out.sort_by(|p, q| p[0].partial_cmp(&q[0]).unwrap_or(std::cmp::Ordering::Equal));
    out
}

/// The data the viewer reads (the map's rasters from `cells` where given).
pub(crate) fn data(input: &ReportInput<'_>, cells: Option<(&MapView, &Cells)>) -> Result<Value> {
    let ends = match (input.mission, input.plan, input.infeasibility) {
        (Some(m), _, _) => mission_ends(m),
        (None, Some(p), _) => (p.anchor, p.goal),
        (None, None, Some(i)) => (i.anchor, i.goal),
        (None, None, None) => {
            return Err(PlanError::InvalidParameter {
                name: "report",
                value: 0.0,
                reason: "needs a plan, an infeasibility or a mission",
            });
        }
    };
    let holes = input
        .terrain
        .and_then(|(t, _)| input.tether_holes.map(|h| (t, h)));
    let terrain = match (cells, input.terrain) {
        (Some((v, c)), _) => rasters(v, c, holes)?,
        (None, Some((t, o))) => {
            let (v, c) = raster_cells(t, o, input.plan, ends)?;
            rasters(&v, &c, holes)?
        }
        (None, None) => Value::Null,
    };
    let panels: Vec<Value> = PANELS
        .iter()
        .map(|p| {
            json!({"name": p.name, "unit": p.unit,
                   "series": p.series.iter().map(|(f, l)| json!({"fields": f.split('|').collect::<Vec<_>>(), "label": l})).collect::<Vec<_>>()})
        })
        .collect();
    let plan = input.plan.map(|p| {
        let (d, goal_at) = distances(p);
        let (dd, da) = d.split_at(p.descent.len().min(d.len()));
        let mut anchors = serde_json::to_value(&p.intermediate_anchors).unwrap_or(Value::Null);
        round_all(&mut anchors);
        object([
            ("anchor", json!(p.anchor)),
            ("goal", json!(p.goal)),
            ("sleeve_rank", json!(p.sleeve_rank)),
            ("descent", Value::Array(leg(&p.descent, dd))),
            ("ascent", Value::Array(leg(&p.ascent, da))),
            ("goal_at_m", json!(r2(goal_at))),
            (
                "shp",
                json!(p.shp.iter().map(|q| q.map(r2)).collect::<Vec<_>>()),
            ),
            ("sleeve_border", json!(sleeve_border(p))),
            ("intermediate_anchors", anchors),
            ("descent_length_m", json!(p.descent_length_m)),
            ("ascent_length_m", json!(p.ascent_length_m)),
            ("max_tension_n", json!(p.max_tension_n)),
            ("max_anchor_tension_n", json!(p.max_anchor_tension_n)),
            ("tether_rating_n", json!(p.tether_rating_n)),
            ("max_tether_length_m", json!(p.max_tether_length_m)),
            // plan.json does not carry the reachable sets' raster (large): a report rebuilt
            // from it cannot draw them, and says so.
            ("reach_in_plan", json!(!p.reach_raster.classes.is_empty())),
        ])
    });
    let failing = input.infeasibility.map(|i| {
        json!({"summary": input.shown_frame().infeasibility_summary(i), "anchor": i.anchor, "goal": i.goal,
               "verdicts": serde_json::to_value(&i.verdicts).unwrap_or(Value::Null)})
    });
    // What the page shows above the map: a mission's legs' warnings with their visits, else
    // the plan's (a replan's too).
    let warnings: Vec<String> = match (input.mission, input.plan) {
        (Some(m), _) => m.warnings().iter().map(MissionWarning::labelled).collect(),
        (None, Some(p)) => p.warnings.clone(),
        (None, None) => Vec::new(),
    };
    Ok(object([
        ("source", json!(input.source)),
        ("warnings", json!(warnings)),
        ("frame", input.shown_frame().viewer_json()),
        ("palette", palette::palette_json()),
        ("terrain", terrain),
        ("plan", plan.unwrap_or(Value::Null)),
        ("infeasible", failing.unwrap_or(Value::Null)),
        ("panels", Value::Array(panels)),
        ("meta", input.meta.clone()),
        ("replan", input.replan.map_or(Value::Null, replan_data)),
        (
            "mission",
            input
                .mission
                .map_or(Value::Null, |m| mission_data(m, &input.shown_frame())),
        ),
    ]))
}

/// A JSON object of `members`, each moved in: inside `json!` an expression is serialised
/// again, a deep copy of what is already a `Value` (the legs' waypoints, the rasters' URIs).
fn object<const N: usize>(members: [(&str, Value); N]) -> Value {
    Value::Object(
        members
            .into_iter()
            .map(|(key, value)| (key.to_owned(), value))
            .collect(),
    )
}

fn round_points(ps: &[[f64; 2]]) -> Vec<[f64; 2]> {
    ps.iter().map(|p| p.map(r2)).collect()
}

/// The rows the map shows for a mission: its anchor, targets and paths (as two points of
/// the same x, the lowest and the highest row: [`plan_view`] spans the DEM's width).
fn mission_ends(m: &Mission) -> ([f64; 2], [f64; 2]) {
    let ys = std::iter::once(m.anchor[1])
        .chain(m.targets.iter().map(|t| t[1]))
        .chain(m.legs.iter().flat_map(|l| {
            l.plan
                .descent
                .iter()
                .map(|w| w.point[1])
                .chain(l.retreat_path.iter().map(|p| p[1]))
        }))
        .chain(m.ascent.iter().map(|w| w.point[1]))
        .filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    ([m.anchor[0], lo], [m.anchor[0], hi])
}

/// A replan's own data: the rover's position, the mode, the retreat and the new obstacles
/// (rings, DEM frame).
fn replan_data(r: &Replan) -> Value {
    json!({
        "mode": r.mode.as_str(), "at": r.at.map(r2),
        "retreat_to": r.retreat_to.map(|p| p.map(r2)),
        "retreat_path": round_points(&r.retreat_path),
        "retreat_length_m": r2(r.retreat_length_m),
        "laid_tether": round_points(&r.laid_tether),
        "new_obstacles": r.new_obstacles.iter().map(|o| json!({
            "obstacle_id": o.obstacle_id, "ring": round_points(&o.ring),
            "blocked_cells": o.blocked_cells,
        })).collect::<Vec<_>>(),
    })
}

/// A mission's own data: per leg (visit order) its key `leg<k>` (1 first), colour (as in
/// `mission.png`), target, mode, retreat and descent (every waypoint, distances along the
/// tour: each retreat's length, then the descent); the ascent home; the targets (numbered
/// in visit order where visited) and their labels (`target 3 "seep C"`), the unvisited with
/// their reasons, the visits and the totals.
fn mission_data(m: &Mission, shown: &ShownFrame) -> Value {
    let along = |ws: &[Waypoint], start: f64| -> Vec<f64> {
        let mut s = start;
        let mut prev: Option<[f64; 2]> = None;
        ws.iter()
            .map(|w| {
                if let Some(p) = prev {
                    s += (w.point[0] - p[0]).hypot(w.point[1] - p[1]);
                }
                prev = Some(w.point);
                s
            })
            .collect()
    };
    let mut s = 0.0;
    let legs: Vec<Value> = m
        .legs
        .iter()
        .enumerate()
        .map(|(k, l)| {
            s += l.retreat_length_m;
            let start_m = s;
            let d = along(&l.plan.descent, s);
            s = d.last().copied().unwrap_or(s);
            json!({
                "key": format!("leg{}", k + 1),
                "label": format!("leg {}: to {} ({}, {:.0} m)", k + 1, m.target_label(l.target), l.mode.as_str(), l.length_m),
                "color": palette::hex(super::mission_png::leg_colour(k)),
                "target": l.target, "mode": l.mode.as_str(),
                "retreat_path": round_points(&l.retreat_path),
                "retreat_length_m": r2(l.retreat_length_m),
                "why_retreat": l.continue_failures.first().map(crate::model::Failure::describe),
                "start_m": r2(start_m), "end_m": r2(s),
                "length_m": r2(l.length_m),
                "descent": leg(&l.plan.descent, &d),
            })
        })
        .collect();
    let home_d = along(&m.ascent, s);
    let mut visits = serde_json::to_value(&m.visits).unwrap_or(Value::Null);
    round_all(&mut visits);
    let mut totals = serde_json::to_value(&m.totals).unwrap_or(Value::Null);
    round_all(&mut totals);
    json!({
        "anchor": m.anchor.map(r2),
        "targets": round_points(&m.targets),
        "target_labels": (0..m.targets.len()).map(|j| m.target_label(j)).collect::<Vec<_>>(),
        "order": m.order,
        "legs": legs,
        "ascent": leg(&m.ascent, &home_d),
        "ascent_length_m": r2(m.ascent_length_m),
        "home_at_m": r2(s),
        "visits": visits,
        "unvisited": m.unvisited.iter().map(|u| json!({
            "target": u.target, "point": u.point.map(r2),
            "message": u.reason.describe_in(&|p| shown.point_dm(p)),
        })).collect::<Vec<_>>(),
        "totals": totals,
        "tether_length_m": r2(m.tether_length_m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine as _;

    /// A data URI's PNG decoded as 8-bit RGBA by the png crate's own expansion (palette and
    /// `tRNS` to RGBA, as a browser shows it).
    fn decode_rgba(uri: &str) -> (usize, usize, Vec<u8>) {
        let b64 = uri.strip_prefix("data:image/png;base64,").unwrap();
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(
            (info.color_type, info.bit_depth),
            (png::ColorType::Rgba, png::BitDepth::Eight)
        );
        buf.truncate(info.buffer_size());
        (info.width as usize, info.height as usize, buf)
    }

    /// A one-bit layer decodes to the RGBA image of its class: (rgb, alpha) where the code is
    /// the layer's, transparent black elsewhere, on widths that end mid-byte and on a whole
    /// byte, with other codes present.
    #[test]
    fn a_one_bit_layer_is_its_rgba_image() {
        for (w, h) in [(13, 5), (16, 3), (1, 4)] {
            let codes: Vec<u8> = (0..w * h).map(|i| ((i * 7 + i / 3) % 4) as u8).collect();
            let (rgb, alpha, code) = ([200, 30, 90], 140, 2);
            let uri = encode_layer(w, h, &codes, code, rgb, alpha).unwrap();
            let (dw, dh, rgba) = decode_rgba(&uri);
            assert_eq!((dw, dh), (w, h));
            for (i, &c) in codes.iter().enumerate() {
                let want = if c == code {
                    [rgb[0], rgb[1], rgb[2], alpha]
                } else {
                    [0, 0, 0, 0]
                };
                assert_eq!(rgba[4 * i..4 * i + 4], want, "pixel {i} of {w} x {h}");
            }
        }
    }
}
