//! What the executor follows ([`PlanInput`]): waypoints in metres in the thesis frame
//! (x up-slope, y across) with the tension predicted at each and, optionally, the
//! intermediate anchor the tether wraps there — built from a leg of the Planner's `Plan`
//! ([`PlanInput::from_plan_at`]: its descent, its ascent, or the round trip) or read from the
//! executor's own JSON:
//! `{"speed_m_s": 0.1, "waypoints": [{"p_in_slope_m": [x, y], "tension_n": T,
//! "anchor_in_slope_m": [x, y]}, …]}` (`anchor_in_slope_m` optional, relative to a₀; the
//! waypoints relative to the rover's start; `anchors_before`, optional, the plan's anchors
//! before the waypoint's own) — and the plant set up as the plan has it at
//! the leg's first waypoint ([`plant_setup`]).
//!
//! Frames: the plan is in the DEM frame (x across, y down the rows, horizontal metres); the
//! plant is one slope plane, the row plane of the leg's first waypoint, and works in the
//! thesis frame (x up-slope, y across; the `_in_slope` names here are thesis-frame ones). A
//! plan's points (waypoints, a₀, the wraps) go onto it by one linear map, [`OntoPlane`]:
//! axel-dyn's `slope_plane_from_dem` (x kept, a step of Δy down the rows taken as
//! ∓Δy / cos α up that plane), then its `thesis_from_dem` turns the DEM's axes into the
//! thesis frame's. A linear map keeps straight lines straight
//! and every point on its side of them, so the plan's tether geometry — which side of the
//! line from a₀ through a wrap the path is on, where it crosses — is the plant's. (Lifting
//! each step by its own row's slope would bend the plan's straight tether lines where the
//! slope changes, and the plant's one-plane tether would wrap and unwrap elsewhere than the
//! plan's; path lengths on rows of other slopes are the price.)
//!
//! May touch: axel-plan's `Plan` (read only), axel-dyn's frames (`slope_plane_from_dem`,
//! `thesis_from_dem`) and rover type,
//! serde.

use serde::{Deserialize, Serialize};

use crate::error::{HwError, Result};

/// The situation at a plan's waypoint where following starts (built by [`plant_setup`]):
/// what a simulated plant is set up to (`sim::plant::Plant::hanging`), and where a real
/// rover's odometry places a₀. The plan's rover (its gravity), one plane of the slope at
/// that waypoint, the rover at the origin facing its most immediate anchor (the arm's tip
/// towards it, as the plan's statics assume), a₀ where the plan has it, and the
/// intermediate anchor the tether already wraps there, if any. Thesis frame (x up-slope, y
/// across, z into the slope), relative to the rover's axle centre at the start.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSetup {
    /// The rover (axel-dyn), with its gravity.
    pub rover: axel_dyn::Rover,
    /// Slope of the plane \[rad\].
    pub slope: f64,
    /// The first anchor a₀ in the slope plane, relative to the rover's start \[m\] (the
    /// tether leaves it at axle height, parallel to the plane).
    pub anchor0_in_slope_m: [f64; 2],
    /// The intermediate anchor the tether already wraps at the start (its most immediate
    /// one, when that is not a₀), relative to the rover's start \[m\]; the tether from a₀
    /// to it lies on the ground.
    pub immediate_in_slope_m: Option<[f64; 2]>,
    /// The plan's intermediate anchors the tether wraps before the immediate one, a₀'s
    /// side first, relative to the rover's start \[m\] (as [`Waypoint::anchors_before`]);
    /// the tether lies from a₀ over them to the immediate one.
    pub wrapped_before_in_slope_m: Vec<[f64; 2]>,
}

/// An intermediate anchor of the plan's tether before a waypoint's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainAnchor {
    /// Where, thesis frame relative to a₀ \[m\] (as [`Waypoint::anchor_in_slope_m`]).
    pub anchor_in_slope_m: [f64; 2],
    /// Which way the tether turns round it, if known (as [`Waypoint::anchor_turn_ccw`]).
    /// JSON key `turn_ccw`, optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_ccw: Option<bool>,
}

/// One waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Position in the slope plane, thesis frame (x up-slope, y across) \[m\], relative to
    /// the rover's start.
    pub p_in_slope_m: [f64; 2],
    /// Tension the plan predicts there \[N\].
    pub tension_n: f64,
    /// The intermediate anchor the tether wraps there, if any (its most immediate anchor
    /// when that is not a₀), thesis frame relative to the first anchor a₀ \[m\] (the
    /// executor places it relative to the plant's a₀). JSON key `anchor_in_slope_m`,
    /// optional. A waypoint whose anchor the plant's tether already wraps on its way to the
    /// one it pulls from asks for an unwrap (the ascent); one the plant does not hold asks
    /// for a wrap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor_in_slope_m: Option<[f64; 2]>,
    /// Which way the tether turns round that anchor, if known: counter-clockwise in the
    /// thesis frame (x up-slope, y across) — its obstacle's side of the tether. A plan's
    /// intermediate anchors carry it; with it the plant wraps at once where the tether's
    /// line already passes through the obstacle's side of the point. JSON key
    /// `anchor_turn_ccw`, optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor_turn_ccw: Option<bool>,
    /// The plan's intermediate anchors its tether wraps before `anchor_in_slope_m`, a₀'s
    /// side first (a₁ … a_{j−1} where that is a_j). Where the rover crosses an anchor's
    /// reachable set between two waypoints (a narrow wedge between two close corners), no
    /// waypoint names that anchor; a plant whose tether pulls from a₀ or one of these wraps
    /// the rest of them on its way, in order, before the waypoint's own. JSON key
    /// `anchors_before`, optional (none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub anchors_before: Vec<ChainAnchor>,
}

/// What the executor follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanInput {
    /// Waypoints in order.
    pub waypoints: Vec<Waypoint>,
    /// Driving speed \[m/s\].
    pub speed_m_s: f64,
    /// The index, along the plan's leg, of the first waypoint (a planner's plan followed
    /// from a start): the reports count from it. JSON key `first_index`, optional (0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub first_index: usize,
}

/// Whether `n` is 0 (serde's skip test).
#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde passes a reference"
)]
fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Which part of a plan to follow, from where, how much and how fast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selection {
    /// The leg of a planner's plan (the executor's own JSON: the descent).
    pub leg: Leg,
    /// The leg's waypoint to start at (a planner's plan only; default
    /// [`PlanInput::with_plant_of`]'s).
    pub start: Option<usize>,
    /// At most this many waypoints from the start (all: `None`).
    pub count: Option<usize>,
    /// Driving speed \[m/s\].
    pub speed_m_s: f64,
}

/// Which part of a planner's plan to follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Leg {
    /// The descent, from the anchor to the goal.
    #[default]
    Descent,
    /// The ascent, from the goal back up, the tether unwrapping its intermediate anchors
    /// in reverse order; it ends at its last waypoint whose tether from a₀ is at least
    /// [`MIN_START_TETHER_M`] long.
    Ascent,
    /// The descent, then the ascent (which ends as [`Leg::Ascent`] does).
    RoundTrip,
}

impl Leg {
    /// Every leg, in the order of their names.
    pub const ALL: [Leg; 3] = [Leg::Descent, Leg::Ascent, Leg::RoundTrip];

    /// The leg's name on the command line: `descent`, `ascent`, `round-trip`.
    pub fn name(self) -> &'static str {
        match self {
            Leg::Descent => "descent",
            Leg::Ascent => "ascent",
            Leg::RoundTrip => "round-trip",
        }
    }

    /// The plan's waypoints of this leg, in the order driven: where the leg's waypoint
    /// indices (a start) count.
    fn waypoints(self, plan: &axel_plan::Plan) -> Vec<&axel_plan::Waypoint> {
        match self {
            Leg::Descent => plan.descent.iter().collect(),
            Leg::Ascent => ascent_to_follow(plan).iter().collect(),
            Leg::RoundTrip => plan.descent.iter().chain(ascent_to_follow(plan)).collect(),
        }
    }
}

/// The plan's ascent up to its last waypoint whose tether from a₀ is at least
/// [`MIN_START_TETHER_M`] long.
fn ascent_to_follow(plan: &axel_plan::Plan) -> &[axel_plan::Waypoint] {
    let end = plan
        .ascent
        .iter()
        .rposition(|w| w.tether_length_m >= MIN_START_TETHER_M)
        .map_or(0, |k| k + 1);
    &plan.ascent[..end]
}

impl std::str::FromStr for Leg {
    type Err = HwError;

    fn from_str(s: &str) -> Result<Self> {
        Leg::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| HwError::InvalidParameter {
                name: "leg",
                value: s.to_owned(),
                reason: "a leg is descent, ascent or round-trip",
            })
    }
}

impl PlanInput {
    /// The descent of a planner's [`axel_plan::Plan`] as the executor's input (see
    /// [`PlanInput::from_plan_at`]), from its first waypoint on.
    pub fn from_plan(plan: &axel_plan::Plan, speed_m_s: f64) -> Result<Self> {
        Self::from_plan_at(plan, Leg::Descent, 0, speed_m_s)
    }

    /// The `leg` of a planner's [`axel_plan::Plan`] (DEM frame: x across, y down the rows,
    /// horizontal metres) from its waypoint `start` on, as the executor's input: each
    /// waypoint relative to that one on the plane of its row ([`OntoPlane`]), in the thesis
    /// thesis frame, with the plan's predicted tension at the rover and its most immediate
    /// anchor when that is not a₀ (relative to a₀, by the same map). What a rover set up
    /// there by [`plant_setup`] follows.
    pub fn from_plan_at(
        plan: &axel_plan::Plan,
        leg: Leg,
        start: usize,
        speed_m_s: f64,
    ) -> Result<Self> {
        let wps = leg.waypoints(plan);
        let first = start_waypoint(&wps, leg, start)?;
        let onto = OntoPlane::of_slope_deg(first.slope_deg);
        let mut waypoints = Vec::with_capacity(wps.len() - start);
        for w in &wps[start..] {
            let Some(tension_n) = w.tension_n else {
                return Err(HwError::InvalidParameter {
                    name: "plan",
                    value: format!("waypoint {:?} has no predicted tension", w.point),
                    reason: "every waypoint to follow needs its predicted tension",
                });
            };
            waypoints.push(Waypoint {
                p_in_slope_m: onto.offset(first.point, w.point),
                tension_n,
                anchor_in_slope_m: immediate_from_a0(plan, onto, w),
                anchor_turn_ccw: turn_ccw(plan, onto, w),
                anchors_before: anchors_before(plan, onto, w),
            });
        }
        let input = Self {
            waypoints,
            speed_m_s,
            first_index: start,
        };
        input.check()?;
        Ok(input)
    }

    /// The `leg` of a planner's `plan` from waypoint `start` on (by default, on the descent
    /// and the round trip the first whose tether from a₀ is at least [`MIN_START_TETHER_M`]
    /// long, on the ascent its first, the goal), with the plant set up there by
    /// [`plant_setup`] for `rover` (the plan does not carry its rover: the planner's
    /// `PlanParams::rover` by default).
    pub fn with_plant_of(
        plan: &axel_plan::Plan,
        speed_m_s: f64,
        leg: Leg,
        start: Option<usize>,
        rover: &axel_dyn::Rover,
    ) -> Result<(Self, PlantSetup)> {
        let start = match (start, leg) {
            (Some(k), _) => k,
            (None, Leg::Ascent) => 0,
            (None, _) => plan
                .descent
                .iter()
                .position(|w| w.tether_length_m >= MIN_START_TETHER_M)
                .ok_or_else(|| HwError::InvalidParameter {
                    name: "plan",
                    value: format!("longest tether {} m", plan.max_tether_length_m),
                    reason: "no descent waypoint with a tether long enough to start on",
                })?,
        };
        let input = Self::from_plan_at(plan, leg, start, speed_m_s)?;
        Ok((input, plant_setup(plan, leg, start, rover)?))
    }

    /// Parses JSON — a `plan.json` of `axel plan` or the executor's own form — with the
    /// plant to follow it on: for a plan, [`PlanInput::with_plant_of`]; for the executor's
    /// own JSON, no set-up (the default plant), and `start` must be `None` and `leg` the
    /// descent.
    pub fn with_plant(
        text: &str,
        speed_m_s: f64,
        leg: Leg,
        start: Option<usize>,
        rover: &axel_dyn::Rover,
    ) -> Result<(Self, Option<PlantSetup>)> {
        if let Ok(plan) = serde_json::from_str::<axel_plan::Plan>(text) {
            let (input, setup) = Self::with_plant_of(&plan, speed_m_s, leg, start, rover)?;
            return Ok((input, Some(setup)));
        }
        if let Some(k) = start {
            return Err(HwError::InvalidParameter {
                name: "plan start",
                value: k.to_string(),
                reason: "a start waypoint applies to a plan.json of `axel plan` only",
            });
        }
        if leg != Leg::Descent {
            return Err(HwError::InvalidParameter {
                name: "leg",
                value: leg.name().to_owned(),
                reason: "a leg applies to a plan.json of `axel plan` only (the executor's own \
                         JSON is one list of waypoints)",
            });
        }
        Ok((Self::from_json(text)?, None))
    }

    /// [`PlanInput::with_plant`] for `selection`, then at most its `count` waypoints (from
    /// the start): what `axel hw sim --plan` and `axel hw run --plan` follow.
    pub fn select(
        text: &str,
        selection: &Selection,
        rover: &axel_dyn::Rover,
    ) -> Result<(Self, Option<PlantSetup>)> {
        let (mut input, setup) = Self::with_plant(
            text,
            selection.speed_m_s,
            selection.leg,
            selection.start,
            rover,
        )?;
        if let Some(n) = selection.count {
            input.waypoints.truncate(n);
        }
        Ok((input, setup))
    }

    /// Parses JSON and checks the numbers.
    pub fn from_json(text: &str) -> Result<Self> {
        let p: Self = serde_json::from_str(text).map_err(|e| HwError::Parse {
            what: "plan (JSON)".into(),
            message: e.to_string(),
        })?;
        p.check()?;
        Ok(p)
    }

    /// Checks the numbers: finite waypoints, tensions ≥ 0, 0 < speed ≤ 0.5 m/s.
    pub(crate) fn check(&self) -> Result<()> {
        let p = self;
        let bad = |v: String| HwError::InvalidParameter {
            name: "plan",
            value: v,
            reason: "finite waypoints, tensions ≥ 0, 0 < speed ≤ 0.5 m/s",
        };
        if !(p.speed_m_s > 0.0 && p.speed_m_s <= 0.5) {
            return Err(bad(format!("speed_m_s = {}", p.speed_m_s)));
        }
        for w in &p.waypoints {
            if !(w.p_in_slope_m.iter().all(|v| v.is_finite())
                && w.anchor_in_slope_m.iter().flatten().all(|v| v.is_finite())
                && w.anchors_before
                    .iter()
                    .all(|a| a.anchor_in_slope_m.iter().all(|v| v.is_finite()))
                && w.tension_n.is_finite()
                && w.tension_n >= 0.0)
            {
                return Err(bad(format!("{w:?}")));
            }
        }
        Ok(())
    }
}

/// The shortest tether a plant set up from a plan starts on by default, and the ascent
/// ends on \[m\]: the length the tension loop was tuned on (a shorter free tether is
/// stiffer, `EA / l`, and raises the loop's gain; the plan's first and last waypoints sit
/// at a₀ itself, where the rover would dock rather than drive).
pub const MIN_START_TETHER_M: f64 = 3.0;

/// The leg's waypoint `start`, or an error naming it.
fn start_waypoint<'a>(
    wps: &[&'a axel_plan::Waypoint],
    leg: Leg,
    start: usize,
) -> Result<&'a axel_plan::Waypoint> {
    wps.get(start)
        .copied()
        .ok_or_else(|| HwError::InvalidParameter {
            name: "plan",
            value: format!(
                "start waypoint {start} of {} waypoints of the {} to follow",
                wps.len(),
                leg.name()
            ),
            reason: "a plan to follow needs waypoints from where it starts",
        })
}

/// The plan's horizontal DEM frame mapped linearly onto one slope plane, in the thesis
/// frame: axel-dyn's `slope_plane_from_dem` (x kept, Δy down the rows taken as ∓Δy / cos α
/// up the plane; α the plane's signed slope, negative: the terrain falls with y, so +y is
/// down-slope), then `thesis_from_dem` with the plane unrolled as one falling with y (up
/// the fall line is −y): thesis x = up the fall line, thesis y = −(DEM x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OntoPlane {
    /// The plane's signed slope \[rad\].
    alpha: f64,
}

impl OntoPlane {
    /// Onto the row plane of signed slope `slope_deg`.
    pub fn of_slope_deg(slope_deg: f64) -> Self {
        Self {
            alpha: slope_deg.to_radians(),
        }
    }

    /// The DEM-frame point `to` relative to `from`, on the plane, in the thesis frame
    /// (x up-slope, y across) \[m\].
    pub fn offset(&self, from: [f64; 2], to: [f64; 2]) -> [f64; 2] {
        let on_plane =
            axel_dyn::slope_plane_from_dem(self.alpha, [to[0] - from[0], to[1] - from[1]]);
        let unrolled = axel_dyn::DemVector([on_plane.across_m, -on_plane.up_m, 0.0]);
        let axel_dyn::ThesisVector([x, y, _]) = axel_dyn::thesis_from_dem(unrolled);
        [x, y]
    }
}

/// Which way the waypoint's tether turns round its most immediate anchor when that is one
/// of the plan's intermediate anchors with a known side, counter-clockwise in the slope
/// frame: the plan's `Side` is seen from above in the DEM frame (Left: counter-clockwise),
/// and the map onto the plane turns the sense over when it mirrors (its determinant < 0:
/// a plane falling with y).
pub(crate) fn turn_ccw(
    plan: &axel_plan::Plan,
    onto: OntoPlane,
    w: &axel_plan::Waypoint,
) -> Option<bool> {
    let j = w.anchor_index.filter(|&j| j >= 1)?;
    anchor_turn_ccw(plan, onto, j - 1)
}

/// As [`turn_ccw`], for the plan's intermediate anchor `k` (`intermediate_anchors[k]`).
fn anchor_turn_ccw(plan: &axel_plan::Plan, onto: OntoPlane, k: usize) -> Option<bool> {
    let side = plan.intermediate_anchors.get(k)?.side?;
    let (e1, e2) = (
        onto.offset([0.0; 2], [1.0, 0.0]),
        onto.offset([0.0; 2], [0.0, 1.0]),
    );
    let mirrors = e1[0] * e2[1] - e1[1] * e2[0] < 0.0;
    Some((side == axel_plan::Side::Left) != mirrors)
}

/// The plan's intermediate anchors before the waypoint's most immediate one a_j (a₁ …
/// a_{j−1}), relative to a₀ on the plane, thesis frame, with their turns; none where its
/// most immediate anchor is a₀, a₁, or not one of the plan's (a corner on the way).
pub(crate) fn anchors_before(
    plan: &axel_plan::Plan,
    onto: OntoPlane,
    w: &axel_plan::Waypoint,
) -> Vec<ChainAnchor> {
    let j = w
        .anchor_index
        .unwrap_or(0)
        .min(plan.intermediate_anchors.len());
    plan.intermediate_anchors[..j.saturating_sub(1)]
        .iter()
        .enumerate()
        .map(|(k, a)| ChainAnchor {
            anchor_in_slope_m: onto.offset(plan.anchor, a.point),
            turn_ccw: anchor_turn_ccw(plan, onto, k),
        })
        .collect()
}

/// The waypoint's most immediate anchor when it is not a₀ (the plan's `anchor_point` off
/// a₀: an intermediate anchor or a corner the tether wraps on the way), relative to a₀ on
/// the plane, thesis frame.
pub(crate) fn immediate_from_a0(
    plan: &axel_plan::Plan,
    onto: OntoPlane,
    w: &axel_plan::Waypoint,
) -> Option<[f64; 2]> {
    let d = [
        w.anchor_point[0] - plan.anchor[0],
        w.anchor_point[1] - plan.anchor[1],
    ];
    (d[0].hypot(d[1]) > 1e-9).then(|| onto.offset(plan.anchor, w.anchor_point))
}

/// The plant as the plan has it at waypoint `start` of its `leg`, for `rover` (the plan's:
/// the planner's `PlanParams::rover`, which the plan does not carry): the plane of that
/// waypoint's row (`slope_deg`), a₀ where the plan's anchor lies from the waypoint (on that
/// plane, as [`PlanInput::from_plan_at`] places the path), and the immediate
/// anchor there when it is not a₀ (with the plan's anchors before it). The plant's tether out is then the plan's `tether_length_m`
/// less the arm (the plan measures to the rover, the plant's tether ends at the arm's tip).
pub fn plant_setup(
    plan: &axel_plan::Plan,
    leg: Leg,
    start: usize,
    rover: &axel_dyn::Rover,
) -> Result<PlantSetup> {
    let w = start_waypoint(&leg.waypoints(plan), leg, start)?;
    let onto = OntoPlane::of_slope_deg(w.slope_deg);
    let a0 = onto.offset(w.point, plan.anchor);
    Ok(PlantSetup {
        rover: rover.clone(),
        slope: w.slope_deg.abs().to_radians(),
        anchor0_in_slope_m: a0,
        immediate_in_slope_m: immediate_from_a0(plan, onto, w)
            .map(|a| [a0[0] + a[0], a0[1] + a[1]]),
        wrapped_before_in_slope_m: anchors_before(plan, onto, w)
            .iter()
            .map(|b| {
                [
                    a0[0] + b.anchor_in_slope_m[0],
                    a0[1] + b.anchor_in_slope_m[1],
                ]
            })
            .collect(),
    })
}
#[cfg(test)]
mod tests {
    use super::*;

    /// The retreat test's block (tests/cli_hw_mission.rs: 2 m high, 31 × 6 cells on a 20°
    /// plane) planned round its right side: the tether turns at two corners of its tether
    /// hole. Every waypoint whose most immediate anchor is the plan's a_j (j ≥ 2) carries
    /// a₁ … a_{j−1} before it, each where the plan has it (relative to a₀, on the plane, as
    /// the waypoint's own anchor is placed) with its turn; the others carry none.
    #[test]
    fn a_waypoint_carries_the_plans_anchors_before_its_own() {
        let t = 20f64.to_radians().tan();
        let dem = axel_terrain::Dem::from_fn(70, 50, 1.0, 1.0, |x, y| {
            let on_block = (20.0..=50.0).contains(&x) && (20.0..=25.0).contains(&y);
            -y * t + if on_block { 2.0 } else { 0.0 }
        })
        .unwrap();
        let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
        let plan = planner.plan([35.0, 3.0], [59.0, 36.0]).unwrap();
        let anchors = &plan.intermediate_anchors;
        assert!(anchors.len() >= 2, "{anchors:?}");
        let input = PlanInput::from_plan(&plan, 0.1).unwrap();
        let onto = OntoPlane::of_slope_deg(plan.descent[0].slope_deg);
        let mut checked = 0;
        for (w, p) in input.waypoints.iter().zip(&plan.descent) {
            let j = p.anchor_index.unwrap_or(0);
            assert_eq!(w.anchors_before.len(), j.saturating_sub(1), "{w:?} {p:?}");
            for (k, b) in w.anchors_before.iter().enumerate() {
                assert_eq!(
                    b.anchor_in_slope_m,
                    onto.offset(plan.anchor, anchors[k].point)
                );
                assert_eq!(b.turn_ccw, anchor_turn_ccw(&plan, onto, k));
                assert!(b.turn_ccw.is_some(), "{b:?}");
                checked += 1;
            }
            if j >= 1 {
                assert_eq!(
                    w.anchor_in_slope_m,
                    Some(onto.offset(plan.anchor, anchors[j - 1].point))
                );
            }
        }
        assert!(checked > 0, "{:?}", plan.descent);
    }

    /// A planner's plan on a plain 30° plane: the descent, 55 m down the rows and 10 m
    /// across, arrives in the thesis frame at x = −55 / cos 30° (down-slope), y = −10 (DEM +x
    /// is the thesis frame's −y), with the plan's tension.
    #[test]
    fn a_planner_plan_is_lifted_onto_the_slope() {
        let t = 30f64.to_radians().tan();
        let dem = axel_terrain::Dem::from_fn(100, 80, 1.0, 1.0, |_, y| -y * t).unwrap();
        let planner = axel_plan::Planner::new(&dem, axel_plan::PlanParams::default()).unwrap();
        let plan = planner.plan([50.0, 5.0], [60.0, 60.0]).unwrap();
        let input = PlanInput::from_plan(&plan, 0.1).unwrap();
        assert_eq!(input.waypoints.len(), plan.descent.len());
        let last = input.waypoints.last().unwrap();
        let want = [-55.0 / 30f64.to_radians().cos(), -10.0];
        assert!((last.p_in_slope_m[0] - want[0]).abs() < 1e-3, "{last:?}");
        assert!((last.p_in_slope_m[1] - want[1]).abs() < 1e-9, "{last:?}");
        assert_eq!(Some(last.tension_n), plan.descent.last().unwrap().tension_n);
        assert!(
            input
                .waypoints
                .iter()
                .all(|w| w.anchor_in_slope_m.is_none())
        );
        // And through the JSON a user would pass to `axel hw sim --plan`.
        let text = serde_json::to_string(&plan).unwrap();
        let rover = axel_plan::PlanParams::default().rover;
        let (read, setup) =
            PlanInput::with_plant(&text, 0.1, Leg::Descent, Some(0), &rover).unwrap();
        assert_eq!(read, input);
        assert_eq!(
            setup,
            Some(plant_setup(&plan, Leg::Descent, 0, &rover).unwrap())
        );
        // A waypoint whose tether wraps an intermediate anchor (a₁, 25 m down the rows and
        // 10 m across from a₀) carries it in the thesis frame relative to a₀: lifted onto
        // the 30° plane, x = −25 / cos 30°, y = −10.
        let mut wrapped = plan.clone();
        let w = wrapped.descent.last_mut().unwrap();
        w.anchor_index = Some(1);
        w.anchor_point = [wrapped.anchor[0] + 10.0, wrapped.anchor[1] + 25.0];
        let input = PlanInput::from_plan(&wrapped, 0.1).unwrap();
        let a = input.waypoints.last().unwrap().anchor_in_slope_m.unwrap();
        // (The plane's slope from f32 heights: within 1e-3 m over 29 m, as above.)
        assert!(
            (a[0] + 25.0 / 30f64.to_radians().cos()).abs() < 1e-3,
            "{a:?}"
        );
        assert!((a[1] + 10.0).abs() < 1e-9, "{a:?}");
        assert!(input.waypoints[0].anchor_in_slope_m.is_none());
    }

    #[test]
    fn parse_refuses_bad_plans() {
        assert!(PlanInput::from_json(r#"{"waypoints": [], "speed_m_s": 0.1}"#).is_ok());
        let e = PlanInput::from_json(r#"{"waypoints": [], "speed_m_s": 3}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed_m_s = 3"), "{e}");
        let e = PlanInput::from_json(
            r#"{"waypoints": [{"p_in_slope_m": [0, 0], "tension_n": -1}], "speed_m_s": 0.1}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("tension_n: -1"), "{e}");
        assert!(
            PlanInput::from_json("{")
                .unwrap_err()
                .to_string()
                .contains("plan (JSON)")
        );
    }
}
