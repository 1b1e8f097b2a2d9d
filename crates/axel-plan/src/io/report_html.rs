//! The plan report, `plan.html` (and `replan.html`, `mission.html`): one self-contained page
//! (its script, style and data inlined; no request leaves the file) that any current browser
//! opens offline. Points are shown in [`super::shown_frame`]'s frame (a georeferenced DEM's
//! easting and northing with its CRS, else the DEM frame, named in the title and under the
//! map). A map with pan and zoom over the hillshade (scaled to the shown area), a scale bar
//! that follows the zoom (north too on a map), the cursor's coordinates, layers
//! to toggle (obstacles by class, the sleeve and the reach sets, the sleeve's border, the taut
//! tether, the descent coloured by tension, the ascent, the anchors; a replan's rover and new
//! obstacles; a mission's legs, retreats, targets and unvisited targets), a hover readout on the
//! waypoints (tension, margins, tether length, slope and whatever else a waypoint carries), the
//! profile along the round trip (or the tour) linked to the map (hover one, see the other), the
//! options and provenance, the plan's warnings above the map (a mission's with the visits that
//! gave them), and, for an infeasible case, each failing sleeve drawn with where
//! and why it fails. The data it reads is [`super::report_data`]'s.
//!
//! The viewer is a small hand-written canvas script ([`VIEWER_JS`], ~350 lines) rather than a
//! vendored map or chart library: the map is a plain metric frame with a handful of rasters and
//! polylines, which a canvas transform draws in a few lines, and the whole page stays one file
//! with nothing to keep up to date and no licence texts to carry.
//!
//! Entry points: [`plan_html`]. May touch: [`super::figure`] (escaping), [`super::report_data`]
//! (the data and its frame).

use super::chart::MapView;
use super::figure::escape;
use super::plan_png::Cells;
pub use super::report_data::ReportInput;
use super::report_data::data;
use crate::error::Result;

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
    // Points in the frame the map shows (a georeferenced DEM's map coordinates, as the user
    // typed them with --anchor-map), its name after them.
    let shown = input.shown_frame();
    let note = shown.unit_note();
    let title = match (input.mission, input.replan, input.plan) {
        (Some(m), _, _) => format!(
            "axel mission on {} — anchor {} {note}, {} of {} targets visited",
            input.source,
            shown.point(m.anchor),
            m.totals.visited,
            m.targets.len()
        ),
        (None, Some(r), _) => format!(
            "axel replan ({}) on {} — rover at {} → goal {} {note}",
            r.mode.as_str(),
            input.source,
            shown.point(r.at),
            shown.point(r.plan.goal)
        ),
        (None, None, Some(p)) => format!(
            "axel plan on {} — anchor {} → goal {} {note}",
            input.source,
            shown.point(p.anchor),
            shown.point(p.goal)
        ),
        (None, None, None) => format!("axel: no plan on {}", input.source),
    };
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
<title>{t}</title><style>{css}</style></head><body>\
<header><h1>{t}</h1><div id=\"facts\"></div><ul id=\"warnings\" hidden></ul></header>\
<main><div id=\"mapbox\"><canvas id=\"map\"></canvas><div id=\"hint\">drag to pan · wheel to zoom · double-click to reset</div><div id=\"cursor\"></div></div>\
<aside><section><h2>Layers</h2><div id=\"layers\"></div></section>\
<section><h2>Waypoint</h2><div id=\"readout\">hover a waypoint on the map or the profile</div></section>\
<section id=\"tour\" hidden><h2>Tour</h2><div id=\"tourfacts\"></div></section>\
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
#warnings{font-size:13px;margin:6px 0 0;padding:4px 8px 4px 24px;background:#fff4d6;border:1px solid #d9a400}
main{display:flex;height:68vh;min-height:360px}#mapbox{flex:1;position:relative;border-right:1px solid #ccc}
#map{width:100%;height:100%;display:block;cursor:grab;background:#eee}
#hint{position:absolute;left:8px;bottom:6px;font-size:11px;background:#fffc;padding:2px 4px}
#cursor{position:absolute;right:8px;bottom:6px;font-size:12px;background:#fffc;padding:2px 4px}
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
// Points are kept in the DEM frame (x across, y down the rows, metres) and shown in D.frame:
// the DEM's map coordinates (easting, northing) where it is georeferenced.
const F = D.frame;
const shown = (p) => [F.origin[0] + F.x_axis[0] * p[0] + F.y_axis[0] * p[1], F.origin[1] + F.x_axis[1] * p[0] + F.y_axis[1] * p[1]];
const at = (p, d = 1) => { const q = shown(p); return '(' + F.names[0] + ' ' + fmt(q[0], d) + ', ' + F.names[1] + ' ' + fmt(q[1], d) + ')'; };
const M = D.mission, R = D.replan;
const tag = (leg, ws) => ws.map((w) => Object.assign({ leg }, w));
const wps = plan ? tag('descent', plan.descent).concat(tag('ascent', plan.ascent))
  : M ? M.legs.flatMap((l) => tag(l.key, l.descent)).concat(tag('home', M.ascent)) : [];
const tens = plan ? plan.descent.map((w) => w.tension_n).filter((t) => typeof t === 'number') : [];
// Where the profile marks a turn: the goal (a plan), each target reached (a mission).
const marks = plan ? [[plan.goal_at_m, 'goal: ascent →']]
  : M ? M.legs.map((l) => [l.end_m, 'T' + l.target]) : [];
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
if (R) {
  if (R.new_obstacles.length) addLayer('new_obstacle');
  if (R.retreat_path.length) addLayer('retreat', 'retreat along the laid tether (' + fmt(R.retreat_length_m, 1) + ' m)');
  addLayer('rover', 'rover at --at (' + R.mode + ')');
}
if (M) {
  for (const l of M.legs) { addLayer(l.key, l.label); L[l.key] = { color: l.color }; }
  if (M.legs.some((l) => l.retreat_path.length)) addLayer('retreat');
  if (M.ascent.length) addLayer('home', 'ascent home (' + fmt(M.ascent_length_m, 0) + ' m)');
  addLayer('anchor', 'anchor a0');
  addLayer('target');
  if (M.unvisited.length) addLayer('unvisited');
}
if (D.infeasible) addLayer('failing', 'failing sleeves');
const lay = $('layers');
for (const [key, label] of layerList) {
  const c = key === 'descent' ? 'linear-gradient(90deg,' + P.ramp.join(',') + ')' : key === 'home' ? L.ascent.color : (L[key] ? L[key].color : P.corridors[0]);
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
  if (!plan.reach_in_plan) facts.push('reachable sets not drawn: plan.json does not carry them (the plan run\'s own plan.html does)');
  if (R) facts.unshift(R.mode === 'retreat' ? 'retreat from the rover ' + at(R.at) + ' to ' + at(R.retreat_to) + ', ' + fmt(R.retreat_length_m, 1) + ' m, then another corridor'
    : 'continue from the rover ' + at(R.at) + ' in the laid tether\'s class', R.new_obstacles.length + ' new obstacle(s)');
} else if (M) {
  const T = M.totals;
  facts.push(T.visited + ' of ' + M.targets.length + ' targets visited', fmt(T.length_m, 0) + ' m driven', fmt(T.time_s / 60, 1) + ' min',
    'peak tension ' + fmt(T.peak_tension_n, 1) + ' N (rover), ' + fmt(T.peak_anchor_tension_n, 1) + ' N (anchor)', 'longest tether ' + fmt(T.max_tether_length_m, 0) + ' of ' + fmt(M.tether_length_m, 0) + ' m');
} else if (D.infeasible) facts.push('no feasible round trip: ' + D.infeasible.summary);
$('facts').textContent = facts.join(' · ');
// The plan's warnings (a mission's: with the visits that gave them), above the map.
if (D.warnings.length) {
  const ul = $('warnings'); ul.hidden = false;
  for (const w of D.warnings) { const li = document.createElement('li'); li.textContent = 'warning: ' + w; ul.appendChild(li); }
}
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
// The tour: per visit its figures, then the targets not visited with their reasons.
if (M) {
  $('tour').hidden = false;
  const t = document.createElement('table'); t.id = 'visits';
  const head = t.insertRow(); ['', 'target', 'arrival tension (N)', 'margin to θ_max (°)', 'tether (m)', 'wraps', 'arrival (min)'].forEach((h) => { head.insertCell().textContent = h; });
  M.visits.forEach((v) => {
    const tr = t.insertRow();
    tr.insertCell().innerHTML = '<span class="sw" style="background:' + M.legs[v.visit - 1].color + '"></span> ' + v.visit;
    [M.target_labels[v.target].replace(/^target /, ''), fmt(v.arrival_tension_n, 1), fmt(v.margin_deg, 1), fmt(v.tether_length_m, 1), String(v.wraps), fmt(v.arrival_s / 60, 1)].forEach((x) => { tr.insertCell().textContent = x; });
  });
  $('tourfacts').appendChild(t);
  if (M.unvisited.length) {
    const u = document.createElement('table'); u.id = 'unvisited';
    M.unvisited.forEach((x) => { const tr = u.insertRow(); tr.insertCell().textContent = M.target_labels[x.target] + ' not visited'; tr.insertCell().textContent = x.message; });
    $('tourfacts').appendChild(u);
  }
}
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
  const pts = wps.length ? wps.map((w) => w.point).concat(M ? M.targets : []) : [D.infeasible.anchor, D.infeasible.goal];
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
  }
  if (R) {
    if (on.new_obstacle) for (const o of R.new_obstacles) {
      ctx.beginPath(); o.ring.forEach((p, i) => { const q = S(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
      ctx.closePath(); ctx.globalAlpha = L.new_obstacle.alpha; ctx.fillStyle = L.new_obstacle.color; ctx.fill();
      ctx.globalAlpha = 1; ctx.strokeStyle = P.ink; ctx.lineWidth = 1.5; ctx.stroke();
    }
    if (on.retreat) line(R.retreat_path, L.retreat.color, L.retreat.width_px, L.retreat.dash_px);
    if (on.rover) { dot(R.at, 8, L.rover.color); dot(R.at, 3, P.ink); if (R.retreat_to) diamond(R.retreat_to, 6, L.retreat.color); }
  }
  if (M) {
    M.legs.forEach((l) => {
      if (on.retreat) line(l.retreat_path, l.color, L.retreat.width_px, L.retreat.dash_px);
      if (on[l.key]) line(l.descent.map((w) => w.point), l.color, L.leg.width_px);
    });
    if (on.home) line(M.ascent.map((w) => w.point), L.ascent.color, L.ascent.width_px, L.ascent.dash_px);
    if (on.anchor) diamond(M.anchor, 9, L.anchor.color);
    if (on.target) M.visits.forEach((v) => {
      const q = S(v.point); ctx.beginPath(); ctx.arc(q[0], q[1], 11, 0, 2 * Math.PI);
      ctx.fillStyle = M.legs[v.visit - 1].color; ctx.fill(); ctx.strokeStyle = P.ink; ctx.lineWidth = 1.5; ctx.stroke();
      ctx.fillStyle = '#fff'; ctx.font = 'bold 13px sans-serif'; ctx.textAlign = 'center'; ctx.fillText(String(v.visit), q[0], q[1] + 5); ctx.textAlign = 'left';
    });
    if (on.unvisited) M.unvisited.forEach((u) => {
      const q = S(u.point); ctx.strokeStyle = L.unvisited.color; ctx.lineWidth = 3; ctx.beginPath();
      ctx.moveTo(q[0] - 8, q[1] - 8); ctx.lineTo(q[0] + 8, q[1] + 8); ctx.moveTo(q[0] + 8, q[1] - 8); ctx.lineTo(q[0] - 8, q[1] + 8); ctx.stroke();
      ctx.fillStyle = L.unvisited.color; ctx.font = '12px sans-serif'; ctx.fillText(M.target_labels[u.target] + ': ' + u.message.slice(0, 60), q[0] + 11, q[1] + 4);
    });
  }
  if (hover >= 0) { const q = S(wps[hover].point); ctx.beginPath(); ctx.arc(q[0], q[1], 9, 0, 2 * Math.PI); ctx.strokeStyle = '#d00'; ctx.lineWidth = 3; ctx.stroke(); }
  scaleBar();
  if (D.infeasible && on.failing) {
    D.infeasible.verdicts.forEach((v, i) => line([D.infeasible.anchor].concat(v.anchors, [D.infeasible.goal]), P.corridors[i % P.corridors.length], 3));
    for (const [p, i] of failPts) { const q = S(p); ctx.strokeStyle = P.corridors[i % P.corridors.length]; ctx.lineWidth = 3; ctx.beginPath(); ctx.moveTo(q[0] - 7, q[1] - 7); ctx.lineTo(q[0] + 7, q[1] + 7); ctx.moveTo(q[0] + 7, q[1] - 7); ctx.lineTo(q[0] - 7, q[1] + 7); ctx.stroke(); }
    diamond(D.infeasible.anchor, 9, L.anchor.color); diamond(D.infeasible.goal, 9, L.goal.color);
  }
  drawProfile();
}
// The scale bar (a round length near 120 px at the current zoom) and, on a map, north.
function scaleBar() {
  const want = 120 / view.k, e = Math.pow(10, Math.floor(Math.log10(want)));
  const len = [5, 2, 1].map((m) => m * e).find((v) => v <= want) || e;
  const w = len * view.k, x = 14, y = map.height - 34;
  ctx.fillStyle = '#fffc'; ctx.fillRect(x - 6, y - 18, w + 12, 28);
  ctx.fillStyle = P.ink; ctx.fillRect(x, y, w, 5); ctx.fillStyle = '#fff'; ctx.fillRect(x + w / 2, y + 1, w / 2 - 1, 3);
  ctx.strokeStyle = P.ink; ctx.lineWidth = 1; ctx.strokeRect(x, y, w, 5);
  ctx.fillStyle = P.ink; ctx.font = '12px sans-serif'; ctx.fillText((len >= 1000 ? fmt(len / 1000, len % 1000 ? 1 : 0) + ' km' : fmt(len, len < 1 ? 1 : 0) + ' m'), x, y - 5);
  if (!F.map) return;
  // North: the DEM-frame direction whose shown change is (0, +1).
  const det = F.x_axis[0] * F.y_axis[1] - F.y_axis[0] * F.x_axis[1];
  const n = [-F.y_axis[0] / det, F.x_axis[0] / det], nl = Math.hypot(n[0], n[1]) || 1;
  const cx = map.width - 30, cy = 40, u = [n[0] / nl * 18, n[1] / nl * 18];
  ctx.strokeStyle = P.ink; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(cx - u[0], cy - u[1]); ctx.lineTo(cx + u[0], cy + u[1]); ctx.stroke();
  ctx.beginPath(); ctx.arc(cx + u[0], cy + u[1], 3, 0, 2 * Math.PI); ctx.fillStyle = P.ink; ctx.fill();
  ctx.font = 'bold 13px sans-serif'; ctx.textAlign = 'center'; ctx.fillText('N', cx + u[0] * 1.6, cy + u[1] * 1.6 + 5); ctx.textAlign = 'left';
}
let drag = null;
map.addEventListener('mousedown', (e) => { drag = [e.clientX, e.clientY]; map.style.cursor = 'grabbing'; });
window.addEventListener('mouseup', () => { drag = null; map.style.cursor = 'grab'; });
map.addEventListener('mousemove', (e) => {
  const r = map.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
  if (drag) { view.tx += e.clientX - drag[0]; view.ty += e.clientY - drag[1]; drag = [e.clientX, e.clientY]; draw(); return; }
  const c = shown([(x - view.tx) / view.k, (y - view.ty) / view.k]);
  $('cursor').textContent = F.names[0] + ' ' + fmt(c[0], 1) + ', ' + F.names[1] + ' ' + fmt(c[1], 1) + ' m (' + F.what + ')';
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
  const q = shown(w.point);
  const rows = { leg: w.leg + ' waypoint ' + w.index };
  rows['point (' + F.names.join(', ') + ', m)'] = fmt(q[0], 1) + ', ' + fmt(q[1], 1);
  // The waypoint's fields by name, most asked first; any other number after them by its key.
  const named = [['tension_n', 'tension at the rover (N)'], ['anchor_tension_n', 'tension at the anchor a0 (N)'],
    ['tension_margin_n', 'margin to the rating (N)'], ['tether_length_m', 'tether from a0 (m, on the terrain)'],
    ['tether_angle_deg', 'tether angle θ off up-slope (°)'], ['theta_max_deg', 'largest controllable |θ| (°)'],
    ['margin_deg', 'margin to θ_max (°)'], ['tether_elevation_deg', 'tether off the ground (°)'],
    ['tether_turning_deg', 'tether turning at its wraps (°)'], ['anchor_index', 'most immediate anchor'],
    ['local_slope_deg', 'local slope (°)'], ['slope_deg', 'row plane slope (°, − falling down the rows)'],
    ['fall_line_deg', 'up-slope direction (° from up the rows)'], ['steer_bearing_in_plane_deg', 'heading off the tether (°)'],
    ['steer_bound_in_plane_deg', 'steerable up to (°)'], ['steer_margin_deg', 'steering margin (°)'], ['z_m', 'height (m)']];
  const label = Object.fromEntries(named);
  const keys = named.map((n) => n[0]).concat(Object.keys(w).filter((k) => !(k in label)));
  for (const k of keys) {
    const v = w[k];
    if (typeof v !== 'number' || k === 'distance_m' || k === 'index') continue;
    rows[label[k] || k] = k === 'anchor_index' ? 'a' + v : k.endsWith('_index') ? String(v) : fmt(v, 2);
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
  if (!wps.length || !panels.length) { $('profilebox').hidden = true; return; }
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
  pc.fillText('0', l, t + H + 14); pc.fillText(fmt(xMax, 0) + (M ? ' m along the tour' : ' m along the round trip'), l + W - 200, t + H + 14);
  for (const [at, label] of marks) {
    const g = px(at, lo); pc.setLineDash([4, 3]); pc.beginPath(); pc.moveTo(g[0], t); pc.lineTo(g[0], t + H); pc.stroke(); pc.setLineDash([]);
    pc.fillText(label, g[0] + 4, t + 12);
  }
  const colours = [L.profile_a.color, L.profile_b.color];
  p.series.forEach((s, k) => {
    pc.beginPath(); pc.strokeStyle = colours[k % 2]; pc.lineWidth = k ? 1.5 : 2.5; pc.setLineDash(k ? [6, 4] : []);
    let started = false, legOf = null;
    // A mission's legs are drawn apart (a retreat between them has no waypoints).
    wps.forEach((w) => { const v = value(w, s.fields); if (v === null || (M && w.leg !== legOf)) started = false; legOf = w.leg; if (v === null) return; const q = px(X(w), v); if (started) pc.lineTo(q[0], q[1]); else pc.moveTo(q[0], q[1]); started = true; });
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
