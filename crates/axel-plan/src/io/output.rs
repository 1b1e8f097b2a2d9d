//! Output helpers for the CLI and Python: flat arrays, GeoJSON (map frame) and a picture like Fig. 4.19.
//!
//! Entry points: [`sleeve_mesh`], [`geojson`], [`png_bytes`], [`write_png`].
//! May touch: axel-geom (BTM, sleeves, SHPs), [`super::canvas`], [`super::plan_geojson`]'s ring
//! helpers, serde_json, png, the file named by the caller.

use axel_geom::{Btm, Shp, Side, Sleeve};
use axel_terrain::MapFrame;
use serde_json::{Value, json};

use super::canvas::Canvas;
use super::plan_geojson::{map_line, map_ring, sleeve_polygons};
use crate::error::{PlanError, Result};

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

/// GeoJSON FeatureCollection in the map coordinates of `frame` (the obstacles' and the DEM's
/// frame): the BTM's triangles when `with_btm`, each sleeve (a MultiPolygon of the union of
/// its triangles,
/// with its rank and SHP length) and each SHP (a LineString) with its intermediate anchors
/// (Points) and SHP edges.
pub fn geojson(
    btm: &Btm,
    sleeves: &[Sleeve],
    shps: &[Shp],
    with_btm: bool,
    frame: &MapFrame,
) -> Result<Value> {
    let mut features = Vec::new();
    let tri_ring = |t: u32| map_ring(frame, &btm.tri_pts(t));
    if with_btm {
        for t in 0..btm.triangles().len() as u32 {
            features.push(
                json!({"type": "Feature", "properties": {"kind": "btm_triangle", "index": t},
                "geometry": {"type": "Polygon", "coordinates": [tri_ring(t)?]}}),
            );
        }
    }
    for (rank, s) in sleeves.iter().enumerate() {
        let tris: Vec<[[f64; 2]; 3]> = s
            .triangles
            .iter()
            .map(|&t| {
                let p = btm.tri_pts(t);
                [p[0], p[1], p[2]]
            })
            .collect();
        let polys = sleeve_polygons(frame, &tris)?;
        features.push(json!({"type": "Feature",
            "properties": {"kind": "sleeve", "rank": rank, "shp_length_m": s.shp_length_m, "triangles": s.triangles},
            "geometry": {"type": "MultiPolygon", "coordinates": polys}}));
    }
    for (rank, shp) in shps.iter().enumerate() {
        features.push(json!({"type": "Feature", "properties": {"kind": "shp", "rank": rank, "length_m": shp.length_m},
            "geometry": {"type": "LineString", "coordinates": map_line(frame, &shp.path)?}}));
        for (j, a) in shp.anchors.iter().enumerate() {
            let side = match a.side {
                Side::Left => "left",
                Side::Right => "right",
            };
            features.push(json!({"type": "Feature",
                "properties": {"kind": "anchor", "rank": rank, "index": j + 1, "hole": a.hole, "obstacle_id": a.obstacle_id, "side": side},
                "geometry": {"type": "Point", "coordinates": frame.dem_to_map(a.point)?}}));
        }
        for e in &shp.shp_edges {
            features.push(json!({"type": "Feature", "properties": {"kind": "shp_edge", "rank": rank, "anchor_index": e.anchor_index},
                "geometry": {"type": "LineString", "coordinates": map_line(frame, &[e.from, e.to])?}}));
        }
    }
    Ok(json!({"type": "FeatureCollection", "features": features}))
}

const FREE: [u8; 3] = [20, 40, 110];
const OBSTACLE: [u8; 3] = [255, 255, 255];
const EDGE: [u8; 3] = [200, 40, 40];
const SLEEVE: [u8; 3] = [250, 220, 40];
const ANCHOR_TRI: [u8; 3] = [40, 180, 60];
const GOAL_TRI: [u8; 3] = [120, 200, 250];
const PATH: [u8; 3] = [0, 0, 0];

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
    let mut cv = Canvas::new(w, h, OBSTACLE, (0.0, 0.0, x0, y0, px_per_m));
    for t in 0..btm.triangles().len() as u32 {
        cv.fill_tri(btm.tri_pts(t), FREE, 1.0);
    }
    if let Some(s) = sleeves.first() {
        for &t in &s.triangles {
            cv.fill_tri(btm.tri_pts(t), SLEEVE, 1.0);
        }
        if let (Some(&a), Some(&g)) = (s.triangles.first(), s.triangles.last()) {
            cv.fill_tri(btm.tri_pts(a), ANCHOR_TRI, 1.0);
            cv.fill_tri(btm.tri_pts(g), GOAL_TRI, 1.0);
        }
    }
    if draw_edges {
        for t in 0..btm.triangles().len() as u32 {
            let [a, b, c] = btm.tri_pts(t);
            cv.line(a, b, EDGE, 1, 0);
            cv.line(b, c, EDGE, 1, 0);
            cv.line(c, a, EDGE, 1, 0);
        }
    }
    let thick = (2.0 * px_per_m).clamp(1.0, 5.0) as i64;
    for shp in shps {
        for s in shp.path.windows(2) {
            cv.line(s[0], s[1], PATH, thick, 0);
        }
    }
    cv.png()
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
        let gj = super::geojson(
            &btm,
            &sleeves,
            &shps,
            true,
            &axel_terrain::MapFrame::default(),
        )
        .unwrap();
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
