//! The planner over one terrain, built once: the row planes and obstacles of a DEM
//! (axel-terrain), the terrain as the planner reads it, the tether holes and each row's
//! controllable tether angles; derived planners sharing them; the checks that a point given by
//! a user lies on the grid, on ground the rover can stand on.
//!
//! Entry points: [`Planner::new`], [`Planner::new_with`], [`Planner::new_on_model`],
//! [`Planner::from_parts`],
//! [`Planner::with_params`], the accessors, [`Planner::clear_memo`],
//! [`check_point_in_dem`].
//!
//! May touch: axel-terrain (planes, detection), axel-dyn (through [`super::params`]),
//! [`crate::world`], `crate::error`.

use std::sync::Arc;
use std::time::Instant;

use axel_dyn::Controllability;
use axel_geom::Pt;
use axel_terrain::{Dem, ObstacleMap, ProgressHook, TerrainModel, detect_obstacles_with};

use super::memo::PlanMemo;
use super::params::{PlanParams, footprint_of, slope_step_of, test_of};
use crate::error::{PlanError, Result};
use crate::world::{AngleLimits, Terrain, TetherHoles, cell_of};

/// The planner over one terrain: the planes, obstacles and controllable angles, built once;
/// [`Planner::plan`] then answers any anchor and goal.
#[derive(Debug, Clone)]
pub struct Planner {
    pub(super) params: PlanParams,
    // Shared (not copied) by the planners [`Planner::with_params`] derives from this one.
    pub(super) terrain: Arc<Terrain>,
    pub(super) map: Arc<ObstacleMap>,
    pub(super) holes: Arc<TetherHoles>,
    pub(super) limits: AngleLimits,
    pub(super) build_timings: BuildTimings,
    /// What the last plan leaves for the next calls (its region's BTM, its chosen grid: the
    /// same answers, sooner; [`super::memo`]); shared by clones, which have the same
    /// parameters, and new for [`Planner::with_params`].
    pub(super) memo: Arc<PlanMemo>,
}

/// Wall-clock seconds of each stage of building a [`Planner`] (a stage a derived planner
/// shares with its parent keeps the parent's figure; `total_s` is this build's own).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BuildTimings {
    /// The row planes (§4.3).
    pub planes_s: f64,
    /// Obstacle detection (Definitions 4.3–4.4).
    pub detect_s: f64,
    /// The terrain as the planner reads it: masks, local planes, the tether surface.
    pub terrain_s: f64,
    /// The tether holes.
    pub holes_s: f64,
    /// The controllable angles.
    pub limits_s: f64,
    /// The whole build.
    pub total_s: f64,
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
    let Some((c, r)) = cell_of(p, origin, cell, dims) else {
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

/// The controllable angles of `params`' test on `terrain`: per row, and per cell (the 3-D
/// Coulomb test in closed form for Eq. 4.41).
fn limits_of(terrain: &Terrain, params: &PlanParams) -> Result<AngleLimits> {
    let coulomb = matches!(
        params.controllability,
        super::params::ControllabilityChoice::Coulomb { .. }
    );
    Ok(AngleLimits::new(
        terrain,
        test_of(params)?.as_ref(),
        slope_step_of(params),
        coulomb,
        params.controllability.mu(),
    ))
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
        params.validate_for_cells([dem.cell_x_m(), dem.cell_y_m()])?;
        let t0 = Instant::now();
        let model = TerrainModel::new(dem, &params.planes)?;
        let planes_s = t0.elapsed().as_secs_f64();
        let mut planner = Self::new_on_model(dem, &model, params, progress)?;
        let t = &mut planner.build_timings;
        t.planes_s = planes_s;
        t.total_s = t0.elapsed().as_secs_f64();
        Ok(planner)
    }

    /// [`Planner::new_with`] on row planes already built on `dem` (a caller that summarises
    /// the planes too builds them once); `model`'s parameters must be `params.planes`.
    ///
    /// # Errors
    /// [`PlanError::InvalidGeometry`] when `model` was built with other plane parameters, and
    /// as [`Planner::new_with`].
    pub fn new_on_model(
        dem: &Dem,
        model: &TerrainModel,
        params: PlanParams,
        progress: Option<ProgressHook<'_>>,
    ) -> Result<Self> {
        params.validate()?;
        if *model.params() != params.planes {
            return Err(PlanError::InvalidGeometry {
                what: "the terrain planes were built with other plane parameters than the plan's",
            });
        }
        let t1 = Instant::now();
        let map = detect_obstacles_with(dem, model, &params.detection, progress)?;
        let detect_s = t1.elapsed().as_secs_f64();
        let mut planner = Self::from_parts(dem, model, map, params)?;
        let t = &mut planner.build_timings;
        t.detect_s = detect_s;
        t.total_s = t1.elapsed().as_secs_f64();
        Ok(planner)
    }

    /// The planner from planes and obstacles already computed on `dem`.
    pub fn from_parts(
        dem: &Dem,
        model: &TerrainModel,
        map: ObstacleMap,
        params: PlanParams,
    ) -> Result<Self> {
        params.validate()?;
        params.validate_for_cells([dem.cell_x_m(), dem.cell_y_m()])?;
        let t0 = Instant::now();
        let terrain = Terrain::with_footprint(dem, model, &map, footprint_of(&params))?;
        let terrain_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let holes = TetherHoles::new(&terrain, &map, params.snag_height_m)?;
        let holes_s = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let limits = limits_of(&terrain, &params)?;
        let limits_s = t2.elapsed().as_secs_f64();
        Ok(Self {
            params,
            terrain: Arc::new(terrain),
            map: Arc::new(map),
            holes: Arc::new(holes),
            limits,
            memo: Arc::default(),
            build_timings: BuildTimings {
                terrain_s,
                holes_s,
                limits_s,
                total_s: t0.elapsed().as_secs_f64(),
                ..BuildTimings::default()
            },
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
        params.validate_for_cells(self.terrain.cell_m())?;
        if params.planes != self.params.planes || params.detection != self.params.detection {
            return Self::new(self.terrain.dem(), params);
        }
        let t0 = Instant::now();
        let mut timings = self.build_timings;
        let holes = if params.snag_height_m == self.params.snag_height_m {
            Arc::clone(&self.holes)
        } else {
            Arc::new(TetherHoles::new(
                &self.terrain,
                &self.map,
                params.snag_height_m,
            )?)
        };
        // Another rover footprint whose window differs refits the local planes only.
        let footprint = footprint_of(&params);
        let dem = self.terrain.dem();
        let half = axel_terrain::footprint_half_cells(
            footprint[0],
            footprint[1],
            [dem.cell_x_m(), dem.cell_y_m()],
        )?;
        let terrain = if half == self.terrain.local_half_cells() {
            Arc::clone(&self.terrain)
        } else {
            Arc::new(self.terrain.refit(footprint)?)
        };
        let t_limits = Instant::now();
        let limits = limits_of(&terrain, &params)?;
        timings.limits_s = t_limits.elapsed().as_secs_f64();
        timings.total_s = t0.elapsed().as_secs_f64();
        Ok(Self {
            params,
            terrain,
            map: Arc::clone(&self.map),
            holes,
            limits,
            build_timings: timings,
            memo: Arc::default(),
        })
    }

    /// The band of rows (first, last) a plan from `anchor` to `goal` (DEM frame) reads: the
    /// rows holding them, one more each side.
    pub fn band_rows(&self, anchor: Pt, goal: Pt) -> (usize, usize) {
        let t = self.terrain();
        crate::world::band_rows((t.origin_m()[1], t.cell_m()[1], t.height()), anchor, goal)
    }

    /// Forgets what the last plan left for the next calls — its region's BTM and its chosen
    /// reachable-set grid (the same answers either way): a benchmark's plan from nothing, or
    /// memory back after a plan.
    pub fn clear_memo(&self) {
        self.memo.clear();
    }

    /// Seconds per stage of this planner's build.
    pub fn build_timings(&self) -> &BuildTimings {
        &self.build_timings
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

    /// The cell of a point given by a user (`what`: "anchor", "goal", "rover"): on the grid,
    /// on ground the rover can stand on.
    pub(crate) fn check_point(&self, p: Pt, what: &'static str) -> Result<(usize, usize)> {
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
}
