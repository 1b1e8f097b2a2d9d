//! Why sleeves were rejected, one verdict each ([`SleeveVerdict`]), and why no plan exists
//! ([`Infeasibility`]: every sleeve's verdict, what the search pruned), with the one-line
//! summary the error message shows.
//!
//! Entry points: [`SleeveVerdict`], [`Infeasibility`], [`Infeasibility::summary`],
//! [`Infeasibility::summary_in`].
//!
//! May touch: [`super::failure`], axel-geom's `SearchStatus` (data only), serde.

use axel_geom::SearchStatus;
use serde::{Deserialize, Serialize};

use super::failure::Failure;

/// Why one sleeve was rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SleeveVerdict {
    /// Its rank in best-first order (0 = the shortest).
    pub rank: usize,
    /// Length of its SHP, metres.
    pub shp_length_m: f64,
    /// Its intermediate anchors (positions, metres).
    pub anchors: Vec<[f64; 2]>,
    /// Hausdorff distance of its SHP to the SHPs of the better sleeves examined, metres
    /// (`None` for the best): how different a corridor it is.
    #[serde(default)]
    pub distinctness_m: Option<f64>,
    /// What failed.
    pub failure: Failure,
}

/// Why no plan exists: every sleeve considered, with its failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Infeasibility {
    /// Anchor a₀, metres.
    pub anchor: [f64; 2],
    /// Goal, metres.
    pub goal: [f64; 2],
    /// Sleeves examined.
    pub sleeves_considered: usize,
    /// Whether the sleeve search was exhausted (every homotopy class tried) rather than
    /// stopped by the `max_sleeves` limit or its expansion cap.
    pub search_exhausted: bool,
    /// One verdict per sleeve examined, best first.
    pub verdicts: Vec<SleeveVerdict>,
    /// What the search pruned before any sleeve was complete: partial sleeves through an SHP
    /// segment the rover can never hold (`filtered`), certainly longer than the tether
    /// (`too_long`), or dominated by a corridor (`dominated`).
    #[serde(default)]
    pub search: Option<SearchStatus>,
    /// When no sleeve was left to examine: the shortest sleeve (found without the search's
    /// filters) and the failure at the goal its SHP alone proves.
    #[serde(default)]
    pub shortest: Option<SleeveVerdict>,
}

impl Infeasibility {
    /// One line saying why: the best sleeve's failure and how many were tried; points in the
    /// DEM frame ("(550, 1100)").
    pub fn summary(&self) -> String {
        self.summary_in(&|p| format!("({}, {})", p[0], p[1]))
    }

    /// [`Infeasibility::summary`] with each point (DEM frame) written by `point`: e.g. in a
    /// georeferenced DEM's map coordinates, as a person typed the anchor and goal.
    pub fn summary_in(&self, point: &dyn Fn([f64; 2]) -> String) -> String {
        let pruned = self.search.map_or(String::new(), |s| {
            let mut why = Vec::new();
            if s.too_long > 0 {
                why.push(format!("{} certainly longer than the tether", s.too_long));
            }
            if s.goal_unreachable > 0 {
                why.push(format!(
                    "{} ending at a tether vertex from which the goal cannot be held",
                    s.goal_unreachable
                ));
            }
            if s.filtered > 0 {
                why.push(format!(
                    "{} through a tether direction the rover can never hold",
                    s.filtered
                ));
            }
            if why.is_empty() {
                String::new()
            } else {
                format!(" (partial sleeves pruned: {})", why.join(", "))
            }
        });
        let first = match (self.verdicts.first(), &self.shortest) {
            (Some(v), _) => format!(
                "the best sleeve (rank {}): {}",
                v.rank,
                v.failure.describe_in(point)
            ),
            (None, Some(v)) => format!(
                "no sleeve left to examine{pruned}; the shortest sleeve: {}",
                v.failure.describe_in(point)
            ),
            (None, None) => format!("no sleeve connects the anchor to the goal{pruned}"),
        };
        format!(
            "no feasible round trip from {} to {} in {} sleeve(s){}; {first}",
            point(self.anchor),
            point(self.goal),
            self.sleeves_considered,
            if self.search_exhausted {
                " (every homotopy class)"
            } else {
                " (search limit reached)"
            },
        )
    }
}
