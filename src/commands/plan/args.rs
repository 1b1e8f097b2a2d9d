//! The arguments of the planning commands (`axel plan`, `axel replan`, `axel sleeves` and
//! the main job): where the DEM comes from, the anchor and goal, the planner's options and
//! the tether's, and the planner's parameters they select.
//!
//! May touch: axel-plan's parameters, axel-terrain (reading / generating the DEM), the
//! rover description named.

use std::path::{Path, PathBuf};

use anyhow::Context;
use axel_plan::{ControllabilityChoice, DemProvenance, PathCost, PlanParams};
use axel_terrain::Dem;
use clap::{Args, ValueEnum};

use crate::commands::output::Output;
use crate::commands::rover_source;
use crate::commands::terrain::{self, LoadArgs, WallArgs};
use crate::commands::{Given, parse_point};

/// The output directory of the planning commands when no `--out` is given (and no `--json`).
pub const DEFAULT_OUT_DIR: &str = "axel-out";

/// The frame of `--anchor` and `--goal`, said once for every command that takes them.
pub const POINT_FRAME_HELP: &str = "metres in the DEM frame: x across the slope (easting for a north-up GeoTIFF), y down the rows (minus the northing); cell (col, row) has its centre at origin + (col, row) x cell";

/// Where the DEM comes from: a file (a window of it, a geographic grid resampled), or the
/// embedded synthetic wall.
#[derive(Debug, Args, Clone)]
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
                "--window, --body-radius-m, --resample-cell-m and --dem-cell-m apply to a --dem file, not to the synthetic wall"
            );
        }
        Ok((
            self.wall.generate(out)?,
            format!("synthetic crater wall (seed {})", self.wall.seed),
        ))
    }
}

impl DemSource {
    /// What a plan made on `dem` (loaded from this source) records of it.
    pub fn provenance(&self, dem: &Dem) -> anyhow::Result<DemProvenance> {
        let synthetic = self.dem.is_none().then(|| self.wall.params());
        DemProvenance::new(dem, self.dem.as_deref(), &self.load.options(), synthetic).with_context(
            || {
                format!(
                    "hashing the DEM {}",
                    self.dem.as_deref().unwrap_or(Path::new("-")).display()
                )
            },
        )
    }

    /// The source a plan's provenance names, with the options `given` on the command line
    /// in their place (a `--dem` given replaces the plan's file, and so on).
    pub fn over_recorded(&self, recorded: &DemProvenance, given: &Given) -> Self {
        let mut s = self.clone();
        let any_wall = ["seed", "width_m", "length_m", "cell_m"]
            .iter()
            .any(|id| given.has(id));
        if !given.has("dem") && !any_wall {
            s.dem = recorded.path.as_ref().map(PathBuf::from);
        }
        if !given.has("window") {
            s.load.window = recorded.window;
        }
        if !given.has("body_radius_m") {
            s.load.body_radius_m = recorded.body_radius_m;
        }
        if !given.has("resample_cell_m") {
            s.load.resample_cell_m = recorded.resample_cell_m;
        }
        if !given.has("dem_cell_m") {
            s.load.dem_cell_m = recorded.dem_cell_m;
        }
        if let Some(w) = &recorded.synthetic {
            let keep = |id: &str| !given.has(id);
            if keep("seed") {
                s.wall.seed = w.seed;
            }
            if keep("width_m") {
                s.wall.width_m = w.width_m;
            }
            if keep("length_m") {
                s.wall.length_m = w.length_m;
            }
            if keep("cell_m") {
                s.wall.cell_m = w.cell_m;
            }
        }
        s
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
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.3)]
    pub mu: f64,
    /// Length of the tether along the terrain, metres (the thesis's 4 km does not reach the
    /// §4.7 goal on a 30° wall: 3.6 km across the map is 4.15 km on the slope).
    #[arg(long, allow_hyphen_values = true, default_value_t = axel_plan::DEFAULT_TETHER_LENGTH_M)]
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
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub tether_friction: f64,
    /// Gravity, m/s² (default the Moon's, the §4.7 case).
    #[arg(long, allow_hyphen_values = true, default_value_t = axel_dyn::MOON_GRAVITY)]
    pub gravity_m_s2: f64,
    /// What the descent and ascent minimise.
    #[arg(long, value_enum, default_value_t = CostArg::Shortest)]
    pub cost: CostArg,
    /// How strongly the "safest" cost keeps away from the edges.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10.0)]
    pub safety_weight: f64,
    /// Spacing of the waypoints, metres.
    #[arg(long, allow_hyphen_values = true, default_value_t = 5.0)]
    pub waypoint_spacing_m: f64,
    /// How many sleeves, best first, to examine before giving up.
    #[arg(long, default_value_t = 25)]
    pub max_sleeves: usize,
    /// Docking distance, metres: the rover has reached an anchor when it stands within this
    /// distance of it (default the rover's length, 1.13 m for Axel 2; at least half a cell's
    /// diagonal, so that an anchor on a cell corner has a cell within reach).
    #[arg(long, allow_hyphen_values = true)]
    pub docking_distance_m: Option<f64>,
    #[command(flatten)]
    pub tether: TetherArgs,
    /// Directory for plan.json, plan.geojson, obstacles.geojson and plan.png (default
    /// ./axel-out; with --json and no --out, no files are written: only where asked).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Pixels per metre of plan.png (default: the plot's longer side 1800 px).
    #[arg(long)]
    pub png_px_per_m: Option<f64>,
    /// Write every obstacle of the DEM into obstacles.geojson (default: those touching the
    /// plan's band of rows, the rows from the anchor to the goal, which the planner reads).
    #[arg(long)]
    pub all_obstacles: bool,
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
            docking_distance_m: self.docking_distance_m,
            ..self.tether.apply(PlanParams::default())
        })
    }
}

impl PlanArgs {
    /// Where the files go: `--out`, else `./axel-out` for a person, else (under `--json`,
    /// a program reading stdout) nowhere.
    pub fn out_dir(&self, out: &Output) -> Option<&Path> {
        match &self.out {
            Some(dir) => Some(dir),
            None if out.json => None,
            None => Some(Path::new(DEFAULT_OUT_DIR)),
        }
    }

    /// `base` (a plan's recorded parameters) with only the options `given` on the command line
    /// put in their place.
    pub fn params_over(&self, base: &PlanParams, given: &Given) -> anyhow::Result<PlanParams> {
        let mut p = base.clone();
        let mine = self.params()?;
        let g = |id: &str| given.has(id);
        if g("controllability") || g("mu") {
            let mu = if g("mu") {
                self.mu
            } else {
                base.controllability.mu()
            };
            p.controllability = if g("controllability") {
                mine.controllability.with_mu(mu)
            } else {
                base.controllability.with_mu(mu)
            };
        }
        if g("preset") || g("rover") {
            let gravity = if g("gravity_m_s2") {
                self.gravity_m_s2
            } else {
                base.rover.gravity
            };
            p.rover = mine.rover.with_gravity(gravity);
        } else if g("gravity_m_s2") {
            p.rover = base.rover.clone().with_gravity(self.gravity_m_s2);
        }
        if g("tether_length_m") {
            p.tether_length_m = mine.tether_length_m;
        }
        if g("tether_friction") {
            p.tether_friction = mine.tether_friction;
        }
        if g("cost") || g("safety_weight") {
            p.path_cost = mine.path_cost;
        }
        if g("waypoint_spacing_m") {
            p.waypoint_spacing_m = mine.waypoint_spacing_m;
        }
        if g("max_sleeves") {
            p.max_sleeves = mine.max_sleeves;
        }
        if g("docking_distance_m") {
            p.docking_distance_m = mine.docking_distance_m;
        }
        if g("snag_height_m") {
            p.snag_height_m = mine.snag_height_m;
        }
        if g("all_classes") {
            p.all_classes = mine.all_classes;
        }
        if g("min_distinctness_m") {
            p.min_distinctness_m = mine.min_distinctness_m;
        }
        if g("outline_tolerance_m") {
            p.outline_tolerance_m = mine.outline_tolerance_m;
        }
        if g("min_hole_area_m2") {
            p.min_hole_area_m2 = mine.min_hole_area_m2;
        }
        Ok(p)
    }
}

/// How the tether meets the terrain: which obstacles hold it, how exactly the region is traced,
/// and which sleeves the search yields (shared by `axel plan`, `axel run` and `axel sleeves`).
#[derive(Debug, Args)]
pub struct TetherArgs {
    /// Snag height, metres: a positive obstacle, or a crater's rim, holds the tether when it rises
    /// at least this much above the ground around it (default: the detection's H_min; see the
    /// README); lower ones the tether rides over, the rover still avoids them.
    #[arg(long, allow_hyphen_values = true, default_value_t = axel_plan::DEFAULT_SNAG_HEIGHT_M)]
    pub snag_height_m: f64,
    /// Examine every homotopy class (the full best-first listing) instead of corridors.
    #[arg(long)]
    pub all_classes: bool,
    /// Corridors: skip a sleeve whose SHP lies closer than this (Hausdorff distance) to a better
    /// corridor's, metres.
    #[arg(long, allow_hyphen_values = true, default_value_t = axel_plan::DEFAULT_MIN_DISTINCTNESS_M)]
    pub min_distinctness_m: f64,
    /// Simplification of the traced region's rings, metres (0: the exact cell edges); it only
    /// ever takes area away from the region.
    #[arg(long, allow_hyphen_values = true, default_value_t = 1.0)]
    pub outline_tolerance_m: f64,
    /// Holes smaller than this are dropped, m².
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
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
