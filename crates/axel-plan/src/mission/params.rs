//! A mission's parameters: how the order of the targets is chosen, which cost it minimises,
//! the rover's speed and the dwell at each target, whether a leg may retreat along the laid
//! tether, and up to how many targets the order is exact.
//!
//! Entry points: [`MissionParams`], [`MissionOrder`], [`MissionCost`],
//! [`MissionParams::validate`].
//!
//! May touch: `crate::error` (the parameter errors), serde.

use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};

/// How the visiting order is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionOrder {
    /// The cheapest order: exact (dynamic programming over subsets of targets with the tether
    /// state) up to [`MissionParams::max_exact`] targets, the greedy heuristic beyond.
    Best,
    /// The targets in the order given (a target no leg reaches is skipped, with its reason).
    Given,
}

impl MissionOrder {
    /// `"best"` or `"given"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Best => "best",
            Self::Given => "given",
        }
    }
}

/// What the order minimises (both are reported).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionCost {
    /// The length driven: every leg's retreat and descent, then the ascent home, metres.
    Length,
    /// The time: the length at the rover's speed plus the dwell at each target, seconds.
    Time,
}

/// When a leg may retreat along the laid tether (reeling it in) to take another corridor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Retreat {
    /// Never: every leg continues the tether laid so far.
    Never,
    /// Only when no continuing sleeve passes (what a replan does).
    WhenStuck,
    /// Always tried beside the continuing leg (the search keeps both when they differ): more
    /// tether states, more legs planned.
    Always,
}

impl Retreat {
    /// `"never"`, `"when_stuck"` or `"always"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Never => "never",
            Self::WhenStuck => "when_stuck",
            Self::Always => "always",
        }
    }
}

/// The parameters of [`crate::Planner::mission`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissionParams {
    /// How the order is chosen.
    pub order: MissionOrder,
    /// What the order minimises.
    pub cost: MissionCost,
    /// The rover's driving speed, m/s (Axel's executor drives at 0.1 m/s).
    pub speed_m_s: f64,
    /// Time spent at each target (measuring), seconds.
    pub dwell_s: f64,
    /// When a leg may retreat along the laid tether.
    pub retreat: Retreat,
    /// Up to this many targets the order is exact; beyond, the greedy heuristic (at most 16).
    pub max_exact: usize,
}

impl Default for MissionParams {
    fn default() -> Self {
        Self {
            order: MissionOrder::Best,
            cost: MissionCost::Length,
            speed_m_s: 0.1,
            dwell_s: 600.0,
            retreat: Retreat::WhenStuck,
            max_exact: 8,
        }
    }
}

/// The most targets [`MissionParams::max_exact`] may allow (2^16 subsets).
pub const MAX_EXACT_LIMIT: usize = 16;

impl MissionParams {
    /// The parameters' own checks: speed finite and > 0, dwell finite and >= 0, `max_exact`
    /// at most [`MAX_EXACT_LIMIT`].
    pub fn validate(&self) -> Result<()> {
        if !(self.speed_m_s.is_finite() && self.speed_m_s > 0.0) {
            return Err(PlanError::InvalidParameter {
                name: "speed_m_s",
                value: self.speed_m_s,
                reason: "must be finite and > 0",
            });
        }
        if !(self.dwell_s.is_finite() && self.dwell_s >= 0.0) {
            return Err(PlanError::InvalidParameter {
                name: "dwell_s",
                value: self.dwell_s,
                reason: "must be finite and >= 0",
            });
        }
        if self.max_exact > MAX_EXACT_LIMIT {
            return Err(PlanError::InvalidParameter {
                name: "max_exact",
                value: self.max_exact as f64,
                reason: "must be at most 16 (the exact order is over subsets)",
            });
        }
        Ok(())
    }

    /// The cost of driving `length_m` and dwelling at `targets` targets, in this mission's
    /// unit (metres or seconds).
    pub fn cost_of(&self, length_m: f64, targets: usize) -> f64 {
        match self.cost {
            MissionCost::Length => length_m,
            MissionCost::Time => length_m / self.speed_m_s + targets as f64 * self.dwell_s,
        }
    }
}
