//! Obstacle maps out: GeoJSON outlines with the obstacle table as properties, a PNG like
//! Fig. 4.16, and the label grid as a `GeoTIFF`.
//!
//! Entry points: [`obstacles_geojson`], [`write_obstacles_geojson`], [`obstacles_png`],
//! [`write_obstacles_png`], [`write_labels`].
//!
//! GeoJSON coordinates are map coordinates, as the `GeoTIFF` writer georeferences the DEM:
//! easting = x, northing = −y (y runs down the slope, rows downward), so the outlines overlay
//! the label grid and DEM in QGIS. Rings are closed and counter-clockwise in map coordinates
//! (RFC 7946's right-hand rule), i.e. the [`Outline`](super::Outline) vertices reversed.
//! Properties are in the geometry's frame (`centroid_map`: the map coordinates of the
//! centroid) or name theirs (`centroid_dem_x_m`/`centroid_dem_y_m`: DEM frame, y down the
//! slope; `col_*`/`row_*`: grid indices); the CRS is named by the caller (the CLI's `crs`
//! member), which knows the file's EPSG code.
//!
//! May touch: the files named by the caller.

use std::path::Path;

use serde_json::{Value, json};

use super::{ObstacleClass, ObstacleMap};
use crate::error::{Result, TerrainError};
use crate::{Dem, write_label_geotiff};

/// The obstacles of `map` as a GeoJSON `FeatureCollection` of polygons (outlines simplified
/// with `tolerance_m`, see [`ObstacleMap::outlines`]), each with its class and statistics as
/// properties.
pub fn obstacles_geojson(map: &ObstacleMap, tolerance_m: f64) -> Result<String> {
    Ok(obstacles_geojson_value(map, tolerance_m)?.to_string())
}

/// [`obstacles_geojson`] as a JSON value (for a caller that adds members, e.g. the `crs`,
/// before writing it once).
pub fn obstacles_geojson_value(map: &ObstacleMap, tolerance_m: f64) -> Result<Value> {
    obstacles_geojson_in_rows(map, tolerance_m, None)
}

/// [`obstacles_geojson_value`] keeping only the obstacles whose cells reach into the rows
/// `rows` = (first, last) when given (a plan's band: the whole wall's obstacles are many
/// times those a plan reads); the collection's properties say which rows and how many of
/// all the obstacles were written.
pub fn obstacles_geojson_in_rows(
    map: &ObstacleMap,
    tolerance_m: f64,
    rows: Option<(usize, usize)>,
) -> Result<Value> {
    let outlines = map.outlines(tolerance_m)?;
    let frame = map.map_frame();
    let in_rows = |ob: &&super::Obstacle| {
        rows.is_none_or(|(r0, r1)| ob.bbox.row_max >= r0 && ob.bbox.row_min <= r1)
    };
    let features: Vec<Value> = outlines
        .iter()
        .zip(map.obstacles())
        .filter(|(_, ob)| in_rows(ob))
        .map(|(outline, ob)| {
            // Map coordinates of the DEM's CRS ((E, N), or lon/lat for a grid resampled
            // from a geographic one); the DEM frame's y-flip makes the ring CCW on the map.
            let mut ring: Vec<[f64; 2]> = outline
                .vertices
                .iter()
                .rev()
                .map(|&p| frame.dem_to_map(p))
                .collect::<Result<_>>()?;
            if let Some(&first) = ring.first() {
                ring.push(first);
            }
            // The centroid in the geometry's coordinates (the map's), and in the DEM frame
            // under names that say so.
            let centroid_map = frame.dem_to_map(ob.centroid_m)?;
            Ok(json!({
                "type": "Feature",
                "id": ob.id,
                "geometry": { "type": "Polygon", "coordinates": [ring] },
                "properties": {
                    "id": ob.id,
                    "class": ob.class.as_str(),
                    "cells": ob.cells,
                    "area_m2": ob.cells as f64 * map.cell_m[0] * map.cell_m[1],
                    "centroid_map": centroid_map,
                    "centroid_dem_x_m": ob.centroid_m[0],
                    "centroid_dem_y_m": ob.centroid_m[1],
                    "peak_above_plane_m": ob.peak_above_plane_m,
                    "mean_above_ring_m": ob.mean_above_ring_m,
                    "col_min": ob.bbox.col_min,
                    "col_max": ob.bbox.col_max,
                    "row_min": ob.bbox.row_min,
                    "row_max": ob.bbox.row_max,
                },
            }))
        })
        .collect::<Result<_>>()?;
    let p = map.params();
    let mut doc = json!({
        "type": "FeatureCollection",
        "name": "axel obstacles",
        "properties": {
            "h_min_m": p.h_min_m,
            "h_max_m": p.h_max_m,
            "theta_max_deg": p.theta_max_rad.to_degrees(),
            "obstacles": map.len(),
            "definition_4_3_components": map.pair_components(),
            "positive": map.positive_count(),
            "negative": map.negative_count(),
            "features_written": features.len(),
            "rows": rows.map(|(r0, r1)| [r0, r1]),
        },
    });
    // The features moved in (inside `json!` they would be serialised again: a deep copy).
    doc["features"] = Value::Array(features);
    Ok(doc)
}

/// Writes [`obstacles_geojson`] to `path`.
pub fn write_obstacles_geojson(map: &ObstacleMap, tolerance_m: f64, path: &Path) -> Result<()> {
    let text = obstacles_geojson(map, tolerance_m)?;
    std::fs::write(path, text).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Colour of obstacle-free cells (and no data).
const FREE_RGB: [u8; 3] = [14, 14, 22];
/// Colour of positive obstacles.
const POSITIVE_RGB: [u8; 3] = [255, 196, 48];
/// Colour of negative obstacles.
const NEGATIVE_RGB: [u8; 3] = [64, 150, 255];

/// A PNG picture of `map` like Fig. 4.16: one pixel per cell, row 0 (up-slope) at the top,
/// obstacle-free dark, positive obstacles amber, negative blue; with `only`, just that class
/// (Fig. 4.16b shows only the positive ones).
pub fn obstacles_png(map: &ObstacleMap, only: Option<ObstacleClass>) -> Result<Vec<u8>> {
    let (w, h) = (map.width(), map.height());
    let (Ok(pw), Ok(ph)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(TerrainError::InvalidDims {
            width: w,
            height: h,
            reason: "too large for a PNG",
        });
    };
    let colour: Vec<[u8; 3]> = std::iter::once(FREE_RGB)
        .chain(map.obstacles().iter().map(|o| match (o.class, only) {
            (c, Some(k)) if c != k => FREE_RGB,
            (ObstacleClass::Positive, _) => POSITIVE_RGB,
            (ObstacleClass::Negative, _) => NEGATIVE_RGB,
        }))
        .collect();
    let pixels: Vec<u8> = map
        .labels()
        .iter()
        .flat_map(|&l| colour[l as usize])
        .collect();
    let mut out = Vec::new();
    let png_err = |e: png::EncodingError| TerrainError::CannotWrite {
        path: "<png>".into(),
        format: "PNG",
        reason: e.to_string(),
    };
    {
        let mut enc = png::Encoder::new(&mut out, pw, ph);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(png_err)?;
        writer.write_image_data(&pixels).map_err(png_err)?;
    }
    Ok(out)
}

/// Writes [`obstacles_png`] to `path`.
pub fn write_obstacles_png(
    map: &ObstacleMap,
    only: Option<ObstacleClass>,
    path: &Path,
) -> Result<()> {
    let bytes = obstacles_png(map, only).map_err(|e| match e {
        TerrainError::CannotWrite { format, reason, .. } => TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format,
            reason,
        },
        other => other,
    })?;
    std::fs::write(path, bytes).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes the label grid of `map` (0 free, else obstacle id) as a u32 `GeoTIFF` with the
/// georeference of `dem`, the DEM it was detected on.
pub fn write_labels(map: &ObstacleMap, dem: &Dem, path: &Path) -> Result<()> {
    if dem.width() != map.width() || dem.height() != map.height() {
        return Err(TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format: "GeoTIFF",
            reason: format!(
                "label grid {} x {} does not match the DEM {} x {}",
                map.width(),
                map.height(),
                dem.width(),
                dem.height()
            ),
        });
    }
    write_label_geotiff(map.labels(), dem, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DetectionParams, PlaneParams, TerrainModel, detect_obstacles};

    fn two_obstacles() -> (Dem, ObstacleMap) {
        // Wide, so that the obstacles barely tilt their rows' planes.
        let (w, h) = (300, 20);
        let heights = (0..w * h)
            .map(|i| {
                let (c, r) = (i % w, i / w);
                if (4..8).contains(&c) && (4..8).contains(&r) {
                    1.0
                } else if (18..24).contains(&c) && (10..15).contains(&r) {
                    -1.0
                } else {
                    0.0
                }
            })
            .collect();
        let dem = Dem::new(w, h, 1.0, 1.0, heights)
            .unwrap()
            .with_origin([500.0, 1000.0]);
        let model = TerrainModel::new(&dem, &PlaneParams::default()).unwrap();
        let map = detect_obstacles(&dem, &model, &DetectionParams::default()).unwrap();
        (dem, map)
    }

    #[test]
    fn geojson_has_one_closed_ccw_polygon_per_obstacle() {
        let (_, map) = two_obstacles();
        assert_eq!((map.positive_count(), map.negative_count()), (1, 1));
        let doc: Value = serde_json::from_str(&obstacles_geojson(&map, 0.0).unwrap()).unwrap();
        assert_eq!(doc["type"], "FeatureCollection");
        let features = doc["features"].as_array().unwrap();
        assert_eq!(features.len(), 2);
        for (f, ob) in features.iter().zip(map.obstacles()) {
            assert_eq!(f["properties"]["class"], ob.class.as_str());
            assert_eq!(f["properties"]["cells"], ob.cells);
            let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
            assert_eq!(ring.first(), ring.last());
            // CCW in map coordinates (easting, northing): positive shoelace area.
            let pts: Vec<[f64; 2]> = ring
                .iter()
                .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
                .collect();
            let area: f64 = pts
                .windows(2)
                .map(|s| s[0][0] * s[1][1] - s[1][0] * s[0][1])
                .sum();
            assert!(area > 0.0);
            // Northing is −y: the ring lies at negative northings here.
            assert!(pts.iter().all(|p| p[1] < -999.0));
        }
    }

    #[test]
    fn png_shows_classes_in_two_colours() {
        let (_, map) = two_obstacles();
        let bytes = obstacles_png(&map, None).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (300, 20));
        let px = |c: usize, r: usize| {
            let i = (r * 300 + c) * 3;
            [buf[i], buf[i + 1], buf[i + 2]]
        };
        assert_eq!(px(5, 5), POSITIVE_RGB);
        assert_eq!(px(20, 12), NEGATIVE_RGB);
        assert_eq!(px(0, 0), FREE_RGB);
        let only = obstacles_png(&map, Some(ObstacleClass::Positive)).unwrap();
        assert_ne!(only, obstacles_png(&map, None).unwrap());
    }

    #[test]
    fn label_grid_round_trips_through_geotiff() {
        let (dem, map) = two_obstacles();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("labels.tif");
        write_labels(&map, &dem, &path).unwrap();
        let back = crate::read_dem(&path).unwrap();
        assert_eq!(back.origin_m(), dem.origin_m());
        let labels: Vec<u32> = back.heights().iter().map(|&v| v as u32).collect();
        assert!(labels == map.labels());
        let other = Dem::new(3, 3, 1.0, 1.0, vec![0.0; 9]).unwrap();
        assert!(write_labels(&map, &other, &path).is_err());
    }
}
