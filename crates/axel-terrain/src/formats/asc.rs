//! ESRI ASCII grid (`.asc`) reader and writer.
//!
//! Entry points: [`read`], [`encode`], [`is_asc`].
//!
//! Header keys (any case, any order): `ncols`, `nrows`, `xllcorner` or `xllcenter`,
//! `yllcorner` or `yllcenter`, `cellsize` or `dx` + `dy`, optional `NODATA_value`. The grid
//! lists the NORTH row first; rows are kept in file order, so file row k is DEM row k and the
//! row index grows southward, i.e. with y = −northing (module doc of `formats`). The
//! lower-left reference is the south-west corner (or centre) of the LAST row. Values are
//! parsed as f32 (correctly rounded), values equal to `NODATA_value` become holes; written
//! values use the shortest text that reads back to the same f32.
//!
//! May touch: nothing outside this module and `formats`.

use std::fmt::Write as _;
use std::path::Path;

use super::{build_dem, checked_len, heights_filled, map_centre0, pick_nodata};
use crate::dem::Dem;
use crate::error::{Result, TerrainError};

/// Format name in errors.
const FORMAT: &str = "ESRI ASCII grid";
/// Header keywords.
const KEYS: [&str; 11] = [
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "dx",
    "dy",
    "nodata_value",
    "nodata",
];

/// Whether `head` starts (after blanks) with an ESRI ASCII grid header keyword.
pub(super) fn is_asc(head: &[u8]) -> bool {
    let head = &head[..head.len().min(64)];
    let start = head
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(head.len());
    let word: String = head[start..]
        .iter()
        .take_while(|b| b.is_ascii_alphabetic() || **b == b'_')
        .map(|&b| char::from(b.to_ascii_lowercase()))
        .collect();
    KEYS.contains(&word.as_str())
}

/// A malformed-file error with `reason`.
fn malformed(path: &Path, reason: impl Into<String>) -> TerrainError {
    TerrainError::malformed(path, FORMAT, reason)
}

/// The parsed header.
#[derive(Default)]
struct Header {
    /// Columns.
    ncols: Option<usize>,
    /// Rows.
    nrows: Option<usize>,
    /// x of the west edge (`true`: it is a cell centre).
    xll: Option<(f64, bool)>,
    /// Northing of the south edge of the last row (`true`: a cell centre).
    yll: Option<(f64, bool)>,
    /// Square cell size.
    cellsize: Option<f64>,
    /// Cell size in x.
    dx: Option<f64>,
    /// Cell size in y.
    dy: Option<f64>,
    /// Raw no-data text.
    nodata: Option<String>,
}

/// Reads an ESRI ASCII grid from the bytes of a whole file.
#[expect(
    clippy::float_cmp,
    reason = "no-data values and unit scales are matched exactly, as GDAL does"
)]
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Dem> {
    let mut hdr = Header::default();
    let mut pos = 0;
    // Header lines: "key value"; the first line that starts with a number begins the data.
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i + 1);
        let line = std::str::from_utf8(&bytes[pos..end])
            .map_err(|_| malformed(path, "header is not text"))?;
        let mut tokens = line.split_ascii_whitespace();
        let Some(key) = tokens.next() else {
            pos = end;
            continue;
        };
        if key.parse::<f64>().is_ok() {
            break;
        }
        let value = tokens
            .next()
            .ok_or_else(|| malformed(path, format!("header key {key:?} has no value")))?;
        let num = || -> Result<f64> {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| malformed(path, format!("{key} {value:?} is not a finite number")))
        };
        let count = || -> Result<usize> {
            value
                .parse::<usize>()
                .map_err(|_| malformed(path, format!("{key} {value:?} is not a whole number")))
        };
        match key.to_ascii_lowercase().as_str() {
            "ncols" => hdr.ncols = Some(count()?),
            "nrows" => hdr.nrows = Some(count()?),
            "xllcorner" => hdr.xll = Some((num()?, false)),
            "xllcenter" | "xllcentre" => hdr.xll = Some((num()?, true)),
            "yllcorner" => hdr.yll = Some((num()?, false)),
            "yllcenter" | "yllcentre" => hdr.yll = Some((num()?, true)),
            "cellsize" => hdr.cellsize = Some(num()?),
            "dx" => hdr.dx = Some(num()?),
            "dy" => hdr.dy = Some(num()?),
            "nodata_value" | "nodata" => hdr.nodata = Some(value.to_owned()),
            _ => return Err(malformed(path, format!("unknown header key {key:?}"))),
        }
        pos = end;
    }
    let need = |v: Option<usize>, name: &str| {
        v.ok_or_else(|| malformed(path, format!("header has no {name}")))
    };
    let width = need(hdr.ncols, "ncols")?;
    let height = need(hdr.nrows, "nrows")?;
    let (xll, x_centre) = hdr
        .xll
        .ok_or_else(|| malformed(path, "header has no xllcorner/xllcenter"))?;
    let (yll, y_centre) = hdr
        .yll
        .ok_or_else(|| malformed(path, "header has no yllcorner/yllcenter"))?;
    let (dx, dy) = match (hdr.cellsize, hdr.dx, hdr.dy) {
        (Some(c), None, None) => (c, c),
        (None, Some(dx), Some(dy)) => (dx, dy),
        _ => return Err(malformed(path, "header needs cellsize, or dx and dy")),
    };
    let nodata: Option<f32> = hdr
        .nodata
        .map(|t| {
            t.parse::<f32>()
                .map_err(|_| malformed(path, format!("NODATA_value {t:?} is not a number")))
        })
        .transpose()?;
    let len = checked_len(path, width, height)?;

    let data =
        std::str::from_utf8(&bytes[pos..]).map_err(|_| malformed(path, "data is not text"))?;
    // Every value takes at least one character and one separator: refuse before allocating.
    if len > data.len().div_ceil(2) {
        return Err(mismatch(
            path,
            width,
            height,
            data.split_ascii_whitespace().count(),
        ));
    }
    let mut heights = Vec::with_capacity(len);
    let mut mask: Option<Vec<bool>> = None;
    let mut tokens = data.split_ascii_whitespace();
    for (i, tok) in tokens.by_ref().take(len).enumerate() {
        let v: f32 = tok.parse().map_err(|_| {
            malformed(
                path,
                format!(
                    "value {tok:?} at row {}, column {} is not a number",
                    i / width,
                    i % width
                ),
            )
        })?;
        let hole = nodata.is_some_and(|nd| v == nd || (nd.is_nan() && v.is_nan()));
        if hole {
            mask.get_or_insert_with(|| vec![false; len])[i] = true;
            heights.push(f32::NAN);
        } else {
            heights.push(v);
        }
    }
    let extra = tokens.count();
    if heights.len() != len || extra != 0 {
        return Err(mismatch(path, width, height, heights.len() + extra));
    }
    let x0 = if x_centre { xll } else { xll + 0.5 * dx };
    let y_last = if y_centre { yll } else { yll + 0.5 * dy };
    let northing0 = y_last + (height - 1) as f64 * dy;
    build_dem(
        path,
        width,
        height,
        [dx, dy],
        [x0, -northing0],
        heights,
        mask,
    )
}

/// Dims-vs-data error.
fn mismatch(path: &Path, width: usize, height: usize, got: usize) -> TerrainError {
    TerrainError::data_mismatch(path, FORMAT, width, height, got as u64)
}

/// The text of `dem` as an ESRI ASCII grid (corner-registered; `dx`/`dy` when the cells
/// are not square; `NODATA_value` only when it has holes).
#[expect(
    clippy::float_cmp,
    reason = "no-data values and unit scales are matched exactly, as GDAL does"
)]
pub(super) fn encode(dem: &Dem, path: &Path) -> Result<Vec<u8>> {
    let (w, h) = (dem.width(), dem.height());
    let (dx, dy) = (dem.cell_x_m(), dem.cell_y_m());
    let (easting0, northing0) = map_centre0(dem);
    let xll = easting0 - 0.5 * dx;
    let yll = northing0 - (h - 1) as f64 * dy - 0.5 * dy;
    let mut s = String::with_capacity(dem.len() * 10 + 200);
    let fmt_err = |_| TerrainError::CannotWrite {
        path: path.to_path_buf(),
        format: FORMAT,
        reason: "text formatting failed".to_owned(),
    };
    write!(
        s,
        "ncols {w}\nnrows {h}\nxllcorner {xll:?}\nyllcorner {yll:?}\n"
    )
    .map_err(fmt_err)?;
    if dx == dy {
        writeln!(s, "cellsize {dx:?}").map_err(fmt_err)?;
    } else {
        writeln!(s, "dx {dx:?}\ndy {dy:?}").map_err(fmt_err)?;
    }
    let nodata = pick_nodata(dem);
    let filled;
    let values: &[f32] = match nodata {
        Some(nd) => {
            writeln!(s, "NODATA_value {nd:?}").map_err(fmt_err)?;
            filled = heights_filled(dem, nd);
            &filled
        }
        None => dem.heights(),
    };
    for row in values.chunks_exact(w) {
        for (c, v) in row.iter().enumerate() {
            if c > 0 {
                s.push(' ');
            }
            write!(s, "{v:?}").map_err(fmt_err)?;
        }
        s.push('\n');
    }
    Ok(s.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_row_first_and_lower_left_corner() {
        let text =
            b"NCOLS 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 2\nnodata_value -9999\n\
                     1 2 3\n4 -9999 6\n";
        let dem = read(text, Path::new("t.asc")).unwrap();
        assert_eq!(dem.get(0, 0), Some(1.0)); // first file row is DEM row 0 (north)
        assert_eq!(dem.get(1, 1), None);
        // Row 0's centre: east 101, north 200 + 2 + 1 = 203 -> y = -203.
        assert_eq!(dem.origin_m(), [101.0, -203.0]);
    }

    #[test]
    fn centre_registration_and_dx_dy() {
        let text = b"ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ndx 1\ndy 3\n1 2 3 4";
        let dem = read(text, Path::new("t.asc")).unwrap();
        assert_eq!((dem.cell_x_m(), dem.cell_y_m()), (1.0, 3.0));
        assert_eq!(dem.origin_m(), [0.0, -3.0]);
        let back = read(
            &encode(&dem, Path::new("t.asc")).unwrap(),
            Path::new("t.asc"),
        )
        .unwrap();
        assert_eq!(back, dem);
    }
}
