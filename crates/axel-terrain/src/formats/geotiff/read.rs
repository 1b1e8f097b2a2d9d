//! Reading: the header checked before any image allocation, then the whole image, or only
//! the strips or tiles that hold a pixel window (bytes read counted).
//!
//! May touch: the `tiff` crate; files only through the caller.

use std::io::{Cursor, Read, Seek};
use std::path::Path;

use tiff::decoder::{ChunkType, Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

use super::georef::{Georef, read_georef};
use super::{FORMAT, MAX_RATIO, PACKBITS_MAX_RATIO, TAG_GDAL_METADATA, malformed, tiff_err};
use crate::error::{Result, TerrainError};
use crate::formats::samples::{self, SampleType, Transform};
use crate::formats::{Geometry, Raster, bad_dem, build_dem, checked_len};
use crate::geographic::{GeoGeometry, GeoGrid};

/// What the header of a single-band `GeoTIFF` says, checked before any image allocation.
struct Header {
    width: usize,
    height: usize,
    ty: SampleType,
    transform: Transform,
    georef: Georef,
}

/// Parses and checks the header: sample type, compression, chunk extents against
/// `file_len`, georeference, no-data, scale/offset.
///
/// Long (about 155 lines) on purpose: one tag after another read from the one decoder, each
/// with its own refusal naming the tag (samples per pixel, bits, format, compression, planar
/// configuration, chunk extents against the file), then the georeference and scaling tags;
/// the sequence is the header's checklist.
fn header<R: Read + Seek>(dec: &mut Decoder<R>, file_len: u64, path: &Path) -> Result<Header> {
    let e = |err| tiff_err(path, err);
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

    let georef = read_georef(dec, path)?;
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
    Ok(Header {
        width,
        height,
        ty,
        transform: Transform {
            scale,
            offset,
            nodata,
        },
        georef,
    })
}

/// Decoded samples to heights and holes.
fn decode_result(result: DecodingResult, t: Transform, path: &Path) -> Result<samples::Decoded> {
    Ok(match result {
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
    })
}

/// Builds the raster of the pixel window `[col0, row0, w, h]` from its heights.
fn build(
    hd: &Header,
    win: [usize; 4],
    heights: Vec<f32>,
    mask: Option<Vec<bool>>,
    path: &Path,
) -> Result<Raster> {
    let [col0, row0, w, h] = win;
    match &hd.georef {
        Georef::Metric {
            cell_m,
            origin_m,
            frame,
            epsg,
            name,
            plane,
        } => {
            // Cell (col0, row0) of a frame whose axes are the grid's: DEM-frame origin moves
            // by whole cells along x and y.
            let origin = [
                origin_m[0] + col0 as f64 * cell_m[0],
                origin_m[1] + row0 as f64 * cell_m[1],
            ];
            Ok(Raster::Metric(
                build_dem(path, w, h, *cell_m, origin, heights, mask)?
                    .with_map_frame(*frame)
                    .with_crs_epsg(*epsg)
                    .with_crs_name(name.clone())
                    .with_local_plane(*plane),
            ))
        }
        Georef::Geographic {
            lon0_deg,
            lat0_deg,
            cell_deg,
            body,
            name,
        } => {
            let samples = build_dem(path, w, h, [1.0, 1.0], [0.0, 0.0], heights, mask)?
                .with_crs_name(name.clone());
            let grid = GeoGrid::new(
                samples,
                lon0_deg + col0 as f64 * cell_deg[0],
                lat0_deg - row0 as f64 * cell_deg[1],
                cell_deg[0],
                cell_deg[1],
                body.clone(),
            )
            .map_err(|e| bad_dem(path, e))?;
            Ok(Raster::Geographic(grid))
        }
    }
}

/// Reads a single-band `GeoTIFF` from the bytes of a whole file.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Raster> {
    let e = |err| tiff_err(path, err);
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(e)?;
    let hd = header(&mut dec, bytes.len() as u64, path)?;
    let expected_bytes = hd.width * hd.height * hd.ty.size();
    let mut limits = Limits::default();
    limits.decoding_buffer_size = limits.decoding_buffer_size.max(expected_bytes);
    limits.intermediate_buffer_size = limits.intermediate_buffer_size.max(bytes.len());
    let mut dec = dec.with_limits(limits);
    let mut result = DecodingResult::U8(Vec::new());
    dec.read_image_to_buffer(&mut result).map_err(e)?;
    let (heights, mask) = decode_result(result, hd.transform, path)?;
    if heights.len() != hd.width * hd.height {
        return Err(TerrainError::data_mismatch(
            path,
            FORMAT,
            hd.width,
            hd.height,
            heights.len() as u64,
        ));
    }
    build(&hd, [0, 0, hd.width, hd.height], heights, mask, path)
}

/// A reader that counts the bytes it reads.
struct Counting<R> {
    inner: R,
    read: u64,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        Ok(n)
    }
}

impl<R: Seek> Seek for Counting<R> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.inner.seek(pos)
    }
}

/// Whether the TIFF at `path` places its grid: it has a `ModelPixelScale`, `ModelTiepoint`
/// or `ModelTransformation` tag (without any, a grid of unit cells at (0, 0) is read).
pub(crate) fn is_placed(path: &Path) -> Result<bool> {
    let e = |err| tiff_err(path, err);
    let (file, _) = crate::formats::open_with_len(path)?;
    let mut dec = Decoder::new(std::io::BufReader::new(file)).map_err(e)?;
    for tag in [
        Tag::ModelPixelScaleTag,
        Tag::ModelTiepointTag,
        Tag::ModelTransformationTag,
    ] {
        if dec.find_tag(tag).map_err(e)?.is_some() {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Reads from the file at `path` only the strips or tiles that hold the pixel window that
/// `pick` chooses from the header's geometry (whole grid when it returns `None`). Returns
/// the raster of that window and the bytes read from the file.
pub(crate) fn read_window_file(
    path: &Path,
    pick: &dyn Fn(&Geometry) -> Result<Option<[usize; 4]>>,
) -> Result<(Raster, u64)> {
    let (file, file_len) = crate::formats::open_with_len(path)?;
    read_window_from(
        std::io::BufReader::with_capacity(1 << 16, file),
        file_len,
        path,
        pick,
    )
}

/// [`read_window_file`] on the bytes of a whole file (fuzzing, tests).
pub(crate) fn read_window_bytes(
    bytes: &[u8],
    path: &Path,
    pick: &dyn Fn(&Geometry) -> Result<Option<[usize; 4]>>,
) -> Result<(Raster, u64)> {
    read_window_from(Cursor::new(bytes), bytes.len() as u64, path, pick)
}

/// [`read_window_file`] on any seekable source of `file_len` bytes.
fn read_window_from<R: Read + Seek>(
    source: R,
    file_len: u64,
    path: &Path,
    pick: &dyn Fn(&Geometry) -> Result<Option<[usize; 4]>>,
) -> Result<(Raster, u64)> {
    let e = |err| tiff_err(path, err);
    let reader = Counting {
        inner: source,
        read: 0,
    };
    let mut dec = Decoder::new(reader).map_err(e)?;
    let hd = header(&mut dec, file_len, path)?;
    let win = pick(&geometry(&hd))?;
    let [col0, row0, w, h] = win.unwrap_or([0, 0, hd.width, hd.height]);
    if col0.saturating_add(w) > hd.width || row0.saturating_add(h) > hd.height || w == 0 || h == 0 {
        return Err(TerrainError::WindowOutOfRange {
            col0,
            col1: col0.saturating_add(w),
            row0,
            row1: row0.saturating_add(h),
            width: hd.width,
            height: hd.height,
        });
    }
    let mut limits = Limits::default();
    let (cw, ch) = dec.chunk_dimensions();
    let (cw, ch) = (cw.max(1) as usize, ch.max(1) as usize);
    let chunk_bytes = cw * ch * hd.ty.size();
    limits.decoding_buffer_size = limits.decoding_buffer_size.max(chunk_bytes);
    limits.intermediate_buffer_size = limits.intermediate_buffer_size.max(chunk_bytes * 2);
    let mut dec = dec.with_limits(limits);
    let across = hd.width.div_ceil(cw);
    let len = w * h;
    let mut heights = vec![0.0f32; len];
    let mut mask: Option<Vec<bool>> = None;
    for tr in row0 / ch..(row0 + h).div_ceil(ch) {
        for tc in col0 / cw..(col0 + w).div_ceil(cw) {
            let index = (tr * across + tc) as u32;
            let result = dec.read_chunk(index).map_err(e)?;
            let (dw, dh) = dec.chunk_data_dimensions(index);
            let (dw, dh) = (dw as usize, dh as usize);
            let (vals, holes) = decode_result(result, hd.transform, path)?;
            if vals.len() < dw * dh {
                return Err(malformed(path, format!("chunk {index} decodes short")));
            }
            let (c_lo, c_hi) = ((tc * cw).max(col0), (tc * cw + dw).min(col0 + w));
            let (r_lo, r_hi) = ((tr * ch).max(row0), (tr * ch + dh).min(row0 + h));
            for r in r_lo..r_hi {
                let src = (r - tr * ch) * dw + (c_lo - tc * cw);
                let dst = (r - row0) * w + (c_lo - col0);
                let n = c_hi - c_lo;
                heights[dst..dst + n].copy_from_slice(&vals[src..src + n]);
                if let Some(hs) = &holes {
                    let m = mask.get_or_insert_with(|| vec![false; len]);
                    m[dst..dst + n].copy_from_slice(&hs[src..src + n]);
                }
            }
        }
    }
    let bytes_read = dec.inner().read;
    Ok((
        build(&hd, [col0, row0, w, h], heights, mask, path)?,
        bytes_read,
    ))
}

/// The grid's size and placement from the header.
fn geometry(hd: &Header) -> Geometry {
    match &hd.georef {
        Georef::Metric {
            cell_m,
            origin_m,
            frame,
            ..
        } => Geometry::Metric {
            dims: [hd.width, hd.height],
            cell_m: *cell_m,
            origin_m: *origin_m,
            frame: *frame,
        },
        Georef::Geographic {
            lon0_deg,
            lat0_deg,
            cell_deg,
            ..
        } => Geometry::Geographic(GeoGeometry {
            width: hd.width,
            height: hd.height,
            lon0_rad: lon0_deg.to_radians(),
            lat0_rad: lat0_deg.to_radians(),
            dlon_rad: cell_deg[0].to_radians(),
            dlat_rad: cell_deg[1].to_radians(),
        }),
    }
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
}
