//! `axel plan`: a round trip from the anchor to the goal (Definition 4.5, Fig. 4.8) on a DEM or
//! the embedded synthetic wall, written to `--out DIR` as `plan.json`, `plan.geojson`,
//! `obstacles.geojson`, `plan.png`/`plan.svg`, `profile.png`/`profile.svg` and the report
//! `plan.html` (also for an infeasible case). The main job runs it on the §4.7 case.
//! `plan.json` and `infeasible.json` carry the run's provenance (axel-plan's `Provenance`:
//! the DEM with its SHA-256, every option, the rover and its gravity, the program's version)
//! under `"provenance"`; a new run removes what it supersedes (an old plan beside a new
//! infeasible verdict, an old verdict beside a new plan).
//!
//! Entry points: [`PlanArgs`], [`run`], [`NoPlan`] (the error that maps to exit code 3).
//! The arguments the planning commands share are in `args`, the report and its summary in
//! `report`; here the run itself.
//!
//! May touch: axel-plan's `Planner` and outputs, axel-terrain (the obstacles' GeoJSON), the
//! files in `--out`.

mod args;
mod report;

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use axel_plan::io::ShownFrame;
use axel_plan::{
    Infeasibility, Plan, PlanError, PlanFigureBase, Planner, Provenance, Stage, check_point_in_dem,
};
use axel_terrain::Dem;
use serde::Serialize;

pub use args::{DemSource, Endpoints, POINT_FRAME_HELP, PlanArgs, TetherArgs};
pub use report::{NoPlan, PlanReport, describe_infeasibility, human};

use super::output::Output;

/// The pictures and the report a feasible run writes beside `plan.json` (the first four are
/// also removed beside a new infeasible verdict; `plan.html` is rewritten for it).
const FIGURES: [&str; 5] = [
    "plan.png",
    "plan.svg",
    "profile.png",
    "profile.svg",
    "plan.html",
];

/// The result of one planning run, for `axel plan` and the main job.
pub struct PlanRun {
    pub report: PlanReport,
    pub plan: Option<Plan>,
    pub infeasibility: Option<Infeasibility>,
}

/// Loads the DEM, then [`plan_on`].
pub fn plan_run(args: &PlanArgs, out: &Output) -> anyhow::Result<PlanRun> {
    let started = Instant::now();
    let (dem, source) = args.source.load(out)?;
    let load_s = started.elapsed().as_secs_f64();
    let mut run = plan_on(&dem, None, source, args, out, started)?;
    run.report.stage_seconds["load_s"] = serde_json::json!(load_s);
    Ok(run)
}

/// Checks the endpoints, builds the planner on `dem` (on its row planes `model` when the caller
/// built them with the plan's plane parameters), plans and writes the files.
pub fn plan_on(
    dem: &Dem,
    model: Option<&axel_terrain::TerrainModel>,
    source: String,
    args: &PlanArgs,
    out: &Output,
    started: Instant,
) -> anyhow::Result<PlanRun> {
    let params = args.params()?;
    let (anchor, goal) = args.endpoints.resolve(dem)?;
    // Cheap checks before any detection runs.
    params.validate().context("checking the plan parameters")?;
    let shown = |e| super::point_errors::shown(dem, e);
    check_point_in_dem(dem, anchor, "anchor").map_err(shown)?;
    check_point_in_dem(dem, goal, "goal").map_err(shown)?;
    check_distinct(dem, anchor, goal)?;
    let progress = out.spinner("terrain planes and obstacle detection");
    let t_setup = Instant::now();
    // The DEM's provenance (a SHA-256 of its file and of its heights: serial work) is taken
    // while the planner builds.
    let (dem_provenance, planner) = rayon::join(
        || args.source.provenance(dem),
        || match model {
            Some(model) => Planner::new_on_model(dem, model, params, None),
            None => Planner::new(dem, params),
        },
    );
    let planner = planner.context("terrain planes and obstacle detection")?;
    let provenance = Provenance::new("axel plan", dem_provenance?, planner.params());
    let setup_s = t_setup.elapsed().as_secs_f64();
    drop(progress);
    let dir = args.out_dir(out);
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the output directory {}", dir.display()))?;
    }
    let map = planner.obstacles();
    // obstacles.geojson needs nothing of the plan.
    let write_obstacles = || -> anyhow::Result<Option<(String, f64)>> {
        let Some(dir) = dir else { return Ok(None) };
        let t = Instant::now();
        let obstacles_path = dir.join("obstacles.geojson");
        let rows = (!args.all_obstacles).then(|| planner.band_rows(anchor, goal));
        write_obstacles_geojson(
            map,
            args.tether.outline_tolerance_m,
            rows,
            dem,
            &obstacles_path,
        )?;
        Ok(Some((
            obstacles_path.display().to_string(),
            t.elapsed().as_secs_f64(),
        )))
    };
    // What the files need of the planner but not of the plan (obstacles.geojson; the map's
    // hillshade, obstacles and tether holes) is made while the plan is planned, on the core
    // that planning's serial stretches leave idle.
    let (mut obstacles_written, mut figure_base) = (Ok(None), None);
    let mut spinner = Some(out.spinner("region and BTM"));
    let result = rayon::in_place_scope(|s| {
        if dir.is_some() {
            s.spawn(|_| obstacles_written = write_obstacles());
            // An error here (a bad --png-px-per-m) is made again and reported by the
            // pictures' writer, which rebuilds a missing base.
            s.spawn(|_| {
                figure_base = PlanFigureBase::new(&planner, anchor, goal, args.png_px_per_m).ok();
            });
        }
        planner.plan_with_progress(anchor, goal, &mut |stage| {
            let msg = match stage {
                Stage::Region => "region and BTM".to_owned(),
                Stage::Sleeve { rank } => {
                    format!("sleeve {rank}: reachable sets and passability")
                }
                Stage::Paths => "descent and ascent paths".to_owned(),
            };
            spinner = Some(out.spinner(&msg));
        })
    });
    drop(spinner);
    let rest = plan_outputs(
        dem,
        &planner,
        result,
        args,
        dir,
        &provenance,
        source,
        (anchor, goal),
        figure_base,
    );
    let (mut report, outcome, mut files, mut outputs) = rest?;
    if let Some((path, seconds)) = obstacles_written? {
        files.insert(0, path);
        outputs.insert("obstacles.geojson".to_owned(), serde_json::json!(seconds));
    }
    report.files = files;
    if !outputs.is_empty() {
        report.stage_seconds["outputs"] = serde_json::Value::Object(outputs);
    }
    report.stage_seconds["setup_s"] = serde_json::json!(setup_s);
    report.stage_seconds["setup"] = serde_json::json!(planner.build_timings());
    report.seconds = started.elapsed().as_secs_f64();
    Ok(PlanRun {
        report,
        plan: outcome.0,
        infeasibility: outcome.1,
    })
}

/// What [`plan_outputs`] gives back: the report, the plan or the infeasibility, the files
/// written and each one's seconds.
type Outputs = (
    PlanReport,
    (Option<Plan>, Option<Infeasibility>),
    Vec<String>,
    serde_json::Map<String, serde_json::Value>,
);

/// The report of `result` and its files in `dir` (all but `obstacles.geojson`): plan.json,
/// plan.geojson and the pictures, or infeasible.json and the report; removes what they
/// supersede.
#[allow(clippy::too_many_arguments)]
fn plan_outputs(
    dem: &Dem,
    planner: &Planner,
    result: Result<Plan, PlanError>,
    args: &PlanArgs,
    dir: Option<&Path>,
    provenance: &Provenance,
    source: String,
    (anchor, goal): ([f64; 2], [f64; 2]),
    figure_base: Option<PlanFigureBase>,
) -> anyhow::Result<Outputs> {
    let mut files = Vec::new();
    let mut outputs = serde_json::Map::new();
    let mut clock = Instant::now();
    let mut lap = |outputs: &mut serde_json::Map<String, serde_json::Value>, name: &str| {
        outputs.insert(
            name.to_owned(),
            serde_json::json!(clock.elapsed().as_secs_f64()),
        );
        clock = Instant::now();
    };
    let mut report = PlanReport::empty(planner, source, anchor, goal);
    let outcome = match result {
        Ok(plan) => {
            report.fill_from(&plan)?;
            report.stage_seconds = serde_json::json!({ "plan": plan.timings });
            if let Some(dir) = dir {
                // An older run's verdict is superseded by this plan.
                remove_stale(dir, &["infeasible.json"])?;
                let json_path = dir.join("plan.json");
                let gj_path = dir.join("plan.geojson");
                for p in [&json_path, &gj_path] {
                    files.push(p.display().to_string());
                }
                files.extend(FIGURES.iter().map(|n| dir.join(n).display().to_string()));
                report.files.clone_from(&files);
                let meta = report_meta(planner, &report);
                // plan.json and plan.geojson are written beside the pictures.
                let write_data = || -> anyhow::Result<[(&str, f64); 2]> {
                    let t = Instant::now();
                    let value = provenance.attach(serde_json::to_value(&plan)?)?;
                    write_json(&json_path, &value)?;
                    let json_s = t.elapsed().as_secs_f64();
                    let t = Instant::now();
                    let mut gj = axel_plan::plan_geojson(&plan, planner.map_frame())
                        .context("plan GeoJSON")?;
                    name_crs(&mut gj, dem);
                    std::fs::write(&gj_path, gj.to_string())
                        .with_context(|| format!("writing {}", gj_path.display()))?;
                    Ok([
                        ("plan.json", json_s),
                        ("plan.geojson", t.elapsed().as_secs_f64()),
                    ])
                };
                let write_figures = || {
                    let t = Instant::now();
                    let written = axel_plan::write_plan_figures(
                        dir,
                        planner,
                        &plan,
                        &report.source,
                        args.png_px_per_m,
                        Some(meta),
                        figure_base,
                    );
                    (written, t.elapsed().as_secs_f64())
                };
                let (data, (figures, figures_s)) = rayon::join(write_data, write_figures);
                for (name, seconds) in data? {
                    outputs.insert(name.to_owned(), serde_json::json!(seconds));
                }
                let figures = figures.with_context(|| {
                    format!("writing the plan's pictures into {}", dir.display())
                })?;
                report.stage_seconds["figures_s"] = serde_json::json!(figures_s);
                for (name, seconds) in figures.seconds {
                    outputs.insert(name, serde_json::json!(seconds));
                }
            }
            (Some(plan), None)
        }
        Err(PlanError::Infeasible(why)) => {
            if let Some(dir) = dir {
                // Never leave an older run's plan beside an infeasible answer.
                remove_stale(dir, &["plan.json", "plan.geojson"])?;
                remove_stale(dir, &FIGURES[..4])?;
                let path = dir.join("infeasible.json");
                write_json(&path, &provenance.attach(serde_json::to_value(&why)?)?)?;
                files.push(path.display().to_string());
            }
            report.sleeves_considered = why.sleeves_considered;
            // In the DEM's shown frame: the points as the person typed them.
            let summary = ShownFrame::of(dem).infeasibility_summary(&why);
            report.reason = Some(match goal_above_anchor(dem, anchor, goal) {
                Some(note) => format!("{note}; {summary}"),
                None => summary,
            });
            report.rejected = serde_json::to_value(&why.verdicts)?;
            report.stage_seconds = serde_json::json!({});
            if let Some(dir) = dir {
                let html_path = dir.join("plan.html");
                files.push(html_path.display().to_string());
                report.files.clone_from(&files);
                write_report(&html_path, planner, None, Some(&why), &report)?;
                lap(&mut outputs, "plan.html");
            }
            (None, Some(*why))
        }
        Err(e) => {
            return Err(super::point_errors::shown(planner.terrain().dem(), e).context("planning"));
        }
    };
    Ok((report, outcome, files, outputs))
}

/// Writes `plan.html` (axel-plan's report) for a plan or an infeasible case, with the run's
/// report and the planner's parameters as its options and provenance.
pub fn write_report(
    path: &Path,
    planner: &Planner,
    plan: Option<&Plan>,
    infeasibility: Option<&Infeasibility>,
    report: &PlanReport,
) -> anyhow::Result<()> {
    let meta = report_meta(planner, report);
    let html = axel_plan::plan_html(&axel_plan::ReportInput {
        plan,
        infeasibility,
        terrain: Some((planner.terrain(), planner.obstacles())),
        tether_holes: Some(planner.tether_holes()),
        source: &report.source,
        meta,
        replan: None,
        mission: None,
    })
    .context("building plan.html")?;
    std::fs::write(path, html).with_context(|| format!("writing {}", path.display()))
}

/// What the report shows as its options and provenance: the run's report and the planner's
/// parameters.
fn report_meta(planner: &Planner, report: &PlanReport) -> serde_json::Value {
    serde_json::json!({
        "run": report,
        "options": planner.params(),
    })
}

/// Refuses an anchor and a goal in the same DEM cell (there is nothing to plan: the "plan"
/// would be a descent of zero metres).
pub fn check_distinct(dem: &Dem, anchor: [f64; 2], goal: [f64; 2]) -> anyhow::Result<()> {
    let (a, g) = (dem.cell_of(anchor), dem.cell_of(goal));
    if a[0].round() == g[0].round() && a[1].round() == g[1].round() {
        anyhow::bail!(
            "the anchor ({}, {}) and the goal ({}, {}) lie in the same DEM cell: give a goal away from the anchor",
            anchor[0],
            anchor[1],
            goal[0],
            goal[1]
        );
    }
    Ok(())
}

/// The height of the DEM cell holding `p`, when it has one.
fn height_at(dem: &Dem, p: [f64; 2]) -> Option<f64> {
    let c = dem.cell_of(p);
    let (col, row) = (c[0].round(), c[1].round());
    if col < 0.0 || row < 0.0 {
        return None;
    }
    dem.get(col as usize, row as usize)
}

/// "the goal lies above the anchor (…)" when it does: the first thing to say of an
/// infeasible case with the two swapped (a rappelling rover hangs below its anchor).
pub fn goal_above_anchor(dem: &Dem, anchor: [f64; 2], goal: [f64; 2]) -> Option<String> {
    let (za, zg) = (height_at(dem, anchor)?, height_at(dem, goal)?);
    (zg > za).then(|| {
        format!(
            "the goal lies above the anchor (goal height {zg:.1} m, anchor {za:.1} m: the rover rappels down from the anchor; were --anchor and --goal swapped?)"
        )
    })
}

/// Names the CRS of a GeoJSON written in `dem`'s map coordinates with the `crs` member
/// (GeoJSON 2008, which GDAL and QGIS read; RFC 7946 dropped it and assumes WGS 84, which
/// these coordinates are not): `urn:ogc:def:crs:EPSG::NNNN` where the DEM's file named its
/// EPSG code, OGC CRS84 for longitude/latitude. Chosen over a sidecar `.prj`, which GDAL's
/// GeoJSON driver does not read. A CRS the file does not name is left unnamed (as before).
pub fn name_crs(gj: &mut serde_json::Value, dem: &Dem) {
    let name = match (dem.crs_epsg(), dem.map_frame()) {
        (Some(code), _) => format!("urn:ogc:def:crs:EPSG::{code}"),
        (None, axel_terrain::MapFrame::Geographic(_)) => "urn:ogc:def:crs:OGC:1.3:CRS84".to_owned(),
        (None, _) => return,
    };
    if let Some(obj) = gj.as_object_mut() {
        obj.insert(
            "crs".to_owned(),
            serde_json::json!({"type": "name", "properties": {"name": name}}),
        );
    }
}

/// Writes the obstacles of `map` (those reaching into `rows` when given) as GeoJSON in
/// `dem`'s map coordinates with its CRS named (see [`name_crs`]), naming the file on error.
pub fn write_obstacles_geojson(
    map: &axel_terrain::ObstacleMap,
    tolerance_m: f64,
    rows: Option<(usize, usize)>,
    dem: &Dem,
    path: &Path,
) -> anyhow::Result<()> {
    let mut gj = axel_terrain::obstacles_geojson_in_rows(map, tolerance_m, rows)
        .with_context(|| format!("writing {}", path.display()))?;
    name_crs(&mut gj, dem);
    let file =
        std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
    let mut w = std::io::BufWriter::new(file);
    serde_json::to_writer(&mut w, &gj).with_context(|| format!("writing {}", path.display()))?;
    std::io::Write::flush(&mut w).with_context(|| format!("writing {}", path.display()))
}

/// Removes the files `names` in `dir` that an older run left and this one supersedes.
fn remove_stale(dir: &Path, names: &[&str]) -> anyhow::Result<()> {
    for name in names {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p)
                .with_context(|| format!("removing the stale {}", p.display()))?;
        }
    }
    Ok(())
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string(value).context("serialising JSON")?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Runs `axel plan`.
pub fn run(args: &PlanArgs, out: &Output) -> anyhow::Result<()> {
    let run = plan_run(args, out)?;
    out.emit(&run.report, || human(&run))?;
    finish(&run)
}

/// `Ok` for a plan, [`NoPlan`] (exit code 3) for an infeasible case.
pub fn finish(run: &PlanRun) -> anyhow::Result<()> {
    match &run.plan {
        Some(_) => Ok(()),
        None => Err(NoPlan(
            run.report
                .reason
                .clone()
                .unwrap_or_else(|| "no feasible plan".into()),
        )
        .into()),
    }
}
