//! `axel sleeves`: the k best sleeves from the anchor to the goal and their shortest homotopic
//! paths (thesis §4.5.3–4.5.4, Fig. 4.19), on a DEM or the embedded synthetic wall.
//!
//! Entry points: [`SleevesArgs`] / [`run`]. May touch: axel-plan's `Planner` (the pipeline:
//! planes, detection, region, BTM, sleeves, SHP) and its outputs, the files named on the
//! command line.

use std::path::PathBuf;

use anyhow::Context;
use axel_plan::{Anchor, HoleCounts, PlanParams, Planner, RegionReport, SearchStatus};
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::plan::{DemSource, Endpoints, TetherArgs};

/// Options of `axel sleeves`.
#[derive(Debug, Args)]
pub struct SleevesArgs {
    #[command(flatten)]
    pub source: DemSource,
    #[command(flatten)]
    pub endpoints: Endpoints,
    /// How many sleeves, best first by SHP length.
    #[arg(short = 'k', long, default_value_t = 5)]
    pub k: usize,
    #[command(flatten)]
    pub tether: TetherArgs,
    /// Cap on the sleeve search's node expansions (hitting it is reported).
    #[arg(long, default_value_t = PlanParams::default().max_expansions)]
    pub max_expansions: usize,
    /// Write a picture like Fig. 4.19 (first sleeve filled, SHPs drawn).
    #[arg(long)]
    pub png_out: Option<PathBuf>,
    /// Pixels per metre of the picture.
    #[arg(long, default_value_t = 0.5)]
    pub png_px_per_m: f64,
    /// Write the BTM, sleeves, SHPs and anchors as GeoJSON (map coordinates, as the obstacles').
    #[arg(long)]
    pub geojson_out: Option<PathBuf>,
}

/// One sleeve of the report.
#[derive(Debug, Serialize)]
struct SleeveOut {
    rank: usize,
    triangles: usize,
    shp_length_m: f64,
    /// Hausdorff distance of its SHP to the better sleeves' (the smallest), metres.
    distinctness_m: Option<f64>,
    shp: Vec<[f64; 2]>,
    anchors: Vec<Anchor>,
}

/// What `axel sleeves` reports.
#[derive(Debug, Serialize)]
pub struct SleevesReport {
    anchor: [f64; 2],
    goal: [f64; 2],
    /// The anchor and the goal in the DEM's map coordinates (E, N; lon, lat for a
    /// geographic grid), as --anchor-map/--goal-map take them.
    #[serde(skip_serializing_if = "Option::is_none")]
    anchor_map: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    goal_map: Option<[f64; 2]>,
    region: RegionReport,
    tether_holes: HoleCounts,
    btm_vertices: usize,
    btm_triangles: usize,
    sleeves: Vec<SleeveOut>,
    search: SearchStatus,
}

/// Runs `axel sleeves`.
pub fn run(args: &SleevesArgs, out: &Output) -> anyhow::Result<()> {
    let (dem, _) = args.source.load(out)?;
    let (anchor, goal) = args.endpoints.resolve(&dem)?;
    let shown = |e| super::point_errors::shown(&dem, e);
    axel_plan::check_point_in_dem(&dem, anchor, "anchor").map_err(shown)?;
    axel_plan::check_point_in_dem(&dem, goal, "goal").map_err(shown)?;
    super::plan::check_distinct(&dem, anchor, goal)?;
    let params = PlanParams {
        max_expansions: args.max_expansions,
        ..args.tether.apply(PlanParams::default())
    };
    let progress = out.spinner("terrain planes and obstacle detection");
    let planner = Planner::new(&dem, params).context("terrain planes and obstacle detection")?;
    drop(progress);
    let set = planner
        .sleeves(anchor, goal, args.k)
        .context("sleeves and their shortest homotopic paths")?;
    if let Some(path) = &args.png_out {
        axel_plan::write_png(
            path,
            &set.btm,
            &set.sleeves,
            &set.shps,
            args.png_px_per_m,
            false,
        )
        .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.geojson_out {
        let mut gj =
            axel_plan::geojson(&set.btm, &set.sleeves, &set.shps, true, planner.map_frame())
                .context("sleeves GeoJSON")?;
        super::plan::name_crs(&mut gj, &dem);
        std::fs::write(path, gj.to_string())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let report = SleevesReport {
        anchor,
        goal,
        anchor_map: planner.map_frame().dem_to_map(anchor).ok(),
        goal_map: planner.map_frame().dem_to_map(goal).ok(),
        region: set.region,
        tether_holes: set.tether_holes,
        btm_vertices: set.btm.points().len(),
        btm_triangles: set.btm.triangles().len(),
        sleeves: set
            .sleeves
            .iter()
            .zip(&set.shps)
            .enumerate()
            .map(|(rank, (s, shp))| SleeveOut {
                rank,
                triangles: s.triangles.len(),
                shp_length_m: shp.length_m,
                distinctness_m: set.distinctness_m[rank],
                shp: shp.path.clone(),
                anchors: shp.anchors.clone(),
            })
            .collect(),
        search: set.search,
    };
    out.emit(&report, || human(&report))?;
    if report.sleeves.is_empty() {
        if report.search.capped {
            anyhow::bail!(
                "no sleeve found: the search stopped at its cap of {} expansions before finding one{} (raise --max-expansions)",
                report.search.expansions,
                if args.tether.all_classes {
                    "; --all-classes lists every homotopy class without pruning dominated ones, so its search grows fastest — without it the corridors' search finds the best sleeves first"
                } else {
                    ""
                }
            );
        }
        return Err(super::NoPlan(
            "no sleeve joins the anchor and the goal: the search space is exhausted".into(),
        )
        .into());
    }
    Ok(())
}

/// The human-readable report.
pub fn human(r: &SleevesReport) -> String {
    use std::fmt::Write;
    let h = &r.tether_holes;
    let ends = match (r.anchor_map, r.goal_map) {
        (Some([ae, an]), Some([ge, gn])) => format!(
            "anchor ({}, {}) -> goal ({}, {}) in the DEM frame; in map coordinates ({ae:.3}, {an:.3}) -> ({ge:.3}, {gn:.3})\n",
            r.anchor[0], r.anchor[1], r.goal[0], r.goal[1]
        ),
        _ => String::new(),
    };
    let mut s = ends;
    let _ = write!(
        s,
        "tether holes: {} positive obstacles, {} crater rims ({} cells), {} no-data cells; {} positive obstacles lower than the snag height (the tether rides over them)\n\
         region: traced on the grid, {} holes, {} obstacles clipped at the band's border, {} pinch cells closed, {} dropped small\nBTM: {} vertices, {} triangles\n",
        h.snagging_positive,
        h.snagging_rims,
        h.rim_cells,
        h.nodata_cells,
        h.ridden_over_positive,
        r.region.holes_kept,
        r.region.merged_into_border,
        r.region.pinch_cells_closed,
        r.region.dropped_small,
        r.btm_vertices,
        r.btm_triangles
    );
    for sl in &r.sleeves {
        let distinct = sl
            .distinctness_m
            .map_or_else(String::new, |d| format!(", {d:.1} m from the better ones"));
        let _ = writeln!(
            s,
            "sleeve {}: {} triangles, SHP {:.1} m, {} intermediate anchors{distinct}",
            sl.rank,
            sl.triangles,
            sl.shp_length_m,
            sl.anchors.len()
        );
    }
    let _ = writeln!(
        s,
        "search: {} expansions; pruned {} dominated, {} through directions the rover cannot hold, {} longer than the tether; {} near-duplicate sleeves skipped",
        r.search.expansions,
        r.search.dominated,
        r.search.filtered,
        r.search.too_long,
        r.search.near_duplicates
    );
    if r.search.capped {
        let _ = writeln!(
            s,
            "warning: the sleeve search hit its cap ({} expansions); more sleeves may exist",
            r.search.expansions
        );
    }
    s.trim_end().to_owned()
}
