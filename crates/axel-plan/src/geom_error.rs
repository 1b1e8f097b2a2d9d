//! axel-geom's errors as [`PlanError`]s: each [`GeomError`] variant becomes the `PlanError`
//! variant of the same name with the same fields (and so the same message), so callers of
//! axel-plan (the CLI, Python) see one error type whichever crate refused the input.
//!
//! The match is exhaustive (`GeomError` is not `#[non_exhaustive]`): a variant added there
//! does not compile until it has its namesake here.
//!
//! May touch: [`crate::error`], axel-geom's `GeomError`.

use axel_geom::GeomError;

use crate::error::PlanError;

impl From<GeomError> for PlanError {
    fn from(e: GeomError) -> Self {
        match e {
            GeomError::InvalidParameter {
                name,
                value,
                reason,
            } => Self::InvalidParameter {
                name,
                value,
                reason,
            },
            GeomError::InvalidPolygon { which, reason } => Self::InvalidPolygon { which, reason },
            GeomError::InvalidGeometry { what } => Self::InvalidGeometry { what },
            GeomError::PointOutsideRegion { what, x, y } => Self::PointOutsideRegion { what, x, y },
            GeomError::TetherLeavesRegion { segment } => Self::TetherLeavesRegion { segment },
            GeomError::TetherWindsAround { triangle } => Self::TetherWindsAround { triangle },
            GeomError::ObstacleSplitsRegion { hole } => Self::ObstacleSplitsRegion { hole },
            GeomError::HoleTouches { hole, by } => Self::HoleTouches { hole, by },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every geometry error keeps its message (its fields) through the conversion.
    #[test]
    fn every_variant_keeps_its_message() {
        let all = [
            GeomError::InvalidParameter {
                name: "gap",
                value: -1.0,
                reason: "must be >= 0",
            },
            GeomError::InvalidPolygon {
                which: "hole 3".into(),
                reason: "fewer than 3 distinct points",
            },
            GeomError::InvalidGeometry {
                what: "touching rings",
            },
            GeomError::PointOutsideRegion {
                what: "goal",
                x: 1.5,
                y: -2.0,
            },
            GeomError::TetherLeavesRegion { segment: 4 },
            GeomError::TetherWindsAround { triangle: 17 },
            GeomError::ObstacleSplitsRegion { hole: 2 },
            GeomError::HoleTouches {
                hole: 0,
                by: "obstacle 12".into(),
            },
        ];
        for e in all {
            let text = e.to_string();
            let p = PlanError::from(e.clone());
            assert_eq!(p.to_string(), text);
            let same = match (&e, &p) {
                (
                    GeomError::InvalidParameter {
                        name,
                        value,
                        reason,
                    },
                    PlanError::InvalidParameter {
                        name: n,
                        value: v,
                        reason: r,
                    },
                ) => name == n && value == v && reason == r,
                (
                    GeomError::InvalidPolygon { which, reason },
                    PlanError::InvalidPolygon {
                        which: w,
                        reason: r,
                    },
                ) => which == w && reason == r,
                (GeomError::InvalidGeometry { what }, PlanError::InvalidGeometry { what: w }) => {
                    what == w
                }
                (
                    GeomError::PointOutsideRegion { what, x, y },
                    PlanError::PointOutsideRegion {
                        what: w,
                        x: a,
                        y: b,
                    },
                ) => what == w && x == a && y == b,
                (
                    GeomError::TetherLeavesRegion { segment },
                    PlanError::TetherLeavesRegion { segment: s },
                ) => segment == s,
                (
                    GeomError::TetherWindsAround { triangle },
                    PlanError::TetherWindsAround { triangle: t },
                ) => triangle == t,
                (
                    GeomError::ObstacleSplitsRegion { hole },
                    PlanError::ObstacleSplitsRegion { hole: h },
                ) => hole == h,
                (
                    GeomError::HoleTouches { hole, by },
                    PlanError::HoleTouches { hole: h, by: b },
                ) => hole == h && by == b,
                _ => false,
            };
            assert!(same, "{e:?} became {p:?}");
        }
    }
}
