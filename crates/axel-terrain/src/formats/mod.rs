//! DEM file formats, pure Rust: `GeoTIFF`, ESRI ASCII grid, `NumPy` `.npy`, PDS3 `.IMG`/`.LBL`.
//!
//! Entry points: [`load_dem`] (a window in map or lon/lat coordinates, geographic grids
//! resampled to a local metric grid; only the needed strips/tiles of a `GeoTIFF` are read),
//! [`read_raster`] (a metric [`Raster::Metric`] or a geographic [`Raster::Geographic`] as the
//! file holds it), [`read_dem`] and [`write_dem`] pick the format by extension and check it
//! by magic bytes; [`read_dem_bytes`] / [`read_raster_bytes`] /
//! [`read_geotiff_window_bytes`] read from memory (tests, fuzzing); the per-format
//! functions [`read_npy_with_cell`], [`write_geotiff`], [`write_geotiff_tiled`] and
//! [`write_label_geotiff`] expose the options the generic pair does not.
//!
//! Georeference convention, the same in every format: `Dem::origin_m` is the centre of
//! cell (column 0, row 0); x is the map easting (column index grows with x) and y is the
//! *negated* map northing, so that on a north-up raster the row index grows with y, as the
//! DEM frame wants (y down the slope; for Shackleton's north wall "down" is south). Rows are
//! kept in file order: row 0 is the first row stored, which in `GeoTIFF`, ESRI ASCII and PDS3
//! is the northernmost. A rotated `GeoTIFF` (a strip) has the DEM frame rotated with it
//! ([`crate::AffineFrame`], map origin (0, 0)); a geographic grid resampled by [`load_dem`]
//! has the DEM frame of its azimuthal-equidistant plane. [`crate::Dem::map_to_dem`] /
//! [`crate::Dem::dem_to_map`] convert either way. `NumPy` files, and TIFFs without
//! georeferencing tags, carry no georeference: origin (0, 0), cells of
//! [`LoadOptions::unplaced_cell_m`], else 1 m ([`LoadedDem::cell_source`] says which;
//! [`cell_source`] asks without reading the grid).
//!
//! Bad input never panics and never allocates before the header's dimensions have been
//! checked with [`Dem::checked_len`] and against the file's length; every error names the
//! file ([`TerrainError`] variants with a `path`).
//!
//! Windows: a `GeoTIFF` window is decoded from its strips or tiles only, a PDS3 window from
//! its lines only (a label and the lines' byte range); ESRI ASCII and `.npy` files are read
//! whole and cut.
//!
//! May touch: the file system (only the paths it is given, and a PDS3 label's image file
//! beside it), the `tiff` crate.

mod asc;
mod geotiff;
mod npy;
mod pds3;
mod rows;
mod samples;
#[cfg(test)]
mod unplaced_tests;
#[cfg(test)]
mod window_tests;

use std::path::Path;

use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::geographic::{GeoGrid, LocalGrid, ResampleReport};

pub(crate) use geotiff::write_label_geotiff_streamed;
pub use rows::DemFileRows;

/// The labels of a u32 label `GeoTIFF` (tests of other modules).
#[cfg(test)]
pub(crate) fn read_labels_for_tests(bytes: &[u8]) -> Vec<u32> {
    geotiff::read_labels(bytes).unwrap()
}
pub use geotiff::{TiffCompression, write_geotiff, write_geotiff_tiled, write_label_geotiff};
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

/// A raster as a file holds it: a metric DEM (projected CRS, north-up or rotated) or a
/// geographic (latitude/longitude) grid still to be resampled.
#[derive(Debug, Clone, PartialEq)]
pub enum Raster {
    /// A grid in metres.
    Metric(Dem),
    /// A grid in degrees.
    Geographic(GeoGrid),
}

/// What to load from a DEM file: a window, and for geographic grids the local grid's cell
/// and the body radius when the file lacks one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadOptions {
    /// [x_min, y_min, x_max, y_max] in the file's CRS: (E, N) metres for a projected grid,
    /// (longitude, latitude) degrees for a geographic one; `None` = the whole file.
    pub window: Option<[f64; 4]>,
    /// Cell of the local metric grid a geographic window is resampled to, metres.
    pub cell_m: Option<f64>,
    /// Body radius for a geographic grid, metres (overrides the file and the body name).
    pub body_radius_m: Option<f64>,
    /// Cells added around the window on every side (clamped to the grid), e.g. the
    /// neighbours a bilinear resampling of the window's edge needs.
    pub margin_cells: usize,
    /// The cell size, metres, of a grid whose file places it nowhere (a `.npy`, a TIFF
    /// without georeferencing tags): its cells are this square and its origin (0, 0), the
    /// window in those metres. `None` reads such a grid with 1 m cells, which
    /// [`LoadedDem::cell_source`] then calls assumed. An error for a file that gives its
    /// own cells.
    pub unplaced_cell_m: Option<f64>,
}

/// Where a loaded grid's cell size came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellSource {
    /// The file's own georeference (or header).
    File,
    /// [`LoadOptions::unplaced_cell_m`], the file giving none.
    Given,
    /// Neither: 1 m cells assumed for a file that gives none.
    Assumed,
}

/// A DEM loaded with [`load_dem`].
#[derive(Debug, Clone)]
pub struct LoadedDem {
    /// The metric DEM (a geographic grid resampled; its map frame gives lon/lat back).
    pub dem: Dem,
    /// How a geographic grid was resampled (scale error included); `None` for metric files.
    pub geographic: Option<ResampleReport>,
    /// Bytes read from the file (only the strips or tiles needed, for a tiled `GeoTIFF`).
    pub bytes_read: u64,
    /// Size of the whole file, bytes.
    pub file_bytes: u64,
    /// Where the cell size came from (a `.npy` carries none).
    pub cell_source: CellSource,
}

/// The file at `path` opened for reading, with its length in bytes (errors name the path).
pub(crate) fn open_with_len(path: &Path) -> Result<(std::fs::File, u64)> {
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    Ok((file, len))
}

/// The first bytes (up to 512) of the file at `path`.
fn read_head(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut head = Vec::with_capacity(512);
    std::fs::File::open(path)
        .map_err(io)?
        .take(512)
        .read_to_end(&mut head)
        .map_err(io)?;
    Ok(head)
}

/// Reads a raster (metric or geographic) whole, choosing the format by extension and
/// checking it by magic bytes (a file with no known extension is read if its magic bytes
/// name a format).
///
/// A `.img` without an attached label is read with the `.lbl`/`.LBL` beside it; a `.lbl`
/// reads the image its `^IMAGE` pointer names.
pub fn read_raster(path: &Path) -> Result<Raster> {
    if DemFormat::from_extension(path) == Some(DemFormat::Pds3) {
        return pds3::read_path(path, &|_| Ok(None)).map(|(r, _)| r);
    }
    let bytes = read_file(path)?;
    let format = match DemFormat::from_extension(path) {
        Some(format) => format,
        None => DemFormat::sniff(&bytes).ok_or_else(|| TerrainError::UnknownFormat {
            path: path.to_path_buf(),
        })?,
    };
    read_raster_bytes(&bytes, format, path).map(|r| with_sidecar_crs(r, format, path))
}

/// The CRS's name from the `.prj` beside an ESRI ASCII grid (`grid.asc` → `grid.prj` or
/// `grid.PRJ`: the WKT ArcGIS and GDAL write), given to the raster's DEM; other formats,
/// and grids without a readable `.prj` naming a CRS, are returned as they are.
fn with_sidecar_crs(raster: Raster, format: DemFormat, path: &Path) -> Raster {
    const MAX_PRJ_BYTES: u64 = 1 << 16;
    if format != DemFormat::EsriAscii {
        return raster;
    }
    let name = ["prj", "PRJ"].into_iter().find_map(|ext| {
        use std::io::Read;
        let mut text = String::new();
        std::fs::File::open(path.with_extension(ext))
            .ok()?
            .take(MAX_PRJ_BYTES)
            .read_to_string(&mut text)
            .ok()?;
        crate::georef::wkt_crs_name(&text)
    });
    match (raster, name) {
        (Raster::Metric(d), Some(n)) => Raster::Metric(d.with_crs_name(Some(n))),
        (r, _) => r,
    }
}

/// The format of the DEM file at `path` (by extension, else by its magic bytes) and its
/// first bytes.
fn format_of(path: &Path) -> Result<(DemFormat, Vec<u8>)> {
    let head = read_head(path)?;
    let format = match DemFormat::from_extension(path) {
        Some(f) => f,
        None => DemFormat::sniff(&head).ok_or_else(|| TerrainError::UnknownFormat {
            path: path.to_path_buf(),
        })?,
    };
    Ok((format, head))
}

/// Reads a DEM (see [`read_raster`]); a geographic grid is resampled whole to a local
/// metric grid as [`load_dem`] does with default options.
pub fn read_dem(path: &Path) -> Result<Dem> {
    load_dem(path, &LoadOptions::default()).map(|l| l.dem)
}

/// The size and placement of a grid, without its samples (what a file's header gives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Geometry {
    /// A metric grid: (width, height), cell [x, y] m, DEM-frame origin, map frame.
    Metric {
        dims: [usize; 2],
        cell_m: [f64; 2],
        origin_m: [f64; 2],
        frame: crate::georef::MapFrame,
    },
    /// A geographic grid.
    Geographic(crate::geographic::GeoGeometry),
}

impl Geometry {
    /// The pixel window [col0, row0, width, height] covering `window` (map coordinates:
    /// (E, N) metres, or lon/lat degrees for a geographic grid).
    fn cells_for(&self, window: [f64; 4]) -> Result<[usize; 4]> {
        let (dims, cell_m, origin_m, frame) = match self {
            Self::Geographic(g) => return g.pixel_window(window),
            Self::Metric {
                dims,
                cell_m,
                origin_m,
                frame,
            } => (dims, cell_m, origin_m, frame),
        };
        let [x0, y0, x1, y1] = window;
        let (mut c_lo, mut c_hi, mut r_lo, mut r_hi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in [[x0, y0], [x1, y0], [x0, y1], [x1, y1]] {
            let q = frame.map_to_dem(p)?;
            let (c, r) = (
                (q[0] - origin_m[0]) / cell_m[0],
                (q[1] - origin_m[1]) / cell_m[1],
            );
            c_lo = c_lo.min(c);
            c_hi = c_hi.max(c);
            r_lo = r_lo.min(r);
            r_hi = r_hi.max(r);
        }
        let (w, h) = (dims[0] as f64, dims[1] as f64);
        // Cell k spans k - 0.5 .. k + 0.5: the first and last cells the box reaches.
        let c0 = (c_lo + 0.5).floor().max(0.0);
        let c1 = ((c_hi + 0.5).ceil() - 1.0).min(w - 1.0);
        let r0 = (r_lo + 0.5).floor().max(0.0);
        let r1 = ((r_hi + 0.5).ceil() - 1.0).min(h - 1.0);
        if !(c0 <= c1 && r0 <= r1) {
            // The grid's outer cell edges on the map.
            let (lo, hi) = (
                [origin_m[0] - 0.5 * cell_m[0], origin_m[1] - 0.5 * cell_m[1]],
                [
                    origin_m[0] + (w - 0.5) * cell_m[0],
                    origin_m[1] + (h - 0.5) * cell_m[1],
                ],
            );
            let mut ext = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for q in [
                [lo[0], lo[1]],
                [hi[0], lo[1]],
                [hi[0], hi[1]],
                [lo[0], hi[1]],
            ] {
                let m = frame.dem_to_map(q)?;
                ext = [
                    ext[0].min(m[0]),
                    ext[1].min(m[1]),
                    ext[2].max(m[0]),
                    ext[3].max(m[1]),
                ];
            }
            return Err(TerrainError::WindowOffDem {
                x_min: x0,
                y_min: y0,
                x_max: x1,
                y_max: y1,
                dem_x_min: ext[0],
                dem_y_min: ext[1],
                dem_x_max: ext[2],
                dem_y_max: ext[3],
                units: "map coordinates of the file's CRS: easting and northing, metres",
            });
        }
        let (c0, c1, r0, r1) = (c0 as usize, c1 as usize, r0 as usize, r1 as usize);
        Ok([c0, r0, c1 - c0 + 1, r1 - r0 + 1])
    }
}

/// Chooses a pixel window [col0, row0, width, height] from a file's geometry (`None`: the
/// whole grid), for the readers that read only a window.
pub(crate) type Pick<'a> = dyn Fn(&Geometry) -> Result<Option<[usize; 4]>> + 'a;

/// The pixel window [col0, row0, width, height] of `dem` covering the map box `window`
/// [x_min, y_min, x_max, y_max] in its CRS (the cells that overlap it; for a rotated grid,
/// the cells overlapping the box's image).
pub fn map_window_cells(dem: &Dem, window: [f64; 4]) -> Result<[usize; 4]> {
    Geometry::Metric {
        dims: [dem.width(), dem.height()],
        cell_m: [dem.cell_x_m(), dem.cell_y_m()],
        origin_m: dem.origin_m(),
        frame: *dem.map_frame(),
    }
    .cells_for(window)
}

/// Checks a window's corners: finite, min < max.
fn check_window(window: Option<[f64; 4]>) -> Result<Option<[f64; 4]>> {
    match window {
        None => Ok(None),
        Some(w) if w.iter().all(|v| v.is_finite()) && w[0] < w[2] && w[1] < w[3] => Ok(Some(w)),
        Some(w) => Err(TerrainError::InvalidParameter {
            name: "window",
            value: w[0],
            reason: "need finite x_min < x_max and y_min < y_max",
        }),
    }
}

/// The pixel window a grid's geometry asks for under `window`, grown by `margin` cells.
fn raster_window(
    geom: &Geometry,
    window: Option<[f64; 4]>,
    margin: usize,
) -> Result<Option<[usize; 4]>> {
    let Some(w) = window else { return Ok(None) };
    let [c0, r0, cw, ch] = geom.cells_for(w)?;
    let (width, height) = match geom {
        Geometry::Metric { dims, .. } => (dims[0], dims[1]),
        Geometry::Geographic(g) => (g.width, g.height),
    };
    let (c1, r1) = (
        (c0 + cw).saturating_add(margin).min(width),
        (r0 + ch).saturating_add(margin).min(height),
    );
    let (c0, r0) = (c0.saturating_sub(margin), r0.saturating_sub(margin));
    Ok(Some([c0, r0, c1 - c0, r1 - r0]))
}

/// The size of the file at `path`, bytes.
fn file_len(path: &Path) -> Result<u64> {
    std::fs::metadata(path)
        .map(|m| m.len())
        .map_err(|source| TerrainError::Io {
            path: path.to_path_buf(),
            source,
        })
}

/// The geometry of a raster read whole.
fn geometry_of(raster: &Raster) -> Geometry {
    match raster {
        Raster::Metric(dem) => Geometry::Metric {
            dims: [dem.width(), dem.height()],
            cell_m: [dem.cell_x_m(), dem.cell_y_m()],
            origin_m: dem.origin_m(),
            frame: *dem.map_frame(),
        },
        Raster::Geographic(g) => Geometry::Geographic(g.geometry()),
    }
}

/// Loads a DEM for planning: only the window asked for (map coordinates, or lon/lat for
/// a geographic grid), reading only the strips or tiles that hold it from a `GeoTIFF`;
/// a geographic grid is resampled to a local metric grid (azimuthal equidistant centred on
/// the window; [`GeoGrid::to_local_metric`]), whose largest scale error is reported.
///
/// PDS3 images are read by line ranges, `.npy` files by one seek to the window's rows;
/// ESRI ASCII files skip the values before the window as text (no parsing) and stop
/// reading after its last row.
pub fn load_dem(path: &Path, opts: &LoadOptions) -> Result<LoadedDem> {
    let (format, head) = format_of(path)?;
    // A grid its file places nowhere is read in unit cells and scaled afterwards to the
    // cells the caller gives; its window is asked for in those metres.
    let cell_source = cell_source_in(path, format, &head, opts)?;
    let scale = match cell_source {
        CellSource::Given => opts.unplaced_cell_m.unwrap_or(1.0),
        CellSource::File | CellSource::Assumed => 1.0,
    };
    let window = check_window(opts.window)?;
    // The window is asked for in the metres of the cells given: the file's grid is placed in
    // them before the window is cut (and a window off it is named in them).
    let placed = |g: &Geometry| match g {
        Geometry::Metric {
            dims,
            cell_m,
            origin_m,
            frame,
        } => Geometry::Metric {
            dims: *dims,
            cell_m: cell_m.map(|c| c * scale),
            origin_m: origin_m.map(|o| o * scale),
            frame: *frame,
        },
        Geometry::Geographic(geo) => Geometry::Geographic(*geo),
    };
    let pick = |g: &Geometry| raster_window(&placed(g), window, opts.margin_cells);
    // A grid its file places nowhere has no CRS for the window to be in.
    let unplaced = |mut e: TerrainError| {
        if let TerrainError::WindowOffDem { units, .. } = &mut e
            && cell_source != CellSource::File
        {
            *units = "metres from the first cell's centre, x across and y = minus the row's distance down: the file places its grid nowhere";
        }
        e
    };
    // A whole GeoTIFF is decoded in one go (faster than chunk by chunk); a window only
    // from the chunks that hold it.
    let read = || -> Result<(Raster, u64, u64)> {
        Ok(if format == DemFormat::Pds3 {
            // The label's and the image's bytes: a .lbl names the image it reads.
            let (r, n, len) = pds3::read_path_sized(path, &pick)?;
            (r, n, len)
        } else if format == DemFormat::GeoTiff && window.is_some() {
            if !geotiff::is_tiff(&head) {
                return Err(TerrainError::NotFormat {
                    path: path.to_path_buf(),
                    format: format.name(),
                    found: describe_head(&head),
                });
            }
            let (r, n) = geotiff::read_window_file(path, &pick)?;
            (r, n, file_len(path)?)
        } else if window.is_some() && matches!(format, DemFormat::Npy | DemFormat::EsriAscii) {
            let (r, n) = if format == DemFormat::Npy {
                npy::read_window_path(path, &pick)?
            } else {
                asc::read_window_path(path, &pick)?
            };
            (r, n, file_len(path)?)
        } else {
            let raster = read_raster(path)?;
            let len = std::fs::metadata(path).map_or(0, |m| m.len());
            let raster = match (pick(&geometry_of(&raster))?, raster) {
                (None, r) => r,
                (Some([c0, r0, w, h]), Raster::Metric(d)) => {
                    Raster::Metric(d.window(c0, r0, w, h)?)
                }
                (Some([c0, r0, w, h]), Raster::Geographic(g)) => {
                    Raster::Geographic(g.crop(c0, r0, w, h)?)
                }
            };
            (raster, len, len)
        })
    };
    let (raster, bytes_read, file_bytes) = read().map_err(unplaced)?;
    let raster = with_sidecar_crs(raster, format, path);
    let (dem, geographic) = match raster {
        Raster::Metric(d) => (d, None),
        Raster::Geographic(g) => {
            let req = LocalGrid {
                window_deg: window,
                cell_m: opts.cell_m,
                body_radius_m: opts.body_radius_m,
            };
            let (d, rep) = g.to_local_metric(&req).map_err(|e| bad_dem(path, e))?;
            (d, Some(rep))
        }
    };
    let dem = if scale == 1.0 {
        dem
    } else {
        scaled(dem, scale)?
    };
    Ok(LoadedDem {
        dem,
        geographic,
        bytes_read,
        file_bytes,
        cell_source,
    })
}

/// Where the cells of the DEM file at `path` come from when it is read with `opts`
/// ([`LoadOptions::unplaced_cell_m`]): the file, the option, or assumed (1 m). An error for
/// an option given to a file that gives its own cells, or one that is not a size.
pub fn cell_source(path: &Path, opts: &LoadOptions) -> Result<CellSource> {
    let (format, head) = format_of(path)?;
    cell_source_in(path, format, &head, opts)
}

/// [`cell_source`] of a file whose format and first bytes are known.
fn cell_source_in(
    path: &Path,
    format: DemFormat,
    head: &[u8],
    opts: &LoadOptions,
) -> Result<CellSource> {
    let placed = match format {
        DemFormat::Npy => false,
        DemFormat::GeoTiff if geotiff::is_tiff(head) => geotiff::is_placed(path)?,
        _ => true,
    };
    match (placed, opts.unplaced_cell_m) {
        (true, None) => Ok(CellSource::File),
        (false, None) => Ok(CellSource::Assumed),
        (false, Some(m)) if m.is_finite() && m > 0.0 => Ok(CellSource::Given),
        (false, Some(m)) => Err(TerrainError::InvalidParameter {
            name: "unplaced_cell_m",
            value: m,
            reason: "a cell size must be finite and > 0",
        }),
        (true, Some(_)) => {
            let own = load_dem(
                path,
                &LoadOptions {
                    window: None,
                    unplaced_cell_m: None,
                    ..*opts
                },
            )?;
            Err(TerrainError::CellGivenTwice {
                path: path.to_path_buf(),
                cell_x: own.dem.cell_x_m(),
                cell_y: own.dem.cell_y_m(),
            })
        }
    }
}

/// `dem` (a grid its file placed nowhere, read in unit cells) with cells of `cell_m`, its
/// origin scaled alike; heights and no-data as they are.
fn scaled(dem: Dem, cell_m: f64) -> Result<Dem> {
    let (w, h, origin, frame) = (dem.width(), dem.height(), dem.origin_m(), *dem.map_frame());
    let (heights, mask) = dem.into_parts();
    Ok(Dem::with_nodata(w, h, cell_m, cell_m, heights, mask)?
        .with_origin(origin.map(|o| o * cell_m))
        .with_map_frame(frame))
}

/// A strip cut from a DEM file (see [`load_strip`]).
#[derive(Debug, Clone)]
pub struct LoadedStrip {
    /// The strip: rows from `from` to `to`, in the source's CRS (a projected grid) or in
    /// the metres of the azimuthal equidistant plane a geographic grid was resampled
    /// through ([`Dem::local_plane`]).
    pub strip: Dem,
    /// The part of the source read for it (a geographic one resampled, with its report).
    pub source: LoadedDem,
}

/// Cuts the strip of the DEM file at `path` whose rows run from `from_map` to `to_map`,
/// `width_m` wide, with cells of `cell_m` (see [`crate::strip`]), reading only the part of
/// the file it needs (two source cells around it for the bilinear neighbours).
///
/// On a projected grid the ends are (E, N) in its CRS. On a geographic grid they are
/// (longitude, latitude) in degrees: the window read is the strip's footprint on a local
/// azimuthal equidistant plane (radius as [`GeoGrid::to_local_metric`] chooses it, `opts`'
/// `body_radius_m` first) turned back into degrees, resampled to a local metric grid as
/// `--window` does ([`load_dem`], `opts`' `cell_m`), and the strip is cut in that grid's
/// plane. Longitudes are taken within 180 degrees of the strip's middle.
pub fn load_strip(
    path: &Path,
    from_map: [f64; 2],
    to_map: [f64; 2],
    width_m: f64,
    cell_m: Option<f64>,
    opts: &LoadOptions,
) -> Result<LoadedStrip> {
    let window = match probe_geographic(path)? {
        None => crate::strip_window(from_map, to_map, width_m, cell_m.unwrap_or(0.0)),
        Some(g) => strip_window_deg(&g, from_map, to_map, width_m, cell_m, opts)?,
    };
    let source = load_dem(
        path,
        &LoadOptions {
            window: Some(window),
            margin_cells: 2,
            ..*opts
        },
    )?;
    let strip = crate::strip(&source.dem, from_map, to_map, width_m, cell_m)?;
    Ok(LoadedStrip { strip, source })
}

/// One cell of the file at `path` when it holds a geographic grid (its geometry and body
/// come with it); `None` for a metric grid. Only `GeoTIFF` and PDS3 files hold geographic
/// grids; one cell is read.
fn probe_geographic(path: &Path) -> Result<Option<GeoGrid>> {
    let (format, head) = format_of(path)?;
    let one = |_: &Geometry| Ok(Some([0, 0, 1, 1]));
    let raster = match format {
        DemFormat::Pds3 => pds3::read_path_sized(path, &one)?.0,
        DemFormat::GeoTiff if geotiff::is_tiff(&head) => geotiff::read_window_file(path, &one)?.0,
        _ => return Ok(None),
    };
    Ok(match raster {
        Raster::Geographic(g) => Some(g),
        Raster::Metric(_) => None,
    })
}

/// The window [lon_min, lat_min, lon_max, lat_max] (degrees) a strip from `from_deg` to
/// `to_deg` (lon, lat), `width_m` wide, needs from the geographic grid of `g`: the strip's
/// box on an azimuthal equidistant plane centred between its ends, grown by two cells,
/// its boundary turned back into degrees (the whole circle of longitude when it holds a
/// pole).
fn strip_window_deg(
    g: &GeoGrid,
    from_deg: [f64; 2],
    to_deg: [f64; 2],
    width_m: f64,
    cell_m: Option<f64>,
    opts: &LoadOptions,
) -> Result<[f64; 4]> {
    const EDGE: usize = 64;
    for (name, q) in [("from_deg", from_deg), ("to_deg", to_deg)] {
        if !(q.iter().all(|v| v.is_finite()) && q[1].abs() <= 90.0) {
            return Err(TerrainError::InvalidParameter {
                name,
                value: q[1],
                reason: "a geographic grid's strip runs between longitude, latitude points in \
                         degrees (latitude within +-90)",
            });
        }
    }
    let unit = |q: [f64; 2]| {
        let (lat, lon) = (q[1].to_radians(), q[0].to_radians());
        [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
    };
    let (a, b) = (unit(from_deg), unit(to_deg));
    let m = [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
    if norm < 1e-6 {
        return Err(TerrainError::InvalidParameter {
            name: "to_deg",
            value: to_deg[1],
            reason: "the strip's ends are antipodal: no local plane holds it",
        });
    }
    let lat_c = (m[2] / norm).clamp(-1.0, 1.0).asin();
    let lon_c = if m[0].hypot(m[1]) < 1e-12 * norm {
        0.0
    } else {
        m[1].atan2(m[0])
    };
    let req = crate::geographic::LocalGrid {
        window_deg: None,
        cell_m: opts.cell_m,
        body_radius_m: opts.body_radius_m,
    };
    let (radius_m, _) = g.radius(&req, lat_c)?;
    let proj = crate::georef::Aeqd::new(lat_c, lon_c, radius_m)?;
    let fwd = |q: [f64; 2]| {
        let (e, n) = proj.forward(q[1].to_radians(), q[0].to_radians());
        [e, n]
    };
    let source_cell = opts
        .cell_m
        .unwrap_or(radius_m * g.cell_deg()[1].to_radians());
    let margin = 2.0 * cell_m.unwrap_or(source_cell).max(source_cell);
    let [e0, n0, e1, n1] = crate::strip_window(fwd(from_deg), fwd(to_deg), width_m, margin);
    let lon_c_deg = lon_c.to_degrees();
    let (mut lon_a, mut lat_a, mut lon_b, mut lat_b) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for k in 0..=EDGE {
        let t = k as f64 / EDGE as f64;
        let (e, n) = (e0 + (e1 - e0) * t, n0 + (n1 - n0) * t);
        for (x, y) in [(e, n0), (e, n1), (e0, n), (e1, n)] {
            let (lat, lon) = proj.inverse(x, y)?;
            let lon = lon_c_deg + (lon.to_degrees() - lon_c_deg + 180.0).rem_euclid(360.0) - 180.0;
            lon_a = lon_a.min(lon);
            lon_b = lon_b.max(lon);
            lat_a = lat_a.min(lat.to_degrees());
            lat_b = lat_b.max(lat.to_degrees());
        }
    }
    for pole in [90.0f64, -90.0] {
        let (e, n) = proj.forward(pole.to_radians(), 0.0);
        if (e0..=e1).contains(&e) && (n0..=n1).contains(&n) {
            (lon_a, lon_b) = (lon_c_deg - 180.0, lon_c_deg + 180.0);
            if pole > 0.0 {
                lat_b = 90.0;
            } else {
                lat_a = -90.0;
            }
        }
    }
    Ok([lon_a, lat_a.max(-90.0), lon_b, lat_b.min(90.0)])
}

/// Reads a raster of `format` from the bytes of a whole file; `path` only names it in
/// errors. PDS3 here means an attached label (the image follows the label in `bytes`).
pub fn read_raster_bytes(bytes: &[u8], format: DemFormat, path: &Path) -> Result<Raster> {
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
        DemFormat::EsriAscii => asc::read(bytes, path).map(Raster::Metric),
        DemFormat::Npy => npy::read(bytes, path, 1.0, 1.0).map(Raster::Metric),
        DemFormat::Pds3 => pds3::read_attached(bytes, path),
    }
}

/// Reads only the window `[col0, row0, width, height]` of a `GeoTIFF` held in `bytes`,
/// decoding only the strips or tiles that hold it (what [`load_dem`] does on a file), and
/// returns the raster and the bytes the decoder read. For fuzzing and tests.
pub fn read_geotiff_window_bytes(
    bytes: &[u8],
    window: [usize; 4],
    path: &Path,
) -> Result<(Raster, u64)> {
    if !geotiff::is_tiff(bytes) {
        return Err(TerrainError::NotFormat {
            path: path.to_path_buf(),
            format: DemFormat::GeoTiff.name(),
            found: describe_head(bytes),
        });
    }
    geotiff::read_window_bytes(bytes, path, &|_| Ok(Some(window)))
}

/// Reads only the window `[col0, row0, width, height]` of a `.npy` or ESRI ASCII file held
/// in `bytes`, as [`load_dem`] does on a file (npy: the header and the window's rows; ESRI
/// ASCII: the values before the window skipped unparsed, nothing after it read), and
/// returns the raster and the bytes read. For fuzzing and tests.
pub fn read_text_or_npy_window_bytes(
    bytes: &[u8],
    format: DemFormat,
    window: [usize; 4],
    path: &Path,
) -> Result<(Raster, u64)> {
    let pick = |_: &Geometry| Ok(Some(window));
    let len = bytes.len() as u64;
    match format {
        DemFormat::Npy => npy::read_window_from(std::io::Cursor::new(bytes), len, path, &pick),
        DemFormat::EsriAscii => asc::read_window_from(bytes, len, path, &pick),
        other => Err(TerrainError::Unsupported {
            path: path.to_path_buf(),
            format: other.name(),
            feature: "window reads from bytes (use read_geotiff_window_bytes)".to_owned(),
        }),
    }
}

/// Reads a DEM of `format` from the bytes of a whole file; `path` only names it in errors.
/// A geographic grid is resampled whole (see [`load_dem`]).
///
/// PDS3 here means an attached label (the image follows the label in `bytes`).
pub fn read_dem_bytes(bytes: &[u8], format: DemFormat, path: &Path) -> Result<Dem> {
    match read_raster_bytes(bytes, format, path)? {
        Raster::Metric(d) => Ok(d),
        Raster::Geographic(g) => g
            .to_local_metric(&LocalGrid::default())
            .map(|(d, _)| d)
            .map_err(|e| bad_dem(path, e)),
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
