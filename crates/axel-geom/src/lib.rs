//! The planar geometry and topology beneath axel-plan (thesis §4.5.1–4.5.4), with no terrain
//! and no dynamics: the region polygon and its cleaning, its boundary triangulated 2-manifold
//! (BTM: monotone partition and Lawson flips, a constrained Delaunay triangulation), holes
//! inserted locally, the funnel algorithm, sleeves best first with their shortest homotopic
//! paths (SHP) and intermediate anchors, corridors (near-duplicate sleeves skipped), and the
//! shortest-path map of one sleeve.
//!
//! Entry points: [`Region`] → [`Region::triangulate`] → [`Btm`] → [`Btm::sleeves`] →
//! [`Sleeve::shp`] → [`Shp`]; [`Btm::tether_sleeve`] for a slack tether pulled taut;
//! [`Btm::insert_holes`]; [`Corridors`]; [`spmap::SleeveMap`].
//!
//! Frame: the plane of the caller (axel-plan's DEM frame: x across, y down the rows, metres).
//! Every turn and containment is decided with exact predicates (`robust`).
//!
//! Depends on: robust (exact predicates), serde, thiserror — no axel crate (a test checks
//! the workspace's dependency directions).

pub mod btm;
pub mod btm_update;
pub mod corridor;
mod error;
mod funnel;
pub mod geom;
pub mod region;
pub mod sleeve;
pub mod sleeve_search;
pub mod spmap;

pub use btm::{Btm, NO_TRIANGLE};
pub use btm_update::HoleInsertion;
pub use corridor::{Corridor, Corridors};
pub use error::{GeomError, Result};
pub use geom::Pt;
pub use region::{Region, RegionOptions, RegionReport};
pub use sleeve::{Anchor, Shp, ShpEdge, Side, Sleeve};
pub use sleeve_search::{
    LastVertexFilter, SearchStatus, SegmentFilter, SleeveSearch, SleeveSearchOptions,
};
