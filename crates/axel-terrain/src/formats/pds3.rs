//! PDS3 image reader (the LOLA GDR / PGDA DEM products): ODL label attached to the `.IMG`
//! or detached in a `.LBL`.
//!
//! Entry points: [`read_path`] (a `.img` or `.lbl` on disk), [`read_attached`] (bytes of a
//! file that starts with its label), [`is_label`].
//!
//! Label keys read: `RECORD_BYTES`, `LABEL_RECORDS`, the `^IMAGE` pointer (records,
//! `<BYTES>`, or a file name with an optional record), and in `OBJECT = IMAGE`: `LINES`,
//! `LINE_SAMPLES`, `SAMPLE_TYPE` (LSB/MSB/PC/SUN/MAC/VAX integers and unsigned integers,
//! `PC_REAL`, `IEEE_REAL`/`REAL`/`FLOAT`), `SAMPLE_BITS`, `BANDS` (1 only),
//! `LINE_PREFIX_BYTES`, `LINE_SUFFIX_BYTES`, `SCALING_FACTOR`, `OFFSET`, `MISSING_CONSTANT`
//! (a number or a `16#…#` bit pattern), `UNIT` (metres or kilometres); in
//! `OBJECT = IMAGE_MAP_PROJECTION`: `MAP_SCALE` (`<KM/PIXEL>` — the PDS default unit — or
//! `<METERS/PIXEL>`), `LINE_PROJECTION_OFFSET`, `SAMPLE_PROJECTION_OFFSET`.
//! Heights are `DN × SCALING_FACTOR + OFFSET`, in metres (× 1000 when `UNIT` is km); on a
//! geographic grid an OFFSET of 100 km or more makes the values radii (LOLA's 1737400 m), and
//! the heights are given above the sphere of the label's `A_AXIS_RADIUS` (else of the
//! OFFSET), the radius kept in the body (`Body::height_datum_m`). Line 1
//! (the top, north) is DEM row 0. The projection offsets S0, L0 are the map origin's
//! position in pixels from the centre of the first pixel (GDAL's reading, whose
//! `gdalinfo` geotransform the fixture tests check): cell (0, 0)'s centre is at easting
//! −S0 × scale and northing L0 × scale. Without `MAP_SCALE`: cell 1 m, origin (0, 0).
//! A `SIMPLE CYLINDRICAL` map (or `EQUIRECTANGULAR` with CENTER_LATITUDE 0), as LOLA's and
//! MOLA's global products are, is a geographic grid ([`GeoGrid`]): `MAP_RESOLUTION` pixels
//! per degree, first centre at CENTER_LONGITUDE − S0 / res, CENTER_LATITUDE + L0 / res (LOLA
//! `LDEM_4`: 0.125° E, 89.875° N), body from `A_AXIS_RADIUS` / `C_AXIS_RADIUS` and
//! `TARGET_NAME`; only east-positive longitudes are read.
//!
//! Reading from disk takes the label and only the lines of the window asked for.
//!
//! May touch: the image file a detached label names, in the label's folder.

use std::path::{Path, PathBuf};

use super::samples::{self, Endian, SampleType, Transform};
use super::{Geometry, Pick, Raster, build_dem, checked_len, read_file};
use crate::error::{Result, TerrainError};
use crate::geographic::GeoGeometry;
use crate::geographic::{Body, GeoGrid};
use crate::georef::MapFrame;

/// Format name in errors.
const FORMAT: &str = "PDS3";
/// Labels larger than this are refused (LOLA labels are a few kB).
const MAX_LABEL_BYTES: usize = 1 << 20;

/// Whether `head` starts with a PDS3 label (`PDS_VERSION_ID` or an SFDU `CCSD` header).
pub(super) fn is_label(head: &[u8]) -> bool {
    let start = head
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(head.len());
    let head = &head[start..];
    head.starts_with(b"PDS_VERSION_ID")
        || head.starts_with(b"CCSD")
        || head.starts_with(b"ODL_VERSION_ID")
}

/// A malformed-file error with `reason`.
fn malformed(path: &Path, reason: impl Into<String>) -> TerrainError {
    TerrainError::malformed(path, FORMAT, reason)
}

/// An unsupported-feature error.
fn unsupported(path: &Path, feature: impl Into<String>) -> TerrainError {
    TerrainError::unsupported(path, FORMAT, feature)
}

/// A parsed ODL label: `(OBJECT path, key, raw value)` statements in order.
struct Label {
    /// Statements; the object path is the dot-joined `OBJECT`/`GROUP` names.
    items: Vec<(String, String, String)>,
    /// Length of the label text in bytes (up to and including the `END` line).
    len: usize,
}

impl Label {
    /// Parses ODL text up to its `END` statement.
    fn parse(bytes: &[u8], path: &Path) -> Result<Self> {
        let mut items = Vec::new();
        let mut stack: Vec<String> = Vec::new();
        let mut pos = 0;
        let mut pending: Option<(String, String)> = None;
        loop {
            if pos >= bytes.len() || pos > MAX_LABEL_BYTES {
                return Err(malformed(path, "label has no END statement"));
            }
            let end = bytes[pos..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |i| pos + i + 1);
            let raw = String::from_utf8_lossy(&bytes[pos..end]);
            pos = end;
            let line = strip_comment(&raw);
            if let Some((key, mut value)) = pending.take() {
                value.push(' ');
                value.push_str(line.trim());
                if balanced(&value) {
                    items.push((stack.join("."), key, value));
                } else {
                    pending = Some((key, value));
                }
                continue;
            }
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if line == "END" {
                if !stack.is_empty() {
                    return Err(malformed(
                        path,
                        format!("OBJECT {} is never closed", stack.join(".")),
                    ));
                }
                return Ok(Self { items, len: pos });
            }
            let (key, value) = match line.split_once('=') {
                Some((k, v)) => (k.trim().to_owned(), v.trim().to_owned()),
                None => (line.to_owned(), String::new()),
            };
            match key.as_str() {
                "OBJECT" | "GROUP" => stack.push(value),
                "END_OBJECT" | "END_GROUP" => {
                    if stack.pop().is_none() {
                        return Err(malformed(path, format!("{key} without OBJECT")));
                    }
                }
                _ if value.is_empty() => {
                    return Err(malformed(path, format!("statement {line:?} has no value")));
                }
                _ if balanced(&value) => items.push((stack.join("."), key, value)),
                _ => pending = Some((key, value)),
            }
        }
    }

    /// The raw value of `key` directly inside `object` ("" = top level).
    fn get(&self, object: &str, key: &str) -> Option<&str> {
        self.items
            .iter()
            .find(|(o, k, _)| o == object && k == key)
            .map(|(_, _, v)| v.as_str())
    }
}

/// The line without a `/* ... */` comment (outside quotes).
fn strip_comment(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut in_quote = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '"' {
            in_quote = !in_quote;
        }
        if !in_quote && c == '/' && chars.peek() == Some(&'*') {
            break;
        }
        out.push(c);
    }
    out
}

/// Whether quotes and brackets in a value are closed.
fn balanced(value: &str) -> bool {
    let quotes = value.matches('"').count().is_multiple_of(2);
    let open = value.matches(['(', '{']).count();
    let close = value.matches([')', '}']).count();
    quotes && open <= close
}

/// A numeric value with its optional `<UNIT>`, e.g. `20 <METERS/PIXEL>`.
fn number_unit(value: &str) -> Option<(f64, Option<String>)> {
    let (num, unit) = match value.split_once('<') {
        Some((n, u)) => (
            n.trim(),
            Some(u.trim_end_matches('>').trim().to_ascii_uppercase()),
        ),
        None => (value.trim(), None),
    };
    num.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .map(|v| (v, unit))
}

/// An integer in PDS based notation `16#FF7FFFFB#` (radix 2..16).
fn based_integer(value: &str) -> Option<u64> {
    let v = value.trim();
    let (radix, rest) = v.split_once('#')?;
    let digits = rest.strip_suffix('#')?;
    let radix: u32 = radix.parse().ok().filter(|r| (2..=16).contains(r))?;
    u64::from_str_radix(digits, radix).ok()
}

/// Where the image data is.
enum Pointer {
    /// At this byte offset of the file holding the label.
    Here(u64),
    /// In this file (relative to the label's folder), at this byte offset.
    File(String, u64),
}

/// Reads the `^IMAGE` pointer (records are 1-based; `<BYTES>` offsets are 1-based too).
fn image_pointer(label: &Label, record_bytes: u64, path: &Path) -> Result<Pointer> {
    let bad = |v: &str| malformed(path, format!("^IMAGE pointer {v:?} is not understood"));
    let record_offset = |text: &str| -> Result<u64> {
        let (n, unit) = number_unit(text).ok_or_else(|| bad(text))?;
        if n < 1.0 || n.fract() != 0.0 {
            return Err(bad(text));
        }
        let n = n as u64;
        Ok(match unit.as_deref() {
            Some("BYTES") => n - 1,
            _ => (n - 1).saturating_mul(record_bytes),
        })
    };
    let Some(value) = label.get("", "^IMAGE") else {
        let records = label
            .get("", "LABEL_RECORDS")
            .and_then(number_unit)
            .map(|(v, _)| v)
            .filter(|v| *v >= 0.0 && v.fract() == 0.0);
        return match records {
            Some(n) if record_bytes > 0 => {
                Ok(Pointer::Here((n as u64).saturating_mul(record_bytes)))
            }
            _ => Ok(Pointer::Here(label.len as u64)),
        };
    };
    let value = value.trim();
    if let Some(inner) = value.strip_prefix('(') {
        let inner = inner.trim_end_matches(')');
        let (file, rec) = inner.split_once(',').ok_or_else(|| bad(value))?;
        let file = file.trim().trim_matches('"').to_owned();
        return Ok(Pointer::File(file, record_offset(rec.trim())?));
    }
    if value.starts_with('"') {
        return Ok(Pointer::File(value.trim_matches('"').to_owned(), 0));
    }
    Ok(Pointer::Here(record_offset(value)?))
}

/// Where the image bytes come from: a whole file in memory, or a file on disk read by
/// line ranges only.
enum Source<'a> {
    /// The bytes of the whole file.
    Bytes(&'a [u8]),
    /// A file of `len` bytes, and the bytes read from it so far.
    File {
        file: std::fs::File,
        len: u64,
        read: u64,
    },
}

impl Source<'_> {
    /// Length of the file, bytes.
    fn len(&self) -> u64 {
        match self {
            Self::Bytes(b) => b.len() as u64,
            Self::File { len, .. } => *len,
        }
    }

    /// The `n` bytes at offset `at` (the caller has checked they lie in the file).
    fn bytes_at(&mut self, at: u64, n: usize, path: &Path) -> Result<std::borrow::Cow<'_, [u8]>> {
        use std::io::{Read, Seek, SeekFrom};
        match self {
            Self::Bytes(b) => Ok(std::borrow::Cow::Borrowed(&b[at as usize..at as usize + n])),
            Self::File { file, read, .. } => {
                let io = |source| TerrainError::Io {
                    path: path.to_path_buf(),
                    source,
                };
                file.seek(SeekFrom::Start(at)).map_err(io)?;
                let mut buf = vec![0u8; n];
                file.read_exact(&mut buf).map_err(io)?;
                *read += n as u64;
                Ok(std::borrow::Cow::Owned(buf))
            }
        }
    }
}

/// The image described by a label, read from `data` (the file `data_path`): only the
/// lines of the window `pick` chooses.
fn decode(
    label: &Label,
    label_path: &Path,
    data: &mut Source<'_>,
    data_path: &Path,
    offset: u64,
    pick: &Pick<'_>,
) -> Result<Raster> {
    let path = label_path;
    let real = |object: &str, key: &str| label_real(label, path, object, key);
    let layout = image_layout(label, path)?;
    let (ty, width, height) = (layout.ty, layout.width, layout.height);

    // The data must be in the file before anything is allocated.
    let size = ty.size() as u64;
    let samples_n = width as u64;
    let stride = layout
        .prefix
        .checked_add(samples_n * size)
        .and_then(|s| s.checked_add(layout.suffix))
        .ok_or_else(|| malformed(path, "line prefix/suffix bytes overflow"))?;
    let needed = (height as u64 - 1)
        .checked_mul(stride)
        .and_then(|v| v.checked_add(offset))
        .and_then(|v| v.checked_add(layout.prefix))
        .and_then(|v| v.checked_add(samples_n * size))
        .unwrap_or(u64::MAX);
    if needed > data.len() {
        return Err(TerrainError::Truncated {
            path: data_path.to_path_buf(),
            format: FORMAT,
            needed,
            available: data.len(),
        });
    }

    let t = height_transform(label, path, ty)?;
    let proj = "IMAGE_MAP_PROJECTION";
    let ptype = label
        .get(proj, "MAP_PROJECTION_TYPE")
        .map(|v| v.trim_matches(['"', '\'']).trim().to_ascii_uppercase());
    let geo = match ptype.as_deref() {
        Some("SIMPLE CYLINDRICAL" | "SIMPLE_CYLINDRICAL") => true,
        Some("EQUIRECTANGULAR") => real(proj, "CENTER_LATITUDE")?.is_none_or(|v| v.0 == 0.0),
        _ => false,
    };
    let geographic = if geo {
        Some(geographic_georef(label, path, &real)?)
    } else {
        None
    };
    let (cell_m, origin_m) = if geographic.is_some() {
        // A MAP_SCALE that is no number is refused here too (the geographic georeference
        // may have read its cell elsewhere).
        real(proj, "MAP_SCALE")?;
        (1.0, [0.0, 0.0])
    } else {
        metric_georef(path, &real)?
    };

    let geometry = match &geographic {
        None => Geometry::Metric {
            dims: [width, height],
            cell_m: [cell_m, cell_m],
            origin_m,
            frame: MapFrame::default(),
        },
        Some((lon0, lat0, d, _)) => Geometry::Geographic(GeoGeometry {
            width,
            height,
            lon0_rad: lon0.to_radians(),
            lat0_rad: lat0.to_radians(),
            dlon_rad: d.to_radians(),
            dlat_rad: d.to_radians(),
        }),
    };
    let [c0, r0, w, h] = pick(&geometry)?.unwrap_or([0, 0, width, height]);
    if w == 0 || h == 0 || c0.saturating_add(w) > width || r0.saturating_add(h) > height {
        return Err(TerrainError::WindowOutOfRange {
            col0: c0,
            col1: c0.saturating_add(w),
            row0: r0,
            row1: r0.saturating_add(h),
            width,
            height,
        });
    }
    // Lines r0 .. r0 + h only; in each, the samples c0 .. c0 + w.
    let first = offset + r0 as u64 * stride + layout.prefix;
    let span = (h as u64 - 1) * stride + samples_n * size;
    let bytes = data.bytes_at(first, span as usize, data_path)?;
    let skip = c0 * ty.size();
    // Values that are radii (OFFSET a body's radius, as LOLA's LDEMs have 1737400 m): heights
    // above the reference sphere — the label's A_AXIS_RADIUS, else the offset itself — taken
    // off in f64 before the f32 heights (a radius in f32 keeps only 1/8 m), the radius kept
    // in the body. Only for geographic grids, whose body carries it.
    let mut t = t;
    let mut geographic = geographic;
    if let Some((.., body)) = geographic.as_mut()
        && t.offset.abs() >= RADIUS_OFFSET_MIN_M
    {
        let datum = body.semi_major_m.unwrap_or(t.offset);
        t.offset -= datum;
        body.height_datum_m = Some(datum);
    }
    let (heights, mask) =
        samples::decode_bytes(&bytes[skip..], ty, layout.endian, w, h, stride as usize, t);
    let crs = crs_name(label, &real)?;
    match geographic {
        None => {
            let origin = [
                origin_m[0] + c0 as f64 * cell_m,
                origin_m[1] + r0 as f64 * cell_m,
            ];
            build_dem(path, w, h, [cell_m, cell_m], origin, heights, mask)
                .map(|d| Raster::Metric(d.with_crs_name(crs)))
        }
        Some((lon0, lat0, d, body)) => {
            let dem =
                build_dem(path, w, h, [1.0, 1.0], [0.0, 0.0], heights, mask)?.with_crs_name(crs);
            GeoGrid::new(dem, lon0 + c0 as f64 * d, lat0 - r0 as f64 * d, d, d, body)
                .map(Raster::Geographic)
                .map_err(|e| super::bad_dem(path, e))
        }
    }
}

/// An OFFSET at least this large (metres) makes the values radii, not heights: no body's
/// relief reaches 100 km, every body a DEM maps is larger.
const RADIUS_OFFSET_MIN_M: f64 = 100_000.0;

/// How an IMAGE object's samples lie in its file.
struct ImageLayout {
    ty: SampleType,
    endian: Endian,
    /// LINE_SAMPLES.
    width: usize,
    /// LINES.
    height: usize,
    /// LINE_PREFIX_BYTES and LINE_SUFFIX_BYTES.
    prefix: u64,
    suffix: u64,
}

/// The whole number `key` of the IMAGE object, or `default` when the label has none.
fn image_int(label: &Label, path: &Path, key: &str, default: Option<u64>) -> Result<u64> {
    match label.get("IMAGE", key) {
        None => default.ok_or_else(|| malformed(path, format!("IMAGE has no {key}"))),
        Some(v) => number_unit(v)
            .map(|(n, _)| n)
            .filter(|n| *n >= 0.0 && n.fract() == 0.0)
            .map(|n| n as u64)
            .ok_or_else(|| malformed(path, format!("IMAGE {key} {v:?} is not a whole number"))),
    }
}

/// The number (and unit) `key` of `object`, `None` when the label has none.
fn label_real(
    label: &Label,
    path: &Path,
    object: &str,
    key: &str,
) -> Result<Option<(f64, Option<String>)>> {
    label
        .get(object, key)
        .map(|v| {
            number_unit(v).ok_or_else(|| malformed(path, format!("{key} {v:?} is not a number")))
        })
        .transpose()
}

/// The IMAGE object's sample type, byte order, size and line padding; one band only.
fn image_layout(label: &Label, path: &Path) -> Result<ImageLayout> {
    let lines = image_int(label, path, "LINES", None)?;
    let samples_n = image_int(label, path, "LINE_SAMPLES", None)?;
    let bits = image_int(label, path, "SAMPLE_BITS", None)?;
    let bands = image_int(label, path, "BANDS", Some(1))?;
    if bands != 1 {
        return Err(TerrainError::UnsupportedSample {
            path: path.to_path_buf(),
            format: FORMAT,
            sample: format!("{bands} bands (a DEM has one)"),
        });
    }
    let prefix = image_int(label, path, "LINE_PREFIX_BYTES", Some(0))?;
    let suffix = image_int(label, path, "LINE_SUFFIX_BYTES", Some(0))?;
    let stype = label
        .get("IMAGE", "SAMPLE_TYPE")
        .ok_or_else(|| malformed(path, "IMAGE has no SAMPLE_TYPE"))?
        .trim_matches('"')
        .to_ascii_uppercase();
    let (kind, endian) = match stype.as_str() {
        "LSB_INTEGER" | "PC_INTEGER" | "VAX_INTEGER" => ('i', Endian::Little),
        "MSB_INTEGER" | "INTEGER" | "SUN_INTEGER" | "MAC_INTEGER" => ('i', Endian::Big),
        "LSB_UNSIGNED_INTEGER" | "PC_UNSIGNED_INTEGER" | "VAX_UNSIGNED_INTEGER" => {
            ('u', Endian::Little)
        }
        "MSB_UNSIGNED_INTEGER"
        | "UNSIGNED_INTEGER"
        | "SUN_UNSIGNED_INTEGER"
        | "MAC_UNSIGNED_INTEGER" => ('u', Endian::Big),
        "PC_REAL" => ('f', Endian::Little),
        "IEEE_REAL" | "REAL" | "FLOAT" | "SUN_REAL" | "MAC_REAL" => ('f', Endian::Big),
        _ => ('?', Endian::Little),
    };
    let ty = match (kind, bits) {
        ('i', 8) => SampleType::I8,
        ('i', 16) => SampleType::I16,
        ('i', 32) => SampleType::I32,
        ('u', 8) => SampleType::U8,
        ('u', 16) => SampleType::U16,
        ('u', 32) => SampleType::U32,
        ('f', 32) => SampleType::F32,
        ('f', 64) => SampleType::F64,
        _ => {
            return Err(TerrainError::UnsupportedSample {
                path: path.to_path_buf(),
                format: FORMAT,
                sample: format!("SAMPLE_TYPE {stype} with SAMPLE_BITS {bits}"),
            });
        }
    };
    let width = usize::try_from(samples_n).unwrap_or(usize::MAX);
    let height = usize::try_from(lines).unwrap_or(usize::MAX);
    checked_len(path, width, height)?;
    Ok(ImageLayout {
        ty,
        endian,
        width,
        height,
        prefix,
        suffix,
    })
}

/// Stored samples to metres: SCALING_FACTOR, OFFSET and UNIT (metres or kilometres), and
/// MISSING_CONSTANT (a number, or a based integer read as the sample type's bits).
fn height_transform(label: &Label, path: &Path, ty: SampleType) -> Result<Transform> {
    let img = "IMAGE";
    let scale = label_real(label, path, img, "SCALING_FACTOR")?.map_or(1.0, |v| v.0);
    let mut add = label_real(label, path, img, "OFFSET")?.map_or(0.0, |v| v.0);
    let unit = label
        .get(img, "UNIT")
        .map(|u| u.trim_matches(['"', '\'']).to_ascii_uppercase());
    let unit_m = match unit.as_deref() {
        None | Some("METER" | "METERS" | "M") => 1.0,
        Some("KILOMETER" | "KILOMETERS" | "KM") => 1000.0,
        Some(other) => {
            return Err(unsupported(
                path,
                format!("height UNIT {other} (read: METER, KILOMETER)"),
            ));
        }
    };
    add *= unit_m;
    let nodata = match label.get(img, "MISSING_CONSTANT") {
        None => None,
        Some(v) => {
            if let Some(bits_value) = based_integer(v) {
                Some(match ty {
                    SampleType::F32 => f64::from(f32::from_bits(bits_value as u32)),
                    SampleType::F64 => f64::from_bits(bits_value),
                    SampleType::I8 => f64::from(bits_value as u8 as i8),
                    SampleType::I16 => f64::from(bits_value as u16 as i16),
                    SampleType::I32 => f64::from(bits_value as u32 as i32),
                    _ => bits_value as f64,
                })
            } else {
                let (n, _) = number_unit(v).ok_or_else(|| {
                    malformed(path, format!("MISSING_CONSTANT {v:?} is not a number"))
                })?;
                ty.representable(n)
            }
        }
    };
    Ok(Transform {
        scale: scale * unit_m,
        offset: add,
        nodata,
    })
}

/// The cell size and the first cell's centre (DEM frame, metres) of a projected label:
/// MAP_SCALE (kilometres per pixel unless its unit says metres) and the projection offsets;
/// one metre at the origin without MAP_SCALE.
fn metric_georef(path: &Path, real: &RealFn<'_>) -> Result<(f64, [f64; 2])> {
    let proj = "IMAGE_MAP_PROJECTION";
    let Some((s, unit)) = real(proj, "MAP_SCALE")? else {
        return Ok((1.0, [0.0, 0.0]));
    };
    let per = match unit.as_deref() {
        None | Some("KM/PIXEL" | "KM/PIX" | "KILOMETERS/PIXEL" | "KM") => 1000.0,
        Some("METERS/PIXEL" | "METER/PIXEL" | "M/PIXEL" | "M/PIX" | "METERS/PIX" | "M") => 1.0,
        Some(other) => return Err(unsupported(path, format!("MAP_SCALE unit <{other}>"))),
    };
    let cell = s * per;
    let s0 = real(proj, "SAMPLE_PROJECTION_OFFSET")?.map_or(0.0, |v| v.0);
    let l0 = real(proj, "LINE_PROJECTION_OFFSET")?.map_or(0.0, |v| v.0);
    let easting = -s0 * cell;
    let northing = l0 * cell;
    Ok((cell, [easting, -northing]))
}

/// A label lookup of a number with its optional unit, by object and key.
type RealFn<'a> = dyn Fn(&str, &str) -> Result<Option<(f64, Option<String>)>> + 'a;

/// The geographic georeference of a `SIMPLE CYLINDRICAL` label: (lon0, lat0) of the first
/// pixel's centre, the cell in degrees, the body. Resolution from `MAP_RESOLUTION`
/// (pixels per degree), else from `MAP_SCALE` and `A_AXIS_RADIUS`; the projection offsets
/// as for projected labels (module doc), in degrees: lon0 = CENTER_LONGITUDE − S0 / res,
/// lat0 = CENTER_LATITUDE + L0 / res.
fn geographic_georef(
    label: &Label,
    path: &Path,
    real: &RealFn<'_>,
) -> Result<(f64, f64, f64, Body)> {
    let proj = "IMAGE_MAP_PROJECTION";
    let km = |key: &str| -> Result<Option<f64>> {
        Ok(real(proj, key)?.map(|(v, unit)| match unit.as_deref() {
            Some("M" | "METER" | "METERS") => v,
            _ => v * 1000.0,
        }))
    };
    let a = km("A_AXIS_RADIUS")?.filter(|v| *v > 0.0);
    let c = km("C_AXIS_RADIUS")?.filter(|v| *v > 0.0);
    if let Some(dir) = label.get(proj, "POSITIVE_LONGITUDE_DIRECTION") {
        let dir = dir.trim_matches(['"', '\'']).trim().to_ascii_uppercase();
        if dir != "EAST" {
            return Err(unsupported(
                path,
                format!("POSITIVE_LONGITUDE_DIRECTION = {dir} (only EAST is read)"),
            ));
        }
    }
    let res = if let Some((r, _)) = real(proj, "MAP_RESOLUTION")? {
        r
    } else {
        let scale_m = match real(proj, "MAP_SCALE")? {
            Some((s, Some(u))) if u.starts_with('M') => s,
            Some((s, _)) => s * 1000.0,
            None => {
                return Err(malformed(
                    path,
                    "SIMPLE CYLINDRICAL map without MAP_RESOLUTION or MAP_SCALE",
                ));
            }
        };
        let Some(a) = a else {
            return Err(malformed(
                path,
                "MAP_SCALE without A_AXIS_RADIUS cannot give degrees per pixel; add MAP_RESOLUTION",
            ));
        };
        std::f64::consts::TAU * a / 360.0 / scale_m
    };
    if !(res.is_finite() && res > 0.0) {
        return Err(malformed(path, format!("MAP_RESOLUTION {res} is not > 0")));
    }
    let s0 = real(proj, "SAMPLE_PROJECTION_OFFSET")?.map_or(0.0, |v| v.0);
    let l0 = real(proj, "LINE_PROJECTION_OFFSET")?.map_or(0.0, |v| v.0);
    let lon_c = real(proj, "CENTER_LONGITUDE")?.map_or(0.0, |v| v.0);
    let lat_c = real(proj, "CENTER_LATITUDE")?.map_or(0.0, |v| v.0);
    let name = label
        .get("", "TARGET_NAME")
        .or_else(|| label.get(proj, "TARGET_NAME"))
        .map(|v| v.trim_matches(['"', '\'']).trim().to_owned());
    Ok((
        lon_c - s0 / res,
        lat_c + l0 / res,
        1.0 / res,
        Body {
            name,
            semi_major_m: a,
            semi_minor_m: c.or(a),
            height_datum_m: None,
        },
    ))
}

/// Reads a PDS3 file that starts with its label (the image follows in `bytes`).
pub(super) fn read_attached(bytes: &[u8], path: &Path) -> Result<Raster> {
    let label = Label::parse(bytes, path)?;
    let record_bytes = record_bytes(&label, path)?;
    match image_pointer(&label, record_bytes, path)? {
        Pointer::Here(offset) => decode(
            &label,
            path,
            &mut Source::Bytes(bytes),
            path,
            offset,
            &|_| Ok(None),
        ),
        Pointer::File(name, _) => Err(unsupported(
            path,
            format!("label points to image file {name:?}; read it from disk with read_dem"),
        )),
    }
}

/// The CRS in words from the label's `IMAGE_MAP_PROJECTION`: its `MAP_PROJECTION_TYPE`,
/// the target body, and the projection's centre ("POLAR STEREOGRAPHIC, MOON, centre lat
/// -90 lon 0 deg"); `None` when the label names no projection.
fn crs_name(label: &Label, real: &RealFn<'_>) -> Result<Option<String>> {
    let proj = "IMAGE_MAP_PROJECTION";
    let unquote = |v: &str| v.trim_matches(['"', '\'']).trim().to_owned();
    let Some(ptype) = label
        .get(proj, "MAP_PROJECTION_TYPE")
        .map(|v| unquote(v).replace('_', " "))
        .filter(|v| !v.is_empty())
    else {
        return Ok(None);
    };
    let mut name = ptype;
    if let Some(target) = label
        .get("", "TARGET_NAME")
        .or_else(|| label.get(proj, "TARGET_NAME"))
        .map(unquote)
        .filter(|v| !v.is_empty())
    {
        name = format!("{name}, {target}");
    }
    let lat = real(proj, "CENTER_LATITUDE")?.map(|v| v.0);
    let lon = real(proj, "CENTER_LONGITUDE")?.map(|v| v.0);
    if let (Some(lat), Some(lon)) = (lat, lon) {
        name = format!("{name}, centre lat {lat} lon {lon} deg");
    }
    Ok(Some(name))
}

/// `RECORD_BYTES` (0 when absent, allowed only with byte pointers).
fn record_bytes(label: &Label, path: &Path) -> Result<u64> {
    match label.get("", "RECORD_BYTES") {
        None => Ok(0),
        Some(v) => number_unit(v)
            .map(|(n, _)| n)
            .filter(|n| *n >= 0.0 && n.fract() == 0.0)
            .map(|n| n as u64)
            .ok_or_else(|| malformed(path, format!("RECORD_BYTES {v:?} is not a whole number"))),
    }
}

/// Finds `name` in `dir`, matching case-insensitively (PDS names are often upper case).
fn find_in_dir(dir: &Path, name: &str) -> Option<PathBuf> {
    // A bare relative name ("LDEM_4.IMG") has the empty path as its parent: the current
    // directory.
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let exact = dir.join(name);
    if exact.is_file() {
        return Some(exact);
    }
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(std::result::Result::ok)
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .and_then(|f| f.to_str())
                .is_some_and(|f| f.eq_ignore_ascii_case(name))
        })
}

/// Opens `path` as a [`Source::File`].
fn open(path: &Path) -> Result<Source<'static>> {
    let (file, len) = super::open_with_len(path)?;
    Ok(Source::File { file, len, read: 0 })
}

/// Reads a PDS3 `.img` (label attached, or a `.lbl` beside it) or `.lbl` (the image it
/// names) from disk, only the label and the lines of the window `pick` chooses. Returns
/// the raster and the bytes read.
pub(super) fn read_path(path: &Path, pick: &Pick<'_>) -> Result<(Raster, u64)> {
    read_path_sized(path, pick).map(|(r, n, _)| (r, n))
}

/// As [`read_path`], with the size of every file it read from (label and image, bytes) third:
/// what "read N of M bytes" compares N with.
pub(super) fn read_path_sized(path: &Path, pick: &Pick<'_>) -> Result<(Raster, u64, u64)> {
    let mut src = open(path)?;
    // The head: an attached label, or the first bytes of a bare image. 64 kB hold any
    // LOLA label; a longer one is read again up to the label limit.
    let short = src.len().min(1 << 16) as usize;
    let mut head = src.bytes_at(0, short, path)?.into_owned();
    if is_label(&head) {
        let label = match Label::parse(&head, path) {
            Ok(label) => label,
            Err(_) if (short as u64) < src.len() => {
                let long = src.len().min((MAX_LABEL_BYTES + (1 << 16)) as u64) as usize;
                head = src.bytes_at(0, long, path)?.into_owned();
                Label::parse(&head, path)?
            }
            Err(e) => return Err(e),
        };
        let record_bytes = record_bytes(&label, path)?;
        return match image_pointer(&label, record_bytes, path)? {
            Pointer::Here(offset) => {
                let r = decode(&label, path, &mut src, path, offset, pick)?;
                Ok((r, read_of(&src), src.len()))
            }
            Pointer::File(name, offset) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                let image_path = find_in_dir(dir, &name).ok_or_else(|| TerrainError::Io {
                    path: dir.join(&name),
                    source: std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        "image file named by ^IMAGE",
                    ),
                })?;
                let mut data = open(&image_path)?;
                let r = decode(&label, path, &mut data, &image_path, offset, pick)?;
                Ok((r, read_of(&src) + read_of(&data), src.len() + data.len()))
            }
        };
    }
    // A bare image: its detached label sits beside it with the same stem.
    let is_img = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("img"));
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let dir = path.parent().unwrap_or(Path::new("."));
    let label_path = if is_img {
        find_in_dir(dir, &format!("{stem}.lbl"))
    } else {
        None
    };
    let Some(label_path) = label_path else {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: "PDS3 (no attached label and no .lbl beside it)",
            found: super::describe_head(&head),
        });
    };
    let label_bytes = read_file(&label_path)?;
    if !is_label(&label_bytes) {
        return Err(TerrainError::NotFormat {
            path: label_path,
            format: FORMAT,
            found: super::describe_head(&label_bytes),
        });
    }
    let label = Label::parse(&label_bytes, &label_path)?;
    let record_bytes = record_bytes(&label, &label_path)?;
    let offset = match image_pointer(&label, record_bytes, &label_path)? {
        Pointer::File(_, offset) => offset,
        Pointer::Here(_) => 0,
    };
    let r = decode(&label, &label_path, &mut src, path, offset, pick)?;
    let label_len = label_bytes.len() as u64;
    Ok((r, label_len + read_of(&src), label_len + src.len()))
}

/// Bytes read from a source so far (a file's; 0 for bytes in memory).
fn read_of(src: &Source<'_>) -> u64 {
    match src {
        Source::Bytes(_) => 0,
        Source::File { read, .. } => *read,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odl_parse_objects_comments_units_and_multiline() {
        let text = b"PDS_VERSION_ID = PDS3\r\n/* comment */\r\nRECORD_BYTES = 16\r\n\
            ^IMAGE = (\"X.IMG\",\r\n 3)\r\nDESCRIPTION = \"two\r\n lines\"\r\n\
            OBJECT = IMAGE\r\n  LINES = 2 /* rows */\r\n  MISSING_CONSTANT = 16#FF7FFFFB#\r\n\
            END_OBJECT = IMAGE\r\nOBJECT = IMAGE_MAP_PROJECTION\r\n MAP_SCALE = 0.02 <KM/PIXEL>\r\n\
            END_OBJECT\r\nEND\r\n";
        let l = Label::parse(text, Path::new("x.lbl")).unwrap();
        assert_eq!(l.get("", "RECORD_BYTES"), Some("16"));
        assert_eq!(l.get("IMAGE", "LINES"), Some("2"));
        assert_eq!(l.get("", "LINES"), None);
        assert_eq!(
            number_unit(l.get("IMAGE_MAP_PROJECTION", "MAP_SCALE").unwrap()),
            Some((0.02, Some("KM/PIXEL".to_owned())))
        );
        assert_eq!(
            based_integer(l.get("IMAGE", "MISSING_CONSTANT").unwrap()),
            Some(0xFF7F_FFFB)
        );
        assert!(
            matches!(image_pointer(&l, 16, Path::new("x")).unwrap(), Pointer::File(f, 32) if f == "X.IMG")
        );
        assert_eq!(l.len, text.len());
    }

    /// A LOLA `LDEM_*`-style global `SIMPLE CYLINDRICAL` image: 8 x 4 cells of 45 degrees,
    /// CENTER_LONGITUDE 180 and offsets as LOLA writes them (first centre at 22.5 E, 67.5 N).
    fn simple_cylindrical(extra: &str) -> Vec<u8> {
        let label = format!(
            "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 512\r\n\
             LABEL_RECORDS = 2\r\n^IMAGE = 3\r\n{extra}OBJECT = IMAGE\r\n LINES = 4\r\n\
             LINE_SAMPLES = 8\r\n SAMPLE_TYPE = LSB_INTEGER\r\n SAMPLE_BITS = 16\r\n\
             SCALING_FACTOR = 0.5\r\n OFFSET = 1737400\r\nEND_OBJECT = IMAGE\r\n\
             OBJECT = IMAGE_MAP_PROJECTION\r\n MAP_PROJECTION_TYPE = \"SIMPLE CYLINDRICAL\"\r\n\
             CENTER_LATITUDE = 0 <DEG>\r\n CENTER_LONGITUDE = 180 <DEG>\r\n\
             MAP_RESOLUTION = 0.022222222222222223 <PIX/DEG>\r\n\
             LINE_PROJECTION_OFFSET = 1.5 <PIXEL>\r\n SAMPLE_PROJECTION_OFFSET = 3.5 <PIXEL>\r\n\
             END_OBJECT = IMAGE_MAP_PROJECTION\r\nEND\r\n"
        );
        let mut bytes = label.into_bytes();
        bytes.resize(1024, b' ');
        for i in 0..32i16 {
            bytes.extend_from_slice(&(i * 2).to_le_bytes());
        }
        bytes
    }

    #[test]
    fn simple_cylindrical_is_a_geographic_grid() {
        let bytes = simple_cylindrical("TARGET_NAME = MOON\r\n");
        let Raster::Geographic(g) = read_attached(&bytes, Path::new("ldem.img")).unwrap() else {
            panic!("geographic")
        };
        assert_eq!((g.width(), g.height()), (8, 4));
        assert!((g.lon_deg(0) - 22.5).abs() < 1e-9, "{}", g.lon_deg(0));
        assert!((g.lat_deg(0) - 67.5).abs() < 1e-9, "{}", g.lat_deg(0));
        assert!((g.cell_deg()[0] - 45.0).abs() < 1e-9);
        assert!(g.is_global());
        assert_eq!(g.body().name.as_deref(), Some("MOON"));
        // OFFSET 1737400 made the values radii: heights above that sphere (no radius in the
        // label), the radius kept in the body.
        assert_eq!(g.samples().get(3, 1), Some(11.0));
        assert_eq!(g.body().height_datum_m, Some(1737400.0));
        // No radius and no name: the resampling asks for --body-radius-m.
        let bytes = simple_cylindrical("");
        let Raster::Geographic(g) = read_attached(&bytes, Path::new("x.img")).unwrap() else {
            panic!("geographic")
        };
        let err = g
            .to_local_metric(&crate::geographic::LocalGrid {
                window_deg: Some([0.0, 0.0, 40.0, 40.0]),
                ..Default::default()
            })
            .unwrap_err();
        assert!(err.to_string().contains("--body-radius-m"), "{err}");
    }

    /// A window of a large image on disk reads the label and only its lines' bytes, and
    /// gives the same cells as the whole image cut.
    #[test]
    fn a_window_on_disk_reads_only_its_lines() {
        let (w, h) = (720usize, 360usize);
        let label = format!(
            "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = {}\r\n\
             LABEL_RECORDS = 1\r\n^IMAGE = 2\r\nTARGET_NAME = MOON\r\nOBJECT = IMAGE\r\n\
             LINES = {h}\r\n LINE_SAMPLES = {w}\r\n SAMPLE_TYPE = LSB_INTEGER\r\n\
             SAMPLE_BITS = 16\r\nEND_OBJECT = IMAGE\r\nOBJECT = IMAGE_MAP_PROJECTION\r\n\
             MAP_PROJECTION_TYPE = \"SIMPLE CYLINDRICAL\"\r\n CENTER_LONGITUDE = 180\r\n\
             MAP_RESOLUTION = 2 <PIX/DEG>\r\n LINE_PROJECTION_OFFSET = 179.5\r\n\
             SAMPLE_PROJECTION_OFFSET = 359.5\r\nEND_OBJECT = IMAGE_MAP_PROJECTION\r\nEND\r\n",
            2 * w
        );
        let mut bytes = label.into_bytes();
        bytes.resize(2 * w, b' ');
        for i in 0..w * h {
            bytes.extend_from_slice(&((i % 30_011) as i16).to_le_bytes());
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("LDEM_2.IMG");
        std::fs::write(&p, &bytes).unwrap();
        let win = [100, 50, 40, 30];
        let (part, n) = read_path(&p, &|_| Ok(Some(win))).unwrap();
        let (whole, _) = read_path(&p, &|_| Ok(None)).unwrap();
        let (Raster::Geographic(part), Raster::Geographic(whole)) = (part, whole) else {
            panic!("geographic")
        };
        let cut = whole.crop(100, 50, 40, 30).unwrap();
        assert!(part.samples().heights() == cut.samples().heights());
        assert!((part.lon_deg(0) - cut.lon_deg(0)).abs() < 1e-12);
        assert!((part.lat_deg(0) - cut.lat_deg(0)).abs() < 1e-12);
        // The head (label and the first 64 kB) and 30 lines.
        assert!(
            n <= (1 << 16) + 30 * 2 * w as u64,
            "read {n} of {} bytes",
            bytes.len()
        );
    }
}
