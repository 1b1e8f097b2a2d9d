//! Tether-aware motion planning for Axel: the tether-demand region, its boundary
//! triangulated 2-manifold (BTM), the dual graph, sleeves, shortest homotopic paths (SHP),
//! intermediate anchors, anchor reachable-set grids and the ascent/descent planner (thesis §4.5).
//!
//! May depend on: axel-terrain, axel-dyn, parry2d, rayon, robust — no crate above it.

mod error;

pub use error::{PlanError, Result};
