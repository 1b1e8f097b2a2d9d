//! The plan executor: follows a list of waypoints with predicted tensions in the simulated
//! plant (wheel speed towards each waypoint, caster held, spool by the tension loop with the
//! plan's predicted tension as its set-point) and compares the measured tension with the
//! prediction along the way.
//!
//! Input: [`PlanInput`] (waypoints in metres in the thesis slope frame — x up-slope, y
//! across — and the tension predicted at each), built from the Planner's `Plan` by
//! [`PlanInput::from_plan`] or read from its own JSON. The plant is a plane slope with one wheel mode for
//! both wheels (see [`crate::sim::plant`]): only the up/down-slope coordinate x of a
//! waypoint can be followed; y is reported, not steered to.
//!
//! May touch: [`SimRover`], serde.

use serde::{Deserialize, Serialize};

use crate::error::{HwError, Result};
use crate::sim::rover::SimRover;

/// One waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Position in the slope plane, thesis frame (x up-slope, y across) \[m\], relative to
    /// the rover's start.
    pub p_in_slope_m: [f64; 2],
    /// Tension the plan predicts there \[N\].
    pub tension_n: f64,
}

/// What the executor follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanInput {
    /// Waypoints in order.
    pub waypoints: Vec<Waypoint>,
    /// Driving speed \[m/s\].
    pub speed_m_s: f64,
}

impl PlanInput {
    /// The descent of a planner's [`axel_plan::Plan`] (DEM frame: x across, y down the rows,
    /// horizontal metres) as the executor's input: each waypoint relative to the first,
    /// lifted onto the slope plane (a step down the rows of Δy horizontal is Δy / cos α
    /// along its row's plane), turned into the thesis slope frame by axel-dyn's
    /// `slope_from_map`, with the plan's predicted tension at the rover.
    pub fn from_plan(plan: &axel_plan::Plan, speed_m_s: f64) -> Result<Self> {
        let mut waypoints = Vec::with_capacity(plan.descent.len());
        let Some(first) = plan.descent.first() else {
            return Err(HwError::InvalidParameter {
                name: "plan",
                value: "no descent waypoints".into(),
                reason: "a plan to follow needs waypoints",
            });
        };
        let (mut down_m, mut prev_y) = (0.0, first.point[1]);
        for w in &plan.descent {
            let Some(tension_n) = w.tension_n else {
                return Err(HwError::InvalidParameter {
                    name: "plan",
                    value: format!("waypoint {:?} has no predicted tension", w.point),
                    reason: "every waypoint to follow needs its predicted tension",
                });
            };
            // The terrain falls with y where the signed slope is negative: then +y is down.
            let alpha = w.slope_deg.to_radians();
            let dy = w.point[1] - prev_y;
            down_m += if alpha <= 0.0 { dy } else { -dy } / alpha.cos();
            prev_y = w.point[1];
            let map = [w.point[0] - first.point[0], down_m, 0.0];
            let s = axel_dyn::slope_from_map(map);
            waypoints.push(Waypoint {
                p_in_slope_m: [s[0], s[1]],
                tension_n,
            });
        }
        let input = Self {
            waypoints,
            speed_m_s,
        };
        input.check()?;
        Ok(input)
    }

    /// Parses JSON — the executor's own form, or a `plan.json` of `axel plan` (its descent,
    /// at `speed_m_s`) — and checks the numbers.
    pub fn from_json_or_plan(text: &str, speed_m_s: f64) -> Result<Self> {
        match serde_json::from_str::<axel_plan::Plan>(text) {
            Ok(plan) => Self::from_plan(&plan, speed_m_s),
            Err(_) => Self::from_json(text),
        }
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
    fn check(&self) -> Result<()> {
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
                && w.tension_n.is_finite()
                && w.tension_n >= 0.0)
            {
                return Err(bad(format!("{w:?}")));
            }
        }
        Ok(())
    }
}

/// How one waypoint went.
#[derive(Debug, Clone, Serialize)]
pub struct WaypointReport {
    /// Index in the plan.
    pub index: usize,
    /// Reached (within 2 cm along the slope).
    pub reached: bool,
    /// When \[s\].
    pub t_s: f64,
    /// Predicted tension \[N\].
    pub predicted_n: f64,
    /// Measured (filtered) tension on arrival \[N\].
    pub measured_n: f64,
    /// Largest |measured − predicted| on the way there \[N\].
    pub max_error_n: f64,
    /// Across-slope offset not followed \[m\].
    pub y_not_followed_m: f64,
}

/// Tolerance on arrival along the slope \[m\].
pub const ARRIVAL_M: f64 = 0.02;

/// Follows `plan` on `rover`, giving each waypoint at most `timeout_s`.
pub fn execute(
    rover: &mut SimRover,
    plan: &PlanInput,
    timeout_s: f64,
) -> Result<Vec<WaypointReport>> {
    let x0 = rover.world.plant.output().x;
    let mut out = Vec::with_capacity(plan.waypoints.len());
    for (index, w) in plan.waypoints.iter().enumerate() {
        let goal = x0 + w.p_in_slope_m[0];
        rover.set_setpoint(w.tension_n);
        let start = rover.now().as_secs_f64();
        let mut max_error: f64 = 0.0;
        let mut reached = false;
        while rover.now().as_secs_f64() - start < timeout_s
            && rover.master.supervisor.tripped().is_none()
        {
            let x = rover.world.plant.output().x;
            let to_go = goal - x;
            if to_go.abs() < ARRIVAL_M {
                reached = true;
                break;
            }
            // Down-slope speed (positive = −x), slowing within 5 cm of the waypoint.
            let v = (-to_go / 0.05).clamp(-1.0, 1.0) * plan.speed_m_s;
            rover.set_drive_speed(v);
            rover.run(1e-3)?;
            max_error = max_error.max((rover.master.tension_filtered_n - w.tension_n).abs());
        }
        rover.set_drive_speed(0.0);
        out.push(WaypointReport {
            index,
            reached,
            t_s: rover.now().as_secs_f64(),
            predicted_n: w.tension_n,
            measured_n: rover.master.tension_filtered_n,
            max_error_n: max_error,
            y_not_followed_m: w.p_in_slope_m[1],
        });
        if !reached {
            break;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {

    /// A planner's plan on a plain 30° plane: the descent, 55 m down the rows and 10 m
    /// across, arrives in the slope frame at x = −55 / cos 30° (down-slope), y = −10 (map +x
    /// is the slope frame's −y), with the plan's tension.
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
        // And through the JSON a user would pass to `axel hw sim --plan`.
        let text = serde_json::to_string(&plan).unwrap();
        assert_eq!(PlanInput::from_json_or_plan(&text, 0.1).unwrap(), input);
    }

    use super::*;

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
