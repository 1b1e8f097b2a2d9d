//! `axel sleeves`: the k best sleeves from the anchor to the goal and their shortest homotopic
//! paths (thesis §4.5.3–4.5.4, Fig. 4.19), on a DEM or the embedded synthetic wall.
//!
//! Entry points: [`SleevesArgs`] / [`run`]. May touch: axel-terrain (DEM, planes, detection),
//! axel-plan (region, BTM, sleeves, SHP, outputs), the output files named on the command line.

use std::path::PathBuf;

use anyhow::Context;
use axel_plan::{Anchor, Region, RegionOptions, RegionReport, SearchStatus, SleeveSearchOptions};
use axel_terrain::{
    Dem, DetectionParams, ObstacleMap, PlaneParams, TerrainModel, detect_obstacles,
};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::terrain::{self, WallArgs};

/// Options of `axel sleeves`.
#[derive(Debug, Args)]
pub struct SleevesArgs {
    /// The DEM file (.tif, .asc, .npy, .img/.lbl); default the embedded synthetic wall.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    #[command(flatten)]
    pub wall: WallArgs,
    /// The anchor a₀, "X,Y" in metres (x across, y down the slope).
    #[arg(long, value_parser = parse_point, default_value = "550,1100")]
    pub anchor: [f64; 2],
    /// The goal g, "X,Y" in metres.
    #[arg(long, value_parser = parse_point, default_value = "500,4700")]
    pub goal: [f64; 2],
    /// How many sleeves, best first by SHP length.
    #[arg(short = 'k', long, default_value_t = 5)]
    pub k: usize,
    /// Outward simplification of the obstacle outlines, metres (0: exact cell boundaries).
    #[arg(long, default_value_t = 1.0)]
    pub outline_tolerance_m: f64,
    /// Holes smaller than this are dropped, m².
    #[arg(long, default_value_t = 0.0)]
    pub min_hole_area_m2: f64,
    /// Cap on the sleeve search's node expansions (hitting it is reported).
    #[arg(long, default_value_t = SleeveSearchOptions::default().max_expansions)]
    pub max_expansions: usize,
    /// Write a picture like Fig. 4.19 (first sleeve filled, SHPs drawn).
    #[arg(long)]
    pub png_out: Option<PathBuf>,
    /// Pixels per metre of the picture.
    #[arg(long, default_value_t = 0.5)]
    pub png_px_per_m: f64,
    /// Write the BTM, sleeves, SHPs and anchors as GeoJSON.
    #[arg(long)]
    pub geojson_out: Option<PathBuf>,
}

fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got {s:?}"))?;
    let x: f64 = x.trim().parse().map_err(|e| format!("x of {s:?}: {e}"))?;
    let y: f64 = y.trim().parse().map_err(|e| format!("y of {s:?}: {e}"))?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(format!("{s:?} is not a finite point"));
    }
    Ok([x, y])
}

/// One sleeve of the report.
#[derive(Debug, Serialize)]
struct SleeveOut {
    rank: usize,
    triangles: usize,
    shp_length_m: f64,
    shp: Vec<[f64; 2]>,
    anchors: Vec<Anchor>,
}

/// What `axel sleeves` reports.
#[derive(Debug, Serialize)]
pub struct SleevesReport {
    anchor: [f64; 2],
    goal: [f64; 2],
    region: RegionReport,
    btm_vertices: usize,
    btm_triangles: usize,
    sleeves: Vec<SleeveOut>,
    search: SearchStatus,
}

/// Runs `axel sleeves`.
pub fn run(args: &SleevesArgs, out: &Output) -> anyhow::Result<()> {
    let dem = match &args.dem {
        Some(path) => terrain::read(path, out)?,
        None => args.wall.generate(out)?,
    };
    let model = terrain::planes(&dem, PlaneParams::default())?;
    let (report, _) = plan_sleeves(&dem, &model, args, out)?;
    out.emit(&report, || human(&report))
}

/// Detects the obstacles of `dem` (planes `model`), builds the region between the anchor's and the goal's
/// rows, triangulates it and takes the `k` best sleeves with their SHPs; writes the files
/// asked for. Returns the report and the obstacle map (the main job summarises it).
pub fn plan_sleeves(
    dem: &Dem,
    model: &TerrainModel,
    args: &SleevesArgs,
    out: &Output,
) -> anyhow::Result<(SleevesReport, ObstacleMap)> {
    let progress = out.spinner("detecting obstacles");
    let map =
        detect_obstacles(dem, model, &DetectionParams::default()).context("detecting obstacles")?;
    progress.finish();
    let opts = RegionOptions {
        min_hole_area_m2: args.min_hole_area_m2,
        ..RegionOptions::default()
    };
    let region =
        Region::from_obstacles(&map, args.outline_tolerance_m, args.anchor, args.goal, opts)
            .context("building the region")?;
    let btm = region.triangulate().context("triangulating the region")?;
    let mut search = btm
        .sleeves_with(
            args.anchor,
            args.goal,
            SleeveSearchOptions {
                max_expansions: args.max_expansions,
            },
        )
        .context("starting the sleeve search")?;
    let sleeves: Vec<_> = search.by_ref().take(args.k).collect();
    let shps = sleeves
        .iter()
        .map(|s| s.shp(&btm))
        .collect::<Result<Vec<_>, _>>()
        .context("shortest homotopic paths")?;
    if let Some(path) = &args.png_out {
        axel_plan::write_png(path, &btm, &sleeves, &shps, args.png_px_per_m, false)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.geojson_out {
        let gj = axel_plan::geojson(&btm, &sleeves, &shps, true);
        let text = serde_json::to_string(&gj).context("GeoJSON")?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let report = SleevesReport {
        anchor: args.anchor,
        goal: args.goal,
        region: region.report(),
        btm_vertices: btm.points().len(),
        btm_triangles: btm.triangles().len(),
        sleeves: sleeves
            .iter()
            .zip(&shps)
            .enumerate()
            .map(|(rank, (s, shp))| SleeveOut {
                rank,
                triangles: s.triangles.len(),
                shp_length_m: shp.length_m,
                shp: shp.path.clone(),
                anchors: shp.anchors.clone(),
            })
            .collect(),
        search: search.status(),
    };
    Ok((report, map))
}

/// The human-readable report.
pub fn human(r: &SleevesReport) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "region: {} holes kept ({} given, {} merged into the border, {} merged groups, {} dropped small)\nBTM: {} vertices, {} triangles\n",
        r.region.holes_kept,
        r.region.holes_given,
        r.region.merged_into_border,
        r.region.merged_groups,
        r.region.dropped_small,
        r.btm_vertices,
        r.btm_triangles
    );
    for sl in &r.sleeves {
        let _ = writeln!(
            s,
            "sleeve {}: {} triangles, SHP {:.1} m, {} intermediate anchors",
            sl.rank,
            sl.triangles,
            sl.shp_length_m,
            sl.anchors.len()
        );
    }
    if r.search.capped {
        let _ = writeln!(
            s,
            "warning: the sleeve search hit its cap ({} expansions); more sleeves may exist",
            r.search.expansions
        );
    }
    s.trim_end().to_owned()
}
