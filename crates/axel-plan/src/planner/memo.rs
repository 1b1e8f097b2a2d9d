//! What a planner keeps from its last plan for the calls after it: the region's BTM for that
//! anchor and goal (a replan of the plan updates it locally instead of tracing and
//! triangulating the region again) and the chosen sleeve's reachable-set grid (later grids take
//! each cell's tether from it where the cell hangs from the same anchor point:
//! [`crate::reach`]'s reuse), and the sleeve search's segment-filter verdicts per band of
//! rows (a mission's legs ask the same SHP segments of the same BTM vertices again and again:
//! 14 times each on the README's 5-target mission). All are pure functions of the planner and
//! its inputs, so a call answers the same with or without them; they only make it sooner.
//!
//! May touch: [`crate::reach`] (`ReachMemo`), axel-geom's `Btm`.

use std::collections::HashMap;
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
    /// The segment filter's verdicts per band of rows (first, last).
    segments: Mutex<HashMap<(usize, usize), Arc<SegmentVerdicts>>>,
}

/// The segment filter's verdicts for one band of rows, by the segment's ends (their bits:
/// the search's points are the BTM's vertices, met exactly again).
#[derive(Debug, Default)]
pub(crate) struct SegmentVerdicts(Mutex<HashMap<[u64; 4], bool>>);

/// Verdicts kept per band before its table starts afresh (about 40 MB): a long-lived planner
/// (the rover's replanning loop) does not grow without bound.
const MAX_VERDICTS: usize = 1 << 20;

impl SegmentVerdicts {
    /// The verdict for the segment `a` → `b`, from the table or from `decide` (then kept).
    pub(crate) fn get_or(&self, a: Pt, b: Pt, decide: impl FnOnce() -> bool) -> bool {
        let key = [
            a[0].to_bits(),
            a[1].to_bits(),
            b[0].to_bits(),
            b[1].to_bits(),
        ];
        if let Some(&v) = self.0.lock().ok().as_ref().and_then(|t| t.get(&key)) {
            return v;
        }
        let v = decide();
        if let Ok(mut t) = self.0.lock() {
            if t.len() >= MAX_VERDICTS {
                t.clear();
            }
            t.insert(key, v);
        }
        v
    }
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

    /// The segment filter's verdicts kept for the band of rows `band` (a new table the
    /// first time).
    pub(crate) fn segment_verdicts(&self, band: (usize, usize)) -> Arc<SegmentVerdicts> {
        match self.segments.lock() {
            Ok(mut bands) => Arc::clone(bands.entry(band).or_default()),
            Err(_) => Arc::default(),
        }
    }

    /// Forgets everything kept.
    pub(crate) fn clear(&self) {
        if let Ok(mut kept) = self.region.lock() {
            *kept = None;
        }
        if let Ok(mut bands) = self.segments.lock() {
            bands.clear();
        }
        self.reach.clear();
    }
}
