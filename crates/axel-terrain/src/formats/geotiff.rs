//! `GeoTIFF` reader and writer on the `tiff` crate: one band, strips or tiles, u8/i8/u16/i16/
//! u32/i32/f32/f64 samples, no compression, LZW, Deflate or `PackBits`.
//!
//! Entry points: [`read`] (bytes of a whole file), [`read_window_file`] /
//! [`read_window_bytes`] (only the strips or tiles holding a pixel window), [`encode_f32`],
//! [`write_geotiff`], [`write_geotiff_tiled`], [`write_label_geotiff`], [`is_tiff`].
//!
//! Georeference tags: `ModelPixelScale` (33550) gives the cell size; `ModelTiepoint` (33922), or
//! a `ModelTransformation` (34264), gives the origin. A rotated `ModelTransformation` (no
//! shear, no mirror) is read as a rotated grid ([`AffineFrame`]) and written for DEMs that
//! carry one (strips). The `GeoKey`
//! `GTRasterTypeGeoKey` (1025) says whether the tie point is a cell's corner (`PixelIsArea`, the
//! default) or its centre (`PixelIsPoint`); the DEM origin is always a cell centre, so for
//! `PixelIsArea` the reader moves half a cell in (x + sx/2, northing − sy/2) and the writer,
//! which writes `PixelIsArea`, moves back out. Grids in degrees (`GTModelTypeGeoKey` =
//! geographic, angular unit degree) are read as a [`GeoGrid`]: EPSG:4326/4269/4258 take the
//! WGS 84 / GRS 80 ellipsoid, a user-defined geographic CRS its `GeogSemiMajorAxis`,
//! `GeogSemiMinorAxis` or `GeogInvFlattening` and the body named in its `GeogCitation` /
//! `GTCitation` ("GCS_Moon_2000"). Linear units other than metres are refused, not misread.
//! `GDAL_NODATA`
//! (42113) is compared with the raw samples (as GDAL does) and `GDAL_METADATA` (42112)
//! `scale`/`offset` items are applied (h = raw × scale + offset). Without any georeference
//! tag: cell 1 m, origin (0, 0).
//!
//! May touch: the `tiff` crate; files only through the caller.

use std::io::{Cursor, Read, Seek};
use std::path::Path;

use tiff::decoder::{ChunkType, Decoder, DecodingResult, Limits};
use tiff::encoder::colortype::{ColorType, Gray32, Gray32Float};
use tiff::encoder::{
    Compression, DeflateLevel, TiffEncoder, TiffKind, TiffKindBig, TiffKindStandard,
};
use tiff::tags::Tag;
use tiff::{TiffError, TiffResult};

use super::samples::{self, SampleType, Transform};
use super::{
    Geometry, Raster, bad_dem, build_dem, checked_len, heights_filled, map_centre0, pick_nodata,
    write_file,
};
use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::geographic::{Body, GeoGeometry, GeoGrid};
use crate::georef::{AffineFrame, MapFrame, body_in_text};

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
        } => {
            // Cell (col0, row0) of a frame whose axes are the grid's: DEM-frame origin moves
            // by whole cells along x and y.
            let origin = [
                origin_m[0] + col0 as f64 * cell_m[0],
                origin_m[1] + row0 as f64 * cell_m[1],
            ];
            Ok(Raster::Metric(
                build_dem(path, w, h, *cell_m, origin, heights, mask)?.with_map_frame(*frame),
            ))
        }
        Georef::Geographic {
            lon0_deg,
            lat0_deg,
            cell_deg,
            body,
        } => {
            let samples = build_dem(path, w, h, [1.0, 1.0], [0.0, 0.0], heights, mask)?;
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
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Raster> {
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

/// Reads from the file at `path` only the strips or tiles that hold the pixel window that
/// `pick` chooses from the header's geometry (whole grid when it returns `None`). Returns
/// the raster of that window and the bytes read from the file.
pub(super) fn read_window_file(
    path: &Path,
    pick: &dyn Fn(&Geometry) -> Result<Option<[usize; 4]>>,
) -> Result<(Raster, u64)> {
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let file_len = file.metadata().map_err(io)?.len();
    read_window_from(
        std::io::BufReader::with_capacity(1 << 16, file),
        file_len,
        path,
        pick,
    )
}

/// [`read_window_file`] on the bytes of a whole file (fuzzing, tests).
pub(super) fn read_window_bytes(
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

/// Cell size and origin from the `GeoTIFF` tags.
enum Georef {
    /// A projected grid in metres.
    Metric {
        /// Cell size [x, y], metres.
        cell_m: [f64; 2],
        /// Centre of cell (0, 0) in the DEM frame (module doc of `formats`).
        origin_m: [f64; 2],
        /// DEM frame to map.
        frame: MapFrame,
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
    let a = k.double(KEY_GEOG_SEMI_MAJOR).filter(|v| *v > 0.0);
    let b = k
        .double(KEY_GEOG_SEMI_MINOR)
        .filter(|v| *v > 0.0)
        .or_else(|| {
            let inv_f = k.double(KEY_GEOG_INV_FLATTENING)?;
            let a = a?;
            Some(if inv_f == 0.0 {
                a
            } else {
                a * (1.0 - 1.0 / inv_f)
            })
        });
    match (k.short(KEY_GEOGRAPHIC_TYPE), a) {
        // WGS 84, NAD83, ETRS89 (GRS 1980 and WGS 84 differ by 0.1 mm in b).
        (Some(4326 | 4269 | 4258), None) => Body {
            name: Some("Earth".to_owned()),
            semi_major_m: Some(6_378_137.0),
            semi_minor_m: Some(6_378_137.0 * (1.0 - 1.0 / 298.257_223_563)),
        },
        _ => Body {
            name,
            semi_major_m: a,
            semi_minor_m: b.or(a),
        },
    }
}

/// Reads `ModelPixelScale`, `ModelTiepoint` / `ModelTransformation` and the `GeoKeys`.
fn read_georef<R: Read + Seek>(dec: &mut Decoder<R>, path: &Path) -> Result<Georef> {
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
    let half = if k.short(KEY_RASTER_TYPE) == Some(RASTER_PIXEL_IS_POINT) {
        0.0
    } else {
        0.5
    };

    let scale = f64s(dec, Tag::ModelPixelScaleTag)?;
    let tie = f64s(dec, Tag::ModelTiepointTag)?;
    let transform = f64s(dec, Tag::ModelTransformationTag)?;
    let mut rotated: Option<([f64; 2], [f64; 2], [f64; 2])> = None;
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
                rotated = Some(([m[0], m[4]], [m[1], m[5]], [m[3], m[7]]));
                (m[0].hypot(m[4]), m[1].hypot(m[5]), None)
            } else {
                (m[0], -m[5], Some([0.0, 0.0, m[3], m[7]]))
            }
        }
        (None, Some(_), None) => {
            return Err(malformed(path, "ModelTiepoint without ModelPixelScale"));
        }
        (None, None, None) => (1.0, 1.0, None),
    };
    if let Some((col, row, t)) = rotated {
        // A rotated grid: columns along `col`, rows along `row` (map units per pixel).
        let (cx, cy) = (sx, sy);
        if !(cx > 0.0 && cy > 0.0) {
            return Err(malformed(path, "ModelTransformation has a zero axis"));
        }
        let cos = (col[0] * row[0] + col[1] * row[1]) / (cx * cy);
        if cos.abs() > 1e-9 {
            return Err(unsupported(path, "sheared grid (ModelTransformation)"));
        }
        let det = col[0] * row[1] - col[1] * row[0];
        if det > 0.0 {
            return Err(unsupported(
                path,
                "mirrored grid (ModelTransformation with rows and columns of a south-up raster)",
            ));
        }
        let frame = AffineFrame {
            origin_map: [0.0, 0.0],
            x_axis_map: [col[0] / cx, col[1] / cx],
            y_axis_map: [row[0] / cy, row[1] / cy],
        };
        let centre00 = [
            t[0] + half * (col[0] + row[0]),
            t[1] + half * (col[1] + row[1]),
        ];
        return Ok(Georef::Metric {
            cell_m: [cx, cy],
            origin_m: frame.to_dem(centre00),
            frame: MapFrame::Affine(frame),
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
    let enc = img.encoder();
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
        // azimuthal-equidistant metres, the link to lon/lat is not written).
        _ => {
            let (easting, northing) = map_centre0(dem);
            enc.write_tag(Tag::ModelPixelScaleTag, &[sx, sy, 0.0][..])?;
            enc.write_tag(
                Tag::ModelTiepointTag,
                &[0.0, 0.0, 0.0, easting - 0.5 * sx, northing + 0.5 * sy, 0.0][..],
            )?;
        }
    }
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

/// Writes `dem` as an uncompressed, tiled single-band f32 `GeoTIFF` (classic TIFF, so at
/// most 4 GiB) with tiles of `tile` × `tile` cells (a multiple of 16), north-up
/// georeference as [`write_geotiff`]. The `tiff` crate writes only strips; tiles let a
/// window of a wide mosaic be read without its full rows.
pub fn write_geotiff_tiled(dem: &Dem, path: &Path, tile: usize) -> Result<()> {
    use std::io::Write;
    let cannot = |reason: String| TerrainError::CannotWrite {
        path: path.to_path_buf(),
        format: FORMAT,
        reason,
    };
    if tile == 0 || !tile.is_multiple_of(16) {
        return Err(cannot(format!(
            "tile size {tile} is not a positive multiple of 16"
        )));
    }
    if !matches!(dem.map_frame(), MapFrame::Affine(f) if f.is_north_up()) {
        return Err(cannot("tiled writing keeps north-up grids only".to_owned()));
    }
    check_tiff_dims(dem, path)?;
    let (w, h) = (dem.width(), dem.height());
    let (across, down) = (w.div_ceil(tile), h.div_ceil(tile));
    let n = across * down;
    let tile_bytes = tile * tile * 4;
    let data_bytes = (n as u64) * tile_bytes as u64;
    if data_bytes + 4096 + 8 * n as u64 > u64::from(u32::MAX) {
        return Err(cannot(
            "larger than 4 GiB: classic TIFF offsets overflow".to_owned(),
        ));
    }
    let nodata = pick_nodata(dem);
    let file = std::fs::File::create(path).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    // Header; the IFD follows the tile data.
    let ifd_at = 8 + data_bytes;
    out.write_all(b"II*\0").map_err(io)?;
    out.write_all(&(ifd_at as u32).to_le_bytes()).map_err(io)?;
    let mut buf = vec![0u8; tile_bytes];
    let mask = dem.nodata_mask();
    for tr in 0..down {
        for tc in 0..across {
            buf.fill(0);
            for r in tr * tile..((tr + 1) * tile).min(h) {
                for c in tc * tile..((tc + 1) * tile).min(w) {
                    let i = r * w + c;
                    let v = match (nodata, mask) {
                        (Some(nd), Some(m)) if m[i] => nd,
                        _ => dem.heights()[i],
                    };
                    let k = ((r - tr * tile) * tile + (c - tc * tile)) * 4;
                    buf[k..k + 4].copy_from_slice(&v.to_le_bytes());
                }
            }
            out.write_all(&buf).map_err(io)?;
        }
    }
    // Out-of-line values after the IFD.
    let (sx, sy) = (dem.cell_x_m(), dem.cell_y_m());
    let (easting, northing) = map_centre0(dem);
    let scale = [sx, sy, 0.0];
    let tie = [0.0, 0.0, 0.0, easting - 0.5 * sx, northing + 0.5 * sy, 0.0];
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
    let nd_text = nodata.map(|v| format!("{}\0", f64::from(v)));
    let entries = 15 + usize::from(nd_text.is_some());
    let mut extra_at = ifd_at + 2 + 12 * entries as u64 + 4;
    let mut extra: Vec<u8> = Vec::new();
    let mut ifd: Vec<u8> = Vec::new();
    ifd.extend_from_slice(&(entries as u16).to_le_bytes());
    let mut entry = |tag: u16, ty: u16, count: u32, inline: Option<u32>, bytes: &[u8]| {
        ifd.extend_from_slice(&tag.to_le_bytes());
        ifd.extend_from_slice(&ty.to_le_bytes());
        ifd.extend_from_slice(&count.to_le_bytes());
        if let Some(v) = inline {
            ifd.extend_from_slice(&v.to_le_bytes());
        } else {
            ifd.extend_from_slice(&(extra_at as u32).to_le_bytes());
            extra.extend_from_slice(bytes);
            extra_at += bytes.len() as u64;
            if extra.len() % 2 == 1 {
                extra.push(0);
                extra_at += 1;
            }
        }
    };
    let (short, long, double, ascii) = (3u16, 4u16, 12u16, 2u16);
    let offsets: Vec<u8> = (0..n)
        .flat_map(|i| ((8 + i * tile_bytes) as u32).to_le_bytes())
        .collect();
    let counts: Vec<u8> = (0..n)
        .flat_map(|_| (tile_bytes as u32).to_le_bytes())
        .collect();
    let f64s = |v: &[f64]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    let u16s: Vec<u8> = keys.iter().flat_map(|x| x.to_le_bytes()).collect();
    entry(256, long, 1, Some(w as u32), &[]);
    entry(257, long, 1, Some(h as u32), &[]);
    entry(258, short, 1, Some(32), &[]);
    entry(259, short, 1, Some(1), &[]);
    entry(262, short, 1, Some(1), &[]);
    entry(277, short, 1, Some(1), &[]);
    entry(284, short, 1, Some(1), &[]);
    entry(322, long, 1, Some(tile as u32), &[]);
    entry(323, long, 1, Some(tile as u32), &[]);
    if n == 1 {
        entry(324, long, 1, Some(8), &[]);
        entry(325, long, 1, Some(tile_bytes as u32), &[]);
    } else {
        entry(324, long, n as u32, None, &offsets);
        entry(325, long, n as u32, None, &counts);
    }
    entry(339, short, 1, Some(3), &[]);
    entry(33550, double, 3, None, &f64s(&scale));
    entry(33922, double, 6, None, &f64s(&tie));
    entry(34735, short, 16, None, &u16s);
    if let Some(t) = &nd_text {
        entry(42113, ascii, t.len() as u32, None, t.as_bytes());
    }
    ifd.extend_from_slice(&0u32.to_le_bytes());
    out.write_all(&ifd).map_err(io)?;
    out.write_all(&extra).map_err(io)?;
    out.flush().map_err(io)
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

    /// Writes extra tags into a test image's directory.
    type TagWriter<'a> = dyn Fn(&mut tiff::encoder::DirectoryEncoder<'_, &mut Cursor<Vec<u8>>, TiffKindStandard>)
        + 'a;

    /// A one-band f32 TIFF with the given extra tags (written by the `tiff` crate).
    fn tiff_with(w: u32, h: u32, data: &[f32], tags: &TagWriter<'_>) -> Vec<u8> {
        let mut out = Cursor::new(Vec::new());
        {
            let mut enc = TiffEncoder::new(&mut out).unwrap();
            let mut img = enc.new_image::<Gray32Float>(w, h).unwrap();
            tags(img.encoder());
            img.write_data(data).unwrap();
        }
        out.into_inner()
    }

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

    /// Equal grids: dimensions, cells, origin, frame, holes, and heights where valid.
    fn same(a: &Dem, b: &Dem) -> bool {
        (
            a.width(),
            a.height(),
            a.cell_x_m(),
            a.cell_y_m(),
            a.origin_m(),
        ) == (
            b.width(),
            b.height(),
            b.cell_x_m(),
            b.cell_y_m(),
            b.origin_m(),
        ) && a.map_frame() == b.map_frame()
            && a.nodata_mask() == b.nodata_mask()
            && (0..a.height()).all(|r| (0..a.width()).all(|c| a.get(c, r) == b.get(c, r)))
    }

    #[test]
    fn tiled_writer_round_trips_and_windows_read_few_tiles() {
        let mut heights: Vec<f32> = (0..300 * 200).map(|i| (i % 977) as f32 * 0.5).collect();
        heights[5] = f32::NAN;
        let mut mask = vec![false; heights.len()];
        mask[5] = true;
        let dem = Dem::with_nodata(300, 200, 2.0, 2.0, heights, Some(mask))
            .unwrap()
            .with_origin([1000.0, -9000.0]);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("tiled.tif");
        write_geotiff_tiled(&dem, &p, 32).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let Raster::Metric(back) = read(&bytes, &p).unwrap() else {
            panic!("metric")
        };
        assert!(same(&back, &dem));
        // A 40 x 30 window inside one or four tiles reads a small share of the file.
        let (win, n) = read_window_file(&p, &|_| Ok(Some([100, 70, 40, 30]))).unwrap();
        let Raster::Metric(win) = win else { panic!() };
        assert!(same(&win, &dem.window(100, 70, 40, 30).unwrap()));
        let tile = 32 * 32 * 4;
        assert!(
            n <= 4 * tile as u64 + 8192,
            "read {n} of {} bytes",
            bytes.len()
        );
        let (_, whole) = read_window_file(&p, &|_| Ok(None)).unwrap();
        // Uncompressed edge tiles are read without their padding.
        assert!(
            whole >= 300 * 200 * 4,
            "whole read {whole}, window {n}, file {}",
            bytes.len()
        );
    }
}
