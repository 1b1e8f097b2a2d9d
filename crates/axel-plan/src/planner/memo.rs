//! What a planner keeps from its last plan for the calls after it: the region's BTM for that
//! anchor and goal (a replan of the plan updates it locally instead of tracing and
//! triangulating the region again) and the chosen sleeve's reachable-set grid (later grids take
//! each cell's tether from it where the cell hangs from the same anchor point:
//! [`crate::reach`]'s reuse), and the sleeve search's segment-filter verdicts per band of
//! rows (a mission's legs ask the same SHP segments of the same BTM vertices again and again:
//! 14 times each on the README's 5-target mission). All are pure functions of the planner and
//! its inputs, so a call answers the same with or without them; they only make it sooner.
//!
//! Also [`LegMemo`], which a caller keeps for the legs it plans in one BTM (a mission's): the
//! outcome of checking a sleeve with the descent from a point ([`SleeveTries`]: a mission's
//! retreat legs check the same sleeves from the same points of their laid tethers again and
//! again) and the sleeve searches between two points ([`Sleeves`]: the legs from one target
//! to another search the same corridors whatever tether is laid).
//!
//! May touch: [`crate::reach`] (`ReachMemo`), axel-geom's `Btm` and sleeve search,
//! [`super::sleeve_loop`]'s `SleeveOutcome`, [`super::search`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use axel_geom::{Btm, Pt, SearchStatus, Sleeve, SleeveSearch};

use super::build::Planner;
use super::sleeve_loop::SleeveOutcome;
use crate::error::Result;
use crate::reach::ReachMemo;

/// The bits of two points, a memo's key (the points met again are the same vertices and
/// waypoints, compared exactly).
pub(crate) fn pair_bits(a: Pt, b: Pt) -> [u64; 4] {
    [
        a[0].to_bits(),
        a[1].to_bits(),
        b[0].to_bits(),
        b[1].to_bits(),
    ]
}

/// The value kept in `table` for `key`, or `make`'s (then kept; the table starts afresh once
/// it holds `cap` values). A poisoned lock only loses the keeping.
pub(crate) fn kept_or<K: std::hash::Hash + Eq, V: Clone, E>(
    table: &Mutex<HashMap<K, V>>,
    key: K,
    cap: usize,
    make: impl FnOnce() -> std::result::Result<V, E>,
) -> std::result::Result<V, E> {
    if let Some(v) = table.lock().ok().and_then(|t| t.get(&key).cloned()) {
        return Ok(v);
    }
    let v = make()?;
    if let Ok(mut t) = table.lock() {
        if t.len() >= cap {
            t.clear();
        }
        t.insert(key, v.clone());
    }
    Ok(v)
}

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
        let kept = kept_or(&self.0, pair_bits(a, b), MAX_VERDICTS, || {
            Ok::<_, std::convert::Infallible>(decide())
        });
        match kept {
            Ok(v) => v,
            Err(never) => match never {},
        }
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

/// The outcomes of sleeve checks in one BTM with no cells blocked, by the sleeve's triangles,
/// its goal and the point its descent starts from (a pure function of these and the planner:
/// the same outcome, sooner). A plan's rank is the caller's; [`SleeveTries::get_or`] gives
/// it the rank asked for.
#[derive(Debug, Default)]
pub(crate) struct SleeveTries(Mutex<HashMap<TryKey, SleeveOutcome>>);

/// A sleeve search's key: its ends' bits and whether it filters by the goal's last vertex.
type SearchKey = ([u64; 4], bool);

/// A kept sleeve search, shared by the threads that read it.
type SharedSearch<'b> = Arc<Mutex<KeptSearch<'b>>>;

/// A sleeve check's key: the sleeve's triangles, then its goal's and its start's bits.
type TryKey = (Vec<u32>, [u64; 4]);

impl SleeveTries {
    /// The outcome of checking the sleeve of `triangles` to `goal` from `from` at `rank`,
    /// kept or from `check` (then kept).
    pub(crate) fn get_or(
        &self,
        (triangles, goal, from): (&[u32], Pt, Pt),
        rank: usize,
        check: impl FnOnce() -> Result<SleeveOutcome>,
    ) -> Result<SleeveOutcome> {
        let key = (triangles.to_vec(), pair_bits(goal, from));
        let outcome = kept_or(&self.0, key, usize::MAX, check)?;
        Ok(match outcome {
            SleeveOutcome::Passes(mut plan) => {
                plan.sleeve_rank = rank;
                plan.sleeves_considered = rank + 1;
                SleeveOutcome::Passes(plan)
            }
            fails @ SleeveOutcome::Fails(_) => fails,
        })
    }
}

/// What a caller keeps for the legs it plans in one BTM (see the module doc).
#[derive(Default)]
pub(crate) struct LegMemo<'b> {
    /// The sleeve checks.
    pub(crate) tries: SleeveTries,
    /// The sleeve searches, by their ends (bits) and whether they filter by the goal's last
    /// vertex.
    searches: Mutex<HashMap<SearchKey, SharedSearch<'b>>>,
}

impl std::fmt::Debug for LegMemo<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let searches = self.searches.lock().map_or(0, |m| m.len());
        f.debug_struct("LegMemo")
            .field("tries", &self.tries)
            .field("searches", &searches)
            .finish()
    }
}

/// One sleeve search, run as far as any caller asked: the sleeves it yielded, each with the
/// search's status right after it, and its status once it yielded none.
pub(crate) struct KeptSearch<'b> {
    search: SleeveSearch<&'b Btm>,
    /// Its status before the first sleeve.
    initial: SearchStatus,
    yielded: Vec<(Sleeve, SearchStatus)>,
    done: Option<SearchStatus>,
}

/// The sleeves of one search, best first, and its status after the last one taken: a search
/// of its own, or a cursor on one a [`LegMemo`] keeps (the same sleeves and statuses).
pub(crate) enum Sleeves<'b> {
    Own(Box<SleeveSearch<&'b Btm>>),
    Kept {
        search: SharedSearch<'b>,
        next: usize,
        status: SearchStatus,
    },
}

impl Sleeves<'_> {
    /// The next sleeve, `None` once the search has no more.
    pub(crate) fn next_sleeve(&mut self) -> Option<Sleeve> {
        match self {
            Sleeves::Own(search) => search.next(),
            Sleeves::Kept {
                search,
                next,
                status,
            } => {
                let mut kept = search.lock().ok()?;
                while kept.yielded.len() <= *next && kept.done.is_none() {
                    match kept.search.next() {
                        Some(sleeve) => {
                            let after = kept.search.status();
                            kept.yielded.push((sleeve, after));
                        }
                        None => kept.done = Some(kept.search.status()),
                    }
                }
                if let Some((sleeve, after)) = kept.yielded.get(*next) {
                    *status = *after;
                    *next += 1;
                    Some(sleeve.clone())
                } else {
                    *status = kept.done.unwrap_or(*status);
                    None
                }
            }
        }
    }

    /// The search's status after the sleeves taken so far.
    pub(crate) fn status(&self) -> SearchStatus {
        match self {
            Sleeves::Own(search) => search.status(),
            Sleeves::Kept { status, .. } => *status,
        }
    }
}

impl Planner {
    /// The sleeve search of this planner over `btm` from `from` to `goal`
    /// ([`Planner::search`]), kept in `memo` when one is given.
    pub(crate) fn sleeves_from<'b>(
        &self,
        btm: &'b Btm,
        (from, goal): (Pt, Pt),
        for_plan: bool,
        memo: Option<&LegMemo<'b>>,
    ) -> Result<Sleeves<'b>> {
        let Some(memo) = memo else {
            return Ok(Sleeves::Own(Box::new(
                self.search(btm, from, goal, for_plan)?,
            )));
        };
        let key = (pair_bits(from, goal), for_plan);
        let kept = memo.searches.lock().ok().and_then(|m| m.get(&key).cloned());
        let search = if let Some(search) = kept {
            search
        } else {
            let search = self.search(btm, from, goal, for_plan)?;
            let search = Arc::new(Mutex::new(KeptSearch {
                initial: search.status(),
                search,
                yielded: Vec::new(),
                done: None,
            }));
            match memo.searches.lock() {
                Ok(mut m) => Arc::clone(m.entry(key).or_insert(search)),
                Err(_) => search,
            }
        };
        let status = search.lock().map(|k| k.initial).map_err(|_| {
            crate::error::PlanError::InvalidGeometry {
                what: "a kept sleeve search was poisoned",
            }
        })?;
        Ok(Sleeves::Kept {
            search,
            next: 0,
            status,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PlanParams;
    use axel_terrain::Dem;

    /// Two cursors on one kept search, read in turns, each yield what a search of their own
    /// does, sleeve for sleeve and status for status, to the end (a field of boxes: many
    /// sleeves).
    #[test]
    fn a_kept_search_reads_as_a_search_of_its_own() {
        let boxes = [
            [20.0, 26.0, 30.0, 36.0],
            [40.0, 45.0, 42.0, 48.0],
            [28.0, 33.0, 55.0, 60.0],
        ];
        let dem = Dem::from_fn(70, 90, 1.0, 1.0, |x, y| {
            let bump = boxes
                .iter()
                .any(|b| (b[0]..=b[1]).contains(&x) && (b[2]..=b[3]).contains(&y));
            -y * 0.5 + if bump { 2.0 } else { 0.0 }
        })
        .unwrap();
        let planner = Planner::new(&dem, PlanParams::default()).unwrap();
        let (from, goal) = ([35.0, 3.0], [33.0, 85.0]);
        let btm = planner.region_btm(from, goal).unwrap();
        let mut own = planner
            .sleeves_from(&btm, (from, goal), false, None)
            .unwrap();
        let mut expected = vec![(None, own.status())];
        while let Some(s) = own.next_sleeve() {
            expected.push((Some(s.triangles), own.status()));
        }
        expected.push((None, own.status()));
        assert!(expected.len() >= 5, "only {} sleeves", expected.len() - 2);
        let memo = LegMemo::default();
        let mut a = planner
            .sleeves_from(&btm, (from, goal), false, Some(&memo))
            .unwrap();
        let mut b = planner
            .sleeves_from(&btm, (from, goal), false, Some(&memo))
            .unwrap();
        let read = |c: &mut Sleeves<'_>| (c.next_sleeve().map(|s| s.triangles), c.status());
        let (mut got_a, mut got_b) = (vec![(None, a.status())], vec![(None, b.status())]);
        // b runs ahead by three, then a catches up and both read past the end.
        for _ in 0..3 {
            got_b.push(read(&mut b));
        }
        while got_a.len() < expected.len() || got_b.len() < expected.len() {
            if got_a.len() < expected.len() {
                got_a.push(read(&mut a));
            }
            if got_b.len() < expected.len() {
                got_b.push(read(&mut b));
            }
        }
        assert_eq!(got_a, expected);
        assert_eq!(got_b, expected);
    }
}
