//! `axel terrain synth|info|strip`: make the embedded crater wall, describe any DEM and its
//! planes, cut a strip along any direction.
//!
//! Entry points: [`TerrainArgs`] / [`run`], [`summarise`] which the main job reuses, and
//! [`LoadArgs`] / [`load`] (`--window`, geographic resampling) for every command that
//! reads a DEM. May touch: axel-terrain (generation, file formats, plane model, strips),
//! axel-plan's `ShownFrame` (a map DEM's rows named by their northing) and the output helpers.

use std::path::{Path, PathBuf};

use anyhow::Context;
use axel_plan::io::ShownFrame;
use axel_terrain::{
    CellSource, Dem, LoadOptions, LoadedDem, MapFrame, PlaneClass, PlaneParams, ResampleReport,
    TerrainModel, WallParams,
};
use clap::{Args, Subcommand};
use serde::Serialize;

use super::output::Output;
use super::parse_point;

/// `axel terrain ...`
#[derive(Debug, Args)]
pub struct TerrainArgs {
    #[command(subcommand)]
    pub command: TerrainCommand,
}

/// The terrain subcommands.
#[derive(Debug, Subcommand)]
pub enum TerrainCommand {
    /// Generate the synthetic crater wall (stand-in for LOLA's Shackleton north wall).
    Synth(SynthArgs),
    /// Describe a DEM: dims, cell size, heights, no-data, slopes and plane classes.
    Info(InfoArgs),
    /// Cut a strip whose rows run from --from to --to (resampled bilinearly, written as a
    /// rotated GeoTIFF that keeps the map coordinates).
    Strip(StripArgs),
}

/// How to load a DEM file: a window, and the resampling of geographic (degree) grids.
#[derive(Debug, Args, Clone, Default, PartialEq)]
pub struct LoadArgs {
    /// Only this part of the DEM, "X0,Y0,X1,Y1" in the file's CRS: easting/northing in
    /// metres (as QGIS shows them), or lon/lat in degrees for a geographic grid. Only the
    /// strips or tiles holding it are read from a GeoTIFF.
    #[arg(long, value_parser = parse_window, allow_hyphen_values = true)]
    pub window: Option<[f64; 4]>,
    /// Body radius for a geographic grid whose file names no radius or known body, metres.
    #[arg(long)]
    pub body_radius_m: Option<f64>,
    /// Cell of the local metric grid a geographic grid is resampled to, metres (default:
    /// the file's north-south cell).
    #[arg(long)]
    pub resample_cell_m: Option<f64>,
    /// Cell size of a DEM file that gives none (a .npy, a TIFF without georeferencing
    /// tags), metres: its cells are this square, its first cell's centre at (0, 0), and
    /// --window in these metres. Without it such a file is read with 1 m cells, and a
    /// warning says so. An error for a file that gives its own cells.
    #[arg(long)]
    pub dem_cell_m: Option<f64>,
}

impl LoadArgs {
    /// The library's options.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            window: self.window,
            cell_m: self.resample_cell_m,
            body_radius_m: self.body_radius_m,
            margin_cells: 0,
            unplaced_cell_m: self.dem_cell_m,
        }
    }
}

/// Parses "a,b,c,d" into a window (min corner, max corner; any order of corners).
fn parse_window(s: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|e| format!("bad number {t:?}: {e}"))
        })
        .collect::<Result<_, _>>()?;
    let [a, b, c, d] = v[..] else {
        return Err(format!("expected X0,Y0,X1,Y1, got {s:?}"));
    };
    if !v.iter().all(|x| x.is_finite()) || a == c || b == d {
        return Err(format!(
            "need four finite numbers spanning an area, got {s:?}"
        ));
    }
    Ok([a.min(c), b.min(d), a.max(c), b.max(d)])
}

/// Options of `axel terrain strip`.
#[derive(Debug, Args)]
pub struct StripArgs {
    /// The source DEM (.tif, .asc, .npy, .img/.lbl): a projected grid, or a geographic
    /// (lon/lat) one, resampled to local metres around the strip as `--window` does.
    #[arg(long)]
    pub dem: PathBuf,
    /// Where row 0 lies (the anchor's side), "E,N" in the DEM's CRS ("LON,LAT" degrees
    /// for a geographic grid).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub from: [f64; 2],
    /// Where the rows run to, "E,N" in the DEM's CRS ("LON,LAT" degrees for a geographic
    /// grid).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub to: [f64; 2],
    /// Body radius for a geographic grid whose file names no radius or known body, metres.
    #[arg(long)]
    pub body_radius_m: Option<f64>,
    /// Cell of the local metric grid a geographic grid is resampled to before the strip
    /// is cut, metres (default: the file's north-south cell).
    #[arg(long)]
    pub resample_cell_m: Option<f64>,
    /// Cell size of a DEM file that gives none (a .npy, a TIFF without georeferencing
    /// tags), metres, as for `terrain info` (default 1 m, with a warning).
    #[arg(long)]
    pub dem_cell_m: Option<f64>,
    /// Width across the strip, metres.
    #[arg(long)]
    pub width_m: f64,
    /// Cell size of the strip, metres (default: the source's smaller cell).
    #[arg(long)]
    pub cell_m: Option<f64>,
    /// Output file (.tif keeps the rotated georeference).
    #[arg(long)]
    pub out: PathBuf,
}

/// Options of `axel terrain synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Output file; the format follows the extension (.tif, .asc, .npy).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub wall: WallArgs,
}

/// The generator's knobs shared by every command that can make the embedded wall.
#[derive(Debug, Args, Clone)]
pub struct WallArgs {
    /// Seed of the generator: same seed, same bytes.
    #[arg(long, default_value_t = WallParams::default().seed)]
    pub seed: u64,
    /// Width across the slope (x), metres.
    #[arg(long, default_value_t = WallParams::default().width_m)]
    pub width_m: f64,
    /// Length down the slope (y), metres.
    #[arg(long, default_value_t = WallParams::default().length_m)]
    pub length_m: f64,
    /// Cell size, metres.
    #[arg(long, default_value_t = WallParams::default().cell_m)]
    pub cell_m: f64,
}

impl WallArgs {
    /// The generator parameters these options select.
    pub fn params(&self) -> WallParams {
        WallParams {
            seed: self.seed,
            width_m: self.width_m,
            length_m: self.length_m,
            cell_m: self.cell_m,
            ..WallParams::default()
        }
    }

    /// Generates the wall, with a spinner.
    pub fn generate(&self, out: &Output) -> anyhow::Result<Dem> {
        let params = self.params();
        let progress = out.spinner("generating the synthetic crater wall");
        let dem = axel_terrain::synthetic_wall(&params).context("generating the crater wall")?;
        progress.finish();
        Ok(dem)
    }
}

/// Options of `axel terrain info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The DEM file (.tif, .asc, .npy, .img/.lbl).
    pub file: PathBuf,
    /// Steepest slope the rover climbs without its tether, degrees (planes steeper than
    /// this are tether-demand).
    #[arg(
        long,
        default_value_t = PlaneParams::default().max_tether_free_slope_rad.to_degrees(),
        value_parser = super::angles::acute_deg
    )]
    pub max_tether_free_slope_deg: f64,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Runs `axel terrain ...`.
pub fn run(args: &TerrainArgs, out: &Output) -> anyhow::Result<()> {
    match &args.command {
        TerrainCommand::Synth(synth) => {
            let dem = synth.wall.generate(out)?;
            write(&dem, &synth.out, out)?;
            let summary = summarise(&dem, PlaneParams::default())?;
            out.emit(
                &serde_json::json!({ "out": synth.out, "dem": summary.dem }),
                || format!("wrote {}\n{}", synth.out.display(), summary.dem.human()),
            )
        }
        TerrainCommand::Info(info) => {
            let loaded = match load(&info.file, &info.load, out) {
                Ok(loaded) => loaded,
                // A geographic grid too large for one tangent plane (a global mosaic) read
                // whole: described as the file is, with the window to give for planning.
                Err(err) if info.load.window.is_none() => {
                    if let Ok(axel_terrain::Raster::Geographic(g)) =
                        axel_terrain::read_raster(&info.file)
                    {
                        return describe_geographic(&info.file, &g, out);
                    }
                    return Err(err);
                }
                Err(err) => return Err(err),
            };
            let params = PlaneParams {
                max_tether_free_slope_rad: info.max_tether_free_slope_deg.to_radians(),
            };
            let mut summary = summarise(&loaded.dem, params)?;
            summary.source = Some(SourceSummary::of(&loaded));
            out.emit(&summary, || summary.human())
        }
        TerrainCommand::Strip(args) => {
            // Only the part of the file the strip covers (a geographic grid: resampled to
            // local metres around it first).
            let opts = LoadOptions {
                cell_m: args.resample_cell_m,
                body_radius_m: args.body_radius_m,
                unplaced_cell_m: args.dem_cell_m,
                ..LoadOptions::default()
            };
            let progress = out.spinner(&format!("reading {}", args.dem.display()));
            let loaded = axel_terrain::load_strip(
                &args.dem,
                args.from,
                args.to,
                args.width_m,
                args.cell_m,
                &opts,
            )
            .with_context(|| {
                format!(
                    "cutting the strip from {} (--from {:?} --to {:?})",
                    args.dem.display(),
                    args.from,
                    args.to
                )
            })?;
            progress.finish();
            warn_if_cells_assumed(&args.dem, loaded.source.cell_source);
            let strip = loaded.strip;
            write(&strip, &args.out, out)?;
            let summary = summarise(&strip, PlaneParams::default())?;
            let corner = |c: usize, r: usize| strip.dem_to_map([strip.x_m(c), strip.y_m(r)]);
            let (w, h) = (strip.width() - 1, strip.height() - 1);
            let corners_map = [corner(0, 0)?, corner(w, 0)?, corner(w, h)?, corner(0, h)?];
            // A strip of a geographic grid: its corners in degrees too.
            let corners_lonlat_deg = match strip.local_plane() {
                Some(p) => Some(
                    corners_map
                        .iter()
                        .map(|q| {
                            p.inverse(q[0], q[1])
                                .map(|(lat, lon)| [lon.to_degrees(), lat.to_degrees()])
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                ),
                None => None,
            };
            let report = serde_json::json!({
                "out": args.out,
                "dem": summary.dem,
                "crs": crs_name(&strip, true),
                "corners_map": corners_map,
                "corners_lonlat_deg": corners_lonlat_deg,
                "geographic": loaded.source.geographic,
            });
            out.emit(&report, || {
                let mut s = format!(
                    "wrote {}\n{}\nCRS {}\ncorners (E, N): {corners_map:.1?}",
                    args.out.display(),
                    summary.dem.human(),
                    crs_name(&strip, true)
                );
                if let Some(c) = &corners_lonlat_deg {
                    use std::fmt::Write;
                    let _ = write!(s, "\ncorners (lon, lat deg): {c:.6?}");
                }
                s
            })
        }
    }
}

/// What `axel terrain info` says of a geographic grid it does not resample (larger than one
/// tangent plane holds: a global mosaic).
#[derive(Debug, Serialize)]
struct GeographicSummary {
    file: String,
    width: usize,
    height: usize,
    cell_deg: [f64; 2],
    /// Outer cell edges: [lon_min, lat_min, lon_max, lat_max], degrees.
    bounds_deg: [f64; 4],
    global: bool,
    body: axel_terrain::Body,
    min_height_m: Option<f64>,
    max_height_m: Option<f64>,
    nodata: usize,
    crs: &'static str,
    /// The CRS's name as the file gives it (citation, WKT, PDS3 projection), if it does.
    crs_name: Option<String>,
    /// Why it is not resampled, and what to give.
    note: String,
}

/// Describes a geographic grid as it is in the file.
fn describe_geographic(path: &Path, g: &axel_terrain::GeoGrid, out: &Output) -> anyhow::Result<()> {
    let (min_height_m, max_height_m) = g.samples().height_range().unzip();
    let b = g.bounds_deg();
    let summary = GeographicSummary {
        file: path.display().to_string(),
        width: g.width(),
        height: g.height(),
        cell_deg: g.cell_deg(),
        bounds_deg: b,
        global: g.is_global(),
        body: g.body().clone(),
        min_height_m,
        max_height_m,
        nodata: g.samples().nodata_count(),
        crs: "geographic longitude/latitude, degrees",
        crs_name: g.samples().crs_name().map(str::to_owned),
        note: format!(
            "a geographic grid of {:.1} x {:.1} degrees is more than one tangent plane holds: plan on a part of it, --window LON0,LAT0,LON1,LAT1 (degrees; e.g. --window=-180,-90,180,-85 for the south polar cap, or a few degrees around a site), which is resampled to local metres",
            b[2] - b[0],
            b[3] - b[1]
        ),
    };
    out.emit(&summary, || {
        let range = match (summary.min_height_m, summary.max_height_m) {
            (Some(lo), Some(hi)) => format!("{lo:.2} .. {hi:.2} m"),
            _ => "no valid height".to_owned(),
        };
        let datum = summary.body.height_datum_m.map_or_else(String::new, |r| {
            format!(" (above the reference sphere of radius {r} m: the file's values are radii)")
        });
        format!(
            "{}: geographic grid {} x {} cells of {} x {} deg, lon {:.3} .. {:.3}, lat {:.3} .. {:.3}{}; body {}\nheights {range}{datum}, {} no-data\nCRS {}{}\n{}",
            summary.file,
            summary.width,
            summary.height,
            summary.cell_deg[0],
            summary.cell_deg[1],
            b[0],
            b[2],
            b[1],
            b[3],
            if summary.global { " (global)" } else { "" },
            summary.body.name.as_deref().unwrap_or("unnamed"),
            summary.nodata,
            summary.crs,
            summary.crs_name.as_ref().map_or_else(String::new, |n| format!(" ({n})")),
            summary.note
        )
    })
}

/// Loads a DEM with `--window` and the geographic options, with a spinner, naming the
/// file on error.
pub fn load(path: &Path, args: &LoadArgs, out: &Output) -> anyhow::Result<LoadedDem> {
    let progress = out.spinner(&format!("reading {}", path.display()));
    let loaded = axel_terrain::load_dem(path, &args.options())
        .with_context(|| format!("reading {}", path.display()))?;
    progress.finish();
    warn_if_cells_assumed(path, loaded.cell_source);
    let (w, h) = (loaded.dem.width(), loaded.dem.height());
    if let Some([x0, y0, x1, y1]) = args.window
        && (w < 2 || h < 2)
    {
        // Every command builds the row planes, which need a neighbour row: say it is the
        // window, before the planes' "no plane slope" does.
        anyhow::bail!(
            "the window {x0},{y0},{x1},{y1} covers only {w} x {h} cells of {}: at least 2 x 2 are needed (--window is in the file's map coordinates, easting and northing; on a grid its file places nowhere, northing is minus the distance down the rows)",
            path.display()
        );
    }
    Ok(loaded)
}

/// Says on stderr that `path`'s cells were taken as 1 m, where its file gives none.
pub fn warn_if_cells_assumed(path: &Path, source: CellSource) {
    if source == CellSource::Assumed {
        eprintln!(
            "warning: {} gives no cell size: read with 1 m cells; give --dem-cell-m if its cells are not 1 m",
            path.display()
        );
    }
}

/// Writes a DEM with a spinner, naming the file on error.
pub fn write(dem: &Dem, path: &Path, out: &Output) -> anyhow::Result<()> {
    let progress = out.spinner(&format!("writing {}", path.display()));
    axel_terrain::write_dem(dem, path).with_context(|| format!("writing {}", path.display()))?;
    progress.finish();
    Ok(())
}

/// What `axel terrain info` reports: the DEM and its plane model.
#[derive(Debug, Serialize)]
pub struct TerrainSummary {
    pub dem: DemSummary,
    pub planes: PlaneSummary,
    /// Where the DEM came from (files only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<SourceSummary>,
}

/// How a DEM file was read: bytes, and the resampling of a geographic grid.
#[derive(Debug, Serialize)]
pub struct SourceSummary {
    pub bytes_read: u64,
    pub file_bytes: u64,
    /// "north-up", "rotated" or "geographic (azimuthal equidistant)".
    pub map_frame: &'static str,
    /// The CRS of the map coordinates: "EPSG:NNNN" where the file names one, else what is
    /// known of it.
    pub crs: String,
    /// The CRS's name as the file gives it (a GeoTIFF's citation or WKT, the `.prj` beside
    /// an ESRI ASCII grid, a PDS3 label's `MAP_PROJECTION_TYPE` and target), if it does.
    pub crs_name: Option<String>,
    /// The grid's outer cell edges in map coordinates: [x_min, y_min, x_max, y_max] (E, N
    /// metres; lon, lat degrees for a geographic grid).
    pub map_extent: [f64; 4],
    /// Where the cell size came from: "file", "given" (`--dem-cell-m`, the file giving
    /// none) or "assumed" (1 m, the file giving none).
    pub cell_source: CellSource,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geographic: Option<ResampleReport>,
}

impl SourceSummary {
    /// The summary of a loaded file.
    pub fn of(loaded: &LoadedDem) -> Self {
        Self {
            bytes_read: loaded.bytes_read,
            file_bytes: loaded.file_bytes,
            map_frame: match loaded.dem.map_frame() {
                MapFrame::Affine(f) if f.is_north_up() => "north-up",
                MapFrame::Affine(_) => "rotated",
                MapFrame::Geographic(_) => "geographic (azimuthal equidistant)",
            },
            crs: match loaded.cell_source {
                CellSource::File => crs_name(&loaded.dem, true),
                CellSource::Given => format!(
                    "none (the file places its grid nowhere: metres from its first cell's centre, cells of {} m given)",
                    loaded.dem.cell_x_m()
                ),
                CellSource::Assumed => "none (the file places its grid nowhere: metres from its first cell's centre, 1 m cells assumed)".to_owned(),
            },
            crs_name: loaded.dem.crs_name().map(str::to_owned),
            map_extent: map_extent(&loaded.dem),
            cell_source: loaded.cell_source,
            geographic: loaded.geographic.clone(),
        }
    }
}

/// The CRS of `dem`'s map coordinates in words: "EPSG:NNNN" where the file named one
/// (its name is then [`Dem::crs_name`]), else the file's name of it where it gives one (a
/// GeoTIFF's citation or WKT, a `.prj`, a PDS3 label's projection and target).
pub fn crs_name(dem: &Dem, from_file: bool) -> String {
    let named = dem.crs_name();
    match (dem.crs_epsg(), dem.map_frame(), from_file) {
        (Some(code), ..) => format!("EPSG:{code}"),
        (None, MapFrame::Geographic(_), _) => format!(
            "{}geographic lon/lat (degrees), resampled to local metres (azimuthal equidistant)",
            named.map_or_else(String::new, |n| format!("{n}: "))
        ),
        (None, _, _) if dem.local_plane().is_some() => named.map_or_else(
            || "azimuthal equidistant plane, metres".to_owned(),
            |n| format!("{n}, metres"),
        ),
        (None, _, true) => match named {
            Some(n) => format!("{n} (projected, metres; the file names no EPSG code)"),
            None => "projected, metres (the file names no EPSG code)".to_owned(),
        },
        (None, _, false) => "none (synthetic: easting = x, northing = -y)".to_owned(),
    }
}

/// The grid's outer cell edges in map coordinates, [x_min, y_min, x_max, y_max].
pub fn map_extent(dem: &Dem) -> [f64; 4] {
    let o = dem.origin_m();
    let (cx, cy) = (dem.cell_x_m(), dem.cell_y_m());
    let (x0, y0) = (o[0] - 0.5 * cx, o[1] - 0.5 * cy);
    let (x1, y1) = (
        o[0] + (dem.width() as f64 - 0.5) * cx,
        o[1] + (dem.height() as f64 - 0.5) * cy,
    );
    let mut e = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in [[x0, y0], [x1, y0], [x1, y1], [x0, y1]] {
        if let Ok(m) = dem.dem_to_map(q) {
            e = [
                e[0].min(m[0]),
                e[1].min(m[1]),
                e[2].max(m[0]),
                e[3].max(m[1]),
            ];
        }
    }
    e
}

/// The DEM's dimensions and heights.
#[derive(Debug, Serialize)]
pub struct DemSummary {
    pub width: usize,
    pub height: usize,
    pub points: usize,
    pub cell_x_m: f64,
    pub cell_y_m: f64,
    pub origin_m: [f64; 2],
    pub min_height_m: Option<f64>,
    pub max_height_m: Option<f64>,
    pub nodata: usize,
}

/// The plane model (§4.3): slopes and the tether-free / tether-demand sequence.
#[derive(Debug, Serialize)]
pub struct PlaneSummary {
    pub max_tether_free_slope_deg: f64,
    pub tether_free: usize,
    pub tether_demand: usize,
    /// Runs of consecutive planes of one class, top of the DEM first.
    pub runs: Vec<PlaneRun>,
    /// Histogram of the signed slopes: (lower edge in degrees, number of planes), 5° bins.
    pub slope_histogram_deg: Vec<(f64, usize)>,
}

/// A run of consecutive planes of one class: its rows' DEM-frame y and, on a map DEM whose
/// rows run east–west (north-up or south-up), their northing.
#[derive(Debug, Serialize)]
pub struct PlaneRun {
    pub class: &'static str,
    pub y_start_m: f64,
    pub y_end_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub northing_start_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub northing_end_m: Option<f64>,
    pub mean_slope_deg: f64,
}

/// The northing of DEM-frame `y` on `dem`'s map, where the DEM is shown in map coordinates
/// and its rows run east–west (a row is one northing).
pub(crate) fn northing_of_rows(dem: &Dem) -> Option<impl Fn(f64) -> f64> {
    let shown = ShownFrame::of(dem);
    let f = *shown.map()?;
    (f.x_axis_map[1] == 0.0 && f.y_axis_map[0] == 0.0).then_some(move |y| f.to_map([0.0, y])[1])
}

/// Describes a DEM and the plane model built on it.
pub fn summarise(dem: &Dem, params: PlaneParams) -> anyhow::Result<TerrainSummary> {
    let model = planes(dem, params)?;
    summarise_model(dem, &model)
}

/// The plane model of `dem`, naming the step on error.
pub fn planes(dem: &Dem, params: PlaneParams) -> anyhow::Result<TerrainModel> {
    TerrainModel::new(dem, &params).context("building the terrain planes")
}

/// Describes a DEM and a plane model already built on it.
pub fn summarise_model(dem: &Dem, model: &TerrainModel) -> anyhow::Result<TerrainSummary> {
    let params = *model.params();
    let (min_height_m, max_height_m) = dem.height_range().unzip();
    let dem_summary = DemSummary {
        width: dem.width(),
        height: dem.height(),
        points: dem.len(),
        cell_x_m: dem.cell_x_m(),
        cell_y_m: dem.cell_y_m(),
        origin_m: dem.origin_m(),
        min_height_m,
        max_height_m,
        nodata: dem.nodata_count(),
    };
    let planes = model.planes();
    let northing = northing_of_rows(dem);
    let runs = model
        .runs()
        .iter()
        .map(|run| PlaneRun {
            class: class_name(run.class),
            y_start_m: planes[run.first_row].y_m,
            y_end_m: planes[run.last_row].y_m,
            northing_start_m: northing.as_ref().map(|n| n(planes[run.first_row].y_m)),
            northing_end_m: northing.as_ref().map(|n| n(planes[run.last_row].y_m)),
            mean_slope_deg: model.mean_slope_rad(run).to_degrees(),
        })
        .collect();
    let tether_demand = model.count(PlaneClass::TetherDemand);
    Ok(TerrainSummary {
        dem: dem_summary,
        planes: PlaneSummary {
            max_tether_free_slope_deg: params.max_tether_free_slope_rad.to_degrees(),
            tether_free: planes.len() - tether_demand,
            tether_demand,
            runs,
            slope_histogram_deg: model.slope_histogram_deg(5.0)?,
        },
        source: None,
    })
}

/// The class's name in output.
pub fn class_name(class: PlaneClass) -> &'static str {
    match class {
        PlaneClass::TetherFree => "tether-free",
        PlaneClass::TetherDemand => "tether-demand",
    }
}

impl DemSummary {
    /// The human-readable lines.
    pub fn human(&self) -> String {
        let range = match (self.min_height_m, self.max_height_m) {
            (Some(lo), Some(hi)) => format!("{lo:.2} .. {hi:.2} m"),
            _ => "no valid height".to_owned(),
        };
        format!(
            "DEM {} x {} = {} points, cell {} x {} m, first cell's centre ({}, {}) m in the DEM frame (x across, y down the rows)\nheights {range}, {} no-data",
            self.width,
            self.height,
            self.points,
            self.cell_x_m,
            self.cell_y_m,
            self.origin_m[0],
            self.origin_m[1],
            self.nodata
        )
    }
}

impl TerrainSummary {
    /// The human-readable report.
    pub fn human(&self) -> String {
        use std::fmt::Write;
        const SHOWN_RUNS: usize = 20;
        let p = &self.planes;
        let mut s = self.dem.human();
        if let Some(src) = &self.source {
            let _ = write!(
                s,
                "\nread {} of {} bytes; map frame {}; CRS {}{}\nmap extent {} {:.3} .. {:.3}, {} {:.3} .. {:.3}",
                src.bytes_read,
                src.file_bytes,
                src.map_frame,
                src.crs,
                match (&src.crs_name, src.crs.starts_with("EPSG:")) {
                    (Some(n), true) => format!(" ({n})"),
                    _ => String::new(),
                },
                if src.geographic.is_some() { "lon" } else { "E" },
                src.map_extent[0],
                src.map_extent[2],
                if src.geographic.is_some() { "lat" } else { "N" },
                src.map_extent[1],
                src.map_extent[3]
            );
            if let Some(g) = &src.geographic {
                let _ = write!(
                    s,
                    "\ngeographic grid resampled: centre lon {:.6} lat {:.6} deg, radius {} m ({}), cell {} m, largest scale error {:.3e}",
                    g.centre_lon_deg,
                    g.centre_lat_deg,
                    g.radius_m,
                    g.radius_source,
                    g.cell_m,
                    g.max_scale_error
                );
                if let Some(datum) = g.height_datum_m {
                    let _ = write!(
                        s,
                        "\nthe file's values are radii (its OFFSET): heights are above the reference sphere of radius {datum} m"
                    );
                }
            }
        }
        let by_northing = p.runs.first().is_some_and(|r| r.northing_start_m.is_some());
        let _ = write!(
            s,
            "\nplanes: {} tether-free, {} tether-demand (threshold {:.1} deg), by {}",
            p.tether_free,
            p.tether_demand,
            p.max_tether_free_slope_deg,
            if by_northing {
                "northing"
            } else {
                "DEM-frame y"
            }
        );
        for run in p.runs.iter().take(SHOWN_RUNS) {
            let (axis, start, end) = match (run.northing_start_m, run.northing_end_m) {
                (Some(a), Some(b)) => ("N", a, b),
                _ => ("y", run.y_start_m, run.y_end_m),
            };
            let _ = write!(
                s,
                "\n  {axis} {start:>8.1} .. {end:>8.1} m  {:<13}  mean slope {:>6.1} deg",
                run.class, run.mean_slope_deg
            );
        }
        if p.runs.len() > SHOWN_RUNS {
            let more = p.runs.len() - SHOWN_RUNS;
            let _ = write!(s, "\n  ... {more} more runs (--json lists all)");
        }
        s.push_str("\nslope histogram (signed, 5 deg bins):");
        for (lower, count) in p.slope_histogram_deg.iter().filter(|(_, n)| *n > 0) {
            let _ = write!(s, "\n  {lower:>4.0}+ deg  {count}");
        }
        s
    }
}
