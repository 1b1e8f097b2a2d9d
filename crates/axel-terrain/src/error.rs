//! The one error type of `axel-terrain`: every failure names the input and the problem.
//!
//! May touch: nothing but std and thiserror. Add variants here; never panic on user input.

use std::path::PathBuf;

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
    /// The operating system refused to read or write a file.
    #[error("cannot access {path}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}
