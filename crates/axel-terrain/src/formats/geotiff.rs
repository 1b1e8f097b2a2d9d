//! `GeoTIFF` reader and writer on the `tiff` crate: one band, strips or tiles, u8/i8/u16/i16/
//! u32/i32/f32/f64 samples, no compression, LZW, Deflate or `PackBits`.
//!
//! Entry points: [`read`] (bytes of a whole file), [`encode_f32`], [`write_geotiff`],
//! [`write_label_geotiff`], [`is_tiff`].
//!
//! Georeference tags: `ModelPixelScale` (33550) gives the cell size; `ModelTiepoint` (33922), or
//! a rotation-free `ModelTransformation` (34264), gives the origin. The `GeoKey`
//! `GTRasterTypeGeoKey` (1025) says whether the tie point is a cell's corner (`PixelIsArea`, the
//! default) or its centre (`PixelIsPoint`); the DEM origin is always a cell centre, so for
//! `PixelIsArea` the reader moves half a cell in (x + sx/2, northing − sy/2) and the writer,
//! which writes `PixelIsArea`, moves back out. Grids in degrees (`GTModelTypeGeoKey` =
//! geographic) or in linear units other than metres are refused, not misread. `GDAL_NODATA`
//! (42113) is compared with the raw samples (as GDAL does) and `GDAL_METADATA` (42112)
//! `scale`/`offset` items are applied (h = raw × scale + offset). Without any georeference
//! tag: cell 1 m, origin (0, 0).
//!
//! May touch: the `tiff` crate; files only through the caller.

use std::io::Cursor;
use std::path::Path;

use tiff::decoder::{ChunkType, Decoder, DecodingResult, Limits};
use tiff::encoder::colortype::{ColorType, Gray32, Gray32Float};
use tiff::encoder::{
    Compression, DeflateLevel, TiffEncoder, TiffKind, TiffKindBig, TiffKindStandard,
};
use tiff::tags::Tag;
use tiff::{TiffError, TiffResult};

use super::samples::{self, SampleType, Transform};
use super::{build_dem, checked_len, heights_filled, map_centre0, pick_nodata, write_file};
use crate::dem::Dem;
use crate::error::{Result, TerrainError};

/// Format name in errors.
const FORMAT: &str = "GeoTIFF";
/// Upper bound on the decompression ratio of LZW (12-bit codes, strings of at most 4096
/// bytes, ≈ 1550:1 at best) and Deflate (1032:1): compressed chunks smaller than
/// `decoded / MAX_RATIO` cannot hold the image, whatever they contain.
const MAX_RATIO: u64 = 2048;
/// The same bound for `PackBits` (a 2-byte run code gives 128 bytes).
const PACKBITS_MAX_RATIO: u64 = 64;
/// Classic TIFF offsets are 32-bit; larger images go to `BigTIFF`.
const CLASSIC_MAX_BYTES: usize = 3_900_000_000;

/// `GeoKey`: `GTModelTypeGeoKey`.
const KEY_MODEL_TYPE: u16 = 1024;
/// `GeoKey`: `GTRasterTypeGeoKey`.
const KEY_RASTER_TYPE: u16 = 1025;
/// `GeoKey`: `ProjLinearUnitsGeoKey`.
const KEY_LINEAR_UNITS: u16 = 3076;
/// `GTModelTypeGeoKey` value for a geographic (latitude, longitude) model.
const MODEL_GEOGRAPHIC: u16 = 2;
/// `GTRasterTypeGeoKey` value `RasterPixelIsPoint`.
const RASTER_PIXEL_IS_POINT: u16 = 2;
/// EPSG code of the metre (`Linear_Meter`).
const LINEAR_METRE: u16 = 9001;
/// `GDAL_METADATA` tag number.
const TAG_GDAL_METADATA: u16 = 42112;

/// Compression of a written `GeoTIFF`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TiffCompression {
    /// Uncompressed (fastest to read and write).
    #[default]
    None,
    /// LZW.
    Lzw,
    /// Deflate (zlib) at the fast level.
    Deflate,
}

impl TiffCompression {
    /// The `tiff` crate's setting.
    fn to_tiff(self) -> Compression {
        match self {
            Self::None => Compression::Uncompressed,
            Self::Lzw => Compression::Lzw,
            Self::Deflate => Compression::Deflate(DeflateLevel::Fast),
        }
    }
}

/// Whether `head` starts with a TIFF or `BigTIFF` signature.
pub(super) fn is_tiff(head: &[u8]) -> bool {
    [b"II*\0", b"MM\0*", b"II+\0", b"MM\0+"]
        .iter()
        .any(|m| head.starts_with(*m))
}

/// Maps a `tiff` crate error to ours, naming the file.
fn tiff_err(path: &Path, e: TiffError) -> TerrainError {
    match e {
        TiffError::UnsupportedError(u) => TerrainError::Unsupported {
            path: path.to_path_buf(),
            format: FORMAT,
            feature: u.to_string(),
        },
        TiffError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            TerrainError::Malformed {
                path: path.to_path_buf(),
                format: FORMAT,
                reason: format!("a structure runs past the end of the file ({io})"),
            }
        }
        other => TerrainError::Malformed {
            path: path.to_path_buf(),
            format: FORMAT,
            reason: other.to_string(),
        },
    }
}

/// A malformed-file error with `reason`.
fn malformed(path: &Path, reason: impl Into<String>) -> TerrainError {
    TerrainError::malformed(path, FORMAT, reason)
}

/// An unsupported-feature error with `feature`.
fn unsupported(path: &Path, feature: impl Into<String>) -> TerrainError {
    TerrainError::unsupported(path, FORMAT, feature)
}

/// Reads a single-band `GeoTIFF` from the bytes of a whole file.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Dem> {
    let e = |err| tiff_err(path, err);
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(e)?;
    let (w, h) = dec.dimensions().map_err(e)?;
    let (width, height) = (w as usize, h as usize);
    let len = checked_len(path, width, height)?;

    let spp: u16 = dec
        .find_tag_unsigned(Tag::SamplesPerPixel)
        .map_err(e)?
        .unwrap_or(1);
    let bits: Vec<u16> = dec
        .find_tag_unsigned_vec(Tag::BitsPerSample)
        .map_err(e)?
        .unwrap_or_else(|| vec![1]);
    let format: Vec<u16> = dec
        .find_tag_unsigned_vec(Tag::SampleFormat)
        .map_err(e)?
        .unwrap_or_else(|| vec![1]);
    let (bits, format) = (
        bits.first().copied().unwrap_or(1),
        format.first().copied().unwrap_or(1),
    );
    if spp != 1 {
        return Err(TerrainError::UnsupportedSample {
            path: path.to_path_buf(),
            format: FORMAT,
            sample: format!("{spp} samples per pixel (a DEM has one band)"),
        });
    }
    let ty = match (format, bits) {
        (1, 8) => SampleType::U8,
        (1, 16) => SampleType::U16,
        (1, 32) => SampleType::U32,
        (2, 8) => SampleType::I8,
        (2, 16) => SampleType::I16,
        (2, 32) => SampleType::I32,
        (3, 32) => SampleType::F32,
        (3, 64) => SampleType::F64,
        _ => {
            let kind = match format {
                1 => "unsigned integer",
                2 => "signed integer",
                3 => "IEEE float",
                _ => "unknown",
            };
            return Err(TerrainError::UnsupportedSample {
                path: path.to_path_buf(),
                format: FORMAT,
                sample: format!("{bits}-bit {kind} (SampleFormat {format})"),
            });
        }
    };

    let compression: u16 = dec
        .find_tag_unsigned(Tag::Compression)
        .map_err(e)?
        .unwrap_or(1);
    let max_ratio = match compression {
        1 => 1,
        5 | 8 | 32946 => MAX_RATIO,
        32773 => PACKBITS_MAX_RATIO,
        code => {
            let name = match code {
                2 => "CCITT RLE",
                3 => "CCITT Group 3 fax",
                4 => "CCITT Group 4 fax",
                6 | 7 => "JPEG",
                34712 => "JPEG 2000",
                34887 => "LERC",
                34925 => "LZMA",
                50000 => "ZSTD",
                50001 => "WebP",
                _ => "unknown",
            };
            return Err(TerrainError::UnsupportedCompression {
                path: path.to_path_buf(),
                compression: name.to_owned(),
                code,
            });
        }
    };

    // Every chunk must lie inside the file, and together they must be able to hold the
    // image, before the decoder allocates the image buffer.
    let (offsets_tag, counts_tag) = match dec.get_chunk_type() {
        ChunkType::Strip => (Tag::StripOffsets, Tag::StripByteCounts),
        ChunkType::Tile => (Tag::TileOffsets, Tag::TileByteCounts),
    };
    let offsets: Vec<u64> = dec
        .find_tag_unsigned_vec(offsets_tag)
        .map_err(e)?
        .unwrap_or_default();
    let counts: Vec<u64> = dec
        .find_tag_unsigned_vec(counts_tag)
        .map_err(e)?
        .unwrap_or_default();
    if offsets.is_empty() || offsets.len() != counts.len() {
        return Err(malformed(
            path,
            format!(
                "{} chunk offsets but {} byte counts",
                offsets.len(),
                counts.len()
            ),
        ));
    }
    let file_len = bytes.len() as u64;
    let mut total = 0u64;
    for (&o, &c) in offsets.iter().zip(&counts) {
        let end = o.saturating_add(c);
        if end > file_len {
            return Err(TerrainError::Truncated {
                path: path.to_path_buf(),
                format: FORMAT,
                needed: end,
                available: file_len,
            });
        }
        total = total.saturating_add(c);
    }
    let expected_bytes = (len as u64).saturating_mul(ty.size() as u64);
    if total.saturating_mul(max_ratio) < expected_bytes {
        return Err(TerrainError::data_mismatch(
            path,
            FORMAT,
            width,
            height,
            total.saturating_mul(max_ratio) / ty.size() as u64,
        ));
    }

    let georef = read_georef(&mut dec, path)?;
    let nodata = match dec.find_tag(Tag::GdalNodata).map_err(e)? {
        None => None,
        Some(v) => {
            let text = v.into_string().map_err(e)?;
            let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            let value: f64 = text
                .parse()
                .map_err(|_| malformed(path, format!("GDAL_NODATA {text:?} is not a number")))?;
            ty.representable(value)
        }
    };
    let (scale, offset) = match dec.find_tag(Tag::Unknown(TAG_GDAL_METADATA)).map_err(e)? {
        None => (1.0, 0.0),
        Some(v) => gdal_scale_offset(&v.into_string().map_err(e)?, path)?,
    };
    let t = Transform {
        scale,
        offset,
        nodata,
    };

    let mut limits = Limits::default();
    limits.decoding_buffer_size = limits.decoding_buffer_size.max(expected_bytes as usize);
    limits.intermediate_buffer_size = limits.intermediate_buffer_size.max(bytes.len());
    let mut dec = dec.with_limits(limits);
    let mut result = DecodingResult::U8(Vec::new());
    dec.read_image_to_buffer(&mut result).map_err(e)?;
    let (heights, mask) = match result {
        DecodingResult::F32(v) if t == Transform::IDENTITY => (v, None),
        DecodingResult::F32(v) => samples::decode_slice(&v, t),
        DecodingResult::F64(v) => samples::decode_slice(&v, t),
        DecodingResult::U8(v) => samples::decode_slice(&v, t),
        DecodingResult::I8(v) => samples::decode_slice(&v, t),
        DecodingResult::U16(v) => samples::decode_slice(&v, t),
        DecodingResult::I16(v) => samples::decode_slice(&v, t),
        DecodingResult::U32(v) => samples::decode_slice(&v, t),
        DecodingResult::I32(v) => samples::decode_slice(&v, t),
        _ => {
            return Err(TerrainError::UnsupportedSample {
                path: path.to_path_buf(),
                format: FORMAT,
                sample: "decoded to an unexpected type".to_owned(),
            });
        }
    };
    if heights.len() != len {
        return Err(TerrainError::data_mismatch(
            path,
            FORMAT,
            width,
            height,
            heights.len() as u64,
        ));
    }
    build_dem(
        path,
        width,
        height,
        georef.cell_m,
        georef.origin_m,
        heights,
        mask,
    )
}

/// Cell size and origin from the `GeoTIFF` tags.
struct Georef {
    /// Cell size [x, y], metres.
    cell_m: [f64; 2],
    /// Centre of cell (0, 0) in the DEM frame (module doc of `formats`).
    origin_m: [f64; 2],
}

/// Reads `ModelPixelScale`, `ModelTiepoint` / `ModelTransformation` and the `GeoKeys`.
fn read_georef(dec: &mut Decoder<Cursor<&[u8]>>, path: &Path) -> Result<Georef> {
    let e = |err| tiff_err(path, err);
    let f64s = |dec: &mut Decoder<Cursor<&[u8]>>, tag| -> Result<Option<Vec<f64>>> {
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
    let key = |id: u16| -> Option<u16> {
        // Header of 4 shorts, then (KeyID, TIFFTagLocation, Count, Value) quadruples; a
        // location of 0 means the value is stored inline.
        keys.get(4..)?
            .chunks_exact(4)
            .find(|k| k[0] == id && k[1] == 0)
            .map(|k| k[3])
    };
    if key(KEY_MODEL_TYPE) == Some(MODEL_GEOGRAPHIC) {
        return Err(unsupported(
            path,
            "geographic (degree) grid; reproject it to a metric projection first",
        ));
    }
    if let Some(units) = key(KEY_LINEAR_UNITS)
        && units != LINEAR_METRE
    {
        return Err(unsupported(
            path,
            format!("linear units EPSG:{units} (only metres, EPSG:9001, are read)"),
        ));
    }
    let half = if key(KEY_RASTER_TYPE) == Some(RASTER_PIXEL_IS_POINT) {
        0.0
    } else {
        0.5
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
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(unsupported(
                    path,
                    "rotated or sheared grid (ModelTransformation)",
                ));
            }
            (m[0], -m[5], Some([0.0, 0.0, m[3], m[7]]))
        }
        (None, Some(_), None) => {
            return Err(malformed(path, "ModelTiepoint without ModelPixelScale"));
        }
        (None, None, None) => (1.0, 1.0, None),
    };
    if sy < 0.0 {
        return Err(unsupported(path, "south-up grid (negative y pixel scale)"));
    }
    let origin_m = match tie {
        None => [0.0, 0.0],
        Some([i, j, x, y]) => {
            let easting = x + (half - i) * sx;
            let northing = y - (half - j) * sy;
            [easting, -northing]
        }
    };
    Ok(Georef {
        cell_m: [sx, sy],
        origin_m,
    })
}

/// The band-0 `scale` and `offset` of a `GDAL_METADATA` XML string (1 and 0 when absent).
fn gdal_scale_offset(xml: &str, path: &Path) -> Result<(f64, f64)> {
    let mut scale = 1.0;
    let mut offset = 0.0;
    for item in xml.split("<Item").skip(1) {
        let Some((attrs, rest)) = item.split_once('>') else {
            continue;
        };
        let attr = |name: &str| -> Option<&str> {
            let start = attrs.find(&format!("{name}=\""))? + name.len() + 2;
            let end = attrs[start..].find('"')? + start;
            Some(&attrs[start..end])
        };
        if attr("sample").is_some_and(|s| s.trim() != "0") {
            continue;
        }
        let role = attr("role")
            .or_else(|| attr("name"))
            .map(str::to_ascii_lowercase);
        let Some(role) = role.filter(|r| r == "scale" || r == "offset") else {
            continue;
        };
        let text = rest.split('<').next().unwrap_or("").trim();
        let value: f64 = text.parse().map_err(|_| {
            malformed(
                path,
                format!("GDAL_METADATA {role} {text:?} is not a number"),
            )
        })?;
        if !value.is_finite() {
            return Err(malformed(
                path,
                format!("GDAL_METADATA {role} {text:?} is not finite"),
            ));
        }
        if role == "scale" {
            scale = value;
        } else {
            offset = value;
        }
    }
    Ok((scale, offset))
}

/// The `GeoTIFF` tags shared by the writers: pixel scale, tie point (`PixelIsArea`) and keys.
fn write_georef<W: std::io::Write + std::io::Seek, C: ColorType, K: TiffKind>(
    img: &mut tiff::encoder::ImageEncoder<'_, W, C, K>,
    dem: &Dem,
) -> TiffResult<()> {
    let (sx, sy) = (dem.cell_x_m(), dem.cell_y_m());
    let (easting, northing) = map_centre0(dem);
    let enc = img.encoder();
    enc.write_tag(Tag::ModelPixelScaleTag, &[sx, sy, 0.0][..])?;
    enc.write_tag(
        Tag::ModelTiepointTag,
        &[0.0, 0.0, 0.0, easting - 0.5 * sx, northing + 0.5 * sy, 0.0][..],
    )?;
    // Version 1.1.0, 3 keys: projected model, PixelIsArea, metres.
    let keys: [u16; 16] = [
        1,
        1,
        0,
        3,
        KEY_MODEL_TYPE,
        0,
        1,
        1,
        KEY_RASTER_TYPE,
        0,
        1,
        1,
        KEY_LINEAR_UNITS,
        0,
        1,
        LINEAR_METRE,
    ];
    enc.write_tag(Tag::GeoKeyDirectoryTag, &keys[..])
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
        write_georef(&mut img, dem)?;
        if let Some(nd) = nodata {
            img.encoder().write_tag(Tag::GdalNodata, nd.as_str())?;
        }
        img.write_data(data)?;
    }
    Ok(out.into_inner())
}

/// Refuses DEMs whose dimensions a TIFF cannot hold.
fn check_tiff_dims(dem: &Dem, path: &Path) -> Result<()> {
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
pub(super) fn encode_f32(dem: &Dem, compression: TiffCompression, path: &Path) -> Result<Vec<u8>> {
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

/// Reads a u32 label grid written by [`write_label_geotiff`] (for tests).
#[cfg(test)]
pub(super) fn read_labels(bytes: &[u8]) -> TiffResult<Vec<u32>> {
    let mut dec = Decoder::new(Cursor::new(bytes))?;
    match dec.read_image()? {
        DecodingResult::U32(v) => Ok(v),
        _ => Err(TiffError::LimitsExceeded),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gdal_metadata_scale_offset() {
        let xml = r#"<GDALMetadata>
  <Item name="OFFSET" sample="0" role="offset">100.5</Item>
  <Item name="SCALE" sample="0" role="scale">0.25</Item>
  <Item name="SCALE" sample="1" role="scale">7</Item>
  <Item name="AREA_OR_POINT">Area</Item>
</GDALMetadata>"#;
        assert_eq!(
            gdal_scale_offset(xml, Path::new("x")).unwrap(),
            (0.25, 100.5)
        );
        assert_eq!(
            gdal_scale_offset("<GDALMetadata/>", Path::new("x")).unwrap(),
            (1.0, 0.0)
        );
        let bad =
            r#"<GDALMetadata><Item name="SCALE" sample="0" role="scale">abc</Item></GDALMetadata>"#;
        assert!(matches!(
            gdal_scale_offset(bad, Path::new("x")),
            Err(TerrainError::Malformed { .. })
        ));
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
        let back = read(&bytes, &p).unwrap();
        assert_eq!(back.origin_m(), dem.origin_m());
        assert_eq!((back.cell_x_m(), back.cell_y_m()), (2.0, 3.0));
        assert!(write_label_geotiff(&labels[1..], &dem, &p).is_err());
    }
}
