//! A mission's picture: the ground (rover obstacles dark), each leg's descent in its own
//! colour (a retreat dashed in it), the ascent home black dashed, the anchor, the targets
//! numbered in visit order, the unvisited ones as red crosses with their reasons, the wraps.
//! Small and on its own (the canvas helpers only), so that another drawing back end can take
//! it over.
//!
//! Entry point: [`mission_png`]. May touch: `super::canvas`, the planner's terrain (read
//! only), the mission (read only).

use super::canvas::{Canvas, Rgb};
use crate::error::{PlanError, Result};
use crate::mission::Mission;
use crate::planner::Planner;

/// Leg colours, in visit order (cycled).
const PALETTE: [Rgb; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [148, 103, 189],
    [23, 190, 207],
    [188, 189, 34],
    [227, 119, 194],
    [140, 86, 75],
];

/// The PNG of `mission` planned by `planner`, its longer side `px` pixels (≥ 200).
pub fn mission_png(planner: &Planner, mission: &Mission, px: usize) -> Result<Vec<u8>> {
    if px < 200 {
        return Err(PlanError::InvalidParameter {
            name: "px",
            value: px as f64,
            reason: "must be at least 200",
        });
    }
    // The extent: the anchor, the targets and every path, with a margin.
    let mut pts: Vec<[f64; 2]> = vec![mission.anchor];
    pts.extend(&mission.targets);
    for l in &mission.legs {
        pts.extend(l.plan.descent.iter().map(|w| w.point));
        pts.extend(&l.retreat_path);
    }
    pts.extend(mission.ascent.iter().map(|w| w.point));
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in &pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let margin = 0.08 * (x1 - x0).max(y1 - y0).max(20.0);
    let (x0, y0, x1, y1) = (x0 - margin, y0 - margin, x1 + margin, y1 + margin);
    let scale = (px as f64 - 40.0) / (x1 - x0).max(y1 - y0);
    // At least wide enough for the heading.
    let (x0, x1) = {
        let need = (480.0 / scale - (x1 - x0)).max(0.0);
        (x0 - 0.5 * need, x1 + 0.5 * need)
    };
    let (w, h) = (
        ((x1 - x0) * scale + 40.0).ceil() as usize,
        ((y1 - y0) * scale + 90.0).ceil() as usize,
    );
    let mut c = Canvas::new(w, h, [250, 250, 245], (20.0, 70.0, x0, y0, scale));
    let t = planner.terrain();
    for y in 70..h {
        for x in 0..w {
            let p = c.metres(x, y);
            match t.cell_of(p) {
                Some((col, row)) if t.blocked(col, row) => c.set(x as i64, y as i64, [90, 90, 90]),
                Some(_) => {}
                None => c.set(x as i64, y as i64, [215, 215, 215]),
            }
        }
    }
    let poly = |c: &mut Canvas, pts: &[[f64; 2]], col: Rgb, thick: i64, dash: usize| {
        for s in pts.windows(2) {
            c.line(s[0], s[1], col, thick, dash);
        }
    };
    let asc: Vec<[f64; 2]> = mission.ascent.iter().map(|w| w.point).collect();
    poly(&mut c, &asc, [0, 0, 0], 2, 6);
    for (k, l) in mission.legs.iter().enumerate() {
        let col = PALETTE[k % PALETTE.len()];
        poly(&mut c, &l.retreat_path, col, 3, 4);
        let d: Vec<[f64; 2]> = l.plan.descent.iter().map(|w| w.point).collect();
        poly(&mut c, &d, col, 3, 0);
    }
    for wr in &mission.totals.wraps {
        c.dot(wr.point, 3, [255, 215, 0]);
    }
    c.diamond(mission.anchor, 7, [220, 30, 30]);
    for v in &mission.visits {
        let col = PALETTE[(v.visit - 1) % PALETTE.len()];
        c.dot(v.point, 6, col);
        let q = c.px(v.point);
        c.text(
            q[0] as i64 + 9,
            q[1] as i64 - 8,
            &v.visit.to_string(),
            [0, 0, 0],
            2,
        );
    }
    for u in &mission.unvisited {
        let q = c.px(u.point);
        let (qx, qy) = (q[0], q[1]);
        c.line_px(
            [qx - 7.0, qy - 7.0],
            [qx + 7.0, qy + 7.0],
            [200, 0, 0],
            3,
            0,
        );
        c.line_px(
            [qx - 7.0, qy + 7.0],
            [qx + 7.0, qy - 7.0],
            [200, 0, 0],
            3,
            0,
        );
        // The reason in lines that fit the picture (8 px a character), beside the cross.
        let chars: Vec<char> = u.message.chars().collect();
        let per_line = (w.saturating_sub(30) / 8).clamp(10, 60);
        let longest = chars.len().min(per_line) as i64;
        let x0 = (qx as i64 + 10).min(w as i64 - 10 - 8 * longest).max(10);
        for (i, line) in chars.chunks(per_line).take(3).enumerate() {
            let line: String = line.iter().collect();
            c.text(x0, qy as i64 + 10 + 10 * i as i64, &line, [200, 0, 0], 1);
        }
    }
    c.text(
        20,
        8,
        &format!(
            "mission: {} of {} targets",
            mission.totals.visited,
            mission.targets.len()
        ),
        [0, 0, 0],
        2,
    );
    let figures = format!(
        "{:.0} m, {:.2} h, peak tension {:.0} N (anchor {:.0} N), {} wraps",
        mission.totals.length_m,
        mission.totals.time_s / 3600.0,
        mission.totals.peak_tension_n,
        mission.totals.peak_anchor_tension_n,
        mission.totals.wraps.len()
    );
    c.text(20, 30, &figures, [0, 0, 0], 1);
    c.text(
        20,
        44,
        "legs in visit order (retreats dashed)",
        [60, 60, 60],
        1,
    );
    c.text(
        20,
        56,
        "ascent black dashed, X: not visited",
        [60, 60, 60],
        1,
    );
    c.png()
}
