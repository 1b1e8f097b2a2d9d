//! Every parameter of a plan ([`PlanParams`], with the §4.7 defaults and their checks) and the
//! controllability test they choose ([`ControllabilityChoice`]: Eq. 4.41 or the quasi-static
//! model), made into an axel-dyn test.
//!
//! Entry points: [`PlanParams`], [`PlanParams::validate`], [`ControllabilityChoice`],
//! [`DEFAULT_TETHER_LENGTH_M`], [`DEFAULT_MIN_DISTINCTNESS_M`].
//!
//! May touch: axel-terrain (detection and plane parameters), axel-dyn (the rover, the
//! controllability tests), [`crate::paths`]'s `PathCost`, [`crate::world`]'s snag height,
//! axel-geom's search options, `crate::error`.

use axel_dyn::{
    Controllability, CoulombControllability, MOON_GRAVITY, Posture, QuasiStaticControllability,
    Rover,
};
use axel_geom::SleeveSearchOptions;
use axel_terrain::{DetectionParams, PlaneParams};
use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};
use crate::paths::PathCost;
use crate::world::DEFAULT_SNAG_HEIGHT_M;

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
    /// Docking distance, metres: the rover has reached its anchor when it stands within this
    /// distance of it (on a cell whose tether runs straight to the anchor), and the rover
    /// docked there holds whatever the angle (it is at the anchor). `None`: the rover's
    /// length (caster tip to wheel front, `caster_length + wheel_radius`, 1.13 m for Axel 2),
    /// and never less than half a cell's diagonal, so that an anchor anywhere in a cell, its
    /// corners included, has a cell within reach. See [`PlanParams::docking_m`].
    #[serde(default)]
    pub docking_distance_m: Option<f64>,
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
            docking_distance_m: None,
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
    /// The docking distance on cells of `cell_m` = `[x, y]` metres (see
    /// [`PlanParams::docking_distance_m`]): the parameter or the rover's length, at least
    /// half the cell's diagonal.
    pub fn docking_m(&self, cell_m: [f64; 2]) -> f64 {
        let rover_length = self.rover.caster_length + self.rover.wheel_radius;
        self.docking_distance_m
            .unwrap_or(rover_length)
            .max(0.5 * cell_m[0].hypot(cell_m[1]) * (1.0 + 1e-9))
    }

    /// Checks what depends on the DEM's cells `cell_m` = `[x, y]` metres: a docking distance
    /// given below half a cell's diagonal is refused (an anchor on a cell's corner would have
    /// no cell centre within reach; the default is raised to it instead).
    pub fn validate_for_cells(&self, cell_m: [f64; 2]) -> Result<()> {
        match self.docking_distance_m {
            Some(d) if d < 0.5 * cell_m[0].hypot(cell_m[1]) => Err(PlanError::InvalidParameter {
                name: "docking_distance_m",
                value: d,
                reason: "is below half a cell's diagonal: an anchor on a cell corner would have no cell within reach",
            }),
            _ => Ok(()),
        }
    }

    /// Checks every number (finite, in range).
    pub fn validate(&self) -> Result<()> {
        if let Some(d) = self.docking_distance_m
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(PlanError::InvalidParameter {
                name: "docking_distance_m",
                value: d,
                reason: "must be finite and >= 0",
            });
        }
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

/// The slope step at which the controllable angles are computed (0: every row's own slope;
/// the quasi-static test, costlier per query, shares rows of nearly equal slope).
pub(crate) fn slope_step_of(params: &PlanParams) -> f64 {
    match params.controllability {
        ControllabilityChoice::Coulomb { .. } => 0.0,
        ControllabilityChoice::QuasiStatic { .. } => QUASI_STATIC_SLOPE_STEP_RAD,
    }
}

/// The rover's footprint `[length, track width]`, metres, over which the local planes are
/// fitted: caster tip to wheel front along its heading, the wheel base across.
pub(crate) fn footprint_of(params: &PlanParams) -> [f64; 2] {
    let r = &params.rover;
    [r.caster_length + r.wheel_radius, r.wheel_base]
}

/// The controllability test `params` choose.
pub(crate) fn test_of(params: &PlanParams) -> Result<Box<dyn Controllability>> {
    Ok(match params.controllability {
        ControllabilityChoice::Coulomb { mu } => Box::new(CoulombControllability::new(mu)?),
        ControllabilityChoice::QuasiStatic { mu } => {
            let mut rover = params.rover.clone();
            rover.wheel_friction = mu;
            Box::new(QuasiStaticControllability::new(&rover, Posture::default())?)
        }
    })
}

/// The default tether length, metres (see [`PlanParams::tether_length_m`]).
pub const DEFAULT_TETHER_LENGTH_M: f64 = 4500.0;

/// Slope rounding of the quasi-static test's angle table, radians (0.05°: far below the
/// terrain model's accuracy, and a few hundred solver calls instead of one per row).
const QUASI_STATIC_SLOPE_STEP_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;
