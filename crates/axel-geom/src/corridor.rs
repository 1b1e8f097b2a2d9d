//! Corridors: the sleeve search's output with near-duplicates skipped. A sleeve whose SHP lies
//! within `min_distinctness_m` (Hausdorff distance) of a better one's passes the same rocks on
//! the same sides but for small ones; it is counted and skipped, so that the next corridor a user
//! (or the planner's loop) sees is a different way down. Each corridor carries its distinctness.
//!
//! Entry point: [`Corridors`]. May touch: [`crate::sleeve_search`], [`crate::sleeve`],
//! [`crate::btm`], [`crate::geom`].

use std::borrow::Borrow;

use crate::btm::Btm;
use crate::error::Result;
use crate::geom::{Pt, hausdorff};
use crate::sleeve::{Shp, Sleeve};
use crate::sleeve_search::{SearchStatus, SleeveSearch};

/// One corridor: its sleeve, its SHP and how far its SHP lies from the better corridors'.
#[derive(Debug, Clone)]
pub struct Corridor {
    /// The sleeve.
    pub sleeve: Sleeve,
    /// Its SHP.
    pub shp: Shp,
    /// The smallest Hausdorff distance of its SHP to the better corridors' SHPs, metres
    /// (`None` for the best).
    pub distinctness_m: Option<f64>,
}

/// The corridors of a sleeve search, best first (see the module doc).
pub struct Corridors<'b, B: Borrow<Btm>> {
    search: SleeveSearch<B>,
    btm: &'b Btm,
    min_distinctness_m: f64,
    step_m: f64,
    kept: Vec<Vec<Pt>>,
    near_duplicates: usize,
}

impl<'b, B: Borrow<Btm>> Corridors<'b, B> {
    /// Corridors of `search` over `btm`, skipping sleeves closer than `min_distinctness_m` to a
    /// better corridor (0: none skipped), distances sampled every `step_m`.
    pub fn new(
        search: SleeveSearch<B>,
        btm: &'b Btm,
        min_distinctness_m: f64,
        step_m: f64,
    ) -> Self {
        Self {
            search,
            btm,
            min_distinctness_m,
            step_m,
            kept: Vec::new(),
            near_duplicates: 0,
        }
    }

    /// The search's state, with the near-duplicates skipped so far.
    pub fn status(&self) -> SearchStatus {
        SearchStatus {
            near_duplicates: self.near_duplicates,
            ..self.search.status()
        }
    }

    /// The next corridor, `None` when the search ends.
    pub fn next_corridor(&mut self) -> Result<Option<Corridor>> {
        for sleeve in self.search.by_ref() {
            let shp = sleeve.shp(self.btm)?;
            let distinctness_m = self
                .kept
                .iter()
                .map(|b| hausdorff(&shp.path, b, self.step_m))
                .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))));
            if distinctness_m.is_some_and(|d| d < self.min_distinctness_m) {
                self.near_duplicates += 1;
                continue;
            }
            self.kept.push(shp.path.clone());
            return Ok(Some(Corridor {
                sleeve,
                shp,
                distinctness_m,
            }));
        }
        Ok(None)
    }
}
