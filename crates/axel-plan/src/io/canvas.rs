//! A small RGB raster for the planner's pictures: a metres → pixels mapping, filled triangles
//! and rectangles, alpha blending, thick lines, markers, 8×8 bitmap text (font8x8) and PNG
//! encoding.
//!
//! Entry point (crate-internal): [`Canvas`]. May touch: png, font8x8, [`crate::error`].

use crate::error::{PlanError, Result};

/// An RGB colour.
pub(crate) type Rgb = [u8; 3];

/// A raster with a plot area mapping metres (DEM frame, y down the page) to pixels.
pub(crate) struct Canvas {
    pub w: usize,
    pub h: usize,
    /// Pixel of metre (x0, y0): the plot area's top-left corner.
    pub left: f64,
    pub top: f64,
    pub x0: f64,
    pub y0: f64,
    /// Pixels per metre.
    pub scale: f64,
    pub rgb: Vec<u8>,
}

impl Canvas {
    /// A `w × h` canvas filled with `bg`, its plot area at pixel (`left`, `top`) for metre
    /// (`x0`, `y0`), `scale` pixels per metre.
    pub fn new(w: usize, h: usize, bg: Rgb, plot: (f64, f64, f64, f64, f64)) -> Self {
        let (left, top, x0, y0, scale) = plot;
        Self {
            w,
            h,
            left,
            top,
            x0,
            y0,
            scale,
            rgb: bg.repeat(w * h),
        }
    }

    /// Pixel coordinates of a point in metres.
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.left + (p[0] - self.x0) * self.scale,
            self.top + (p[1] - self.y0) * self.scale,
        ]
    }

    /// The point in metres at the centre of pixel (x, y).
    pub fn metres(&self, x: usize, y: usize) -> [f64; 2] {
        [
            self.x0 + (x as f64 + 0.5 - self.left) / self.scale,
            self.y0 + (y as f64 + 0.5 - self.top) / self.scale,
        ]
    }

    /// Sets pixel (x, y) (clipped).
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Blends `c` over pixel (x, y) with opacity `a` in [0, 1] (clipped).
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, a: f64) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            for (dst, &src) in self.rgb[i..i + 3].iter_mut().zip(&c) {
                let v = f64::from(*dst) * (1.0 - a) + f64::from(src) * a;
                *dst = v.round().clamp(0.0, 255.0) as u8;
            }
        }
    }

    /// Fills the pixel rectangle [x0, x1) × [y0, y1).
    pub fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.set(x, y, c);
            }
        }
    }

    /// Blends `c` (opacity `a`) over the triangle given in metres.
    pub fn fill_tri(&mut self, t: [[f64; 2]; 3], c: Rgb, a: f64) {
        let t = t.map(|p| self.px(p));
        let lo_x = t.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let hi_x = t.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
        let lo_y = t.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let hi_y = t.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
        let e = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        let y_range = (lo_y.floor().max(0.0) as i64)..=(hi_y.ceil() as i64).min(self.h as i64 - 1);
        for y in y_range {
            for x in (lo_x.floor().max(0.0) as i64)..=(hi_x.ceil() as i64).min(self.w as i64 - 1) {
                let p = [x as f64 + 0.5, y as f64 + 0.5];
                let (u, v, w) = (e(t[0], t[1], p), e(t[1], t[2], p), e(t[2], t[0], p));
                if (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0) {
                    self.blend(x, y, c, a);
                }
            }
        }
    }

    /// A line between two points in metres, `thick` pixels wide; `dash` pixels on/off (0: solid).
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], c: Rgb, thick: i64, dash: usize) {
        let (a, b) = (self.px(a), self.px(b));
        self.line_px(a, b, c, thick, dash);
    }

    /// A line between two pixel positions.
    pub fn line_px(&mut self, a: [f64; 2], b: [f64; 2], c: Rgb, thick: i64, dash: usize) {
        let n = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
        for i in 0..=n {
            if dash > 0 && (i / dash) % 2 == 1 {
                continue;
            }
            let t = i as f64 / n as f64;
            let (x, y) = (
                (a[0] + t * (b[0] - a[0])).floor() as i64,
                (a[1] + t * (b[1] - a[1])).floor() as i64,
            );
            for dy in -(thick / 2)..=(thick - 1) / 2 {
                for dx in -(thick / 2)..=(thick - 1) / 2 {
                    self.set(x + dx, y + dy, c);
                }
            }
        }
    }

    /// A diamond marker of half-size `r` pixels at a point in metres, with a dark outline.
    pub fn diamond(&mut self, p: [f64; 2], r: i64, c: Rgb) {
        let q = self.px(p);
        let (cx, cy) = (q[0].floor() as i64, q[1].floor() as i64);
        for dy in -r - 1..=r + 1 {
            for dx in -r - 1..=r + 1 {
                let d = dx.abs() + dy.abs();
                if d <= r {
                    self.set(cx + dx, cy + dy, c);
                } else if d == r + 1 {
                    self.set(cx + dx, cy + dy, [0, 0, 0]);
                }
            }
        }
    }

    /// A filled circle marker of radius `r` pixels at a point in metres, with a dark outline.
    pub fn dot(&mut self, p: [f64; 2], r: i64, c: Rgb) {
        let q = self.px(p);
        let (cx, cy) = (q[0].floor() as i64, q[1].floor() as i64);
        for dy in -r - 1..=r + 1 {
            for dx in -r - 1..=r + 1 {
                let d2 = dx * dx + dy * dy;
                if d2 <= r * r {
                    self.set(cx + dx, cy + dy, c);
                } else if d2 <= (r + 1) * (r + 1) {
                    self.set(cx + dx, cy + dy, [0, 0, 0]);
                }
            }
        }
    }

    /// Text in the 8×8 font at pixel (x, y) (its top-left), each font pixel `size` pixels.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb, size: i64) {
        use font8x8::UnicodeFonts;
        let mut cx = x;
        for ch in s.chars() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        for dy in 0..size {
                            for dx in 0..size {
                                self.set(cx + col * size + dx, y + row as i64 * size + dy, c);
                            }
                        }
                    }
                }
            }
            cx += 8 * size;
        }
    }

    /// Width of `s` in pixels at font pixel `size`.
    pub fn text_width(s: &str, size: i64) -> i64 {
        s.chars().count() as i64 * 8 * size
    }

    /// The PNG file of the canvas.
    pub fn png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        let io = |e: png::EncodingError| PlanError::Io {
            path: "<png>".into(),
            source: std::io::Error::other(e),
        };
        let mut enc = png::Encoder::new(&mut out, self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(io)?;
        wr.write_image_data(&self.rgb).map_err(io)?;
        wr.finish().map_err(io)?;
        Ok(out)
    }
}
