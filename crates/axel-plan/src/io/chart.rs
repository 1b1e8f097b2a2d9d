//! What every map figure shares: the view (metres in the DEM frame → pixels, y down the page),
//! the frame with ticks and labels in metres, a scale bar, the title, the legend (swatches,
//! line samples, markers, a colour bar), each entry recorded on the figure; and the hillshade
//! of a terrain over the shown area (its grey ramp stretched to that area's shades).
//!
//! Axes in map coordinates ([`MapView::axes_map`], [`AxisMap`]) label easting and northing
//! where the DEM is georeferenced; the left margin fits the widest tick label
//! ([`MapView::left_for_labels`]).
//!
//! Entry points (crate-internal): [`MapView`], [`AxisMap`], [`Legend`], [`hillshade`]. May touch:
//! [`super::figure`], [`super::palette`], [`crate::world`]'s `Terrain` (read only).

use super::figure::{Align, Figure, nice_step, tick_label};
use super::palette::{self, INK, Rgb};
use super::pixel_cells::PixelCells;
use super::rank_select::values_at_ranks;
use crate::world::Terrain;

/// Body text size, pixels.
pub(crate) const TEXT_PX: f64 = 15.0;
/// Small text (tables), pixels.
pub(crate) const SMALL_PX: f64 = 13.0;
/// Title size, pixels.
pub(crate) const TITLE_PX: f64 = 20.0;

/// Map coordinates for a figure's axes: DEM-frame metres to (easting, northing) metres,
/// the CRS's name, and whether the grid is rotated against the map.
pub(crate) struct AxisMap<'a> {
    pub to_map: &'a dyn Fn([f64; 2]) -> [f64; 2],
    pub crs: String,
    pub rotated: bool,
}

/// A plot area: pixel (left, top) shows metre (x0, y0); `scale` pixels per metre; `pw × ph`
/// pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MapView {
    pub left: f64,
    pub top: f64,
    pub x0: f64,
    pub y0: f64,
    pub scale: f64,
    pub pw: usize,
    pub ph: usize,
}

impl MapView {
    /// Pixel of a point in metres.
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.left + (p[0] - self.x0) * self.scale,
            self.top + (p[1] - self.y0) * self.scale,
        ]
    }

    /// Metres at the centre of plot pixel (i, j) (0-based in the plot area).
    pub fn metres(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.x0 + (i as f64 + 0.5) / self.scale,
            self.y0 + (j as f64 + 0.5) / self.scale,
        ]
    }

    /// The right and bottom edges, pixels.
    pub fn right(&self) -> f64 {
        self.left + self.pw as f64
    }

    pub fn bottom(&self) -> f64 {
        self.top + self.ph as f64
    }

    /// The frame, ticks and tick labels in metres, and the axis names.
    pub fn axes(&self, fig: &mut Figure, x_name: &str, y_name: &str) {
        fig.layer(None);
        let (l, t, r, b) = (self.left, self.top, self.right(), self.bottom());
        fig.stroke(vec![[l, t], [r, t], [r, b], [l, b], [l, t]], INK, 1.5, None);
        let span_x = self.pw as f64 / self.scale;
        let span_y = self.ph as f64 / self.scale;
        let sx = nice_step(span_x, (self.pw as f64 / 110.0).clamp(2.0, 10.0));
        let mut x = (self.x0 / sx).ceil() * sx;
        while x <= self.x0 + span_x + 1e-9 {
            let p = self.px([x, self.y0]);
            fig.stroke(vec![[p[0], b], [p[0], b + 6.0]], INK, 1.5, None);
            fig.text(
                [p[0], b + 8.0 + TEXT_PX],
                &tick_label(x, sx),
                TEXT_PX,
                INK,
                Align::Middle,
            );
            x += sx;
        }
        let sy = nice_step(span_y, (self.ph as f64 / 90.0).clamp(2.0, 12.0));
        let mut y = (self.y0 / sy).ceil() * sy;
        while y <= self.y0 + span_y + 1e-9 {
            let p = self.px([self.x0, y]);
            fig.stroke(vec![[l - 6.0, p[1]], [l, p[1]]], INK, 1.5, None);
            fig.text(
                [l - 9.0, p[1] + TEXT_PX * 0.35],
                &tick_label(y, sy),
                TEXT_PX,
                INK,
                Align::End,
            );
            y += sy;
        }
        fig.text(
            [0.5 * (l + r), b + 16.0 + 2.0 * TEXT_PX],
            x_name,
            TEXT_PX,
            INK,
            Align::Middle,
        );
        fig.text([8.0, t - 10.0], y_name, TEXT_PX, INK, Align::Start);
    }

    /// The y tick labels [`MapView::axes`] draws on the left edge.
    fn y_tick_labels(&self) -> Vec<String> {
        let span_y = self.ph as f64 / self.scale;
        let sy = nice_step(span_y, (self.ph as f64 / 90.0).clamp(2.0, 12.0));
        let mut y = (self.y0 / sy).ceil() * sy;
        let mut out = Vec::new();
        while y <= self.y0 + span_y + 1e-9 {
            out.push(tick_label(y, sy));
            y += sy;
        }
        out
    }

    /// The left margin, pixels, that holds the left edge's tick labels (DEM-frame ones, or
    /// the map's with `map`) beside the ticks, and at least `min_px`: a long label such as
    /// "-1261000" is not clipped at the page's edge.
    pub fn left_for_labels(&self, map: Option<&AxisMap<'_>>, min_px: f64) -> f64 {
        let labels = match map {
            Some(m) => {
                let [_, left] = self.map_ticks(m).1;
                left.into_iter().map(|(_, l)| l).collect()
            }
            None => self.y_tick_labels(),
        };
        let widest = labels
            .iter()
            .map(|l| Figure::text_width(l, TEXT_PX, false))
            .fold(0.0, f64::max);
        min_px.max((widest + 9.0 + 8.0).ceil())
    }

    /// The ticks of the map coordinates on the bottom edge and the left edge: (pixel along
    /// the edge, label) each; the bottom edge shows the map coordinate that varies more
    /// along it (easting on a north-up grid), the left edge the other one.
    fn map_ticks(&self, m: &AxisMap<'_>) -> ([usize; 2], [Vec<(f64, String)>; 2]) {
        let span = [self.pw as f64 / self.scale, self.ph as f64 / self.scale];
        let bottom_y = self.y0 + span[1];
        let b0 = (m.to_map)([self.x0, bottom_y]);
        let b1 = (m.to_map)([self.x0 + span[0], bottom_y]);
        let kb = usize::from((b1[1] - b0[1]).abs() > (b1[0] - b0[0]).abs());
        let kl = 1 - kb;
        let l0 = (m.to_map)([self.x0, self.y0]);
        let l1 = (m.to_map)([self.x0, bottom_y]);
        let ticks = |c0: f64, c1: f64, len_px: f64, n: f64| -> Vec<(f64, String)> {
            let range = (c1 - c0).abs();
            if range < 1e-12 {
                return Vec::new();
            }
            let step = nice_step(range, n);
            let (lo, hi) = (c0.min(c1), c0.max(c1));
            let mut v = (lo / step).ceil() * step;
            let mut out = Vec::new();
            while v <= hi + 1e-9 * range.max(1.0) {
                out.push(((v - c0) / (c1 - c0) * len_px, tick_label(v, step)));
                v += step;
            }
            out
        };
        let bottom = ticks(
            b0[kb],
            b1[kb],
            self.pw as f64,
            (self.pw as f64 / 130.0).clamp(2.0, 8.0),
        );
        let left = ticks(
            l0[kl],
            l1[kl],
            self.ph as f64,
            (self.ph as f64 / 90.0).clamp(2.0, 12.0),
        );
        ([kb, kl], [bottom, left])
    }

    /// The frame's axes in map coordinates where `map` is given (a georeferenced DEM), else
    /// in the DEM frame, named so.
    pub fn axes_shown(&self, fig: &mut Figure, map: Option<&AxisMap<'_>>) {
        match map {
            Some(m) => self.axes_map(fig, m),
            None => self.axes(
                fig,
                "x across the slope (m, DEM frame)",
                "y down the slope (m)",
            ),
        }
    }

    /// The frame with ticks and labels in map coordinates (`m`: DEM frame to map, and the
    /// CRS's name): along the bottom edge the coordinate that varies more along it, along
    /// the left edge the other; on a rotated grid (a strip) each tick marks where that
    /// coordinate takes the labelled value on the edge.
    pub fn axes_map(&self, fig: &mut Figure, m: &AxisMap<'_>) {
        self.axes_map_named(fig, m, true);
    }

    /// [`MapView::axes_map`], the left edge's coordinate named above the page's left margin
    /// only where `name_left` (a second frame beside the first leaves it to the first).
    pub fn axes_map_named(&self, fig: &mut Figure, m: &AxisMap<'_>, name_left: bool) {
        fig.layer(None);
        let (l, t, r, b) = (self.left, self.top, self.right(), self.bottom());
        fig.stroke(vec![[l, t], [r, t], [r, b], [l, b], [l, t]], INK, 1.5, None);
        let ([kb, kl], [bottom, left]) = self.map_ticks(m);
        for (px, label) in &bottom {
            let x = l + px;
            fig.stroke(vec![[x, b], [x, b + 6.0]], INK, 1.5, None);
            fig.text([x, b + 8.0 + TEXT_PX], label, TEXT_PX, INK, Align::Middle);
        }
        for (px, label) in &left {
            let y = t + px;
            fig.stroke(vec![[l - 6.0, y], [l, y]], INK, 1.5, None);
            fig.text(
                [l - 9.0, y + TEXT_PX * 0.35],
                label,
                TEXT_PX,
                INK,
                Align::End,
            );
        }
        let name = |k: usize| if k == 0 { "easting" } else { "northing" };
        let rotated = if m.rotated {
            " (the grid is rotated: ticks mark where the edge crosses it)"
        } else {
            ""
        };
        fig.text(
            [0.5 * (l + r), b + 16.0 + 2.0 * TEXT_PX],
            &format!("{} (m, {}){rotated}", name(kb), m.crs),
            TEXT_PX,
            INK,
            Align::Middle,
        );
        if name_left {
            fig.text(
                [8.0, t - 10.0],
                &format!("{} (m)", name(kl)),
                TEXT_PX,
                INK,
                Align::Start,
            );
        }
    }

    /// A scale bar (the longest 1, 2 or 5 × 10ⁿ metres that fits 240 px) with its top-left at
    /// (x, y); returns the pixel row below it.
    pub fn scale_bar(&self, fig: &mut Figure, x: f64, y: f64) -> f64 {
        fig.layer(None);
        let max_m = 240.0 / self.scale;
        let p = 10f64.powf(max_m.log10().floor());
        let len_m = [5.0, 2.0, 1.0]
            .into_iter()
            .map(|k| k * p)
            .find(|&l| l <= max_m)
            .unwrap_or(p);
        let len_px = len_m * self.scale;
        fig.text(
            [x, y + TEXT_PX],
            &format!("scale: {} m", tick_label(len_m, len_m)),
            TEXT_PX,
            INK,
            Align::Start,
        );
        let y = y + TEXT_PX + 6.0;
        let half = x + len_px / 2.0;
        fig.rect(x, y, half, y + 8.0, INK);
        fig.rect(half, y, x + len_px, y + 8.0, [170, 170, 170]);
        fig.stroke(
            vec![
                [x, y],
                [x + len_px, y],
                [x + len_px, y + 8.0],
                [x, y + 8.0],
                [x, y],
            ],
            INK,
            1.0,
            None,
        );
        y + 20.0
    }
}

/// A two-line title at the top-left: the first bold.
pub(crate) fn title(fig: &mut Figure, x: f64, first: &str, second: &str) {
    fig.layer(None);
    fig.set_title(&format!("{first} — {second}"));
    fig.text_bold([x, 8.0 + TITLE_PX], first, TITLE_PX, INK, Align::Start);
    fig.text(
        [x, 14.0 + TITLE_PX + TEXT_PX + 2.0],
        second,
        TEXT_PX,
        INK,
        Align::Start,
    );
}

/// A legend column growing down from (x, y); each entry is recorded on the figure.
pub(crate) struct Legend {
    pub x: f64,
    pub y: f64,
}

impl Legend {
    const ROW: f64 = 24.0;

    fn label(&self, fig: &mut Figure, text: &str) {
        fig.text(
            [self.x + 40.0, self.y + 12.0 + 0.35 * TEXT_PX],
            text,
            TEXT_PX,
            INK,
            Align::Start,
        );
    }

    /// A heading.
    pub fn heading(&mut self, fig: &mut Figure, text: &str) {
        fig.layer(None);
        fig.text_bold([self.x, self.y + TEXT_PX], text, TEXT_PX, INK, Align::Start);
        self.y += Self::ROW + 2.0;
    }

    /// An area swatch in `key`'s colour (at its opacity over mid grey, as drawn).
    pub fn area(&mut self, fig: &mut Figure, key: &'static str, text: Option<&str>) {
        let l = palette::layer(key);
        self.area_rgb(fig, key, l.rgb, l.alpha, text.unwrap_or(l.label));
    }

    /// An area swatch of `key` in a colour of its own (a sleeve of one rank).
    pub fn area_rgb(
        &mut self,
        fig: &mut Figure,
        key: &'static str,
        rgb: Rgb,
        alpha: f64,
        text: &str,
    ) {
        let l = palette::Layer {
            rgb,
            alpha,
            ..palette::layer(key)
        };
        fig.layer(None);
        fig.legend_names(key);
        let (x, y) = (self.x, self.y + 4.0);
        fig.rect(x, y, x + 30.0, y + 16.0, [160, 160, 160]);
        fig.fill(
            vec![[x, y], [x + 30.0, y], [x + 30.0, y + 16.0], [x, y + 16.0]],
            l.rgb,
            l.alpha,
        );
        fig.stroke(
            vec![
                [x, y],
                [x + 30.0, y],
                [x + 30.0, y + 16.0],
                [x, y + 16.0],
                [x, y],
            ],
            INK,
            0.8,
            None,
        );
        self.label(fig, text);
        self.y += Self::ROW;
    }

    /// A line sample in `key`'s style (or `rgb` where given).
    pub fn line(&mut self, fig: &mut Figure, key: &'static str, rgb: Option<Rgb>, text: &str) {
        let l = palette::layer(key);
        self.line_styled(
            fig,
            key,
            rgb.unwrap_or(l.rgb),
            l.width_px.min(8.0),
            l.dash_px,
            text,
        );
    }

    /// A line sample of `key` in the style given.
    pub fn line_styled(
        &mut self,
        fig: &mut Figure,
        key: &'static str,
        rgb: Rgb,
        width: f64,
        dash: Option<[f64; 2]>,
        text: &str,
    ) {
        fig.layer(None);
        fig.legend_names(key);
        let y = self.y + 12.0;
        fig.stroke(
            vec![[self.x + 2.0, y], [self.x + 30.0, y]],
            rgb,
            width,
            dash.map(|d| [d[0] * 0.6, d[1] * 0.6]),
        );
        self.label(fig, text);
        self.y += Self::ROW;
    }

    /// [`Legend::line_styled`] with `text` broken into lines that fit a column `width_px`
    /// wide (the swatch beside the first, the others under it at the label's indent).
    pub fn line_styled_wrapped(
        &mut self,
        fig: &mut Figure,
        key: &'static str,
        rgb: Rgb,
        width: f64,
        dash: Option<[f64; 2]>,
        text: &str,
        width_px: f64,
    ) {
        let lines = wrap_text(text, TEXT_PX, width_px - 40.0);
        let Some((first, rest)) = lines.split_first() else {
            return self.line_styled(fig, key, rgb, width, dash, text);
        };
        self.line_styled(fig, key, rgb, width, dash, first);
        for line in rest {
            self.y -= Self::ROW - 1.3 * TEXT_PX;
            self.label(fig, line);
            self.y += Self::ROW;
        }
    }

    /// A marker: diamond (anchor, goal) or circle.
    pub fn marker(&mut self, fig: &mut Figure, key: &'static str, diamond: bool, text: &str) {
        let l = palette::layer(key);
        fig.layer(None);
        fig.legend_names(key);
        let c = [self.x + 15.0, self.y + 12.0];
        if diamond {
            fig.diamond(c, 8.0, l.rgb, INK);
        } else {
            fig.circle(c, 5.5, l.rgb, INK);
        }
        self.label(fig, text);
        self.y += Self::ROW;
    }

    /// A horizontal colour bar of the value ramp from `lo` to `hi`, with its name.
    pub fn colour_bar(&mut self, fig: &mut Figure, lo: f64, hi: f64, name: &str) {
        fig.layer(None);
        let (x, w) = (self.x, 240.0);
        let y = self.y + 4.0;
        let n = 48;
        for i in 0..n {
            let c = palette::ramp(i as f64 / (n - 1) as f64);
            let x0 = x + w * i as f64 / n as f64;
            fig.rect(x0, y, x0 + w / n as f64 + 0.5, y + 12.0, c);
        }
        fig.stroke(
            vec![[x, y], [x + w, y], [x + w, y + 12.0], [x, y + 12.0], [x, y]],
            INK,
            0.8,
            None,
        );
        let ty = y + 14.0 + SMALL_PX;
        fig.text([x, ty], &format!("{lo:.1}"), SMALL_PX, INK, Align::Start);
        fig.text([x + w, ty], &format!("{hi:.1}"), SMALL_PX, INK, Align::End);
        fig.text([x + w / 2.0, ty], name, SMALL_PX, INK, Align::Middle);
        self.y += 44.0;
    }

    /// A plain line of text.
    pub fn note(&mut self, fig: &mut Figure, text: &str, size: f64) {
        fig.layer(None);
        fig.text([self.x, self.y + size], text, size, INK, Align::Start);
        self.y += size + 6.0;
    }

    /// A note broken between words into lines no wider than `width_px` (a word wider than
    /// that keeps a line of its own).
    pub fn wrapped_note(&mut self, fig: &mut Figure, text: &str, size: f64, width_px: f64) {
        for line in wrap_text(text, size, width_px) {
            self.note(fig, &line, size);
        }
    }

    /// Extra space.
    pub fn gap(&mut self, px: f64) {
        self.y += px;
    }
}

/// The hillshade of `terrain` over `view`'s plot area, one grey per plot pixel (row-major,
/// `pw × ph`, `None` off the DEM): Lambert shading of the surface, lit from the upper left
/// (up the slope) at 45°, its grey ramp stretched to the 1st–99th percentile of the shades
/// shown (so the shown area's relief uses the whole ramp). The surface itself, not its relief
/// above each row's plane: a slope break (a terrace, the crest) shows as a band, the wall's
/// steeper rows darker, and the obstacles' faces on it.
pub(crate) fn hillshade(terrain: &Terrain, view: &MapView, px: &PixelCells) -> Vec<Option<u8>> {
    use rayon::prelude::*;
    let t = terrain;
    let [cx, cy] = t.cell_m();
    let (w, h) = (t.width() as i64, t.height() as i64);
    let mut shade = vec![f64::NAN; view.pw * view.ph];
    shade
        .par_chunks_mut(view.pw)
        .enumerate()
        .for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let Some((c, r)) = px.cell(i, j) else {
                    continue;
                };
                let (c, r) = (c as i64, r as i64);
                let z = |dc: i64, dr: i64| {
                    t.cell_height(
                        (c + dc).clamp(0, w - 1) as usize,
                        (r + dr).clamp(0, h - 1) as usize,
                    )
                };
                let gx = (z(1, 0) - z(-1, 0)) / (2.0 * cx);
                let gy = (z(0, 1) - z(0, -1)) / (2.0 * cy);
                let len = (gx * gx + gy * gy + 1.0).sqrt();
                let s = (0.5 * gx + 0.5 * gy + std::f64::consts::FRAC_1_SQRT_2) / len;
                *out = if s.is_finite() { s } else { 0.5 };
            }
        });
    // The 1st and 99th percentiles of the shown shades.
    let percentiles = |n: usize| [0.01, 0.99].map(|f| ((n - 1) as f64 * f) as usize);
    let Some([lo, hi]) = values_at_ranks(&shade, percentiles) else {
        return vec![None; shade.len()];
    };
    let span = (hi - lo).max(1e-6);
    let [g0, g1] = palette::HILLSHADE;
    shade
        .par_iter()
        .map(|&s| {
            (!s.is_nan()).then(|| {
                let u = ((s - lo) / span).clamp(0.0, 1.0);
                (f64::from(g0) + u * f64::from(g1 - g0)).round() as u8
            })
        })
        .collect()
}

/// `dst` blended towards `c` by `a`.
pub(crate) fn blend(dst: &mut [u8], c: Rgb, a: f64) {
    for (d, &s) in dst.iter_mut().zip(&c) {
        *d = (f64::from(*d) * (1.0 - a) + f64::from(s) * a).round() as u8;
    }
}

/// `text` broken at spaces into lines at most `width` pixels wide at `size`.
pub(crate) fn wrap_text(text: &str, size: f64, width: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_owned()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && Figure::text_width(&candidate, size, false) > width {
            lines.push(std::mem::replace(&mut line, word.to_owned()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall of 25° with a terrace of 50° across rows 50–69 and a 1 m block on the 25°
    /// part: both show in the hillshade. The terrace is the kind of slope break that makes a
    /// goal below it unreachable; shading only the relief above each row's plane (as before)
    /// gave its rows the 25° rows' grey, and the break could not be seen.
    #[test]
    fn a_terrace_and_a_block_both_show_in_the_hillshade() {
        use crate::planner::{PlanParams, Planner};
        let (w, h) = (60usize, 120usize);
        let (t25, t50) = (25f64.to_radians().tan(), 50f64.to_radians().tan());
        let mut z_row = vec![0.0f64; h];
        for r in 1..h {
            let t = if (50..70).contains(&r) { t50 } else { t25 };
            z_row[r] = z_row[r - 1] - t;
        }
        let block = |c: usize, r: usize| (28..32).contains(&c) && (20..24).contains(&r);
        let heights = (0..w * h)
            .map(|i| (z_row[i / w] + if block(i % w, i / w) { 1.0 } else { 0.0 }) as f32)
            .collect();
        let dem = axel_terrain::Dem::new(w, h, 1.0, 1.0, heights).unwrap();
        let planner = Planner::new(&dem, PlanParams::default()).unwrap();
        let view = MapView {
            left: 0.0,
            top: 0.0,
            x0: -0.5,
            y0: -0.5,
            scale: 1.0,
            pw: w,
            ph: h,
        };
        let px = PixelCells::new(planner.terrain(), &view);
        let grey = hillshade(planner.terrain(), &view, &px);
        let at = |c: usize, r: usize| f64::from(grey[r * w + c].unwrap());
        let mean = |rows: std::ops::Range<usize>| {
            let n = rows.len() * 20;
            rows.flat_map(|r| (5..25).map(move |c| (c, r)))
                .map(|(c, r)| at(c, r))
                .sum::<f64>()
                / n as f64
        };
        let ramp = f64::from(palette::HILLSHADE[1] - palette::HILLSHADE[0]);
        let (slope, terrace) = (mean(80..110), mean(55..65));
        assert!(
            slope - terrace > 0.25 * ramp,
            "the 50° terrace ({terrace:.0}) must read darker than the 25° wall ({slope:.0}), lit from up the slope"
        );
        // The block's lit (up-slope) and shaded (down-slope) faces against the wall around.
        let around = mean(10..18);
        let faces = [at(30, 19), at(30, 20), at(30, 23), at(30, 24)];
        let spread = faces.iter().map(|g| (g - around).abs()).fold(0.0, f64::max);
        assert!(
            spread > 0.25 * ramp,
            "the block's faces {faces:?} against {around:.0}"
        );
    }

    /// A view whose left edge shows y near 1.26e10 m (11- and 12-character labels, wider
    /// than the figures' fixed 90 px margin minus the tick's 9 px): the margin grows to hold
    /// the widest label whole, in DEM-frame and in map axes alike.
    #[test]
    fn the_left_margin_holds_the_widest_tick_label() {
        let view = MapView {
            left: 90.0,
            top: 90.0,
            x0: 0.0,
            y0: 12_600_000_000.0,
            scale: 1.0,
            pw: 300,
            ph: 1000,
        };
        let north_up = |p: [f64; 2]| [p[0], -p[1]];
        let m = AxisMap {
            to_map: &north_up,
            crs: "EPSG:3031".to_owned(),
            rotated: false,
        };
        for map in [None, Some(&m)] {
            let labels: Vec<String> = match map {
                Some(m) => view.map_ticks(m).1[1].iter().map(|t| t.1.clone()).collect(),
                None => view.y_tick_labels(),
            };
            assert!(labels.len() >= 3, "{labels:?}");
            let widest = labels
                .iter()
                .map(|l| Figure::text_width(l, TEXT_PX, false))
                .fold(0.0, f64::max);
            assert!(
                widest > 90.0 - 9.0,
                "the case needs a label wider than the margin: {widest} px for {labels:?}"
            );
            let left = view.left_for_labels(map, 90.0);
            // Labels end 9 px left of the frame: each starts inside the page.
            assert!(
                left - 9.0 - widest >= 0.0,
                "{left} px for {widest} px labels"
            );
        }
    }
}
