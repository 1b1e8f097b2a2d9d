//! Paths in the chosen sleeve: grid windows, A* and jump point search inside a mask of cells,
//! straightening, and the tether along a path (waypoints with the static tension, the
//! steering bearing against the tether and its bound: `steering`).
//!
//! May touch: [`crate::reach`] (grid and walk, read only), [`crate::world`] (`Terrain`),
//! [`crate::model`] (`Waypoint`), axel-dyn (static tension), axel-geom's point helpers.

pub(crate) mod astar;
mod gridpath;
mod jump_point;
mod steering;
mod tension;
mod waypoints;
pub(crate) mod window;

pub use gridpath::PathCost;
pub(crate) use gridpath::find_path;
pub(crate) use steering::{first_unsteerable, steerable_path};
pub use tension::{capstan_factor, predicted_tension, tether_turning_rad};
pub(crate) use waypoints::{WaypointSpec, waypoints};
pub(crate) use window::Window;
