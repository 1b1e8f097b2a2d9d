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
//! Files: `read` (header checks, whole and windowed decoding), `georef` (the georeference
//! tags and `GeoKey`s), `write` (strip writers, labels), `tiled` (the tiled writer).
//!
//! May touch: the `tiff` crate; files only through the caller.

mod georef;
mod read;
mod tiled;
mod write;

use std::path::Path;

use tiff::TiffError;
use tiff::encoder::{Compression, DeflateLevel};

use crate::error::TerrainError;

pub(super) use read::{is_placed, read, read_window_bytes, read_window_file};
pub use tiled::write_geotiff_tiled;
pub(super) use write::encode_f32;
#[cfg(test)]
pub(crate) use write::read_labels;
pub(crate) use write::write_label_geotiff_streamed;
pub use write::{write_geotiff, write_label_geotiff};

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
/// `GeoKey`: `ProjectedCSTypeGeoKey` (the projected CRS's EPSG code).
const KEY_PROJECTED_CS_TYPE: u16 = 3072;
/// A `GeoKey` value meaning "user-defined".
const USER_DEFINED: u16 = 32767;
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
pub(crate) fn is_tiff(head: &[u8]) -> bool {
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

/// Test helpers shared by the `GeoTIFF` modules.
#[cfg(test)]
pub(crate) mod test_support {
    use std::io::Cursor;

    use tiff::encoder::colortype::Gray32Float;
    use tiff::encoder::{TiffEncoder, TiffKindStandard};

    use crate::dem::Dem;

    /// Writes extra tags into a test image's directory.
    pub(crate) type TagWriter<'a> = dyn Fn(&mut tiff::encoder::DirectoryEncoder<'_, &mut Cursor<Vec<u8>>, TiffKindStandard>)
        + 'a;

    /// A one-band f32 TIFF with the given extra tags (written by the `tiff` crate).
    pub(crate) fn tiff_with(w: u32, h: u32, data: &[f32], tags: &TagWriter<'_>) -> Vec<u8> {
        let mut out = Cursor::new(Vec::new());
        {
            let mut enc = TiffEncoder::new(&mut out).unwrap();
            let mut img = enc.new_image::<Gray32Float>(w, h).unwrap();
            tags(img.encoder());
            img.write_data(data).unwrap();
        }
        out.into_inner()
    }

    /// Equal grids: dimensions, cells, origin, frame, holes, and heights where valid.
    pub(crate) fn same(a: &Dem, b: &Dem) -> bool {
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
}
