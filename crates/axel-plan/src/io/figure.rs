//! A figure as a list of drawing operations in pixel coordinates, rendered two ways from the
//! same list: PNG (tiny-skia's anti-aliased paths, strokes and dashes; text from DejaVu Sans's
//! TrueType outlines through ab_glyph) and SVG (the same shapes and text as elements, the one
//! raster inlined as a PNG). Each operation belongs to a layer (a [`super::palette`] key, or
//! none for frames and text); the legend's entries are recorded beside them, so a test can ask
//! whether every layer drawn is named in the legend.
//!
//! Why tiny-skia + ab_glyph and not plotters: both are pure Rust, need no system library
//! (plotters' bitmap text wants fontconfig/FreeType on Linux), are well kept, and give the
//! same shapes to a PNG and an SVG without a second drawing path; the axes, legends and scale
//! bars a chart library would add are a few functions here.
//!
//! Entry point (crate-internal): [`Figure`]. May touch: tiny-skia, ab_glyph, dejavu (the font
//! bytes), png, base64, [`crate::error`].

use std::fmt::Write as _;
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use base64::Engine as _;
use tiny_skia::{
    FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform,
};

use super::palette::{Rgb, hex};
use crate::error::{PlanError, Result};

/// Horizontal placement of text relative to its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Align {
    Start,
    Middle,
    End,
}

/// One drawing operation, in pixels (y down).
#[derive(Debug, Clone)]
enum Shape {
    /// An opaque RGB raster with its top-left corner at (x, y).
    Raster {
        x: f64,
        y: f64,
        w: usize,
        h: usize,
        rgb: Vec<u8>,
    },
    /// A filled polygon (or several rings, even-odd).
    Fill {
        rings: Vec<Vec<[f64; 2]>>,
        rgb: Rgb,
        alpha: f64,
    },
    /// An open polyline.
    Stroke {
        pts: Vec<[f64; 2]>,
        rgb: Rgb,
        width: f64,
        dash: Option<[f64; 2]>,
    },
    /// A circle, filled, with an outline.
    Circle {
        c: [f64; 2],
        r: f64,
        fill: Rgb,
        outline: Rgb,
    },
    /// Text with its baseline at y.
    Text {
        at: [f64; 2],
        s: String,
        size: f64,
        rgb: Rgb,
        align: Align,
        bold: bool,
    },
}

#[derive(Debug, Clone)]
struct Op {
    layer: Option<&'static str>,
    shape: Shape,
}

/// A figure being drawn: its size, operations and legend.
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    pub w: usize,
    pub h: usize,
    bg: Rgb,
    ops: Vec<Op>,
    layer: Option<&'static str>,
    legend: Vec<&'static str>,
    /// Layers drawn inside a raster (no operation of their own).
    marked: Vec<&'static str>,
    title: String,
}

fn regular() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    F.get_or_init(|| FontRef::try_from_slice(dejavu::sans::regular()).expect("DejaVu Sans parses"))
}

fn bold() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    F.get_or_init(|| FontRef::try_from_slice(dejavu::sans::bold()).expect("DejaVu Sans parses"))
}

impl Figure {
    /// An empty `w × h` figure on `bg`.
    pub fn new(w: usize, h: usize, bg: Rgb) -> Self {
        Self {
            w,
            h,
            bg,
            ops: Vec::new(),
            layer: None,
            legend: Vec::new(),
            marked: Vec::new(),
            title: String::new(),
        }
    }

    /// The operations that follow belong to `layer` (`None`: frame, text, legend swatches).
    pub fn layer(&mut self, layer: Option<&'static str>) {
        self.layer = layer;
    }

    /// Records that the legend names `key`.
    pub fn legend_names(&mut self, key: &'static str) {
        if !self.legend.contains(&key) {
            self.legend.push(key);
        }
    }

    /// Records that `key` is drawn inside a raster (its pixels, no operation of its own).
    pub fn mark_drawn(&mut self, key: &'static str) {
        if !self.marked.contains(&key) {
            self.marked.push(key);
        }
    }

    /// The layers with at least one operation or pixel, in first-drawn order.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn layers_drawn(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        for l in self
            .ops
            .iter()
            .filter_map(|op| op.layer)
            .chain(self.marked.iter().copied())
        {
            if !out.contains(&l) {
                out.push(l);
            }
        }
        out
    }

    /// The layers the legend names.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn legend(&self) -> &[&'static str] {
        &self.legend
    }

    /// The title (also drawn as text by the caller).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn title(&self) -> &str {
        &self.title
    }

    /// Sets the title text (kept for the SVG's `<title>` and tests).
    pub fn set_title(&mut self, s: &str) {
        s.clone_into(&mut self.title);
    }

    fn push(&mut self, shape: Shape) {
        self.ops.push(Op {
            layer: self.layer,
            shape,
        });
    }

    /// An opaque RGB raster (3 bytes a pixel) at (x, y).
    pub fn raster(&mut self, x: f64, y: f64, w: usize, h: usize, rgb: Vec<u8>) {
        debug_assert_eq!(rgb.len(), 3 * w * h);
        self.push(Shape::Raster { x, y, w, h, rgb });
    }

    /// A filled polygon.
    pub fn fill(&mut self, ring: Vec<[f64; 2]>, rgb: Rgb, alpha: f64) {
        if ring.len() >= 3 {
            self.push(Shape::Fill {
                rings: vec![ring],
                rgb,
                alpha,
            });
        }
    }

    /// Several polygons filled as one shape (even-odd), e.g. a sleeve's triangles.
    pub fn fill_many(&mut self, rings: Vec<Vec<[f64; 2]>>, rgb: Rgb, alpha: f64) {
        if !rings.is_empty() {
            self.push(Shape::Fill { rings, rgb, alpha });
        }
    }

    /// A filled rectangle.
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, rgb: Rgb) {
        self.fill(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]], rgb, 1.0);
    }

    /// A polyline `width` pixels wide, solid or dashed.
    pub fn stroke(&mut self, pts: Vec<[f64; 2]>, rgb: Rgb, width: f64, dash: Option<[f64; 2]>) {
        if pts.len() >= 2 {
            self.push(Shape::Stroke {
                pts,
                rgb,
                width,
                dash,
            });
        }
    }

    /// A circle marker.
    pub fn circle(&mut self, c: [f64; 2], r: f64, fill: Rgb, outline: Rgb) {
        self.push(Shape::Circle {
            c,
            r,
            fill,
            outline,
        });
    }

    /// A diamond marker of half-diagonal `r`, with an outline.
    pub fn diamond(&mut self, c: [f64; 2], r: f64, fill: Rgb, outline: Rgb) {
        let ring = |r: f64| {
            vec![
                [c[0], c[1] - r],
                [c[0] + r, c[1]],
                [c[0], c[1] + r],
                [c[0] - r, c[1]],
            ]
        };
        self.fill(ring(r + 1.5), outline, 1.0);
        self.fill(ring(r), fill, 1.0);
    }

    /// Text `size` pixels high (the em), its baseline at `at`.
    pub fn text(&mut self, at: [f64; 2], s: &str, size: f64, rgb: Rgb, align: Align) {
        self.push(Shape::Text {
            at,
            s: s.to_owned(),
            size,
            rgb,
            align,
            bold: false,
        });
    }

    /// Bold text.
    pub fn text_bold(&mut self, at: [f64; 2], s: &str, size: f64, rgb: Rgb, align: Align) {
        self.push(Shape::Text {
            at,
            s: s.to_owned(),
            size,
            rgb,
            align,
            bold: true,
        });
    }

    /// The width of `s` in pixels at `size`.
    pub fn text_width(s: &str, size: f64, bold_face: bool) -> f64 {
        let font = if bold_face { bold() } else { regular() };
        let scaled = font.as_scaled(PxScale::from(size as f32));
        let mut w = 0.0f32;
        let mut prev = None;
        for ch in s.chars() {
            let id = scaled.glyph_id(ch);
            if let Some(p) = prev {
                w += scaled.kern(p, id);
            }
            w += scaled.h_advance(id);
            prev = Some(id);
        }
        f64::from(w)
    }

    /// The figure as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>> {
        let mut pm =
            Pixmap::new(self.w as u32, self.h as u32).ok_or(PlanError::InvalidParameter {
                name: "figure size",
                value: (self.w * self.h) as f64,
                reason: "must be non-empty",
            })?;
        pm.fill(tiny_skia::Color::from_rgba8(
            self.bg[0], self.bg[1], self.bg[2], 255,
        ));
        for op in &self.ops {
            draw(&mut pm, &op.shape);
        }
        encode_png(self.w, self.h, &rgb_of(pm.data()))
    }

    /// The figure as an SVG document; operations of one layer are grouped in
    /// `<g class="layer" id="layer-KEY">`.
    pub fn svg(&self) -> Result<String> {
        let mut s = String::with_capacity(64 * self.ops.len() + 1024);
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Verdana, sans-serif"><title>{t}</title><rect width="{w}" height="{h}" fill="{bg}"/>"#,
            w = self.w,
            h = self.h,
            t = escape(&self.title),
            bg = hex(self.bg)
        );
        let mut open: Option<Option<&str>> = None;
        for op in &self.ops {
            if open != Some(op.layer) {
                if open.is_some_and(|l| l.is_some()) {
                    s.push_str("</g>");
                }
                if let Some(l) = op.layer {
                    let _ = write!(s, r#"<g class="layer" id="layer-{l}">"#);
                }
                open = Some(op.layer);
            }
            svg_shape(&mut s, &op.shape)?;
        }
        if open.is_some_and(|l| l.is_some()) {
            s.push_str("</g>");
        }
        s.push_str("</svg>\n");
        Ok(s)
    }
}

fn paint(rgb: Rgb, alpha: f64) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(
        rgb[0],
        rgb[1],
        rgb[2],
        (alpha.clamp(0.0, 1.0) * 255.0).round() as u8,
    );
    p.anti_alias = true;
    p
}

fn polyline(pts: &[[f64; 2]], close: bool) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    pb.move_to(pts[0][0] as f32, pts[0][1] as f32);
    for p in &pts[1..] {
        pb.line_to(p[0] as f32, p[1] as f32);
    }
    if close {
        pb.close();
    }
    pb.finish()
}

/// Premultiplied RGBA pixels (all opaque: the figure's background is) as RGB.
fn rgb_of(rgba: &[u8]) -> Vec<u8> {
    let mut rgb = vec![0u8; rgba.len() / 4 * 3];
    for (out, p) in rgb.chunks_exact_mut(3).zip(rgba.chunks_exact(4)) {
        out.copy_from_slice(&p[..3]);
    }
    rgb
}

/// Copies the opaque RGB raster `rgb` (w × h) into `pm` with its top-left pixel at `at`,
/// clipped to the pixmap: what drawing it with source-over at a whole-pixel offset gives,
/// without the raster pipeline (an opaque source replaces what is under it). A raster whose
/// bytes are not w × h pixels is not drawn (as tiny-skia refuses to make a pixmap of it).
fn blit_opaque(pm: &mut Pixmap, at: [i64; 2], w: usize, h: usize, rgb: &[u8]) {
    if rgb.len() != 3 * w * h {
        return;
    }
    let (pw, ph) = (i64::from(pm.width()), i64::from(pm.height()));
    let (x0, x1) = (at[0].max(0), (at[0] + w as i64).min(pw));
    let (y0, y1) = (at[1].max(0), (at[1] + h as i64).min(ph));
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    let data = pm.data_mut();
    for y in y0..y1 {
        let src_row = (y - at[1]) as usize * w;
        let src =
            &rgb[3 * (src_row + (x0 - at[0]) as usize)..3 * (src_row + (x1 - at[0]) as usize)];
        let dst = &mut data[4 * (y * pw + x0) as usize..4 * (y * pw + x1) as usize];
        for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(3)) {
            d.copy_from_slice(&[s[0], s[1], s[2], 255]);
        }
    }
}

fn draw(pm: &mut Pixmap, shape: &Shape) {
    let id = Transform::identity();
    match shape {
        Shape::Raster { x, y, w, h, rgb } => {
            blit_opaque(pm, [x.round() as i64, y.round() as i64], *w, *h, rgb);
        }
        Shape::Fill { rings, rgb, alpha } => {
            let mut pb = PathBuilder::new();
            for r in rings {
                pb.move_to(r[0][0] as f32, r[0][1] as f32);
                for p in &r[1..] {
                    pb.line_to(p[0] as f32, p[1] as f32);
                }
                pb.close();
            }
            if let Some(path) = pb.finish() {
                let fr = if rings.len() > 1 {
                    FillRule::Winding
                } else {
                    FillRule::EvenOdd
                };
                pm.fill_path(&path, &paint(*rgb, *alpha), fr, id, None);
            }
        }
        Shape::Stroke {
            pts,
            rgb,
            width,
            dash,
        } => {
            if let Some(path) = polyline(pts, false) {
                let stroke = Stroke {
                    width: *width as f32,
                    line_cap: if dash.is_some() {
                        LineCap::Butt
                    } else {
                        LineCap::Round
                    },
                    line_join: LineJoin::Round,
                    dash: dash.and_then(|d| StrokeDash::new(vec![d[0] as f32, d[1] as f32], 0.0)),
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &paint(*rgb, 1.0), &stroke, id, None);
            }
        }
        Shape::Circle {
            c,
            r,
            fill,
            outline,
        } => {
            if let Some(path) = PathBuilder::from_circle(c[0] as f32, c[1] as f32, *r as f32) {
                pm.fill_path(&path, &paint(*fill, 1.0), FillRule::Winding, id, None);
                let stroke = Stroke {
                    width: 1.5,
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &paint(*outline, 1.0), &stroke, id, None);
            }
        }
        Shape::Text {
            at,
            s,
            size,
            rgb,
            align,
            bold: b,
        } => draw_text(pm, *at, s, *size, *rgb, *align, *b),
    }
}

fn draw_text(pm: &mut Pixmap, at: [f64; 2], s: &str, size: f64, rgb: Rgb, align: Align, b: bool) {
    let font = if b { bold() } else { regular() };
    let scaled = font.as_scaled(PxScale::from(size as f32));
    let width = Figure::text_width(s, size, b);
    let mut x = match align {
        Align::Start => at[0],
        Align::Middle => at[0] - width / 2.0,
        Align::End => at[0] - width,
    } as f32;
    let y = at[1] as f32;
    let (pw, ph) = (pm.width() as i64, pm.height() as i64);
    let data = pm.data_mut();
    let mut prev = None;
    for ch in s.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = prev {
            x += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scaled.scale(), ab_glyph::point(x, y));
        x += scaled.h_advance(id);
        prev = Some(id);
        let Some(og) = font.outline_glyph(glyph) else {
            continue;
        };
        let bb = og.px_bounds();
        og.draw(|gx, gy, cov| {
            let (px, py) = (bb.min.x as i64 + gx as i64, bb.min.y as i64 + gy as i64);
            if px < 0 || py < 0 || px >= pw || py >= ph {
                return;
            }
            let i = 4 * (py * pw + px) as usize;
            let a = cov.clamp(0.0, 1.0);
            for k in 0..3 {
                let d = f32::from(data[i + k]);
                data[i + k] = (d + a * (f32::from(rgb[k]) - d)).round() as u8;
            }
        });
    }
}

/// An 8-bit RGB raster as PNG bytes (the Up filter).
fn encode_png(w: usize, h: usize, rgb: &[u8]) -> Result<Vec<u8>> {
    encode_png_with(w, h, rgb, |enc| {
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_filter(png::Filter::Up);
    })
}

/// `data` as PNG bytes, its rows as `set_up` declares them (colour type, depth, filter,
/// palette), at zlib level 1: 40 ms for the main job's 2 Mpx picture, 10% larger than the
/// default (350 ms); the main job has half a second in all.
pub(crate) fn encode_png_with(
    w: usize,
    h: usize,
    data: &[u8],
    set_up: impl FnOnce(&mut png::Encoder<'_, &mut Vec<u8>>),
) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let io = |e: png::EncodingError| PlanError::Io {
        path: "<png>".into(),
        source: std::io::Error::other(e),
    };
    let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
    set_up(&mut enc);
    enc.set_deflate_compression(png::DeflateCompression::Level(1));
    let mut wr = enc.write_header().map_err(io)?;
    wr.write_image_data(data).map_err(io)?;
    wr.finish().map_err(io)?;
    Ok(out)
}

/// PNG bytes as a `data:image/png;base64,` URI.
pub(crate) fn data_uri(png: &[u8]) -> String {
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(png)
    )
}

/// An RGB raster as a `data:image/png;base64,` URI.
pub(crate) fn png_data_uri(w: usize, h: usize, rgb: &[u8]) -> Result<String> {
    Ok(data_uri(&encode_png(w, h, rgb)?))
}

/// Text escaped for XML/HTML.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn pts_attr(pts: &[[f64; 2]]) -> String {
    let mut s = String::with_capacity(pts.len() * 14);
    for p in pts {
        let _ = write!(s, "{:.1},{:.1} ", p[0], p[1]);
    }
    s.pop();
    s
}

fn svg_shape(s: &mut String, shape: &Shape) -> Result<()> {
    match shape {
        Shape::Raster { x, y, w, h, rgb } => {
            let _ = write!(
                s,
                r#"<image x="{x:.1}" y="{y:.1}" width="{w}" height="{h}" image-rendering="pixelated" href="{}"/>"#,
                png_data_uri(*w, *h, rgb)?
            );
        }
        Shape::Fill { rings, rgb, alpha } => {
            let mut d = String::new();
            for r in rings {
                d.push('M');
                d.push_str(&pts_attr(r).replace(' ', "L"));
                d.push('Z');
            }
            let _ = write!(
                s,
                r#"<path d="{d}" fill="{}" fill-opacity="{alpha:.2}"/>"#,
                hex(*rgb)
            );
        }
        Shape::Stroke {
            pts,
            rgb,
            width,
            dash,
        } => {
            let dash = dash.map_or_else(String::new, |d| {
                format!(r#" stroke-dasharray="{} {}""#, d[0], d[1])
            });
            let cap = if dash.is_empty() { "round" } else { "butt" };
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width:.1}" stroke-linecap="{cap}" stroke-linejoin="round"{dash}/>"#,
                pts_attr(pts),
                hex(*rgb)
            );
        }
        Shape::Circle {
            c,
            r,
            fill,
            outline,
        } => {
            let _ = write!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{r:.1}" fill="{}" stroke="{}" stroke-width="1.5"/>"#,
                c[0],
                c[1],
                hex(*fill),
                hex(*outline)
            );
        }
        Shape::Text {
            at,
            s: text,
            size,
            rgb,
            align,
            bold: b,
        } => {
            let anchor = match align {
                Align::Start => "start",
                Align::Middle => "middle",
                Align::End => "end",
            };
            let weight = if *b { r#" font-weight="bold""# } else { "" };
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="{size:.1}" fill="{}" text-anchor="{anchor}"{weight}>{}</text>"#,
                at[0],
                at[1],
                hex(*rgb),
                escape(text)
            );
        }
    }
    Ok(())
}

/// A "nice" tick step (1, 2, 2.5 or 5 × 10ⁿ) giving about `n` ticks over `span`.
pub(crate) fn nice_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(f64::MIN_POSITIVE);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|k| k * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// A tick label without needless decimals.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    // Snap to the step (no "-0", no 999.9999) before printing.
    let v = (v / step).round() * step + 0.0;
    if step >= 1.0 {
        format!("{v:.0}")
    } else {
        let d = (-step.log10().floor()) as usize;
        format!("{v:.d$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The raster drawn as tiny-skia draws a pixmap (source-over, nearest, whole-pixel offset):
    /// the oracle for [`blit_opaque`].
    fn drawn_by_tiny_skia(pm: &mut Pixmap, at: [i64; 2], w: usize, h: usize, rgb: &[u8]) {
        let data: Vec<u8> = rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let size = tiny_skia::IntSize::from_wh(w as u32, h as u32).expect("a non-empty raster");
        let src = Pixmap::from_vec(data, size).expect("RGBA of that size");
        pm.draw_pixmap(
            at[0] as i32,
            at[1] as i32,
            src.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }

    proptest! {
        /// Over a background with a stroke already drawn, a raster of random pixels placed at
        /// any whole-pixel offset inside the pixmap (reaching past its right or bottom edge, or
        /// wholly past them) gives the pixels tiny-skia's draw gives. (At a negative offset
        /// tiny-skia repeats the raster's last column one pixel further; see the next test.)
        #[test]
        fn an_opaque_raster_is_copied_as_tiny_skia_draws_it(
            (w, h) in (1usize..40, 1usize..30),
            at in (0i64..60, 0i64..50),
            seed in any::<u64>(),
        ) {
            let rgb: Vec<u8> = (0..3 * w * h)
                .map(|i| (seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add((i as u64).wrapping_mul(1_442_695_040_888_963_407)) >> 56) as u8)
                .collect();
            let start = || {
                let mut pm = Pixmap::new(37, 23).expect("a pixmap");
                pm.fill(tiny_skia::Color::from_rgba8(250, 248, 240, 255));
                draw(&mut pm, &Shape::Stroke {
                    pts: vec![[1.0, 1.0], [30.0, 20.0]],
                    rgb: [10, 20, 30],
                    width: 2.5,
                    dash: None,
                });
                pm
            };
            let (mut ours, mut theirs) = (start(), start());
            blit_opaque(&mut ours, [at.0, at.1], w, h, &rgb);
            drawn_by_tiny_skia(&mut theirs, [at.0, at.1], w, h, &rgb);
            prop_assert_eq!(ours.data(), theirs.data());
        }
    }

    /// A raster reaching past the left and top edges is cropped: its pixels land one column
    /// and one row up-left of where they would at (0, 0), and nothing is drawn beyond it.
    #[test]
    fn a_raster_past_the_top_left_corner_is_cropped() {
        let rgb: Vec<u8> = (0..18u8).map(|i| 10 * i).collect(); // 3 × 2 pixels
        let mut pm = Pixmap::new(4, 2).expect("a pixmap");
        pm.fill(tiny_skia::Color::from_rgba8(1, 2, 3, 255));
        blit_opaque(&mut pm, [-1, -1], 3, 2, &rgb);
        let bg = [1, 2, 3, 255];
        let mut want = vec![[120, 130, 140, 255], [150, 160, 170, 255], bg, bg];
        want.extend([bg; 4]);
        assert_eq!(pm.data(), want.concat().as_slice());
    }

    #[test]
    fn a_raster_of_the_wrong_length_is_not_drawn() {
        let mut pm = Pixmap::new(3, 2).expect("a pixmap");
        pm.fill(tiny_skia::Color::from_rgba8(1, 2, 3, 255));
        let before = pm.data().to_vec();
        blit_opaque(&mut pm, [0, 0], 2, 2, &[9; 11]);
        assert_eq!(pm.data(), before.as_slice());
    }

    #[test]
    fn rgb_of_drops_the_alpha_of_each_pixel() {
        assert_eq!(
            rgb_of(&[1, 2, 3, 255, 4, 5, 6, 255]),
            vec![1, 2, 3, 4, 5, 6]
        );
    }
}
