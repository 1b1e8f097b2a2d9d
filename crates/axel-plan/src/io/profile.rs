//! The plan's profile (in the manner of the thesis's Figs. 5.5 and 5.6): its per-waypoint
//! values against the distance along the round trip (the descent from the anchor, then the
//! ascent from the goal), one panel per quantity — tension at the rover and at the anchor, the
//! margins (to the tether's rating; to θ_max where the plan carries it), the slope, the tether's
//! length. The values are read from each waypoint's JSON by field name ([`PANELS`]), so a field
//! a later plan adds is drawn by adding its name here; a panel none of whose fields the plan
//! has is left out.
//!
//! Entry points: [`PANELS`], [`profile_png`], [`profile_svg`], [`leg_series`] (what
//! `plan.html` plots too). May touch: [`super::figure`], [`super::chart`], [`super::palette`],
//! serde_json.

use serde_json::Value;

use super::chart::{self, SMALL_PX, TEXT_PX};
use super::figure::{Align, Figure, nice_step, tick_label};
use super::palette::{self, INK, Rgb};
use crate::error::Result;
use crate::model::{Plan, Waypoint};

/// One panel: its name, unit, and the waypoint fields it plots (field, legend label). The
/// first field found on a waypoint among alternatives separated by `|` is used.
pub struct Panel {
    pub name: &'static str,
    pub unit: &'static str,
    pub series: &'static [(&'static str, &'static str)],
}

/// The panels, top to bottom.
pub const PANELS: &[Panel] = &[
    Panel {
        name: "tension",
        unit: "N",
        series: &[
            ("tension_n", "at the rover"),
            ("anchor_tension_n", "at the anchor"),
        ],
    },
    Panel {
        name: "margin to θ_max",
        unit: "°",
        series: &[("margin_deg", "controllability margin")],
    },
    Panel {
        name: "tension margin to the rating",
        unit: "N",
        series: &[("tension_margin_n", "rating − tension")],
    },
    Panel {
        name: "slope",
        unit: "°",
        series: &[
            ("local_slope_deg", "local slope"),
            ("slope_deg", "row slope (signed)"),
        ],
    },
    Panel {
        name: "tether length",
        unit: "m",
        series: &[("tether_length_m", "paid out")],
    },
];

/// One series along the round trip: distance (m) and value, `None` where the waypoint lacks it.
pub type Series = Vec<(f64, Option<f64>)>;

/// The distance along the round trip of every waypoint (descent, then ascent), and where the
/// ascent starts, metres.
pub fn distances(plan: &Plan) -> (Vec<f64>, f64) {
    let mut d = Vec::with_capacity(plan.descent.len() + plan.ascent.len());
    let mut s = 0.0;
    let mut prev: Option<[f64; 2]> = None;
    let mut goal_at = 0.0;
    for (k, w) in plan.descent.iter().chain(&plan.ascent).enumerate() {
        if k == plan.descent.len() {
            goal_at = s;
            prev = None;
        }
        if let Some(p) = prev {
            s += (w.point[0] - p[0]).hypot(w.point[1] - p[1]);
        }
        d.push(s);
        prev = Some(w.point);
    }
    if plan.ascent.is_empty() {
        goal_at = s;
    }
    (d, goal_at)
}

fn value(w: &Value, field: &str) -> Option<f64> {
    field
        .split('|')
        .find_map(|f| w.get(f).and_then(Value::as_f64))
}

/// The waypoints as JSON (every field the plan's `Waypoint` has).
fn waypoint_json(plan: &Plan) -> Vec<Value> {
    plan.descent
        .iter()
        .chain(&plan.ascent)
        .map(|w: &Waypoint| serde_json::to_value(w).unwrap_or(Value::Null))
        .collect()
}

/// For each panel that the plan has data for: its index in [`PANELS`] and one series per field.
pub fn leg_series(plan: &Plan) -> Vec<(usize, Vec<Series>)> {
    let (d, _) = distances(plan);
    let wps = waypoint_json(plan);
    PANELS
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let series: Vec<Series> = p
                .series
                .iter()
                .map(|(f, _)| d.iter().zip(&wps).map(|(&x, w)| (x, value(w, f))).collect())
                .collect();
            series
                .iter()
                .any(|s| s.iter().any(|v| v.1.is_some()))
                .then_some((i, series))
        })
        .collect()
}

const SERIES_COLOURS: [Rgb; 2] = [[213, 94, 0], [0, 114, 178]];

fn profile_figure(plan: &Plan, source: &str) -> Figure {
    let panels = leg_series(plan);
    let (_, goal_at) = distances(plan);
    let (left, right, top, panel_h, gap) = (90.0, 40.0, 80.0, 150.0, 60.0);
    let w = 1100.0;
    let h = top + panels.len() as f64 * (panel_h + gap) + 10.0;
    let mut fig = Figure::new(w as usize, h as usize, palette::BACKGROUND);
    chart::title(
        &mut fig,
        12.0,
        &format!("axel plan profile on {source}"),
        &format!(
            "anchor ({:.0}, {:.0}) m → goal ({:.0}, {:.0}) m · descent {:.0} m, then ascent {:.0} m",
            plan.anchor[0],
            plan.anchor[1],
            plan.goal[0],
            plan.goal[1],
            plan.descent_length_m,
            plan.ascent_length_m
        ),
    );
    let x_max = plan_total(plan).max(1.0);
    let pw = w - left - right;
    for (n, (i, series)) in panels.iter().enumerate() {
        let panel = &PANELS[*i];
        let y0 = top + n as f64 * (panel_h + gap);
        let vals = series.iter().flatten().filter_map(|v| v.1);
        let (mut lo, mut hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if hi - lo < 1e-6 {
            lo -= 0.5;
            hi += 0.5;
        }
        let pad = 0.06 * (hi - lo);
        let (lo, hi) = (lo - pad, hi + pad);
        let px = |x: f64, v: f64| {
            [
                left + pw * x / x_max,
                y0 + panel_h * (1.0 - (v - lo) / (hi - lo)),
            ]
        };
        fig.layer(None);
        fig.stroke(
            vec![
                [left, y0],
                [left + pw, y0],
                [left + pw, y0 + panel_h],
                [left, y0 + panel_h],
                [left, y0],
            ],
            INK,
            1.2,
            None,
        );
        let sy = nice_step(hi - lo, 4.0);
        let mut v = (lo / sy).ceil() * sy;
        while v <= hi {
            let p = px(0.0, v);
            fig.stroke(vec![[left - 5.0, p[1]], [left, p[1]]], INK, 1.2, None);
            fig.stroke(
                vec![[left, p[1]], [left + pw, p[1]]],
                [225, 225, 225],
                0.8,
                None,
            );
            fig.text(
                [left - 8.0, p[1] + 4.0],
                &tick_label(v, sy),
                SMALL_PX,
                INK,
                Align::End,
            );
            v += sy;
        }
        let sx = nice_step(x_max, 10.0);
        let mut x = 0.0;
        while x <= x_max + 1e-9 {
            let p = px(x, lo);
            fig.stroke(vec![[p[0], p[1]], [p[0], p[1] + 5.0]], INK, 1.2, None);
            fig.text(
                [p[0], p[1] + 6.0 + SMALL_PX],
                &tick_label(x, sx),
                SMALL_PX,
                INK,
                Align::Middle,
            );
            x += sx;
        }
        // Where the ascent begins.
        let g = px(goal_at, lo);
        fig.stroke(
            vec![[g[0], y0], [g[0], y0 + panel_h]],
            INK,
            1.0,
            Some([4.0, 3.0]),
        );
        fig.text(
            [g[0] + 4.0, y0 + 14.0],
            "goal: ascent →",
            SMALL_PX,
            INK,
            Align::Start,
        );
        fig.text_bold(
            [left, y0 - 8.0],
            &format!("{} ({})", panel.name, panel.unit),
            TEXT_PX,
            INK,
            Align::Start,
        );
        let mut lx = left + pw;
        // The first series solid beneath, the second dashed over it (equal values both seen).
        // The series the plan has; the first of them solid, the next dashed.
        let shown = series
            .iter()
            .enumerate()
            .filter(|(_, s)| s.iter().any(|v| v.1.is_some()));
        for (n, (k, s)) in shown.enumerate() {
            let c = SERIES_COLOURS[n % 2];
            let label = panel.series[k].1;
            fig.layer(Some(if n == 0 { "profile_a" } else { "profile_b" }));
            let (width, dash) = if n == 0 {
                (2.5, None)
            } else {
                (1.5, Some([6.0, 4.0]))
            };
            let mut run = Vec::new();
            for &(x, v) in s {
                match v {
                    Some(v) => run.push(px(x, v)),
                    None => fig.stroke(std::mem::take(&mut run), c, width, dash),
                }
            }
            fig.stroke(run, c, width, dash);
            fig.layer(None);
            fig.legend_names(if n == 0 { "profile_a" } else { "profile_b" });
            let tw = Figure::text_width(label, SMALL_PX, false);
            fig.text([lx, y0 - 8.0], label, SMALL_PX, INK, Align::End);
            fig.stroke(
                vec![[lx - tw - 30.0, y0 - 12.0], [lx - tw - 6.0, y0 - 12.0]],
                c,
                width + 0.5,
                dash,
            );
            lx -= tw + 44.0;
        }
    }
    fig.layer(None);
    fig.text(
        [left + pw / 2.0, h - 14.0],
        "distance along the round trip (m): descent from the anchor, then ascent from the goal",
        TEXT_PX,
        INK,
        Align::Middle,
    );
    fig
}

fn plan_total(plan: &Plan) -> f64 {
    distances(plan).0.last().copied().unwrap_or(0.0)
}

/// The profile as PNG bytes; `source` names the DEM in the title.
pub fn profile_png(plan: &Plan, source: &str) -> Result<Vec<u8>> {
    profile_figure(plan, source).png()
}

/// The profile as SVG.
pub fn profile_svg(plan: &Plan, source: &str) -> Result<String> {
    profile_figure(plan, source).svg()
}
