//! `axel terrain synth|info`: make the embedded crater wall, describe any DEM and its planes.
//!
//! Entry points: [`TerrainArgs`] / [`run`], and [`summarise`] which the main job reuses.
//! May touch: axel-terrain (generation, file formats, plane model) and the output helpers.

use std::path::{Path, PathBuf};

use anyhow::Context;
use axel_terrain::{Dem, PlaneClass, PlaneParams, TerrainModel, WallParams};
use clap::{Args, Subcommand};
use serde::Serialize;

use super::output::Output;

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
    #[arg(long, default_value_t = PlaneParams::default().max_tether_free_slope_rad.to_degrees())]
    pub max_tether_free_slope_deg: f64,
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
            let dem = read(&info.file, out)?;
            let params = PlaneParams {
                max_tether_free_slope_rad: info.max_tether_free_slope_deg.to_radians(),
            };
            let summary = summarise(&dem, params)?;
            out.emit(&summary, || summary.human())
        }
    }
}

/// Reads a DEM with a spinner, naming the file on error.
pub fn read(path: &Path, out: &Output) -> anyhow::Result<Dem> {
    let progress = out.spinner(&format!("reading {}", path.display()));
    let dem =
        axel_terrain::read_dem(path).with_context(|| format!("reading {}", path.display()))?;
    progress.finish();
    Ok(dem)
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

/// A run of consecutive planes of one class.
#[derive(Debug, Serialize)]
pub struct PlaneRun {
    pub class: &'static str,
    pub y_start_m: f64,
    pub y_end_m: f64,
    pub mean_slope_deg: f64,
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
    let runs = model
        .runs()
        .iter()
        .map(|run| {
            let members = &planes[run.first_row..=run.last_row];
            let mean = members.iter().map(|p| p.slope_rad).sum::<f64>() / members.len() as f64;
            PlaneRun {
                class: class_name(run.class),
                y_start_m: planes[run.first_row].y_m,
                y_end_m: planes[run.last_row].y_m,
                mean_slope_deg: mean.to_degrees(),
            }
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
            "DEM {} x {} = {} points, cell {} x {} m, origin ({}, {}) m\nheights {range}, {} no-data",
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
        let _ = write!(
            s,
            "\nplanes: {} tether-free, {} tether-demand (threshold {:.1} deg)",
            p.tether_free, p.tether_demand, p.max_tether_free_slope_deg
        );
        for run in p.runs.iter().take(SHOWN_RUNS) {
            let _ = write!(
                s,
                "\n  y {:>8.1} .. {:>8.1} m  {:<13}  mean slope {:>6.1} deg",
                run.y_start_m, run.y_end_m, run.class, run.mean_slope_deg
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
