//! The extreme-terrain planner (Definition 4.5, the algorithm of Fig. 4.8): from a DEM to a
//! round trip. One entry point for the CLI, Python and the benches.
//!
//! Entry points: [`Planner::new`] (DEM → planes → obstacles, once), [`Planner::plan`]
//! (anchor, goal → [`Plan`] or [`PlanError::Infeasible`]), [`Planner::sleeves`] (the sleeves
//! and their SHPs alone, `axel sleeves`), [`PlanParams`], [`ControllabilityChoice`].
//!
//! The loop, per plan:
//! 1. the region between the anchor's and the goal's rows with the positive obstacles as holes
//!    → its BTM (§4.5.4);
//! 2. sleeves best first by SHP length; for each, the anchor reachable-set grid
//!    ([`ReachGrid`]) and the passability walk from the goal back to the anchor
//!    ([`crate::passability`]); the first sleeve that passes is the plan's, the others'
//!    failures are kept as its `rejected` list (or as the [`Infeasibility`]);
//! 3. in the chosen sleeve: the descent inside the safe set (usable cells connected to the
//!    anchor) and the ascent inside the union of the anchor reachable sets the walk found,
//!    each a grid search with the chosen [`PathCost`]; waypoints every `waypoint_spacing_m`
//!    with the taut tether and its predicted tension ([`crate::tension`]).
//!
//! Frames: anchor, goal and every output point in the DEM frame (x across, y down the rows,
//! metres, cell centres at `origin + (col, row) · cell`).
//!
//! May touch: axel-terrain (planes, detection), axel-dyn (controllability, static tension),
//! every planning module of this crate.

use std::sync::Arc;
use std::time::Instant;

use axel_dyn::{
    Controllability, CoulombControllability, MOON_GRAVITY, Posture, QuasiStaticControllability,
    Rover,
};
use axel_terrain::{
    Dem, DetectionParams, ObstacleMap, PlaneParams, ProgressHook, TerrainModel,
    detect_obstacles_with,
};
use serde::{Deserialize, Serialize};

use crate::btm::Btm;
use crate::corridor::{Corridor, Corridors};
use crate::deferral::Deferrer;
use crate::error::{PlanError, Result};
use crate::free_region::{band_rows, traced_region};
use crate::geom::{Pt, dist, norm};
use crate::gridpath::{PathCost, Window, find_path};
use crate::holes::{DEFAULT_SNAG_HEIGHT_M, HoleCounts, TetherHoles};
use crate::passability::{Failure, flood_mask, walk};
use crate::plan::{
    Infeasibility, Plan, PlanAnchor, PlanTimings, ReachRaster, ReachSummary, SleeveVerdict,
    Waypoint, snag_risk,
};
use crate::reach::{AngleLimits, ReachGrid, Terrain, USABLE, tether_angle_on_slope};
use crate::region::{Region, RegionReport};
use crate::sleeve::{
    LastVertexFilter, SearchStatus, SegmentFilter, Shp, Sleeve, SleeveSearch, SleeveSearchOptions,
};
use crate::tension::{capstan_factor, predicted_tension, tether_turning_rad};

/// Which controllability test decides the grid cells (§4.5.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllabilityChoice {
    /// The point-mass Coulomb test of Eq. 4.41 (the thesis's choice for §4.7).
    Coulomb {
        /// Friction coefficient μ (0.3 for the Moon, §4.7).
        mu: f64,
    },
    /// The full quasi-static model (Eq. 4.39–4.40) of the plan's rover, wheel friction μ, its
    /// motor limits and tether rating; the caster arm trailing the tether.
    QuasiStatic {
        /// Wheel–terrain friction coefficient μ.
        mu: f64,
    },
}

impl ControllabilityChoice {
    /// The friction coefficient μ of the test.
    pub fn mu(&self) -> f64 {
        match *self {
            Self::Coulomb { mu } | Self::QuasiStatic { mu } => mu,
        }
    }

    /// The same test with friction coefficient `mu`.
    #[must_use]
    pub fn with_mu(self, mu: f64) -> Self {
        match self {
            Self::Coulomb { .. } => Self::Coulomb { mu },
            Self::QuasiStatic { .. } => Self::QuasiStatic { mu },
        }
    }
}

/// Every parameter of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanParams {
    /// Obstacle detection (Definition 4.4; the thesis's H_min, H_max, θ_max by default).
    pub detection: DetectionParams,
    /// Tether-free / tether-demand classification of the row planes.
    pub planes: PlaneParams,
    /// The controllability test.
    pub controllability: ControllabilityChoice,
    /// Length of the tether, metres. §4.7 assumes 4 km, but measured along the terrain (the
    /// tether lies on the 30° wall) the §4.7 goal needs about 4.15 km: 3.6 km across the map
    /// is 3.6 / cos 30° on the slope. The default, 4.5 km, keeps the §4.7 case feasible; a
    /// test shows that 4 km is not, and why.
    pub tether_length_m: f64,
    /// The rover: its weight and tether rating give the tensions and their margins.
    pub rover: Rover,
    /// Tether–rock friction coefficient μ_t at the wraps (0: the thesis's frictionless
    /// tether); the tension at the anchor side of the wraps is the rover's times e^(μ_t Σφ).
    pub tether_friction: f64,
    /// What the descent and ascent paths minimise.
    pub path_cost: PathCost,
    /// Spacing of the waypoints along the paths, metres.
    pub waypoint_spacing_m: f64,
    /// How many sleeves (best first) to examine before giving up.
    pub max_sleeves: usize,
    /// Simplification of the traced region's rings, metres (0: the exact cell edges); it only
    /// ever takes area away from the region.
    pub outline_tolerance_m: f64,
    /// Snag height, metres: a positive obstacle (or a crater's rim) holds the tether when it
    /// rises at least this much above the ground around it (see [`crate::TetherHoles`]).
    #[serde(default = "default_snag_height_m")]
    pub snag_height_m: f64,
    /// Holes smaller than this are dropped, m².
    pub min_hole_area_m2: f64,
    /// Cap on the sleeve search's node expansions.
    pub max_expansions: usize,
    /// Examine every homotopy class (today's full listing) instead of corridors.
    #[serde(default)]
    pub all_classes: bool,
    /// Corridors: a sleeve whose SHP lies closer than this (Hausdorff distance) to a better
    /// corridor's is a near-duplicate and skipped, metres (ignored with `all_classes`).
    #[serde(default = "default_min_distinctness_m")]
    pub min_distinctness_m: f64,
}

impl Default for PlanParams {
    /// The §4.7 case: the thesis's detection parameters, Eq. 4.41 with μ = 0.3, a 4.5 km
    /// tether (see `tether_length_m`), Axel 2 under lunar gravity, shortest paths, a waypoint
    /// every 5 m.
    fn default() -> Self {
        Self {
            detection: DetectionParams::default(),
            planes: PlaneParams::default(),
            controllability: ControllabilityChoice::Coulomb { mu: 0.3 },
            tether_length_m: DEFAULT_TETHER_LENGTH_M,
            rover: Rover::axel2().with_gravity(MOON_GRAVITY),
            tether_friction: 0.0,
            path_cost: PathCost::Shortest,
            waypoint_spacing_m: 5.0,
            max_sleeves: 25,
            outline_tolerance_m: 1.0,
            snag_height_m: DEFAULT_SNAG_HEIGHT_M,
            min_hole_area_m2: 0.0,
            max_expansions: SleeveSearchOptions::default().max_expansions,
            all_classes: false,
            min_distinctness_m: DEFAULT_MIN_DISTINCTNESS_M,
        }
    }
}

fn default_snag_height_m() -> f64 {
    DEFAULT_SNAG_HEIGHT_M
}

/// The default of [`PlanParams::min_distinctness_m`], metres: ten metres, several rover lengths
/// — two tethers that far apart pass different rocks, not the same rocks a cell to one side.
pub const DEFAULT_MIN_DISTINCTNESS_M: f64 = 10.0;

fn default_min_distinctness_m() -> f64 {
    DEFAULT_MIN_DISTINCTNESS_M
}

impl PlanParams {
    /// Checks every number (finite, in range).
    pub fn validate(&self) -> Result<()> {
        let mu = self.controllability.mu();
        let checks: [(&'static str, f64, bool, &'static str); 7] = [
            (
                "min_distinctness_m",
                self.min_distinctness_m,
                self.min_distinctness_m.is_finite() && self.min_distinctness_m >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "snag_height_m",
                self.snag_height_m,
                self.snag_height_m.is_finite() && self.snag_height_m >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "tether_friction",
                self.tether_friction,
                self.tether_friction.is_finite() && self.tether_friction >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "mu",
                mu,
                mu.is_finite() && mu >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "tether_length_m",
                self.tether_length_m,
                self.tether_length_m.is_finite() && self.tether_length_m > 0.0,
                "must be finite and > 0",
            ),
            (
                "waypoint_spacing_m",
                self.waypoint_spacing_m,
                self.waypoint_spacing_m.is_finite() && self.waypoint_spacing_m > 0.0,
                "must be finite and > 0",
            ),
            (
                "outline_tolerance_m",
                self.outline_tolerance_m,
                self.outline_tolerance_m.is_finite() && self.outline_tolerance_m >= 0.0,
                "must be finite and >= 0",
            ),
        ];
        for (name, value, ok, reason) in checks {
            if !ok {
                return Err(PlanError::InvalidParameter {
                    name,
                    value,
                    reason,
                });
            }
        }
        if let PathCost::Safest { weight } = self.path_cost
            && !(weight.is_finite() && weight >= 0.0)
        {
            return Err(PlanError::InvalidParameter {
                name: "safety_weight",
                value: weight,
                reason: "must be finite and >= 0",
            });
        }
        if self.max_sleeves == 0 {
            return Err(PlanError::InvalidParameter {
                name: "max_sleeves",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        self.rover.validate()?;
        Ok(())
    }
}

/// A stage of a plan, reported to a progress callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Building the region and its BTM.
    Region,
    /// Examining sleeve `rank` (its reachable-set grid and passability walk).
    Sleeve {
        /// Best-first rank.
        rank: usize,
    },
    /// Descent and ascent paths in the chosen sleeve.
    Paths,
}

/// The sleeves from an anchor to a goal with their SHPs (what `axel sleeves` shows).
#[derive(Debug, Clone)]
pub struct SleeveSet {
    /// What region cleaning changed.
    pub region: RegionReport,
    /// What the tether-hole mask holds (the whole terrain).
    pub tether_holes: HoleCounts,
    /// The BTM.
    pub btm: Btm,
    /// The sleeves, best first.
    pub sleeves: Vec<Sleeve>,
    /// Their SHPs.
    pub shps: Vec<Shp>,
    /// Each one's distinctness: the Hausdorff distance of its SHP to the better ones' (the
    /// smallest), metres; `None` for the best.
    pub distinctness_m: Vec<Option<f64>>,
    /// The search's state after the last one.
    pub search: SearchStatus,
}

/// One sleeve to check ([`Planner::check_sleeve`]): the BTM it lies in, the sleeve and its
/// SHP, its rank, the cell the descent starts from (the anchor's, or a replanning rover's) and
/// cells taken from the rover's free ground (obstacles seen on the way).
#[derive(Clone, Copy)]
struct SleeveCheck<'a> {
    btm: &'a Btm,
    sleeve: &'a Sleeve,
    shp: &'a Shp,
    rank: usize,
    from_cell: (usize, usize),
    extra_blocked: &'a [(usize, usize)],
}

/// The planner over one terrain: the planes, obstacles and controllable angles, built once;
/// [`Planner::plan`] then answers any anchor and goal.
#[derive(Debug, Clone)]
pub struct Planner {
    params: PlanParams,
    // Shared (not copied) by the planners [`Planner::with_params`] derives from this one.
    terrain: Arc<Terrain>,
    map: Arc<ObstacleMap>,
    holes: Arc<TetherHoles>,
    limits: AngleLimits,
}

/// The error for a point off a grid of `dims` = (width, height) cells.
pub(crate) fn off_grid(
    what: &'static str,
    p: Pt,
    origin_m: Pt,
    cell_m: Pt,
    dims: (usize, usize),
) -> PlanError {
    let ([ox, oy], [cx, cy]) = (origin_m, cell_m);
    PlanError::PointOffDem {
        what,
        x: p[0],
        y: p[1],
        extent: [
            ox - 0.5 * cx,
            ox + (dims.0 as f64 - 0.5) * cx,
            oy - 0.5 * cy,
            oy + (dims.1 as f64 - 0.5) * cy,
        ],
    }
}

/// Checks that `p` (DEM frame) lies on a cell of `dem` with data, before anything expensive runs.
pub fn check_point_in_dem(dem: &Dem, p: Pt, what: &'static str) -> Result<()> {
    let (origin, cell) = (dem.origin_m(), [dem.cell_x_m(), dem.cell_y_m()]);
    let dims = (dem.width(), dem.height());
    let Some((c, r)) = crate::reach::cell_of(p, origin, cell, dims) else {
        return Err(off_grid(what, p, origin, cell, dims));
    };
    if !dem.is_valid(c, r) {
        return Err(PlanError::PointBlocked {
            what,
            x: p[0],
            y: p[1],
            by: "a no-data cell".into(),
            obstacle_id: None,
        });
    }
    Ok(())
}

/// The slope step at which the controllable angles are computed (0: every row's own slope;
/// the quasi-static test, costlier per query, shares rows of nearly equal slope).
fn slope_step_of(params: &PlanParams) -> f64 {
    match params.controllability {
        ControllabilityChoice::Coulomb { .. } => 0.0,
        ControllabilityChoice::QuasiStatic { .. } => QUASI_STATIC_SLOPE_STEP_RAD,
    }
}

/// The controllability test `params` choose.
fn test_of(params: &PlanParams) -> Result<Box<dyn Controllability>> {
    Ok(match params.controllability {
        ControllabilityChoice::Coulomb { mu } => Box::new(CoulombControllability::new(mu)?),
        ControllabilityChoice::QuasiStatic { mu } => {
            let mut rover = params.rover.clone();
            rover.wheel_friction = mu;
            Box::new(QuasiStaticControllability::new(&rover, Posture::default())?)
        }
    })
}

impl Planner {
    /// The planner for `dem`: its row planes and obstacles (Definitions 4.3–4.4) with `params`.
    pub fn new(dem: &Dem, params: PlanParams) -> Result<Self> {
        Self::new_with(dem, params, None)
    }

    /// [`Planner::new`] with the obstacle detection (the bulk of the work) reporting to
    /// `progress` (axel-terrain's [`ProgressHook`]: bands of rows done, of all); a `Break`
    /// from it stops the build with [`axel_terrain::TerrainError::Cancelled`].
    pub fn new_with(
        dem: &Dem,
        params: PlanParams,
        progress: Option<ProgressHook<'_>>,
    ) -> Result<Self> {
        params.validate()?;
        let model = TerrainModel::new(dem, &params.planes)?;
        let map = detect_obstacles_with(dem, &model, &params.detection, progress)?;
        Self::from_parts(dem, &model, map, params)
    }

    /// The planner from planes and obstacles already computed on `dem`.
    pub fn from_parts(
        dem: &Dem,
        model: &TerrainModel,
        map: ObstacleMap,
        params: PlanParams,
    ) -> Result<Self> {
        params.validate()?;
        let terrain = Terrain::new(dem, model, &map)?;
        let holes = TetherHoles::new(&terrain, &map, params.snag_height_m)?;
        let limits = AngleLimits::new(&terrain, test_of(&params)?.as_ref(), slope_step_of(&params));
        Ok(Self {
            params,
            terrain: Arc::new(terrain),
            map: Arc::new(map),
            holes: Arc::new(holes),
            limits,
        })
    }

    /// The planner on the same DEM with other options, sharing what they leave unchanged:
    /// with the same planes and detection it keeps this planner's terrain and obstacles
    /// (the bulk of [`Planner::new`]'s work), with the same snag height its tether holes too,
    /// and recomputes the controllable angles only. A sweep over μ, the tether's length or
    /// the rover builds one planner and derives the others. With other planes or detection
    /// it builds anew from the DEM, as [`Planner::new`] does.
    pub fn with_params(&self, params: PlanParams) -> Result<Self> {
        params.validate()?;
        if params.planes != self.params.planes || params.detection != self.params.detection {
            return Self::new(self.terrain.dem(), params);
        }
        let holes = if params.snag_height_m == self.params.snag_height_m {
            Arc::clone(&self.holes)
        } else {
            Arc::new(TetherHoles::new(
                &self.terrain,
                &self.map,
                params.snag_height_m,
            )?)
        };
        let limits = AngleLimits::new(
            &self.terrain,
            test_of(&params)?.as_ref(),
            slope_step_of(&params),
        );
        Ok(Self {
            params,
            terrain: Arc::clone(&self.terrain),
            map: Arc::clone(&self.map),
            holes,
            limits,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PlanParams {
        &self.params
    }

    /// The tether holes (what can hold a taut tether) beside the rover obstacles of
    /// [`Planner::terrain`].
    pub fn tether_holes(&self) -> &TetherHoles {
        &self.holes
    }

    /// The obstacles detected.
    pub fn obstacles(&self) -> &ObstacleMap {
        &self.map
    }

    /// The DEM's georeference (DEM frame → its CRS), for outputs in map coordinates.
    pub fn map_frame(&self) -> &axel_terrain::MapFrame {
        self.map.map_frame()
    }

    /// The terrain as the planner reads it.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// Each row's controllable tether angles.
    pub fn angle_limits(&self) -> &AngleLimits {
        &self.limits
    }

    /// A controllability test of this planner's choice, for one-off questions.
    pub fn controllability(&self) -> Result<Box<dyn Controllability>> {
        test_of(&self.params)
    }

    fn check_point(&self, p: Pt, what: &'static str) -> Result<(usize, usize)> {
        let t = &self.terrain;
        let Some((c, r)) = t.cell_of(p) else {
            return Err(off_grid(
                what,
                p,
                t.origin_m(),
                t.cell_m(),
                (t.width(), t.height()),
            ));
        };
        if t.blocked(c, r) {
            let id = self.map.label(c, r).unwrap_or(0);
            let obstacle = self.map.obstacle(id);
            let by = match obstacle {
                Some(o) => format!("obstacle {} ({})", o.id, o.class.as_str()),
                None => "a no-data cell".into(),
            };
            return Err(PlanError::PointBlocked {
                what,
                x: p[0],
                y: p[1],
                by,
                obstacle_id: obstacle.map(|o| o.id),
            });
        }
        Ok((c, r))
    }

    fn region_and_btm(&self, anchor: Pt, goal: Pt) -> Result<(Region, Btm)> {
        let region = traced_region(
            &self.terrain,
            &self.holes,
            anchor,
            goal,
            self.params.outline_tolerance_m,
            self.params.min_hole_area_m2,
        )?;
        let btm = region.triangulate()?;
        Ok((region, btm))
    }

    /// The sleeve search of this planner over `btm`: corridors unless `all_classes`, no sleeve
    /// longer than the tether, and no SHP segment past whose far end the rover could never hold
    /// the tether's direction ([`Planner::segment_filter`]).
    ///
    /// For a plan (`for_plan`), sleeves whose last tether vertex cannot hold the goal are dropped
    /// inside the search too ([`LastVertexFilter`]): the planner would reject each of them, and
    /// their number grows exponentially with the small obstacles they pass.
    pub(crate) fn search<'b>(
        &self,
        btm: &'b Btm,
        anchor: Pt,
        goal: Pt,
        for_plan: bool,
    ) -> Result<SleeveSearch<&'b Btm>> {
        let opts = SleeveSearchOptions {
            max_expansions: self.params.max_expansions,
            corridors: !self.params.all_classes,
            max_length_m: self.params.tether_length_m,
        };
        let t = &self.terrain;
        let (r0, r1) = band_rows((t.origin_m()[1], t.cell_m()[1], t.height()), anchor, goal);
        let search = btm
            .sleeves_with(anchor, goal, opts)?
            .with_segment_filter(self.segment_filter(r0, r1));
        Ok(match self.last_vertex_filter(btm, anchor, goal) {
            Some(filter) if for_plan => search.with_last_vertex_filter(filter),
            _ => search,
        })
    }

    /// The corridors of [`Planner::search`] (every class with `all_classes`).
    fn corridors<'b>(
        &self,
        btm: &'b Btm,
        anchor: Pt,
        goal: Pt,
        for_plan: bool,
    ) -> Result<Corridors<'b, &'b Btm>> {
        let gap = if self.params.all_classes {
            0.0
        } else {
            self.params.min_distinctness_m
        };
        Ok(Corridors::new(
            self.search(btm, anchor, goal, for_plan)?,
            btm,
            gap,
            self.distinctness_step_m(),
        ))
    }

    /// Sampling step of the distinctness (Hausdorff distance): half a cell.
    fn distinctness_step_m(&self) -> f64 {
        0.5 * self.terrain.cell_m()[0].min(self.terrain.cell_m()[1])
    }

    /// The test of an SHP segment a → b the search fixes: b becomes a tether vertex only when the
    /// rover crosses the ray from a through b beyond b, its tether then pointing straight back
    /// along it; if on every row that ray crosses inside the band (rows `r0..=r1`) Eq. 4.41 (or
    /// the chosen test) refuses that direction by more than a cell's worth of angle, no sleeve
    /// through a → b can be driven, and the search drops them all.
    fn segment_filter(&self, r0: usize, r1: usize) -> SegmentFilter {
        let t = &self.terrain;
        let limits = self.limits.clone();
        let slopes: Vec<f64> = (0..t.height()).map(|r| t.slope_rad(r)).collect();
        let (o, c) = (t.origin_m(), t.cell_m());
        let half_diag = 0.5 * c[0].hypot(c[1]);
        let (x_lo, x_hi) = (o[0] - 0.5 * c[0], o[0] + (t.width() as f64 - 0.5) * c[0]);
        let (y_lo, y_hi) = (
            o[1] + (r0 as f64 - 0.5) * c[1],
            o[1] + (r1 as f64 + 0.5) * c[1],
        );
        let row_of = move |y: f64| (((y - o[1]) / c[1] + 0.5).floor().max(0.0) as usize).min(r1);
        std::sync::Arc::new(move |a: Pt, b: Pt| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            if len == 0.0 {
                return true;
            }
            // Where the ray from b leaves the band.
            let exit = |p: f64, d: f64, lo: f64, hi: f64| {
                if d > 0.0 {
                    (hi - p) / d
                } else if d < 0.0 {
                    (lo - p) / d
                } else {
                    f64::INFINITY
                }
            };
            let s = exit(b[0], dx, x_lo, x_hi)
                .min(exit(b[1], dy, y_lo, y_hi))
                .max(0.0);
            let (ra, rb) = (row_of(b[1]).max(r0), row_of(b[1] + s * dy).max(r0));
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            (lo..=hi).any(|row| {
                let alpha = slopes[row];
                let theta = tether_angle_on_slope(alpha, [-dx, -dy]);
                let slack = (half_diag / len).atan() / alpha.cos() + 1e-6;
                theta.abs() - limits.limit_toward(row, theta) <= slack
            })
        })
    }

    /// The BTM of the region [`Planner::plan`] triangulates for `anchor` and `goal` (what a
    /// replan updates locally, [`Planner::replan_in`]).
    pub fn region_btm(&self, anchor: Pt, goal: Pt) -> Result<Btm> {
        Ok(self.region_and_btm(anchor, goal)?.1)
    }

    /// One sleeve of the loop on its own, for a replan ([`crate::replan`]): [`Planner::check_sleeve`]
    /// with the descent starting at `descent_from` (DEM frame) instead of the anchor and
    /// `extra_blocked` cells (obstacles seen on the way) taken from the rover's free ground.
    pub(crate) fn try_sleeve(
        &self,
        btm: &Btm,
        sleeve: &Sleeve,
        rank: usize,
        descent_from: Pt,
        extra_blocked: &[(usize, usize)],
    ) -> Result<std::result::Result<Plan, Failure>> {
        let from_cell = self.check_point(descent_from, "rover")?;
        let shp = sleeve.shp(btm)?;
        let check = SleeveCheck {
            btm,
            sleeve,
            shp: &shp,
            rank,
            from_cell,
            extra_blocked,
        };
        self.check_sleeve(&check, &mut PlanTimings::default(), &mut |_| {})
    }

    /// The planner's checks of one sleeve, in order: the goal's pre-check from the SHP alone,
    /// the reachable-set grid, the passability walk, then the round trip with its tensions;
    /// the plan, or the first failure. Adds each stage's seconds to `timings`.
    fn check_sleeve(
        &self,
        check: &SleeveCheck<'_>,
        timings: &mut PlanTimings,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<std::result::Result<Plan, Failure>> {
        let SleeveCheck {
            btm,
            sleeve,
            shp,
            rank,
            from_cell,
            extra_blocked,
        } = *check;
        let anchor_cell = self.check_point(sleeve.start, "anchor")?;
        let goal_cell = self.check_point(sleeve.end, "goal")?;
        let t1 = Instant::now();
        if let Some(failure) = self.goal_check(shp, sleeve.end, goal_cell) {
            timings.reach_s += t1.elapsed().as_secs_f64();
            return Ok(Err(failure));
        }
        let mut grid = ReachGrid::new(
            btm,
            &sleeve.triangles,
            sleeve.start,
            &self.terrain,
            &self.limits,
            self.params.tether_length_m,
        )?;
        for &(c, r) in extra_blocked {
            if let Some(i) = grid.index(c, r) {
                grid.flags[i] &= !crate::reach::FREE;
            }
        }
        let walked = self.walk_sleeve(&grid, anchor_cell, goal_cell);
        timings.reach_s += t1.elapsed().as_secs_f64();
        let walked = match walked {
            Ok(w) => w,
            Err(failure) => return Ok(Err(failure)),
        };
        progress(Stage::Paths);
        let t2 = Instant::now();
        let trip = self.round_trip(
            btm,
            sleeve,
            shp,
            &grid,
            &walked,
            [anchor_cell, from_cell, goal_cell],
            rank,
        );
        timings.paths_s += t2.elapsed().as_secs_f64();
        trip
    }

    /// The `k` best sleeves from `anchor` to `goal` with their SHPs (§4.5.3–4.5.4, Fig. 4.19).
    pub fn sleeves(&self, anchor: Pt, goal: Pt, k: usize) -> Result<SleeveSet> {
        self.check_point(anchor, "anchor")?;
        self.check_point(goal, "goal")?;
        let (region, btm) = self.region_and_btm(anchor, goal)?;
        let mut corridors = self.corridors(&btm, anchor, goal, false)?;
        let (mut sleeves, mut shps, mut distinctness_m) = (Vec::new(), Vec::new(), Vec::new());
        while sleeves.len() < k {
            let Some(c) = corridors.next_corridor()? else {
                break;
            };
            sleeves.push(c.sleeve);
            shps.push(c.shp);
            distinctness_m.push(c.distinctness_m);
        }
        let search = corridors.status();
        Ok(SleeveSet {
            distinctness_m,
            region: region.report(),
            tether_holes: self.holes.counts(),
            btm,
            sleeves,
            shps,
            search,
        })
    }

    /// The anchor reachable-set grid of sleeve `index` of `set` (from [`Planner::sleeves`]).
    pub fn reach_grid(&self, set: &SleeveSet, index: usize) -> Result<ReachGrid> {
        let sleeve = set.sleeves.get(index).ok_or(PlanError::InvalidParameter {
            name: "index",
            value: index as f64,
            reason: "no sleeve with that rank in the set",
        })?;
        ReachGrid::new(
            &set.btm,
            &sleeve.triangles,
            sleeve.start,
            &self.terrain,
            &self.limits,
            self.params.tether_length_m,
        )
    }

    /// A round trip from `anchor` to `goal` (DEM frame, metres), or
    /// [`PlanError::Infeasible`] with every sleeve's failure.
    pub fn plan(&self, anchor: Pt, goal: Pt) -> Result<Plan> {
        self.plan_with_progress(anchor, goal, &mut |_| {})
    }

    /// [`Planner::plan`], reporting each stage to `progress`.
    pub fn plan_with_progress(
        &self,
        anchor: Pt,
        goal: Pt,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Plan> {
        let t_start = Instant::now();
        let mut timings = PlanTimings::default();
        let anchor_cell = self.check_point(anchor, "anchor")?;
        let goal_cell = self.check_point(goal, "goal")?;
        progress(Stage::Region);
        let (_, btm) = self.region_and_btm(anchor, goal)?;
        timings.region_s = t_start.elapsed().as_secs_f64();
        let mut search = self.corridors(&btm, anchor, goal, true)?;
        let mut verdicts = Vec::new();
        let mut rank = 0;
        // Sleeves sharing the anchors where a better one's walk failed wait here until the
        // search has nothing else ([`crate::deferral`]).
        let mut order = Deferrer::default();
        let status_of = |search: &Corridors<'_, &Btm>, deferred: usize| SearchStatus {
            deferred_sharing_failure: deferred,
            ..search.status()
        };
        while rank < self.params.max_sleeves {
            let t0 = Instant::now();
            let next = order.next(|c: &Corridor| &c.shp, &mut || search.next_corridor())?;
            let Some(Corridor {
                sleeve,
                shp,
                distinctness_m,
            }) = next
            else {
                break;
            };
            timings.sleeves_s += t0.elapsed().as_secs_f64();
            progress(Stage::Sleeve { rank });
            let verdict = |failure| SleeveVerdict {
                rank,
                shp_length_m: shp.length_m,
                anchors: shp.anchors.iter().map(|a| a.point).collect(),
                distinctness_m,
                failure,
            };
            let check = SleeveCheck {
                btm: &btm,
                sleeve: &sleeve,
                shp: &shp,
                rank,
                from_cell: anchor_cell,
                extra_blocked: &[],
            };
            match self.check_sleeve(&check, &mut timings, progress)? {
                Ok(mut plan) => {
                    timings.total_s = t_start.elapsed().as_secs_f64();
                    plan.timings = timings;
                    plan.rejected = verdicts;
                    plan.search = Some(status_of(&search, order.deferred()));
                    return Ok(plan);
                }
                Err(failure) => {
                    order.record(&shp, &failure);
                    verdicts.push(verdict(failure));
                }
            }
            rank += 1;
        }
        let status = status_of(&search, order.deferred());
        // When the search's filters left nothing to examine, say why the shortest sleeve fails.
        let shortest = if verdicts.is_empty() {
            drop(search);
            self.shortest_failure(&btm, anchor, goal, goal_cell)?
        } else {
            None
        };
        Err(PlanError::Infeasible(Box::new(Infeasibility {
            anchor,
            goal,
            sleeves_considered: verdicts.len(),
            search_exhausted: status.exhausted,
            verdicts,
            search: Some(status),
            shortest,
        })))
    }

    /// The shortest sleeve over `btm` (no goal filter) with the failure its SHP alone proves at
    /// the goal, `None` when there is no sleeve or the grid would have to decide.
    fn shortest_failure(
        &self,
        btm: &Btm,
        anchor: Pt,
        goal: Pt,
        goal_cell: (usize, usize),
    ) -> Result<Option<SleeveVerdict>> {
        let opts = SleeveSearchOptions {
            max_expansions: self.params.max_expansions,
            corridors: true,
            max_length_m: f64::INFINITY,
        };
        let Some(sleeve) = btm.sleeves_with(anchor, goal, opts)?.next() else {
            return Ok(None);
        };
        let shp = sleeve.shp(btm)?;
        Ok(self
            .goal_check(&shp, goal, goal_cell)
            .map(|failure| SleeveVerdict {
                rank: 0,
                shp_length_m: shp.length_m,
                anchors: shp.anchors.iter().map(|a| a.point).collect(),
                distinctness_m: None,
                failure,
            }))
    }

    /// The failure at the goal of a sleeve whose SHP is `shp` that its SHP alone proves (the
    /// goal's tether angle from the last tether vertex beyond the controllable limit, or the
    /// tether too short), without a grid — what the loop prunes with, and what the search's
    /// last-vertex filter drops sleeves for. `None`: the grid has to decide.
    pub fn goal_failure(&self, shp: &Shp, goal: Pt) -> Result<Option<Failure>> {
        let cell = self.check_point(goal, "goal")?;
        Ok(self.goal_check(shp, goal, cell))
    }

    /// [`Planner::goal_failure`] for a goal already located. Conservative: the grid answers for
    /// the goal's cell centre, up to half a cell from the goal, so a failure counts only when it
    /// exceeds what that half cell can change (the angle by atan(½ diagonal / distance to the
    /// last tether vertex), the length by the half diagonal); closer calls go to the grid.
    fn goal_check(&self, shp: &Shp, goal: Pt, goal_cell: (usize, usize)) -> Option<Failure> {
        let t = &self.terrain;
        let half_diag = 0.5 * t.cell_m()[0].hypot(t.cell_m()[1]);
        let mut z = t.height_at(shp.path[0]);
        let mut len3 = 0.0;
        for w in shp.path.windows(2) {
            let z1 = t.height_at(w[1]);
            len3 += norm(dist(w[0], w[1]), z1 - z);
            z = z1;
        }
        if len3 > self.params.tether_length_m + half_diag {
            return Some(Failure::TetherTooShort {
                needed_m: len3,
                limit_m: self.params.tether_length_m,
            });
        }
        let last = shp.path[shp.path.len() - 2];
        let (miss, theta, lim) = self.goal_miss(last, goal, goal_cell.1)?;
        (miss > 0.0).then(|| Failure::GoalNotControllable {
            anchor_index: shp.anchors.len(),
            tether_angle_deg: theta.to_degrees(),
            theta_max_deg: lim.to_degrees(),
            miss_deg: if lim < 0.0 {
                theta.abs().to_degrees()
            } else {
                (theta.abs() - lim).to_degrees()
            },
        })
    }

    /// How far the goal's tether angle from `last` (its last tether vertex) misses the
    /// controllable limit on the goal's row beyond what half a cell can change (the angle by
    /// atan(½ diagonal / distance), and the in-plane angle by 1 / cos α more): `(miss, θ, limit)`
    /// in radians, `miss > 0` a certain failure; `None` within two cells of the goal, where the
    /// grid decides.
    fn goal_miss(&self, last: Pt, goal: Pt, row: usize) -> Option<(f64, f64, f64)> {
        let t = &self.terrain;
        let half_diag = 0.5 * t.cell_m()[0].hypot(t.cell_m()[1]);
        let d = dist(last, goal);
        if d <= 4.0 * half_diag {
            return None;
        }
        let theta = t.tether_angle_rad(row, goal, last);
        let lim = self.limits.limit_toward(row, theta);
        let slack = (half_diag / d).atan() / t.slope_rad(row).cos() + 1e-6;
        Some((theta.abs() - lim - slack, theta, lim))
    }

    /// The last tether vertices from which the goal can be held (see [`Planner::goal_miss`]).
    fn last_vertex_filter(&self, btm: &Btm, anchor: Pt, goal: Pt) -> Option<LastVertexFilter> {
        let (_, row) = self.terrain.cell_of(goal)?;
        let ok = |p: Pt| {
            self.goal_miss(p, goal, row)
                .is_none_or(|(miss, _, _)| miss <= 0.0)
        };
        Some(LastVertexFilter {
            vertices: btm.points().iter().map(|&p| ok(p)).collect(),
            start: ok(anchor),
        })
    }

    /// The passability walk of one sleeve's grid.
    fn walk_sleeve(
        &self,
        grid: &ReachGrid,
        anchor_cell: (usize, usize),
        goal_cell: (usize, usize),
    ) -> std::result::Result<crate::passability::Walk, Failure> {
        let in_sleeve = |c: (usize, usize)| {
            grid.index(c.0, c.1)
                .filter(|&i| grid.flags[i] & crate::reach::IN_SLEEVE != 0)
        };
        let Some(g) = in_sleeve(goal_cell) else {
            return Err(Failure::GoalBlocked);
        };
        let Some(a) = in_sleeve(anchor_cell) else {
            return Err(Failure::NoReturn {
                reachable_cells: 0,
                miss_deg: None,
            });
        };
        walk(grid, &self.limits, g, a, self.params.tether_length_m)
    }

    /// The descent and ascent in a sleeve that passed the walk, as a [`Plan`] (its `rejected`
    /// list left empty), or the tension's [`Failure::OverRating`]. `cells` are the anchor's,
    /// the descent's start (the anchor's, or a replanning rover's: [`crate::replan`]) and the
    /// goal's.
    fn round_trip(
        &self,
        btm: &Btm,
        sleeve: &Sleeve,
        shp: &Shp,
        grid: &ReachGrid,
        walked: &crate::passability::Walk,
        cells: [(usize, usize); 3],
        rank: usize,
    ) -> Result<std::result::Result<Plan, Failure>> {
        let [anchor_cell, from_cell, goal_cell] = cells;
        let a = grid.index(anchor_cell.0, anchor_cell.1).unwrap_or(0);
        let from = grid.index(from_cell.0, from_cell.1).unwrap_or(a);
        let g = grid.index(goal_cell.0, goal_cell.1).unwrap_or(0);
        let ascent_mask = walked.union_mask(grid);
        let usable = |i: usize| grid.flags[i] & USABLE == USABLE;
        let (descent_mask, descent_cells) = flood_mask(grid, &[a], usable);
        let window = Window {
            cols: grid.cols,
            rows: grid.rows,
            origin_m: self.terrain.cell_centre(grid.col0, grid.row0),
            cell_m: self.terrain.cell_m(),
        };
        let cost = self.params.path_cost;
        let no_path = || PlanError::InvalidGeometry {
            what: "no grid path inside a reachable set the walk connected",
        };
        if !descent_mask[from] {
            // A replanning rover outside the anchor's safe set: no descent from there.
            return Ok(Err(Failure::NoReturn {
                reachable_cells: descent_cells,
                miss_deg: None,
            }));
        }
        // The two paths are independent: found side by side.
        let (descent_line, ascent_line) = rayon::join(
            || find_path(&window, &descent_mask, from, g, cost),
            || find_path(&window, &ascent_mask, g, a, cost),
        );
        let (descent_line, ascent_line) = (
            descent_line.ok_or_else(no_path)?,
            ascent_line.ok_or_else(no_path)?,
        );
        let mut warnings = Vec::new();
        let descent = self.waypoints(grid, walked, &descent_line, &mut warnings);
        let ascent = self.waypoints(grid, walked, &ascent_line, &mut warnings);
        let length = |p: &[Pt]| p.windows(2).map(|s| dist(s[0], s[1])).sum::<f64>();
        let both = || descent.iter().chain(&ascent);
        let max_tension_n = both().filter_map(|w| w.tension_n).fold(0.0, f64::max);
        let max_anchor_tension_n = both()
            .filter_map(|w| w.anchor_tension_n)
            .fold(0.0, f64::max);
        let rating_n = self.params.rover.tether_rating;
        let worst = max_tension_n.max(max_anchor_tension_n);
        if worst > rating_n {
            return Ok(Err(Failure::OverRating {
                max_tension_n: worst,
                rating_n,
            }));
        }
        let max_tether_length_m = both().map(|w| w.tether_length_m).fold(0.0, f64::max);
        let mut classes = vec![ReachRaster::OUTSIDE; grid.flags.len()];
        for (i, c) in classes.iter_mut().enumerate() {
            if grid.flags[i] & crate::reach::IN_SLEEVE != 0 {
                *c = if descent_mask[i] {
                    ReachRaster::DESCENT
                } else {
                    ReachRaster::SLEEVE
                };
            }
        }
        // The ascent sets are nested (C_j ⊆ C_{j−1}): a cell's class is its deepest one.
        for (j, set) in walked.sets().enumerate() {
            for &i in set {
                classes[i] = ReachRaster::ascent(j);
            }
        }
        // The goal's taut tether through the chain, for each anchor's wrap angle.
        let mut tether: Vec<Pt> = walked
            .chain
            .iter()
            .map(|&n| grid.map.node(n).point)
            .collect();
        tether.push(sleeve.end);
        let intermediate_anchors = walked.chain[1..]
            .iter()
            .zip(walked.sets().skip(1))
            .enumerate()
            .map(|(j, (&n, set))| {
                let node = grid.map.node(n);
                let known = shp.anchors.iter().find(|x| x.vertex == node.vertex);
                let obstacle_id = btm
                    .vertex_obstacle
                    .get(node.vertex as usize)
                    .copied()
                    .flatten();
                let wrap_rad = tether_turning_rad(&tether[j..j + 3]);
                let height_m = obstacle_id.and_then(|id| self.holes.holding_height_m(id));
                PlanAnchor {
                    point: node.point,
                    obstacle_id,
                    side: known.map(|x| x.side),
                    reachable_cells: set.len(),
                    wrap_deg: wrap_rad.to_degrees(),
                    height_above_plane_m: height_m,
                    snag_risk: height_m.map(|h| snag_risk(wrap_rad, h, self.holes.snag_height_m())),
                }
            })
            .collect();
        Ok(Ok(Plan {
            feasible: true,
            anchor: sleeve.start,
            goal: sleeve.end,
            sleeve_rank: rank,
            sleeves_considered: rank + 1,
            sleeve_triangles: sleeve.triangles.iter().map(|&t| btm.tri_pts(t)).collect(),
            shp: shp.path.clone(),
            shp_length_m: shp.length_m,
            intermediate_anchors,
            descent_length_m: length(&descent_line),
            ascent_length_m: length(&ascent_line),
            descent,
            ascent,
            max_tension_n,
            max_anchor_tension_n,
            tether_rating_n: rating_n,
            max_tether_length_m,
            reach: ReachSummary {
                sleeve_cells: grid.cells_in_sleeve(),
                usable_cells: grid.usable_cells(),
                descent_cells,
                ascent_cells: ascent_mask.iter().filter(|&&b| b).count(),
            },
            rejected: Vec::new(),
            search: None,
            warnings,
            timings: PlanTimings::default(),
            reach_raster: ReachRaster {
                window: grid.window(),
                classes,
            },
        }))
    }

    /// Waypoints every `waypoint_spacing_m` along `line` (its vertices kept), each with its
    /// taut tether read from `grid` and its predicted tension.
    fn waypoints(
        &self,
        grid: &ReachGrid,
        walked: &crate::passability::Walk,
        line: &[Pt],
        warnings: &mut Vec<String>,
    ) -> Vec<Waypoint> {
        let spacing = self.params.waypoint_spacing_m;
        let mut pts = vec![line[0]];
        for s in line.windows(2) {
            let n = (dist(s[0], s[1]) / spacing).ceil().max(1.0) as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                pts.push([
                    s[0][0] + t * (s[1][0] - s[0][0]),
                    s[0][1] + t * (s[1][1] - s[0][1]),
                ]);
            }
        }
        let rover = &self.params.rover;
        let mut unbalanced = 0usize;
        let out: Vec<Waypoint> = pts
            .iter()
            .filter_map(|&p| {
                let (c, r) = self.terrain.cell_of(p)?;
                let i = grid.index(c, r)?;
                let n = grid.node[i];
                if n == u32::MAX {
                    return None;
                }
                let node = grid.map.node(n);
                let z = self.terrain.height_at(p);
                let z_anchor = self.terrain.height_at(node.point);
                let h = dist(p, node.point);
                let theta = if n == 0 && h <= 0.5 * self.terrain.cell_m()[0] {
                    0.0
                } else {
                    self.terrain.tether_angle_rad(r, p, node.point)
                };
                let slope = self.terrain.slope_rad(r);
                let chord = (z_anchor - z).atan2(h.max(1e-9));
                let tension = predicted_tension(rover, slope, theta, chord);
                if tension.is_none() {
                    unbalanced += 1;
                }
                let mut tether: Vec<Pt> = grid
                    .map
                    .chain_to(n)
                    .iter()
                    .map(|&k| grid.map.node(k).point)
                    .collect();
                tether.push(p);
                let turning = tether_turning_rad(&tether);
                let anchor_tension =
                    tension.map(|t| t * capstan_factor(self.params.tether_friction, turning));
                Some(Waypoint {
                    point: p,
                    z_m: z,
                    anchor_index: walked.chain.iter().position(|&x| x == n),
                    anchor_point: node.point,
                    tether_length_m: grid.node_len3_m[n as usize] + norm(h, z - z_anchor),
                    tether_angle_deg: theta.to_degrees(),
                    slope_deg: slope.to_degrees(),
                    tension_n: tension,
                    anchor_tension_n: anchor_tension,
                    tether_turning_deg: turning.to_degrees(),
                    tension_margin_n: tension
                        .zip(anchor_tension)
                        .map(|(t, ta)| rover.tether_rating - t.max(ta)),
                })
            })
            .collect();
        if unbalanced > 0 {
            warnings.push(format!(
                "{unbalanced} waypoint(s) where the static tension model has no equilibrium (tension_n null)"
            ));
        }
        out
    }
}

/// The default tether length, metres (see [`PlanParams::tether_length_m`]).
pub const DEFAULT_TETHER_LENGTH_M: f64 = 4500.0;

/// Slope rounding of the quasi-static test's angle table, radians (0.05°: far below the
/// terrain model's accuracy, and a few hundred solver calls instead of one per row).
const QUASI_STATIC_SLOPE_STEP_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;
