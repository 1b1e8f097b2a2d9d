//! One sleeve's reachable sets and its verdict: the anchor reachable-set grid over the
//! sleeve's cells (reusing a planner's last chosen grid where no cell can differ), the
//! passability walk of Fig. 4.8 (goal back to the anchor), and the order that defers sleeves
//! sharing a failed sleeve's impassable prefix.
//!
//! May touch: [`crate::world`] (read only), [`crate::model`] (`Failure`), axel-geom (the
//! sleeve's shortest-path map, SHPs), `crate::error`.

mod cell_bits;
mod deferral;
mod grid;
mod passability;
mod reuse;

pub(crate) use deferral::Deferrer;
pub use grid::ReachGrid;
pub(crate) use grid::{FREE, IN_SLEEVE, USABLE};
pub(crate) use passability::{Walk, flood_mask, walk};
pub use reuse::ReachMemo;
