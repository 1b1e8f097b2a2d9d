//! `axel mission`: one rappel from `--anchor` visiting the targets of `--goals` (or
//! `--goals-map`) and back (axel-plan's `Planner::mission`): the order chosen (`--order best`,
//! exact up to 8 targets) or given, each leg continuing the laid tether or retreating along it;
//! every tour re-checked (`check_mission`) before it is written to `--out DIR` (default
//! `./axel-out`; under `--json` without `--out`, no files) as `mission.json`, `mission.geojson`
//! (map coordinates, each leg a feature), `mission.png`, `mission.svg` and `mission.html` (the
//! plan report's viewer: each leg its own layer, the targets, the tour's figures).
//!
//! `mission.json` carries the run's provenance under `"provenance"` as `plan.json` does (the
//! DEM's path, size and SHA-256, the window, every option, the rover and its gravity, the
//! version), which `axel hw sim --mission` reads for the rover.
//!
//! Exit codes: 0 every target visited, 4 some (the rest explained), 3 none, 1 an error, 2 bad
//! arguments. The planning options are `axel plan`'s (`--goal`/`--goal-map` are not read).
//!
//! Entry points: [`MissionArgs`], [`run`], [`SomeTargets`] (the error that maps to exit code 4).
//! May touch: axel-plan's `Planner`, missions and their outputs, the DEM loading of `axel
//! plan`, the files named.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use axel_plan::io::ShownFrame;
use axel_plan::mission::Retreat;
use axel_plan::{
    Mission, MissionCost, MissionOrder, MissionParams, Planner, Provenance, check_mission,
};
use axel_terrain::Dem;
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::output::Output;
use super::parse_point;
use super::plan::{NoPlan, PlanArgs};

/// Some targets visited, not all: the reasons were printed; `axel` exits with code 4.
#[derive(Debug)]
pub struct SomeTargets(pub String);

impl std::fmt::Display for SomeTargets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SomeTargets {}

/// The targets on the command line: points "X,Y;X,Y;…" or a GeoJSON file of Point /
/// MultiPoint features (always in the DEM's map coordinates).
#[derive(Debug, Clone)]
pub enum GoalsArg {
    /// Points as given.
    Points(Vec<[f64; 2]>),
    /// A GeoJSON file.
    File(PathBuf),
}

/// Parses `--goals`: a `.geojson`/`.json` path, or "X,Y;X,Y;…".
pub(super) fn parse_goals(s: &str) -> Result<GoalsArg, String> {
    let ext = std::path::Path::new(s)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if matches!(ext.as_deref(), Some("geojson" | "json")) {
        return Ok(GoalsArg::File(PathBuf::from(s)));
    }
    let pts = s
        .split(';')
        .filter(|p| !p.trim().is_empty())
        .map(parse_point)
        .collect::<Result<Vec<_>, _>>()?;
    if pts.is_empty() {
        return Err(format!(
            "no target in {s:?}: expected X,Y;X,Y;… or a .geojson file"
        ));
    }
    Ok(GoalsArg::Points(pts))
}

/// The order on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OrderArg {
    /// The cheapest order (exact up to --max-exact targets, greedy beyond).
    Best,
    /// The order given.
    Given,
}

/// The cost on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MissionCostArg {
    /// Length driven.
    Length,
    /// Time: driving at --speed-m-s plus --dwell-s per target.
    Time,
}

/// Options of `axel mission`.
#[derive(Debug, Args)]
pub struct MissionArgs {
    /// The targets: "X,Y;X,Y;…" in the DEM frame (as --anchor), or a GeoJSON file of Point /
    /// MultiPoint features in the DEM's map coordinates.
    #[arg(long, value_parser = parse_goals, allow_hyphen_values = true, required_unless_present = "goals_map", conflicts_with = "goals_map")]
    pub goals: Option<GoalsArg>,
    /// The targets in the DEM's map coordinates, "E,N;E,N;…" (or a GeoJSON file).
    #[arg(long, value_parser = parse_goals, allow_hyphen_values = true)]
    pub goals_map: Option<GoalsArg>,
    /// How the visiting order is chosen.
    #[arg(long, value_enum, default_value_t = OrderArg::Best)]
    pub order: OrderArg,
    /// What the order minimises (both are reported).
    #[arg(long = "mission-cost", value_enum, default_value_t = MissionCostArg::Length)]
    pub mission_cost: MissionCostArg,
    /// Time spent at each target, seconds.
    #[arg(long, default_value_t = 600.0)]
    pub dwell_s: f64,
    /// The rover's driving speed, m/s.
    #[arg(long, default_value_t = 0.1)]
    pub speed_m_s: f64,
    /// Every leg continues the laid tether (no retreat along it).
    #[arg(long, conflicts_with = "retreat_always")]
    pub no_retreat: bool,
    /// Try a retreat along the laid tether beside every continuing leg (default: only when no
    /// continuing sleeve passes, as a replan does); more tether states, slower.
    #[arg(long)]
    pub retreat_always: bool,
    /// Up to this many targets the order is exact (at most 16).
    #[arg(long, default_value_t = 8)]
    pub max_exact: usize,
    /// Pixels of the longer side of mission.png's plot (mission.svg beside it).
    #[arg(long, default_value_t = 1600)]
    pub png_px: usize,
    /// The terrain and planning options (those of `axel plan`; --goal is not read).
    #[command(flatten)]
    pub planning: PlanArgs,
}

impl MissionArgs {
    /// The planning and the mission parameters, checked, before any terrain is read;
    /// `command` (`mission`, `campaign`) names the command that refuses `--goal-map`.
    pub(super) fn checked_params(
        &self,
        command: &str,
    ) -> anyhow::Result<(axel_plan::PlanParams, MissionParams)> {
        if self.planning.endpoints.goal_map.is_some() {
            anyhow::bail!(
                "--goal-map does not apply to axel {command}: give the targets with --goals-map"
            );
        }
        let params = self.planning.params()?;
        params.validate().context("checking the plan parameters")?;
        let mission_params = self.params();
        mission_params
            .validate()
            .context("checking the mission parameters")?;
        Ok((params, mission_params))
    }

    /// The mission's parameters.
    pub(super) fn params(&self) -> MissionParams {
        MissionParams {
            order: match self.order {
                OrderArg::Best => MissionOrder::Best,
                OrderArg::Given => MissionOrder::Given,
            },
            cost: match self.mission_cost {
                MissionCostArg::Length => MissionCost::Length,
                MissionCostArg::Time => MissionCost::Time,
            },
            speed_m_s: self.speed_m_s,
            dwell_s: self.dwell_s,
            retreat: if self.no_retreat {
                Retreat::Never
            } else if self.retreat_always {
                Retreat::Always
            } else {
                Retreat::WhenStuck
            },
            max_exact: self.max_exact,
        }
    }

    /// The targets in the DEM frame of `dem`, with their names (one per target, "" for one
    /// without: a GeoJSON feature's `name`, else its `id`; none for points typed).
    pub(super) fn targets(&self, dem: &Dem) -> anyhow::Result<(Vec<[f64; 2]>, Vec<String>)> {
        let (arg, map) = match (&self.goals, &self.goals_map) {
            (Some(g), _) => (g, false),
            (None, Some(g)) => (g, true),
            (None, None) => anyhow::bail!("--goals or --goals-map is required"),
        };
        let to_dem = |m: [f64; 2], what: &str| {
            dem.map_to_dem(m)
                .with_context(|| format!("converting {what} {},{} to the DEM frame", m[0], m[1]))
        };
        let unnamed = |n: usize| vec![String::new(); n];
        match arg {
            GoalsArg::Points(p) if !map => Ok((p.clone(), unnamed(p.len()))),
            GoalsArg::Points(p) => {
                let pts = p.iter().map(|&m| to_dem(m, "--goals-map"));
                Ok((pts.collect::<anyhow::Result<_>>()?, unnamed(p.len())))
            }
            GoalsArg::File(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading the targets {}", path.display()))?;
                let named = geojson_points(&text)
                    .with_context(|| format!("reading the targets {}", path.display()))?;
                let (pts, names): (Vec<_>, Vec<_>) = named.into_iter().unzip();
                let pts = pts.into_iter().map(|m| to_dem(m, "a target"));
                Ok((pts.collect::<anyhow::Result<_>>()?, names))
            }
        }
    }
}

/// A GeoJSON position as two finite numbers.
fn pos(p: &serde_json::Value) -> anyhow::Result<[f64; 2]> {
    let a = p.as_array().context("a position is not an array")?;
    let x = a.first().and_then(serde_json::Value::as_f64);
    let y = a.get(1).and_then(serde_json::Value::as_f64);
    match (x, y) {
        (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => anyhow::bail!("a position is not two finite numbers: {p}"),
    }
}
/// The name of a GeoJSON feature: its properties' `name`, else their `id`, else the
/// feature's own `id` (a string or a number; a blank string is none); "" without one.
fn feature_name(f: &serde_json::Value) -> String {
    let text = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) if !s.trim().is_empty() => Some(s.trim().to_owned()),
        serde_json::Value::Number(n) => Some(n.to_string()),
        _ => None,
    };
    [&f["properties"]["name"], &f["properties"]["id"], &f["id"]]
        .into_iter()
        .find_map(text)
        .unwrap_or_default()
}

/// The positions of a Point or MultiPoint geometry, appended to `out` with `name` (a
/// MultiPoint's k-th point as "name k", from 1).
fn geometry(
    g: &serde_json::Value,
    name: &str,
    out: &mut Vec<([f64; 2], String)>,
) -> anyhow::Result<()> {
    match g.get("type").and_then(|t| t.as_str()) {
        Some("Point") => out.push((pos(&g["coordinates"])?, name.to_owned())),
        Some("MultiPoint") => {
            let points = g["coordinates"]
                .as_array()
                .context("MultiPoint coordinates")?;
            for (k, p) in points.iter().enumerate() {
                let named = match (name.is_empty(), points.len()) {
                    (true, _) | (false, 1) => name.to_owned(),
                    (false, _) => format!("{name} {}", k + 1),
                };
                out.push((pos(p)?, named));
            }
        }
        Some(other) => {
            anyhow::bail!("a {other} geometry is not a target (Point or MultiPoint)")
        }
        None => anyhow::bail!("a geometry without a type"),
    }
    Ok(())
}

/// The Point and MultiPoint positions of a GeoJSON text (a FeatureCollection, a Feature or a
/// bare geometry), in file order, each with its feature's name ([`feature_name`]).
fn geojson_points(text: &str) -> anyhow::Result<Vec<([f64; 2], String)>> {
    let v: serde_json::Value = serde_json::from_str(text).context("not JSON")?;
    let mut out = Vec::new();
    match v.get("type").and_then(|t| t.as_str()) {
        Some("FeatureCollection") => {
            for f in v["features"]
                .as_array()
                .context("features is not an array")?
            {
                geometry(&f["geometry"], &feature_name(f), &mut out)?;
            }
        }
        Some("Feature") => geometry(&v["geometry"], &feature_name(&v), &mut out)?,
        _ => geometry(&v, "", &mut out)?,
    }
    if out.is_empty() {
        anyhow::bail!("no Point or MultiPoint target in it");
    }
    Ok(out)
}

/// What mission.json holds: the mission and its re-check.
#[derive(Serialize)]
struct MissionFile<'a> {
    source: &'a str,
    #[serde(flatten)]
    mission: &'a Mission,
    check: &'a axel_plan::MissionCheck,
}

/// What `axel mission --json` prints.
#[derive(Serialize)]
struct MissionReport<'a> {
    source: &'a str,
    anchor: [f64; 2],
    targets: &'a [[f64; 2]],
    /// One per target ("" for one without), as mission.json has them; absent when none had.
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    target_names: &'a [String],
    visited: usize,
    order: &'a [usize],
    totals: &'a axel_plan::mission::MissionTotals,
    visits: &'a [axel_plan::mission::TargetReport],
    unvisited: &'a [axel_plan::mission::Unvisited],
    legs: Vec<serde_json::Value>,
    search: &'a axel_plan::mission::MissionSearch,
    check_problems: &'a [String],
    files: Vec<String>,
    seconds: f64,
}

/// Runs `axel mission`.
pub fn run(args: &MissionArgs, out: &Output) -> anyhow::Result<()> {
    let started = Instant::now();
    let p = &args.planning;
    let (params, mission_params) = args.checked_params("mission")?;
    let (dem, source) = p.source.load(out)?;
    let (anchor, _) = p.endpoints.resolve(&dem)?;
    let (targets, names) = args.targets(&dem)?;
    let provenance = Provenance::new("axel mission", p.source.provenance(&dem)?, &params);
    let progress = out.spinner("terrain planes and obstacle detection");
    let planner = Planner::new(&dem, params).context("terrain planes and obstacle detection")?;
    drop(progress);
    let spinner = out.spinner("planning the mission");
    let mission = planner
        .mission(anchor, &targets, &mission_params)
        .map_err(|e| super::point_errors::shown(&dem, e))
        .context("planning the mission")?;
    let mission = if names.iter().any(|n| !n.is_empty()) {
        mission.with_target_names(names)?
    } else {
        mission
    };
    let check = check_mission(&planner, &mission).context("re-checking the mission")?;
    drop(spinner);
    if !check.problems.is_empty() {
        anyhow::bail!(
            "the mission failed its re-check (a bug, please report): {}",
            check.problems.join("; ")
        );
    }
    // The files where asked (`--out`, else ./axel-out for a person, none under --json alone).
    let mut files = Vec::new();
    if let Some(dir) = p.out_dir(out) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the output directory {}", dir.display()))?;
        let json_path = dir.join("mission.json");
        let text = provenance
            .attach(
                serde_json::to_value(MissionFile {
                    source: &source,
                    mission: &mission,
                    check: &check,
                })
                .context("serialising the mission")?,
            )?
            .to_string();
        std::fs::write(&json_path, text)
            .with_context(|| format!("writing {}", json_path.display()))?;
        let gj_path = dir.join("mission.geojson");
        let gj =
            axel_plan::mission_geojson(&mission, planner.map_frame()).context("mission GeoJSON")?;
        std::fs::write(&gj_path, gj.to_string())
            .with_context(|| format!("writing {}", gj_path.display()))?;
        let figures =
            axel_plan::write_mission_figures(dir, &planner, &mission, &source, args.png_px)
                .context("mission.png and mission.svg")?;
        let html_path = dir.join("mission.html");
        let html = axel_plan::plan_html(&axel_plan::ReportInput {
            plan: None,
            infeasibility: None,
            terrain: Some((planner.terrain(), planner.obstacles())),
            tether_holes: Some(planner.tether_holes()),
            source: &source,
            meta: serde_json::json!({
                "mission": &mission.params,
                "search": &mission.search,
                "options": planner.params(),
            }),
            replan: None,
            mission: Some(&mission),
        })
        .context("building mission.html")?;
        std::fs::write(&html_path, html)
            .with_context(|| format!("writing {}", html_path.display()))?;
        files.push(json_path.display().to_string());
        files.push(gj_path.display().to_string());
        files.extend(figures.iter().map(|f| f.display().to_string()));
        files.push(html_path.display().to_string());
    }
    let legs = mission
        .legs
        .iter()
        .map(|l| {
            serde_json::json!({
                "target": l.target, "mode": l.mode.as_str(), "length_m": l.length_m,
                "retreat_to": l.retreat_to, "retreat_length_m": l.retreat_length_m,
                "descent_length_m": l.plan.descent_length_m,
                "intermediate_anchors": l.plan.intermediate_anchors.len(),
                "why_retreat": l.continue_failures.first().map(axel_plan::Failure::describe),
            })
        })
        .collect();
    let report = MissionReport {
        source: &source,
        anchor,
        targets: &targets,
        target_names: &mission.target_names,
        visited: mission.totals.visited,
        order: &mission.order,
        totals: &mission.totals,
        visits: &mission.visits,
        unvisited: &mission.unvisited,
        legs,
        search: &mission.search,
        check_problems: &check.problems,
        files,
        seconds: started.elapsed().as_secs_f64(),
    };
    let shown = ShownFrame::of(&dem);
    out.emit(&report, || human(&mission, &report, &shown))?;
    let others: Vec<String> = mission
        .unvisited
        .iter()
        .map(|u| {
            let why = u.reason.describe_in(&|p| shown.point_dm(p));
            format!(
                "{} {}: {why}",
                mission.target_label(u.target),
                shown.point_dm(u.point)
            )
        })
        .collect();
    targets_outcome(
        mission.totals.visited,
        mission.targets.len(),
        ["visited", "can be visited on this rappel"],
        &others,
    )
}

/// The exit of a run that served `done` of `n` targets: `Ok` for all, [`SomeTargets`]
/// (exit 4) for some, [`NoPlan`] (exit 3) for none; `verbs` = [past participle, what none
/// could be], `others` the reason of each target left.
pub fn targets_outcome(
    done: usize,
    n: usize,
    verbs: [&str; 2],
    others: &[String],
) -> anyhow::Result<()> {
    let [done_verb, none_could] = verbs;
    match done {
        0 => Err(NoPlan(format!("no target of {n} {none_could}")).into()),
        d if d < n => Err(SomeTargets(format!(
            "{d} of {n} targets {done_verb}; the others: {}",
            others.join("; ")
        ))
        .into()),
        _ => Ok(()),
    }
}

/// The human summary of a mission, its points in the frame `shown` (the DEM's map, or the
/// DEM frame).
fn human(m: &Mission, r: &MissionReport<'_>, shown: &ShownFrame) -> String {
    let mut s = String::new();
    let t = &m.totals;
    let _ = writeln!(
        s,
        "mission from {} on {} ({}): {} of {} targets, order {:?} ({})",
        shown.point_dm(m.anchor),
        r.source,
        shown.unit_note(),
        t.visited,
        m.targets.len(),
        m.order,
        m.search.method
    );
    for (l, v) in m.legs.iter().zip(&m.visits) {
        let _ = writeln!(
            s,
            "  {}. {} {}: {} {:.1} m{}, tension {} N, margin {:.1} deg, tether {:.1} m, {} wrap(s)",
            v.visit,
            m.target_label(v.target),
            shown.point_dm(v.point),
            l.mode.as_str(),
            l.length_m,
            if l.retreat_length_m > 0.0 {
                // Why the leg retreats along the laid tether first: continuing fails (its
                // first failure), or retreating is the cheaper way.
                format!(
                    " (of which {:.1} m retreating, {})",
                    l.retreat_length_m,
                    l.continue_failures.first().map_or_else(
                        || "the cheaper way".into(),
                        |f| format!(
                            "as continuing fails: {}",
                            f.describe_in(&|p| shown.point_dm(p))
                        )
                    )
                )
            } else {
                String::new()
            },
            v.arrival_tension_n
                .map_or_else(|| "-".into(), |x| format!("{x:.1}")),
            v.margin_deg,
            v.tether_length_m,
            v.wraps
        );
    }
    for u in &m.unvisited {
        let _ = writeln!(
            s,
            "  not visited: {} {}: {}",
            m.target_label(u.target),
            shown.point_dm(u.point),
            u.reason.describe_in(&|p| shown.point_dm(p))
        );
    }
    // The legs' plans' warnings (a wrap on a no-data hole, waypoints without a static
    // equilibrium), each once, with the visits (numbered as above) whose legs gave it.
    for w in m.warnings() {
        let _ = writeln!(s, "warning, {}", w.labelled());
    }
    let _ = writeln!(
        s,
        "tour: {:.1} m ({:.1} m ascent home), {:.2} h ({:.2} h driving, {:.2} h dwelling), peak tension {:.1} N at the rover, {:.1} N at the anchor, {} wrap(s)",
        t.length_m,
        m.ascent_length_m,
        t.time_s / 3600.0,
        t.drive_s / 3600.0,
        t.dwell_s / 3600.0,
        t.peak_tension_n,
        t.peak_anchor_tension_n,
        t.wraps.len()
    );
    let _ = write!(
        s,
        "re-check passed; {} states, {} legs asked in {:.2} s\nfiles: {}",
        m.search.states,
        m.search.legs_planned,
        m.search.seconds,
        r.files.join(", ")
    );
    s
}
