//! What every map figure shares: the view (metres in the DEM frame → pixels, y down the page),
//! the frame with ticks and labels in metres, a scale bar, the title, the legend (swatches,
//! line samples, markers, a colour bar), each entry recorded on the figure; and the hillshade
//! of a terrain over the shown area (its grey ramp stretched to that area's shades).
//!
//! Entry points (crate-internal): [`MapView`], [`Legend`], [`hillshade`]. May touch:
//! [`super::figure`], [`super::palette`], [`crate::world`]'s `Terrain` (read only).

use super::figure::{Align, Figure, nice_step, tick_label};
use super::palette::{self, INK, Rgb};
use crate::world::Terrain;

/// Body text size, pixels.
pub(crate) const TEXT_PX: f64 = 15.0;
/// Small text (tables), pixels.
pub(crate) const SMALL_PX: f64 = 13.0;
/// Title size, pixels.
pub(crate) const TITLE_PX: f64 = 20.0;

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

    /// Extra space.
    pub fn gap(&mut self, px: f64) {
        self.y += px;
    }
}

/// The hillshade of `terrain` over `view`'s plot area, one grey per plot pixel (row-major,
/// `pw × ph`, `None` off the DEM): Lambert shading of the relief above each row's plane, lit
/// from the upper left at 45°, its grey ramp stretched to the 1st–99th percentile of the
/// shades shown (so the shown area's relief uses the whole ramp).
pub(crate) fn hillshade(terrain: &Terrain, view: &MapView) -> Vec<Option<u8>> {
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
                let Some((c, r)) = t.cell_of(view.metres(i, j)) else {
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
                let gy = (z(0, 1) - z(0, -1)) / (2.0 * cy) - t.slope_rad(r as usize).tan();
                let len = (gx * gx + gy * gy + 1.0).sqrt();
                let s = (0.5 * gx + 0.5 * gy + std::f64::consts::FRAC_1_SQRT_2) / len;
                *out = if s.is_finite() { s } else { 0.5 };
            }
        });
    let mut sorted: Vec<f64> = shade.iter().copied().filter(|s| !s.is_nan()).collect();
    if sorted.is_empty() {
        return vec![None; shade.len()];
    }
    let mut q = |f: f64| {
        let k = ((sorted.len() - 1) as f64 * f) as usize;
        *sorted.select_nth_unstable_by(k, f64::total_cmp).1
    };
    let (lo, hi) = (q(0.01), q(0.99));
    let span = (hi - lo).max(1e-6);
    let [g0, g1] = palette::HILLSHADE;
    shade
        .iter()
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
