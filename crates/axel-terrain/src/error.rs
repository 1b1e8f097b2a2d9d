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
    /// A window (`--window`, `window=`) that does not overlap the DEM: the window and the
    /// DEM's extent, both in the file's map coordinates (`units` says which).
    #[error(
        "the window {x_min},{y_min},{x_max},{y_max} does not overlap the DEM, which spans x {dem_x_min} .. {dem_x_max}, y {dem_y_min} .. {dem_y_max} ({units})"
    )]
    WindowOffDem {
        x_min: f64,
        y_min: f64,
        x_max: f64,
        y_max: f64,
        dem_x_min: f64,
        dem_y_min: f64,
        dem_x_max: f64,
        dem_y_max: f64,
        units: &'static str,
    },
    /// A cell size given for a grid whose file gives its own.
    #[error(
        "{path} gives its own cells ({cell_x} x {cell_y} m): a cell size is for a grid whose file gives none (a .npy, a TIFF without georeferencing tags)"
    )]
    CellGivenTwice {
        path: PathBuf,
        cell_x: f64,
        cell_y: f64,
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

/// The value of one field of a [`TerrainError`], as [`TerrainError::fields`] lists it.
#[derive(Debug, Clone, Copy)]
pub enum FieldValue<'a> {
    /// A size, count or index.
    Uint(u64),
    /// A measured or given value (NaN and the infinities included: they are often the point).
    Float(f64),
    /// A text (a name, a reason, a format).
    Text(&'a str),
    /// A file.
    Path(&'a Path),
    /// An optional field that is not there.
    Absent,
    /// The operating system's error.
    Io(&'a std::io::Error),
    /// The error this one wraps (its own kind and fields).
    Cause(&'a TerrainError),
}

/// A count as a [`FieldValue::Uint`].
fn uint(n: usize) -> FieldValue<'static> {
    FieldValue::Uint(n as u64)
}

impl TerrainError {
    /// The variant's name (`"NotFormat"`): what the bindings show as `kind`.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::InvalidDims { .. } => "InvalidDims",
            Self::TooLarge { .. } => "TooLarge",
            Self::LengthMismatch { .. } => "LengthMismatch",
            Self::InvalidCellSize { .. } => "InvalidCellSize",
            Self::NonFiniteHeight { .. } => "NonFiniteHeight",
            Self::WindowOutOfRange { .. } => "WindowOutOfRange",
            Self::WindowOffDem { .. } => "WindowOffDem",
            Self::CellGivenTwice { .. } => "CellGivenTwice",
            Self::InvalidParameter { .. } => "InvalidParameter",
            Self::NoSlopeSample { .. } => "NoSlopeSample",
            Self::Io { .. } => "Io",
            Self::UnknownFormat { .. } => "UnknownFormat",
            Self::NotFormat { .. } => "NotFormat",
            Self::Truncated { .. } => "Truncated",
            Self::Malformed { .. } => "Malformed",
            Self::UnsupportedSample { .. } => "UnsupportedSample",
            Self::UnsupportedCompression { .. } => "UnsupportedCompression",
            Self::Unsupported { .. } => "Unsupported",
            Self::DataMismatch { .. } => "DataMismatch",
            Self::BadDem { .. } => "BadDem",
            Self::CannotWrite { .. } => "CannotWrite",
            Self::NoBodyRadius { .. } => "NoBodyRadius",
            Self::ModelMismatch { .. } => "ModelMismatch",
            Self::Cancelled { .. } => "Cancelled",
        }
    }

    /// Every field of the variant as (name, value), in declaration order, named as the
    /// bindings show them: the Rust name, with the unit where the Rust name has none
    /// (`cell_x_m`); `UnsupportedCompression` adds its `format` ("TIFF"). The OS error of
    /// `Io` is `source`; the DEM error inside `BadDem` is `cause`.
    ///
    /// Long (one arm per variant) on purpose: the match is exhaustive, so a new variant does
    /// not compile until its fields are listed here.
    #[must_use]
    pub fn fields(&self) -> Vec<(&'static str, FieldValue<'_>)> {
        use FieldValue::{Float, Path as P, Text, Uint};
        match self {
            Self::InvalidDims {
                width,
                height,
                reason,
            } => vec![
                ("width", uint(*width)),
                ("height", uint(*height)),
                ("reason", Text(reason)),
            ],
            Self::TooLarge { width, height, max } => vec![
                ("width", uint(*width)),
                ("height", uint(*height)),
                ("max", uint(*max)),
            ],
            Self::LengthMismatch {
                width,
                height,
                expected,
                got,
            } => vec![
                ("width", uint(*width)),
                ("height", uint(*height)),
                ("expected", uint(*expected)),
                ("got", uint(*got)),
            ],
            Self::InvalidCellSize { cell_x, cell_y } => {
                vec![("cell_x_m", Float(*cell_x)), ("cell_y_m", Float(*cell_y))]
            }
            Self::CellGivenTwice {
                path,
                cell_x,
                cell_y,
            } => vec![
                ("path", P(path)),
                ("cell_x_m", Float(*cell_x)),
                ("cell_y_m", Float(*cell_y)),
            ],
            Self::NonFiniteHeight { col, row, value } => vec![
                ("col", uint(*col)),
                ("row", uint(*row)),
                ("value", Float(*value)),
            ],
            Self::WindowOutOfRange {
                col0,
                col1,
                row0,
                row1,
                width,
                height,
            } => vec![
                ("col0", uint(*col0)),
                ("col1", uint(*col1)),
                ("row0", uint(*row0)),
                ("row1", uint(*row1)),
                ("width", uint(*width)),
                ("height", uint(*height)),
            ],
            Self::WindowOffDem {
                x_min,
                y_min,
                x_max,
                y_max,
                dem_x_min,
                dem_y_min,
                dem_x_max,
                dem_y_max,
                units,
            } => vec![
                ("x_min", Float(*x_min)),
                ("y_min", Float(*y_min)),
                ("x_max", Float(*x_max)),
                ("y_max", Float(*y_max)),
                ("dem_x_min", Float(*dem_x_min)),
                ("dem_y_min", Float(*dem_y_min)),
                ("dem_x_max", Float(*dem_x_max)),
                ("dem_y_max", Float(*dem_y_max)),
                ("units", Text(units)),
            ],
            Self::InvalidParameter {
                name,
                value,
                reason,
            } => vec![
                ("name", Text(name)),
                ("value", Float(*value)),
                ("reason", Text(reason)),
            ],
            Self::NoSlopeSample { width, height } => {
                vec![("width", uint(*width)), ("height", uint(*height))]
            }
            Self::Io { path, source } => {
                vec![("path", P(path)), ("source", FieldValue::Io(source))]
            }
            Self::UnknownFormat { path } => vec![("path", P(path))],
            Self::NotFormat {
                path,
                format,
                found,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("found", Text(found)),
            ],
            Self::Truncated {
                path,
                format,
                needed,
                available,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("needed", Uint(*needed)),
                ("available", Uint(*available)),
            ],
            Self::Malformed {
                path,
                format,
                reason,
            }
            | Self::CannotWrite {
                path,
                format,
                reason,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("reason", Text(reason)),
            ],
            Self::UnsupportedSample {
                path,
                format,
                sample,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("sample", Text(sample)),
            ],
            Self::UnsupportedCompression {
                path,
                compression,
                code,
            } => vec![
                ("path", P(path)),
                ("format", Text("TIFF")),
                ("compression", Text(compression)),
                ("code", Uint(u64::from(*code))),
            ],
            Self::Unsupported {
                path,
                format,
                feature,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("feature", Text(feature)),
            ],
            Self::DataMismatch {
                path,
                format,
                width,
                height,
                expected,
                got,
            } => vec![
                ("path", P(path)),
                ("format", Text(format)),
                ("width", uint(*width)),
                ("height", uint(*height)),
                ("expected", Uint(*expected)),
                ("got", Uint(*got)),
            ],
            Self::BadDem { path, source } => {
                vec![("path", P(path)), ("cause", FieldValue::Cause(source))]
            }
            Self::NoBodyRadius { body } => {
                vec![("body", body.as_deref().map_or(FieldValue::Absent, Text))]
            }
            Self::ModelMismatch {
                dem_rows,
                model_rows,
            } => vec![
                ("dem_rows", uint(*dem_rows)),
                ("model_rows", uint(*model_rows)),
            ],
            Self::Cancelled { what } => vec![("what", Text(what))],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{FieldValue, TerrainError as T};
    use std::path::PathBuf;

    /// Checks `e`'s kind against its derived `Debug` (the variant's name comes first) and
    /// that its fields are `names`, each value the variant's own (found in its `Debug`),
    /// except the names in `added` (values that are not fields of the Rust variant).
    fn check(e: &T, names: &[&str], added: &[&str]) {
        let debug = format!("{e:?}");
        let rest = debug
            .strip_prefix(e.kind())
            .unwrap_or_else(|| panic!("{debug}"));
        assert!(rest.is_empty() || rest.starts_with([' ', '(']), "{debug}");
        let fields = e.fields();
        let got: Vec<&str> = fields.iter().map(|f| f.0).collect();
        assert_eq!(got, names, "{debug}");
        for (name, value) in fields {
            if added.contains(&name) {
                continue;
            }
            let text = match value {
                FieldValue::Uint(n) => n.to_string(),
                FieldValue::Float(x) => format!("{x:?}"),
                FieldValue::Text(s) => format!("{s:?}"),
                FieldValue::Path(p) => format!("{p:?}"),
                FieldValue::Absent => "None".to_owned(),
                FieldValue::Io(io) => format!("{:?}", io.kind()),
                FieldValue::Cause(inner) => format!("{inner:?}"),
            };
            assert!(debug.contains(&text), "{name} = {text} is not in {debug}");
        }
    }

    #[test]
    fn every_variant_lists_its_kind_and_all_its_fields() {
        let path = || PathBuf::from("/data/dem.tif");
        let samples: Vec<(T, &[&str])> = vec![
            (
                T::InvalidDims {
                    width: 3,
                    height: 0,
                    reason: "no rows",
                },
                &["width", "height", "reason"],
            ),
            (
                T::TooLarge {
                    width: 70_000,
                    height: 80_000,
                    max: 1_000_000,
                },
                &["width", "height", "max"],
            ),
            (
                T::LengthMismatch {
                    width: 4,
                    height: 5,
                    expected: 20,
                    got: 19,
                },
                &["width", "height", "expected", "got"],
            ),
            (
                T::InvalidCellSize {
                    cell_x: -0.25,
                    cell_y: f64::INFINITY,
                },
                &["cell_x_m", "cell_y_m"],
            ),
            (
                T::NonFiniteHeight {
                    col: 7,
                    row: 11,
                    value: f64::NAN,
                },
                &["col", "row", "value"],
            ),
            (
                T::WindowOutOfRange {
                    col0: 1,
                    col1: 12,
                    row0: 2,
                    row1: 13,
                    width: 10,
                    height: 9,
                },
                &["col0", "col1", "row0", "row1", "width", "height"],
            ),
            (
                T::InvalidParameter {
                    name: "band_rows",
                    value: 0.5,
                    reason: "must be whole",
                },
                &["name", "value", "reason"],
            ),
            (
                T::NoSlopeSample {
                    width: 6,
                    height: 1,
                },
                &["width", "height"],
            ),
            (
                T::Io {
                    path: path(),
                    source: std::io::Error::from(std::io::ErrorKind::NotFound),
                },
                &["path", "source"],
            ),
            (T::UnknownFormat { path: path() }, &["path"]),
            (
                T::NotFormat {
                    path: path(),
                    format: "GeoTIFF",
                    found: "PK\u{3}\u{4}".to_owned(),
                },
                &["path", "format", "found"],
            ),
            (
                T::Truncated {
                    path: path(),
                    format: "npy",
                    needed: 4096,
                    available: 100,
                },
                &["path", "format", "needed", "available"],
            ),
            (
                T::malformed(&path(), "PDS3", "no LINES"),
                &["path", "format", "reason"],
            ),
            (
                T::UnsupportedSample {
                    path: path(),
                    format: "GeoTIFF",
                    sample: "complex int16".to_owned(),
                },
                &["path", "format", "sample"],
            ),
            (
                T::UnsupportedCompression {
                    path: path(),
                    compression: "JPEG".to_owned(),
                    code: 7,
                },
                &["path", "format", "compression", "code"],
            ),
            (
                T::unsupported(&path(), "ASCII grid", "Fortran order"),
                &["path", "format", "feature"],
            ),
            (
                T::data_mismatch(&path(), "npy", 3, 2, 5),
                &["path", "format", "width", "height", "expected", "got"],
            ),
            (
                T::BadDem {
                    path: path(),
                    source: Box::new(T::InvalidCellSize {
                        cell_x: 0.0,
                        cell_y: 1.0,
                    }),
                },
                &["path", "cause"],
            ),
            (
                T::CannotWrite {
                    path: path(),
                    format: "ASCII grid",
                    reason: "cells not square".to_owned(),
                },
                &["path", "format", "reason"],
            ),
            (
                T::NoBodyRadius {
                    body: Some("Vesta".to_owned()),
                },
                &["body"],
            ),
            (T::NoBodyRadius { body: None }, &["body"]),
            (
                T::ModelMismatch {
                    dem_rows: 30,
                    model_rows: 29,
                },
                &["dem_rows", "model_rows"],
            ),
            (T::Cancelled { what: "detection" }, &["what"]),
        ];
        let mut kinds = std::collections::BTreeSet::new();
        for (e, names) in &samples {
            let added: &[&str] = if matches!(e, T::UnsupportedCompression { .. }) {
                &["format"]
            } else {
                &[]
            };
            check(e, names, added);
            kinds.insert(e.kind());
        }
        assert_eq!(kinds.len(), 22, "one sample per variant: {kinds:?}");
        let compression = &samples[14].0.fields()[1];
        assert!(matches!(compression, ("format", FieldValue::Text("TIFF"))));
    }
}
