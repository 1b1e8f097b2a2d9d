//! `axel plan`: a round trip from the anchor to the goal (Definition 4.5, Fig. 4.8) on a DEM or
//! the embedded synthetic wall, written to `--out DIR` as `plan.json`, `plan.geojson`,
//! `obstacles.geojson` and `plan.png`. The main job runs it on the §4.7 case.
//!
//! Entry points: [`PlanArgs`], [`run`], [`NoPlan`] (the error that maps to exit code 3).
//! May touch: axel-plan's `Planner` and outputs, axel-terrain (reading / generating the DEM,
//! the obstacles' GeoJSON), the files in `--out`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use axel_plan::{
    ControllabilityChoice, Infeasibility, PathCost, Plan, PlanError, PlanParams, Planner, Stage,
    check_point_in_dem,
};
use axel_terrain::Dem;
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::output::Output;
use super::parse_point;
use super::rover_source;
use super::terrain::{self, LoadArgs, WallArgs};

/// The frame of `--anchor` and `--goal`, said once for every command that takes them.
pub const POINT_FRAME_HELP: &str = "metres in the DEM frame: x across the slope (easting for a north-up GeoTIFF), y down the rows (minus the northing); cell (col, row) has its centre at origin + (col, row) x cell";

/// Where the DEM comes from: a file (a window of it, a geographic grid resampled), or the
/// embedded synthetic wall.
#[derive(Debug, Args)]
pub struct DemSource {
    /// The DEM file (.tif, .asc, .npy, .img/.lbl); default the embedded synthetic wall.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    #[command(flatten)]
    pub load: LoadArgs,
    #[command(flatten)]
    pub wall: WallArgs,
}

impl DemSource {
    /// Reads (`--window`, geographic resampling) or generates the DEM, with a spinner;
    /// returns it and a line naming it.
    pub fn load(&self, out: &Output) -> anyhow::Result<(Dem, String)> {
        if let Some(path) = &self.dem {
            return Ok((
                terrain::load(path, &self.load, out)?.dem,
                path.display().to_string(),
            ));
        }
        if self.load != LoadArgs::default() {
            anyhow::bail!(
                "--window, --body-radius-m and --resample-cell-m apply to a --dem file, not to the synthetic wall"
            );
        }
        Ok((
            self.wall.generate(out)?,
            format!("synthetic crater wall (seed {})", self.wall.seed),
        ))
    }
}

/// Anchor and goal, "X,Y".
#[derive(Debug, Args)]
pub struct Endpoints {
    /// The anchor a₀, "X,Y" (metres in the DEM frame: x across, y down the rows; see --help).
    #[arg(long, value_parser = parse_point, default_value = "550,1100", allow_hyphen_values = true, long_help = format!("The anchor a₀, \"X,Y\", {POINT_FRAME_HELP}."))]
    pub anchor: [f64; 2],
    /// The goal g, "X,Y" (same frame as --anchor).
    #[arg(long, value_parser = parse_point, default_value = "500,4700", allow_hyphen_values = true, long_help = format!("The goal g, \"X,Y\", {POINT_FRAME_HELP}."))]
    pub goal: [f64; 2],
    /// The anchor in the DEM's map coordinates, "E,N" (as QGIS shows them; lon,lat for a
    /// geographic grid), instead of --anchor.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, conflicts_with = "anchor")]
    pub anchor_map: Option<[f64; 2]>,
    /// The goal in the DEM's map coordinates, "E,N", instead of --goal.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, conflicts_with = "goal")]
    pub goal_map: Option<[f64; 2]>,
}

impl Endpoints {
    /// Anchor and goal in the DEM frame of `dem` (map coordinates converted).
    pub fn resolve(&self, dem: &Dem) -> anyhow::Result<([f64; 2], [f64; 2])> {
        let to_dem = |p: Option<[f64; 2]>, dem_frame: [f64; 2], what: &str| match p {
            Some(m) => dem.map_to_dem(m).with_context(|| {
                format!("converting --{what}-map {},{} to the DEM frame", m[0], m[1])
            }),
            None => Ok(dem_frame),
        };
        Ok((
            to_dem(self.anchor_map, self.anchor, "anchor")?,
            to_dem(self.goal_map, self.goal, "goal")?,
        ))
    }
}

/// The controllability test on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllabilityArg {
    /// Eq. 4.41, the point mass with Coulomb friction (the thesis's §4.7 choice).
    Coulomb,
    /// The full quasi-static model (Eq. 4.39–4.40) of the rover.
    QuasiStatic,
}

/// The path cost on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CostArg {
    /// Shortest paths.
    Shortest,
    /// Paths that keep away from the reachable sets' edges.
    Safest,
}

/// Options of `axel plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub source: DemSource,
    #[command(flatten)]
    pub endpoints: Endpoints,
    /// Friction coefficient μ of the controllability test (0.3 for the Moon, §4.7).
    #[arg(long, default_value_t = 0.3)]
    pub mu: f64,
    /// Length of the tether along the terrain, metres (the thesis's 4 km does not reach the
    /// §4.7 goal on a 30° wall: 3.6 km across the map is 4.15 km on the slope).
    #[arg(long, default_value_t = axel_plan::DEFAULT_TETHER_LENGTH_M)]
    pub tether_length_m: f64,
    /// The controllability test of each grid cell.
    #[arg(long, value_enum, default_value_t = ControllabilityArg::Coulomb)]
    pub controllability: ControllabilityArg,
    /// Rover preset (axel1, axel1_ledge, axel2) for tensions and the quasi-static test.
    #[arg(long, default_value = "axel2")]
    pub preset: String,
    /// Rover description file (TOML or JSON) instead of a preset.
    #[arg(long)]
    pub rover: Option<PathBuf>,
    /// Tether–rock friction μ_t at the wraps (capstan: the anchor side carries e^(μ_t φ) times
    /// the rover's tension; 0 is the thesis's frictionless tether).
    #[arg(long, default_value_t = 0.0)]
    pub tether_friction: f64,
    /// Gravity, m/s² (default the Moon's, the §4.7 case).
    #[arg(long, default_value_t = axel_dyn::MOON_GRAVITY)]
    pub gravity_m_s2: f64,
    /// What the descent and ascent minimise.
    #[arg(long, value_enum, default_value_t = CostArg::Shortest)]
    pub cost: CostArg,
    /// How strongly the "safest" cost keeps away from the edges.
    #[arg(long, default_value_t = 10.0)]
    pub safety_weight: f64,
    /// Spacing of the waypoints, metres.
    #[arg(long, default_value_t = 5.0)]
    pub waypoint_spacing_m: f64,
    /// How many sleeves, best first, to examine before giving up.
    #[arg(long, default_value_t = 25)]
    pub max_sleeves: usize,
    #[command(flatten)]
    pub tether: TetherArgs,
    /// Directory for plan.json, plan.geojson, obstacles.geojson and plan.png.
    #[arg(long, default_value = "axel-out")]
    pub out: PathBuf,
    /// Pixels per metre of plan.png (default: the plot's longer side 1800 px).
    #[arg(long)]
    pub png_px_per_m: Option<f64>,
}

impl PlanArgs {
    /// The planner's parameters these options select.
    pub fn params(&self) -> anyhow::Result<PlanParams> {
        let rover = rover_source::load(Some(&self.preset), self.rover.as_deref(), "axel2")?
            .with_gravity(self.gravity_m_s2);
        Ok(PlanParams {
            controllability: match self.controllability {
                ControllabilityArg::Coulomb => ControllabilityChoice::Coulomb { mu: self.mu },
                ControllabilityArg::QuasiStatic => {
                    ControllabilityChoice::QuasiStatic { mu: self.mu }
                }
            },
            tether_length_m: self.tether_length_m,
            rover,
            tether_friction: self.tether_friction,
            path_cost: match self.cost {
                CostArg::Shortest => PathCost::Shortest,
                CostArg::Safest => PathCost::Safest {
                    weight: self.safety_weight,
                },
            },
            waypoint_spacing_m: self.waypoint_spacing_m,
            max_sleeves: self.max_sleeves,
            ..self.tether.apply(PlanParams::default())
        })
    }
}

/// How the tether meets the terrain: which obstacles hold it, how exactly the region is traced,
/// and which sleeves the search yields (shared by `axel plan`, `axel run` and `axel sleeves`).
#[derive(Debug, Args)]
pub struct TetherArgs {
    /// Snag height, metres: a positive obstacle, or a crater's rim, holds the tether when it rises
    /// at least this much above the ground around it (default: the detection's H_min; see the
    /// README); lower ones the tether rides over, the rover still avoids them.
    #[arg(long, default_value_t = axel_plan::DEFAULT_SNAG_HEIGHT_M)]
    pub snag_height_m: f64,
    /// Examine every homotopy class (the full best-first listing) instead of corridors.
    #[arg(long)]
    pub all_classes: bool,
    /// Corridors: skip a sleeve whose SHP lies closer than this (Hausdorff distance) to a better
    /// corridor's, metres.
    #[arg(long, default_value_t = axel_plan::DEFAULT_MIN_DISTINCTNESS_M)]
    pub min_distinctness_m: f64,
    /// Simplification of the traced region's rings, metres (0: the exact cell edges); it only
    /// ever takes area away from the region.
    #[arg(long, default_value_t = 1.0)]
    pub outline_tolerance_m: f64,
    /// Holes smaller than this are dropped, m².
    #[arg(long, default_value_t = 0.0)]
    pub min_hole_area_m2: f64,
}

impl TetherArgs {
    /// `params` with these options.
    pub fn apply(&self, params: PlanParams) -> PlanParams {
        PlanParams {
            snag_height_m: self.snag_height_m,
            all_classes: self.all_classes,
            min_distinctness_m: self.min_distinctness_m,
            outline_tolerance_m: self.outline_tolerance_m,
            min_hole_area_m2: self.min_hole_area_m2,
            ..params
        }
    }
}

/// No feasible plan: the reasons were printed; `axel` exits with code 2.
#[derive(Debug)]
pub struct NoPlan(pub String);

impl std::fmt::Display for NoPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoPlan {}

/// What `axel plan --json` prints.
#[derive(Debug, Serialize)]
pub struct PlanReport {
    pub feasible: bool,
    pub source: String,
    pub anchor: [f64; 2],
    pub goal: [f64; 2],
    /// Frame of every point: the DEM frame of --anchor.
    pub frame: &'static str,
    pub sleeve_rank: Option<usize>,
    pub sleeves_considered: usize,
    pub intermediate_anchors: Vec<[f64; 2]>,
    pub descent_length_m: Option<f64>,
    pub ascent_length_m: Option<f64>,
    pub max_tension_n: Option<f64>,
    pub max_anchor_tension_n: Option<f64>,
    pub tether_rating_n: f64,
    pub max_tether_length_m: Option<f64>,
    /// Merged obstacle groups (the planner's obstacles).
    pub obstacles: usize,
    /// Definition 4.3 components (chains of compatible pairs: the thesis's count).
    pub obstacle_components: usize,
    pub positive_obstacles: usize,
    pub negative_obstacles: usize,
    pub seconds: f64,
    pub stage_seconds: serde_json::Value,
    pub reason: Option<String>,
    pub rejected: serde_json::Value,
    pub files: Vec<String>,
}

impl PlanReport {
    /// A report of nothing yet (no plan, no files) for `anchor` → `goal` on `planner`'s terrain.
    pub fn empty(planner: &Planner, source: String, anchor: [f64; 2], goal: [f64; 2]) -> Self {
        let map = planner.obstacles();
        Self {
            feasible: false,
            source,
            anchor,
            goal,
            frame: "DEM frame: x across, y down the rows, metres (GeoJSON: easting = x, northing = -y)",
            sleeve_rank: None,
            sleeves_considered: 0,
            intermediate_anchors: Vec::new(),
            descent_length_m: None,
            ascent_length_m: None,
            max_tension_n: None,
            max_anchor_tension_n: None,
            tether_rating_n: planner.params().rover.tether_rating,
            max_tether_length_m: None,
            obstacles: map.len(),
            obstacle_components: map.pair_components(),
            positive_obstacles: map.positive_count(),
            negative_obstacles: map.negative_count(),
            seconds: 0.0,
            stage_seconds: serde_json::Value::Null,
            reason: None,
            rejected: serde_json::Value::Null,
            files: Vec::new(),
        }
    }

    /// The fields a feasible plan sets (`axel plan` and `axel replan`).
    pub fn fill_from(&mut self, plan: &Plan) -> anyhow::Result<()> {
        self.feasible = true;
        self.sleeve_rank = Some(plan.sleeve_rank);
        self.sleeves_considered = plan.sleeves_considered;
        self.intermediate_anchors = plan.intermediate_anchors.iter().map(|a| a.point).collect();
        self.descent_length_m = Some(plan.descent_length_m);
        self.ascent_length_m = Some(plan.ascent_length_m);
        self.max_tension_n = Some(plan.max_tension_n);
        self.max_anchor_tension_n = Some(plan.max_anchor_tension_n);
        self.max_tether_length_m = Some(plan.max_tether_length_m);
        self.rejected = serde_json::to_value(&plan.rejected)?;
        Ok(())
    }
}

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
    plan_on(&dem, source, args, out, started)
}

/// Checks the endpoints, builds the planner on `dem`, plans and writes the files.
pub fn plan_on(
    dem: &Dem,
    source: String,
    args: &PlanArgs,
    out: &Output,
    started: Instant,
) -> anyhow::Result<PlanRun> {
    let params = args.params()?;
    let (anchor, goal) = args.endpoints.resolve(dem)?;
    // Cheap checks before any detection runs.
    params.validate().context("checking the plan parameters")?;
    check_point_in_dem(dem, anchor, "anchor")?;
    check_point_in_dem(dem, goal, "goal")?;
    let progress = out.spinner("terrain planes and obstacle detection");
    let t_setup = Instant::now();
    let planner = Planner::new(dem, params).context("terrain planes and obstacle detection")?;
    let setup_s = t_setup.elapsed().as_secs_f64();
    drop(progress);
    let mut spinner = Some(out.spinner("region and BTM"));
    let result = planner.plan_with_progress(anchor, goal, &mut |stage| {
        let msg = match stage {
            Stage::Region => "region and BTM".to_owned(),
            Stage::Sleeve { rank } => format!("sleeve {rank}: reachable sets and passability"),
            Stage::Paths => "descent and ascent paths".to_owned(),
        };
        spinner = Some(out.spinner(&msg));
    });
    drop(spinner);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating the output directory {}", args.out.display()))?;
    let map = planner.obstacles();
    let mut files = Vec::new();
    let obstacles_path = args.out.join("obstacles.geojson");
    axel_terrain::write_obstacles_geojson(map, args.tether.outline_tolerance_m, &obstacles_path)
        .with_context(|| format!("writing {}", obstacles_path.display()))?;
    files.push(obstacles_path.display().to_string());
    let mut report = PlanReport::empty(&planner, source, anchor, goal);
    let outcome = match result {
        Ok(plan) => {
            let json_path = args.out.join("plan.json");
            write_json(&json_path, &plan)?;
            let gj_path = args.out.join("plan.geojson");
            let gj = axel_plan::plan_geojson(&plan, planner.map_frame()).context("plan GeoJSON")?;
            std::fs::write(&gj_path, gj.to_string())
                .with_context(|| format!("writing {}", gj_path.display()))?;
            let png_path = args.out.join("plan.png");
            axel_plan::write_plan_png(&png_path, &planner, &plan, args.png_px_per_m)
                .with_context(|| format!("writing {}", png_path.display()))?;
            for p in [&json_path, &gj_path, &png_path] {
                files.push(p.display().to_string());
            }
            report.fill_from(&plan)?;
            report.stage_seconds = serde_json::json!({
                "setup_s": setup_s,
                "plan": plan.timings,
            });
            (Some(plan), None)
        }
        Err(PlanError::Infeasible(why)) => {
            // Never leave an older run's plan beside an infeasible answer.
            for stale in ["plan.json", "plan.geojson", "plan.png"] {
                let p = args.out.join(stale);
                if p.exists() {
                    std::fs::remove_file(&p)
                        .with_context(|| format!("removing the stale {}", p.display()))?;
                }
            }
            let path = args.out.join("infeasible.json");
            write_json(&path, &why)?;
            files.push(path.display().to_string());
            report.sleeves_considered = why.sleeves_considered;
            report.reason = Some(why.summary());
            report.rejected = serde_json::to_value(&why.verdicts)?;
            report.stage_seconds = serde_json::json!({ "setup_s": setup_s });
            (None, Some(*why))
        }
        Err(e) => return Err(anyhow::Error::new(e).context("planning")),
    };
    report.files = files;
    report.seconds = started.elapsed().as_secs_f64();
    Ok(PlanRun {
        report,
        plan: outcome.0,
        infeasibility: outcome.1,
    })
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string(value).context("serialising JSON")?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// The human summary of a planning run.
pub fn human(run: &PlanRun) -> String {
    let r = &run.report;
    let mut s = format!(
        "obstacles: {} merged groups ({} positive, {} negative) from {} Definition 4.3 components\n",
        r.obstacles, r.positive_obstacles, r.negative_obstacles, r.obstacle_components
    );
    match &run.plan {
        Some(p) => {
            let _ = writeln!(
                s,
                "feasible round trip in sleeve {} ({} considered): SHP {:.1} m, {} intermediate anchor(s)",
                p.sleeve_rank,
                p.sleeves_considered,
                p.shp_length_m,
                p.intermediate_anchors.len()
            );
            for (j, a) in p.intermediate_anchors.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "  a{} at ({:.1}, {:.1}) on obstacle {}, reachable set {} cells",
                    j + 1,
                    a.point[0],
                    a.point[1],
                    a.obstacle_id
                        .map_or_else(|| "-".to_owned(), |i| i.to_string()),
                    a.reachable_cells
                );
            }
            for v in &p.rejected {
                let _ = writeln!(s, "  sleeve {} rejected: {}", v.rank, v.failure.describe());
            }
            let _ = writeln!(
                s,
                "descent {:.1} m ({} waypoints), ascent {:.1} m ({} waypoints)",
                p.descent_length_m,
                p.descent.len(),
                p.ascent_length_m,
                p.ascent.len()
            );
            let _ = writeln!(
                s,
                "reachable: {} of {} sleeve cells usable, descent set {}, ascent sets {}",
                p.reach.usable_cells,
                p.reach.sleeve_cells,
                p.reach.descent_cells,
                p.reach.ascent_cells
            );
            let _ = writeln!(
                s,
                "tension: max {:.1} N at the rover, {:.1} N at the anchor, rating {:.0} N (margin {:.1} N); longest tether {:.1} m",
                p.max_tension_n,
                p.max_anchor_tension_n,
                p.tether_rating_n,
                p.tether_rating_n - p.max_tension_n.max(p.max_anchor_tension_n),
                p.max_tether_length_m
            );
            for w in &p.warnings {
                let _ = writeln!(s, "warning: {w}");
            }
        }
        None => {
            if let Some(why) = &run.infeasibility {
                let _ = writeln!(s, "{}", describe_infeasibility(why));
            }
        }
    }
    let _ = write!(s, "files: {}\ntook {:.2} s", r.files.join(", "), r.seconds);
    s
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

/// The reasons of an infeasible case, one line per sleeve (for `--json`-less callers).
pub fn describe_infeasibility(why: &Infeasibility) -> String {
    let mut s = why.summary();
    for v in &why.verdicts {
        let _ = write!(s, "\n  sleeve {}: {}", v.rank, v.failure.describe());
    }
    s
}
