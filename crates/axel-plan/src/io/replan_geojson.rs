//! New obstacles for a replan read from GeoJSON in map coordinates (the frame of every GeoJSON
//! axel writes: axel-terrain's [`MapFrame`]) into DEM-frame polygons.
//!
//! Entry point: [`obstacles_from_geojson`]. May touch: serde_json, axel-terrain's `MapFrame`.
//!
//! Accepted: a FeatureCollection, a Feature or a bare geometry; Polygon and MultiPolygon
//! geometries (each polygon's outer ring is one obstacle: a hole inside a rock is no ground
//! the rover could reach); a Feature's `properties.id` (a non-negative integer), when present,
//! is kept. Anything else — no polygon at all, a point, a ring with fewer than 4 positions, a
//! position that is not two finite numbers — is an error naming where it is.

use axel_terrain::MapFrame;
use serde_json::Value;

use crate::error::{PlanError, Result};

/// One obstacle polygon read from GeoJSON: its outer ring in the DEM frame (metres; the
/// closing position dropped) and the id its Feature gave, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct GeoJsonObstacle {
    /// `properties.id` of its Feature, when a non-negative integer.
    pub id: Option<u32>,
    /// Outer ring, DEM frame.
    pub ring_in_dem: Vec<[f64; 2]>,
}

fn bad(what: String) -> PlanError {
    PlanError::GeoJson { what }
}

/// The polygons of `text` (GeoJSON in the map coordinates of `frame`) in the DEM frame.
pub fn obstacles_from_geojson(text: &str, frame: &MapFrame) -> Result<Vec<GeoJsonObstacle>> {
    let v: Value = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let mut out = Vec::new();
    match v.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => {
            let feats = v
                .get("features")
                .and_then(Value::as_array)
                .ok_or_else(|| bad("a FeatureCollection without a features array".into()))?;
            for (i, f) in feats.iter().enumerate() {
                feature(f, &format!("features[{i}]"), frame, &mut out)?;
            }
        }
        Some("Feature") => feature(&v, "the Feature", frame, &mut out)?,
        Some(_) => geometry(&v, None, "the geometry", frame, &mut out)?,
        None => return Err(bad("no \"type\" member at the top level".into())),
    }
    if out.is_empty() {
        return Err(bad("no Polygon or MultiPolygon in it".into()));
    }
    Ok(out)
}

fn feature(f: &Value, at: &str, frame: &MapFrame, out: &mut Vec<GeoJsonObstacle>) -> Result<()> {
    if f.get("type").and_then(Value::as_str) != Some("Feature") {
        return Err(bad(format!("{at} is not a Feature")));
    }
    let id = f
        .get("properties")
        .and_then(|p| p.get("id"))
        .and_then(Value::as_u64)
        .and_then(|i| u32::try_from(i).ok());
    let g = f
        .get("geometry")
        .filter(|g| !g.is_null())
        .ok_or_else(|| bad(format!("{at} has no geometry")))?;
    geometry(g, id, &format!("{at}.geometry"), frame, out)
}

fn geometry(
    g: &Value,
    id: Option<u32>,
    at: &str,
    frame: &MapFrame,
    out: &mut Vec<GeoJsonObstacle>,
) -> Result<()> {
    let kind = g.get("type").and_then(Value::as_str).unwrap_or("");
    let coords = g
        .get("coordinates")
        .and_then(Value::as_array)
        .ok_or_else(|| bad(format!("{at} ({kind}) has no coordinates array")))?;
    match kind {
        "Polygon" => out.push(GeoJsonObstacle {
            id,
            ring_in_dem: polygon(coords, &format!("{at}.coordinates"), frame)?,
        }),
        "MultiPolygon" => {
            for (k, p) in coords.iter().enumerate() {
                let p = p
                    .as_array()
                    .ok_or_else(|| bad(format!("{at}.coordinates[{k}] is not a polygon")))?;
                out.push(GeoJsonObstacle {
                    id,
                    ring_in_dem: polygon(p, &format!("{at}.coordinates[{k}]"), frame)?,
                });
            }
        }
        other => {
            return Err(bad(format!(
                "{at} is a {other:?}, not a Polygon or MultiPolygon"
            )));
        }
    }
    Ok(())
}

/// The outer ring of a Polygon's coordinates, in the DEM frame, closing position dropped.
fn polygon(rings: &[Value], at: &str, frame: &MapFrame) -> Result<Vec<[f64; 2]>> {
    let outer = rings
        .first()
        .and_then(Value::as_array)
        .ok_or_else(|| bad(format!("{at} has no outer ring")))?;
    if outer.len() < 4 {
        return Err(bad(format!(
            "{at}[0] has {} positions; a closed ring needs at least 4",
            outer.len()
        )));
    }
    let mut ring = Vec::with_capacity(outer.len());
    for (i, p) in outer.iter().enumerate() {
        let xy = p
            .as_array()
            .filter(|a| a.len() >= 2)
            .and_then(|a| Some([a[0].as_f64()?, a[1].as_f64()?]))
            .filter(|q| q[0].is_finite() && q[1].is_finite())
            .ok_or_else(|| bad(format!("{at}[0][{i}] is not a position of two numbers")))?;
        ring.push(frame.map_to_dem(xy)?);
    }
    if ring.first() == ring.last() {
        ring.pop();
    }
    Ok(ring)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_collections_features_and_geometries() {
        let frame = MapFrame::default(); // north-up: E = x, N = −y
        let fc = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{"id":7},"geometry":{"type":"Polygon","coordinates":[[[1,-1],[3,-1],[3,-3],[1,-1]]]}},
            {"type":"Feature","properties":{},"geometry":{"type":"MultiPolygon","coordinates":[[[[5,-5],[6,-5],[6,-6],[5,-5]]],[[[8,-8],[9,-8],[9,-9],[8,-8]]]]}}]}"#;
        let got = obstacles_from_geojson(fc, &frame).unwrap();
        assert_eq!(got.len(), 3);
        assert_eq!(got[0].id, Some(7));
        assert_eq!(got[0].ring_in_dem, vec![[1., 1.], [3., 1.], [3., 3.]]);
        assert_eq!(got[2].ring_in_dem[1], [9., 8.]);
        let g = r#"{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}"#;
        assert_eq!(obstacles_from_geojson(g, &frame).unwrap().len(), 1);
    }

    #[test]
    fn malformed_input_names_the_place() {
        let frame = MapFrame::default();
        for (text, says) in [
            ("{", "not JSON"),
            ("{}", "no \"type\""),
            (r#"{"type":"FeatureCollection"}"#, "features array"),
            (
                r#"{"type":"FeatureCollection","features":[]}"#,
                "no Polygon",
            ),
            (r#"{"type":"Point","coordinates":[1,2]}"#, "not a Polygon"),
            (
                r#"{"type":"Polygon","coordinates":[[[0,0],[1,0],[0,0]]]}"#,
                "at least 4",
            ),
            (
                r#"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Polygon","coordinates":[[[0,0],[1,"a"],[1,1],[0,0]]]}}]}"#,
                "features[0].geometry.coordinates[0][1]",
            ),
        ] {
            let e = obstacles_from_geojson(text, &frame)
                .unwrap_err()
                .to_string();
            assert!(e.contains(says), "{text}: {e}");
        }
    }
}
