//! Two plans compared by their JSON: what a plan read from a file is checked against (the plan
//! a planner makes again from its anchor and goal).
//!
//! Entry point: [`Plan::first_difference`]. May touch: [`crate::model`] (the plan),
//! [`crate::error`], serde_json.

use crate::error::{PlanError, Result};
use crate::model::Plan;

impl Plan {
    /// The first field, in alphabetical order of the plan's JSON keys, in which `other`
    /// differs from this plan — the wall-clock `timings` aside, which differ between two
    /// runs of the same plan — or `None` when the two are the same plan (as the JSON tells:
    /// the reachable sets' raster is not compared). How a plan read from JSON is checked against the one
    /// a planner makes again from its anchor and goal.
    pub fn first_difference(&self, other: &Plan) -> Result<Option<String>> {
        let json = |p: &Plan| match serde_json::to_value(p) {
            Ok(serde_json::Value::Object(fields)) => Ok(fields),
            Ok(_) => Err(PlanError::Serialise {
                what: "a plan",
                message: "not a JSON object".into(),
            }),
            Err(e) => Err(PlanError::Serialise {
                what: "a plan",
                message: e.to_string(),
            }),
        };
        let (a, b) = (json(self)?, json(other)?);
        Ok(a.keys()
            .chain(b.keys())
            .find(|k| k.as_str() != "timings" && a.get(*k) != b.get(*k))
            .cloned())
    }
}
