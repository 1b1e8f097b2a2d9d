//! The plan report, `plan.html`: one self-contained page (its script, style and data inlined;
//! no request leaves the file) that any current browser opens offline. A map with pan and zoom
//! over the hillshade (scaled to the shown area), layers to toggle (obstacles by class, the
//! sleeve and the reach sets, the sleeve's border, the taut tether, the descent coloured by
//! tension, the ascent, the anchors), a hover readout on the waypoints (tension, margins,
//! tether length, slope and whatever else a waypoint carries), the profile along the round trip
//! linked to the map (hover one, see the other), the plan's options and provenance, and, for an
//! infeasible case, each failing sleeve drawn with where and why it fails.
//!
//! The viewer is a small hand-written canvas script ([`VIEWER_JS`], ~300 lines) rather than a
//! vendored map or chart library: the map is a plain metric frame with a handful of rasters and
//! polylines, which a canvas transform draws in a few lines, and the whole page stays one file
//! with nothing to keep up to date and no licence texts to carry.
//!
//! Entry points: [`ReportInput`], [`plan_html`]. May touch: [`super::figure`] (PNG encoding,
//! escaping), [`super::plan_png`] (the view and the cells), [`super::palette`],
//! [`super::profile`] (the panels), serde_json.

use base64::Engine as _;
use serde_json::{Value, json};

use super::chart::MapView;
use super::figure::escape;
use super::palette;
use super::plan_png::{Cells, OBSTACLE_KEYS, REACH_KEYS, cells, plan_view};
use super::profile::{PANELS, distances};
use crate::error::{PlanError, Result};
use crate::model::{Infeasibility, Plan, Waypoint};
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
}

/// Largest raster side in the report, pixels (the eye sees no more on a screen).
const MAX_RASTER_PX: f64 = 1600.0;
/// Largest number of waypoints per leg kept in the report (decimated evenly beyond it).
const MAX_WAYPOINTS: usize = 2000;

fn encode(w: usize, h: usize, color: png::ColorType, data: &[u8]) -> Result<String> {
    let mut out = Vec::new();
    let io = |e: png::EncodingError| PlanError::Io {
        path: "<plan.html raster>".into(),
        source: std::io::Error::other(e),
    };
    let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    // zlib level 1 with the Up filter: 40 ms for the main job's 2 Mpx picture, 10% larger than
    // the default (350 ms); the main job has half a second in all.
    enc.set_deflate_compression(png::DeflateCompression::Level(1));
    enc.set_filter(png::Filter::Up);
    let mut wr = enc.write_header().map_err(io)?;
    wr.write_image_data(data).map_err(io)?;
    wr.finish().map_err(io)?;
    Ok(format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(out)
    ))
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
    let grey: Vec<u8> = cl.grey.iter().map(|g| g.unwrap_or(255)).collect();
    let mut images =
        vec![json!({"key": "terrain", "src": encode(pw, ph, png::ColorType::Grayscale, &grey)?})];
    let layer_image = |codes: &[u8], code: u8, key: &str| -> Result<Option<Value>> {
        if !codes.contains(&code) {
            return Ok(None);
        }
        let l = palette::layer(key);
        let a = (l.alpha * 255.0).round() as u8;
        let rgba: Vec<u8> = codes
            .iter()
            .flat_map(|&c| {
                if c == code {
                    [l.rgb[0], l.rgb[1], l.rgb[2], a]
                } else {
                    [0, 0, 0, 0]
                }
            })
            .collect();
        Ok(Some(
            json!({"key": key, "src": encode(pw, ph, png::ColorType::Rgba, &rgba)?}),
        ))
    };
    for (i, key) in REACH_KEYS.iter().enumerate() {
        images.extend(layer_image(&cl.reach, i as u8 + 1, key)?);
    }
    for (i, key) in OBSTACLE_KEYS.iter().enumerate() {
        images.extend(layer_image(&cl.obstacle, i as u8 + 1, key)?);
    }
    if let Some((t, holes)) = holes {
        let [ox, oy] = t.origin_m();
        let [cx, cy] = t.cell_m();
        let half = 0.5 / scale;
        let (w, h) = (holes.width() as i64, holes.height() as i64);
        let mut codes = vec![0u8; pw * ph];
        for j in 0..ph {
            for i in 0..pw {
                let m = view.metres(i, j);
                let c0 = ((m[0] - half - ox) / cx + 0.5).floor().max(0.0) as i64;
                let c1 = (((m[0] + half - ox) / cx + 0.5).floor() as i64).min(w - 1);
                let r0 = ((m[1] - half - oy) / cy + 0.5).floor().max(0.0) as i64;
                let r1 = (((m[1] + half - oy) / cy + 0.5).floor() as i64).min(h - 1);
                let hole =
                    (r0..=r1).any(|r| (c0..=c1).any(|c| holes.is_hole(c as usize, r as usize)));
                codes[j * pw + i] = u8::from(hole);
            }
        }
        images.extend(layer_image(&codes, 1, "tether_hole")?);
    }
    Ok(json!({
        "x0": x0, "y0": y0, "width_m": pw as f64 / scale, "height_m": ph as f64 / scale,
        "images": images,
    }))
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
fn data(input: &ReportInput<'_>, cells: Option<(&MapView, &Cells)>) -> Result<Value> {
    let ends = match (input.plan, input.infeasibility) {
        (Some(p), _) => (p.anchor, p.goal),
        (None, Some(i)) => (i.anchor, i.goal),
        (None, None) => {
            return Err(PlanError::InvalidParameter {
                name: "report",
                value: 0.0,
                reason: "needs a plan or an infeasibility",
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
        json!({
            "anchor": p.anchor, "goal": p.goal, "sleeve_rank": p.sleeve_rank,
            "descent": leg(&p.descent, dd), "ascent": leg(&p.ascent, da), "goal_at_m": r2(goal_at),
            "shp": p.shp.iter().map(|q| q.map(r2)).collect::<Vec<_>>(),
            "sleeve_border": sleeve_border(p),
            "intermediate_anchors": anchors,
            "descent_length_m": p.descent_length_m, "ascent_length_m": p.ascent_length_m,
            "max_tension_n": p.max_tension_n, "max_anchor_tension_n": p.max_anchor_tension_n,
            "tether_rating_n": p.tether_rating_n, "max_tether_length_m": p.max_tether_length_m,
            "warnings": p.warnings,
        })
    });
    let failing = input.infeasibility.map(|i| {
        json!({"summary": i.summary(), "anchor": i.anchor, "goal": i.goal,
               "verdicts": serde_json::to_value(&i.verdicts).unwrap_or(Value::Null)})
    });
    Ok(json!({
        "source": input.source,
        "palette": palette::palette_json(),
        "terrain": terrain,
        "plan": plan,
        "infeasible": failing,
        "panels": panels,
        "meta": input.meta,
    }))
}

/// The report as one HTML document.
pub fn plan_html(input: &ReportInput<'_>) -> Result<String> {
    plan_html_with(input, None)
}

/// [`plan_html`] with the map's rasters from a view and cells already made (the plan's
/// picture's).
pub(crate) fn plan_html_with(
    input: &ReportInput<'_>,
    cells: Option<(&MapView, &Cells)>,
) -> Result<String> {
    let data = data(input, cells)?;
    // `</` inside the JSON would end the script element early.
    let json = data.to_string().replace("</", "<\\/");
    let title = match input.plan {
        Some(p) => format!(
            "axel plan on {} — anchor ({:.0}, {:.0}) m → goal ({:.0}, {:.0}) m",
            input.source, p.anchor[0], p.anchor[1], p.goal[0], p.goal[1]
        ),
        None => format!("axel: no plan on {}", input.source),
    };
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
<title>{t}</title><style>{css}</style></head><body>\
<header><h1>{t}</h1><div id=\"facts\"></div></header>\
<main><div id=\"mapbox\"><canvas id=\"map\"></canvas><div id=\"hint\">drag to pan · wheel to zoom · double-click to reset</div></div>\
<aside><section><h2>Layers</h2><div id=\"layers\"></div></section>\
<section><h2>Waypoint</h2><div id=\"readout\">hover a waypoint on the map or the profile</div></section>\
<section id=\"failing\" hidden><h2>Failing sleeves</h2><div id=\"failures\"></div></section>\
<section><details><summary>Options and provenance</summary><div id=\"meta\"></div></details></section></aside></main>\
<section id=\"profilebox\"><h2>Profile <select id=\"panel\"></select></h2><canvas id=\"profile\"></canvas></section>\
<script id=\"axel-data\" type=\"application/json\">{json}</script><script>{js}</script></body></html>\n",
        t = escape(&title),
        css = VIEWER_CSS,
        js = VIEWER_JS,
    ))
}

/// The page's style.
const VIEWER_CSS: &str = r"
body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:0;color:#191919;background:#fff}
header{padding:8px 14px;border-bottom:1px solid #ccc}h1{font-size:18px;margin:0 0 4px}
h2{font-size:14px;margin:6px 0}#facts{font-size:13px}
main{display:flex;height:68vh;min-height:360px}#mapbox{flex:1;position:relative;border-right:1px solid #ccc}
#map{width:100%;height:100%;display:block;cursor:grab;background:#eee}
#hint{position:absolute;left:8px;bottom:6px;font-size:11px;background:#fffc;padding:2px 4px}
aside{width:330px;overflow:auto;padding:0 10px;font-size:13px}
#layers label{display:flex;align-items:center;gap:6px;margin:2px 0}
.sw{display:inline-block;width:22px;height:12px;border:1px solid #333}
#readout table,#meta table,#failures table{border-collapse:collapse;font-size:12px}
#failures td{overflow-wrap:anywhere}
td{padding:1px 6px 1px 0;vertical-align:top}td:first-child{color:#555}
#profilebox{padding:0 14px}#profile{width:100%;height:200px;display:block}
";

/// The viewer: reads the inlined JSON, draws the map and the profile on canvases.
pub const VIEWER_JS: &str = r#"
'use strict';
const D = JSON.parse(document.getElementById('axel-data').textContent);
const P = D.palette, L = P.layers, plan = D.plan;
const $ = (id) => document.getElementById(id);
const fmt = (v, d = 2) => (typeof v === 'number' ? v.toFixed(d) : String(v));
const wps = plan ? plan.descent.map((w) => Object.assign({ leg: 'descent' }, w))
  .concat(plan.ascent.map((w) => Object.assign({ leg: 'ascent' }, w))) : [];
const tens = plan ? plan.descent.map((w) => w.tension_n).filter((t) => typeof t === 'number') : [];
const tLo = Math.min(...tens), tHi = Math.max(...tens);
function ramp(t) {
  const s = P.ramp.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
  t = Math.max(0, Math.min(1, isFinite(t) ? t : 0)) * (s.length - 1);
  const i = Math.min(Math.floor(t), s.length - 2), u = t - i;
  return 'rgb(' + s[i].map((a, k) => Math.round(a + u * (s[i + 1][k] - a))).join(',') + ')';
}
// Layers: those with something to draw.
const on = {};
const layerList = [];
function addLayer(key, label) { if (!(key in on)) { on[key] = true; layerList.push([key, label || (L[key] ? L[key].label : key)]); } }
const imgs = {};
if (D.terrain) for (const im of D.terrain.images) {
  const e = new Image(); e.onload = () => draw(); e.src = im.src; imgs[im.key] = e; addLayer(im.key);
}
if (plan) {
  if (plan.sleeve_border.length) addLayer('sleeve_border');
  if (plan.shp.length) addLayer('shp');
  addLayer('descent'); addLayer('ascent'); addLayer('anchor', 'anchor a0 and goal');
  if (plan.intermediate_anchors.length) addLayer('intermediate');
}
if (D.infeasible) addLayer('failing', 'failing sleeves');
const lay = $('layers');
for (const [key, label] of layerList) {
  const c = key === 'descent' ? 'linear-gradient(90deg,' + P.ramp.join(',') + ')' : (L[key] ? L[key].color : P.corridors[0]);
  const row = document.createElement('label');
  row.innerHTML = '<input type="checkbox" checked data-layer="' + key + '"><span class="sw" style="background:' + c + '"></span>' + label;
  row.querySelector('input').addEventListener('change', (e) => { on[key] = e.target.checked; draw(); });
  lay.appendChild(row);
}
// Facts, options, provenance.
const facts = [];
if (plan) {
  facts.push('descent ' + fmt(plan.descent_length_m, 0) + ' m, ascent ' + fmt(plan.ascent_length_m, 0) + ' m');
  facts.push('max tension ' + fmt(plan.max_tension_n, 1) + ' N (rover), ' + fmt(plan.max_anchor_tension_n, 1) + ' N (anchor)');
  facts.push('rating ' + fmt(plan.tether_rating_n, 0) + ' N; longest tether ' + fmt(plan.max_tether_length_m, 0) + ' m; sleeve rank ' + plan.sleeve_rank);
} else if (D.infeasible) facts.push('no feasible round trip: ' + D.infeasible.summary);
$('facts').textContent = facts.join(' · ');
function table(obj) {
  const t = document.createElement('table');
  for (const [k, v] of Object.entries(obj || {})) {
    const tr = t.insertRow(); tr.insertCell().textContent = k;
    const c = tr.insertCell();
    if (v && typeof v === 'object' && !Array.isArray(v)) c.appendChild(table(v));
    else c.textContent = Array.isArray(v) ? JSON.stringify(v) : (Number.isInteger(v) ? String(v) : fmt(v, 3));
  }
  return t;
}
$('meta').appendChild(table(D.meta));
// Failing sleeves.
const failPts = [];
if (D.infeasible) {
  $('failing').hidden = false;
  const t = document.createElement('table');
  D.infeasible.verdicts.forEach((v, i) => {
    const tr = t.insertRow();
    tr.insertCell().innerHTML = '<span class="sw" style="background:' + P.corridors[i % P.corridors.length] + '"></span><br>rank ' + v.rank + '<br>' + fmt(v.shp_length_m, 1) + ' m';
    const f = Object.assign({}, v.failure);
    tr.insertCell().appendChild(table(f));
    (function walk(o) {
      if (Array.isArray(o) && o.length === 2 && o.every((x) => typeof x === 'number')) failPts.push([o, i]);
      else if (o && typeof o === 'object') Object.values(o).forEach(walk);
    })(v.failure);
    // Where it fails: the anchor its failure names (a_k, k >= 1), if any.
    const k = v.failure.anchor_index;
    if (typeof k === 'number' && k >= 1 && v.anchors[k - 1]) failPts.push([v.anchors[k - 1], i]);
  });
  $('failures').appendChild(t);
}
// The map: world metres (DEM frame, y down) to canvas pixels.
const map = $('map'), ctx = map.getContext('2d');
let view = null, hover = -1;
function bounds() {
  if (D.terrain) return [D.terrain.x0, D.terrain.y0, D.terrain.width_m, D.terrain.height_m];
  const pts = plan ? wps.map((w) => w.point) : [D.infeasible.anchor, D.infeasible.goal];
  const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
  return [Math.min(...xs) - 50, Math.min(...ys) - 50, Math.max(...xs) - Math.min(...xs) + 100, Math.max(...ys) - Math.min(...ys) + 100];
}
function reset() {
  const [x0, y0, w, h] = bounds();
  const k = Math.min(map.width / w, map.height / h);
  view = { k, tx: (map.width - w * k) / 2 - x0 * k, ty: (map.height - h * k) / 2 - y0 * k };
}
const S = (p) => [p[0] * view.k + view.tx, p[1] * view.k + view.ty];
function line(pts, color, width, dash) {
  if (pts.length < 2) return;
  ctx.beginPath(); ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []);
  pts.forEach((p, i) => { const q = S(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
  ctx.stroke(); ctx.setLineDash([]);
}
function diamond(p, r, fill) {
  const q = S(p); ctx.beginPath(); ctx.moveTo(q[0], q[1] - r); ctx.lineTo(q[0] + r, q[1]);
  ctx.lineTo(q[0], q[1] + r); ctx.lineTo(q[0] - r, q[1]); ctx.closePath();
  ctx.fillStyle = fill; ctx.fill(); ctx.strokeStyle = P.ink; ctx.lineWidth = 1.5; ctx.stroke();
}
function dot(p, r, fill) {
  const q = S(p); ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * Math.PI);
  ctx.fillStyle = fill; ctx.fill(); ctx.strokeStyle = P.ink; ctx.lineWidth = 1.5; ctx.stroke();
}
function draw() {
  const r = map.getBoundingClientRect();
  if (map.width !== Math.round(r.width) || map.height !== Math.round(r.height)) {
    map.width = Math.round(r.width); map.height = Math.round(r.height); if (view) reset();
  }
  if (!view) reset();
  ctx.setTransform(1, 0, 0, 1, 0, 0); ctx.fillStyle = '#eee'; ctx.fillRect(0, 0, map.width, map.height);
  if (D.terrain) {
    ctx.imageSmoothingEnabled = view.k * D.terrain.width_m / (imgs.terrain ? imgs.terrain.width || 1 : 1) < 2;
    const q = S([D.terrain.x0, D.terrain.y0]);
    for (const im of D.terrain.images) {
      const e = imgs[im.key];
      if (on[im.key] && e.complete && e.naturalWidth) ctx.drawImage(e, q[0], q[1], D.terrain.width_m * view.k, D.terrain.height_m * view.k);
    }
  }
  if (plan) {
    if (on.sleeve_border) for (const s of plan.sleeve_border) line(s, L.sleeve_border.color, 1.5);
    if (on.shp) line(plan.shp, L.shp.color, 1.5, L.shp.dash_px);
    if (on.descent) {
      line(plan.descent.map((w) => w.point), P.ink, L.descent.width_px + 2);
      for (let i = 0; i + 1 < plan.descent.length; i++) {
        const t = plan.descent[i].tension_n;
        line([plan.descent[i].point, plan.descent[i + 1].point], ramp((t - tLo) / ((tHi - tLo) || 1)), L.descent.width_px);
      }
    }
    if (on.ascent) line(plan.ascent.map((w) => w.point), L.ascent.color, L.ascent.width_px, L.ascent.dash_px);
    if (on.intermediate) plan.intermediate_anchors.forEach((a, j) => {
      dot(a.point, 5, L.intermediate.color);
      const q = S(a.point); ctx.fillStyle = P.ink; ctx.font = '13px sans-serif';
      ctx.fillText('a' + (j + 1) + ' ' + fmt(a.wrap_deg, 1) + '°', q[0] + 8, q[1] + 4 + 14 * (j % 2 ? 1 : 0));
    });
    if (on.anchor) { diamond(plan.anchor, 9, L.anchor.color); diamond(plan.goal, 9, L.goal.color); }
    if (hover >= 0) { const q = S(wps[hover].point); ctx.beginPath(); ctx.arc(q[0], q[1], 9, 0, 2 * Math.PI); ctx.strokeStyle = '#d00'; ctx.lineWidth = 3; ctx.stroke(); }
  }
  if (D.infeasible && on.failing) {
    D.infeasible.verdicts.forEach((v, i) => line([D.infeasible.anchor].concat(v.anchors, [D.infeasible.goal]), P.corridors[i % P.corridors.length], 3));
    for (const [p, i] of failPts) { const q = S(p); ctx.strokeStyle = P.corridors[i % P.corridors.length]; ctx.lineWidth = 3; ctx.beginPath(); ctx.moveTo(q[0] - 7, q[1] - 7); ctx.lineTo(q[0] + 7, q[1] + 7); ctx.moveTo(q[0] + 7, q[1] - 7); ctx.lineTo(q[0] - 7, q[1] + 7); ctx.stroke(); }
    diamond(D.infeasible.anchor, 9, L.anchor.color); diamond(D.infeasible.goal, 9, L.goal.color);
  }
  drawProfile();
}
let drag = null;
map.addEventListener('mousedown', (e) => { drag = [e.clientX, e.clientY]; map.style.cursor = 'grabbing'; });
window.addEventListener('mouseup', () => { drag = null; map.style.cursor = 'grab'; });
map.addEventListener('mousemove', (e) => {
  const r = map.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
  if (drag) { view.tx += e.clientX - drag[0]; view.ty += e.clientY - drag[1]; drag = [e.clientX, e.clientY]; draw(); return; }
  let best = -1, bd = 144;
  wps.forEach((w, i) => {
    if (!on[w.leg]) return;
    const q = S(w.point), d = (q[0] - x) ** 2 + (q[1] - y) ** 2;
    if (d < bd) { bd = d; best = i; }
  });
  setHover(best);
});
map.addEventListener('wheel', (e) => {
  e.preventDefault();
  const r = map.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
  const f = Math.exp(-e.deltaY * 0.0015);
  view.tx = x - (x - view.tx) * f; view.ty = y - (y - view.ty) * f; view.k *= f; draw();
}, { passive: false });
map.addEventListener('dblclick', () => { reset(); draw(); });
function value(w, fields) { for (const f of fields) if (typeof w[f] === 'number') return w[f]; return null; }
function setHover(i) {
  if (i === hover) return;
  hover = i;
  const ro = $('readout');
  if (i < 0) { ro.textContent = 'hover a waypoint on the map or the profile'; for (const k of Object.keys(ro.dataset)) delete ro.dataset[k]; draw(); return; }
  const w = wps[i];
  const rows = { leg: w.leg + ' waypoint ' + w.index, 'point (m)': fmt(w.point[0], 1) + ', ' + fmt(w.point[1], 1) };
  const named = { tension_n: 'tension at the rover (N)', anchor_tension_n: 'tension at the anchor (N)', tension_margin_n: 'margin to the rating (N)', tether_length_m: 'tether length (m)', slope_deg: 'slope (°)' };
  for (const [k, v] of Object.entries(w)) {
    if (typeof v === 'number' && k !== 'distance_m' && k !== 'index') rows[named[k] || k] = k.endsWith('_index') ? String(v) : fmt(v, 2);
  }
  rows['distance along the trip (m)'] = fmt(w.distance_m, 1);
  ro.innerHTML = ''; ro.appendChild(table(rows));
  ro.dataset.tension = String(w.tension_n); ro.dataset.leg = w.leg; ro.dataset.legIndex = String(w.index);
  draw();
}
// The profile.
const prof = $('profile'), pc = prof.getContext('2d');
const sel = $('panel');
const panels = D.panels.filter((p) => p.series.some((s) => wps.some((w) => value(w, s.fields) !== null)));
panels.forEach((p, i) => { const o = document.createElement('option'); o.value = i; o.textContent = p.name + ' (' + p.unit + ')'; sel.appendChild(o); });
sel.addEventListener('change', draw);
const X = (w) => w.distance_m;
let pgeom = null;
function drawProfile() {
  if (!plan || !panels.length) { $('profilebox').hidden = true; return; }
  const r = prof.getBoundingClientRect();
  prof.width = Math.round(r.width); prof.height = Math.round(r.height);
  const p = panels[+sel.value || 0];
  const xs = wps.map(X), xMax = Math.max(...xs) || 1;
  let lo = Infinity, hi = -Infinity;
  for (const s of p.series) for (const w of wps) { const v = value(w, s.fields); if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (hi - lo < 1e-6) { lo -= 0.5; hi += 0.5; }
  const l = 60, t = 10, W = prof.width - l - 20, H = prof.height - t - 30;
  pgeom = { l, W, xMax };
  const px = (x, v) => [l + W * x / xMax, t + H * (1 - (v - lo) / (hi - lo))];
  pc.fillStyle = '#fff'; pc.fillRect(0, 0, prof.width, prof.height);
  pc.strokeStyle = P.ink; pc.lineWidth = 1; pc.strokeRect(l, t, W, H);
  pc.fillStyle = P.ink; pc.font = '12px sans-serif';
  pc.fillText(fmt(hi, 1), 4, t + 10); pc.fillText(fmt(lo, 1), 4, t + H);
  pc.fillText('0', l, t + H + 14); pc.fillText(fmt(xMax, 0) + ' m along the round trip', l + W - 200, t + H + 14);
  const g = px(plan.goal_at_m, lo); pc.setLineDash([4, 3]); pc.beginPath(); pc.moveTo(g[0], t); pc.lineTo(g[0], t + H); pc.stroke(); pc.setLineDash([]);
  pc.fillText('goal: ascent →', g[0] + 4, t + 12);
  const colours = [L.profile_a.color, L.profile_b.color];
  p.series.forEach((s, k) => {
    pc.beginPath(); pc.strokeStyle = colours[k % 2]; pc.lineWidth = k ? 1.5 : 2.5; pc.setLineDash(k ? [6, 4] : []);
    let started = false;
    wps.forEach((w) => { const v = value(w, s.fields); if (v === null) { started = false; return; } const q = px(X(w), v); if (started) pc.lineTo(q[0], q[1]); else pc.moveTo(q[0], q[1]); started = true; });
    pc.stroke(); pc.setLineDash([]);
    pc.fillStyle = colours[k % 2]; pc.fillText(s.label, l + 8 + 160 * k, t + H - 6);
  });
  if (hover >= 0) { const q = px(X(wps[hover]), lo); pc.strokeStyle = '#d00'; pc.lineWidth = 2; pc.beginPath(); pc.moveTo(q[0], t); pc.lineTo(q[0], t + H); pc.stroke(); }
}
prof.addEventListener('mousemove', (e) => {
  if (!pgeom) return;
  const r = prof.getBoundingClientRect(), x = (e.clientX - r.left - pgeom.l) / pgeom.W * pgeom.xMax;
  let best = -1, bd = Infinity;
  wps.forEach((w, i) => { const d = Math.abs(X(w) - x); if (d < bd) { bd = d; best = i; } });
  setHover(best);
});
window.addEventListener('resize', draw);
// For tests and scripts: where waypoint i is on the screen, and the layers.
window.axelReport = {
  waypointCount: wps.length,
  screenOf(i) { const r = map.getBoundingClientRect(), q = S(wps[i].point); return [r.left + q[0], r.top + q[1]]; },
  layers: () => Object.assign({}, on),
};
draw();
"#;
