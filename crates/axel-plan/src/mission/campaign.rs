//! A campaign: when one rappel cannot serve every target, the targets grouped into rappels from
//! one anchor or from a list of candidate anchors (e.g. DuAxel parking spots on the rim).
//!
//! Greedy set cover, each rappel a whole [`crate::Planner::mission`]: in every round, a mission
//! from each candidate anchor over the targets still unserved; the rappel that visits the most
//! (ties: the lower cost, then the earlier anchor) is taken, its targets removed, and the
//! targets it left out are the boundary, each with the reason its mission gave (not reachable
//! alone from that anchor, or not after the targets it visited). Rounds stop when no anchor
//! serves another target; those left are unreachable, with the reasons of the last round's
//! best anchor. Greedy set cover is within a factor H(n) of the fewest rappels; the count
//! reported is the smallest this search found, not a proven minimum.
//!
//! Entry points: [`crate::Planner::campaign`] → [`Campaign`].
//!
//! May touch: [`super::order`] (missions), [`super::model`], [`super::params`].

use std::time::Instant;

use axel_geom::Pt;
use serde::Serialize;

use super::model::{Mission, Unvisited, UnvisitedReason};
use super::params::MissionParams;
use crate::error::{PlanError, Result};
use crate::planner::Planner;

/// The parameters of a campaign.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct CampaignParams {
    /// Each rappel's mission parameters.
    pub mission: MissionParams,
    /// At most this many rappels (0: no limit).
    pub max_rappels: usize,
}

/// One rappel of a campaign.
#[derive(Debug, Clone, Serialize)]
pub struct Rappel {
    /// Index into the candidate anchors.
    pub anchor_index: usize,
    /// The anchor, DEM frame.
    pub anchor: [f64; 2],
    /// The targets it serves, in visit order (indices into the campaign's targets).
    pub targets: Vec<usize>,
    /// Its mission (target indices in it are into `mission.targets`, the targets still
    /// unserved when it was planned: `offered` maps them back).
    pub mission: Mission,
    /// The campaign's index of each of `mission.targets`.
    pub offered: Vec<usize>,
}

/// Why a rappel ends where it does: the targets still unserved it did not take.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignBoundary {
    /// The rappel (index into `rappels`) the boundary follows.
    pub after_rappel: usize,
    /// Each target left for later, with its reason in that rappel's mission (campaign
    /// indices).
    pub left: Vec<Unvisited>,
}

/// The rappels found.
#[derive(Debug, Clone, Serialize)]
pub struct Campaign {
    /// The candidate anchors.
    pub anchors: Vec<[f64; 2]>,
    /// The targets.
    pub targets: Vec<[f64; 2]>,
    /// The rappels, in the order found (each serving the most of what was left).
    pub rappels: Vec<Rappel>,
    /// The group boundaries, one per rappel that left targets.
    pub boundaries: Vec<CampaignBoundary>,
    /// Targets no rappel serves, with the last round's reasons (campaign indices).
    pub unreachable: Vec<Unvisited>,
    /// Missions planned.
    pub missions_planned: usize,
    /// Seconds.
    pub seconds: f64,
    /// The targets' names, one per target ("" for one without), as the caller gave them
    /// ([`Campaign::with_target_names`]); empty when none were.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub target_names: Vec<String>,
}

impl Campaign {
    /// The campaign with its targets named (one name per target of [`Campaign::targets`], ""
    /// for one without), each rappel's mission with the names of the targets it was offered.
    ///
    /// # Errors
    /// [`PlanError::InvalidParameter`] when `names` does not hold one name per target.
    pub fn with_target_names(mut self, names: Vec<String>) -> Result<Self> {
        super::model::check_target_names(&names, self.targets.len())?;
        for r in &mut self.rappels {
            // `offered` holds the campaign's index of each of the mission's targets.
            r.mission.target_names = r.offered.iter().map(|&j| names[j].clone()).collect();
        }
        self.target_names = names;
        Ok(self)
    }

    /// "target 3" or, named, `target 3 "seep C"` (campaign indices).
    pub fn target_label(&self, index: usize) -> String {
        super::model::target_label(index, &self.target_names)
    }
}

/// `u` with its target indices (its own, and the targets a `NotAfter` was after) mapped
/// through `offered`, and its sentence made again from them.
fn remap(u: &Unvisited, offered: &[usize]) -> Unvisited {
    let reason = match &u.reason {
        UnvisitedReason::NotAfter { after, failures } => UnvisitedReason::NotAfter {
            after: after.iter().map(|&k| offered[k]).collect(),
            failures: failures.clone(),
        },
        other => other.clone(),
    };
    Unvisited {
        target: offered[u.target],
        point: u.point,
        message: reason.describe(),
        reason,
    }
}

impl Planner {
    /// The campaign serving `targets` from the candidate `anchors` (DEM frame): see the module
    /// doc. An error for no anchor, no target, or a mission's error (bad points, parameters).
    pub fn campaign(
        &self,
        anchors: &[Pt],
        targets: &[Pt],
        params: &CampaignParams,
    ) -> Result<Campaign> {
        let t0 = Instant::now();
        if anchors.is_empty() {
            return Err(PlanError::InvalidParameter {
                name: "anchors",
                value: 0.0,
                reason: "a campaign needs at least one candidate anchor",
            });
        }
        let mut left: Vec<usize> = (0..targets.len()).collect();
        let mut rappels = Vec::new();
        let mut boundaries = Vec::new();
        let mut unreachable = Vec::new();
        let mut planned = 0;
        while !left.is_empty() && (params.max_rappels == 0 || rappels.len() < params.max_rappels) {
            let offered: Vec<Pt> = left.iter().map(|&j| targets[j]).collect();
            let mut best: Option<(usize, Mission)> = None;
            for (a, &anchor) in anchors.iter().enumerate() {
                let m = self.mission(anchor, &offered, &params.mission)?;
                planned += 1;
                let better = best.as_ref().is_none_or(|(_, b)| {
                    m.totals.visited > b.totals.visited
                        || (m.totals.visited == b.totals.visited && m.totals.cost < b.totals.cost)
                });
                if better {
                    best = Some((a, m));
                }
            }
            let Some((a, mission)) = best else { break };
            if mission.totals.visited == 0 {
                unreachable = mission.unvisited.iter().map(|u| remap(u, &left)).collect();
                left.clear();
                break;
            }
            let served: Vec<usize> = mission.order.iter().map(|&k| left[k]).collect();
            if !mission.unvisited.is_empty() {
                boundaries.push(CampaignBoundary {
                    after_rappel: rappels.len(),
                    left: mission.unvisited.iter().map(|u| remap(u, &left)).collect(),
                });
            }
            let offered_idx = left.clone();
            left.retain(|j| !served.contains(j));
            rappels.push(Rappel {
                anchor_index: a,
                anchor: anchors[a],
                targets: served,
                mission,
                offered: offered_idx,
            });
        }
        if !left.is_empty() && unreachable.is_empty() {
            // Stopped by max_rappels: the last boundary's reasons.
            if let Some(b) = boundaries.last() {
                unreachable.clone_from(&b.left);
            }
        }
        Ok(Campaign {
            anchors: anchors.to_vec(),
            targets: targets.to_vec(),
            rappels,
            boundaries,
            unreachable,
            missions_planned: planned,
            seconds: t0.elapsed().as_secs_f64(),
            target_names: Vec::new(),
        })
    }
}
