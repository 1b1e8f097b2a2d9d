//! The one error type of `axel-terrain`: every failure names the input and the problem.
//!
//! May touch: nothing but std and thiserror. Add variants here; never panic on user input.

use std::path::{Path, PathBuf};

/// Result with [`TerrainError`].
pub type Result<T, E = TerrainError> = std::result::Result<T, E>;

/// Everything that can go wrong in `axel-terrain`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// A grid with zero rows or columns, or one whose dimensions overflow.
    #[error("invalid DEM dimensions {width} x {height}: {reason}")]
    InvalidDims {
        width: usize,
        height: usize,
        reason: &'static str,
    },
    /// More points than [`crate::Dem::MAX_POINTS`]; refused before any allocation.
    #[error("DEM of {width} x {height} points is larger than the limit of {max} points")]
    TooLarge {
        width: usize,
        height: usize,
        max: usize,
    },
    /// The height buffer does not hold width × height values.
    #[error("DEM of {width} x {height} needs {expected} heights, got {got}")]
    LengthMismatch {
        width: usize,
        height: usize,
        expected: usize,
        got: usize,
    },
    /// Cell sizes must be finite and positive.
    #[error("invalid cell size {cell_x} x {cell_y} m: must be finite and > 0")]
    InvalidCellSize { cell_x: f64, cell_y: f64 },
    /// A height that is NaN or infinite at a point not marked as no-data.
    #[error("non-finite height {value} at column {col}, row {row} (mark it as no-data instead)")]
    NonFiniteHeight { col: usize, row: usize, value: f64 },
    /// A requested window that does not fit inside the DEM.
    #[error("window {col0}..{col1} x {row0}..{row1} is outside the {width} x {height} DEM")]
    WindowOutOfRange {
        col0: usize,
        col1: usize,
        row0: usize,
        row1: usize,
        width: usize,
        height: usize,
    },
    /// An invalid parameter value (generator, plane model, detection...).
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A DEM from which no terrain-plane slope can be taken (one row, or holes everywhere).
    #[error("DEM of {width} x {height} has no point with a valid neighbour row: no plane slope")]
    NoSlopeSample { width: usize, height: usize },
    /// The operating system refused to read or write a file.
    #[error("cannot access {path}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A DEM file whose extension names no format this crate reads or writes.
    #[error("{path}: unknown DEM format (expected .tif/.tiff, .asc, .npy, .img or .lbl)")]
    UnknownFormat { path: PathBuf },
    /// A file whose magic bytes do not match the format its extension names.
    #[error("{path} is not a {format} file (its first bytes are {found:?})")]
    NotFormat {
        path: PathBuf,
        format: &'static str,
        found: String,
    },
    /// A file that ends before the data its header announces.
    #[error("{path}: truncated {format} file: needs {needed} bytes, has {available}")]
    Truncated {
        path: PathBuf,
        format: &'static str,
        needed: u64,
        available: u64,
    },
    /// A header or structure that cannot be parsed.
    #[error("{path}: corrupt {format} file: {reason}")]
    Malformed {
        path: PathBuf,
        format: &'static str,
        reason: String,
    },
    /// A sample type (bits, signedness, float, byte order, bands) this crate does not read.
    #[error("{path}: unsupported {format} sample type {sample}")]
    UnsupportedSample {
        path: PathBuf,
        format: &'static str,
        sample: String,
    },
    /// A compression other than none, LZW, Deflate or `PackBits`.
    #[error(
        "{path}: unsupported TIFF compression {compression} (code {code}); use none, LZW or Deflate"
    )]
    UnsupportedCompression {
        path: PathBuf,
        compression: String,
        code: u16,
    },
    /// A layout or georeference feature this crate does not read (rotated or geographic
    /// grids, Fortran order, non-metre units ...).
    #[error("{path}: unsupported {format} feature: {feature}")]
    Unsupported {
        path: PathBuf,
        format: &'static str,
        feature: String,
    },
    /// Grid dimensions that disagree with the amount of data in the file.
    #[error(
        "{path}: {format} header says {width} x {height} = {expected} values, the data holds {got}"
    )]
    DataMismatch {
        path: PathBuf,
        format: &'static str,
        width: usize,
        height: usize,
        expected: u64,
        got: u64,
    },
    /// A file whose grid is not a valid DEM (zero or absurd size, bad cell size, a
    /// non-finite height not under the no-data value); the source says which.
    #[error("{path}: invalid DEM")]
    BadDem {
        path: PathBuf,
        #[source]
        source: Box<TerrainError>,
    },
    /// A DEM that cannot be written in the format asked for.
    #[error("cannot write {path} as {format}: {reason}")]
    CannotWrite {
        path: PathBuf,
        format: &'static str,
        reason: String,
    },
    /// A geographic grid whose body radius neither the file nor the body's name gives.
    #[error(
        "geographic grid of {}: the file gives no body radius and no known body name; pass --body-radius-m",
        body.as_deref().unwrap_or("an unnamed body")
    )]
    NoBodyRadius { body: Option<String> },
    /// A terrain model built for a DEM with another number of rows.
    #[error("terrain model has {model_rows} planes but the DEM has {dem_rows} rows")]
    ModelMismatch { dem_rows: usize, model_rows: usize },
    /// The caller's progress hook asked the computation to stop.
    #[error("{what} cancelled by the caller")]
    Cancelled { what: &'static str },
}

impl TerrainError {
    /// A `format` file at `path` that breaks its format's rules, with the `reason`.
    pub(crate) fn malformed(path: &Path, format: &'static str, reason: impl Into<String>) -> Self {
        Self::Malformed {
            path: path.to_path_buf(),
            format,
            reason: reason.into(),
        }
    }

    /// A `format` file at `path` using a `feature` this reader does not support.
    pub(crate) fn unsupported(
        path: &Path,
        format: &'static str,
        feature: impl Into<String>,
    ) -> Self {
        Self::Unsupported {
            path: path.to_path_buf(),
            format,
            feature: feature.into(),
        }
    }

    /// A `format` header of `width` × `height` whose data holds `got` values.
    pub(crate) fn data_mismatch(
        path: &Path,
        format: &'static str,
        width: usize,
        height: usize,
        got: u64,
    ) -> Self {
        Self::DataMismatch {
            path: path.to_path_buf(),
            format,
            width,
            height,
            expected: (width as u64).saturating_mul(height as u64),
            got,
        }
    }
}
