//! `NumPy` `.npy` reader and writer: 2-D arrays of shape (rows, cols), C order.
//!
//! Entry points: [`read`], [`read_npy_with_cell`], [`encode`], [`is_npy`].
//!
//! Reads format versions 1, 2 and 3 with dtype `f4`/`f8` in either byte order (`<`, `>`,
//! `=` read as little-endian) and also `i2`/`u2`/`i4`/`u4`/`i1`/`u1`. NaN is `NumPy`'s
//! missing value, so NaN cells become no-data; ±∞ is an error. Writes version 1, `<f4`,
//! holes as NaN. A `.npy` carries no georeference: origin (0, 0), cell size 1 m unless
//! given.
//!
//! May touch: nothing outside this module and `formats`.

use std::path::Path;

use super::samples::{self, Endian, SampleType, Transform};
use super::{Geometry, Pick, Raster, build_dem, checked_len, heights_filled, read_file};
use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::georef::MapFrame;

/// Format name in errors.
const FORMAT: &str = "NumPy .npy";
/// The magic string.
const MAGIC: &[u8] = b"\x93NUMPY";

/// Whether `head` starts with the `.npy` magic.
pub(super) fn is_npy(head: &[u8]) -> bool {
    head.starts_with(MAGIC)
}

/// A malformed-file error with `reason`.
fn malformed(path: &Path, reason: impl Into<String>) -> TerrainError {
    TerrainError::malformed(path, FORMAT, reason)
}

/// An unsupported-feature error with `feature`.
fn unsupported(path: &Path, feature: impl Into<String>) -> TerrainError {
    TerrainError::unsupported(path, FORMAT, feature)
}

/// Reads a `.npy` file with cells of `cell_x_m` × `cell_y_m` metres (origin (0, 0)).
pub fn read_npy_with_cell(path: &Path, cell_x_m: f64, cell_y_m: f64) -> Result<Dem> {
    let bytes = read_file(path)?;
    if !is_npy(&bytes) {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: FORMAT,
            found: super::describe_head(&bytes),
        });
    }
    read(&bytes, path, cell_x_m, cell_y_m)
}

/// The value of `'key':` in a Python dict literal, as raw text up to the next top-level
/// comma or closing brace.
fn dict_value<'a>(dict: &'a str, key: &str) -> Option<&'a str> {
    let at = dict
        .find(&format!("'{key}'"))
        .or_else(|| dict.find(&format!("\"{key}\"")))?;
    let rest = dict[at + key.len() + 2..]
        .trim_start()
        .strip_prefix(':')?
        .trim_start();
    let mut depth = 0i32;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
        if depth < 0 {
            return None;
        }
    }
    None
}

/// What a `.npy` header says: sample type, byte order, (width, height), where data starts.
struct NpyHeader {
    ty: SampleType,
    endian: Endian,
    width: usize,
    height: usize,
    data_start: usize,
}

/// Where the header of the `.npy` whose first bytes are `head` ends (the data's start).
fn header_end(head: &[u8], path: &Path, file_len: u64) -> Result<(usize, usize)> {
    let short = |needed: u64| TerrainError::Truncated {
        path: path.to_path_buf(),
        format: FORMAT,
        needed,
        available: file_len,
    };
    let major = *head.get(6).ok_or_else(|| short(10))?;
    let (header_len, header_start) = match major {
        1 => {
            let b = head.get(8..10).ok_or_else(|| short(10))?;
            (usize::from(u16::from_le_bytes([b[0], b[1]])), 10)
        }
        2 | 3 => {
            let b = head.get(8..12).ok_or_else(|| short(12))?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(malformed(path, format!("unknown format version {v}"))),
    };
    Ok((header_start, header_start + header_len))
}

/// Parses the header of a `.npy` of `file_len` bytes from its first bytes `head` (which
/// must reach the data's start), and checks the data's size against the file's.
fn parse_header(head: &[u8], path: &Path, file_len: u64) -> Result<NpyHeader> {
    let (header_start, data_start) = header_end(head, path, file_len)?;
    let header = head
        .get(header_start..data_start)
        .ok_or_else(|| TerrainError::Truncated {
            path: path.to_path_buf(),
            format: FORMAT,
            needed: data_start as u64,
            available: file_len,
        })?;
    let header = std::str::from_utf8(header).map_err(|_| malformed(path, "header is not text"))?;
    let descr =
        dict_value(header, "descr").ok_or_else(|| malformed(path, "header has no 'descr'"))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    let (endian, code) = match descr.split_at_checked(1) {
        Some(("<" | "=" | "|", code)) => (Endian::Little, code),
        Some((">", code)) => (Endian::Big, code),
        _ => (Endian::Little, descr),
    };
    let ty = match code {
        "f4" => SampleType::F32,
        "f8" => SampleType::F64,
        "i1" => SampleType::I8,
        "u1" => SampleType::U8,
        "i2" => SampleType::I16,
        "u2" => SampleType::U16,
        "i4" => SampleType::I32,
        "u4" => SampleType::U32,
        _ => {
            return Err(TerrainError::UnsupportedSample {
                path: path.to_path_buf(),
                format: FORMAT,
                sample: format!("dtype {descr:?} (read: f4, f8, i1/u1, i2/u2, i4/u4)"),
            });
        }
    };
    match dict_value(header, "fortran_order") {
        Some("False") => {}
        Some("True") => {
            return Err(unsupported(
                path,
                "Fortran-order array (save it with np.ascontiguousarray)",
            ));
        }
        _ => return Err(malformed(path, "header has no valid 'fortran_order'")),
    }
    let shape =
        dict_value(header, "shape").ok_or_else(|| malformed(path, "header has no 'shape'"))?;
    let dims: Vec<usize> = shape
        .trim_start_matches('(')
        .trim_end_matches(')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.trim_end_matches('L').parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| malformed(path, format!("shape {shape} is not a tuple of sizes")))?;
    let [height, width] = dims[..] else {
        return Err(unsupported(
            path,
            format!(
                "{}-D array of shape {shape} (a DEM is 2-D: rows, cols)",
                dims.len()
            ),
        ));
    };
    let len = checked_len(path, width, height)?;
    let need = (len as u64) * ty.size() as u64;
    let have = file_len.saturating_sub(data_start as u64);
    if have < need {
        return Err(TerrainError::Truncated {
            path: path.to_path_buf(),
            format: FORMAT,
            needed: data_start as u64 + need,
            available: file_len,
        });
    }
    if have != need {
        return Err(TerrainError::data_mismatch(
            path,
            FORMAT,
            width,
            height,
            have / ty.size() as u64,
        ));
    }
    Ok(NpyHeader {
        ty,
        endian,
        width,
        height,
        data_start,
    })
}

/// The geometry a `.npy` of cells `cell_m` has (origin (0, 0), no georeference).
fn geometry(h: &NpyHeader, cell_m: [f64; 2]) -> Geometry {
    Geometry::Metric {
        dims: [h.width, h.height],
        cell_m,
        origin_m: [0.0, 0.0],
        frame: MapFrame::default(),
    }
}

/// Decodes rows `r0 ..` (`rows` of them, columns `c0 .. c0 + w`) from `data`, the bytes of
/// those whole rows, into a DEM placed where the window lies.
fn decode_window(
    h: &NpyHeader,
    data: &[u8],
    [c0, r0, w, rows]: [usize; 4],
    cell_m: [f64; 2],
    path: &Path,
) -> Result<Dem> {
    let size = h.ty.size();
    let nodata = matches!(h.ty, SampleType::F32 | SampleType::F64).then_some(f64::NAN);
    let t = Transform {
        nodata,
        ..Transform::IDENTITY
    };
    let (heights, mask) = samples::decode_bytes(
        &data[c0 * size..],
        h.ty,
        h.endian,
        w,
        rows,
        h.width * size,
        t,
    );
    // The origin a window of the whole grid gets (Dem::window: x_m(c0), y_m(r0)).
    let origin = [0.0 + c0 as f64 * cell_m[0], 0.0 + r0 as f64 * cell_m[1]];
    build_dem(path, w, rows, cell_m, origin, heights, mask)
}

/// Reads a `.npy` from the bytes of a whole file.
pub(super) fn read(bytes: &[u8], path: &Path, cell_x_m: f64, cell_y_m: f64) -> Result<Dem> {
    let h = parse_header(bytes, path, bytes.len() as u64)?;
    let cell = [cell_x_m, cell_y_m];
    decode_window(
        &h,
        &bytes[h.data_start..],
        [0, 0, h.width, h.height],
        cell,
        path,
    )
}

/// Reads from the `.npy` at `path` only the rows of the pixel window `pick` chooses from
/// its geometry (cells of 1 m; whole grid when it returns `None`): the header, then one
/// seek and the window's rows. Returns the DEM and the bytes read.
pub(super) fn read_window_path(path: &Path, pick: &Pick<'_>) -> Result<(Raster, u64)> {
    let (file, file_len) = super::open_with_len(path)?;
    read_window_from(file, file_len, path, pick)
}

/// [`read_window_path`] on any seekable source of `file_len` bytes (`path` names it in
/// errors).
pub(super) fn read_window_from<R: std::io::Read + std::io::Seek>(
    mut file: R,
    file_len: u64,
    path: &Path,
    pick: &Pick<'_>,
) -> Result<(Raster, u64)> {
    use std::io::{Read, SeekFrom};
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut head = Vec::with_capacity(4096);
    (&mut file).take(12).read_to_end(&mut head).map_err(io)?;
    if !is_npy(&head) {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: FORMAT,
            found: super::describe_head(&head),
        });
    }
    let (_, data_start) = header_end(&head, path, file_len)?;
    if data_start as u64 > file_len {
        return Err(TerrainError::Truncated {
            path: path.to_path_buf(),
            format: FORMAT,
            needed: data_start as u64,
            available: file_len,
        });
    }
    // The rest of the header (none when it is shorter than the 12 bytes already read).
    (&mut file)
        .take((data_start as u64).saturating_sub(head.len() as u64))
        .read_to_end(&mut head)
        .map_err(io)?;
    let h = parse_header(&head, path, file_len)?;
    let cell = [1.0, 1.0];
    let win = pick(&geometry(&h, cell))?.unwrap_or([0, 0, h.width, h.height]);
    let [c0, r0, w, rows] = win;
    if c0.saturating_add(w) > h.width || r0.saturating_add(rows) > h.height || w == 0 || rows == 0 {
        return Err(TerrainError::WindowOutOfRange {
            col0: c0,
            col1: c0.saturating_add(w),
            row0: r0,
            row1: r0.saturating_add(rows),
            width: h.width,
            height: h.height,
        });
    }
    let row_bytes = h.width * h.ty.size();
    file.seek(SeekFrom::Start((h.data_start + r0 * row_bytes) as u64))
        .map_err(io)?;
    let mut data = vec![0u8; rows * row_bytes];
    file.read_exact(&mut data).map_err(io)?;
    let dem = decode_window(&h, &data, win, cell, path)?;
    Ok((Raster::Metric(dem), (head.len() + data.len()) as u64))
}

/// The bytes of `dem` as a version-1 `.npy` of `<f4`, shape (rows, cols), holes as NaN.
pub(super) fn encode(dem: &Dem) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}), }}",
        dem.height(),
        dem.width()
    );
    // Magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    header.extend(std::iter::repeat_n(' ', total - 10 - header.len() - 1));
    header.push('\n');
    let mut out = Vec::with_capacity(total + dem.len() * 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    let filled;
    let values: &[f32] = if dem.nodata_mask().is_some() {
        filled = heights_filled(dem, f32::NAN);
        &filled
    } else {
        dem.heights()
    };
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dict_values() {
        let h = "{'descr': '<f8', 'fortran_order': False, 'shape': (5, 7), }";
        assert_eq!(dict_value(h, "descr"), Some("'<f8'"));
        assert_eq!(dict_value(h, "fortran_order"), Some("False"));
        assert_eq!(dict_value(h, "shape"), Some("(5, 7)"));
        assert_eq!(dict_value(h, "nope"), None);
    }

    #[test]
    fn nan_is_nodata_and_header_is_aligned() {
        let dem = Dem::with_nodata(
            2,
            2,
            1.0,
            1.0,
            vec![1.0, f32::NAN, 3.0, 4.0],
            Some(vec![false, true, false, false]),
        )
        .unwrap();
        let bytes = encode(&dem);
        assert_eq!(
            (10 + usize::from(u16::from_le_bytes([bytes[8], bytes[9]]))) % 64,
            0
        );
        let back = read(&bytes, Path::new("x.npy"), 1.0, 1.0).unwrap();
        assert_eq!(back.nodata_mask(), dem.nodata_mask());
        assert_eq!(back.get(0, 1), Some(3.0));
    }
}
