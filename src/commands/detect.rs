//! `axel detect`: sloped-terrain obstacle detection (thesis §4.4, §4.7) on a DEM or the
//! embedded crater wall, with the label grid, GeoJSON outlines and a Fig. 4.16 picture out.
//!
//! Entry points: [`DetectArgs`] / [`run`]. May touch: axel-terrain (reading, planes,
//! detection, outputs), the files named on the command line, and the output helpers.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use axel_terrain::{
    DemFileRows, DemRows, DetectionParams, DetectionStats, MemoryFit, NoLabels, ObstacleClass,
    PlaneParams, RowSource, StreamOptions, StreamedObstacles, detect_obstacles,
    detect_obstacles_streaming, detect_obstacles_streaming_to, write_labels,
};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::terrain::{LoadArgs, WallArgs};

/// Options of `axel detect`.
#[derive(Debug, Args)]
pub struct DetectArgs {
    /// DEM file (.tif, .asc, .npy, .img/.lbl); default: the embedded synthetic crater wall.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    /// Rows to analyse, as y_from:y_to in metres down the slope (e.g. 1000:5000, the thesis's
    /// descent from the crest); default: every row.
    #[arg(long, value_parser = parse_range)]
    pub y_range: Option<(f64, f64)>,
    /// H_min: the largest obstacle the rover surmounts, metres.
    #[arg(long, default_value_t = DetectionParams::THESIS_H_MIN_M)]
    pub h_min: f64,
    /// H_max: the search limit on height differences, metres.
    #[arg(long, default_value_t = DetectionParams::THESIS_H_MAX_M)]
    pub h_max: f64,
    /// θ_max: the steepest slope the rover climbs, degrees.
    #[arg(
        long,
        default_value_t = DetectionParams::THESIS_THETA_MAX_DEG,
        value_parser = super::angles::acute_deg
    )]
    pub theta_max_deg: f64,
    /// Outline simplification tolerance for the GeoJSON, metres (0: exact cell boundaries;
    /// simplification only ever grows an outline).
    #[arg(long, default_value_t = 0.0)]
    pub tolerance_m: f64,
    /// Write the label grid (0 free, else obstacle id) as a u32 GeoTIFF.
    #[arg(long)]
    pub labels_out: Option<PathBuf>,
    /// Write the obstacle outlines and their statistics as GeoJSON.
    #[arg(long)]
    pub geojson_out: Option<PathBuf>,
    /// Write a picture like Fig. 4.16 (the whole wall and an inset of its first rows; classes,
    /// legend, axes in metres, title) as PNG, or SVG where the name ends in .svg.
    #[arg(long)]
    pub png_out: Option<PathBuf>,
    /// Stream the DEM band by band (GeoTIFF or PDS3 files, or the embedded wall) instead of
    /// holding it whole: same obstacles and labels, about 1 byte per point in memory
    /// instead of ~10. Writes labels only to --labels-out (no --geojson-out / --png-out).
    /// A whole GeoTIFF/PDS3 file with no --geojson-out / --png-out streams by default
    /// (faster and lighter at every size measured: axel-terrain's `MemoryFit::choose`).
    #[arg(long, conflicts_with = "in_memory")]
    pub stream: bool,
    /// Hold the whole DEM in memory even where it would stream by default.
    #[arg(long)]
    pub in_memory: bool,
    /// Rows per band with --stream (rounded up to a multiple of 96; a stream the memory
    /// budget decides on takes the longest bands that fit it).
    #[arg(long, default_value_t = StreamOptions::default().band_rows)]
    pub band_rows: usize,
    /// The memory detection may hold, MB (estimated; axel-terrain's `MemoryFit`): a whole
    /// GeoTIFF/PDS3 file (no --y-range, --window, --geojson-out or --png-out) streams in
    /// --band-rows bands where they fit, else in the longest that fit (about 1 byte per
    /// point and a band); with --in-memory it runs in memory where that fits (10 bytes per
    /// point), else it is streamed; refused where not even 96-row bands fit.
    #[arg(long, default_value_t = 4096.0)]
    pub memory_budget_mb: f64,
    /// The generator's knobs, when no --dem is given.
    #[command(flatten)]
    pub wall: WallArgs,
    /// --window and the geographic options, with --dem.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// The DEM's name for a picture's title.
fn source_name(args: &DetectArgs) -> String {
    match &args.dem {
        Some(p) => p.display().to_string(),
        None => format!("synthetic crater wall (seed {})", args.wall.seed),
    }
}

/// Parses "a:b" into (a, b) metres.
fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("expected FROM:TO in metres, got {s:?}"))?;
    let a: f64 = a
        .trim()
        .parse()
        .map_err(|e| format!("bad FROM {a:?}: {e}"))?;
    let b: f64 = b.trim().parse().map_err(|e| format!("bad TO {b:?}: {e}"))?;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(format!("need finite FROM < TO, got {a}:{b}"));
    }
    Ok((a, b))
}

/// What `axel detect --json` prints.
#[derive(Debug, Serialize)]
struct Report {
    points: usize,
    width: usize,
    height: usize,
    first_row: usize,
    y_range_m: [f64; 2],
    /// The rows' northings (first, last) on a north-up map DEM (y is minus them); absent
    /// elsewhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    northing_range_m: Option<[f64; 2]>,
    /// Obstacle groups of Fig. 4.16 (chains merged by segments, bridging and the fill).
    obstacles: usize,
    /// Definition 4.3 obstacles: chains of compatible pairs, before any merging.
    definition_4_3_components: usize,
    positive: usize,
    negative: usize,
    obstacle_cells: usize,
    seconds: f64,
    /// Whether the DEM was streamed band by band, and in how many bands.
    streamed_bands: Option<usize>,
    params: ParamsOut,
    stats: DetectionStats,
    outputs: Vec<String>,
}

/// The parameters, in the units of the command line.
#[derive(Debug, Serialize)]
struct ParamsOut {
    h_min_m: f64,
    h_max_m: f64,
    theta_max_deg: f64,
}

/// Runs `axel detect`.
pub fn run(args: &DetectArgs, out: &Output) -> anyhow::Result<()> {
    let params = DetectionParams::new(args.h_min, args.h_max, args.theta_max_deg.to_radians())
        .context("detection parameters")?;
    if args.dem.is_none() && args.load != LoadArgs::default() {
        bail!("--window, --body-radius-m and --resample-cell-m need --dem");
    }
    if let Some(opts) = wants_stream(args, &params)? {
        return run_streaming(args, &params, opts, out);
    }
    let dem = match &args.dem {
        Some(path) => super::terrain::load(path, &args.load, out)?.dem,
        None => args.wall.generate(out)?,
    };
    let (first_row, dem) = match args.y_range {
        None => (0, dem),
        Some((y0, y1)) => {
            let oy = dem.origin_m()[1];
            let cy = dem.cell_y_m();
            let row = |y: f64| (((y - oy) / cy).ceil().max(0.0) as usize).min(dem.height());
            let (r0, r1) = (row(y0), row(y1));
            if r0 >= r1 {
                // On a map DEM the DEM frame's y is not what the person sees: say so.
                let map_note = if axel_plan::io::ShownFrame::of(&dem).map().is_some() {
                    "; on this map DEM y is the DEM frame's (x across, y down the rows: minus \
                     the northing on a north-up map), and --window X0,Y0,X1,Y1 takes the map's \
                     coordinates"
                } else {
                    ""
                };
                bail!(
                    "--y-range {y0}:{y1} m holds no row of the DEM (rows span y = {} .. {} m{map_note})",
                    dem.y_m(0),
                    dem.y_m(dem.height() - 1)
                );
            }
            let window = dem
                .window(0, r0, dem.width(), r1 - r0)
                .context("cutting the --y-range rows")?;
            (r0, window)
        }
    };
    let progress = out.spinner("detecting obstacles");
    let t = Instant::now();
    let model = super::terrain::planes(&dem, PlaneParams::default())?;
    let map = detect_obstacles(&dem, &model, &params).context("obstacle detection")?;
    let seconds = t.elapsed().as_secs_f64();
    progress.finish();

    let y_range_m = [dem.y_m(0), dem.y_m(dem.height() - 1)];
    let northing_range_m = northing_range(&dem, y_range_m);
    let mut outputs = Vec::new();
    if let Some(path) = &args.labels_out {
        write_labels(&map, &dem, path).with_context(|| format!("writing {}", path.display()))?;
        outputs.push(path.display().to_string());
    }
    if let Some(path) = &args.geojson_out {
        super::plan::write_obstacles_geojson(&map, args.tolerance_m, None, &dem, path)?;
        outputs.push(path.display().to_string());
    }
    if let Some(path) = &args.png_out {
        let title = format!("axel detect (Fig. 4.16) on {}", source_name(args));
        let subtitle = format!(
            "{} obstacles ({} positive, {} negative) · {} · H_min {} m, H_max {} m, θ_max {}°",
            map.len(),
            map.positive_count(),
            map.negative_count(),
            rows_span(y_range_m, northing_range_m, " to "),
            params.h_min_m,
            params.h_max_m,
            args.theta_max_deg
        );
        let shown = axel_plan::io::ShownFrame::of(&dem);
        axel_plan::write_detection_figure(&map, &shown, &title, &subtitle, path)
            .with_context(|| format!("writing {}", path.display()))?;
        outputs.push(path.display().to_string());
    }
    let report = Report {
        points: dem.len(),
        width: dem.width(),
        height: dem.height(),
        first_row,
        y_range_m,
        northing_range_m,
        obstacles: map.len(),
        definition_4_3_components: map.pair_components(),
        positive: map.positive_count(),
        negative: map.negative_count(),
        obstacle_cells: map.obstacle_cells(),
        seconds,
        streamed_bands: None,
        params: ParamsOut {
            h_min_m: params.h_min_m,
            h_max_m: params.h_max_m,
            theta_max_deg: params.theta_max_rad.to_degrees(),
        },
        stats: *map.stats(),
        outputs,
    };
    emit(&report, out)
}

/// Whether to stream, and in which bands: asked for (`--band-rows`), or a whole GeoTIFF/PDS3
/// file with no output that needs the grid (axel-terrain's `MemoryFit::choose`: streamed,
/// unless `--in-memory` and that fits the budget).
fn wants_stream(
    args: &DetectArgs,
    params: &DetectionParams,
) -> anyhow::Result<Option<StreamOptions>> {
    let whole_file = args.load == LoadArgs::default() && args.y_range.is_none();
    if args.stream {
        if args.load.dem_cell_m.is_some() {
            bail!("--stream reads a file in the cells it gives: drop --dem-cell-m (or --stream)");
        }
        if !whole_file {
            bail!("--stream reads whole grids: drop --window/--y-range (or --stream)");
        }
        if args.geojson_out.is_some() || args.png_out.is_some() {
            bail!("--stream writes only --labels-out: drop --geojson-out/--png-out (or --stream)");
        }
        return Ok(Some(StreamOptions {
            band_rows: args.band_rows,
        }));
    }
    if !(args.memory_budget_mb.is_finite() && args.memory_budget_mb >= 0.0) {
        bail!(
            "--memory-budget-mb {} must be finite and ≥ 0",
            args.memory_budget_mb
        );
    }
    let Some(path) = &args.dem else {
        return Ok(None);
    };
    if !whole_file || args.geojson_out.is_some() || args.png_out.is_some() {
        return Ok(None);
    }
    let Ok(mut rows) = DemFileRows::open(path) else {
        return Ok(None);
    };
    let budget = (args.memory_budget_mb * f64::from(1u32 << 20)) as u64;
    let preferred = StreamOptions {
        band_rows: args.band_rows,
    };
    match MemoryFit::choose(&mut rows, params, budget, preferred, args.in_memory)
        .with_context(|| format!("--memory-budget-mb for {}", path.display()))?
    {
        MemoryFit::InMemory => Ok(None),
        MemoryFit::Stream(opts) => Ok(Some(opts)),
    }
}

/// `axel detect --stream`: band by band, labels written as they come.
fn run_streaming(
    args: &DetectArgs,
    params: &DetectionParams,
    opts: StreamOptions,
    out: &Output,
) -> anyhow::Result<()> {
    let wall;
    let mut file;
    let mut in_memory;
    let src: &mut dyn RowSource = if let Some(path) = &args.dem {
        file = DemFileRows::open(path).with_context(|| format!("reading {}", path.display()))?;
        let cells = axel_terrain::cell_source(path, &args.load.options())
            .with_context(|| format!("reading {}", path.display()))?;
        super::terrain::warn_if_cells_assumed(path, cells);
        &mut file
    } else {
        wall = args.wall.generate(out)?;
        in_memory = DemRows(&wall);
        &mut in_memory
    };
    let (width, height) = src.dims();
    let progress = out.spinner("detecting obstacles band by band");
    let t = Instant::now();
    let plane_params = PlaneParams::default();
    let found: StreamedObstacles = match &args.labels_out {
        Some(path) => detect_obstacles_streaming_to(src, &plane_params, params, &opts, path)
            .with_context(|| format!("obstacle detection, labels to {}", path.display()))?,
        None => detect_obstacles_streaming(src, &plane_params, params, &opts, &mut NoLabels)
            .context("obstacle detection")?,
    };
    let seconds = t.elapsed().as_secs_f64();
    progress.finish();
    let [_, cy] = found.cell_m();
    let [_, oy] = found.origin_m();
    let y_range_m = [oy, oy + (height - 1) as f64 * cy];
    // The file's map, from its first row read again (the grid's frame and CRS).
    let northing_range_m = src
        .read_rows(0, 1)
        .ok()
        .and_then(|first| northing_range(&first, y_range_m));
    let report = Report {
        points: width * height,
        width,
        height,
        first_row: 0,
        y_range_m,
        northing_range_m,
        obstacles: found.len(),
        definition_4_3_components: found.pair_components(),
        positive: found.count(ObstacleClass::Positive),
        negative: found.count(ObstacleClass::Negative),
        obstacle_cells: found.obstacle_cells(),
        seconds,
        streamed_bands: Some(found.bands()),
        params: ParamsOut {
            h_min_m: params.h_min_m,
            h_max_m: params.h_max_m,
            theta_max_deg: params.theta_max_rad.to_degrees(),
        },
        stats: *found.stats(),
        outputs: args
            .labels_out
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
    };
    emit(&report, out)
}

/// The northings of the DEM-frame rows `y_m` (first, last) where `dem` (the grid, or rows
/// read from it) is a north-up map DEM.
fn northing_range(dem: &axel_terrain::Dem, y_m: [f64; 2]) -> Option<[f64; 2]> {
    let northing = super::terrain::northing_of_rows(dem)?;
    Some(y_m.map(northing))
}

/// The rows' span in words: "N 6199999 .. 6197001 m" by northing where known, else
/// "y -6199999 .. -6197001 m" (the DEM frame's); `to` between the two.
fn rows_span(y_m: [f64; 2], northing_m: Option<[f64; 2]>, to: &str) -> String {
    match northing_m {
        Some([a, b]) => format!("N {a:.0}{to}{b:.0} m"),
        None => format!("y {:.0}{to}{:.0} m", y_m[0], y_m[1]),
    }
}

/// Prints the report (text or JSON).
fn emit(report: &Report, out: &Output) -> anyhow::Result<()> {
    out.emit(report, || {
        let share = |n: usize| 100.0 * n as f64 / report.obstacles.max(1) as f64;
        let mut text = format!(
            "{} points ({} x {}, {}): {} obstacle groups ({} Definition 4.3 chains of compatible pairs before merging), {} positive ({:.1} %), {} negative ({:.1} %), {} obstacle cells, in {:.3} s",
            report.points,
            report.width,
            report.height,
            rows_span(report.y_range_m, report.northing_range_m, " .. "),
            report.obstacles,
            report.definition_4_3_components,
            report.positive,
            share(report.positive),
            report.negative,
            share(report.negative),
            report.obstacle_cells,
            report.seconds,
        );
        if let Some(bands) = report.streamed_bands {
            let _ = write!(text, " (streamed in {bands} bands)");
        }
        for path in &report.outputs {
            text += "\nwrote ";
            text += path;
        }
        text
    })
}

#[cfg(test)]
mod tests {
    use super::parse_range;

    #[test]
    fn y_range_parses_and_rejects() {
        assert_eq!(parse_range("1000:5000"), Ok((1000.0, 5000.0)));
        assert!(parse_range("5000:1000").is_err());
        assert!(parse_range("1000").is_err());
        assert!(parse_range("a:b").is_err());
    }
}
