//! The one error type of `axel-plan`.
//!
//! May touch: std, thiserror, axel-terrain's and axel-dyn's error types, [`crate::model`]'s
//! `Infeasibility`. Add variants here; never panic on user input. axel-geom's errors come in
//! by [`crate::geom_error`] (each to its namesake variant here).

/// Result with [`PlanError`].
pub type Result<T, E = PlanError> = std::result::Result<T, E>;

/// Everything that can go wrong in `axel-plan`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A parameter outside its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A polygon of the region that is not usable (too few vertices, not finite, zero area,
    /// self-intersecting).
    #[error("invalid polygon {which}: {reason}")]
    InvalidPolygon { which: String, reason: &'static str },
    /// The triangulation met geometry it cannot handle (overlapping or touching rings).
    #[error("invalid geometry for the triangulation: {what}")]
    InvalidGeometry { what: &'static str },
    /// A point (anchor, goal, tether vertex) outside the region or inside an obstacle.
    #[error("{what} at ({x}, {y}) m is outside the region or inside an obstacle")]
    PointOutsideRegion { what: &'static str, x: f64, y: f64 },
    /// A tether polyline that leaves the region or crosses an obstacle.
    #[error("tether polyline segment {segment} leaves the region or crosses an obstacle")]
    TetherLeavesRegion { segment: usize },
    /// A tether polyline that winds around an obstacle: its homotopy class has no sleeve.
    #[error(
        "tether polyline winds around an obstacle (its reduced dual walk revisits triangle {triangle})"
    )]
    TetherWindsAround { triangle: u32 },
    /// An obstacle that cuts the region in two across its whole width.
    #[error("obstacle {hole} splits the region; no tether can pass it")]
    ObstacleSplitsRegion { hole: usize },
    /// A hole inserted into an existing BTM ([`crate::Btm::insert_holes`]) that touches or
    /// overlaps an obstacle already there, another new hole, or the region's border.
    #[error("new hole {hole} touches or overlaps {by}")]
    HoleTouches {
        /// Index of the new hole in the list given.
        hole: usize,
        /// What it touches: "obstacle 12", "hole 3", "new hole 0", "the region's border".
        by: String,
    },
    /// A replanning rover position that is not on the tether already laid (the plan's
    /// descent path from the anchor).
    #[error(
        "the rover at ({x}, {y}) m is {distance_m:.2} m from the plan's descent path (the tether laid so far); at most {tolerance_m:.2} m is accepted"
    )]
    RoverOffTether {
        x: f64,
        y: f64,
        distance_m: f64,
        tolerance_m: f64,
    },
    /// A new obstacle of a replan that lies on the path already driven (where the tether is
    /// laid): the rover drove there, so it cannot be an obstacle it has only now seen.
    #[error(
        "new obstacle {obstacle_id} lies on the path already driven from the anchor to the rover (the tether laid so far)"
    )]
    ObstacleOnLaidTether { obstacle_id: u32 },
    /// A result that cannot be written as JSON.
    #[error("cannot write {what} as JSON: {message}")]
    Serialise { what: &'static str, message: String },
    /// New obstacles given as GeoJSON that cannot be read.
    #[error("malformed GeoJSON obstacles: {what}")]
    GeoJson { what: String },
    /// A point given in the DEM frame that lies off the DEM's grid.
    #[error(
        "{what} at ({x}, {y}) m lies off the DEM (x {:.1} .. {:.1}, y {:.1} .. {:.1} m, DEM frame: x across, y down the rows)",
        extent[0], extent[1], extent[2], extent[3]
    )]
    PointOffDem {
        what: &'static str,
        x: f64,
        y: f64,
        /// `[x_min, x_max, y_min, y_max]` of the grid's cell edges, metres.
        extent: [f64; 4],
    },
    /// A point the rover cannot stand on (an obstacle of either class, or no data).
    #[error("{what} at ({x}, {y}) m is on {by}: the rover cannot stand there")]
    PointBlocked {
        what: &'static str,
        x: f64,
        y: f64,
        by: String,
        /// The obstacle's id in the obstacle map; `None` for a no-data cell.
        obstacle_id: Option<u32>,
    },
    /// The anchor and the goal lie in different free components of the tether-demand band:
    /// tether holes (obstacles that hold a tether, or no-data) wall them apart.
    #[error(
        "the anchor and the goal are separated by tether holes across the band: obstacles {obstacles:?}{}; no tether can pass",
        if *.nodata { " and no-data cells" } else { "" }
    )]
    RegionSeparated {
        /// Ids of the obstacles on the wall between the two (smallest first, at most 32).
        obstacles: Vec<u32>,
        /// Whether no-data cells are part of the wall.
        nodata: bool,
    },
    /// No sleeve admits a round trip; every sleeve's failure is inside.
    #[error("{}", .0.summary())]
    Infeasible(Box<crate::model::Infeasibility>),
    /// The dynamics side failed (rover parameters, controllability test).
    #[error(transparent)]
    Dyn(#[from] axel_dyn::DynError),
    /// The terrain side failed (outlines of the obstacle map).
    #[error(transparent)]
    Terrain(#[from] axel_terrain::TerrainError),
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// The value of one field of a [`PlanError`], as [`PlanError::fields`] lists it.
#[derive(Debug, Clone, Copy)]
pub enum FieldValue<'a> {
    /// An index, count or id.
    Uint(u64),
    /// A coordinate or a given value, metres where a length (NaN and the infinities included).
    Float(f64),
    /// Several values (an extent).
    Floats(&'a [f64]),
    /// Several ids (obstacles).
    Uints(&'a [u32]),
    /// A yes or no.
    Bool(bool),
    /// A text (a name, a reason, a file).
    Text(&'a str),
    /// An optional field that is not there.
    Absent,
    /// Every sleeve's failure of an infeasible case.
    Infeasibility(&'a crate::model::Infeasibility),
    /// The operating system's error.
    Io(&'a std::io::Error),
    /// The axel-dyn error this one passes on.
    Dyn(&'a axel_dyn::DynError),
    /// The axel-terrain error this one passes on.
    Terrain(&'a axel_terrain::TerrainError),
}

impl PlanError {
    /// The point (DEM frame) a point error is about and the sentence after it ("is on a
    /// no-data cell: …", "lies off the DEM"), for a caller that shows the point itself, in
    /// its own frame; `None` for an error about no one point.
    pub fn point_and_rest(&self) -> Option<([f64; 2], String)> {
        match self {
            Self::PointOutsideRegion { x, y, .. } => Some((
                [*x, *y],
                "is outside the region or inside an obstacle".to_owned(),
            )),
            Self::PointOffDem { x, y, .. } => Some(([*x, *y], "lies off the DEM".to_owned())),
            Self::PointBlocked { x, y, by, .. } => Some((
                [*x, *y],
                format!("is on {by}: the rover cannot stand there"),
            )),
            Self::RoverOffTether {
                x,
                y,
                distance_m,
                tolerance_m,
            } => Some((
                [*x, *y],
                format!(
                    "is {distance_m:.2} m from the plan's descent path (the tether laid so far); at most {tolerance_m:.2} m is accepted"
                ),
            )),
            _ => None,
        }
    }

    /// The error in words without its point, for a caller that names the point beside it
    /// (a mission's target): "target is on a no-data cell: the rover cannot stand there";
    /// the whole sentence for an error about no one point.
    pub fn without_point(&self) -> String {
        match (self, self.point_and_rest()) {
            (Self::RoverOffTether { .. }, Some((_, rest))) => format!("the rover {rest}"),
            (
                Self::PointOutsideRegion { what, .. }
                | Self::PointOffDem { what, .. }
                | Self::PointBlocked { what, .. },
                Some((_, rest)),
            ) => format!("{what} {rest}"),
            _ => self.to_string(),
        }
    }

    /// The variant's name (`"PointBlocked"`): what the bindings show as `kind` (the passed-on
    /// errors `Dyn` and `Terrain` show their own).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::InvalidParameter { .. } => "InvalidParameter",
            Self::InvalidPolygon { .. } => "InvalidPolygon",
            Self::InvalidGeometry { .. } => "InvalidGeometry",
            Self::PointOutsideRegion { .. } => "PointOutsideRegion",
            Self::TetherLeavesRegion { .. } => "TetherLeavesRegion",
            Self::TetherWindsAround { .. } => "TetherWindsAround",
            Self::ObstacleSplitsRegion { .. } => "ObstacleSplitsRegion",
            Self::HoleTouches { .. } => "HoleTouches",
            Self::RoverOffTether { .. } => "RoverOffTether",
            Self::ObstacleOnLaidTether { .. } => "ObstacleOnLaidTether",
            Self::Serialise { .. } => "Serialise",
            Self::GeoJson { .. } => "GeoJson",
            Self::PointOffDem { .. } => "PointOffDem",
            Self::PointBlocked { .. } => "PointBlocked",
            Self::RegionSeparated { .. } => "RegionSeparated",
            Self::Infeasible(_) => "Infeasible",
            Self::Dyn(_) => "Dyn",
            Self::Terrain(_) => "Terrain",
            Self::Io { .. } => "Io",
        }
    }

    /// Every field of the variant as (name, value), in declaration order, named as the
    /// bindings show them: the subject is `what` (`which`), the cause `reason` (`message`,
    /// and `by` of `PointBlocked`), lengths carry their unit (`extent_m`); the OS error of
    /// `Io` is `source`, the failures of `Infeasible` are `details`, and the errors passed on
    /// (`Dyn`, `Terrain`) are `cause`.
    #[must_use]
    pub fn fields(&self) -> Vec<(&'static str, FieldValue<'_>)> {
        use FieldValue::{Float, Text, Uint};
        match self {
            Self::InvalidParameter {
                name,
                value,
                reason,
            } => vec![
                ("name", Text(name)),
                ("value", Float(*value)),
                ("reason", Text(reason)),
            ],
            Self::InvalidPolygon { which, reason } => {
                vec![("what", Text(which)), ("reason", Text(reason))]
            }
            Self::InvalidGeometry { what } => vec![("what", Text(what))],
            Self::GeoJson { what } => vec![("what", Text(what))],
            Self::PointOutsideRegion { what, x, y } => {
                vec![("what", Text(what)), ("x", Float(*x)), ("y", Float(*y))]
            }
            Self::TetherLeavesRegion { segment } => vec![("segment", Uint(*segment as u64))],
            Self::TetherWindsAround { triangle } => {
                vec![("triangle", Uint(u64::from(*triangle)))]
            }
            Self::ObstacleSplitsRegion { hole } => vec![("hole", Uint(*hole as u64))],
            Self::HoleTouches { hole, by } => {
                vec![("hole", Uint(*hole as u64)), ("by", Text(by))]
            }
            Self::RoverOffTether {
                x,
                y,
                distance_m,
                tolerance_m,
            } => vec![
                ("x", Float(*x)),
                ("y", Float(*y)),
                ("distance_m", Float(*distance_m)),
                ("tolerance_m", Float(*tolerance_m)),
            ],
            Self::ObstacleOnLaidTether { obstacle_id } => {
                vec![("obstacle_id", Uint(u64::from(*obstacle_id)))]
            }
            Self::Serialise { what, message } => {
                vec![("what", Text(what)), ("reason", Text(message))]
            }
            Self::PointOffDem { what, x, y, extent } => vec![
                ("what", Text(what)),
                ("x", Float(*x)),
                ("y", Float(*y)),
                ("extent_m", FieldValue::Floats(extent)),
            ],
            Self::PointBlocked {
                what,
                x,
                y,
                by,
                obstacle_id,
            } => vec![
                ("what", Text(what)),
                ("x", Float(*x)),
                ("y", Float(*y)),
                ("reason", Text(by)),
                (
                    "obstacle_id",
                    obstacle_id.map_or(FieldValue::Absent, |id| Uint(u64::from(id))),
                ),
            ],
            Self::RegionSeparated { obstacles, nodata } => vec![
                ("obstacles", FieldValue::Uints(obstacles)),
                ("nodata", FieldValue::Bool(*nodata)),
            ],
            Self::Infeasible(why) => vec![("details", FieldValue::Infeasibility(why))],
            Self::Dyn(e) => vec![("cause", FieldValue::Dyn(e))],
            Self::Terrain(e) => vec![("cause", FieldValue::Terrain(e))],
            Self::Io { path, source } => {
                vec![("path", Text(path)), ("source", FieldValue::Io(source))]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{FieldValue, PlanError as P};

    /// Checks `e`'s kind against its derived `Debug` (the variant's name comes first) and
    /// that its fields are `names`, each value the variant's own (found in its `Debug`).
    fn check(e: &P, names: &[&str]) {
        let debug = format!("{e:?}");
        let rest = debug
            .strip_prefix(e.kind())
            .unwrap_or_else(|| panic!("{debug}"));
        assert!(rest.starts_with([' ', '(']), "{debug}");
        let fields = e.fields();
        let got: Vec<&str> = fields.iter().map(|f| f.0).collect();
        assert_eq!(got, names, "{debug}");
        for (name, value) in fields {
            let text = match value {
                FieldValue::Uint(n) => n.to_string(),
                FieldValue::Float(x) => format!("{x:?}"),
                FieldValue::Floats(v) => format!("{v:?}"),
                FieldValue::Uints(v) => format!("{v:?}"),
                FieldValue::Bool(b) => b.to_string(),
                FieldValue::Text(s) => format!("{s:?}"),
                FieldValue::Absent => "None".to_owned(),
                FieldValue::Infeasibility(why) => format!("{why:?}"),
                FieldValue::Io(io) => format!("{:?}", io.kind()),
                FieldValue::Dyn(inner) => format!("{inner:?}"),
                FieldValue::Terrain(inner) => format!("{inner:?}"),
            };
            assert!(debug.contains(&text), "{name} = {text} is not in {debug}");
        }
    }

    #[test]
    fn every_variant_lists_its_kind_and_all_its_fields() {
        let infeasible = crate::model::Infeasibility {
            anchor: [1.5, -2.0],
            goal: [30.0, 40.0],
            sleeves_considered: 3,
            search_exhausted: true,
            verdicts: Vec::new(),
            search: None,
            shortest: None,
        };
        let samples: Vec<(P, &[&str])> = vec![
            (
                P::InvalidParameter {
                    name: "mu",
                    value: -0.5,
                    reason: "must be >= 0",
                },
                &["name", "value", "reason"],
            ),
            (
                P::InvalidPolygon {
                    which: "obstacle 4".to_owned(),
                    reason: "self-intersecting",
                },
                &["what", "reason"],
            ),
            (
                P::InvalidGeometry {
                    what: "touching rings",
                },
                &["what"],
            ),
            (
                P::PointOutsideRegion {
                    what: "goal",
                    x: 12.5,
                    y: -3.25,
                },
                &["what", "x", "y"],
            ),
            (P::TetherLeavesRegion { segment: 6 }, &["segment"]),
            (P::TetherWindsAround { triangle: 77 }, &["triangle"]),
            (P::ObstacleSplitsRegion { hole: 2 }, &["hole"]),
            (
                P::HoleTouches {
                    hole: 1,
                    by: "obstacle 12".to_owned(),
                },
                &["hole", "by"],
            ),
            (
                P::RoverOffTether {
                    x: 4.0,
                    y: 9.5,
                    distance_m: 2.75,
                    tolerance_m: 0.5,
                },
                &["x", "y", "distance_m", "tolerance_m"],
            ),
            (
                P::ObstacleOnLaidTether { obstacle_id: 31 },
                &["obstacle_id"],
            ),
            (
                P::Serialise {
                    what: "plan",
                    message: "key must be a string".to_owned(),
                },
                &["what", "reason"],
            ),
            (
                P::GeoJson {
                    what: "no features".to_owned(),
                },
                &["what"],
            ),
            (
                P::PointOffDem {
                    what: "anchor",
                    x: -1.0,
                    y: 2.0,
                    extent: [0.0, 10.0, 0.5, 20.5],
                },
                &["what", "x", "y", "extent_m"],
            ),
            (
                P::PointBlocked {
                    what: "goal",
                    x: 3.0,
                    y: 4.0,
                    by: "obstacle 9 (a tether hole)".to_owned(),
                    obstacle_id: Some(9),
                },
                &["what", "x", "y", "reason", "obstacle_id"],
            ),
            (
                P::PointBlocked {
                    what: "anchor",
                    x: 3.0,
                    y: 4.0,
                    by: "no data".to_owned(),
                    obstacle_id: None,
                },
                &["what", "x", "y", "reason", "obstacle_id"],
            ),
            (
                P::RegionSeparated {
                    obstacles: vec![3, 8, 21],
                    nodata: true,
                },
                &["obstacles", "nodata"],
            ),
            (P::Infeasible(Box::new(infeasible)), &["details"]),
            (
                P::Dyn(axel_dyn::DynError::UnknownPreset {
                    name: "axel7".to_owned(),
                }),
                &["cause"],
            ),
            (
                P::Terrain(axel_terrain::TerrainError::Cancelled { what: "outlines" }),
                &["cause"],
            ),
            (
                P::Io {
                    path: "/out/plan.png".to_owned(),
                    source: std::io::Error::from(std::io::ErrorKind::PermissionDenied),
                },
                &["path", "source"],
            ),
        ];
        let mut kinds = std::collections::BTreeSet::new();
        for (e, names) in &samples {
            check(e, names);
            kinds.insert(e.kind());
        }
        assert_eq!(kinds.len(), 19, "one sample per variant: {kinds:?}");
    }
}
