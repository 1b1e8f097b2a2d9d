//! What the executor follows of a mission ([`MissionInput`]): a planner's
//! [`axel_plan::Mission`] (DEM frame) turned into the segments driven one after the other on
//! one rover — per leg, the retreat back along the laid tether when the leg retreats, then
//! the leg's descent to its target; at the end the ascent home — each a [`PlanInput`] whose
//! waypoints carry the plan's predicted tension and the anchor the tether wraps there
//! (`anchor_in_slope_m`, `anchor_turn_ccw`, and the plan's anchors before it,
//! `anchors_before`), so that the wraps of one leg stay held into the
//! next and the ascent asks for the unwraps. The plant is set up once
//! ([`plant_setup`] at the first leg's descent waypoint on at least
//! [`MIN_START_TETHER_M`] of tether), and every point of the tour goes onto that one plane by
//! one linear map ([`OntoPlane`]), relative to that start: the segments share one frame.
//!
//! Retreats: a mission's `retreat_path` is the laid path driven backwards (points only); each
//! point takes the prediction (tension, anchor) of the nearest waypoint of the tour planned
//! so far (the earlier legs' descents, the previous leg's way back), at most
//! [`RETREAT_MATCH_M`] away.
//!
//! May touch: axel-plan's `Mission` and `Plan` (read only), [`super::plan_input`].

use serde::Serialize;

use super::follow::ARRIVAL_M;
use super::plan_input::{
    Leg, MIN_START_TETHER_M, OntoPlane, PlanInput, PlantSetup, Waypoint, anchors_before,
    immediate_from_a0, plant_setup, turn_ccw,
};
use crate::error::{HwError, Result};

/// The farthest a retreat point may lie from every waypoint planned before it \[m\]: the
/// laid path is made of the descents driven, so its points lie on them; further off, the
/// mission's retreat is not along its own tether.
pub const RETREAT_MATCH_M: f64 = 5.0;

/// The farthest a leg's descent may start from where the tour before it ends \[m\]: a leg
/// starts where the rover is (the previous target, or the end of its retreat).
pub const LEG_START_MATCH_M: f64 = 1.0;

/// What a segment of the tour is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SegmentKind {
    /// Leg `leg`'s retreat back along the laid tether.
    Retreat {
        /// Index into the mission's legs.
        leg: usize,
    },
    /// Leg `leg`'s descent to its target (the last waypoint).
    Descent {
        /// Index into the mission's legs.
        leg: usize,
        /// The target (index into the mission's targets).
        target: usize,
    },
    /// The ascent home from the last target.
    AscentHome,
}

impl SegmentKind {
    /// A phrase naming the segment: `leg 2's retreat`, `leg 2's descent to target 4`,
    /// `the ascent home`.
    pub fn describe(self) -> String {
        match self {
            Self::Retreat { leg } => format!("leg {leg}'s retreat"),
            Self::Descent { leg, target } => format!("leg {leg}'s descent to target {target}"),
            Self::AscentHome => "the ascent home".to_owned(),
        }
    }
}

/// One segment: what it is and its waypoints, relative to the tour's start (the plant's
/// origin), thesis frame; `first_index` counts along the tour.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// What it is.
    pub kind: SegmentKind,
    /// Its waypoints (relative to the tour's start, not to the segment's).
    pub input: PlanInput,
    /// The plan's tether at each waypoint (to the rover, 3-D) \[m\].
    pub tether_length_m: Vec<f64>,
}

/// A mission to follow: the plant at its start and the segments in order.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionInput {
    /// The plant as the first leg's plan has it at the start.
    pub setup: PlantSetup,
    /// The segments, in the order driven.
    pub segments: Vec<Segment>,
    /// The targets visited, DEM frame (indices as the mission's `targets`).
    pub targets: Vec<[f64; 2]>,
    /// The plan's predicted tether at the end of the ascent home (to the rover) \[m\].
    pub end_tether_length_m: f64,
}

/// A waypoint of the tour being built: the plant-frame waypoint and the plan's tether.
struct Point {
    w: Waypoint,
    tether_m: f64,
    dem: [f64; 2],
}

/// The invalid-mission error.
fn bad(value: String, reason: &'static str) -> HwError {
    HwError::InvalidParameter {
        name: "mission",
        value,
        reason,
    }
}

impl MissionInput {
    /// The tour of `mission` for `rover` at `speed_m_s`: the plant set up at the first leg's
    /// first descent waypoint on at least [`MIN_START_TETHER_M`] of tether, each leg's retreat
    /// (if any) and descent, the ascent home up to its last waypoint on at least
    /// [`MIN_START_TETHER_M`] (as [`Leg::Ascent`] ends). Refuses a mission without legs, with
    /// legs from another anchor, a first leg that retreats, a waypoint without a predicted
    /// tension, a leg that does not start where the tour before it ends, or a retreat not along
    /// the tour's own path.
    pub fn from_mission(
        mission: &axel_plan::Mission,
        speed_m_s: f64,
        rover: &axel_dyn::Rover,
    ) -> Result<Self> {
        let Some(first) = mission.legs.first() else {
            return Err(bad(
                format!("{} legs", mission.legs.len()),
                "a mission to follow visits at least one target",
            ));
        };
        for (k, leg) in mission.legs.iter().enumerate() {
            let d = leg.plan.anchor;
            if (d[0] - mission.anchor[0]).hypot(d[1] - mission.anchor[1]) > 1e-6 {
                return Err(bad(
                    format!(
                        "leg {k}'s plan from anchor {:?}, the mission's is {:?}",
                        leg.plan.anchor, mission.anchor
                    ),
                    "every leg's plan is from the mission's anchor",
                ));
            }
            if leg.target >= mission.targets.len() {
                return Err(bad(
                    format!(
                        "leg {k}'s target {} of {} targets",
                        leg.target,
                        mission.targets.len()
                    ),
                    "a leg's target indexes the mission's targets",
                ));
            }
        }
        if !first.retreat_path.is_empty() {
            return Err(bad(
                "leg 0 retreats".to_owned(),
                "the first leg starts from the anchor: nothing is laid to retreat along",
            ));
        }
        let start = first
            .plan
            .descent
            .iter()
            .position(|w| w.tether_length_m >= MIN_START_TETHER_M)
            .ok_or_else(|| {
                bad(
                    format!(
                        "leg 0's longest tether {} m",
                        first.plan.max_tether_length_m
                    ),
                    "no descent waypoint of the first leg with a tether long enough to start on",
                )
            })?;
        let setup = plant_setup(&first.plan, Leg::Descent, start, rover)?;
        let origin = first.plan.descent[start].clone();
        let onto = OntoPlane::of_slope_deg(origin.slope_deg);
        let point = |plan: &axel_plan::Plan, w: &axel_plan::Waypoint| -> Result<Point> {
            let Some(tension_n) = w.tension_n else {
                return Err(bad(
                    format!("waypoint {:?} has no predicted tension", w.point),
                    "every waypoint to follow needs its predicted tension",
                ));
            };
            Ok(Point {
                w: Waypoint {
                    p_in_slope_m: onto.offset(origin.point, w.point),
                    tension_n,
                    anchor_in_slope_m: immediate_from_a0(plan, onto, w),
                    anchor_turn_ccw: turn_ccw(plan, onto, w),
                    anchors_before: anchors_before(plan, onto, w),
                },
                tether_m: w.tether_length_m,
                dem: w.point,
            })
        };
        let mut segments = Vec::new();
        let mut next_index = 0;
        let mut at = origin.point;
        let mut push = |kind: SegmentKind, points: Vec<Point>, at: &mut [f64; 2]| -> Result<()> {
            if let Some(last) = points.last() {
                *at = last.dem;
            }
            let input = PlanInput {
                speed_m_s,
                first_index: next_index,
                waypoints: points.iter().map(|p| p.w.clone()).collect(),
            };
            next_index += points.len();
            let tether_length_m = points.iter().map(|p| p.tether_m).collect();
            input.check()?;
            segments.push(Segment {
                kind,
                input,
                tether_length_m,
            });
            Ok(())
        };
        for (k, leg) in mission.legs.iter().enumerate() {
            if k > 0 && !leg.retreat_path.is_empty() {
                // The predictions planned so far: the earlier legs' descents, the previous
                // leg's way back to the anchor.
                let prev = &mission.legs[k - 1];
                let known: Vec<(&axel_plan::Plan, &axel_plan::Waypoint)> = mission.legs[..k]
                    .iter()
                    .flat_map(|l| l.plan.descent.iter().map(move |w| (&l.plan, w)))
                    .chain(prev.plan.ascent.iter().map(|w| (&prev.plan, w)))
                    .collect();
                let mut points = Vec::with_capacity(leg.retreat_path.len());
                for &p in &leg.retreat_path {
                    let d = |w: &axel_plan::Waypoint| (w.point[0] - p[0]).hypot(w.point[1] - p[1]);
                    let (plan, w) = known
                        .iter()
                        .min_by(|a, b| d(a.1).total_cmp(&d(b.1)))
                        .copied()
                        .ok_or_else(|| {
                            bad(format!("leg {k}"), "nothing planned to retreat along")
                        })?;
                    if d(w) > RETREAT_MATCH_M {
                        return Err(bad(
                            format!(
                                "leg {k}'s retreat point {p:?} is {:.2} m from the tour planned before it",
                                d(w)
                            ),
                            "a retreat goes back along the laid tether (the tour's own path)",
                        ));
                    }
                    let mut q = point(plan, w)?;
                    q.w.p_in_slope_m = onto.offset(origin.point, p);
                    q.dem = p;
                    points.push(q);
                }
                drop_leading_at(&mut points, onto, origin.point, at);
                push(SegmentKind::Retreat { leg: k }, points, &mut at)?;
            }
            let descent = if k == 0 {
                &leg.plan.descent[start..]
            } else {
                &leg.plan.descent[..]
            };
            let Some(d0) = descent.first() else {
                return Err(bad(
                    format!("leg {k} has no descent"),
                    "every leg drives to its target",
                ));
            };
            let gap = (d0.point[0] - at[0]).hypot(d0.point[1] - at[1]);
            if gap > LEG_START_MATCH_M {
                return Err(bad(
                    format!(
                        "leg {k}'s descent starts at {:?}, {gap:.2} m from where the tour before it ends, {at:?}",
                        d0.point
                    ),
                    "a leg starts where the rover is (the previous target or the end of its retreat)",
                ));
            }
            let mut points = descent
                .iter()
                .map(|w| point(&leg.plan, w))
                .collect::<Result<Vec<_>>>()?;
            if k > 0 {
                drop_leading_at(&mut points, onto, origin.point, at);
            }
            if points.is_empty() {
                return Err(bad(
                    format!("leg {k}'s descent ends where it starts"),
                    "every leg drives to its target",
                ));
            }
            push(
                SegmentKind::Descent {
                    leg: k,
                    target: leg.target,
                },
                points,
                &mut at,
            )?;
        }
        let last = mission.legs.last().unwrap_or(first);
        let end = mission
            .ascent
            .iter()
            .rposition(|w| w.tether_length_m >= MIN_START_TETHER_M)
            .map_or(0, |k| k + 1);
        let mut points = mission.ascent[..end]
            .iter()
            .map(|w| point(&last.plan, w))
            .collect::<Result<Vec<_>>>()?;
        drop_leading_at(&mut points, onto, origin.point, at);
        let end_tether_length_m = points.last().map_or(0.0, |p| p.tether_m);
        if !points.is_empty() {
            push(SegmentKind::AscentHome, points, &mut at)?;
        }
        Ok(Self {
            setup,
            segments,
            targets: mission.targets.clone(),
            end_tether_length_m,
        })
    }
}

/// Drops the leading points within [`ARRIVAL_M`] (on the plane) of `at`, where the tour
/// before them ends: a zero-length step reads as a corner to the pursuit.
fn drop_leading_at(points: &mut Vec<Point>, onto: OntoPlane, origin: [f64; 2], at: [f64; 2]) {
    let here = onto.offset(origin, at);
    let n = points
        .iter()
        .take_while(|p| {
            let q = p.w.p_in_slope_m;
            (q[0] - here[0]).hypot(q[1] - here[1]) < ARRIVAL_M
        })
        .count();
    points.drain(..n);
}
