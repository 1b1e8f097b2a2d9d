//! Writing with the `tiff` crate: f32 DEMs (north-up tie point, or a rotated
//! `ModelTransformation`), u32 label grids; `BigTIFF` past 3.9 GB.
//!
//! May touch: the `tiff` crate; files only through the caller.

use std::io::Cursor;
use std::path::Path;

use tiff::encoder::colortype::{ColorType, Gray32, Gray32Float};
use tiff::encoder::{TiffEncoder, TiffKind, TiffKindBig, TiffKindStandard};
use tiff::tags::Tag;
use tiff::{TiffError, TiffResult};

use super::{
    CLASSIC_MAX_BYTES, FORMAT, KEY_LINEAR_UNITS, KEY_MODEL_TYPE, KEY_PROJECTED_CS_TYPE,
    KEY_RASTER_TYPE, LINEAR_METRE, TiffCompression, USER_DEFINED,
};
use crate::dem::Dem;
use crate::detect::LabelSink;
use crate::error::{Result, TerrainError};
use crate::formats::{heights_filled, map_centre0, pick_nodata, write_file};
use crate::georef::MapFrame;

/// The `GeoTIFF` tags shared by the writers: pixel scale, tie point (`PixelIsArea`) and keys.
fn write_georef<W: std::io::Write + std::io::Seek, K: TiffKind>(
    enc: &mut tiff::encoder::DirectoryEncoder<'_, W, K>,
    dem: &Dem,
) -> TiffResult<()> {
    let (sx, sy) = (dem.cell_x_m(), dem.cell_y_m());
    match dem.map_frame() {
        MapFrame::Affine(f) if !f.is_north_up() => {
            // Pixel (I, J) (corner-based, PixelIsArea) to map: DEM frame
            // (ox + (I − ½) sx, oy + (J − ½) sy), then the frame's rotation.
            let [ox, oy] = dem.origin_m();
            let (x, y) = (f.x_axis_map, f.y_axis_map);
            let t = f.to_map([ox - 0.5 * sx, oy - 0.5 * sy]);
            let m: [f64; 16] = [
                sx * x[0],
                sy * y[0],
                0.0,
                t[0],
                sx * x[1],
                sy * y[1],
                0.0,
                t[1],
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
            ];
            enc.write_tag(Tag::ModelTransformationTag, &m[..])?;
        }
        // North-up, and grids resampled from geographic ones (written in their local
        // azimuthal-equidistant metres, that projection named in the GeoKeys).
        _ => {
            let (easting, northing) = map_centre0(dem);
            enc.write_tag(Tag::ModelPixelScaleTag, &[sx, sy, 0.0][..])?;
            enc.write_tag(
                Tag::ModelTiepointTag,
                &[0.0, 0.0, 0.0, easting - 0.5 * sx, northing + 0.5 * sy, 0.0][..],
            )?;
        }
    }
    let tags = geo_keys(dem);
    enc.write_tag(Tag::GeoKeyDirectoryTag, &tags.keys[..])?;
    if !tags.doubles.is_empty() {
        enc.write_tag(Tag::GeoDoubleParamsTag, &tags.doubles[..])?;
    }
    if !tags.ascii.is_empty() {
        enc.write_tag(Tag::GeoAsciiParamsTag, tags.ascii.as_str())?;
    }
    Ok(())
}

/// The `GeoKey` directory of a DEM with its double and ASCII parameters (the
/// `GeoDoubleParams` and `GeoAsciiParams` tags; empty when no key needs them).
pub(super) struct GeoKeyTags {
    pub keys: Vec<u16>,
    pub doubles: Vec<f64>,
    pub ascii: String,
}

/// `GeoKey`s written beside the basic ones.
const KEY_GT_CITATION: u16 = 1026;
const KEY_GEOGRAPHIC_TYPE: u16 = 2048;
const KEY_GEOG_CITATION: u16 = 2049;
const KEY_GEOG_DATUM: u16 = 2050;
const KEY_GEOG_PRIME_MERIDIAN: u16 = 2051;
const KEY_GEOG_ANGULAR_UNITS: u16 = 2054;
const KEY_GEOG_ELLIPSOID: u16 = 2056;
const KEY_GEOG_SEMI_MAJOR: u16 = 2057;
const KEY_GEOG_SEMI_MINOR: u16 = 2058;
const KEY_PCS_CITATION: u16 = 3073;
const KEY_PROJECTION: u16 = 3074;
const KEY_PROJ_COORD_TRANS: u16 = 3075;
const KEY_PROJ_FALSE_EASTING: u16 = 3082;
const KEY_PROJ_FALSE_NORTHING: u16 = 3083;
const KEY_PROJ_CENTER_LONG: u16 = 3088;
const KEY_PROJ_CENTER_LAT: u16 = 3089;
/// `CT_AzimuthalEquidistant` of the GeoTIFF specification's coordinate transformations.
const CT_AZIMUTHAL_EQUIDISTANT: u16 = 12;
/// Greenwich (EPSG:8901) and the degree (EPSG:9102).
const GREENWICH: u16 = 8901;
const ANGULAR_DEGREE: u16 = 9102;

/// The `GeoKey` directory of `dem`: version 1.1.0, projected model, PixelIsArea, metres;
/// the projected CRS's EPSG code when the DEM has one; a user-defined azimuthal
/// equidistant projection on its sphere when its map is such a plane (a grid resampled
/// from a geographic one, or a strip of it); the CRS's name as a citation when it has one (else none: a CRS not
/// named). Keys in ascending order, as the specification asks.
pub(super) fn geo_keys(dem: &Dem) -> GeoKeyTags {
    // One ASCII value per key, '|' ending it (the count includes the '|').
    fn citation(id: u16, s: &str, ascii: &mut String) -> [u16; 4] {
        let clean: String = s.chars().filter(|c| c.is_ascii() && *c != '|').collect();
        let at = ascii.len() as u16;
        ascii.push_str(&clean);
        ascii.push('|');
        [id, 34737, (clean.len() + 1) as u16, at]
    }
    let mut doubles: Vec<f64> = Vec::new();
    let mut double = |id: u16, v: f64| -> [u16; 4] {
        doubles.push(v);
        [id, 34736, 1, (doubles.len() - 1) as u16]
    };
    let mut ascii = String::new();
    let mut entries: Vec<[u16; 4]> = vec![[KEY_MODEL_TYPE, 0, 1, 1], [KEY_RASTER_TYPE, 0, 1, 1]];
    // A grid resampled from a geographic one is written in its azimuthal equidistant
    // plane's metres (DEM frame = (E, -N)): that plane is its CRS, named after it.
    let (plane, name) = match dem.map_frame() {
        MapFrame::Geographic(p) => (Some(*p), Some(crate::strip::aeqd_name(p))),
        MapFrame::Affine(_) => (
            dem.local_plane()
                .copied()
                .filter(|_| dem.crs_epsg().is_none()),
            dem.crs_name().map(str::to_owned),
        ),
    };
    if let Some(name) = &name {
        entries.push(citation(KEY_GT_CITATION, name, &mut ascii));
    }
    if let Some(p) = plane {
        entries.push([KEY_GEOGRAPHIC_TYPE, 0, 1, USER_DEFINED]);
        let sphere = format!("sphere of radius {} m", p.radius_m);
        entries.push(citation(KEY_GEOG_CITATION, &sphere, &mut ascii));
        entries.push([KEY_GEOG_DATUM, 0, 1, USER_DEFINED]);
        entries.push([KEY_GEOG_PRIME_MERIDIAN, 0, 1, GREENWICH]);
        entries.push([KEY_GEOG_ANGULAR_UNITS, 0, 1, ANGULAR_DEGREE]);
        entries.push([KEY_GEOG_ELLIPSOID, 0, 1, USER_DEFINED]);
        for (id, v) in [
            (KEY_GEOG_SEMI_MAJOR, p.radius_m),
            (KEY_GEOG_SEMI_MINOR, p.radius_m),
        ] {
            entries.push(double(id, v));
        }
        entries.push([KEY_PROJECTED_CS_TYPE, 0, 1, USER_DEFINED]);
        if let Some(name) = &name {
            entries.push(citation(KEY_PCS_CITATION, name, &mut ascii));
        }
        entries.push([KEY_PROJECTION, 0, 1, USER_DEFINED]);
        entries.push([KEY_PROJ_COORD_TRANS, 0, 1, CT_AZIMUTHAL_EQUIDISTANT]);
    } else if let Some(epsg) = dem.crs_epsg() {
        entries.push([KEY_PROJECTED_CS_TYPE, 0, 1, epsg]);
    }
    entries.push([KEY_LINEAR_UNITS, 0, 1, LINEAR_METRE]);
    if let Some(p) = plane {
        for (id, v) in [
            (KEY_PROJ_FALSE_EASTING, 0.0),
            (KEY_PROJ_FALSE_NORTHING, 0.0),
            (KEY_PROJ_CENTER_LONG, p.lon0_rad.to_degrees()),
            (KEY_PROJ_CENTER_LAT, p.lat0_rad.to_degrees()),
        ] {
            entries.push(double(id, v));
        }
    }
    let mut keys = vec![1, 1, 0, entries.len() as u16];
    keys.extend(entries.into_iter().flatten());
    GeoKeyTags {
        keys,
        doubles,
        ascii,
    }
}

/// Encodes one image of colour type `C` with the georeference of `dem`.
fn encode<C: ColorType, K: TiffKind>(
    dem: &Dem,
    data: &[C::Inner],
    nodata: Option<String>,
    compression: TiffCompression,
) -> TiffResult<Vec<u8>>
where
    [C::Inner]: tiff::encoder::TiffValue,
{
    let mut out = Cursor::new(Vec::with_capacity(std::mem::size_of_val(data) + 4096));
    {
        let mut enc =
            TiffEncoder::<_, K>::new_generic(&mut out)?.with_compression(compression.to_tiff());
        let mut img = enc.new_image::<C>(dem.width() as u32, dem.height() as u32)?;
        write_georef(img.encoder(), dem)?;
        if let Some(nd) = nodata {
            img.encoder().write_tag(Tag::GdalNodata, nd.as_str())?;
        }
        img.write_data(data)?;
    }
    Ok(out.into_inner())
}

/// Refuses DEMs whose dimensions a TIFF cannot hold.
pub(super) fn check_tiff_dims(dem: &Dem, path: &Path) -> Result<()> {
    if u32::try_from(dem.width()).is_err() || u32::try_from(dem.height()).is_err() {
        return Err(TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format: FORMAT,
            reason: format!(
                "{} x {} exceeds TIFF's 32-bit dimensions",
                dem.width(),
                dem.height()
            ),
        });
    }
    Ok(())
}

/// A TIFF encoder error while writing `path`.
fn write_err(path: &Path, e: &TiffError) -> TerrainError {
    TerrainError::CannotWrite {
        path: path.to_path_buf(),
        format: FORMAT,
        reason: e.to_string(),
    }
}

/// The bytes of an f32 `GeoTIFF` of `dem` (holes written as a `GDAL_NODATA` value).
pub(crate) fn encode_f32(dem: &Dem, compression: TiffCompression, path: &Path) -> Result<Vec<u8>> {
    check_tiff_dims(dem, path)?;
    let nodata = pick_nodata(dem);
    let filled;
    let data: &[f32] = match nodata {
        Some(nd) => {
            filled = heights_filled(dem, nd);
            &filled
        }
        None => dem.heights(),
    };
    let nd = nodata.map(|v| f64::from(v).to_string());
    let r = if dem.len() * 4 > CLASSIC_MAX_BYTES {
        encode::<Gray32Float, TiffKindBig>(dem, data, nd, compression)
    } else {
        encode::<Gray32Float, TiffKindStandard>(dem, data, nd, compression)
    };
    r.map_err(|e| write_err(path, &e))
}

/// Writes `dem` as a single-band f32 `GeoTIFF` with `ModelPixelScale`, `ModelTiepoint`
/// (`PixelIsArea`), `GeoKeys` and, when it has holes, `GDAL_NODATA`.
pub fn write_geotiff(dem: &Dem, path: &Path, compression: TiffCompression) -> Result<()> {
    let bytes = encode_f32(dem, compression, path)?;
    write_file(path, &bytes)
}

/// Writes a u32 label grid (e.g. obstacle groups) with the size and georeference of the
/// DEM `like`, as a Deflate-compressed `GeoTIFF`.
pub fn write_label_geotiff(labels: &[u32], like: &Dem, path: &Path) -> Result<()> {
    check_tiff_dims(like, path)?;
    if labels.len() != like.len() {
        return Err(TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format: FORMAT,
            reason: format!(
                "{} labels for a {} x {} grid",
                labels.len(),
                like.width(),
                like.height()
            ),
        });
    }
    let r = if like.len() * 4 > CLASSIC_MAX_BYTES {
        encode::<Gray32, TiffKindBig>(like, labels, None, TiffCompression::Deflate)
    } else {
        encode::<Gray32, TiffKindStandard>(like, labels, None, TiffCompression::Deflate)
    };
    let bytes = r.map_err(|e| write_err(path, &e))?;
    write_file(path, &bytes)
}

/// Writes a u32 label grid of `height` rows, with the width and georeference of `like` (a
/// DEM of the grid's first rows), as [`write_label_geotiff`] writes it (Deflate strips of
/// the same size), the rows arriving in raster order through the sink `produce` is given:
/// each strip is compressed and written as soon as its rows are in, so the grid is never
/// held whole. The file is removed again when `produce` fails or leaves rows missing.
pub(crate) fn write_label_geotiff_streamed(
    like: &Dem,
    height: usize,
    path: &Path,
    produce: &mut dyn FnMut(&mut dyn LabelSink) -> Result<()>,
) -> Result<()> {
    let w = like.width();
    if u32::try_from(w).is_err() || u32::try_from(height).is_err() {
        return Err(TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format: FORMAT,
            reason: format!("a TIFF cannot hold {w} x {height} pixels"),
        });
    }
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let big = w.saturating_mul(height).saturating_mul(4) > CLASSIC_MAX_BYTES;
    let r = if big {
        stream_labels::<TiffKindBig>(like, height, &mut out, path, produce)
    } else {
        stream_labels::<TiffKindStandard>(like, height, &mut out, path, produce)
    }
    .and_then(|()| {
        use std::io::Write;
        out.flush().map_err(io)
    });
    if r.is_err() {
        drop(out);
        let _ = std::fs::remove_file(path);
    }
    r
}

/// The strips of [`write_label_geotiff_streamed`] into `out`: the tags of
/// [`write_label_geotiff`]'s image (strips of about 1 MB, Deflate at the fast level), each
/// strip compressed here as its rows come in.
fn stream_labels<K: TiffKind>(
    like: &Dem,
    height: usize,
    out: &mut std::io::BufWriter<std::fs::File>,
    path: &Path,
    produce: &mut dyn FnMut(&mut dyn LabelSink) -> Result<()>,
) -> Result<()> {
    use tiff::tags::{CompressionMethod, PhotometricInterpretation, Predictor, ResolutionUnit};
    let e = |err: TiffError| write_err(path, &err);
    let w = like.width();
    let mut enc = TiffEncoder::<_, K>::new_generic(out).map_err(e)?;
    let mut dir = enc.image_directory().map_err(e)?;
    let rows_per_strip = 1_000_000usize.div_ceil(w * 4);
    let tags = |dir: &mut tiff::encoder::DirectoryEncoder<'_, _, K>| -> TiffResult<()> {
        dir.write_tag(Tag::ImageWidth, w as u32)?;
        dir.write_tag(Tag::ImageLength, height as u32)?;
        dir.write_tag(Tag::Compression, CompressionMethod::Deflate.to_u16())?;
        dir.write_tag(Tag::Predictor, Predictor::None.to_u16())?;
        dir.write_tag(
            Tag::PhotometricInterpretation,
            PhotometricInterpretation::BlackIsZero.to_u16(),
        )?;
        dir.write_tag(Tag::RowsPerStrip, rows_per_strip as u32)?;
        dir.write_tag(Tag::SamplesPerPixel, 1u16)?;
        dir.write_tag(Tag::XResolution, tiff::encoder::Rational { n: 1, d: 1 })?;
        dir.write_tag(Tag::YResolution, tiff::encoder::Rational { n: 1, d: 1 })?;
        dir.write_tag(Tag::ResolutionUnit, ResolutionUnit::None.to_u16())?;
        dir.write_tag(Tag::BitsPerSample, &[32u16][..])?;
        dir.write_tag(Tag::SampleFormat, &[1u16][..])?;
        write_georef(dir, like)
    };
    tags(&mut dir).map_err(e)?;
    let mut sink = StripSink::<_, K> {
        dir,
        strip_samples: rows_per_strip * w,
        left: w * height,
        pending: Vec::new(),
        offsets: Vec::new(),
        counts: Vec::new(),
        path,
    };
    produce(&mut sink)?;
    if sink.left != 0 || !sink.pending.is_empty() {
        return Err(TerrainError::CannotWrite {
            path: path.to_path_buf(),
            format: FORMAT,
            reason: "the label rows ended before the grid did".to_owned(),
        });
    }
    let StripSink {
        mut dir,
        offsets,
        counts,
        ..
    } = sink;
    dir.write_tag(Tag::StripOffsets, K::convert_slice(&offsets))
        .map_err(e)?;
    dir.write_tag(Tag::StripByteCounts, K::convert_slice(&counts))
        .map_err(e)?;
    dir.finish().map_err(e)
}

/// Collects label rows and writes each strip, Deflate-compressed, once it is complete.
struct StripSink<'a, 'p, W: std::io::Write + std::io::Seek, K: TiffKind> {
    dir: tiff::encoder::DirectoryEncoder<'a, W, K>,
    /// Samples per whole strip.
    strip_samples: usize,
    /// Samples not yet written.
    left: usize,
    pending: Vec<u32>,
    offsets: Vec<K::OffsetType>,
    counts: Vec<K::OffsetType>,
    path: &'p Path,
}

/// The samples of one strip, Deflate-compressed (zlib stream, fast level, as `tiff` writes).
fn deflate_strip(samples: &[u32]) -> std::io::Result<Vec<u8>> {
    use std::io::Write;
    let bytes: Vec<u8> = samples.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let mut z = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(bytes.len() / 16 + 64),
        flate2::Compression::new(1),
    );
    z.write_all(&bytes)?;
    z.finish()
}

impl<W: std::io::Write + std::io::Seek, K: TiffKind> LabelSink for StripSink<'_, '_, W, K> {
    fn put_rows(&mut self, labels: &[u32]) -> Result<()> {
        use rayon::prelude::*;
        if self.pending.len() + labels.len() > self.left {
            return Err(TerrainError::CannotWrite {
                path: self.path.to_path_buf(),
                format: FORMAT,
                reason: "more label rows than the grid has".to_owned(),
            });
        }
        self.pending.extend_from_slice(labels);
        // Every complete strip (the last one may be short), compressed in parallel and
        // written in order.
        let mut ends = Vec::new();
        let (mut at, mut left) = (0, self.left);
        loop {
            let n = self.strip_samples.min(left);
            if n == 0 || self.pending.len() - at < n {
                break;
            }
            ends.push((at, at + n));
            at += n;
            left -= n;
        }
        let strips: Vec<std::io::Result<Vec<u8>>> = ends
            .par_iter()
            .map(|&(a, b)| deflate_strip(&self.pending[a..b]))
            .collect();
        let err = |e: TiffError| write_err(self.path, &e);
        for bytes in strips {
            let bytes = bytes.map_err(|e| err(e.into()))?;
            let offset = self.dir.write_data(&bytes[..]).map_err(err)?;
            self.offsets.push(K::convert_offset(offset).map_err(err)?);
            self.counts
                .push(K::convert_offset(bytes.len() as u64).map_err(err)?);
        }
        self.pending.drain(..at);
        self.left = left;
        Ok(())
    }
}

/// Reads a u32 label grid written by [`write_label_geotiff`] (for tests).
#[cfg(test)]
pub(crate) fn read_labels(bytes: &[u8]) -> TiffResult<Vec<u32>> {
    use tiff::decoder::{Decoder, DecodingResult};
    let mut dec = Decoder::new(Cursor::new(bytes))?;
    match dec.read_image()? {
        DecodingResult::U32(v) => Ok(v),
        _ => Err(TiffError::LimitsExceeded),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::Raster;
    use crate::formats::geotiff::read::read;
    use crate::georef::AffineFrame;

    /// The CRS's name and an azimuthal equidistant plane survive a write and a read, by
    /// the strip writer and the tiled one alike; an EPSG code with its name too.
    #[test]
    fn crs_name_and_plane_round_trip() {
        let plane = crate::Aeqd::new(45f64.to_radians(), 15f64.to_radians(), 6_371_000.0).unwrap();
        let named = Dem::from_fn(32, 16, 5.0, 5.0, |x, y| x - y)
            .unwrap()
            .with_origin([-80.0, -40.0])
            .with_local_plane(Some(plane))
            .with_crs_name(Some(crate::aeqd_name(&plane)));
        let utm = Dem::from_fn(32, 16, 5.0, 5.0, |x, y| x - y)
            .unwrap()
            .with_origin([500_000.0, -5_000_000.0])
            .with_crs_epsg(Some(32633))
            .with_crs_name(Some("WGS 84 / UTM zone 33N".to_owned()));
        let dir = tempfile::tempdir().unwrap();
        for dem in [&named, &utm] {
            for tiled in [false, true] {
                let p = dir.path().join(format!("d{tiled}.tif"));
                if tiled {
                    crate::write_geotiff_tiled(dem, &p, 16).unwrap();
                } else {
                    write_geotiff(dem, &p, TiffCompression::None).unwrap();
                }
                let bytes = std::fs::read(&p).unwrap();
                let Raster::Metric(back) = read(&bytes, &p).unwrap() else {
                    panic!("metric")
                };
                assert_eq!(back.crs_name(), dem.crs_name(), "tiled {tiled}");
                assert_eq!(back.crs_epsg(), dem.crs_epsg(), "tiled {tiled}");
                let (a, b) = (back.local_plane(), dem.local_plane());
                assert_eq!(a.is_some(), b.is_some(), "tiled {tiled}");
                if let (Some(a), Some(b)) = (a, b) {
                    assert!((a.lat0_rad - b.lat0_rad).abs() < 1e-12);
                    assert!((a.lon0_rad - b.lon0_rad).abs() < 1e-12);
                    assert_eq!(a.radius_m, b.radius_m);
                }
                assert_eq!(back.origin_m(), dem.origin_m());
            }
        }
    }

    #[test]
    fn labels_round_trip() {
        let dem = Dem::from_fn(5, 3, 2.0, 3.0, |x, y| x + y)
            .unwrap()
            .with_origin([10.0, -20.0]);
        let labels: Vec<u32> = (0..15).map(|i| i * 1000).collect();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("l.tif");
        write_label_geotiff(&labels, &dem, &p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(read_labels(&bytes).unwrap(), labels);
        // The label file carries the DEM's georeference.
        let Raster::Metric(back) = read(&bytes, &p).unwrap() else {
            panic!("a label file is metric")
        };
        assert_eq!(back.origin_m(), dem.origin_m());
        assert_eq!((back.cell_x_m(), back.cell_y_m()), (2.0, 3.0));
        assert!(write_label_geotiff(&labels[1..], &dem, &p).is_err());
    }

    #[test]
    fn rotated_grid_round_trips_map_positions() {
        // Rows running north-east from (5000, 7000).
        let frame = AffineFrame::along([0.0, 0.0], [1.0, 1.0]).unwrap();
        let o = frame.to_dem([5000.0, 7000.0]);
        let dem = Dem::from_fn(6, 4, 2.0, 3.0, |x, y| x + 10.0 * y)
            .unwrap()
            .with_origin(o)
            .with_map_frame(MapFrame::Affine(frame));
        let p = Path::new("rot.tif");
        let bytes = encode_f32(&dem, TiffCompression::None, p).unwrap();
        let Raster::Metric(back) = read(&bytes, p).unwrap() else {
            panic!("metric")
        };
        assert_eq!(back.heights(), dem.heights());
        assert!((back.cell_x_m() - 2.0).abs() < 1e-12 && (back.cell_y_m() - 3.0).abs() < 1e-12);
        for (c, r) in [(0, 0), (5, 0), (2, 3)] {
            let a = dem.dem_to_map([dem.x_m(c), dem.y_m(r)]).unwrap();
            let b = back.dem_to_map([back.x_m(c), back.y_m(r)]).unwrap();
            assert!(
                (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
                "{a:?} {b:?}"
            );
        }
        // Cell (0, 0)'s centre is at the map point asked for, and rows run north-east.
        let m00 = back.dem_to_map([back.x_m(0), back.y_m(0)]).unwrap();
        assert!((m00[0] - 5000.0).abs() < 1e-9 && (m00[1] - 7000.0).abs() < 1e-9);
        let m01 = back.dem_to_map([back.x_m(0), back.y_m(1)]).unwrap();
        let s = 3.0 / 2f64.sqrt();
        assert!((m01[0] - 5000.0 - s).abs() < 1e-9 && (m01[1] - 7000.0 - s).abs() < 1e-9);
    }
}
