//! Output helpers for the CLI and Python: flat arrays, GeoJSON and a picture like Fig. 4.19.
//!
//! Entry points: [`sleeve_mesh`], [`geojson`], [`png_bytes`], [`write_png`].
//! May touch: [`crate::btm`], [`crate::sleeve`], serde_json, png, the file named by the caller.

use crate::btm::Btm;
use crate::error::{PlanError, Result};
use crate::sleeve::{Shp, Side, Sleeve};
use serde_json::{Value, json};

/// The triangles of a sleeve as flat arrays: its own vertex list and index triples into it.
pub fn sleeve_mesh(btm: &Btm, sleeve: &Sleeve) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut map = std::collections::HashMap::new();
    let mut pts = Vec::new();
    let mut tris = Vec::with_capacity(sleeve.triangles.len());
    for &t in &sleeve.triangles {
        let Some(tri) = btm.triangles().get(t as usize) else {
            continue;
        };
        tris.push(tri.map(|v| {
            *map.entry(v).or_insert_with(|| {
                pts.push(btm.points()[v as usize]);
                (pts.len() - 1) as u32
            })
        }));
    }
    (pts, tris)
}

fn ring(pts: &[[f64; 2]]) -> Value {
    let mut r: Vec<Value> = pts.iter().map(|p| json!([p[0], p[1]])).collect();
    if let Some(f) = r.first().cloned() {
        r.push(f);
    }
    Value::Array(r)
}

/// GeoJSON FeatureCollection (coordinates in metres, x across, y down-slope): the BTM's
/// triangles when `with_btm`, each sleeve (a MultiPolygon of its triangles, with its rank and
/// SHP length) and each SHP (a LineString) with its intermediate anchors (Points).
pub fn geojson(btm: &Btm, sleeves: &[Sleeve], shps: &[Shp], with_btm: bool) -> Value {
    let mut features = Vec::new();
    let tri_ring = |t: u32| ring(&btm.tri_pts(t));
    if with_btm {
        for t in 0..btm.triangles().len() as u32 {
            features.push(
                json!({"type": "Feature", "properties": {"kind": "btm_triangle", "index": t},
                "geometry": {"type": "Polygon", "coordinates": [tri_ring(t)]}}),
            );
        }
    }
    for (rank, s) in sleeves.iter().enumerate() {
        let polys: Vec<Value> = s.triangles.iter().map(|&t| json!([tri_ring(t)])).collect();
        features.push(json!({"type": "Feature",
            "properties": {"kind": "sleeve", "rank": rank, "shp_length_m": s.shp_length_m, "triangles": s.triangles},
            "geometry": {"type": "MultiPolygon", "coordinates": polys}}));
    }
    for (rank, shp) in shps.iter().enumerate() {
        let line: Vec<Value> = shp.path.iter().map(|p| json!([p[0], p[1]])).collect();
        features.push(json!({"type": "Feature", "properties": {"kind": "shp", "rank": rank, "length_m": shp.length_m},
            "geometry": {"type": "LineString", "coordinates": line}}));
        for (j, a) in shp.anchors.iter().enumerate() {
            let side = match a.side {
                Side::Left => "left",
                Side::Right => "right",
            };
            features.push(json!({"type": "Feature",
                "properties": {"kind": "anchor", "rank": rank, "index": j + 1, "hole": a.hole, "obstacle_id": a.obstacle_id, "side": side},
                "geometry": {"type": "Point", "coordinates": [a.point[0], a.point[1]]}}));
        }
        for e in &shp.shp_edges {
            features.push(json!({"type": "Feature", "properties": {"kind": "shp_edge", "rank": rank, "anchor_index": e.anchor_index},
                "geometry": {"type": "LineString", "coordinates": [[e.from[0], e.from[1]], [e.to[0], e.to[1]]]}}));
        }
    }
    json!({"type": "FeatureCollection", "features": features})
}

const FREE: [u8; 3] = [20, 40, 110];
const OBSTACLE: [u8; 3] = [255, 255, 255];
const EDGE: [u8; 3] = [200, 40, 40];
const SLEEVE: [u8; 3] = [250, 220, 40];
const ANCHOR_TRI: [u8; 3] = [40, 180, 60];
const GOAL_TRI: [u8; 3] = [120, 200, 250];
const PATH: [u8; 3] = [0, 0, 0];

struct Canvas {
    w: usize,
    h: usize,
    x0: f64,
    y0: f64,
    scale: f64,
    rgb: Vec<u8>,
}

impl Canvas {
    fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.x0) * self.scale, (p[1] - self.y0) * self.scale]
    }

    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    fn fill_tri(&mut self, t: [[f64; 2]; 3], c: [u8; 3]) {
        let t = t.map(|p| self.px(p));
        let (lo_x, hi_x) = (
            t.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
            t.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
        );
        let (lo_y, hi_y) = (
            t.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
            t.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
        );
        let e = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        for y in (lo_y.floor().max(0.0) as i64)..=(hi_y.ceil() as i64).min(self.h as i64 - 1) {
            for x in (lo_x.floor().max(0.0) as i64)..=(hi_x.ceil() as i64).min(self.w as i64 - 1) {
                let p = [x as f64 + 0.5, y as f64 + 0.5];
                let (a, b, d) = (e(t[0], t[1], p), e(t[1], t[2], p), e(t[2], t[0], p));
                if (a >= 0.0 && b >= 0.0 && d >= 0.0) || (a <= 0.0 && b <= 0.0 && d <= 0.0) {
                    self.set(x, y, c);
                }
            }
        }
    }

    fn line(&mut self, a: [f64; 2], b: [f64; 2], c: [u8; 3], thick: i64) {
        let (a, b) = (self.px(a), self.px(b));
        let n = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (x, y) = (
                (a[0] + t * (b[0] - a[0])) as i64,
                (a[1] + t * (b[1] - a[1])) as i64,
            );
            for dy in -thick / 2..=thick / 2 {
                for dx in -thick / 2..=thick / 2 {
                    self.set(x + dx, y + dy, c);
                }
            }
        }
    }
}

/// A PNG like Fig. 4.19 (y down the page): obstacles white, free region dark blue, BTM edges
/// red (when `draw_edges`), the first sleeve yellow with its anchor triangle green and goal
/// triangle light blue, SHPs black; `px_per_m` pixels per metre (image ≤ 16384 px a side).
pub fn png_bytes(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<Vec<u8>> {
    if !(px_per_m.is_finite() && px_per_m > 0.0) {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: px_per_m,
            reason: "must be finite and > 0",
        });
    }
    let pts = btm.points();
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let w = ((x1 - x0) * px_per_m).ceil() as usize + 1;
    let h = ((y1 - y0) * px_per_m).ceil() as usize + 1;
    if pts.is_empty() || w > 16384 || h > 16384 {
        return Err(PlanError::InvalidParameter {
            name: "px_per_m",
            value: px_per_m,
            reason: "image larger than 16384 px a side",
        });
    }
    let mut cv = Canvas {
        w,
        h,
        x0,
        y0,
        scale: px_per_m,
        rgb: OBSTACLE.repeat(w * h),
    };
    for t in 0..btm.triangles().len() as u32 {
        cv.fill_tri(btm.tri_pts(t), FREE);
    }
    if let Some(s) = sleeves.first() {
        for &t in &s.triangles {
            cv.fill_tri(btm.tri_pts(t), SLEEVE);
        }
        if let (Some(&a), Some(&g)) = (s.triangles.first(), s.triangles.last()) {
            cv.fill_tri(btm.tri_pts(a), ANCHOR_TRI);
            cv.fill_tri(btm.tri_pts(g), GOAL_TRI);
        }
    }
    if draw_edges {
        for t in 0..btm.triangles().len() as u32 {
            let [a, b, c] = btm.tri_pts(t);
            cv.line(a, b, EDGE, 1);
            cv.line(b, c, EDGE, 1);
            cv.line(c, a, EDGE, 1);
        }
    }
    let thick = (2.0 * px_per_m).clamp(1.0, 5.0) as i64;
    for shp in shps {
        for s in shp.path.windows(2) {
            cv.line(s[0], s[1], PATH, thick);
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let io = |e: png::EncodingError| PlanError::Io {
            path: "<png>".into(),
            source: std::io::Error::other(e),
        };
        let mut wr = enc.write_header().map_err(io)?;
        wr.write_image_data(&cv.rgb).map_err(io)?;
    }
    Ok(out)
}

/// Writes [`png_bytes`] to `path`.
pub fn write_png(
    path: &std::path::Path,
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    px_per_m: f64,
    draw_edges: bool,
) -> Result<()> {
    let bytes = png_bytes(btm, sleeves, shps, px_per_m, draw_edges)?;
    std::fs::write(path, bytes).map_err(|source| PlanError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use crate::{Region, RegionOptions};

    #[test]
    fn outputs_of_a_small_case() {
        let sq = |x: f64, y: f64, s: f64| vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]];
        let region = Region::new(
            &sq(0., 0., 20.),
            vec![sq(8., 8., 4.)],
            RegionOptions::default(),
        )
        .unwrap();
        let btm = region.triangulate().unwrap();
        let sleeves: Vec<_> = btm.sleeves([10., 1.], [10., 19.]).unwrap().collect();
        let shps: Vec<_> = sleeves.iter().map(|s| s.shp(&btm).unwrap()).collect();
        let (pts, tris) = super::sleeve_mesh(&btm, &sleeves[0]);
        assert_eq!(tris.len(), sleeves[0].triangles.len());
        assert!(tris.iter().flatten().all(|&i| (i as usize) < pts.len()));
        let gj = super::geojson(&btm, &sleeves, &shps, true);
        let feats = gj["features"].as_array().unwrap();
        assert_eq!(
            feats
                .iter()
                .filter(|f| f["properties"]["kind"] == "sleeve")
                .count(),
            2
        );
        assert_eq!(
            feats
                .iter()
                .filter(|f| f["properties"]["kind"] == "anchor")
                .count(),
            4
        );
        let png = super::png_bytes(&btm, &sleeves, &shps, 4.0, true).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
