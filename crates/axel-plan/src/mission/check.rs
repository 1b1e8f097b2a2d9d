//! Every tour re-checked from its own data ([`check_mission`]), independently of the search
//! that found it: the laid tether rebuilt leg by leg from the legs' retreats and descents (a
//! retreat must drive the laid path back, a continue start where the rover is), each leg's
//! tether pulled taut in a freshly traced region and its sleeve compared with the one the leg's
//! plan reports (by the triangles' corners), each leg's anchor reachable-set grid rebuilt from
//! that sleeve and every waypoint of the leg's descent (and of the ascent home) required in a
//! usable cell (free, controllable toward its most immediate anchor, the taut tether within
//! the tether's length), the passability walk from each target back to a₀ recomputed
//! (Definition 4.7: reversible from every target; from the last, the ascent home inside the
//! anchor reachable sets that walk finds), and the totals re-summed.
//!
//! Entry points: [`check_mission`] → [`MissionCheck`] (its `problems`, empty when the tour
//! holds).
//!
//! May touch: [`super::model`], [`super::legs`] (the region only), [`crate::reach`] (grid and
//! walk, read only), [`crate::planner`] (its terrain and limits), axel-geom.

use std::collections::BTreeSet;

use axel_geom::geom::dist;
use axel_geom::{Btm, Pt};
use serde::Serialize;

use super::model::Mission;
use crate::error::Result;
use crate::model::Waypoint;
use crate::planner::{Planner, ReplanMode};
use crate::reach::{ReachGrid, walk};

/// What [`check_mission`] found.
#[derive(Debug, Clone, Default, Serialize)]
pub struct MissionCheck {
    /// Legs checked.
    pub legs_checked: usize,
    /// Waypoints checked against the rebuilt grids.
    pub waypoints_checked: usize,
    /// Passability walks recomputed (one per target).
    pub walks_recomputed: usize,
    /// The tour's length re-summed from its legs and the ascent, metres.
    pub length_m: f64,
    /// Each thing that does not hold, as a sentence (empty: the tour holds).
    pub problems: Vec<String>,
}

/// A triangle by its corners' bits, sorted (comparable across BTMs of one region).
type TriKey = [(u64, u64); 3];

fn tri_key(t: [Pt; 3]) -> TriKey {
    let mut k = t.map(|p| (p[0].to_bits(), p[1].to_bits()));
    k.sort_unstable();
    k
}

fn polyline_m(p: &[Pt]) -> f64 {
    p.windows(2).map(|w| dist(w[0], w[1])).sum()
}

/// Re-checks `mission` (made by `planner`): see the module doc.
pub fn check_mission(planner: &Planner, mission: &Mission) -> Result<MissionCheck> {
    let mut out = MissionCheck::default();
    if mission.legs.is_empty() {
        return Ok(out);
    }
    let region = planner.mission_region(mission.anchor, &mission.targets)?;
    let btm: &Btm = region.btm();
    let terrain = planner.terrain();
    let limits = planner.angle_limits();
    let limit_m = planner.params().tether_length_m;
    let cell_tol = terrain.cell_m()[0].hypot(terrain.cell_m()[1]);
    let mut laid: Vec<Pt> = vec![mission.anchor];
    let mut length_m = 0.0;
    for (k, leg) in mission.legs.iter().enumerate() {
        out.legs_checked += 1;
        let target = mission.targets[leg.target];
        // The retreat drives the laid path back; a continue starts where the rover is.
        if leg.retreat_index >= laid.len() {
            out.problems
                .push(format!("leg {k}: retreat index beyond the laid tether"));
            continue;
        }
        let back: Vec<Pt> = laid[leg.retreat_index..].iter().rev().copied().collect();
        match leg.mode {
            ReplanMode::Retreat if back != leg.retreat_path => out.problems.push(format!(
                "leg {k}: the retreat is not the laid tether driven back"
            )),
            ReplanMode::Continue if k > 0 && leg.retreat_index != laid.len() - 1 => {
                out.problems.push(format!(
                    "leg {k}: a continue that does not start at the rover"
                ));
            }
            _ => {}
        }
        laid.truncate(leg.retreat_index + 1);
        let descent: Vec<Pt> = leg.plan.descent.iter().map(|w| w.point).collect();
        if let Some(&d0) = descent.first()
            && dist(d0, laid[leg.retreat_index]) > cell_tol
        {
            out.problems.push(format!(
                "leg {k}: the descent does not start where the leg starts"
            ));
        }
        if descent.last().is_none_or(|&d| dist(d, target) > cell_tol) {
            out.problems.push(format!(
                "leg {k}: the descent does not end at target {}",
                leg.target
            ));
        }
        for &p in &descent {
            if laid.last() != Some(&p) {
                laid.push(p);
            }
        }
        if laid.len() < 2 {
            laid.push(laid[0]);
        }
        // The leg's laid tether may cut loops the leg drove back over (the tether reeled in):
        // each of its points must be one driven, in order, and its class the whole path's.
        let mut it = laid.iter();
        if !leg.laid_tether.iter().all(|p| it.any(|q| q == p)) {
            out.problems.push(format!(
                "leg {k}: the laid tether is not a part of the path driven"
            ));
        }
        match (
            btm.tether_sleeve(&laid),
            btm.tether_sleeve(&leg.laid_tether),
        ) {
            (Ok((a, _)), Ok((b, _))) if a.triangles == b.triangles => {}
            _ => out.problems.push(format!(
                "leg {k}: the laid tether's class differs from the path driven's"
            )),
        }
        laid.clone_from(&leg.laid_tether);
        let leg_len = polyline_m(&leg.retreat_path) + leg.plan.descent_length_m;
        length_m += leg_len;
        // The laid tether pulled taut: its sleeve must be the plan's.
        let (sleeve, _) = match btm.tether_sleeve(&laid) {
            Ok(s) => s,
            Err(e) => {
                out.problems
                    .push(format!("leg {k}: the laid tether has no sleeve: {e}"));
                continue;
            }
        };
        let got: BTreeSet<TriKey> = sleeve
            .triangles
            .iter()
            .map(|&t| tri_key(btm.tri_pts(t)))
            .collect();
        let want: BTreeSet<TriKey> = leg
            .plan
            .sleeve_triangles
            .iter()
            .map(|&t| tri_key(t))
            .collect();
        if got != want {
            out.problems.push(format!(
                "leg {k}: the laid tether's class is not the plan's sleeve ({} vs {} triangles)",
                got.len(),
                want.len()
            ));
        }
        // The reachable-set grid of that sleeve, rebuilt from nothing (no reuse of the
        // planner's grids: the re-check stays independent of them).
        let grid = ReachGrid::new(
            btm,
            &sleeve,
            terrain,
            limits,
            limit_m,
            planner.params().docking_m(terrain.cell_m()),
            &[],
        )?;
        let check_wps = |wps: &[Waypoint], what: &str, out: &mut MissionCheck| {
            for (i, w) in wps.iter().enumerate() {
                out.waypoints_checked += 1;
                let ok = terrain
                    .cell_of(w.point)
                    .is_some_and(|(c, r)| grid.usable(c, r));
                if !ok {
                    out.problems.push(format!(
                        "leg {k}: {what} waypoint {i} at ({:.1}, {:.1}) is in no anchor reachable set",
                        w.point[0], w.point[1]
                    ));
                }
                if w.tether_length_m > limit_m + 1e-9 {
                    out.problems.push(format!(
                        "leg {k}: {what} waypoint {i} needs {:.1} m of tether",
                        w.tether_length_m
                    ));
                }
            }
        };
        check_wps(&leg.plan.descent, "descent", &mut out);
        // Reversible from this target: the walk back to a0, recomputed; from the last target
        // the ascent home must stay in the anchor reachable sets that walk found.
        let idx = |p: Pt| terrain.cell_of(p).and_then(|(c, r)| grid.index(c, r));
        let last = k + 1 == mission.legs.len();
        match (idx(target), idx(mission.anchor)) {
            (Some(g), Some(a)) => {
                out.walks_recomputed += 1;
                match walk(&grid, limits, g, a, limit_m) {
                    Err(f) => out.problems.push(format!(
                        "leg {k}: not reversible from target {}: {}",
                        leg.target,
                        f.describe()
                    )),
                    Ok(w) if last => {
                        let sets = w.union_mask(&grid);
                        check_wps(&mission.ascent, "ascent", &mut out);
                        for (i, wp) in mission.ascent.iter().enumerate() {
                            if idx(wp.point).is_none_or(|j| !sets[j]) {
                                out.problems.push(format!(
                                    "the ascent's waypoint {i} is outside the walk's anchor reachable sets"
                                ));
                            }
                        }
                    }
                    Ok(_) => {}
                }
            }
            _ => out.problems.push(format!(
                "leg {k}: the target or the anchor is outside its sleeve"
            )),
        }
        if last {
            if mission
                .ascent
                .last()
                .is_none_or(|w| dist(w.point, mission.anchor) > cell_tol)
            {
                out.problems
                    .push("the ascent does not end at the anchor".into());
            }
            length_m += mission.ascent_length_m;
        }
    }
    out.length_m = length_m;
    if (length_m - mission.totals.length_m).abs() > 1e-6 * length_m.max(1.0) {
        out.problems.push(format!(
            "the tour's length {:.3} m is not the sum of its legs {length_m:.3} m",
            mission.totals.length_m
        ));
    }
    Ok(out)
}
