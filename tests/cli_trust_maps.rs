//! Map coordinates a mission team can trust (issue 23): `terrain strip` on a geographic
//! grid (lon, lat ends) through the same local metric resampling as `--window`, its heights
//! checked against the surface at the lon/lat rasterio + PROJ give its cells; CRS names read
//! from a GeoTIFF's citation, the `.prj` beside an ESRI ASCII grid and a PDS3 label; the
//! tiled GeoTIFF writer's EPSG key (read back by rasterio); obstacles.geojson properties in
//! the geometry's frame with the CRS named.
//!
//! The peer: rasterio and pyproj in the project's venv (`.venv/bin/python`, or
//! `$AXEL_PYTHON`), else `python3`. Missing, a test says so and passes — except under
//! CI=true, where it fails.

mod common;
#[path = "common/python_peer.rs"]
mod python_peer;

use std::path::Path;

use common::{axel, json, report_data};
use python_peer::python;

/// The surface of the geographic test grid, metres, at (lon, lat) degrees: two waves and a
/// tilt. The same text is used by the writer and the checker below.
const SURFACE: &str = r"
import numpy as np
A_LON, L_LON, A_LAT, L_LAT, TILT = 30.0, 0.01, 20.0, 0.012, 2000.0
def surface(lon, lat):
    return (A_LON * np.sin(2 * np.pi * (lon - 15.0) / L_LON)
            + A_LAT * np.cos(2 * np.pi * (lat - 45.0) / L_LAT)
            + TILT * (lat - 45.0))
";

/// A 300 x 300 grid of 0.0001 deg cells in EPSG:4326 (WGS 84) at lon 15, lat 45.
const WRITE_GEO: &str = r#"
import sys, rasterio
from rasterio.transform import from_origin
n, d = 300, 0.0001
lon0, lat1 = 15.0, 45.03
lon = lon0 + (np.arange(n) + 0.5) * d
lat = lat1 - (np.arange(n) + 0.5) * d
z = surface(lon[None, :], lat[:, None]).astype(np.float32)
with rasterio.open(sys.argv[1], "w", driver="GTiff", width=n, height=n, count=1,
                   dtype="float32", crs="EPSG:4326",
                   transform=from_origin(lon0, lat1, d, d)) as ds:
    ds.write(z, 1)
"#;

/// For every valid strip cell: its centre by the GeoTIFF's transform, to lon/lat by PROJ
/// from the strip's own CRS, the surface there; prints the largest |strip - surface|, the
/// number of cells compared and the CRS's PROJ string.
const CHECK_STRIP: &str = r#"
import sys, rasterio
from pyproj import CRS, Transformer
with rasterio.open(sys.argv[1]) as ds:
    z = ds.read(1).astype(np.float64)
    nd = ds.nodata
    crs = CRS.from_wkt(ds.crs.to_wkt())
    rows, cols = np.mgrid[0:ds.height, 0:ds.width]
    xs, ys = rasterio.transform.xy(ds.transform, rows.ravel(), cols.ravel(), offset="center")
t = Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True)
lon, lat = t.transform(np.asarray(xs), np.asarray(ys))
want = surface(lon, lat).reshape(z.shape)
ok = np.isfinite(z) if nd is None else (z != nd) & np.isfinite(z)
print(float(np.max(np.abs(z - want)[ok])), int(ok.sum()), crs.to_proj4())
"#;

/// Three 20 x 20 grids: a GeoTIFF in EPSG:32633, a GeoTIFF and an ESRI ASCII grid (GDAL
/// writes its `.prj`) in a user-defined lunar polar stereographic CRS (no EPSG code).
const WRITE_NAMED: &str = r#"
import sys, numpy as np, rasterio
from rasterio.transform import from_origin
wkt = ('PROJCS["Moon_South_Pole_Stereographic",GEOGCS["Moon 2000",DATUM["D_Moon_2000",'
       'SPHEROID["Moon_2000_IAU_IAG",1737400.0,0.0]],PRIMEM["Greenwich",0],'
       'UNIT["Decimal_Degree",0.0174532925199433]],PROJECTION["Stereographic_South_Pole"],'
       'PARAMETER["False_Easting",0.0],PARAMETER["False_Northing",0.0],'
       'PARAMETER["Central_Meridian",0.0],PARAMETER["Standard_Parallel_1",-90.0],'
       'UNIT["Meter",1.0]]')
z = (np.arange(400, dtype=np.float32).reshape(20, 20) * -0.5)
for path, crs, driver in [(sys.argv[1], "EPSG:32633", "GTiff"), (sys.argv[2], wkt, "GTiff"),
                          (sys.argv[3], wkt, "AAIGrid")]:
    with rasterio.open(path, "w", driver=driver, width=20, height=20, count=1,
                       dtype="float32", crs=crs,
                       transform=from_origin(1000.0, -2000.0, 5.0, 5.0)) as ds:
        ds.write(z, 1)
"#;

/// A tiled GeoTIFF's EPSG code, block size and transform as rasterio reads them.
const READ_TILED: &str = r"
import sys, rasterio
with rasterio.open(sys.argv[1]) as ds:
    t = ds.transform
    print(ds.crs.to_epsg(), ds.block_shapes[0][0], t.c, t.f, t.a, t.e)
";

/// The GeoTIFF argv[1] rewritten to argv[2] in the CRS argv[3], its top-left corner at
/// (argv[4], argv[5]), 1 m cells.
const RECRS: &str = r"
import sys, rasterio
from rasterio.transform import from_origin
with rasterio.open(sys.argv[1]) as src:
    z, prof = src.read(1), src.profile
prof.update(crs=sys.argv[3],
            transform=from_origin(float(sys.argv[4]), float(sys.argv[5]), 1.0, 1.0))
with rasterio.open(sys.argv[2], 'w', **prof) as dst:
    dst.write(z, 1)
";

/// `terrain strip --from/--to` in lon, lat on a geographic grid: it used to fail
/// ("window_deg = 120000: need lon_min < lon_max"); now the strip is cut from the window
/// resampled to local metres, written in that azimuthal equidistant plane (named in the
/// GeoTIFF), and its heights are the surface at the lon/lat PROJ gives its cells.
#[test]
fn geographic_strip_heights_are_the_surface_at_their_lon_lat() {
    let Some(py) = python_peer::python_with("rasterio, pyproj, numpy", "map outputs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("geo.tif");
    python(&py, &format!("{SURFACE}{WRITE_GEO}"), &[&src]);
    let strip = dir.path().join("strip.tif");
    let out = axel()
        .args(["terrain", "strip", "--quiet", "--json", "--dem"])
        .arg(&src)
        .args([
            "--from",
            "15.008,45.024",
            "--to",
            "15.020,45.006",
            "--width-m",
            "300",
            "--cell-m",
            "5",
        ])
        .arg("--out")
        .arg(&strip)
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["dem"]["nodata"], 0, "{v}");
    // Row 0's middle is --from, the last row ends before --to (the strip runs along it).
    let corners = v["corners_lonlat_deg"].as_array().expect("lon/lat corners");
    let mid0 =
        [0, 1].map(|k| 0.5 * (corners[0][k].as_f64().unwrap() + corners[1][k].as_f64().unwrap()));
    assert!(
        (mid0[0] - 15.008).abs() < 1e-6 && (mid0[1] - 45.024).abs() < 1e-6,
        "row 0's middle {mid0:?}"
    );
    let got = python(&py, &format!("{SURFACE}{CHECK_STRIP}"), &[&strip]);
    let mut it = got.split_whitespace();
    let err: f64 = it.next().unwrap().parse().unwrap();
    let n: usize = it.next().unwrap().parse().unwrap();
    let proj4: Vec<&str> = it.collect();
    assert!(
        proj4.contains(&"+proj=aeqd"),
        "the strip's CRS is the azimuthal equidistant plane: {proj4:?}"
    );
    assert_eq!(
        n,
        v["dem"]["points"].as_u64().unwrap() as usize,
        "every cell compared"
    );
    // Two bilinear stages: the local metric grid (cell R dlat = 11.13 m, axes east and
    // north at its centre) interpolates the source samples, the strip's cells sample that
    // grid's interpolant (a convex combination: stage one's error does not grow); each is
    // within (dx^2 |f_xx| + dy^2 |f_yy|) / 8 of the surface along its axes; a wave of amplitude A and wavelength L has |f''| = A (2 pi / L)^2. In metres
    // the lon wave's wavelength is 0.01 deg x 111.1 km x cos 45 = 786 m, the lat wave's
    // 0.012 deg x 111.1 km = 1334 m (the tilt is linear: no error). f32 heights of <= 100 m
    // round by < 1e-5 m.
    let m_per_deg = 111_100.0_f64;
    let (k_lon, k_lat) = (
        std::f64::consts::TAU / (0.01 * m_per_deg * 45f64.to_radians().cos()),
        std::f64::consts::TAU / (0.012 * m_per_deg),
    );
    let (f_lon, f_lat) = (30.0 * k_lon * k_lon, 20.0 * k_lat * k_lat);
    let stage = |dx: f64, dy: f64| (dx * dx * f_lon + dy * dy * f_lat) / 8.0;
    let d_src = (
        0.0001 * m_per_deg * 45f64.to_radians().cos(),
        0.0001 * m_per_deg,
    );
    let bound = stage(d_src.0, d_src.1) + stage(11.2, 11.2) + 1e-4;
    assert!(
        err <= bound,
        "strip vs the surface at its lon/lat: {err} m > {bound} m"
    );
    // And the comparison can see an error of a cell's shift: a 5 m shift along the lon
    // wave's gradient moves heights by up to A k 5 m.
    assert!(
        bound < 30.0 * k_lon * 5.0 / 4.0,
        "the bound {bound} m is tight enough"
    );

    // The strip read back keeps its plane: `detect`'s label GeoTIFF of it is in the same
    // projection, PROJ putting its middle at the middle of the strip's corners (a second-
    // order difference of (1 km)^2 / R = 0.2 m, well within 1e-5 deg = 1.1 m; a cell is 5 m).
    let strip_labels = dir.path().join("strip_labels.tif");
    json(
        &axel()
            .args(["detect", "--quiet", "--json", "--dem"])
            .arg(&strip)
            .arg("--labels-out")
            .arg(&strip_labels)
            .output()
            .unwrap(),
    );
    let got = python(&py, MIDDLE_LON_LAT, &[&strip_labels]);
    let ll: Vec<f64> = got.split_whitespace().map(|v| v.parse().unwrap()).collect();
    let mid = [0, 1].map(|k| corners.iter().map(|c| c[k].as_f64().unwrap()).sum::<f64>() / 4.0);
    assert!(
        (ll[0] - mid[0]).abs() < 1e-5 && (ll[1] - mid[1]).abs() < 1e-5,
        "the strip's labels' middle at {ll:?}, the strip's {mid:?}"
    );

    // The label GeoTIFF of `detect` on a window of the same grid (resampled to local metres,
    // as the strip's source was) names that plane too: PROJ puts its middle within a cell
    // (11.13 m, 1e-4 deg of latitude) of the window's centre.
    let labels = dir.path().join("labels.tif");
    json(
        &axel()
            .args(["detect", "--quiet", "--json", "--dem"])
            .arg(&src)
            .args(["--window", "15.005,45.005,15.025,45.025", "--labels-out"])
            .arg(&labels)
            .output()
            .unwrap(),
    );
    let got = python(&py, MIDDLE_LON_LAT, &[&labels]);
    let ll: Vec<f64> = got.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert!(
        (ll[0] - 15.015).abs() < 1.5e-4 && (ll[1] - 45.015).abs() < 1.5e-4,
        "the labels' middle at {ll:?}"
    );
}

/// The lon/lat of a GeoTIFF's middle (the centre of its extent) by PROJ from its own CRS.
const MIDDLE_LON_LAT: &str = r"
import sys, rasterio
from pyproj import CRS, Transformer
with rasterio.open(sys.argv[1]) as ds:
    crs = CRS.from_wkt(ds.crs.to_wkt())
    x, y = ds.transform * (ds.width / 2, ds.height / 2)
t = Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True)
print(*t.transform(x, y))
";

/// `terrain info` names the CRS from what the file says: a GeoTIFF's citation (rasterio
/// writes EPSG:32633's name; a user-defined lunar polar stereographic WKT has no EPSG code),
/// the `.prj` GDAL writes beside an ESRI ASCII grid, and a PDS3 label's
/// `MAP_PROJECTION_TYPE` with its target and centre (written here by hand: no peer writes
/// PDS3).
#[test]
fn terrain_info_names_the_crs_from_citations_prj_and_pds3_labels() {
    let Some(py) = python_peer::python_with("rasterio, numpy", "map outputs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (utm, moon_tif, moon_asc) = (d.join("utm.tif"), d.join("moon.tif"), d.join("moon.asc"));
    python(&py, WRITE_NAMED, &[&utm, &moon_tif, &moon_asc]);
    assert!(d.join("moon.prj").exists(), "GDAL writes the .prj");
    // A PDS3 polar stereographic grid of the Moon: a detached label and its image.
    let (w, h) = (20usize, 20usize);
    let img: Vec<u8> = (0..w * h)
        .flat_map(|i| (-(i as f32) * 0.5).to_le_bytes())
        .collect();
    std::fs::write(d.join("POLAR.IMG"), img).unwrap();
    let label = format!(
        "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = {}\r\n\
         FILE_RECORDS = {h}\r\n^IMAGE = \"POLAR.IMG\"\r\nTARGET_NAME = MOON\r\n\
         OBJECT = IMAGE\r\n  LINES = {h}\r\n  LINE_SAMPLES = {w}\r\n  SAMPLE_TYPE = PC_REAL\r\n\
         SAMPLE_BITS = 32\r\nEND_OBJECT = IMAGE\r\nOBJECT = IMAGE_MAP_PROJECTION\r\n\
         MAP_PROJECTION_TYPE = \"POLAR STEREOGRAPHIC\"\r\n  CENTER_LATITUDE = -90.0 <DEG>\r\n\
         CENTER_LONGITUDE = 0.0 <DEG>\r\n  MAP_SCALE = 5.0 <METERS/PIXEL>\r\n\
         LINE_PROJECTION_OFFSET = 9.5\r\n  SAMPLE_PROJECTION_OFFSET = 9.5\r\n\
         END_OBJECT = IMAGE_MAP_PROJECTION\r\nEND\r\n",
        4 * w
    );
    std::fs::write(d.join("POLAR.LBL"), label).unwrap();
    let info = |p: &Path| {
        let v = json(
            &axel()
                .args(["terrain", "info", "--json"])
                .arg(p)
                .output()
                .unwrap(),
        );
        v["source"].clone()
    };
    let s = info(&utm);
    assert_eq!(s["crs"], "EPSG:32633", "{s}");
    assert_eq!(s["crs_name"], "WGS 84 / UTM zone 33N", "{s}");
    for p in [&moon_tif, &moon_asc] {
        let s = info(p);
        assert_eq!(
            s["crs_name"],
            "Moon_South_Pole_Stereographic",
            "{}: {s}",
            p.display()
        );
        assert!(
            s["crs"]
                .as_str()
                .unwrap()
                .contains("Moon_South_Pole_Stereographic"),
            "{}: {s}",
            p.display()
        );
    }
    let s = info(&d.join("POLAR.LBL"));
    assert_eq!(
        s["crs_name"], "POLAR STEREOGRAPHIC, MOON, centre lat -90 lon 0 deg",
        "{s}"
    );
    // The human report says it too.
    let out = axel().args(["terrain", "info"]).arg(&utm).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("CRS EPSG:32633 (WGS 84 / UTM zone 33N)"),
        "{text}"
    );
}

/// The tiled writer names the projected CRS's EPSG code as the strip writer does (it wrote
/// no ProjectedCSTypeGeoKey): rasterio reads 32633 back, and the same transform.
#[test]
fn tiled_geotiff_keeps_the_epsg_code() {
    let Some(py) = python_peer::python_with("rasterio", "map outputs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let tif = dir.path().join("tiled.tif");
    let dem = axel_terrain::Dem::from_fn(70, 40, 2.0, 2.0, |x, y| 0.1 * x - 0.3 * y)
        .unwrap()
        .with_origin([500_001.0, -5_000_079.0])
        .with_crs_epsg(Some(32633));
    axel_terrain::write_geotiff_tiled(&dem, &tif, 32).unwrap();
    let got = python(&py, READ_TILED, &[&tif]);
    // Outer corner: easting 500001 - 1, northing 5000079 + 1 (PixelIsArea), 2 m cells.
    assert_eq!(got, "32633 32 500000.0 5000080.0 2.0 -2.0");
}

/// obstacles.geojson (from `detect` and `plan`): the centroid property is in the
/// geometry's coordinates (it was the DEM frame's y, the geometry's northing negated), the
/// DEM-frame values say so in their names, and the file names its CRS as plan.geojson does;
/// the plan picture lists its tether wraps in the same map coordinates.
#[test]
fn obstacle_centroids_are_in_the_geometry_frame_and_the_crs_is_named() {
    let Some(py) = python_peer::python_with("rasterio", "map outputs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let wall = d.join("wall.tif");
    let out = axel()
        .args(["terrain", "synth", "--quiet", "--json"])
        .args(["--width-m", "300", "--length-m", "1600", "--seed", "1"])
        .arg("--out")
        .arg(&wall)
        .output()
        .unwrap();
    json(&out);
    // The same wall in UTM 33N, its top-left corner at (500000, 5001600).
    let utm = d.join("utm_wall.tif");
    python(
        &py,
        RECRS,
        &[
            &wall,
            &utm,
            Path::new("EPSG:32633"),
            Path::new("500000"),
            Path::new("5001600"),
        ],
    );
    let detected = d.join("detected.geojson");
    json(
        &axel()
            .args(["detect", "--quiet", "--json", "--dem"])
            .arg(&utm)
            .arg("--geojson-out")
            .arg(&detected)
            .output()
            .unwrap(),
    );
    let plan_dir = d.join("plan");
    let out = axel()
        .args(["plan", "--quiet", "--json", "--dem"])
        .arg(&utm)
        .args([
            "--anchor-map",
            "500150,5000500",
            "--goal-map",
            "500140,5000100",
            "--out",
        ])
        .arg(&plan_dir)
        .output()
        .unwrap();
    assert!(
        plan_dir.join("obstacles.geojson").exists(),
        "plan wrote no obstacles.geojson: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The plan picture's table of tether wraps gives the intermediate anchors in the axes'
    // map coordinates too (it gave DEM-frame points, northings negated).
    let svg = std::fs::read_to_string(plan_dir.join("plan.svg")).unwrap();
    let rows: Vec<[f64; 2]> = svg
        .split(">a")
        .skip(1)
        .filter_map(|t| {
            let (_, rest) = t.split_once("  (")?;
            let (pair, _) = rest.split_once(')')?;
            let (e, n) = pair.split_once(", ")?;
            Some([e.parse().ok()?, n.parse().ok()?])
        })
        .collect();
    assert!(!rows.is_empty(), "the plan has tether wraps to list");
    for [e, n] in rows {
        assert!(
            (500_000.0..=500_300.0).contains(&e) && (5_000_000.0..=5_001_600.0).contains(&n),
            "wrap at ({e}, {n}) is not in the map's coordinates"
        );
    }
    for path in [detected, plan_dir.join("obstacles.geojson")] {
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!(
            v["crs"]["properties"]["name"],
            "urn:ogc:def:crs:EPSG::32633",
            "{}",
            path.display()
        );
        let features = v["features"].as_array().unwrap();
        assert!(
            features.len() > 10,
            "{}: {} obstacles",
            path.display(),
            features.len()
        );
        for f in features {
            let p = &f["properties"];
            assert!(p.get("centroid_y_m").is_none(), "an unnamed frame: {p}");
            let c = [0, 1].map(|k| p["centroid_map"][k].as_f64().unwrap());
            let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
            let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
            for q in ring {
                for k in 0..2 {
                    let x = q[k].as_f64().unwrap();
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
            // The centroid of cells lies within their outline's box; the outline is
            // simplified by at most the tolerance (0.5 m default) plus half a 1 m cell.
            let slack = 0.5 + 0.5 * 1.0;
            for k in 0..2 {
                assert!(
                    lo[k] - slack <= c[k] && c[k] <= hi[k] + slack,
                    "{}: centroid {c:?} outside the geometry's box {lo:?}..{hi:?}",
                    path.display()
                );
            }
            // The DEM-frame values are named so: a north-up file's DEM frame is (E, -N).
            let y_dem = p["centroid_dem_y_m"].as_f64().unwrap();
            let x_dem = p["centroid_dem_x_m"].as_f64().unwrap();
            assert!(
                (y_dem + c[1]).abs() < 1e-6 && (x_dem - c[0]).abs() < 1e-6,
                "{p}"
            );
        }
    }
}

/// plan.png/.svg of a plan on a rotated strip of a georeferenced DEM (EPSG:3031, northings
/// near -1260000) with `--anchor-map`/`--goal-map`: the title gives anchor and goal in map
/// coordinates, the axes are easting and northing in metres named so (they were rotated
/// DEM-frame numbers), and no tick label runs off the page's left edge (a northing's
/// "-1261000" was cut to "261000"); the text summaries of `plan` and `sleeves` echo both
/// ends in map coordinates.
#[test]
fn plan_picture_of_a_strip_shows_map_coordinates_unclipped() {
    let Some(py) = python_peer::python_with("rasterio", "map outputs") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let wall = d.join("wall.tif");
    json(
        &axel()
            .args(["terrain", "synth", "--quiet", "--json"])
            .args(["--width-m", "300", "--length-m", "1600", "--seed", "1"])
            .arg("--out")
            .arg(&wall)
            .output()
            .unwrap(),
    );
    let polar = d.join("polar.tif");
    python(
        &py,
        RECRS,
        &[
            &wall,
            &polar,
            Path::new("EPSG:3031"),
            Path::new("500000"),
            Path::new("-1259400"),
        ],
    );
    let strip = d.join("strip.tif");
    json(
        &axel()
            .args(["terrain", "strip", "--quiet", "--json", "--dem"])
            .arg(&polar)
            .args([
                "--from",
                "500140,-1259450",
                "--to",
                "500190,-1260950",
                "--width-m",
                "240",
                "--out",
            ])
            .arg(&strip)
            .output()
            .unwrap(),
    );
    let out_dir = d.join("plan");
    let out = axel()
        .args(["plan", "--quiet", "--dem"])
        .arg(&strip)
        .args([
            "--anchor-map",
            "500150,-1260500",
            "--goal-map",
            "500160,-1260850",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains(
            "in map coordinates (500150.000, -1260500.000) -> (500160.000, -1260850.000)"
        ),
        "{text}"
    );
    // `sleeves` echoes them too.
    let out = axel()
        .args(["sleeves", "-k", "1", "--quiet", "--dem"])
        .arg(&strip)
        .args([
            "--anchor-map",
            "500150,-1260500",
            "--goal-map",
            "500160,-1260850",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(
            "in map coordinates (500150.000, -1260500.000) -> (500160.000, -1260850.000)"
        ),
        "sleeves: {text}"
    );
    let svg = std::fs::read_to_string(out_dir.join("plan.svg")).unwrap();
    assert!(
        svg.contains(">anchor (E 500150, N -1260500) → goal (E 500160, N -1260850) m, EPSG:3031"),
        "the title's ends in map coordinates"
    );
    assert!(svg.contains(">northing (m)</text>"), "the y axis is named");
    // The report shows the same map coordinates: its title, and the frame its viewer turns
    // every DEM-frame point into (a plan's ends come back as typed with --anchor-map).
    let html = std::fs::read_to_string(out_dir.join("plan.html")).unwrap();
    assert!(
        html.contains(
            "— anchor (E 500150, N -1260500) → goal (E 500160, N -1260850) m, EPSG:3031</title>"
        ),
        "plan.html's title in map coordinates"
    );
    let data = report_data(&html);
    let frame = &data["frame"];
    assert_eq!(frame["names"], serde_json::json!(["E", "N"]));
    assert_eq!(frame["what"], "EPSG:3031");
    let v = |key: &str, i: usize| frame[key][i].as_f64().unwrap();
    let shown = |p: &serde_json::Value| {
        let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        [
            v("origin", 0) + v("x_axis", 0) * x + v("y_axis", 0) * y,
            v("origin", 1) + v("x_axis", 1) * x + v("y_axis", 1) * y,
        ]
    };
    for (key, typed) in [
        ("anchor", [500150.0, -1260500.0]),
        ("goal", [500160.0, -1260850.0]),
    ] {
        let q = shown(&data["plan"][key]);
        assert!(
            (q[0] - typed[0]).abs() < 1e-6 && (q[1] - typed[1]).abs() < 1e-6,
            "{key}: shown {q:?}, typed {typed:?}"
        );
    }
    assert!(
        svg.contains(">easting (m, EPSG:3031)"),
        "the x axis is named"
    );
    // The left edge's tick labels: northings of the strip's rows (-1259450 .. -1260950,
    // the plot showing 50 m beyond the ends), each drawn whole. DejaVu Sans advances a digit
    // by 0.636 em and '-' by 0.361 em: an end-anchored label starts at x - its width.
    let mut northings = 0;
    for t in svg.split("<text ").skip(1) {
        let (attrs, rest) = t.split_once('>').unwrap();
        let label = rest.split('<').next().unwrap();
        if !attrs.contains("text-anchor=\"end\"") {
            continue;
        }
        let Ok(v) = label.parse::<f64>() else {
            continue;
        };
        let x: f64 = attrs
            .split("x=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .unwrap()
            .parse()
            .unwrap();
        let size: f64 = attrs
            .split("font-size=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .unwrap()
            .parse()
            .unwrap();
        let width: f64 = label
            .chars()
            .map(|c| if c == '-' { 0.361 } else { 0.636 })
            .sum::<f64>()
            * size;
        if (-1_261_100.0..=-1_259_300.0).contains(&v) {
            northings += 1;
            assert!(
                x - width >= 0.0,
                "tick label {label:?} starts at {} px",
                x - width
            );
        }
    }
    assert!(northings >= 3, "{northings} northing tick labels");
}
