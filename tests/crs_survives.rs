//! The CRS survives: a GeoTIFF in EPSG:32633 (UTM 33N, written by rasterio) keeps EPSG:32633
//! through `axel terrain strip` (before: an unnamed LOCAL_CS) and in `axel detect`'s label
//! GeoTIFF, as rasterio (GDAL) reads them back; `terrain info` names it, and so does the
//! GeoJSON of `sleeves` (its `crs` member).
//!
//! The peer: rasterio in the project's venv (`.venv/bin/python`, or `$AXEL_PYTHON`), else
//! `python3`. Missing, the test says so and passes — except under CI=true, where it fails.

mod common;
#[path = "common/python_peer.rs"]
mod python_peer;

use common::{axel, json};
use python_peer::python;

/// A 200 × 300 m slope in UTM 33N near (500000, 5000000), 1 m cells, with a few bumps.
const WRITE: &str = r#"
import sys, numpy as np, rasterio
from rasterio.transform import from_origin
h, w = 300, 200
y, x = np.mgrid[0:h, 0:w].astype(np.float32)
z = -0.5 * y + 2.0 * np.exp(-((x - 80) ** 2 + (y - 150) ** 2) / 30.0)
with rasterio.open(sys.argv[1], "w", driver="GTiff", width=w, height=h, count=1,
                   dtype="float32", crs="EPSG:32633",
                   transform=from_origin(500000.0, 5000300.0, 1.0, 1.0)) as ds:
    ds.write(z.astype(np.float32), 1)
"#;

const EPSG: &str = r#"
import sys, rasterio
print(" ".join(str(rasterio.open(p).crs.to_epsg()) for p in sys.argv[1:]))
"#;

#[test]
fn epsg_32633_survives_strip_and_labels() {
    let Some(py) = python_peer::python_with("rasterio", "the CRS") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("utm.tif");
    python(&py, WRITE, &[&src]);
    let info = json(
        &axel()
            .args(["terrain", "info", "--json"])
            .arg(&src)
            .output()
            .unwrap(),
    );
    assert_eq!(info["source"]["crs"], "EPSG:32633", "{}", info["source"]);
    // The map extent: easting 500000 .. 500200, northing 5000000 .. 5000300.
    let e: Vec<f64> = info["source"]["map_extent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let want = [500_000.0, 5_000_000.0, 500_200.0, 5_000_300.0];
    assert!(
        e.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
        "{e:?}"
    );
    let strip = dir.path().join("strip.tif");
    let out = axel()
        .args(["terrain", "strip", "--quiet", "--json", "--dem"])
        .arg(&src)
        .args([
            "--from",
            "500100,5000280",
            "--to",
            "500120,5000020",
            "--width-m",
            "40",
        ])
        .arg("--out")
        .arg(&strip)
        .output()
        .unwrap();
    json(&out);
    let labels = dir.path().join("labels.tif");
    let out = axel()
        .args(["detect", "--quiet", "--json", "--dem"])
        .arg(&src)
        .arg("--labels-out")
        .arg(&labels)
        .output()
        .unwrap();
    json(&out);
    assert_eq!(python(&py, EPSG, &[&strip, &labels]), "32633 32633");
    // GeoJSON in those map coordinates names the CRS (the `crs` member GDAL reads).
    let gj = dir.path().join("sleeves.geojson");
    let out = axel()
        .args(["sleeves", "-k", "1", "--quiet", "--json", "--dem"])
        .arg(&src)
        .args([
            "--anchor-map",
            "500100,5000280",
            "--goal-map",
            "500100,5000050",
        ])
        .arg("--geojson-out")
        .arg(&gj)
        .output()
        .unwrap();
    json(&out);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&gj).unwrap()).unwrap();
    assert_eq!(
        v["crs"]["properties"]["name"], "urn:ogc:def:crs:EPSG::32633",
        "{}",
        v["crs"]
    );
}
