//! A [`Mission`] from the legs the order chose: each leg with its plan and the tether laid at
//! its target, the per-target figures (arrival tension, margin to θ_max, tether used, arrival
//! distance and time), the tour's totals (length, time, peak tensions at the rover and the
//! anchor, every wrap), the ascent home (the last leg's plan's ascent).
//!
//! Entry points (module-internal): `assemble`, `empty`.
//!
//! May touch: [`super::legs`], [`super::model`], [`super::params`], [`crate::planner`] (the
//! terrain and the angle limits, read only), [`crate::model`].

use axel_geom::Pt;

use super::legs::LegOption;
use super::model::{
    Mission, MissionLeg, MissionSearch, MissionTotals, MissionWrap, TargetReport, Unvisited,
    UnvisitedReason,
};
use super::params::MissionParams;
use crate::model::Waypoint;
use crate::planner::{Planner, ReplanMode};

/// What the order chose.
pub(super) struct Chosen<'a> {
    pub(super) anchor: Pt,
    pub(super) targets: &'a [Pt],
    /// (target, leg), in visit order.
    pub(super) legs: Vec<(usize, LegOption)>,
    pub(super) unvisited: Vec<Unvisited>,
    pub(super) params: &'a MissionParams,
    pub(super) search: MissionSearch,
}

/// The tension figures of a run of waypoints: (rover, anchor, tether length) peaks.
fn peaks<'a>(wps: impl Iterator<Item = &'a Waypoint>) -> (f64, f64, f64) {
    wps.fold((0.0, 0.0, 0.0), |(t, a, l), w| {
        (
            w.tension_n.map_or(t, |x| t.max(x)),
            w.anchor_tension_n.map_or(a, |x| a.max(x)),
            l.max(w.tether_length_m),
        )
    })
}

/// The mission of `chosen`.
pub(super) fn assemble(planner: &Planner, chosen: Chosen<'_>) -> Mission {
    let Chosen {
        anchor,
        targets,
        legs,
        unvisited,
        params,
        search,
    } = chosen;
    let limit_m = planner.params().tether_length_m;
    let terrain = planner.terrain();
    let limits = planner.angle_limits();
    let mut out_legs = Vec::with_capacity(legs.len());
    let mut visits = Vec::with_capacity(legs.len());
    let mut wraps: Vec<MissionWrap> = Vec::new();
    let (mut distance_m, mut peak) = (0.0, (0.0f64, 0.0f64, 0.0f64));
    for (k, (target, leg)) in legs.into_iter().enumerate() {
        distance_m += leg.length_m();
        let p = peaks(leg.plan.descent.iter());
        peak = (peak.0.max(p.0), peak.1.max(p.1), peak.2.max(p.2));
        let arrival = leg.plan.descent.last();
        let theta_deg = arrival.map_or(0.0, |w| w.tether_angle_deg);
        let row = terrain.cell_of(targets[target]).map_or(0, |c| c.1);
        let theta_max_deg = limits
            .limit_toward(row, theta_deg.to_radians())
            .to_degrees();
        visits.push(TargetReport {
            target,
            point: targets[target],
            visit: k + 1,
            arrival_tension_n: arrival.and_then(|w| w.tension_n),
            arrival_anchor_tension_n: arrival.and_then(|w| w.anchor_tension_n),
            tether_angle_deg: theta_deg,
            theta_max_deg,
            margin_deg: theta_max_deg - theta_deg.abs(),
            tether_length_m: arrival.map_or(0.0, |w| w.tether_length_m),
            tether_limit_m: limit_m,
            wraps: leg.plan.intermediate_anchors.len(),
            arrival_distance_m: distance_m,
            arrival_s: distance_m / params.speed_m_s + k as f64 * params.dwell_s,
        });
        for a in &leg.plan.intermediate_anchors {
            match wraps.iter_mut().find(|w| w.point == a.point) {
                Some(w) => {
                    w.legs.push(k);
                    w.max_wrap_deg = w.max_wrap_deg.max(a.wrap_deg.abs());
                }
                None => wraps.push(MissionWrap {
                    point: a.point,
                    obstacle_id: a.obstacle_id,
                    on_nodata: a.on_nodata,
                    legs: vec![k],
                    max_wrap_deg: a.wrap_deg.abs(),
                }),
            }
        }
        out_legs.push(MissionLeg {
            target,
            mode: leg.mode,
            retreat_index: leg.retreat_index,
            retreat_to: (leg.mode == ReplanMode::Retreat)
                .then(|| leg.retreat_path.last().copied())
                .flatten(),
            length_m: leg.length_m(),
            retreat_length_m: leg.retreat_length_m,
            retreat_path: leg.retreat_path,
            continue_failures: leg
                .continue_failures
                .into_iter()
                .map(|v| v.failure)
                .collect(),
            laid_tether: leg.after.laid_path().to_vec(),
            plan: leg.plan,
        });
    }
    let (ascent, ascent_length_m) = out_legs.last().map_or((Vec::new(), 0.0), |l| {
        (l.plan.ascent.clone(), l.plan.ascent_length_m)
    });
    let p = peaks(ascent.iter());
    peak = (peak.0.max(p.0), peak.1.max(p.1), peak.2.max(p.2));
    let length_m = distance_m + ascent_length_m;
    let n = visits.len();
    let drive_s = length_m / params.speed_m_s;
    let dwell_s = n as f64 * params.dwell_s;
    Mission {
        anchor,
        targets: targets.to_vec(),
        order: visits.iter().map(|v| v.target).collect(),
        legs: out_legs,
        visits,
        unvisited,
        ascent,
        ascent_length_m,
        totals: MissionTotals {
            visited: n,
            length_m,
            drive_s,
            dwell_s,
            time_s: drive_s + dwell_s,
            cost: params.cost_of(length_m, n),
            peak_tension_n: peak.0,
            peak_anchor_tension_n: peak.1,
            max_tether_length_m: peak.2,
            wraps,
        },
        search,
        params: *params,
        tether_length_m: limit_m,
        target_names: Vec::new(),
    }
}

/// A mission visiting nothing: every target with `reason(target)`.
pub(super) fn empty(
    planner: &Planner,
    anchor: Pt,
    targets: &[Pt],
    params: &MissionParams,
    reason: impl Fn(usize) -> UnvisitedReason,
) -> Mission {
    let unvisited = (0..targets.len())
        .map(|j| {
            let r = reason(j);
            Unvisited {
                target: j,
                point: targets[j],
                message: r.describe(),
                reason: r,
            }
        })
        .collect();
    assemble(
        planner,
        Chosen {
            anchor,
            targets,
            legs: Vec::new(),
            unvisited,
            params,
            search: MissionSearch {
                method: "none".into(),
                states: 0,
                legs_planned: 0,
                seconds: 0.0,
            },
        },
    )
}
