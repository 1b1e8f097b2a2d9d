//! `axel replan`: the rover, at `--at` on the descent of `--plan` (a `plan.json` of
//! `axel plan`), has seen the new obstacles of `--obstacles` (GeoJSON polygons in the DEM's map
//! coordinates): a new plan that continues in the laid tether's homotopy class or retreats
//! along it (axel-plan's `Planner::replan`), written to `--out DIR` as `replan.json` (the
//! replan with its plan, the keys of `plan.json` under `plan`), `replan.geojson` and
//! `replan.html` (the plan report of the new plan, with the rover, the mode, the retreat and
//! the new obstacles drawn).
//!
//! The terrain and the options are the plan's own: a plan.json of `axel plan` records them
//! (its `provenance`: the DEM's path as given with the SHA-256 of its bytes, the window, every
//! planning option and the rover), and `replan` uses them unless an option is given on the
//! command line. A DEM that is not the plan's (another file, other bytes, another window,
//! other heights) is refused unless `--accept-other-dem`, options that differ from the plan's
//! unless `--accept-other-options`; either override is recorded in `replan.json`'s
//! provenance. A plan.json without provenance (older, or another tool's) needs the DEM named
//! (`--dem`, or the wall's options). New obstacles with a vertex off the DEM are refused,
//! naming the obstacle and the DEM's map extent. The anchor and the goal are the plan's
//! (`--anchor`/`--goal` are not read).
//!
//! Entry points: [`ReplanArgs`], [`run`]. May touch: axel-plan's `Planner` and replan, the
//! DEM loading of `axel plan`, the files named.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use axel_plan::io::ShownFrame;
use axel_plan::{
    GeoJsonObstacle, Plan, PlanError, PlanParams, Planner, Provenance, Replan, check_point_in_dem,
    obstacles_from_geojson,
};
use axel_terrain::Dem;
use clap::Args;
use serde::Serialize;

use super::output::Output;
use super::plan::{NoPlan, POINT_FRAME_HELP, PlanArgs, PlanReport, describe_infeasibility};
use super::{Given, parse_point};

/// Options of `axel replan`.
#[derive(Debug, Args)]
pub struct ReplanArgs {
    /// The plan being driven: the plan.json `axel plan` wrote.
    #[arg(long = "plan")]
    pub plan_path: PathBuf,
    /// The rover's position "X,Y" on the plan's descent (same frame as --anchor; see --help).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, required_unless_present = "at_map", long_help = format!("The rover's position \"X,Y\" on the plan's descent, {POINT_FRAME_HELP}."))]
    pub at: Option<[f64; 2]>,
    /// The rover's position in the DEM's map coordinates, "E,N" (as the new obstacles and
    /// plan.geojson are; lon,lat for a geographic grid), instead of --at.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, conflicts_with = "at")]
    pub at_map: Option<[f64; 2]>,
    /// The new obstacles: a GeoJSON file of Polygon/MultiPolygon features in the DEM's map
    /// coordinates (as obstacles.geojson and plan.geojson are written).
    #[arg(long)]
    pub obstacles: PathBuf,
    /// Replan on a DEM that is not the plan's (another file, other bytes, another window):
    /// recorded in replan.json's provenance.
    #[arg(long)]
    pub accept_other_dem: bool,
    /// Replan with planning options other than the plan's: recorded in replan.json's
    /// provenance.
    #[arg(long)]
    pub accept_other_options: bool,
    /// The terrain and planning options (default: the plan's, from its provenance).
    #[command(flatten)]
    pub planning: PlanArgs,
}

/// What `axel replan --json` prints: `axel plan --json`'s keys, then the replan's own.
#[derive(Debug, Serialize)]
struct ReplanReport<'a> {
    #[serde(flatten)]
    plan: PlanReport,
    /// "continue" or "retreat".
    mode: &'static str,
    at: [f64; 2],
    retreat_to: Option<[f64; 2]>,
    retreat_length_m: f64,
    new_obstacles: &'a [axel_plan::NewObstacle],
    btm_update: &'a axel_plan::BtmUpdate,
    replan_seconds: &'a axel_plan::ReplanTimings,
}

/// Runs `axel replan`.
pub fn run(args: &ReplanArgs, given: &Given, out: &Output) -> anyhow::Result<()> {
    let started = Instant::now();
    let text = std::fs::read_to_string(&args.plan_path)
        .with_context(|| format!("reading the plan {}", args.plan_path.display()))?;
    let plan: Plan = serde_json::from_str(&text).with_context(|| {
        format!(
            "{} is not a plan.json of `axel plan`",
            args.plan_path.display()
        )
    })?;
    let recorded = Provenance::of_plan_json(&text)
        .with_context(|| format!("the provenance of {}", args.plan_path.display()))?;
    let gj = std::fs::read_to_string(&args.obstacles)
        .with_context(|| format!("reading the new obstacles {}", args.obstacles.display()))?;
    let p = &args.planning;
    if p.endpoints.anchor_map.is_some() || p.endpoints.goal_map.is_some() {
        anyhow::bail!(
            "--anchor-map/--goal-map do not apply to axel replan: the anchor and the goal are the plan's"
        );
    }
    let mut overrides = Vec::new();
    #[allow(
        clippy::single_match_else,
        reason = "the two cases are of one weight: a plan with provenance and one without"
    )]
    let (source, params) = match &recorded {
        Some(rec) => {
            let source = p.source.over_recorded(&rec.dem, given);
            let params = p.params_over(&rec.params, given)?;
            if let Some(key) = params_difference(&rec.params, &params)? {
                let what = format!(
                    "the planning options differ from the plan's (first: {key}; the plan's are in its provenance)"
                );
                if !args.accept_other_options {
                    anyhow::bail!(
                        "{what}: drop the option to replan with the plan's, or give --accept-other-options"
                    );
                }
                overrides.push(format!("--accept-other-options: {what}"));
            }
            (source, params)
        }
        None => {
            let wall_given = ["seed", "width_m", "length_m", "cell_m"]
                .iter()
                .any(|id| given.has(id));
            if p.source.dem.is_none() && !wall_given {
                anyhow::bail!(
                    "{} records no provenance (no DEM, no options: written by an older axel or another tool): name the DEM it was made on (--dem, or the synthetic wall's --seed/--width-m/--length-m/--cell-m) and its options",
                    args.plan_path.display()
                );
            }
            overrides.push(
                "the plan records no provenance: the command line's DEM and options were used"
                    .to_owned(),
            );
            (p.source.clone(), p.params()?)
        }
    };
    params.validate().context("checking the plan parameters")?;
    let (dem, source_name) = source.load(out).with_context(|| {
        format!(
            "loading the DEM to replan {} on (the one it records, or as given)",
            args.plan_path.display()
        )
    })?;
    let dem_prov = source.provenance(&dem)?;
    if let Some(rec) = &recorded
        && let Some(why) = rec.dem.difference(&dem_prov)
    {
        let what = format!("this is not the DEM the plan was made on: {why}");
        if !args.accept_other_dem {
            anyhow::bail!("{what} (give --accept-other-dem to replan on it all the same)");
        }
        overrides.push(format!("--accept-other-dem: {what}"));
    }
    let mut provenance = Provenance::new("axel replan", dem_prov, &params);
    provenance.overrides = overrides;
    let new_obstacles = obstacles_from_geojson(&gj, dem.map_frame())
        .with_context(|| format!("reading the new obstacles {}", args.obstacles.display()))?;
    check_obstacles_on_dem(&dem, &new_obstacles)
        .with_context(|| format!("in the new obstacles {}", args.obstacles.display()))?;
    check_point_in_dem(&dem, plan.anchor, "the plan's anchor")
        .map_err(|e| super::point_errors::shown(&dem, e))
        .context("was the plan made on this DEM?")?;
    let at_in_dem = match (args.at, args.at_map) {
        (_, Some(m)) => dem
            .map_to_dem(m)
            .with_context(|| format!("converting --at-map {},{} to the DEM frame", m[0], m[1]))?,
        (Some(at), None) => at,
        (None, None) => anyhow::bail!("give the rover's position: --at X,Y or --at-map E,N"),
    };
    check_point_in_dem(
        &dem,
        at_in_dem,
        if args.at_map.is_some() {
            "rover (--at-map)"
        } else {
            "rover (--at)"
        },
    )
    .map_err(|e| super::point_errors::shown(&dem, e))?;
    let source = source_name;
    let progress = out.spinner("terrain planes and obstacle detection");
    let t_setup = Instant::now();
    let planner = Planner::new(&dem, params).context("terrain planes and obstacle detection")?;
    let setup_s = t_setup.elapsed().as_secs_f64();
    drop(progress);
    let spinner = out.spinner("replanning");
    let rings: Vec<Vec<[f64; 2]>> = new_obstacles.into_iter().map(|o| o.ring_in_dem).collect();
    let result = planner.replan(&plan, at_in_dem, &rings);
    drop(spinner);
    let replan = match result {
        Ok(r) => r,
        Err(PlanError::Infeasible(why)) => {
            let shown = ShownFrame::of(planner.terrain().dem());
            let summary = shown.infeasibility_summary(&why);
            let value = serde_json::json!({
                "feasible": false,
                "source": source,
                "at": at_in_dem,
                "reason": summary,
                "rejected": why.verdicts,
            });
            out.emit(&value, || describe_infeasibility(&why, &shown))?;
            return Err(NoPlan(summary).into());
        }
        Err(e) => {
            return Err(super::point_errors::shown(&dem, e).context("replanning"));
        }
    };
    let mut files = Vec::new();
    if let Some(dir) = p.out_dir(out) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the output directory {}", dir.display()))?;
        let json_path = dir.join("replan.json");
        let value =
            provenance.attach(serde_json::to_value(&replan).context("serialising the replan")?)?;
        let text = serde_json::to_string(&value).context("serialising the replan")?;
        std::fs::write(&json_path, text)
            .with_context(|| format!("writing {}", json_path.display()))?;
        let gj_path = dir.join("replan.geojson");
        let mut gj =
            axel_plan::plan_geojson(&replan.plan, planner.map_frame()).context("plan GeoJSON")?;
        super::plan::name_crs(&mut gj, &dem);
        std::fs::write(&gj_path, gj.to_string())
            .with_context(|| format!("writing {}", gj_path.display()))?;
        let html_path = dir.join("replan.html");
        let html = axel_plan::plan_html(&axel_plan::ReportInput {
            plan: Some(&replan.plan),
            infeasibility: None,
            terrain: Some((planner.terrain(), planner.obstacles())),
            tether_holes: Some(planner.tether_holes()),
            source: &source,
            meta: serde_json::json!({
                "replan": {"plan": args.plan_path.display().to_string(), "at": at_in_dem,
                           "obstacles": args.obstacles.display().to_string(),
                           "mode": replan.mode.as_str()},
                "options": planner.params(),
                "provenance": provenance,
            }),
            replan: Some(&replan),
            mission: None,
        })
        .context("building replan.html")?;
        std::fs::write(&html_path, html)
            .with_context(|| format!("writing {}", html_path.display()))?;
        files = vec![
            json_path.display().to_string(),
            gj_path.display().to_string(),
            html_path.display().to_string(),
        ];
    }
    let map = planner.obstacles();
    let mut report = PlanReport {
        feasible: true,
        obstacles: map.len() + replan.new_obstacles.len(),
        seconds: started.elapsed().as_secs_f64(),
        stage_seconds: serde_json::json!({ "setup_s": setup_s, "replan": replan.timings }),
        files,
        ..PlanReport::empty(&planner, source, replan.plan.anchor, replan.plan.goal)
    };
    report.fill_from(&replan.plan)?;
    let full = ReplanReport {
        plan: report,
        mode: replan.mode.as_str(),
        at: replan.at,
        retreat_to: replan.retreat_to,
        retreat_length_m: replan.retreat_length_m,
        new_obstacles: &replan.new_obstacles,
        btm_update: &replan.btm_update,
        replan_seconds: &replan.timings,
    };
    let frame = planner.map_frame();
    let shown = ShownFrame::of(planner.terrain().dem());
    out.emit(&full, || {
        human(&replan, &full.plan, &|p| match shown.map() {
            // A georeferenced DEM: as the person typed the point (--at-map), the DEM frame after.
            Some(_) => format!(
                "{} [DEM frame ({:.1}, {:.1})]",
                shown.point_dm(p),
                p[0],
                p[1]
            ),
            // The DEM frame first; the map frame the synthetic wall's GeoJSON is written in.
            None => match frame.dem_to_map(p) {
                Ok([e, n]) => format!("({:.1}, {:.1}) [map ({e:.3}, {n:.3})]", p[0], p[1]),
                Err(_) => format!("({:.1}, {:.1})", p[0], p[1]),
            },
        })
    })
}

/// The first key (in the JSON of the parameters, nested keys joined by '.') in which `b`
/// differs from `a`, or `None`.
fn params_difference(a: &PlanParams, b: &PlanParams) -> anyhow::Result<Option<String>> {
    fn first(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Option<String> {
        match (a, b) {
            (serde_json::Value::Object(x), serde_json::Value::Object(y)) => x
                .keys()
                .chain(y.keys())
                .find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => first(u, v, &format!("{at}{k}.")),
                    _ => Some(format!("{at}{k}")),
                }),
            _ if a == b => None,
            _ => Some(format!(
                "{} = {b} (the plan's: {a})",
                at.trim_end_matches('.')
            )),
        }
    }
    Ok(first(
        &serde_json::to_value(a)?,
        &serde_json::to_value(b)?,
        "",
    ))
}

/// Refuses a new obstacle with a vertex off the DEM's grid (a ring in the wrong CRS, or with
/// the northing's sign flipped, would otherwise block no cell and pass unseen).
fn check_obstacles_on_dem(dem: &Dem, obstacles: &[GeoJsonObstacle]) -> anyhow::Result<()> {
    let (o, c) = (dem.origin_m(), [dem.cell_x_m(), dem.cell_y_m()]);
    let lo = [o[0] - 0.5 * c[0], o[1] - 0.5 * c[1]];
    let hi = [
        o[0] + (dem.width() as f64 - 0.5) * c[0],
        o[1] + (dem.height() as f64 - 0.5) * c[1],
    ];
    for (i, ob) in obstacles.iter().enumerate() {
        if let Some(p) = ob
            .ring_in_dem
            .iter()
            .find(|p| !(p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1]))
        {
            let corners = [
                [lo[0], lo[1]],
                [hi[0], lo[1]],
                [hi[0], hi[1]],
                [lo[0], hi[1]],
            ]
            .map(|q| dem.dem_to_map(q).unwrap_or([f64::NAN; 2]));
            let (e0, e1) = corners
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[0]), b.max(q[0]))
                });
            let (n0, n1) = corners
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[1]), b.max(q[1]))
                });
            let m = dem.dem_to_map(*p).unwrap_or([f64::NAN; 2]);
            anyhow::bail!(
                "new obstacle {} (feature {i}{}) has a vertex off the DEM: map ({:.1}, {:.1}), DEM frame ({:.1}, {:.1}); the DEM spans map x {e0:.1} .. {e1:.1}, y {n0:.1} .. {n1:.1} (DEM frame x {:.1} .. {:.1}, y {:.1} .. {:.1}) — is the ring in the DEM's map coordinates (northing, not -y)?",
                i + 1,
                ob.id.map_or_else(String::new, |id| format!(", id {id}")),
                m[0],
                m[1],
                p[0],
                p[1],
                lo[0],
                hi[0],
                lo[1],
                hi[1]
            );
        }
    }
    Ok(())
}

/// The human summary of a replan; `both` writes a DEM-frame point in the frames a person
/// reads it in.
fn human(r: &Replan, report: &PlanReport, both: &dyn Fn([f64; 2]) -> String) -> String {
    let mut s = String::new();
    let _ = match r.retreat_to {
        None => writeln!(
            s,
            "continue from {}: the laid tether's class admits a plan",
            both(r.at)
        ),
        Some(to) => writeln!(
            s,
            "retreat from {} along the laid tether to {} ({:.1} m), then another corridor",
            both(r.at),
            both(to),
            r.retreat_length_m
        ),
    };
    for o in &r.new_obstacles {
        let _ = writeln!(
            s,
            "  new obstacle {}: {} vertices, {} cells blocked",
            o.obstacle_id,
            o.ring.len(),
            o.blocked_cells
        );
    }
    let u = &r.btm_update;
    let _ = if u.local {
        writeln!(
            s,
            "BTM updated locally: {} triangles removed, {} made, {} flips ({} in all)",
            u.insertion.triangles_removed,
            u.insertion.triangles_added,
            u.insertion.flips,
            u.triangles
        )
    } else {
        writeln!(
            s,
            "BTM rebuilt ({}): {} triangles",
            u.rebuilt_because.as_deref().unwrap_or("-"),
            u.triangles
        )
    };
    let p = &r.plan;
    let _ = writeln!(
        s,
        "sleeve {} ({} considered): descent {:.1} m, ascent {:.1} m, {} intermediate anchor(s), max tension {:.1} N",
        p.sleeve_rank,
        p.sleeves_considered,
        p.descent_length_m,
        p.ascent_length_m,
        p.intermediate_anchors.len(),
        p.max_tension_n
    );
    let _ = write!(
        s,
        "files: {}\nreplan took {:.3} s (of {:.2} s)",
        report.files.join(", "),
        r.timings.total_s,
        report.seconds
    );
    s
}
