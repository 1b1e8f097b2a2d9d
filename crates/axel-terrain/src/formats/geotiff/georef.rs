//! The georeference of a `GeoTIFF`: pixel scale, tie point or transformation (rotated
//! grids included), and the `GeoKey`s (projected in metres, or geographic in degrees with
//! the body's axes and name).
//!
//! May touch: the `tiff` crate's decoder (tags only).

use std::io::{Read, Seek};
use std::path::Path;

use tiff::decoder::Decoder;
use tiff::tags::Tag;

use super::{
    KEY_LINEAR_UNITS, KEY_MODEL_TYPE, KEY_PROJECTED_CS_TYPE, KEY_RASTER_TYPE, LINEAR_METRE,
    MODEL_GEOGRAPHIC, RASTER_PIXEL_IS_POINT, USER_DEFINED, malformed, tiff_err, unsupported,
};
use crate::error::Result;
use crate::geographic::Body;
use crate::georef::{Aeqd, AffineFrame, MapFrame, PixelAnchor, body_in_text, wkt_crs_name};

/// Cell size and origin from the `GeoTIFF` tags.
pub(super) enum Georef {
    /// A projected grid in metres.
    Metric {
        /// Cell size [x, y], metres.
        cell_m: [f64; 2],
        /// Centre of cell (0, 0) in the DEM frame (module doc of `formats`).
        origin_m: [f64; 2],
        /// DEM frame to map.
        frame: MapFrame,
        /// `ProjectedCSTypeGeoKey`: the projected CRS's EPSG code, when given (not
        /// user-defined).
        epsg: Option<u16>,
        /// The CRS's name from the citation keys (`PCSCitation`, `GTCitation`; a WKT in
        /// them gives its name).
        name: Option<String>,
        /// A user-defined azimuthal equidistant projection on a sphere (what a strip of a
        /// geographic grid is written in), when the keys give one.
        plane: Option<Aeqd>,
    },
    /// A latitude/longitude grid.
    Geographic {
        /// Longitude of cell (0, 0)'s centre, degrees.
        lon0_deg: f64,
        /// Latitude of cell (0, 0)'s centre, degrees.
        lat0_deg: f64,
        /// Steps [east, south], degrees.
        cell_deg: [f64; 2],
        /// The body.
        body: Body,
        /// The CRS's name from `GeogCitation` or `GTCitation`.
        name: Option<String>,
    },
}

/// The `GeoKey` directory with its double and ASCII parameters.
struct GeoKeys {
    keys: Vec<u16>,
    doubles: Vec<f64>,
    ascii: String,
}

impl GeoKeys {
    /// The (location, count, value) of key `id`.
    fn entry(&self, id: u16) -> Option<(u16, u16, u16)> {
        // Header of 4 shorts, then (KeyID, TIFFTagLocation, Count, Value) quadruples.
        self.keys
            .get(4..)?
            .chunks_exact(4)
            .find(|k| k[0] == id)
            .map(|k| (k[1], k[2], k[3]))
    }

    /// A short value stored inline.
    fn short(&self, id: u16) -> Option<u16> {
        self.entry(id).filter(|e| e.0 == 0).map(|e| e.2)
    }

    /// A double value from `GeoDoubleParams`.
    fn double(&self, id: u16) -> Option<f64> {
        let (loc, _, idx) = self.entry(id)?;
        (loc == 34736)
            .then(|| self.doubles.get(idx as usize).copied())
            .flatten()
            .filter(|v| v.is_finite())
    }

    /// An ASCII value from `GeoAsciiParams` ('|' ends it).
    fn text(&self, id: u16) -> Option<String> {
        let (loc, count, idx) = self.entry(id)?;
        if loc != 34737 {
            return None;
        }
        let start = idx as usize;
        let end = start.checked_add(count as usize)?.min(self.ascii.len());
        let s = self.ascii.get(start..end)?;
        Some(s.trim_end_matches(['|', '\0']).to_owned())
    }
}

/// `GeoKey`s of the geographic model.
const KEY_GT_CITATION: u16 = 1026;
const KEY_GEOGRAPHIC_TYPE: u16 = 2048;
const KEY_GEOG_CITATION: u16 = 2049;
const KEY_GEOG_ANGULAR_UNITS: u16 = 2054;
const KEY_GEOG_SEMI_MAJOR: u16 = 2057;
const KEY_GEOG_SEMI_MINOR: u16 = 2058;
const KEY_GEOG_INV_FLATTENING: u16 = 2059;
/// EPSG code of the degree (`Angular_Degree`).
const ANGULAR_DEGREE: u16 = 9102;

/// The body of a geographic `GeoTIFF`: EPSG Earth datums, or the semi-axes and citation of
/// a user-defined (planetary) geographic CRS.
fn geographic_body(k: &GeoKeys) -> Body {
    let name = [KEY_GEOG_CITATION, KEY_GT_CITATION]
        .into_iter()
        .filter_map(|id| k.text(id))
        .find_map(|t| body_in_text(&t).map(str::to_owned));
    let axes = Body::of_ellipsoid(
        k.double(KEY_GEOG_SEMI_MAJOR),
        k.double(KEY_GEOG_SEMI_MINOR),
        k.double(KEY_GEOG_INV_FLATTENING),
    );
    match (k.short(KEY_GEOGRAPHIC_TYPE), axes.semi_major_m) {
        // WGS 84, NAD83, ETRS89 (GRS 1980 and WGS 84 differ by 0.1 mm in b).
        (Some(4326 | 4269 | 4258), None) => Body {
            name: Some("Earth".to_owned()),
            ..Body::of_ellipsoid(Some(6_378_137.0), None, Some(298.257_223_563))
        },
        _ => Body { name, ..axes },
    }
}

/// Reads `ModelPixelScale`, `ModelTiepoint` / `ModelTransformation` and the `GeoKeys`.
///
/// Long (about 140 lines) on purpose: the three georeferencing tags and the GeoKey directory
/// read from one decoder in turn, each refusal naming its key; the affine frame itself is
/// built by `AffineFrame::from_gdal`, the body by `body_of`.
pub(super) fn read_georef<R: Read + Seek>(dec: &mut Decoder<R>, path: &Path) -> Result<Georef> {
    let e = |err| tiff_err(path, err);
    let f64s = |dec: &mut Decoder<R>, tag| -> Result<Option<Vec<f64>>> {
        dec.find_tag(tag)
            .map_err(e)?
            .map(|v| v.into_f64_vec().map_err(e))
            .transpose()
    };
    let keys: Vec<u16> = dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(e)?
        .map(|v| v.into_u16_vec().map_err(e))
        .transpose()?
        .unwrap_or_default();
    let doubles = f64s(dec, Tag::GeoDoubleParamsTag)?.unwrap_or_default();
    let ascii = match dec.find_tag(Tag::GeoAsciiParamsTag).map_err(e)? {
        Some(v) => v.into_string().map_err(e)?,
        None => String::new(),
    };
    let k = GeoKeys {
        keys,
        doubles,
        ascii,
    };
    let geographic = k.short(KEY_MODEL_TYPE) == Some(MODEL_GEOGRAPHIC);
    if geographic {
        if let Some(units) = k.short(KEY_GEOG_ANGULAR_UNITS)
            && units != ANGULAR_DEGREE
        {
            return Err(unsupported(
                path,
                format!("angular units EPSG:{units} (only degrees, EPSG:9102, are read)"),
            ));
        }
    } else if let Some(units) = k.short(KEY_LINEAR_UNITS)
        && units != LINEAR_METRE
    {
        return Err(unsupported(
            path,
            format!("linear units EPSG:{units} (only metres, EPSG:9001, are read)"),
        ));
    }
    let anchor = if k.short(KEY_RASTER_TYPE) == Some(RASTER_PIXEL_IS_POINT) {
        PixelAnchor::Centre
    } else {
        PixelAnchor::Corner
    };
    let half = match anchor {
        PixelAnchor::Centre => 0.0,
        PixelAnchor::Corner => 0.5,
    };

    let scale = f64s(dec, Tag::ModelPixelScaleTag)?;
    let tie = f64s(dec, Tag::ModelTiepointTag)?;
    let transform = f64s(dec, Tag::ModelTransformationTag)?;
    let (sx, sy, tie) = match (scale, tie, transform) {
        (Some(s), tie, _) => {
            if s.len() < 2 {
                return Err(malformed(path, "ModelPixelScale has fewer than 2 values"));
            }
            let tie = match tie {
                Some(t) if t.len() >= 6 => Some([t[0], t[1], t[3], t[4]]),
                Some(_) => return Err(malformed(path, "ModelTiepoint has fewer than 6 values")),
                None => None,
            };
            (s[0], s[1], tie)
        }
        (None, _, Some(m)) => {
            if m.len() < 16 {
                return Err(malformed(
                    path,
                    "ModelTransformation has fewer than 16 values",
                ));
            }
            if !m.iter().all(|v| v.is_finite()) {
                return Err(malformed(path, "ModelTransformation is not finite"));
            }
            if m[1] != 0.0 || m[4] != 0.0 {
                if geographic {
                    return Err(unsupported(path, "rotated geographic grid"));
                }
                // A rotated grid, columns and rows along the pixel axes: x = m0·i + m1·j +
                // m3, y = m4·i + m5·j + m7, a GDAL geotransform in another order.
                let grid = AffineFrame::from_gdal([m[3], m[0], m[1], m[7], m[4], m[5]], anchor)
                    .map_err(|e| unsupported(path, format!("ModelTransformation {e}")))?;
                return Ok(Georef::Metric {
                    cell_m: grid.cell_m,
                    origin_m: grid.origin_m,
                    frame: MapFrame::Affine(grid.frame),
                    epsg: projected_epsg(&k),
                    name: crs_name(&k, false),
                    plane: aeqd_plane(&k),
                });
            }
            (m[0], -m[5], Some([0.0, 0.0, m[3], m[7]]))
        }
        (None, Some(_), None) => {
            return Err(malformed(path, "ModelTiepoint without ModelPixelScale"));
        }
        (None, None, None) => (1.0, 1.0, None),
    };
    if sx < 0.0 && sy < 0.0 && !geographic {
        // Both scales negative: a half turn (how GDAL writes a grid rotated by 180°).
        let Some([i, j, x, y]) = tie else {
            return Err(malformed(path, "negative pixel scales without a tie point"));
        };
        let centre00 = [x + (half - i) * sx, y - (half - j) * sy];
        let grid = AffineFrame::of_pixel_axes([sx, 0.0], [0.0, -sy], centre00)
            .map_err(|e| unsupported(path, format!("ModelPixelScale {e}")))?;
        return Ok(Georef::Metric {
            cell_m: grid.cell_m,
            origin_m: grid.origin_m,
            frame: MapFrame::Affine(grid.frame),
            epsg: projected_epsg(&k),
            name: crs_name(&k, false),
            plane: aeqd_plane(&k),
        });
    }
    if sy < 0.0 {
        return Err(unsupported(path, "south-up grid (negative y pixel scale)"));
    }
    let centre00 = tie.map(|[i, j, x, y]| (x + (half - i) * sx, y - (half - j) * sy));
    if geographic {
        let Some((lon0, lat0)) = centre00 else {
            return Err(malformed(
                path,
                "geographic grid without a tie point or transformation",
            ));
        };
        return Ok(Georef::Geographic {
            lon0_deg: lon0,
            lat0_deg: lat0,
            cell_deg: [sx, sy],
            body: geographic_body(&k),
            name: crs_name(&k, true),
        });
    }
    let origin_m = match centre00 {
        None => [0.0, 0.0],
        Some((easting, northing)) => [easting, -northing],
    };
    Ok(Georef::Metric {
        cell_m: [sx, sy],
        origin_m,
        frame: MapFrame::default(),
        epsg: projected_epsg(&k),
        name: crs_name(&k, false),
        plane: aeqd_plane(&k),
    })
}

/// `GeoKey`s of a user-defined projection.
const KEY_PROJ_COORD_TRANS: u16 = 3075;
const KEY_PROJ_NAT_ORIGIN_LONG: u16 = 3080;
const KEY_PROJ_NAT_ORIGIN_LAT: u16 = 3081;
const KEY_PROJ_FALSE_EASTING: u16 = 3082;
const KEY_PROJ_FALSE_NORTHING: u16 = 3083;
const KEY_PROJ_CENTER_LONG: u16 = 3088;
const KEY_PROJ_CENTER_LAT: u16 = 3089;
/// `CT_AzimuthalEquidistant`.
const CT_AZIMUTHAL_EQUIDISTANT: u16 = 12;

/// The azimuthal equidistant projection the keys define, when they define one on a sphere
/// (semi-minor axis equal to the semi-major, or inverse flattening 0) with no false
/// easting or northing: its centre (`ProjCenterLat/Long`, else `ProjNatOriginLat/Long`)
/// and radius. Anything else is `None` (the grid's metres are kept, the link to lon/lat
/// is not).
fn aeqd_plane(k: &GeoKeys) -> Option<Aeqd> {
    if k.short(KEY_PROJ_COORD_TRANS) != Some(CT_AZIMUTHAL_EQUIDISTANT) {
        return None;
    }
    let a = k.double(KEY_GEOG_SEMI_MAJOR)?;
    let sphere = match (
        k.double(KEY_GEOG_SEMI_MINOR),
        k.double(KEY_GEOG_INV_FLATTENING),
    ) {
        (Some(b), _) => (a - b).abs() <= 1e-9 * a,
        (None, Some(inv_f)) => inv_f == 0.0,
        (None, None) => true,
    };
    let offset = [KEY_PROJ_FALSE_EASTING, KEY_PROJ_FALSE_NORTHING]
        .into_iter()
        .any(|id| k.double(id).is_some_and(|v| v != 0.0));
    if !sphere || offset {
        return None;
    }
    let lat = k
        .double(KEY_PROJ_CENTER_LAT)
        .or_else(|| k.double(KEY_PROJ_NAT_ORIGIN_LAT))?;
    let lon = k
        .double(KEY_PROJ_CENTER_LONG)
        .or_else(|| k.double(KEY_PROJ_NAT_ORIGIN_LONG))?;
    Aeqd::new(lat.to_radians(), lon.to_radians(), a).ok()
}

/// `PCSCitationGeoKey`.
const KEY_PCS_CITATION: u16 = 3073;

/// The CRS's name from the citation keys: a projected grid's `PCSCitation`, else its
/// `GTCitation`; a geographic grid's `GeogCitation`, else `GTCitation`. A citation holding
/// a WKT gives the WKT's name; GDAL's "unnamed" and "unknown" count as none.
fn crs_name(k: &GeoKeys, geographic: bool) -> Option<String> {
    let ids = if geographic {
        [KEY_GEOG_CITATION, KEY_GT_CITATION]
    } else {
        [KEY_PCS_CITATION, KEY_GT_CITATION]
    };
    ids.into_iter()
        .filter_map(|id| k.text(id))
        .map(|t| wkt_crs_name(&t).unwrap_or_else(|| t.trim().to_owned()))
        .find(|t| {
            !t.is_empty() && !matches!(t.to_ascii_lowercase().as_str(), "unnamed" | "unknown")
        })
}

/// `ProjectedCSTypeGeoKey` (3072): an EPSG code, not 0 (undefined) or 32767 (user-defined).
fn projected_epsg(k: &GeoKeys) -> Option<u16> {
    k.short(KEY_PROJECTED_CS_TYPE)
        .filter(|&c| c != 0 && c != USER_DEFINED)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::Raster;
    use crate::formats::geotiff::read::read;
    use crate::formats::geotiff::test_support::tiff_with;

    #[test]
    fn geographic_moon_and_wgs84_grids_are_read() {
        let data: Vec<f32> = (0..12).map(|i| i as f32).collect();
        // A user-defined lunar geographic CRS: GeogCitation + semi-major axis.
        let ascii = "GCS_Moon_2000|";
        let keys: [u16; 20] = [
            1,
            1,
            0,
            4,
            KEY_MODEL_TYPE,
            0,
            1,
            2,
            KEY_RASTER_TYPE,
            0,
            1,
            1,
            KEY_GEOG_CITATION,
            34737,
            ascii.len() as u16,
            0,
            KEY_GEOG_SEMI_MAJOR,
            34736,
            1,
            0,
        ];
        let bytes = tiff_with(4, 3, &data, &|e| {
            e.write_tag(Tag::ModelPixelScaleTag, &[0.5f64, 0.25, 0.0][..])
                .unwrap();
            e.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, 10.0, -80.0, 0.0][..],
            )
            .unwrap();
            e.write_tag(Tag::GeoKeyDirectoryTag, &keys[..]).unwrap();
            e.write_tag(Tag::GeoDoubleParamsTag, &[1_737_400.0f64][..])
                .unwrap();
            e.write_tag(Tag::GeoAsciiParamsTag, ascii).unwrap();
        });
        let Raster::Geographic(g) = read(&bytes, Path::new("moon.tif")).unwrap() else {
            panic!("geographic")
        };
        assert_eq!((g.width(), g.height()), (4, 3));
        assert_eq!(g.cell_deg(), [0.5, 0.25]);
        assert!((g.lon_deg(0) - 10.25).abs() < 1e-12 && (g.lat_deg(0) + 80.125).abs() < 1e-12);
        assert_eq!(g.body().name.as_deref(), Some("moon"));
        assert_eq!(g.body().semi_major_m, Some(1_737_400.0));
        // EPSG:4326 without axes: the WGS 84 ellipsoid.
        let keys: [u16; 12] = [
            1,
            1,
            0,
            2,
            KEY_MODEL_TYPE,
            0,
            1,
            2,
            KEY_GEOGRAPHIC_TYPE,
            0,
            1,
            4326,
        ];
        let bytes = tiff_with(4, 3, &data, &|e| {
            e.write_tag(Tag::ModelPixelScaleTag, &[0.5f64, 0.25, 0.0][..])
                .unwrap();
            e.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, 10.0, 45.0, 0.0][..],
            )
            .unwrap();
            e.write_tag(Tag::GeoKeyDirectoryTag, &keys[..]).unwrap();
        });
        let Raster::Geographic(g) = read(&bytes, Path::new("wgs.tif")).unwrap() else {
            panic!("geographic")
        };
        assert_eq!(g.body().semi_major_m, Some(6_378_137.0));
        assert!(g.body().semi_minor_m.unwrap() < 6_357_000.0);
    }

    #[test]
    fn negative_pixel_scales_are_a_half_turn() {
        let data: Vec<f32> = (0..12).map(|i| i as f32).collect();
        // x = 1000 − 2·(i − 0), y = 5000 + 3·(j − 0) at pixel corners (i, j): turned by 180°.
        let bytes = tiff_with(4, 3, &data, &|e| {
            e.write_tag(Tag::ModelPixelScaleTag, &[-2.0f64, -3.0, 0.0][..])
                .unwrap();
            e.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, 1000.0, 5000.0, 0.0][..],
            )
            .unwrap();
        });
        let Raster::Metric(dem) = read(&bytes, Path::new("turned.tif")).unwrap() else {
            panic!("metric")
        };
        assert_eq!((dem.cell_x_m(), dem.cell_y_m()), (2.0, 3.0));
        for (i, j) in [(0usize, 0usize), (3, 2), (1, 2)] {
            let p = [dem.x_m(i), dem.y_m(j)];
            let want = [
                1000.0 - 2.0 * (i as f64 + 0.5),
                5000.0 + 3.0 * (j as f64 + 0.5),
            ];
            let got = dem.dem_to_map(p).unwrap();
            assert!((got[0] - want[0]).abs() < 1e-9 && (got[1] - want[1]).abs() < 1e-9);
        }
    }
}
