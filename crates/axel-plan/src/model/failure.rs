//! What fails in one sleeve ([`Failure`]): the goal blocked or out of tether, the rover not
//! controllable at the goal, an intermediate anchor impassable, the tension over the rating,
//! the path not steerable against the tether, no way back to the anchor; with the sentence each one reads as.
//!
//! Entry points: [`Failure`], [`Failure::describe`], [`angle_digits`] (enough decimals for a
//! small miss).
//!
//! May touch: serde (data only).

/// Why a sleeve admits no ascent.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// The goal's cell is an obstacle or has no data.
    GoalBlocked,
    /// The taut tether to the goal is longer than the tether.
    TetherTooShort {
        /// Length of the taut tether to the goal, metres.
        needed_m: f64,
        /// The tether's length, metres.
        limit_m: f64,
    },
    /// The rover is not controllable at the goal: its tether angle exceeds the limit.
    GoalNotControllable {
        /// Index of the goal's most immediate anchor (0 = a₀).
        anchor_index: usize,
        /// Tether angle at the goal in its slope plane, degrees.
        tether_angle_deg: f64,
        /// The controllable limit there, degrees (negative: not even straight up-slope).
        theta_max_deg: f64,
        /// By how much the angle misses the limit, degrees.
        miss_deg: f64,
    },
    /// Intermediate anchor `a_j` is impassable: no usable cell across its SHP edge (a tether
    /// without `a_j`) borders its reachable set.
    Impassable {
        /// `j ≥ 1`, the anchor's index along the tether from a₀.
        anchor_index: usize,
        /// Its position, metres.
        point: [f64; 2],
        /// Cells of its reachable set.
        reachable_cells: usize,
        /// The smallest amount by which a cell bordering the set, tied to the next anchor down
        /// the tether (or, when none borders it, tied to this one), misses the controllable
        /// angle, degrees; `None` when every bordering cell is blocked or out of tether.
        miss_deg: Option<f64>,
    },
    /// The predicted tension (at the rover or, with tether friction, at the anchor) exceeds
    /// the tether's rating somewhere on the paths.
    OverRating {
        /// The largest predicted tension, newtons.
        max_tension_n: f64,
        /// The rating, newtons.
        rating_n: f64,
    },
    /// The rover cannot steer along the path: at `point` its heading is further off the
    /// tether (in the local tangent plane) than the wheels' grip can steer against, on a slope
    /// it cannot stand on alone (axel-dyn's `steer_bound_rad`).
    NotSteerable {
        /// Where, metres (DEM frame).
        point: [f64; 2],
        /// Index of the most immediate anchor there along the walk's chain (0 = a₀; `None`:
        /// an obstacle corner the tether wraps only on the way).
        anchor_index: Option<usize>,
        /// The bearing of the tether from the heading, in the local plane, degrees.
        bearing_deg: f64,
        /// The largest steerable bearing there, degrees.
        bound_deg: f64,
        /// The local slope there, degrees.
        slope_deg: f64,
    },
    /// The anchor a₀'s reachable set, entered from the last crossing, does not reach the
    /// anchor's own cell.
    NoReturn {
        /// Cells of a₀'s reachable set.
        reachable_cells: usize,
        /// As for [`Failure::Impassable`].
        miss_deg: Option<f64>,
    },
}

/// Decimals that show a miss of `miss_deg` degrees with two significant digits (one decimal at
/// least, nine at most): a 0.0016° miss prints as "0.0016", never as "0.0".
pub(crate) fn angle_digits(miss_deg: f64) -> usize {
    let m = miss_deg.abs();
    if !m.is_finite() || m == 0.0 || m >= 0.1 {
        return 1;
    }
    // 0.0016 → −log10 = 2.8 → 3 leading places, then one more for the second digit.
    let places = (-m.log10()).ceil() + 1.0;
    places.clamp(1.0, 9.0) as usize
}

impl Failure {
    /// A sentence saying what failed, its points in the DEM frame ("(x, y)", metres).
    pub fn describe(&self) -> String {
        self.describe_in(&|p| format!("({:.1}, {:.1})", p[0], p[1]))
    }

    /// [`Failure::describe`] with each point (DEM frame) written by `point`: e.g. in a
    /// georeferenced DEM's map coordinates, as a person typed the anchor and goal.
    pub fn describe_in(&self, point: &dyn Fn([f64; 2]) -> String) -> String {
        match self {
            Failure::GoalBlocked => "the goal's cell is an obstacle or has no data".into(),
            Failure::TetherTooShort { needed_m, limit_m } => format!(
                "the taut tether to the goal needs {needed_m:.1} m, the tether is {limit_m:.1} m"
            ),
            Failure::GoalNotControllable {
                anchor_index,
                tether_angle_deg,
                theta_max_deg,
                miss_deg,
            } => {
                let d = angle_digits(*miss_deg);
                format!(
                    "at the goal the tether to a{anchor_index} is at {tether_angle_deg:.d$} deg, beyond theta_max {theta_max_deg:.d$} deg by {miss_deg:.d$} deg"
                )
            }
            Failure::Impassable {
                anchor_index,
                point: at,
                miss_deg,
                ..
            } => format!(
                "intermediate anchor a{anchor_index} at {} is impassable{}",
                point(*at),
                miss_deg.map_or_else(String::new, |m| format!(
                    ": across its SHP edge the tether angle misses theta_max by {m:.d$} deg",
                    d = angle_digits(m)
                ))
            ),
            Failure::OverRating {
                max_tension_n,
                rating_n,
            } => format!(
                "the predicted tension reaches {max_tension_n:.1} N, above the tether's rating {rating_n:.1} N"
            ),
            Failure::NotSteerable {
                point: at,
                anchor_index,
                bearing_deg,
                bound_deg,
                slope_deg,
            } => format!(
                "not steerable at {}: the heading is {bearing_deg:.1} deg off the tether to {}, beyond the {bound_deg:.1} deg the wheels can steer against on the {slope_deg:.1} deg slope",
                point(*at),
                anchor_index.map_or_else(|| "a corner on the way".to_owned(), |j| format!("a{j}"))
            ),
            Failure::NoReturn { miss_deg, .. } => format!(
                "the reachable set of a0 does not reach the anchor{}",
                miss_deg.map_or_else(String::new, |m| format!(
                    " (its border misses theta_max by {m:.d$} deg)",
                    d = angle_digits(m)
                ))
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Failure, angle_digits};

    #[test]
    fn points_are_written_by_the_formatter_given() {
        let f = Failure::NotSteerable {
            point: [12.25, 40.5],
            anchor_index: Some(1),
            bearing_deg: 30.0,
            bound_deg: 20.0,
            slope_deg: 33.0,
        };
        assert!(
            f.describe().contains("not steerable at (12.2, 40.5):"),
            "{}",
            f.describe()
        );
        // A map frame's formatter: easting x + 1000, northing -y.
        let map = |p: [f64; 2]| format!("(E {:.1}, N {:.1})", p[0] + 1000.0, -p[1]);
        let s = f.describe_in(&map);
        assert!(s.contains("not steerable at (E 1012.2, N -40.5):"), "{s}");
        let f = Failure::Impassable {
            anchor_index: 2,
            point: [3.0, 4.0],
            reachable_cells: 10,
            miss_deg: None,
        };
        assert!(
            f.describe_in(&map)
                .starts_with("intermediate anchor a2 at (E 1003.0, N -4.0) is impassable")
        );
    }

    #[test]
    fn a_small_miss_prints_its_digits() {
        assert_eq!(angle_digits(0.0016), 4);
        assert_eq!(angle_digits(0.5), 1);
        assert_eq!(angle_digits(0.0), 1);
        let f = Failure::GoalNotControllable {
            anchor_index: 0,
            tether_angle_deg: 30.0016,
            theta_max_deg: 30.0,
            miss_deg: 0.0016,
        };
        let s = f.describe();
        assert!(s.contains("by 0.0016 deg"), "{s}");
        assert!(s.contains("at 30.0016 deg"), "{s}");
        let f = Failure::NoReturn {
            reachable_cells: 3,
            miss_deg: Some(0.00042),
        };
        assert!(f.describe().contains("0.00042 deg"), "{}", f.describe());
    }
}
