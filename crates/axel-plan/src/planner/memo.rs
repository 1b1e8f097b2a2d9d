//! What a planner keeps from its last plan for the calls after it: the region's BTM for that
//! anchor and goal (a replan of the plan updates it locally instead of tracing and
//! triangulating the region again) and the chosen sleeve's reachable-set grid (later grids take
//! each cell's tether from it where the cell hangs from the same anchor point:
//! [`crate::reach`]'s reuse). Both are pure functions of the planner and its inputs, so a call
//! answers the same with or without them; they only make it sooner.
//!
//! May touch: [`crate::reach`] (`ReachMemo`), axel-geom's `Btm`.

use std::sync::{Arc, Mutex};

use axel_geom::{Btm, Pt};

use crate::reach::ReachMemo;

/// A planner's memo (see the module doc); shared by the clones of a planner, which have its
/// parameters.
#[derive(Debug, Default)]
pub(crate) struct PlanMemo {
    /// The last plan's (anchor, goal) and its region's BTM.
    region: Mutex<Option<(Pt, Pt, Arc<Btm>)>>,
    /// The last chosen sleeve's reachable-set grid.
    pub(crate) reach: ReachMemo,
}

impl PlanMemo {
    /// The BTM kept for exactly this `anchor` and `goal`, if any.
    pub(crate) fn region_btm(&self, anchor: Pt, goal: Pt) -> Option<Arc<Btm>> {
        let kept = self.region.lock().ok()?;
        kept.as_ref()
            .filter(|(a, g, _)| *a == anchor && *g == goal)
            .map(|(_, _, btm)| Arc::clone(btm))
    }

    /// Keeps the region's BTM of a plan from `anchor` to `goal`.
    pub(crate) fn store_region_btm(&self, anchor: Pt, goal: Pt, btm: Arc<Btm>) {
        if let Ok(mut kept) = self.region.lock() {
            *kept = Some((anchor, goal, btm));
        }
    }

    /// Forgets everything kept.
    pub(crate) fn clear(&self) {
        if let Ok(mut kept) = self.region.lock() {
            *kept = None;
        }
        self.reach.clear();
    }
}
