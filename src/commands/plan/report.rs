//! What a planning run reports: the JSON of `axel plan --json` ([`PlanReport`]), its human
//! summary ([`human`]), the reasons of an infeasible case, and [`NoPlan`] (the error that
//! maps to exit code 3).
//!
//! May touch: axel-plan's result types, the output helpers.

use std::fmt::Write as _;

use axel_plan::io::ShownFrame;
use axel_plan::{Infeasibility, Plan, Planner};
use serde::Serialize;

use super::PlanRun;

/// No feasible plan: the reasons were printed; `axel` exits with code 2.
#[derive(Debug)]
pub struct NoPlan(pub String);

impl std::fmt::Display for NoPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoPlan {}

/// What `axel plan --json` prints.
#[derive(Debug, Serialize)]
pub struct PlanReport {
    pub feasible: bool,
    pub source: String,
    pub anchor: [f64; 2],
    pub goal: [f64; 2],
    /// Frame of every point: the DEM frame of --anchor.
    pub frame: &'static str,
    /// Anchor and goal in the DEM's map coordinates (E, N; lon, lat for a geographic grid),
    /// as --anchor-map/--goal-map take them.
    pub anchor_map: Option<[f64; 2]>,
    pub goal_map: Option<[f64; 2]>,
    /// The rover planned for and its gravity, m/s².
    pub rover: String,
    pub gravity_m_s2: f64,
    pub sleeve_rank: Option<usize>,
    pub sleeves_considered: usize,
    pub intermediate_anchors: Vec<[f64; 2]>,
    pub descent_length_m: Option<f64>,
    pub ascent_length_m: Option<f64>,
    pub max_tension_n: Option<f64>,
    pub max_anchor_tension_n: Option<f64>,
    pub tether_rating_n: f64,
    pub max_tether_length_m: Option<f64>,
    /// Merged obstacle groups (the planner's obstacles).
    pub obstacles: usize,
    /// Definition 4.3 components (chains of compatible pairs: the thesis's count).
    pub obstacle_components: usize,
    pub positive_obstacles: usize,
    pub negative_obstacles: usize,
    pub seconds: f64,
    pub stage_seconds: serde_json::Value,
    pub reason: Option<String>,
    pub rejected: serde_json::Value,
    pub files: Vec<String>,
    /// The frame the human summary writes points in (the pictures' and the report's).
    #[serde(skip)]
    pub shown: ShownFrame,
}

impl PlanReport {
    /// A report of nothing yet (no plan, no files) for `anchor` → `goal` on `planner`'s terrain.
    pub fn empty(planner: &Planner, source: String, anchor: [f64; 2], goal: [f64; 2]) -> Self {
        let map = planner.obstacles();
        Self {
            feasible: false,
            source,
            anchor,
            goal,
            frame: "DEM frame: x across, y down the rows, metres (GeoJSON: easting = x, northing = -y)",
            shown: ShownFrame::of(planner.terrain().dem()),
            anchor_map: planner.map_frame().dem_to_map(anchor).ok(),
            goal_map: planner.map_frame().dem_to_map(goal).ok(),
            rover: planner.params().rover.name.clone(),
            gravity_m_s2: planner.params().rover.gravity,
            sleeve_rank: None,
            sleeves_considered: 0,
            intermediate_anchors: Vec::new(),
            descent_length_m: None,
            ascent_length_m: None,
            max_tension_n: None,
            max_anchor_tension_n: None,
            tether_rating_n: planner.params().rover.tether_rating,
            max_tether_length_m: None,
            obstacles: map.len(),
            obstacle_components: map.pair_components(),
            positive_obstacles: map.positive_count(),
            negative_obstacles: map.negative_count(),
            seconds: 0.0,
            stage_seconds: serde_json::Value::Null,
            reason: None,
            rejected: serde_json::Value::Null,
            files: Vec::new(),
        }
    }

    /// The fields a feasible plan sets (`axel plan` and `axel replan`).
    pub fn fill_from(&mut self, plan: &Plan) -> anyhow::Result<()> {
        self.feasible = true;
        self.sleeve_rank = Some(plan.sleeve_rank);
        self.sleeves_considered = plan.sleeves_considered;
        self.intermediate_anchors = plan.intermediate_anchors.iter().map(|a| a.point).collect();
        self.descent_length_m = Some(plan.descent_length_m);
        self.ascent_length_m = Some(plan.ascent_length_m);
        self.max_tension_n = Some(plan.max_tension_n);
        self.max_anchor_tension_n = Some(plan.max_anchor_tension_n);
        self.max_tether_length_m = Some(plan.max_tether_length_m);
        self.rejected = serde_json::to_value(&plan.rejected)?;
        Ok(())
    }
}

/// The human summary of a planning run.
pub fn human(run: &PlanRun) -> String {
    let r = &run.report;
    let mut s = String::new();
    if let (Some([ae, an]), Some([ge, gn])) = (r.anchor_map, r.goal_map) {
        let _ = writeln!(
            s,
            "anchor ({}, {}) -> goal ({}, {}) in the DEM frame; in map coordinates ({ae:.3}, {an:.3}) -> ({ge:.3}, {gn:.3})",
            r.anchor[0], r.anchor[1], r.goal[0], r.goal[1]
        );
    }
    let _ = writeln!(
        s,
        "rover {} under gravity {} m/s^2",
        r.rover, r.gravity_m_s2
    );
    let _ = writeln!(
        s,
        "obstacles: {} merged groups ({} positive, {} negative) from {} Definition 4.3 components",
        r.obstacles, r.positive_obstacles, r.negative_obstacles, r.obstacle_components
    );
    match &run.plan {
        Some(p) => {
            let _ = writeln!(
                s,
                "feasible round trip in sleeve {} ({} considered): SHP {:.1} m, {} intermediate anchor(s)",
                p.sleeve_rank,
                p.sleeves_considered,
                p.shp_length_m,
                p.intermediate_anchors.len()
            );
            for (j, a) in p.intermediate_anchors.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "  a{} at {} on {}, reachable set {} cells",
                    j + 1,
                    r.shown.point_dm(a.point),
                    match (a.obstacle_id, a.on_nodata) {
                        (Some(i), _) => format!("obstacle {i}"),
                        (None, true) => "a no-data hole (assumed to hold the tether)".to_owned(),
                        (None, false) => "obstacle -".to_owned(),
                    },
                    a.reachable_cells
                );
            }
            for v in &p.rejected {
                let _ = writeln!(
                    s,
                    "  sleeve {} rejected: {}",
                    v.rank,
                    v.failure.describe_in(&|p| r.shown.point_dm(p))
                );
            }
            let _ = writeln!(
                s,
                "descent {:.1} m ({} waypoints), ascent {:.1} m ({} waypoints)",
                p.descent_length_m,
                p.descent.len(),
                p.ascent_length_m,
                p.ascent.len()
            );
            let _ = writeln!(
                s,
                "reachable: {} of {} sleeve cells usable, descent set {}, ascent sets {}",
                p.reach.usable_cells,
                p.reach.sleeve_cells,
                p.reach.descent_cells,
                p.reach.ascent_cells
            );
            let _ = writeln!(
                s,
                "tension: max {:.1} N at the rover, {:.1} N at the anchor, rating {:.0} N (margin {:.1} N); longest tether {:.1} m",
                p.max_tension_n,
                p.max_anchor_tension_n,
                p.tether_rating_n,
                p.tether_rating_n - p.max_tension_n.max(p.max_anchor_tension_n),
                p.max_tether_length_m
            );
            for w in &p.warnings {
                let _ = writeln!(s, "warning: {w}");
            }
        }
        None => {
            if let Some(why) = &run.infeasibility {
                let summary = r.shown.infeasibility_summary(why);
                if let Some(reason) = &r.reason
                    && *reason != summary
                {
                    // The run's own first word (e.g. the goal above the anchor).
                    let _ = writeln!(
                        s,
                        "{}",
                        reason.trim_end_matches(&summary).trim_end_matches("; ")
                    );
                }
                let _ = writeln!(s, "{}", describe_infeasibility(why, &r.shown));
            }
        }
    }
    let _ = write!(s, "files: {}\ntook {:.2} s", r.files.join(", "), r.seconds);
    s
}

/// The reasons of an infeasible case, one line per sleeve (for `--json`-less callers), their
/// points in `shown`.
pub fn describe_infeasibility(why: &Infeasibility, shown: &ShownFrame) -> String {
    let mut s = shown.infeasibility_summary(why);
    for v in &why.verdicts {
        let _ = write!(
            s,
            "\n  sleeve {}: {}",
            v.rank,
            v.failure.describe_in(&|p| shown.point_dm(p))
        );
    }
    s
}
