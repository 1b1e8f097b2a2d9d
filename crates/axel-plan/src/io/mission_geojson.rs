//! A mission as GeoJSON in map coordinates (the frame of plan.geojson and obstacles.geojson):
//! each leg a feature (its retreat and descent as one LineString, with the leg's properties),
//! the ascent home, the anchor, every target (its `name`, null when none was given; visited:
//! its visit number and figures; unvisited: the reason), every wrap.
//!
//! Entry point: [`mission_geojson`]. May touch: serde_json, axel-terrain's `MapFrame`, the
//! mission (read only), `super::plan_geojson`'s line helper.

use axel_terrain::MapFrame;
use serde_json::{Value, json};

use super::plan_geojson::map_line;
use crate::error::Result;
use crate::mission::Mission;

/// The mission as a GeoJSON `FeatureCollection` in the map coordinates of `frame`.
pub fn mission_geojson(mission: &Mission, frame: &MapFrame) -> Result<Value> {
    let pt = |p: [f64; 2]| frame.dem_to_map(p);
    let mut features = Vec::new();
    for (k, leg) in mission.legs.iter().enumerate() {
        let mut line = leg.retreat_path.clone();
        line.extend(leg.plan.descent.iter().map(|w| w.point));
        let arrival = &mission.visits[k];
        features.push(json!({"type": "Feature",
            "properties": {
                "kind": "leg", "leg": k, "visit": k + 1, "target": leg.target,
                "mode": leg.mode.as_str(), "length_m": leg.length_m,
                "retreat_length_m": leg.retreat_length_m,
                "descent_length_m": leg.plan.descent_length_m,
                "wraps": leg.plan.intermediate_anchors.len(),
                "arrival_tension_n": arrival.arrival_tension_n,
                "margin_deg": arrival.margin_deg,
                "tether_length_m": arrival.tether_length_m,
                "why_retreat": leg.continue_failures.first().map(crate::model::Failure::describe),
            },
            "geometry": {"type": "LineString", "coordinates": map_line(frame, &line)?}}));
    }
    let ascent: Vec<[f64; 2]> = mission.ascent.iter().map(|w| w.point).collect();
    if !ascent.is_empty() {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "ascent", "length_m": mission.ascent_length_m},
            "geometry": {"type": "LineString", "coordinates": map_line(frame, &ascent)?}}));
    }
    features.push(json!({"type": "Feature",
        "properties": {"kind": "anchor", "x_m": mission.anchor[0], "y_m": mission.anchor[1]},
        "geometry": {"type": "Point", "coordinates": pt(mission.anchor)?}}));
    for v in &mission.visits {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "target", "target": v.target, "name": mission.target_name(v.target),
                "visited": true, "visit": v.visit, "arrival_tension_n": v.arrival_tension_n,
                "arrival_anchor_tension_n": v.arrival_anchor_tension_n,
                "margin_deg": v.margin_deg, "tether_length_m": v.tether_length_m,
                "arrival_s": v.arrival_s, "x_m": v.point[0], "y_m": v.point[1]},
            "geometry": {"type": "Point", "coordinates": pt(v.point)?}}));
    }
    for u in &mission.unvisited {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "target", "target": u.target, "name": mission.target_name(u.target),
                "visited": false,
                "reason": u.message, "x_m": u.point[0], "y_m": u.point[1]},
            "geometry": {"type": "Point", "coordinates": pt(u.point)?}}));
    }
    for w in &mission.totals.wraps {
        features.push(json!({"type": "Feature",
            "properties": {"kind": "wrap", "obstacle_id": w.obstacle_id, "legs": w.legs,
                "max_wrap_deg": w.max_wrap_deg},
            "geometry": {"type": "Point", "coordinates": pt(w.point)?}}));
    }
    let mut doc = json!({"type": "FeatureCollection"});
    doc["features"] = Value::Array(features);
    Ok(doc)
}
