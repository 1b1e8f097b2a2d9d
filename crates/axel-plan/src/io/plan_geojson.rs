//! Plans as GeoJSON in map coordinates, in the same frame as the obstacles' GeoJSON and the
//! DEM's GeoTIFF (axel-terrain's [`MapFrame`]: north-up, a rotated strip, or lon/lat for a
//! grid resampled from a geographic one), so that they overlay in QGIS.
//!
//! Entry points: [`plan_geojson`], and the crate-internal ring/line helpers [`map_ring`],
//! [`map_line`], [`sleeve_polygons`] that the sleeves' GeoJSON shares. May touch: serde_json, axel-terrain's
//! `MapFrame`, the plan (read only).
//!
//! RFC 7946 rings are counter-clockwise in map coordinates: every map frame keeps the DEM
//! frame's y-flip (DEM y runs against the map's north), so a ring counter-clockwise in the DEM
//! frame is reversed, as the obstacles' outlines are.

use axel_terrain::MapFrame;
use serde_json::{Value, json};

use crate::error::Result;
use crate::model::Plan;

/// A closed RFC 7946 ring of a DEM-frame ring that is counter-clockwise in the DEM frame.
pub(crate) fn map_ring(frame: &MapFrame, pts: &[[f64; 2]]) -> Result<Value> {
    let mut r: Vec<[f64; 2]> = pts
        .iter()
        .rev()
        .map(|&p| frame.dem_to_map(p))
        .collect::<std::result::Result<_, _>>()?;
    if let Some(&f) = r.first() {
        r.push(f);
    }
    Ok(json!(r))
}

/// The MultiPolygon coordinates of the union of a sleeve's triangles (valid polygons: see
/// `super::union`), in map coordinates.
pub(crate) fn sleeve_polygons(frame: &MapFrame, triangles: &[[[f64; 2]; 3]]) -> Result<Value> {
    let polys = super::union::union_polygons(triangles)
        .iter()
        .map(|rings| {
            rings
                .iter()
                .map(|r| map_ring(frame, r))
                .collect::<Result<Vec<Value>>>()
                .map(Value::from)
        })
        .collect::<Result<Vec<Value>>>()?;
    Ok(Value::from(polys))
}

/// A GeoJSON position list of DEM-frame points.
pub(crate) fn map_line(frame: &MapFrame, pts: &[[f64; 2]]) -> Result<Value> {
    let v: Vec<[f64; 2]> = pts
        .iter()
        .map(|&p| frame.dem_to_map(p))
        .collect::<std::result::Result<_, _>>()?;
    Ok(json!(v))
}

/// The plan as a GeoJSON `FeatureCollection` in the map coordinates of `frame` (the DEM's,
/// `Planner::map_frame`): the sleeve (MultiPolygon of the union of its triangles: valid
/// polygons, each triangle's shared edges gone), the taut tether to the
/// goal, the descent and the ascent (LineStrings with their lengths), the anchor, the goal and
/// the intermediate anchors (Points), and every waypoint (Points with its tether and tension,
/// and its DEM-frame position as properties).
pub fn plan_geojson(plan: &Plan, frame: &MapFrame) -> Result<Value> {
    let pt = |p: [f64; 2]| frame.dem_to_map(p);
    let mut features = Vec::new();
    let polys = sleeve_polygons(frame, &plan.sleeve_triangles)?;
    features.push(json!({"type": "Feature",
        "properties": {"kind": "sleeve", "rank": plan.sleeve_rank, "shp_length_m": plan.shp_length_m},
        "geometry": {"type": "MultiPolygon", "coordinates": polys}}));
    features.push(json!({"type": "Feature",
        "properties": {"kind": "shp", "length_m": plan.shp_length_m},
        "geometry": {"type": "LineString", "coordinates": map_line(frame, &plan.shp)?}}));
    for (kind, wps, length) in [
        ("descent", &plan.descent, plan.descent_length_m),
        ("ascent", &plan.ascent, plan.ascent_length_m),
    ] {
        let pts: Vec<[f64; 2]> = wps.iter().map(|w| w.point).collect();
        features.push(json!({"type": "Feature",
            "properties": {"kind": kind, "length_m": length},
            "geometry": {"type": "LineString", "coordinates": map_line(frame, &pts)?}}));
        for (i, w) in wps.iter().enumerate() {
            features.push(json!({"type": "Feature",
                "properties": {"kind": format!("{kind}_waypoint"), "index": i,
                    "x_m": w.point[0], "y_m": w.point[1], "z_m": w.z_m,
                    "tether_length_m": w.tether_length_m, "tether_angle_deg": w.tether_angle_deg,
                    "slope_deg": w.slope_deg, "tension_n": w.tension_n,
                    "anchor_tension_n": w.anchor_tension_n,
                    "tension_margin_n": w.tension_margin_n, "anchor_index": w.anchor_index},
                "geometry": {"type": "Point", "coordinates": pt(w.point)?}}));
        }
    }
    features.push(
        json!({"type": "Feature", "properties": {"kind": "anchor", "index": 0},
        "geometry": {"type": "Point", "coordinates": pt(plan.anchor)?}}),
    );
    features.push(json!({"type": "Feature", "properties": {"kind": "goal"},
        "geometry": {"type": "Point", "coordinates": pt(plan.goal)?}}));
    for (j, a) in plan.intermediate_anchors.iter().enumerate() {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "intermediate_anchor", "index": j + 1,
                "obstacle_id": a.obstacle_id, "reachable_cells": a.reachable_cells,
                "wrap_deg": a.wrap_deg, "height_above_plane_m": a.height_above_plane_m},
            "geometry": {"type": "Point", "coordinates": pt(a.point)?}}));
    }
    // The features moved in (inside `json!` they would be serialised again: a deep copy).
    let mut doc = json!({"type": "FeatureCollection", "name": "axel plan"});
    doc["features"] = Value::Array(features);
    Ok(doc)
}
