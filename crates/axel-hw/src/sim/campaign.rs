//! Fault campaigns: many seeded runs of one fault kind on the simulated rover, with the
//! latency statistics the issue asks for (p50, p99, max of fault → last quick-stop ack).
//!
//! May touch: [`SimRover`], the percentile helper of [`crate::control`].

use serde::Serialize;

use super::fault::{ALL_KINDS, FaultKind, FaultSpec};
use super::rover::{SimOptions, SimRover};
use crate::config::RoverConfig;
use crate::control::percentile::percentile;
use crate::error::Result;

/// Latency statistics of one fault kind.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignStats {
    /// The kind.
    pub kind: FaultKind,
    /// Runs.
    pub runs: usize,
    /// Runs that ended with every drive stopped.
    pub stopped_runs: usize,
    /// Median latency \[ms\].
    pub p50_ms: f64,
    /// 99th percentile \[ms\] (nearest rank).
    pub p99_ms: f64,
    /// Largest \[ms\].
    pub max_ms: f64,
    /// Median detection time \[ms\].
    pub detection_p50_ms: f64,
}

/// The fault time of a campaign when no fault gives one \[s\] (after the drives have
/// settled into driving).
pub const DEFAULT_AT_S: f64 = 0.3;

/// `axel hw sim --runs`: a campaign of `runs` seeded runs (seeds `seed0..`) for each kind
/// of `faults` (every kind, [`ALL_KINDS`], when none is given), each injected at the first
/// fault's time ([`DEFAULT_AT_S`] when none is given).
pub fn run_kinds(
    cfg: &RoverConfig,
    faults: &[FaultSpec],
    runs: usize,
    seed0: u64,
) -> Result<Vec<CampaignStats>> {
    if runs == 0 {
        return Err(crate::HwError::InvalidParameter {
            name: "runs",
            value: "0".to_owned(),
            reason: "a campaign needs at least 1 run",
        });
    }
    let kinds: Vec<FaultKind> = if faults.is_empty() {
        ALL_KINDS.to_vec()
    } else {
        faults.iter().map(|f| f.kind).collect()
    };
    let at = faults.first().map_or(DEFAULT_AT_S, |f| f.at_s);
    kinds
        .iter()
        .map(|&k| run(cfg, k, runs, seed0, at))
        .collect()
}

/// Runs `runs` seeded simulations (seeds `seed0..`) with `kind` injected at `at_s` while
/// driving down-slope, each for `at_s + 0.1` s.
pub fn run(
    cfg: &RoverConfig,
    kind: FaultKind,
    runs: usize,
    seed0: u64,
    at_s: f64,
) -> Result<CampaignStats> {
    let mut lat = Vec::with_capacity(runs);
    let mut det = Vec::with_capacity(runs);
    let mut stopped = 0;
    for k in 0..runs {
        let opts = SimOptions {
            seed: seed0 + k as u64,
            drive_from_s: 0.0,
            ..SimOptions::default()
        };
        let mut r = SimRover::new(cfg.clone(), opts)?;
        r.add_fault(FaultSpec { kind, at_s });
        let now = r.now().as_secs_f64();
        r.run((at_s - now).max(0.0) + 0.1)?;
        for o in r.outcomes() {
            if o.all_drives_stopped {
                stopped += 1;
            }
            lat.extend(o.latency_ms);
            det.extend(o.detection_ms);
        }
    }
    lat.sort_by(f64::total_cmp);
    det.sort_by(f64::total_cmp);
    Ok(CampaignStats {
        kind,
        runs,
        stopped_runs: stopped,
        p50_ms: percentile(&lat, 50.0),
        p99_ms: percentile(&lat, 99.0),
        max_ms: lat.last().copied().unwrap_or(f64::NAN),
        detection_p50_ms: percentile(&det, 50.0),
    })
}
