//! Waypoints along a grid path, each with the taut tether read from the sleeve's reachable-set
//! grid (its most immediate anchor, 3-D length, in-plane angle), the static tension there
//! (Eq. 5.1, [`super::tension`]) and at the anchor (capstan friction at the wraps), and the
//! heading's bearing off the tether with its steering bound ([`super::steering`]).
//!
//! Entry point (crate-internal): [`waypoints`] with a [`WaypointSpec`].
//!
//! May touch: [`super::tension`], [`crate::reach`] (the grid and the walk, read only),
//! [`crate::world`]'s `Terrain`, [`crate::model`]'s `Waypoint`, axel-dyn's `Rover`.

use axel_dyn::Rover;
use axel_geom::Pt;
use axel_geom::geom::dist;
use rayon::prelude::*;

use super::steering::{SteerSpec, steer_at};
use super::tension::{capstan_factor, predicted_tension};
use crate::model::Waypoint;
use crate::reach::{ReachGrid, Walk};
use crate::world::{AngleLimits, Terrain};

/// What the waypoints are made with: the terrain, the rover (its weight and tether rating),
/// their spacing and the tether's friction at the wraps.
pub(crate) struct WaypointSpec<'a> {
    pub terrain: &'a Terrain,
    /// The per-cell controllability (θ_max and the margin at each waypoint).
    pub limits: &'a AngleLimits,
    pub rover: &'a Rover,
    /// Spacing along the path, metres.
    pub spacing_m: f64,
    /// Tether–rock friction coefficient μ_t at the wraps.
    pub tether_friction: f64,
    /// The wheels' friction coefficient μ (the plan's controllability μ): the steering bound.
    pub mu: f64,
    /// The docking distance, metres (the steering test's start near a₀).
    pub docking_m: f64,
}

impl WaypointSpec<'_> {
    /// The steering test's part of the spec.
    pub fn steer(&self) -> SteerSpec<'_> {
        SteerSpec {
            terrain: self.terrain,
            rover: self.rover,
            mu: self.mu,
            docking_m: self.docking_m,
        }
    }
}

/// Waypoints every `spec.spacing_m` along `line` (its vertices kept), each with its
/// taut tether read from `grid` and its predicted tension; with a warning where the static
/// tension model has no equilibrium at some of them.
pub(crate) fn waypoints(
    spec: &WaypointSpec<'_>,
    grid: &ReachGrid,
    walked: &Walk,
    line: &[Pt],
) -> (Vec<Waypoint>, Option<String>) {
    let spacing = spec.spacing_m;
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
    let rover = spec.rover;
    let terrain = spec.terrain;
    let steer = spec.steer();
    // The heading at each point: along the segment from it (into it at the last).
    let heading = |k: usize| {
        let (a, b) = if k + 1 < pts.len() {
            (pts[k], pts[k + 1])
        } else if k > 0 {
            (pts[k - 1], pts[k])
        } else {
            (pts[k], pts[k])
        };
        [b[0] - a[0], b[1] - a[1]]
    };
    // Each waypoint on its own (its cell, tether and tension), side by side; rayon keeps their
    // order.
    let out: Vec<Waypoint> = pts
        .par_iter()
        .with_min_len(64)
        .enumerate()
        .filter_map(|(k, &p)| {
            let (c, r) = terrain.cell_of(p)?;
            let i = grid.index(c, r)?;
            let n = grid.at_or_outside(i).node;
            if n == u32::MAX {
                return None;
            }
            let node = grid.map.node(n);
            let z = terrain.height_at(p);
            // The same 3-D tether as the grid's, at the waypoint itself.
            let surface = terrain.tether_surface();
            let frame = terrain.local_frame(c, r);
            let rest = surface.rest_points(node.point, r..=r)[0];
            let at = surface.direction_at(p, node.point, Some(rest), &frame);
            // The controllability read as the grid judged the waypoint's cell (at its centre:
            // a point a fraction of a cell from a wrap has no meaningful angle of its own).
            let docked = n == 0 && grid.dock.contains(&i);
            let (theta, eps) = if docked {
                (0.0, 0.0)
            } else {
                (
                    f64::from(grid.at_or_outside(i).angle),
                    f64::from(grid.at_or_outside(i).elevation),
                )
            };
            let slope = f64::from(grid.at_or_outside(i).alpha);
            let theta_max = spec.limits.limit_cell(slope, theta, eps);
            // The tether's elevation above the horizontal where it leaves the rover.
            let chord = at.dir[2].clamp(-1.0, 1.0).asin();
            // The tension at the waypoint itself (its own tether angle on its local plane).
            let tension = predicted_tension(rover, frame.alpha_rad, at.theta_rad, chord);
            let mut tether: Vec<Pt> = grid
                .map
                .chain_to(n)
                .iter()
                .map(|&k| grid.map.node(k).point)
                .collect();
            tether.push(p);
            let turning = surface.turning_rad(&tether);
            let anchor_tension = tension.map(|t| t * capstan_factor(spec.tether_friction, turning));
            let steering = steer_at(&steer, grid, p, heading(k));
            Some(Waypoint {
                point: p,
                z_m: z,
                anchor_index: walked.chain.iter().position(|&x| x == n),
                anchor_point: node.point,
                tether_length_m: grid.node_len3_m[n as usize] + at.length_m,
                tether_angle_deg: theta.to_degrees(),
                slope_deg: terrain.slope_rad(r).to_degrees(),
                local_slope_deg: slope.to_degrees(),
                fall_line_deg: frame.up[0].atan2(-frame.up[1]).to_degrees(),
                tether_elevation_deg: eps.to_degrees(),
                theta_max_deg: theta_max.to_degrees(),
                margin_deg: if docked {
                    180.0
                } else if theta_max < 0.0 {
                    -theta.abs().to_degrees()
                } else {
                    (theta_max - theta.abs()).to_degrees()
                },
                steer_bearing_in_plane_deg: steering
                    .map_or(0.0, |s| s.bearing_in_plane_rad.to_degrees()),
                steer_bound_in_plane_deg: steering
                    .and_then(|s| s.bound_in_plane_rad)
                    .map(f64::to_degrees),
                steer_margin_deg: steering.and_then(|s| s.margin_rad()).map(f64::to_degrees),
                tension_n: tension,
                anchor_tension_n: anchor_tension,
                tether_turning_deg: turning.to_degrees(),
                tension_margin_n: tension
                    .zip(anchor_tension)
                    .map(|(t, ta)| rover.tether_rating - t.max(ta)),
            })
        })
        .collect();
    let unbalanced = out.iter().filter(|w| w.tension_n.is_none()).count();
    let warning = (unbalanced > 0).then(|| {
        format!(
            "{unbalanced} waypoint(s) where the static tension model has no equilibrium (tension_n null)"
        )
    });
    (out, warning)
}
