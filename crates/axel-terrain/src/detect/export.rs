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
    let outlines = map.outlines(tolerance_m)?;
    let features: Vec<Value> = outlines
        .iter()
        .zip(map.obstacles())
        .map(|(outline, ob)| {
            let mut ring: Vec<[f64; 2]> = outline.vertices.iter().rev().map(|&[x, y]| [x, -y]).collect();
            if let Some(&first) = ring.first() {
                ring.push(first);
            }
            json!({
                "type": "Feature",
                "id": ob.id,
                "geometry": { "type": "Polygon", "coordinates": [ring] },
                "properties": {
                    "id": ob.id,
                    "class": ob.class.as_str(),
                    "cells": ob.cells,
                    "area_m2": ob.cells as f64 * map.cell_m[0] * map.cell_m[1],
                    "centroid_x_m": ob.centroid_m[0],
                    "centroid_y_m": ob.centroid_m[1],
                    "peak_above_plane_m": ob.peak_above_plane_m,
                    "mean_above_ring_m": ob.mean_above_ring_m,
                    "col_min": ob.bbox.col_min,
                    "col_max": ob.bbox.col_max,
                    "row_min": ob.bbox.row_min,
                    "row_max": ob.bbox.row_max,
                },
            })
        })
        .collect();
    let p = map.params();
    let doc = json!({
        "type": "FeatureCollection",
        "name": "axel obstacles",
        "properties": {
            "h_min_m": p.h_min_m,
            "h_max_m": p.h_max_m,
            "theta_max_deg": p.theta_max_rad.to_degrees(),
            "obstacles": map.len(),
            "positive": map.positive_count(),
            "negative": map.negative_count(),
        },
        "features": features,
    });
    Ok(doc.to_string())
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
pub fn write_obstacles_png(map: &ObstacleMap, only: Option<ObstacleClass>, path: &Path) -> Result<()> {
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
