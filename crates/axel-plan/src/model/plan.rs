//! The planner's result as plain data (serde): a feasible round trip ([`Plan`]) — the chosen
//! sleeve with a certificate another tool can check, the intermediate anchors, the descent and
//! ascent waypoints with their predicted tether tension, the reachable sets' sizes and the
//! statistics. When no sleeve admits one, the reasons are a [`super::Infeasibility`].
//!
//! Entry points: [`Plan`], [`Waypoint`], [`PlanAnchor`], [`ReachRaster`] (the reachable sets
//! as a cell raster, for pictures and arrays), [`snag_risk`].
//!
//! Frame: every point is in the DEM frame (x across, y down the rows, metres, as the anchor
//! and the goal are given); GeoJSON output converts to map coordinates.
//!
//! May touch: [`super::verdict`] (the rejected sleeves), axel-geom's `Side` and
//! `SearchStatus` (data only), serde.

use axel_geom::{SearchStatus, Side};
use serde::{Deserialize, Serialize};

use super::verdict::SleeveVerdict;

/// One waypoint of the descent or the ascent, with the taut tether and its predicted tension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    /// Position, metres (DEM frame).
    pub point: [f64; 2],
    /// Terrain height there, metres.
    pub z_m: f64,
    /// Index of the most immediate anchor (0 = a₀, `j` = the plan's `intermediate_anchors[j−1]`,
    /// or an obstacle corner the tether wraps only on the way: see `anchor_point`).
    pub anchor_index: Option<usize>,
    /// The most immediate anchor's position, metres.
    pub anchor_point: [f64; 2],
    /// Length of the taut tether from a₀, metres (3-D).
    pub tether_length_m: f64,
    /// Tether angle where it leaves the rover, in the rover's local tangent plane from up its
    /// fall line, degrees (Eq. 4.41's θ, on the local plane; see `local_slope_deg`), as the
    /// reachable-set grid judged the waypoint's cell (at its centre; 0 docked at a₀). This
    /// and the four fields after `slope_deg` are the grid's for that cell.
    pub tether_angle_deg: f64,
    /// Signed slope of the row's plane, degrees (negative: the terrain falls with y).
    pub slope_deg: f64,
    /// True slope of the local plane under the rover (least squares over its footprint),
    /// degrees.
    #[serde(default)]
    pub local_slope_deg: f64,
    /// The local up-slope (fall-line) direction, DEM frame, degrees from −y toward +x (0: up
    /// the rows, as on the thesis's wall).
    #[serde(default)]
    pub fall_line_deg: f64,
    /// The tether's elevation off the local tangent plane at the rover, degrees (0: lying on
    /// the ground; > 0 spanning a concave stretch through the air).
    #[serde(default)]
    pub tether_elevation_deg: f64,
    /// The largest controllable |θ| there (the 3-D Coulomb test, or the chosen test), degrees;
    /// negative where not even straight up-slope holds.
    #[serde(default)]
    pub theta_max_deg: f64,
    /// `theta_max_deg − |tether_angle_deg|`, degrees (180 where the rover is docked at a₀).
    #[serde(default)]
    pub margin_deg: f64,
    /// The bearing between the path's heading here (the segment from this waypoint on; into
    /// it at the last) and the tether's direction at the rover (its cell's, at the centre, as
    /// `tether_angle_deg`), both in the rover's local
    /// tangent plane (the slope frame), folded onto the arm's line, degrees in [0, 90] (0
    /// where `steer_bound_in_plane_deg` says docked or leaving a₀, and where the path stands
    /// still).
    #[serde(default)]
    pub steer_bearing_in_plane_deg: f64,
    /// The largest such bearing the wheels can steer against (axel-dyn's `steer_bound_rad`
    /// for the local slope and the plan's μ), degrees; `None` where the rover can stand on
    /// the slope alone (tan α ≤ μ: no bound), or docked at a₀ or leaving it (within the
    /// docking distance / sin of the bound of a₀, where the path's start on a cell beside
    /// a₀ alone could pass the bound).
    #[serde(default)]
    pub steer_bound_in_plane_deg: Option<f64>,
    /// `steer_bound_in_plane_deg − steer_bearing_in_plane_deg`, degrees; `None` without a
    /// bound. A plan's waypoints never have it negative (the sleeve fails instead:
    /// [`crate::Failure::NotSteerable`]).
    #[serde(default)]
    pub steer_margin_deg: Option<f64>,
    /// Predicted tether tension at the rover (static model, Eq. 5.1 as re-derived), newtons;
    /// `None` where the static model has no equilibrium (reported in [`Plan::warnings`]).
    pub tension_n: Option<f64>,
    /// Predicted tension at the anchor a₀: the rover's times the capstan factor of the wraps
    /// on the way (`e^(μ_t Σφ)`; equal to `tension_n` without tether friction), newtons.
    pub anchor_tension_n: Option<f64>,
    /// Total turning of the taut tether at its wraps, degrees.
    pub tether_turning_deg: f64,
    /// Tether rating minus the larger of the two tensions, newtons.
    pub tension_margin_n: Option<f64>,
}

/// An intermediate anchor of the plan's taut tether to the goal (Definition 4.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanAnchor {
    /// Position, metres (an obstacle outline's corner).
    pub point: [f64; 2],
    /// Obstacle id (from the obstacle map), when known.
    pub obstacle_id: Option<u32>,
    /// Side of the tether the obstacle is on, walking from the anchor to the goal.
    pub side: Option<Side>,
    /// Cells of its anchor reachable set `C_j` found by the passability walk.
    pub reachable_cells: usize,
    /// The tether's turning angle at this anchor on the way to the goal, degrees.
    pub wrap_deg: f64,
    /// How far its obstacle rises above the ground around it where it holds the tether (a
    /// positive obstacle's peak, a crater rim's highest cell), metres.
    pub height_above_plane_m: Option<f64>,
    /// Snag risk: the wrap force per newton of tension, 2 sin(φ/2), times the share of the
    /// obstacle's height above the snag height, 1 − h_snag / h (0 at the snag height; 2 for a
    /// full reversal around a tall rock). High values mark the wraps that hold the tether
    /// hardest and that the ascent must unwind; `None` when the height is unknown.
    #[serde(default)]
    pub snag_risk: Option<f64>,
    /// Whether it is a corner of a no-data hole: unknown ground the plan assumes holds the
    /// tether as an obstacle would (its height and snag risk unknown; the plan says so in
    /// its warnings).
    #[serde(default)]
    pub on_nodata: bool,
}

/// The snag risk of a wrap of `wrap_rad` around an obstacle rising `height_m` with a snag height
/// `snag_m` (see [`PlanAnchor::snag_risk`]).
pub fn snag_risk(wrap_rad: f64, height_m: f64, snag_m: f64) -> f64 {
    if height_m <= snag_m || height_m <= 0.0 {
        return 0.0;
    }
    2.0 * (0.5 * wrap_rad.abs()).sin() * (1.0 - snag_m / height_m)
}

/// Sizes of the reachable sets of the chosen sleeve, in cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReachSummary {
    /// Cells inside the sleeve.
    pub sleeve_cells: usize,
    /// Cells where the rover may stand, is controllable and the tether fits.
    pub usable_cells: usize,
    /// Cells of the descent's safe set (usable and connected to the anchor).
    pub descent_cells: usize,
    /// Cells of the union of the anchor reachable sets of the ascent walk.
    pub ascent_cells: usize,
}

/// Wall-clock seconds of each stage of one plan.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlanTimings {
    /// Region and BTM.
    pub region_s: f64,
    /// Sleeve search and SHPs.
    pub sleeves_s: f64,
    /// Reachable-set grids and passability walks (every sleeve tried).
    pub reach_s: f64,
    /// Descent and ascent paths, waypoints and tensions.
    pub paths_s: f64,
    /// The whole plan call.
    pub total_s: f64,
}

/// The reachable sets as a raster over a window of DEM cells: one class per cell.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReachRaster {
    /// First column, first row, columns, rows (DEM cells).
    pub window: [usize; 4],
    /// Per cell, row-major: [`ReachRaster::OUTSIDE`], [`ReachRaster::SLEEVE`],
    /// [`ReachRaster::DESCENT`], or [`ReachRaster::ascent`]`(j)` for a cell of the ascent's
    /// reachable sets whose taut tether holds `a_j` but not `a_{j+1}` (the shading of Fig. 4.14).
    pub classes: Vec<u8>,
}

impl ReachRaster {
    /// Outside the sleeve.
    pub const OUTSIDE: u8 = 0;
    /// In the sleeve, not in a reachable set (blocked, not controllable or out of tether).
    pub const SLEEVE: u8 = 1;
    /// In the descent's safe set only.
    pub const DESCENT: u8 = 2;
    /// First class of the ascent's anchor reachable sets (`ascent(0)`).
    pub const ASCENT: u8 = 3;

    /// The class of an ascent cell tied to `a_j` at most (capped at 255).
    pub fn ascent(j: usize) -> u8 {
        (usize::from(Self::ASCENT) + j).min(255) as u8
    }
}

/// A feasible round trip (Definition 4.5): descent and ascent in one sleeve, the rover
/// controllable all the way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Always `true` (an infeasible case is an [`super::Infeasibility`], never a plan).
    pub feasible: bool,
    /// Anchor a₀, metres (DEM frame).
    pub anchor: [f64; 2],
    /// Goal, metres (DEM frame).
    pub goal: [f64; 2],
    /// The sleeve's rank in best-first order (0 = the shortest SHP).
    pub sleeve_rank: usize,
    /// Sleeves examined, this one included.
    pub sleeves_considered: usize,
    /// The sleeve: its triangles in order from the anchor's to the goal's (consecutive ones
    /// share an edge; anchor in the first, goal in the last) — a certificate of the homotopy
    /// class another tool can check.
    pub sleeve_triangles: Vec<[[f64; 2]; 3]>,
    /// The taut tether to the goal (SHP), a₀ first.
    pub shp: Vec<[f64; 2]>,
    /// Its length, metres (horizontal).
    pub shp_length_m: f64,
    /// Intermediate anchors a₁ … a_k along the tether to the goal.
    pub intermediate_anchors: Vec<PlanAnchor>,
    /// Descent waypoints, from the anchor to the goal.
    pub descent: Vec<Waypoint>,
    /// Ascent waypoints, from the goal back to the anchor.
    pub ascent: Vec<Waypoint>,
    /// Length of the descent path, metres (horizontal).
    pub descent_length_m: f64,
    /// Length of the ascent path, metres (horizontal).
    pub ascent_length_m: f64,
    /// Largest predicted tension at the rover over both paths, newtons.
    pub max_tension_n: f64,
    /// Largest predicted tension at the anchor a₀ (capstan friction at the wraps), newtons.
    pub max_anchor_tension_n: f64,
    /// The tether's rating, newtons.
    pub tether_rating_n: f64,
    /// Longest taut tether over both paths, metres (3-D).
    pub max_tether_length_m: f64,
    /// The least controllability margin over both paths' waypoints (`margin_deg`), degrees.
    #[serde(default)]
    pub least_margin_deg: Option<f64>,
    /// Where the least margin is: the waypoint's point (DEM frame, metres).
    #[serde(default)]
    pub least_margin_at: Option<[f64; 2]>,
    /// Sizes of the chosen sleeve's reachable sets.
    pub reach: ReachSummary,
    /// The sleeves rejected before this one, best first, with their failures.
    pub rejected: Vec<SleeveVerdict>,
    /// What the sleeve search pruned on the way (dominated, filtered, too long, goal
    /// unreachable, near-duplicates).
    #[serde(default)]
    pub search: Option<SearchStatus>,
    /// Things a user should know (e.g. waypoints without a static equilibrium).
    pub warnings: Vec<String>,
    /// Seconds per stage.
    pub timings: PlanTimings,
    /// The chosen sleeve's reachable sets as a raster (not serialised: large).
    #[serde(skip)]
    pub reach_raster: ReachRaster,
}

#[cfg(test)]
mod tests {
    use super::snag_risk;

    #[test]
    fn snag_risk_is_the_wrap_force_times_the_height_share() {
        let half_turn = std::f64::consts::PI;
        // A full reversal round a rock twice the snag height: 2 · 1 · ½ = 1.
        assert!((snag_risk(half_turn, 0.2, 0.1) - 1.0).abs() < 1e-12);
        // A right angle round a very tall rock: 2 sin 45° → √2.
        assert!((snag_risk(half_turn / 2.0, 1e9, 0.1) - 2f64.sqrt()).abs() < 1e-6);
        // At or below the snag height, or with no wrap: 0.
        assert_eq!(snag_risk(1.0, 0.1, 0.1), 0.0);
        assert_eq!(snag_risk(0.0, 3.0, 0.1), 0.0);
    }
}
