//! Plans as GeoJSON in map coordinates, in the same frame as the obstacles' GeoJSON and the
//! DEM's GeoTIFF, so that they overlay in QGIS.
//!
//! Entry points: [`MapFrame`] (DEM frame → map coordinates, an affine map), [`plan_geojson`].
//! May touch: serde_json and the plan (read only).
//!
//! RFC 7946 rings are counter-clockwise in map coordinates: a triangle counter-clockwise in
//! the DEM frame (y down) is reversed when the map keeps the page's handedness flipped (the
//! default `N = −y`), decided by the sign of the affine map's determinant.

use serde_json::{Value, json};

use crate::plan::Plan;

/// DEM frame (x across, y down the rows, metres) → map coordinates (easting, northing):
/// `E = e0 + exx·x + exy·y`, `N = n0 + nxx·x + nxy·y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    /// `[e0, exx, exy, n0, nxx, nxy]`.
    pub affine: [f64; 6],
    /// The CRS as GeoJSON's legacy `crs` member names it (e.g. `"EPSG:32633"`), when known.
    pub crs: Option<&'static str>,
}

impl Default for MapFrame {
    /// The frame the `GeoTIFF` reader and writer use for a north-up grid: `E = x`, `N = −y`.
    fn default() -> Self {
        Self {
            affine: [0.0, 1.0, 0.0, 0.0, 0.0, -1.0],
            crs: None,
        }
    }
}

impl MapFrame {
    /// Map coordinates of a DEM-frame point.
    pub fn to_map(&self, p: [f64; 2]) -> [f64; 2] {
        let [e0, exx, exy, n0, nxx, nxy] = self.affine;
        [e0 + exx * p[0] + exy * p[1], n0 + nxx * p[0] + nxy * p[1]]
    }

    /// Whether the map flips orientation (negative determinant), so rings must be reversed.
    pub fn flips(&self) -> bool {
        let [_, exx, exy, _, nxx, nxy] = self.affine;
        exx * nxy - exy * nxx < 0.0
    }

    /// A closed RFC 7946 ring (counter-clockwise in the map) of a DEM-frame ring that is
    /// counter-clockwise in the DEM frame.
    pub fn ring(&self, pts: &[[f64; 2]]) -> Value {
        let mut r: Vec<[f64; 2]> = pts.iter().map(|&p| self.to_map(p)).collect();
        if self.flips() {
            r.reverse();
        }
        if let Some(&f) = r.first() {
            r.push(f);
        }
        json!(r)
    }

    /// A GeoJSON position list of DEM-frame points.
    pub fn line(&self, pts: &[[f64; 2]]) -> Value {
        json!(pts.iter().map(|&p| self.to_map(p)).collect::<Vec<_>>())
    }
}

/// The plan as a GeoJSON `FeatureCollection` in map coordinates: the sleeve (MultiPolygon of
/// its triangles), the taut tether to the goal, the descent and the ascent (LineStrings with
/// their lengths), the anchor, the goal and the intermediate anchors (Points), and every
/// waypoint (Points with its tether and tension).
pub fn plan_geojson(plan: &Plan, frame: &MapFrame) -> Value {
    let mut features = Vec::new();
    let polys: Vec<Value> = plan
        .sleeve_triangles
        .iter()
        .map(|t| json!([frame.ring(t)]))
        .collect();
    features.push(json!({"type": "Feature",
        "properties": {"kind": "sleeve", "rank": plan.sleeve_rank, "shp_length_m": plan.shp_length_m},
        "geometry": {"type": "MultiPolygon", "coordinates": polys}}));
    features.push(json!({"type": "Feature",
        "properties": {"kind": "shp", "length_m": plan.shp_length_m},
        "geometry": {"type": "LineString", "coordinates": frame.line(&plan.shp)}}));
    for (kind, wps, length) in [
        ("descent", &plan.descent, plan.descent_length_m),
        ("ascent", &plan.ascent, plan.ascent_length_m),
    ] {
        let pts: Vec<[f64; 2]> = wps.iter().map(|w| w.point).collect();
        features.push(json!({"type": "Feature",
            "properties": {"kind": kind, "length_m": length},
            "geometry": {"type": "LineString", "coordinates": frame.line(&pts)}}));
        for (i, w) in wps.iter().enumerate() {
            features.push(json!({"type": "Feature",
                "properties": {"kind": format!("{kind}_waypoint"), "index": i,
                    "x_m": w.point[0], "y_m": w.point[1], "z_m": w.z_m,
                    "tether_length_m": w.tether_length_m, "tether_angle_deg": w.tether_angle_deg,
                    "slope_deg": w.slope_deg, "tension_n": w.tension_n,
                    "tension_margin_n": w.tension_margin_n, "anchor_index": w.anchor_index},
                "geometry": {"type": "Point", "coordinates": frame.to_map(w.point)}}));
        }
    }
    features.push(
        json!({"type": "Feature", "properties": {"kind": "anchor", "index": 0},
        "geometry": {"type": "Point", "coordinates": frame.to_map(plan.anchor)}}),
    );
    features.push(json!({"type": "Feature", "properties": {"kind": "goal"},
        "geometry": {"type": "Point", "coordinates": frame.to_map(plan.goal)}}));
    for (j, a) in plan.intermediate_anchors.iter().enumerate() {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "intermediate_anchor", "index": j + 1,
                "obstacle_id": a.obstacle_id, "reachable_cells": a.reachable_cells},
            "geometry": {"type": "Point", "coordinates": frame.to_map(a.point)}}));
    }
    let mut doc = json!({
        "type": "FeatureCollection",
        "name": "axel plan",
        "features": features,
    });
    if let Some(crs) = frame.crs {
        doc["crs"] = json!({"type": "name", "properties": {"name": crs}});
    }
    doc
}
