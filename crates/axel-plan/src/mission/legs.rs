//! One leg of a mission: from the tether laid so far (the path driven from the anchor through
//! the targets before) to the next target. The two ways of [`crate::Planner::replan`] are the
//! leg's choices, reused from [`crate::planner::replan`]: continue the laid tether's homotopy
//! class from the rover, or retreat along the laid tether (reeling it in) to the last point
//! from which another corridor from the anchor extends it. The first leg is a plan from the
//! anchor ([`crate::Planner::plan`]'s loop over sleeves) in the mission's region.
//!
//! Every leg's plan is the planner's whole check of the tether's new class from the anchor to
//! the target: the goal pre-check, the sleeve's anchor reachable-set grid (the descent runs in
//! usable cells connected to the anchor: each point in the reachable set of its most immediate
//! anchor, its taut tether within the tether length), the passability walk from the target
//! back to the anchor (Definition 4.7: the way back passes every intermediate anchor), the
//! tension against the rating.
//!
//! Entry points: [`crate::Planner::mission_region`] → [`MissionRegion`],
//! [`TetherState::at_anchor`], [`crate::Planner::leg_options`] → [`LegOptions`] of
//! [`LegOption`]s, each with the [`TetherState`] after it.
//!
//! Frames: the DEM frame throughout.
//!
//! May touch: [`crate::planner`] (the plan loop, the replan's two leg searches and its laid
//! tether), [`crate::world`] (the traced region), axel-geom (BTM), [`crate::model`].

use axel_geom::geom::dist;
use axel_geom::{Btm, Pt};

use crate::error::{PlanError, Result};
use crate::model::{Plan, SleeveVerdict};
use std::collections::HashMap;
use std::sync::Mutex;

use super::params::Retreat;
use crate::planner::memo::{LegMemo, kept_or};
use crate::planner::replan::{LaidTether, LegTry};
use crate::planner::{Planner, ReplanMode};
use crate::world::traced_region;

/// The region of a mission: the anchor's free component of the band of rows holding the
/// anchor and every target (traced as [`crate::Planner::plan`] traces one anchor–goal band),
/// and its BTM; every leg's sleeves lie in it.
#[derive(Debug, Clone)]
pub struct MissionRegion {
    pub(crate) btm: Btm,
    /// The anchor a₀, DEM frame.
    pub anchor: Pt,
    /// The target whose row bounds the band (index into the targets given).
    pub band_target: usize,
}

impl MissionRegion {
    /// The region's BTM.
    pub fn btm(&self) -> &Btm {
        &self.btm
    }
}

/// The tether as it lies at a target: the path driven from the anchor (the tether laid along
/// it), its homotopy class (the reduced dual walk of that path in the mission's BTM: the
/// triangles of its sleeve, which the next leg's sleeve extends or shares a prefix of).
#[derive(Debug, Clone)]
pub struct TetherState {
    laid: Option<LaidTether>,
    anchor: Pt,
}

impl TetherState {
    /// The rover at the anchor, no tether laid.
    pub fn at_anchor(anchor: Pt) -> Self {
        Self { laid: None, anchor }
    }

    /// The path driven from the anchor (empty at the anchor).
    pub fn laid_path(&self) -> &[Pt] {
        self.laid.as_ref().map_or(&[], |l| &l.laid)
    }

    /// The homotopy class: the sleeve's triangles of the mission's BTM (empty at the anchor).
    pub fn class(&self) -> &[u32] {
        self.laid.as_ref().map_or(&[], |l| &l.sleeve.triangles)
    }

    /// The laid tether pulled taut (anchor first; the anchor alone at the anchor).
    pub fn taut(&self) -> Vec<Pt> {
        self.laid
            .as_ref()
            .map_or_else(|| vec![self.anchor], |l| l.shp_path.clone())
    }

    /// Where the rover is.
    pub fn rover(&self) -> Pt {
        self.laid_path().last().copied().unwrap_or(self.anchor)
    }

    /// The state after driving back to `laid[back]` and then `descent`: the laid path cut there
    /// and extended (points repeated at the joint dropped), its class in `btm`.
    fn extended(&self, btm: &Btm, back: usize, descent: &[Pt], cell_m: f64) -> Result<Self> {
        let mut laid: Vec<Pt> = match &self.laid {
            Some(l) => l.laid[..=back].to_vec(),
            None => vec![self.anchor],
        };
        for &p in descent {
            if laid.last() != Some(&p) {
                laid.push(p);
            }
        }
        if laid.len() < 2 {
            // A target in the anchor's own cell: the tether is the anchor's stub.
            laid.push(laid[0]);
        }
        let full = LaidTether::new(btm, &laid, true)?;
        // The tether is kept taut (reeled in as the rover comes back up): where the leg drives
        // back over ground already driven, the loop is cut, so that a later retreat does not
        // drive it twice — when the class stays the same.
        let cut = cut_loops(&laid, cell_m);
        let laid = if cut.len() < laid.len() {
            match LaidTether::new(btm, &cut, true) {
                Ok(c) if c.sleeve.triangles == full.sleeve.triangles => c,
                _ => full,
            }
        } else {
            full
        };
        Ok(Self {
            laid: Some(laid),
            anchor: self.anchor,
        })
    }
}

/// `path` with every loop cut where it comes back within one cell (`cell_m`, the larger side)
/// of a point it passed before: from each point, the path goes on from the last point within
/// that distance of it (found by a hash of coarse cells).
fn cut_loops(path: &[Pt], cell_m: f64) -> Vec<Pt> {
    use std::collections::HashMap;
    let key = |p: Pt| {
        (
            (p[0] / cell_m).floor() as i64,
            (p[1] / cell_m).floor() as i64,
        )
    };
    let mut out: Vec<Pt> = Vec::with_capacity(path.len());
    let mut at: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for &p in path {
        let (kx, ky) = key(p);
        let mut earliest: Option<usize> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = at.get(&(kx + dx, ky + dy)) {
                    for &i in v {
                        if i < out.len()
                            && dist(out[i], p) <= cell_m
                            && earliest.is_none_or(|e| i < e)
                        {
                            earliest = Some(i);
                        }
                    }
                }
            }
        }
        // Back near the point `i` passed before (not merely the last one): cut the loop.
        if let Some(i) = earliest.filter(|&i| i + 1 < out.len()) {
            out.truncate(i + 1);
        }
        if out.last() != Some(&p) {
            at.entry(key(p)).or_default().push(out.len());
            out.push(p);
        }
    }
    out
}

/// A point's bits, for a key.
fn bits(p: Pt) -> [u64; 2] {
    [p[0].to_bits(), p[1].to_bits()]
}

/// The continue key: the laid tether's class, the rover, the target.
type OnwardKey = (Vec<u32>, [u64; 2], [u64; 2]);
/// The retreat key: the laid path, the target.
type BackKey = (Vec<[u64; 2]>, [u64; 2]);

/// The leg searches of one mission remembered: a continue depends only on the laid tether's
/// class, the rover's position and the target; a retreat on the laid path and the target —
/// what many states of a mission's search share. Shared by the search's threads; a result is
/// the same whether it was remembered or not.
#[derive(Debug, Default)]
pub(crate) struct LegCache<'b> {
    onward: Mutex<HashMap<OnwardKey, LegTry>>,
    back: Mutex<HashMap<BackKey, LegTry>>,
    /// The legs' sleeve searches (by their ends: whatever tether is laid, a continue from one
    /// target to another searches the same corridors) and the retreat legs' sleeve checks (the
    /// same sleeve from the same laid point recurs across laid paths: 173 distinct of 2000
    /// on the 8-target benchmark).
    memo: LegMemo<'b>,
}

impl LegCache<'_> {
    /// The remembered answer for `key` in `map` (one of a cache's maps), or `make`'s (then
    /// remembered).
    fn get_or<K: std::hash::Hash + Eq>(
        map: &Mutex<HashMap<K, LegTry>>,
        key: K,
        make: impl FnOnce() -> Result<LegTry>,
    ) -> Result<LegTry> {
        kept_or(map, key, usize::MAX, make)
    }
}

/// One way to the next target.
#[derive(Debug, Clone)]
pub struct LegOption {
    /// Continue (the first leg too: from the anchor) or retreat.
    pub mode: ReplanMode,
    /// Index into the laid path where the leg's descent starts (its last point on continue).
    pub retreat_index: usize,
    /// The retreat: the laid path driven backwards from the rover to its start (empty on
    /// continue).
    pub retreat_path: Vec<Pt>,
    /// Its length, metres.
    pub retreat_length_m: f64,
    /// The plan of the tether's new class: its descent from where the leg starts, its ascent
    /// from the target back to the anchor.
    pub plan: Plan,
    /// On a retreat: why continuing failed (the continuing sleeves tried, best first).
    pub continue_failures: Vec<SleeveVerdict>,
    /// The tether after the leg.
    pub after: TetherState,
}

impl LegOption {
    /// The length driven on the leg: its retreat and its descent, metres.
    pub fn length_m(&self) -> f64 {
        self.retreat_length_m + self.plan.descent_length_m
    }
}

/// The ways to one target from one tether state.
#[derive(Debug, Clone, Default)]
pub struct LegOptions {
    /// The ways that pass (continue first, then the retreat when it differs).
    pub options: Vec<LegOption>,
    /// Every sleeve that failed, best first (continuing ones first); on a first leg whose
    /// search left nothing to examine, the shortest sleeve's failure at the goal.
    pub failures: Vec<SleeveVerdict>,
    /// On a first leg without a plan: the planner's summary of why (its `Infeasibility`).
    pub summary: Option<String>,
}

impl Planner {
    /// The region of a mission from `anchor` to the `targets` (DEM frame): the band from the
    /// anchor's row to the farthest target's row that the anchor's free component joins (the
    /// farthest down-slope first); an error when no target lies in one with the anchor.
    pub fn mission_region(&self, anchor: Pt, targets: &[Pt]) -> Result<MissionRegion> {
        self.check_point(anchor, "anchor")?;
        let mut by_reach: Vec<usize> = (0..targets.len()).collect();
        let dy = |i: usize| targets[i][1] - anchor[1];
        // Down-slope first (largest dy), then the farthest up-slope.
        by_reach.sort_by(|&a, &b| {
            let (da, db) = (dy(a), dy(b));
            (db >= 0.0)
                .cmp(&(da >= 0.0))
                .then(db.abs().total_cmp(&da.abs()))
        });
        let mut last_err = None;
        for i in by_reach {
            match traced_region(
                self.terrain(),
                self.tether_holes(),
                anchor,
                targets[i],
                self.params().outline_tolerance_m,
                self.params().min_hole_area_m2,
            )
            .and_then(|r| Ok(r.triangulate()?))
            {
                Ok(btm) => {
                    return Ok(MissionRegion {
                        btm,
                        anchor,
                        band_target: i,
                    });
                }
                Err(e) => last_err = Some(e),
            }
        }
        Err(last_err.unwrap_or(PlanError::InvalidParameter {
            name: "targets",
            value: 0.0,
            reason: "a mission needs at least one target",
        }))
    }

    /// The ways from the tether `state` to `target` in `region`: the first leg a plan from the
    /// anchor; later ones the replan's continue and, as `retreat` allows, its retreat (kept
    /// when its sleeve differs from the continuing one's). No option when every sleeve fails:
    /// the failures say why.
    pub fn leg_options(
        &self,
        region: &MissionRegion,
        state: &TetherState,
        target: Pt,
        retreat: Retreat,
    ) -> Result<LegOptions> {
        self.leg_options_in(region, state, target, retreat, &LegCache::default())
    }

    /// [`Planner::leg_options`] with the leg searches remembered in `cache` (a mission's
    /// search asks the same ones from many states).
    pub(crate) fn leg_options_in<'b>(
        &self,
        region: &'b MissionRegion,
        state: &TetherState,
        target: Pt,
        retreat: Retreat,
        cache: &LegCache<'b>,
    ) -> Result<LegOptions> {
        let btm = &region.btm;
        let anchor = region.anchor;
        let mut out = LegOptions::default();
        let cell = self.terrain().cell_m()[0].max(self.terrain().cell_m()[1]);
        let descent_of = |p: &Plan| p.descent.iter().map(|w| w.point).collect::<Vec<_>>();
        let Some(laid) = &state.laid else {
            match self.plan_in(btm, anchor, target) {
                Ok(plan) => {
                    let after = state.extended(btm, 0, &descent_of(&plan), cell)?;
                    out.options.push(LegOption {
                        mode: ReplanMode::Continue,
                        retreat_index: 0,
                        retreat_path: Vec::new(),
                        retreat_length_m: 0.0,
                        plan,
                        continue_failures: Vec::new(),
                        after,
                    });
                }
                Err(PlanError::Infeasible(inf)) => {
                    out.summary = Some(inf.summary());
                    out.failures = inf.verdicts;
                    out.failures.extend(inf.shortest);
                }
                Err(e) => return Err(e),
            }
            return Ok(out);
        };
        let last = laid.laid.len() - 1;
        let at = laid.laid[last];
        let key = (laid.sleeve.triangles.clone(), bits(at), bits(target));
        let mut onward = LegCache::get_or(&cache.onward, key, || {
            self.continue_leg(btm, anchor, target, at, laid, &[], 0, Some(&cache.memo))
        })?;
        // A continue starts at the rover: the end of this state's laid path (a remembered one
        // came from a state whose laid path, of the same class, may be longer or shorter).
        if let Some((back, _)) = &mut onward.chosen {
            *back = last;
        }
        out.failures = onward.verdicts;
        if let Some((back, plan)) = onward.chosen {
            let after = state.extended(btm, back, &descent_of(&plan), cell)?;
            out.options.push(LegOption {
                mode: ReplanMode::Continue,
                retreat_index: back,
                retreat_path: Vec::new(),
                retreat_length_m: 0.0,
                plan,
                continue_failures: Vec::new(),
                after,
            });
        }
        if retreat == Retreat::Never || (retreat == Retreat::WhenStuck && !out.options.is_empty()) {
            return Ok(out);
        }
        let key = (laid.laid.iter().map(|&p| bits(p)).collect(), bits(target));
        let back_leg = LegCache::get_or(&cache.back, key, || {
            self.retreat_leg(
                btm,
                anchor,
                target,
                laid,
                &[],
                onward.tried,
                Some(&cache.memo),
            )
        })?;
        let continue_failures = if out.options.is_empty() {
            out.failures.clone()
        } else {
            Vec::new()
        };
        out.failures.extend(back_leg.verdicts);
        if let Some((back, plan)) = back_leg.chosen {
            let same = out
                .options
                .first()
                .is_some_and(|o| o.plan.sleeve_triangles == plan.sleeve_triangles && back == last);
            if !same {
                let retreat_path: Vec<Pt> = laid.laid[back..].iter().rev().copied().collect();
                let after = state.extended(btm, back, &descent_of(&plan), cell)?;
                out.options.push(LegOption {
                    mode: if back == last {
                        ReplanMode::Continue
                    } else {
                        ReplanMode::Retreat
                    },
                    retreat_index: back,
                    retreat_length_m: retreat_path.windows(2).map(|w| dist(w[0], w[1])).sum(),
                    retreat_path,
                    plan,
                    continue_failures,
                    after,
                });
            }
        }
        Ok(out)
    }
}
