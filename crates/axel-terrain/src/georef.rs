//! Georeferencing: where a point of the DEM frame lies on the map, and back.
//!
//! Entry points: [`MapFrame`] (affine for projected grids, north-up or rotated; azimuthal
//! equidistant for grids resampled from latitude/longitude), [`Aeqd`] (the tangent-plane
//! projection, spherical, exact at the poles), [`body_radius_m`] (mean radii by body name).
//!
//! Frames: the DEM frame is (x across, y down the rows), metres, as [`crate::Dem::x_m`] /
//! [`crate::Dem::y_m`] give it (origin included) and as the planner uses it. The map frame
//! is the file's CRS: (easting, northing) metres for a projected grid, (longitude, latitude)
//! degrees for a geographic one (degrees only here, at the human edge, named `_deg`).
//! On a north-up raster the DEM frame is (E, −N); a rotated grid (a strip) has its own axes.
//!
//! May touch: nothing outside this crate's error type.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::error::{Result, TerrainError};

/// How DEM-frame points map to the file's CRS.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MapFrame {
    /// A projected (metric) CRS: `map = origin + x · x_axis + y · y_axis`.
    Affine(AffineFrame),
    /// A geographic CRS (longitude, latitude in degrees), seen through the azimuthal
    /// equidistant projection: the DEM frame is (easting, −northing) of the projection.
    Geographic(Aeqd),
}

/// A rigid map frame: DEM-frame metres to map metres by a rotation (and the DEM's y-flip).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AffineFrame {
    /// Map position (E, N) of the DEM-frame point (0, 0), metres.
    pub origin_map: [f64; 2],
    /// Map direction (unit vector) of the DEM frame's +x (across).
    pub x_axis_map: [f64; 2],
    /// Map direction (unit vector) of the DEM frame's +y (down the rows).
    pub y_axis_map: [f64; 2],
}

impl AffineFrame {
    /// The north-up convention of every reader: DEM frame (x, y) = map (E, −N).
    pub const NORTH_UP: Self = Self {
        origin_map: [0.0, 0.0],
        x_axis_map: [1.0, 0.0],
        y_axis_map: [0.0, -1.0],
    };

    /// A frame whose rows run along the map direction `down_map` (normalised here) from
    /// `origin_map`, with x across in the same handedness as [`AffineFrame::NORTH_UP`]
    /// (rows running south give x east).
    pub fn along(origin_map: [f64; 2], down_map: [f64; 2]) -> Result<Self> {
        let n = down_map[0].hypot(down_map[1]);
        if !(n.is_finite() && n > 0.0 && origin_map.iter().all(|v| v.is_finite())) {
            return Err(TerrainError::InvalidParameter {
                name: "down_map",
                value: n,
                reason: "a strip needs two distinct finite map points",
            });
        }
        let u = [down_map[0] / n, down_map[1] / n];
        Ok(Self {
            origin_map,
            // The NORTH_UP rotation taking (0, −1) to u takes (1, 0) to (−u_n, u_e).
            x_axis_map: [-u[1], u[0]],
            y_axis_map: u,
        })
    }

    /// A grid placed on the map by its pixel axes, as a GDAL/rasterio geotransform or a
    /// `GeoTIFF` `ModelTransformation` gives them: `col_map` and `row_map` are the map steps
    /// (E, N metres) to the next column and to the next row, `centre00_map` the map position
    /// of the centre of pixel (0, 0). Any rotation with any positive cell sizes (rotation and
    /// scale) is a frame (origin (0, 0), the axes the pixel axes normalised); refused: a zero
    /// or non-finite axis, a shear (axes not perpendicular, |cos| > 1e-9) and a mirror (the
    /// handedness opposite to north-up's, e.g. a south-up raster).
    pub fn of_pixel_axes(
        col_map: [f64; 2],
        row_map: [f64; 2],
        centre00_map: [f64; 2],
    ) -> Result<PixelGrid> {
        let bad = |value, reason| {
            Err(TerrainError::InvalidParameter {
                name: "transform",
                value,
                reason,
            })
        };
        let finite = [col_map, row_map, centre00_map]
            .iter()
            .flatten()
            .all(|v| v.is_finite());
        let (cx, cy) = (col_map[0].hypot(col_map[1]), row_map[0].hypot(row_map[1]));
        if !(finite && cx > 0.0 && cy > 0.0) {
            return bad(cx.min(cy), "needs finite pixel axes of non-zero length");
        }
        let cos = (col_map[0] * row_map[0] + col_map[1] * row_map[1]) / (cx * cy);
        if cos.abs() > 1e-9 {
            return bad(cos, "is sheared (pixel axes not perpendicular; cos given)");
        }
        let det = col_map[0] * row_map[1] - col_map[1] * row_map[0];
        if det > 0.0 {
            return bad(
                det,
                "is mirrored (rows and columns of a south-up raster; determinant given)",
            );
        }
        let frame = Self {
            origin_map: [0.0, 0.0],
            x_axis_map: [col_map[0] / cx, col_map[1] / cx],
            y_axis_map: [row_map[0] / cy, row_map[1] / cy],
        };
        Ok(PixelGrid {
            frame,
            cell_m: [cx, cy],
            origin_m: frame.to_dem(centre00_map),
        })
    }

    /// A grid placed by a GDAL geotransform `[x0, col_x, row_x, y0, col_y, row_y]` (map =
    /// (x0 + col_x·col + row_x·row, y0 + col_y·col + row_y·row), the order of GDAL's
    /// `GetGeoTransform`; rasterio's `Affine(a, b, c, d, e, f)` is `[c, a, b, f, d, e]`), whose
    /// `(x0, y0)` is the corner or the centre of pixel (0, 0) as `anchor` says. Placed and
    /// refused as [`AffineFrame::of_pixel_axes`] places and refuses them (rotated grids of
    /// any positive cell sizes are frames; zero, non-finite, sheared and mirrored axes are
    /// errors). A north-up transform (`row_x = col_y = 0`, `col_x > 0`, `row_y < 0`) gives
    /// [`AffineFrame::NORTH_UP`], cells `[col_x, −row_y]` and origin (x, −y) of pixel
    /// (0, 0)'s centre; in a geographic CRS, that is a longitude/latitude grid in degrees.
    pub fn from_gdal(transform: [f64; 6], anchor: PixelAnchor) -> Result<PixelGrid> {
        let [x0, col_x, row_x, y0, col_y, row_y] = transform;
        let half = match anchor {
            PixelAnchor::Corner => 0.5,
            PixelAnchor::Centre => 0.0,
        };
        let centre00 = [x0 + half * (col_x + row_x), y0 + half * (col_y + row_y)];
        Self::of_pixel_axes([col_x, col_y], [row_x, row_y], centre00)
    }

    /// Whether this is the plain north-up frame (no rotation, no offset).
    pub fn is_north_up(&self) -> bool {
        *self == Self::NORTH_UP
    }

    /// Map (E, N) of the DEM-frame point `p_in_dem`.
    pub fn to_map(&self, p_in_dem: [f64; 2]) -> [f64; 2] {
        let [x, y] = p_in_dem;
        [
            self.origin_map[0] + x * self.x_axis_map[0] + y * self.y_axis_map[0],
            self.origin_map[1] + x * self.x_axis_map[1] + y * self.y_axis_map[1],
        ]
    }

    /// DEM-frame point of the map position `p_in_map` (E, N).
    pub fn to_dem(&self, p_in_map: [f64; 2]) -> [f64; 2] {
        let d = [
            p_in_map[0] - self.origin_map[0],
            p_in_map[1] - self.origin_map[1],
        ];
        [
            d[0] * self.x_axis_map[0] + d[1] * self.x_axis_map[1],
            d[0] * self.y_axis_map[0] + d[1] * self.y_axis_map[1],
        ]
    }
}

/// Which point of pixel (0, 0) a transform's origin is (`GeoTIFF`'s `GTRasterTypeGeoKey`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PixelAnchor {
    /// Its outer corner: `PixelIsArea`, the convention of every GDAL geotransform.
    Corner,
    /// Its centre: `PixelIsPoint`.
    Centre,
}

/// A grid as [`AffineFrame::of_pixel_axes`] places it: what a [`crate::Dem`] needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelGrid {
    /// The DEM frame on the map.
    pub frame: AffineFrame,
    /// Cell size [x across, y down the rows], m.
    pub cell_m: [f64; 2],
    /// DEM-frame position of the centre of cell (0, 0) (as [`crate::Dem::origin_m`]), m.
    pub origin_m: [f64; 2],
}

impl Default for MapFrame {
    fn default() -> Self {
        Self::Affine(AffineFrame::NORTH_UP)
    }
}

impl MapFrame {
    /// Map position of the DEM-frame point `p_in_dem`: (E, N) metres, or (longitude,
    /// latitude) degrees for a geographic frame.
    pub fn dem_to_map(&self, p_in_dem: [f64; 2]) -> Result<[f64; 2]> {
        match self {
            Self::Affine(a) => Ok(a.to_map(p_in_dem)),
            Self::Geographic(p) => {
                let (lat, lon) = p.inverse(p_in_dem[0], -p_in_dem[1])?;
                Ok([lon.to_degrees(), lat.to_degrees()])
            }
        }
    }

    /// DEM-frame point of the map position `p_in_map`: (E, N) metres, or (longitude,
    /// latitude) degrees for a geographic frame.
    pub fn map_to_dem(&self, p_in_map: [f64; 2]) -> Result<[f64; 2]> {
        if !p_in_map.iter().all(|v| v.is_finite()) {
            return Err(TerrainError::InvalidParameter {
                name: "map point",
                value: if p_in_map[0].is_finite() {
                    p_in_map[1]
                } else {
                    p_in_map[0]
                },
                reason: "map coordinates must be finite",
            });
        }
        match self {
            Self::Affine(a) => Ok(a.to_dem(p_in_map)),
            Self::Geographic(p) => {
                let [lon_deg, lat_deg] = p_in_map;
                if !(-90.0..=90.0).contains(&lat_deg) {
                    return Err(TerrainError::InvalidParameter {
                        name: "latitude_deg",
                        value: lat_deg,
                        reason: "latitude must be within -90..90 degrees",
                    });
                }
                let (e, n) = p.forward(lat_deg.to_radians(), lon_deg.to_radians());
                Ok([e, -n])
            }
        }
    }
}

/// The spherical azimuthal equidistant projection centred at (`lat0_rad`, `lon0_rad`) on a
/// sphere of `radius_m` (Snyder 1987, §25): distances and directions from the centre are
/// true; the scale across the radius is c / sin c at angular distance c, the largest error.
///
/// Computed with unit vectors (no trigonometric singularity at the poles): at a polar
/// centre, "north" on the plane is the direction of longitude `lon0_rad + π` (the
/// meridian `lon0_rad` runs down the plane's −y).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aeqd {
    /// Latitude of the centre, radians.
    pub lat0_rad: f64,
    /// Longitude of the centre, radians.
    pub lon0_rad: f64,
    /// Sphere radius, metres.
    pub radius_m: f64,
}

/// Unit vector of (lat, lon) on the sphere.
fn unit(lat: f64, lon: f64) -> [f64; 3] {
    [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
}

/// Dot product.
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Aeqd {
    /// A projection centred at (`lat0_rad`, `lon0_rad`) on a sphere of `radius_m`.
    pub fn new(lat0_rad: f64, lon0_rad: f64, radius_m: f64) -> Result<Self> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(TerrainError::InvalidParameter {
                name: "body_radius_m",
                value: radius_m,
                reason: "the body radius must be finite and > 0",
            });
        }
        if !(lat0_rad.is_finite() && lat0_rad.abs() <= PI / 2.0 + 1e-12 && lon0_rad.is_finite()) {
            return Err(TerrainError::InvalidParameter {
                name: "lat0_rad",
                value: lat0_rad,
                reason: "the projection centre must be a finite latitude and longitude",
            });
        }
        Ok(Self {
            lat0_rad: lat0_rad.clamp(-PI / 2.0, PI / 2.0),
            lon0_rad,
            radius_m,
        })
    }

    /// Centre, east and north unit vectors of the tangent plane.
    fn basis(&self) -> [[f64; 3]; 3] {
        let (sl, cl) = self.lat0_rad.sin_cos();
        let (so, co) = self.lon0_rad.sin_cos();
        [
            [cl * co, cl * so, sl],
            [-so, co, 0.0],
            [-sl * co, -sl * so, cl],
        ]
    }

    /// Plane (easting, northing) metres of (lat, lon) radians.
    pub fn forward(&self, lat_rad: f64, lon_rad: f64) -> (f64, f64) {
        let [c0, e, n] = self.basis();
        let p = unit(lat_rad, lon_rad);
        let (pe, pn, pc) = (dot(p, e), dot(p, n), dot(p, c0));
        let s = pe.hypot(pn);
        if s == 0.0 {
            // The centre itself (or its antipode, which has no single image: the centre's).
            return (0.0, 0.0);
        }
        let c = s.atan2(pc);
        let k = self.radius_m * c / s;
        (k * pe, k * pn)
    }

    /// (lat, lon) radians of the plane point (easting, northing) metres; beyond the
    /// antipode (ρ ≥ πR) there is none.
    pub fn inverse(&self, easting_m: f64, northing_m: f64) -> Result<(f64, f64)> {
        let rho = easting_m.hypot(northing_m);
        let c = rho / self.radius_m;
        if !(c.is_finite() && c < PI) {
            return Err(TerrainError::InvalidParameter {
                name: "distance_from_centre_m",
                value: rho,
                reason: "beyond the antipode of the projection centre (pi x body radius)",
            });
        }
        let [c0, e, n] = self.basis();
        if rho == 0.0 {
            return Ok((self.lat0_rad, self.lon0_rad));
        }
        let (sc, cc) = c.sin_cos();
        let (de, dn) = (easting_m / rho, northing_m / rho);
        let p: [f64; 3] = std::array::from_fn(|i| cc * c0[i] + sc * (de * e[i] + dn * n[i]));
        let lat = p[2].clamp(-1.0, 1.0).asin();
        let lon = if p[0] == 0.0 && p[1] == 0.0 {
            self.lon0_rad
        } else {
            p[1].atan2(p[0])
        };
        Ok((lat, lon))
    }

    /// Scale error at (easting, northing): the azimuthal scale c / sin c minus 1 (the radial
    /// scale is exactly 1).
    pub fn scale_error(&self, easting_m: f64, northing_m: f64) -> f64 {
        let c = easting_m.hypot(northing_m) / self.radius_m;
        if c < 1e-8 {
            c * c / 6.0
        } else {
            c / c.sin() - 1.0
        }
    }
}

/// Great-circle distance between (lat, lon) pairs in radians on a sphere of `radius_m`
/// (haversine formula).
pub fn great_circle_m(a: (f64, f64), b: (f64, f64), radius_m: f64) -> f64 {
    let (dlat, dlon) = (b.0 - a.0, b.1 - a.1);
    let h = (dlat / 2.0).sin().powi(2) + a.0.cos() * b.0.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * radius_m * h.sqrt().min(1.0).asin()
}

/// Mean radius in metres of a solar-system body by name (case-insensitive; IAU WGCCRE 2015
/// mean radii), `None` for a name not listed.
pub fn body_radius_m(name: &str) -> Option<f64> {
    let n = name.trim().trim_matches('"').to_ascii_lowercase();
    let km = match n.as_str() {
        "moon" | "luna" => 1737.4,
        "mars" => 3389.5,
        "mercury" => 2439.4,
        "venus" => 6051.8,
        "earth" => 6371.0084,
        "ceres" => 469.7,
        "vesta" => 262.7,
        "io" => 1821.49,
        "europa" => 1560.8,
        "ganymede" => 2631.2,
        "callisto" => 2410.3,
        "titan" => 2574.73,
        "enceladus" => 252.1,
        "phobos" => 11.08,
        "deimos" => 6.2,
        "pluto" => 1188.3,
        _ => return None,
    };
    Some(km * 1000.0)
}

/// The body named in a free-text citation (e.g. a `GeogCitation` "GCS_Moon_2000" or
/// "Mars 2000"), if it names one of [`body_radius_m`]'s bodies.
pub fn body_in_text(text: &str) -> Option<&'static str> {
    const NAMES: [&str; 16] = [
        "moon",
        "mars",
        "mercury",
        "venus",
        "earth",
        "ceres",
        "vesta",
        "io",
        "europa",
        "ganymede",
        "callisto",
        "titan",
        "enceladus",
        "phobos",
        "deimos",
        "pluto",
    ];
    let lower = text.to_ascii_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_ascii_alphabetic())
        .filter(|w| !w.is_empty())
        .collect();
    NAMES.into_iter().find(|n| words.contains(n))
}

/// The name of the CRS a WKT string describes (WKT 1 `PROJCS`/`GEOGCS`/`GEOCCS`/
/// `LOCAL_CS`, WKT 2 `PROJCRS`/`GEOGCRS`/`GEODCRS`/`ENGCRS`): the first quoted name after
/// the outermost keyword; `None` when `text` is no WKT (GDAL writes "ESRI PE String = "
/// before an ESRI WKT in a citation: that prefix is skipped).
pub fn wkt_crs_name(text: &str) -> Option<String> {
    const KEYWORDS: [&str; 11] = [
        "PROJCS",
        "GEOGCS",
        "GEOCCS",
        "LOCAL_CS",
        "PROJCRS",
        "PROJECTEDCRS",
        "GEOGCRS",
        "GEOGRAPHICCRS",
        "GEODCRS",
        "GEODETICCRS",
        "ENGCRS",
    ];
    let t = text.trim_start_matches('\u{feff}').trim();
    let t = t.strip_prefix("ESRI PE String =").map_or(t, str::trim);
    let open = t.find(['[', '('])?;
    let keyword = t[..open].trim().to_ascii_uppercase();
    if !KEYWORDS.contains(&keyword.as_str()) {
        return None;
    }
    let rest = t[open + 1..].trim_start().strip_prefix('"')?;
    let name = &rest[..rest.find('"')?];
    let name = name.trim();
    (!name.is_empty()).then(|| name.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wkt_names_are_read_from_wkt1_wkt2_and_esri_citations() {
        let wkt1 = r#"PROJCS["WGS 84 / UTM zone 33N",GEOGCS["WGS 84",DATUM["WGS_1984"]]]"#;
        assert_eq!(wkt_crs_name(wkt1).as_deref(), Some("WGS 84 / UTM zone 33N"));
        let wkt2 = "PROJCRS[\"Moon_South_Pole_Stereographic\",BASEGEOGCRS[\"Moon\"]]";
        assert_eq!(
            wkt_crs_name(wkt2).as_deref(),
            Some("Moon_South_Pole_Stereographic")
        );
        let esri = r#"ESRI PE String = GEOGCS["GCS_Moon_2000",DATUM["D_Moon_2000"]]"#;
        assert_eq!(wkt_crs_name(esri).as_deref(), Some("GCS_Moon_2000"));
        assert_eq!(wkt_crs_name("WGS 84 / UTM zone 33N"), None);
        assert_eq!(wkt_crs_name(r#"PROJCS["",X]"#), None);
    }
    use proptest::prelude::*;

    const MOON: f64 = 1_737_400.0;

    /// `from_gdal` against grids placed by hand: `(transform, anchor)` and the map
    /// position of the centres of pixels (0, 0), (1, 0) and (0, 1) worked out on paper.
    #[test]
    fn gdal_transforms_place_the_pixel_centres_worked_out_by_hand() {
        let close =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9;
        let (s, c) = (0.6, 0.8); // a rotation by atan2(0.6, 0.8) ≈ 36.87°
        let cases = [
            // North-up, 2 m × 3 m cells, corner at (1000, 5000): centre (0, 0) half a cell in.
            (
                [1000.0, 2.0, 0.0, 5000.0, 0.0, -3.0],
                PixelAnchor::Corner,
                [[1001.0, 4998.5], [1003.0, 4998.5], [1001.0, 4995.5]],
                [2.0, 3.0],
            ),
            // The same grid with its origin at the centre of pixel (0, 0) (PixelIsPoint).
            (
                [1001.0, 2.0, 0.0, 4998.5, 0.0, -3.0],
                PixelAnchor::Centre,
                [[1001.0, 4998.5], [1003.0, 4998.5], [1001.0, 4995.5]],
                [2.0, 3.0],
            ),
            // Rotated: columns step 5·(c, s), rows 4·(s, −c), corner (10, 20).
            // Centre (0, 0) = (10, 20) + 2.5·(0.8, 0.6) + 2·(0.6, −0.8) = (13.2, 19.9).
            (
                [10.0, 5.0 * c, 4.0 * s, 20.0, 5.0 * s, -4.0 * c],
                PixelAnchor::Corner,
                [[13.2, 19.9], [17.2, 22.9], [15.6, 16.7]],
                [5.0, 4.0],
            ),
            // A half turn (GDAL's grid rotated by 180°): columns west, rows north.
            (
                [0.0, -2.0, 0.0, 0.0, 0.0, 2.0],
                PixelAnchor::Corner,
                [[-1.0, 1.0], [-3.0, 1.0], [-1.0, 3.0]],
                [2.0, 2.0],
            ),
        ];
        for (gt, anchor, centres, cell) in cases {
            let grid = AffineFrame::from_gdal(gt, anchor).unwrap();
            assert!(close(grid.cell_m, cell), "{gt:?}: {:?}", grid.cell_m);
            let [x0, y0] = grid.origin_m;
            for ((i, j), want) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
                .into_iter()
                .zip(centres)
            {
                let p = grid.frame.to_map([x0 + i * cell[0], y0 + j * cell[1]]);
                assert!(
                    close(p, want),
                    "{gt:?} pixel ({i}, {j}): {p:?}, want {want:?}"
                );
            }
        }
        // North-up is the plain frame, the origin (E, −N) of the centre of pixel (0, 0).
        let grid =
            AffineFrame::from_gdal([1000.0, 2.0, 0.0, 5000.0, 0.0, -3.0], PixelAnchor::Corner)
                .unwrap();
        assert!(grid.frame.is_north_up());
        assert_eq!(grid.origin_m, [1001.0, -4998.5]);
    }

    #[test]
    fn gdal_transforms_that_shear_mirror_or_collapse_are_refused() {
        for (gt, word) in [
            // Rows along (1, −1), columns along (1, 0): 45° apart.
            ([0.0, 1.0, 1.0, 0.0, 0.0, -1.0], "sheared"),
            // South-up: rows run north.
            ([0.0, 1.0, 0.0, 0.0, 0.0, 1.0], "mirrored"),
            // Columns run west, rows south.
            ([0.0, -1.0, 0.0, 0.0, 0.0, -1.0], "mirrored"),
            ([0.0, 0.0, 0.0, 0.0, 0.0, -1.0], "non-zero length"),
            ([f64::NAN, 1.0, 0.0, 0.0, 0.0, -1.0], "finite"),
        ] {
            let err = AffineFrame::from_gdal(gt, PixelAnchor::Corner).unwrap_err();
            assert!(err.to_string().contains(word), "{gt:?}: {err}");
            assert!(matches!(
                err,
                TerrainError::InvalidParameter {
                    name: "transform",
                    ..
                }
            ));
        }
    }

    #[test]
    fn north_up_frame_is_e_minus_n() {
        let f = MapFrame::default();
        assert_eq!(f.map_to_dem([10.0, 20.0]).unwrap(), [10.0, -20.0]);
        assert_eq!(f.dem_to_map([10.0, -20.0]).unwrap(), [10.0, 20.0]);
    }

    #[test]
    fn pixel_axes_place_every_cell_centre_where_the_transform_does() {
        // 30° rotation, 2 m × 3 m cells, as rasterio's Affine.rotation(30) @ scale(2, -3).
        let (s, c) = 30f64.to_radians().sin_cos();
        let col = [2.0 * c, 2.0 * s];
        let row = [3.0 * s, -3.0 * c];
        let corner = [512_000.0, 4_100_000.0];
        let at = |i: f64, j: f64| {
            [
                corner[0] + i * col[0] + j * row[0],
                corner[1] + i * col[1] + j * row[1],
            ]
        };
        let g = AffineFrame::of_pixel_axes(col, row, at(0.5, 0.5)).unwrap();
        assert_eq!(g.cell_m, [2.0, 3.0]);
        for (i, j) in [(0.0, 0.0), (7.0, 3.0), (19.0, 11.0)] {
            let p_in_dem = [
                g.origin_m[0] + i * g.cell_m[0],
                g.origin_m[1] + j * g.cell_m[1],
            ];
            let got = g.frame.to_map(p_in_dem);
            let want = at(i + 0.5, j + 0.5);
            assert!((got[0] - want[0]).abs() < 1e-6 && (got[1] - want[1]).abs() < 1e-6);
        }
        // North-up is the plain frame, origin (E, −N) of the first centre.
        let n = AffineFrame::of_pixel_axes([2.0, 0.0], [0.0, -3.0], [11.0, 22.0]).unwrap();
        assert!(n.frame.is_north_up());
        assert_eq!(n.origin_m, [11.0, -22.0]);
        // Shear, mirror, zero and non-finite axes are refused.
        for (col, row) in [
            ([1.0, 0.0], [0.3, -1.0]),
            ([1.0, 0.0], [0.0, 1.0]),
            ([0.0, 0.0], [0.0, -1.0]),
            ([f64::NAN, 0.0], [0.0, -1.0]),
        ] {
            assert!(AffineFrame::of_pixel_axes(col, row, [0.0, 0.0]).is_err());
        }
    }

    #[test]
    fn strip_frame_keeps_handedness() {
        // Rows running south: x east, as north-up.
        let s = AffineFrame::along([5.0, 7.0], [0.0, -3.0]).unwrap();
        assert_eq!(s.x_axis_map, [1.0, 0.0]);
        assert_eq!(s.to_map([1.0, 2.0]), [6.0, 5.0]);
        // Rows running east: x north.
        let e = AffineFrame::along([0.0, 0.0], [2.0, 0.0]).unwrap();
        assert_eq!(e.x_axis_map, [0.0, 1.0]);
        assert!(AffineFrame::along([0.0, 0.0], [0.0, 0.0]).is_err());
    }

    #[test]
    fn aeqd_distances_from_centre_are_true_at_the_pole() {
        let p = Aeqd::new(-PI / 2.0, 0.0, MOON).unwrap();
        for (lat_deg, lon_deg) in [(-89.0, 0.0), (-88.5, 123.0), (-85.0, -170.0), (-60.0, 45.0)] {
            let (lat, lon) = (f64::to_radians(lat_deg), f64::to_radians(lon_deg));
            let (e, n) = p.forward(lat, lon);
            let gc = great_circle_m((-PI / 2.0, 0.0), (lat, lon), MOON);
            assert!(
                (e.hypot(n) - gc).abs() < 1e-6 * gc.max(1.0),
                "{lat_deg} {lon_deg}"
            );
            let (lat2, lon2) = p.inverse(e, n).unwrap();
            assert!((lat2 - lat).abs() < 1e-12);
            assert!(great_circle_m((lat, lon), (lat2, lon2), MOON) < 1e-6);
        }
        assert!(p.inverse(PI * MOON * 1.01, 0.0).is_err());
    }

    #[test]
    fn body_names() {
        assert_eq!(body_radius_m("MOON"), Some(1_737_400.0));
        assert_eq!(body_in_text("GCS_Mars_2000"), Some("mars"));
        assert_eq!(body_in_text("Moon 2000 (IAU)"), Some("moon"));
        assert_eq!(body_in_text("WGS 84"), None);
        assert_eq!(body_radius_m("Arrakis"), None);
    }

    proptest! {
        /// The AEQD plane distance between two points bounds the great-circle distance
        /// from above and is at most (1 + largest scale error) times it: the inverse map
        /// never stretches (scales 1 and c / sin c ≥ 1), the forward map stretches by at
        /// most the largest azimuthal scale along the arc.
        #[test]
        fn plane_distance_brackets_great_circle(
            lat0 in -90.0f64..90.0, lon0 in -180.0f64..180.0,
            de in -3.0f64..3.0, dn in -3.0f64..3.0, de2 in -3.0f64..3.0, dn2 in -3.0f64..3.0,
        ) {
            let p = Aeqd::new(lat0.to_radians(), lon0.to_radians(), MOON).unwrap();
            let km = 1000.0 * 30.0; // points within ~130 km of the centre
            let (a, b) = ((de * km, dn * km), (de2 * km, dn2 * km));
            let ga = p.inverse(a.0, a.1).unwrap();
            let gb = p.inverse(b.0, b.1).unwrap();
            let gc = great_circle_m(ga, gb, MOON);
            let plane = (a.0 - b.0).hypot(a.1 - b.1);
            let err = p.scale_error(a.0, a.1).max(p.scale_error(b.0, b.1));
            prop_assert!(gc <= plane * (1.0 + 1e-9) + 1e-6, "gc {gc} plane {plane}");
            prop_assert!(plane <= gc * (1.0 + err) * (1.0 + 1e-9) + 1e-6, "gc {gc} plane {plane} err {err}");
        }
    }
}
