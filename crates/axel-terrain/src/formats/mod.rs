//! DEM file formats, pure Rust: `GeoTIFF`, ESRI ASCII grid, `NumPy` `.npy`, PDS3 `.IMG`/`.LBL`.
//!
//! Entry points: [`read_dem`] and [`write_dem`] pick the format by extension and check it
//! by magic bytes; [`read_dem_bytes`] reads from memory (tests, fuzzing); the per-format
//! functions [`read_npy_with_cell`], [`write_geotiff`] and [`write_label_geotiff`] expose
//! the options the generic pair does not.
//!
//! Georeference convention, the same in every format: `Dem::origin_m` is the centre of
//! cell (column 0, row 0); x is the map easting (column index grows with x) and y is the
//! *negated* map northing, so that on a north-up raster the row index grows with y, as the
//! DEM frame wants (y down the slope; for Shackleton's north wall "down" is south). Rows are
//! kept in file order: row 0 is the first row stored, which in `GeoTIFF`, ESRI ASCII and PDS3
//! is the northernmost. `NumPy` files carry no georeference: origin (0, 0), cell 1 m unless
//! the caller says otherwise.
//!
//! Bad input never panics and never allocates before the header's dimensions have been
//! checked with [`Dem::checked_len`] and against the file's length; every error names the
//! file ([`TerrainError`] variants with a `path`).
//!
//! May touch: the file system (only the paths it is given, and a PDS3 label's image file
//! beside it), the `tiff` crate.

mod asc;
mod geotiff;
mod npy;
mod pds3;
mod samples;

use std::path::Path;

use crate::dem::Dem;
use crate::error::{Result, TerrainError};

pub use geotiff::{TiffCompression, write_geotiff, write_label_geotiff};
pub use npy::read_npy_with_cell;

/// A DEM file format this crate reads (all four) and writes (all but PDS3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DemFormat {
    /// `GeoTIFF` (`.tif`, `.tiff`): strips or tiles, f32/f64/i16/u16/i32/u8/i8/u32 samples.
    GeoTiff,
    /// ESRI ASCII grid (`.asc`).
    EsriAscii,
    /// `NumPy` array (`.npy`), 2-D, C order.
    Npy,
    /// PDS3 image with an attached (`.img`) or detached (`.lbl`) ODL label.
    Pds3,
}

impl DemFormat {
    /// The format an extension names (case-insensitive), if any.
    pub fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "tif" | "tiff" | "gtiff" => Some(Self::GeoTiff),
            "asc" => Some(Self::EsriAscii),
            "npy" => Some(Self::Npy),
            "img" | "lbl" => Some(Self::Pds3),
            _ => None,
        }
    }

    /// The format these first bytes of a file announce, if any.
    pub fn sniff(head: &[u8]) -> Option<Self> {
        if geotiff::is_tiff(head) {
            Some(Self::GeoTiff)
        } else if npy::is_npy(head) {
            Some(Self::Npy)
        } else if pds3::is_label(head) {
            Some(Self::Pds3)
        } else if asc::is_asc(head) {
            Some(Self::EsriAscii)
        } else {
            None
        }
    }

    /// The format's short human name.
    pub fn name(self) -> &'static str {
        match self {
            Self::GeoTiff => "GeoTIFF",
            Self::EsriAscii => "ESRI ASCII grid",
            Self::Npy => "NumPy .npy",
            Self::Pds3 => "PDS3",
        }
    }
}

/// Reads a DEM, choosing the format by extension and checking it by magic bytes (a file
/// with no known extension is read if its magic bytes name a format).
///
/// A `.img` without an attached label is read with the `.lbl`/`.LBL` beside it; a `.lbl`
/// reads the image its `^IMAGE` pointer names.
pub fn read_dem(path: &Path) -> Result<Dem> {
    let bytes = read_file(path)?;
    let format = match DemFormat::from_extension(path) {
        Some(format) => format,
        None => DemFormat::sniff(&bytes).ok_or_else(|| TerrainError::UnknownFormat {
            path: path.to_path_buf(),
        })?,
    };
    if format == DemFormat::Pds3 {
        return pds3::read_path(&bytes, path);
    }
    read_dem_bytes(&bytes, format, path)
}

/// Reads a DEM of `format` from the bytes of a whole file; `path` only names it in errors.
///
/// PDS3 here means an attached label (the image follows the label in `bytes`).
pub fn read_dem_bytes(bytes: &[u8], format: DemFormat, path: &Path) -> Result<Dem> {
    let sniffed = DemFormat::sniff(bytes);
    if sniffed != Some(format) {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: format.name(),
            found: describe_head(bytes),
        });
    }
    match format {
        DemFormat::GeoTiff => geotiff::read(bytes, path),
        DemFormat::EsriAscii => asc::read(bytes, path),
        DemFormat::Npy => npy::read(bytes, path, 1.0, 1.0),
        DemFormat::Pds3 => pds3::read_attached(bytes, path),
    }
}

/// Writes a DEM in the format its extension names (`GeoTIFF`: uncompressed f32; ESRI ASCII;
/// `NumPy` f32). PDS3 is read-only.
pub fn write_dem(dem: &Dem, path: &Path) -> Result<()> {
    let bytes = match DemFormat::from_extension(path) {
        Some(DemFormat::GeoTiff) => geotiff::encode_f32(dem, TiffCompression::None, path)?,
        Some(DemFormat::EsriAscii) => asc::encode(dem, path)?,
        Some(DemFormat::Npy) => npy::encode(dem),
        Some(DemFormat::Pds3) => {
            return Err(TerrainError::CannotWrite {
                path: path.to_path_buf(),
                format: DemFormat::Pds3.name(),
                reason: "PDS3 is read-only here; write .tif, .asc or .npy".to_owned(),
            });
        }
        None => {
            return Err(TerrainError::UnknownFormat {
                path: path.to_path_buf(),
            });
        }
    };
    write_file(path, &bytes)
}

/// Reads a whole file, naming it on failure.
fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a whole file, naming it on failure.
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The first bytes of a file, printable, for error messages.
fn describe_head(bytes: &[u8]) -> String {
    bytes
        .iter()
        .take(8)
        .flat_map(|&b| std::ascii::escape_default(b))
        .map(char::from)
        .collect()
}

/// Builds the DEM, naming the file when the grid is not a valid DEM.
fn build_dem(
    path: &Path,
    width: usize,
    height: usize,
    cell_m: [f64; 2],
    origin_m: [f64; 2],
    heights: Vec<f32>,
    nodata: Option<Vec<bool>>,
) -> Result<Dem> {
    Dem::with_nodata(width, height, cell_m[0], cell_m[1], heights, nodata)
        .map(|dem| dem.with_origin(origin_m))
        .map_err(|e| bad_dem(path, e))
}

/// Wraps a DEM validation error with the file it came from.
fn bad_dem(path: &Path, source: TerrainError) -> TerrainError {
    TerrainError::BadDem {
        path: path.to_path_buf(),
        source: Box::new(source),
    }
}

/// Checks header dimensions before any allocation, naming the file.
fn checked_len(path: &Path, width: usize, height: usize) -> Result<usize> {
    Dem::checked_len(width, height).map_err(|e| bad_dem(path, e))
}

/// A no-data value for writing `dem`: `None` without holes, else -9999 unless a valid
/// height equals it, else the lowest f32.
#[expect(
    clippy::float_cmp,
    reason = "no-data values and unit scales are matched exactly, as GDAL does"
)]
fn pick_nodata(dem: &Dem) -> Option<f32> {
    let mask = dem.nodata_mask()?;
    let used = |v: f32| {
        dem.heights()
            .iter()
            .zip(mask)
            .any(|(&h, &hole)| !hole && h == v)
    };
    [-9999.0, f32::MIN, f32::MAX]
        .into_iter()
        .find(|&v| !used(v))
}

/// The heights with every no-data cell set to `fill`.
fn heights_filled(dem: &Dem, fill: f32) -> Vec<f32> {
    match dem.nodata_mask() {
        None => dem.heights().to_vec(),
        Some(mask) => dem
            .heights()
            .iter()
            .zip(mask)
            .map(|(&h, &hole)| if hole { fill } else { h })
            .collect(),
    }
}

/// Map position of cell (0, 0)'s centre from `origin_m` (see the module doc):
/// (easting, northing).
fn map_centre0(dem: &Dem) -> (f64, f64) {
    let [x, y] = dem.origin_m();
    (x, -y)
}
