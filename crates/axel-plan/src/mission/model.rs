//! A mission's result as plain data (serde): the legs in visit order (each with its plan: the
//! tether's class at the target, its descent, the way back from there), the ascent home,
//! per target the arrival tension, the margin to θ_max and the tether used, per tour the
//! length, time, peak tensions and wraps, and the targets not visited with their reasons.
//!
//! Entry points: [`Mission`], [`MissionLeg`], [`TargetReport`], [`Unvisited`],
//! [`UnvisitedReason`], [`MissionTotals`], [`MissionWrap`], [`MissionSearch`],
//! [`MissionWarning`] (the legs' plan warnings, each once, by [`Mission::warnings`]); the
//! targets' names a caller gives ([`Mission::with_target_names`], [`Mission::target_label`]).
//!
//! Frame: every point in the DEM frame (x across, y down the rows, metres).
//!
//! May touch: [`crate::model`] (plans, waypoints, failures), [`super::params`], `crate::error`,
//! serde.

use serde::{Deserialize, Serialize};

use super::params::MissionParams;
use crate::error::{PlanError, Result};
use crate::model::{Failure, Plan, Waypoint};
use crate::planner::ReplanMode;

/// One leg: from the tether laid so far to the next target.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionLeg {
    /// The target reached (index into the targets given).
    pub target: usize,
    /// Continue the laid tether's class (the first leg: from the anchor) or retreat along it.
    pub mode: ReplanMode,
    /// Index into the tether laid before the leg where its descent starts.
    pub retreat_index: usize,
    /// Where a retreat goes back to (`None` on continue).
    pub retreat_to: Option<[f64; 2]>,
    /// The retreat driven (the laid path backwards), empty on continue.
    pub retreat_path: Vec<[f64; 2]>,
    /// Its length, metres.
    pub retreat_length_m: f64,
    /// On a retreat: why the continuing sleeves failed, best first.
    pub continue_failures: Vec<Failure>,
    /// The leg's length (retreat and descent), metres.
    pub length_m: f64,
    /// The plan of the tether's class at the target: its `descent` is the leg's descent (from
    /// where the leg starts), its `ascent` the way back to the anchor from this target.
    pub plan: Plan,
    /// The tether laid when the rover is at the target (the path driven from the anchor).
    pub laid_tether: Vec<[f64; 2]>,
}

/// What the rover meets at one target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetReport {
    /// Index into the targets given.
    pub target: usize,
    /// Its position, DEM frame.
    pub point: [f64; 2],
    /// Visit number, 1 first.
    pub visit: usize,
    /// Predicted tension at the rover on arrival, newtons (`None`: no static equilibrium).
    pub arrival_tension_n: Option<f64>,
    /// Predicted tension at the anchor a₀ on arrival (capstan at the wraps), newtons.
    pub arrival_anchor_tension_n: Option<f64>,
    /// The tether angle at the target in its slope plane, degrees.
    pub tether_angle_deg: f64,
    /// The controllable limit toward that side there, degrees.
    pub theta_max_deg: f64,
    /// `theta_max_deg − |tether_angle_deg|`, degrees (≥ 0 on a plan).
    pub margin_deg: f64,
    /// Taut tether paid out at the target, metres (3-D).
    pub tether_length_m: f64,
    /// The tether's length, metres.
    pub tether_limit_m: f64,
    /// Intermediate anchors the tether holds at the target.
    pub wraps: usize,
    /// Distance driven from the anchor when the rover arrives, metres.
    pub arrival_distance_m: f64,
    /// Time from the start when the rover arrives (driving and the dwells before), seconds.
    pub arrival_s: f64,
}

/// Why a target is not on the tour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum UnvisitedReason {
    /// The point is not on ground the rover can stand on, or not in the anchor's region.
    Point {
        /// What the planner said.
        message: String,
    },
    /// No sleeve from the anchor admits it even alone: each sleeve's failure, best first
    /// (empty when the search's filters left none: see `message`).
    NotAlone {
        /// The sleeves' failures.
        failures: Vec<Failure>,
        /// A sentence.
        message: String,
    },
    /// Reachable alone, but no leg reaches it from the tether laid through the targets
    /// visited before it (continue, and retreat where allowed, both fail).
    NotAfter {
        /// The targets visited before, in order (indices into the targets given).
        after: Vec<usize>,
        /// The failures of the last legs tried to it, best first.
        failures: Vec<Failure>,
    },
}

impl UnvisitedReason {
    /// A sentence, its points in the DEM frame.
    pub fn describe(&self) -> String {
        self.describe_in(&|p| format!("({:.1}, {:.1})", p[0], p[1]))
    }

    /// [`UnvisitedReason::describe`] with each point (DEM frame) written by `point` (a
    /// georeferenced DEM's map coordinates, as the targets were typed).
    pub fn describe_in(&self, point: &dyn Fn([f64; 2]) -> String) -> String {
        match self {
            Self::Point { message } => message.clone(),
            Self::NotAlone { failures, message } => match failures.first() {
                Some(f) => format!("no plan even alone: {}", f.describe_in(point)),
                None => format!("no plan even alone: {message}"),
            },
            Self::NotAfter { after, failures } => format!(
                "reachable alone, not after targets {after:?}: {}",
                failures
                    .first()
                    .map_or_else(|| "no leg found".into(), |f| f.describe_in(point))
            ),
        }
    }
}

/// A target not visited.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unvisited {
    /// Index into the targets given.
    pub target: usize,
    /// Its position.
    pub point: [f64; 2],
    /// Why.
    pub reason: UnvisitedReason,
    /// The reason as a sentence.
    pub message: String,
}

/// An obstacle corner the tether wraps somewhere on the tour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionWrap {
    /// The corner, DEM frame.
    pub point: [f64; 2],
    /// Its obstacle, when known.
    pub obstacle_id: Option<u32>,
    /// Whether it is a corner of a no-data hole (unknown ground assumed to hold the tether;
    /// see [`crate::PlanAnchor::on_nodata`]).
    #[serde(default)]
    pub on_nodata: bool,
    /// The legs (indices into `legs`) whose tether at the target holds it.
    pub legs: Vec<usize>,
    /// The largest turning there, degrees.
    pub max_wrap_deg: f64,
}

/// The tour's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionTotals {
    /// Targets visited.
    pub visited: usize,
    /// Length driven: retreats, descents, the ascent home, metres.
    pub length_m: f64,
    /// Driving time at the rover's speed, seconds.
    pub drive_s: f64,
    /// Dwell at the targets, seconds.
    pub dwell_s: f64,
    /// `drive_s + dwell_s`.
    pub time_s: f64,
    /// The cost minimised (metres or seconds, by the parameters).
    pub cost: f64,
    /// Peak predicted tension at the rover over every descent and the ascent home, newtons.
    pub peak_tension_n: f64,
    /// Peak predicted tension at the anchor a₀ (capstan), newtons.
    pub peak_anchor_tension_n: f64,
    /// Longest taut tether on the tour, metres (3-D).
    pub max_tether_length_m: f64,
    /// Every wrap.
    pub wraps: Vec<MissionWrap>,
}

/// How the order was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionSearch {
    /// `"exact"`, `"heuristic"` or `"given"`.
    pub method: String,
    /// Tether states (targets visited, last target, class) kept.
    pub states: usize,
    /// Legs asked for (each a continue and, as the retreat policy allows, a retreat search;
    /// many answered from the mission's memory of the searches already made).
    pub legs_planned: usize,
    /// Seconds.
    pub seconds: f64,
}

/// A mission: one descent from the anchor visiting targets and back (read back from a
/// mission.json by `axel hw sim --mission`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mission {
    /// The anchor a₀, DEM frame.
    pub anchor: [f64; 2],
    /// The targets given.
    pub targets: Vec<[f64; 2]>,
    /// Visit order (indices into `targets`).
    pub order: Vec<usize>,
    /// The legs, in visit order.
    pub legs: Vec<MissionLeg>,
    /// Per visited target, in visit order.
    pub visits: Vec<TargetReport>,
    /// The targets not visited, with their reasons.
    pub unvisited: Vec<Unvisited>,
    /// The ascent home from the last target (the last leg's plan's ascent).
    pub ascent: Vec<Waypoint>,
    /// Its length, metres.
    pub ascent_length_m: f64,
    /// The tour's figures.
    pub totals: MissionTotals,
    /// How the order was found.
    pub search: MissionSearch,
    /// The parameters.
    pub params: MissionParams,
    /// The tether's length, metres.
    pub tether_length_m: f64,
    /// The targets' names, one per target ("" for one without), as the caller gave them
    /// ([`Mission::with_target_names`]; a GeoJSON feature's `name`); empty when none were.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub target_names: Vec<String>,
}

/// A warning of the legs' plans (a wrap on a no-data hole, waypoints without a static
/// equilibrium), once for all the legs that gave it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MissionWarning {
    /// The plan's warning, as [`Plan::warnings`] words it.
    pub text: String,
    /// The visits (1 for the first leg, in visit order) whose plans gave it.
    pub visits: Vec<usize>,
}

impl MissionWarning {
    /// The warning with its visits: "visit 2: …", "visits 1, 3: …".
    pub fn labelled(&self) -> String {
        let visits: Vec<String> = self.visits.iter().map(ToString::to_string).collect();
        let plural = if visits.len() > 1 { "s" } else { "" };
        format!("visit{plural} {}: {}", visits.join(", "), self.text)
    }
}

/// `names` holds one name per target of `n`.
pub(super) fn check_target_names(names: &[String], n: usize) -> Result<()> {
    if names.len() == n {
        Ok(())
    } else {
        Err(PlanError::InvalidParameter {
            name: "target_names",
            value: names.len() as f64,
            reason: "must hold one name per target",
        })
    }
}

/// Target `index`'s name in `names` (one per target, "" for none), when it has one.
fn target_name(index: usize, names: &[String]) -> Option<&str> {
    names
        .get(index)
        .map(String::as_str)
        .filter(|n| !n.is_empty())
}

/// "target 3", or `target 3 "seep C"` when `names` names it.
pub(super) fn target_label(index: usize, names: &[String]) -> String {
    match target_name(index, names) {
        Some(name) => format!("target {index} \"{name}\""),
        None => format!("target {index}"),
    }
}

impl Mission {
    /// The mission with its targets named: `names` holds one name per target, in the order
    /// of [`Mission::targets`] ("" for a target without one).
    ///
    /// # Errors
    /// [`PlanError::InvalidParameter`] when `names` does not hold one name per target.
    pub fn with_target_names(mut self, names: Vec<String>) -> Result<Self> {
        check_target_names(&names, self.targets.len())?;
        self.target_names = names;
        Ok(self)
    }

    /// Target `index`'s name, when it has one.
    pub fn target_name(&self, index: usize) -> Option<&str> {
        target_name(index, &self.target_names)
    }

    /// "target 3" or, named, `target 3 "seep C"`: how every output names target `index`.
    pub fn target_label(&self, index: usize) -> String {
        target_label(index, &self.target_names)
    }

    /// The legs' plan warnings, each text once (in the order first given), with the visits
    /// whose legs gave it.
    pub fn warnings(&self) -> Vec<MissionWarning> {
        let mut warned: Vec<MissionWarning> = Vec::new();
        for (k, leg) in self.legs.iter().enumerate() {
            for text in &leg.plan.warnings {
                match warned.iter_mut().find(|w| w.text == *text) {
                    Some(w) if w.visits.last() != Some(&(k + 1)) => w.visits.push(k + 1),
                    Some(_) => {}
                    None => warned.push(MissionWarning {
                        text: text.clone(),
                        visits: vec![k + 1],
                    }),
                }
            }
        }
        warned
    }
}
