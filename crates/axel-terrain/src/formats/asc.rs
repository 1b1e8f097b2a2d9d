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

use super::{
    Geometry, Pick, Raster, build_dem, checked_len, heights_filled, map_centre0, pick_nodata,
};
use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::georef::MapFrame;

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

/// What an ESRI ASCII header says.
struct Grid {
    width: usize,
    height: usize,
    /// [dx, dy], m.
    cell_m: [f64; 2],
    /// Centre of the first (north-west) cell, DEM frame (x = easting, y = −northing).
    origin_m: [f64; 2],
    nodata: Option<f32>,
}

impl Grid {
    /// Its geometry, for choosing a window.
    fn geometry(&self) -> Geometry {
        Geometry::Metric {
            dims: [self.width, self.height],
            cell_m: self.cell_m,
            origin_m: self.origin_m,
            frame: MapFrame::default(),
        }
    }

    /// Whether `v` is the no-data value.
    #[expect(
        clippy::float_cmp,
        reason = "no-data values are matched exactly, as GDAL does"
    )]
    fn is_hole(&self, v: f32) -> bool {
        self.nodata
            .is_some_and(|nd| v == nd || (nd.is_nan() && v.is_nan()))
    }

    /// Parses the value `tok` of cell (col, row).
    fn value(tok: &str, col: usize, row: usize, path: &Path) -> Result<f32> {
        tok.parse().map_err(|_| {
            malformed(
                path,
                format!("value {tok:?} at row {row}, column {col} is not a number"),
            )
        })
    }
}

/// Parses the header at the start of `bytes`; returns it and where the data starts. With
/// `more_follows` (the file goes on past `bytes`) a header that fills all of `bytes` is an
/// error, not a grid without data.
fn parse_header(bytes: &[u8], path: &Path, more_follows: bool) -> Result<(Grid, usize)> {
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
    if more_follows && pos >= bytes.len() {
        return Err(malformed(path, "header runs past its first 64 kB"));
    }
    checked_len(path, width, height)?;
    let x0 = if x_centre { xll } else { xll + 0.5 * dx };
    let y_last = if y_centre { yll } else { yll + 0.5 * dy };
    let northing0 = y_last + (height - 1) as f64 * dy;
    Ok((
        Grid {
            width,
            height,
            cell_m: [dx, dy],
            origin_m: [x0, -northing0],
            nodata,
        },
        pos,
    ))
}

/// Reads an ESRI ASCII grid from the bytes of a whole file.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Dem> {
    let (g, pos) = parse_header(bytes, path, false)?;
    let (width, height) = (g.width, g.height);
    let len = width * height;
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
        let v = Grid::value(tok, i % width, i / width, path)?;
        if g.is_hole(v) {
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
    build_dem(path, width, height, g.cell_m, g.origin_m, heights, mask)
}

/// Reads from the grid at `path` only what the pixel window `pick` chooses from its
/// geometry needs (whole grid when it returns `None`): the header, the values before the
/// window skipped as text without parsing, the window's rows parsed, nothing after them
/// read (so values missing or extra after the window are not seen) unless the window
/// reaches the last row: then the rest of the file must hold no value. Returns the DEM and
/// the bytes read.
pub(super) fn read_window_path(path: &Path, pick: &Pick<'_>) -> Result<(Raster, u64)> {
    let (file, file_len) = super::open_with_len(path)?;
    read_window_from(
        std::io::BufReader::with_capacity(1 << 16, file),
        file_len,
        path,
        pick,
    )
}

/// [`read_window_path`] on any buffered source of `file_len` bytes (`path` names it in
/// errors); its buffer must hold the whole header on the first fill (64 kB for a file).
pub(super) fn read_window_from<R: std::io::BufRead>(
    mut r: R,
    file_len: u64,
    path: &Path,
    pick: &Pick<'_>,
) -> Result<(Raster, u64)> {
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let head = r.fill_buf().map_err(io)?.to_vec();
    if !is_asc(&head) {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: FORMAT,
            found: super::describe_head(&head),
        });
    }
    let (g, pos) = parse_header(&head, path, (head.len() as u64) < file_len)?;
    r.consume(pos);
    let whole = [0, 0, g.width, g.height];
    let [c0, r0, w, rows] = pick(&g.geometry())?.unwrap_or(whole);
    if c0.saturating_add(w) > g.width || r0.saturating_add(rows) > g.height || w == 0 || rows == 0 {
        return Err(TerrainError::WindowOutOfRange {
            col0: c0,
            col1: c0.saturating_add(w),
            row0: r0,
            row1: r0.saturating_add(rows),
            width: g.width,
            height: g.height,
        });
    }
    let mut t = Tokens {
        r,
        read: pos as u64,
        seen: 0,
        tok: Vec::new(),
    };
    let ended = |seen| mismatch(path, g.width, g.height, seen);
    // Every value takes at least one character and one separator: refuse before
    // allocating (counting the values there are, for the message).
    let len = w * rows;
    if len as u64 > (file_len - pos as u64).div_ceil(2) {
        t.skip(usize::MAX).map_err(io)?;
        return Err(ended(t.seen));
    }
    t.skip(r0 * g.width + c0).map_err(io)?;
    let mut heights = Vec::with_capacity(len);
    let mut mask: Option<Vec<bool>> = None;
    for row in r0..r0 + rows {
        if row > r0 {
            t.skip(g.width - w).map_err(io)?;
        }
        for col in c0..c0 + w {
            if !t.next().map_err(io)? {
                return Err(ended(t.seen));
            }
            let tok =
                std::str::from_utf8(&t.tok).map_err(|_| malformed(path, "data is not text"))?;
            let v = Grid::value(tok, col, row, path)?;
            if g.is_hole(v) {
                mask.get_or_insert_with(|| vec![false; len])[heights.len()] = true;
                heights.push(f32::NAN);
            } else {
                heights.push(v);
            }
        }
    }
    if r0 + rows == g.height {
        // A window down to the last row (the whole grid, a streamed band) reads the rest
        // too: values beyond the grid are refused, as the whole read refuses them.
        t.skip(g.width - c0 - w).map_err(io)?;
        if t.next().map_err(io)? {
            t.skip(usize::MAX).map_err(io)?;
            return Err(ended(t.seen));
        }
    }
    // The origin a window of the whole grid gets (Dem::window: x_m(c0), y_m(r0)).
    let origin = [
        g.origin_m[0] + c0 as f64 * g.cell_m[0],
        g.origin_m[1] + r0 as f64 * g.cell_m[1],
    ];
    let dem = build_dem(path, w, rows, g.cell_m, origin, heights, mask)?;
    Ok((Raster::Metric(dem), t.read))
}

/// Whitespace-separated values read from a buffered file, counted.
struct Tokens<R: std::io::BufRead> {
    r: R,
    /// Bytes consumed.
    read: u64,
    /// Values passed (skipped or read).
    seen: usize,
    /// The last value read.
    tok: Vec<u8>,
}

impl<R: std::io::BufRead> Tokens<R> {
    /// Consumes bytes while `keep(byte)` holds, appending them to `tok` when `save`;
    /// returns whether any byte is left.
    fn take_while(&mut self, keep: fn(u8) -> bool, save: bool) -> std::io::Result<bool> {
        loop {
            let buf = self.r.fill_buf()?;
            if buf.is_empty() {
                return Ok(false);
            }
            let n = buf.iter().position(|&b| !keep(b)).unwrap_or(buf.len());
            if save {
                self.tok.extend_from_slice(&buf[..n]);
            }
            let whole = n == buf.len();
            self.r.consume(n);
            self.read += n as u64;
            if !whole {
                return Ok(true);
            }
        }
    }

    /// Reads the next value into `tok`; false at the end of the file.
    fn next(&mut self) -> std::io::Result<bool> {
        self.tok.clear();
        if !self.take_while(|b| b.is_ascii_whitespace(), false)? {
            return Ok(false);
        }
        self.take_while(|b| !b.is_ascii_whitespace(), true)?;
        self.seen += 1;
        Ok(true)
    }

    /// Skips `n` values without parsing them (fewer at the end of the file).
    fn skip(&mut self, n: usize) -> std::io::Result<()> {
        for _ in 0..n {
            if !self.take_while(|b| b.is_ascii_whitespace(), false)? {
                return Ok(());
            }
            self.take_while(|b| !b.is_ascii_whitespace(), false)?;
            self.seen += 1;
        }
        Ok(())
    }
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
