//! The one error type of `axel-dyn`.
//!
//! May touch: nothing but std and thiserror. Add variants here; never panic on user input.

/// Result with [`DynError`].
pub type Result<T, E = DynError> = std::result::Result<T, E>;

/// Everything that can go wrong in `axel-dyn`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DynError {
    /// A parameter outside its physical range (negative mass, μ < 0, NaN...).
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A rover or scenario description that does not parse.
    #[error("cannot parse {format}: {message}")]
    Parse {
        format: &'static str,
        message: String,
    },
    /// A rover description file that cannot be read.
    #[error("cannot read {path}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A preset name that is not one of `axel1`, `axel1_ledge`, `axel2`.
    #[error("unknown rover preset {name:?} (known: axel1, axel1_ledge, axel2)")]
    UnknownPreset { name: String },
    /// Writing a trajectory (CSV) failed.
    #[error("cannot write trajectory")]
    Write {
        #[source]
        source: std::io::Error,
    },
    /// A static problem (slope tension, ledge climb) whose equilibrium does not exist.
    #[error("no static equilibrium for {scenario}: {reason}")]
    NoStaticEquilibrium {
        scenario: &'static str,
        reason: &'static str,
    },
    /// The tether tension exceeded its rating during a simulation (the scenario's
    /// `on_overload` was `stop`).
    #[error(
        "tether overload at t = {time_s} s: tension {tension_n} N exceeds the rating {rating_n} N"
    )]
    TetherOverload {
        time_s: f64,
        tension_n: f64,
        rating_n: f64,
    },
    /// The conic solver (clarabel) failed on a well-posed problem.
    #[error("{problem}: solver returned {status}")]
    Solver {
        problem: &'static str,
        status: String,
    },
    /// A run stopped by its progress callback (`simulate_with_progress`; Ctrl-C from Python).
    #[error("simulation cancelled at t = {time_s} s")]
    Cancelled { time_s: f64 },
}

/// The value of one field of a [`DynError`], as [`DynError::fields`] lists it.
#[derive(Debug, Clone, Copy)]
pub enum FieldValue<'a> {
    /// A measured or given value (NaN and the infinities included).
    Float(f64),
    /// A text (a name, a reason, a format).
    Text(&'a str),
    /// A file.
    Path(&'a std::path::Path),
    /// The operating system's error.
    Io(&'a std::io::Error),
}

impl DynError {
    /// The variant's name (`"UnknownPreset"`): what the bindings show as `kind`.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::InvalidParameter { .. } => "InvalidParameter",
            Self::Parse { .. } => "Parse",
            Self::Io { .. } => "Io",
            Self::UnknownPreset { .. } => "UnknownPreset",
            Self::Write { .. } => "Write",
            Self::NoStaticEquilibrium { .. } => "NoStaticEquilibrium",
            Self::TetherOverload { .. } => "TetherOverload",
            Self::Solver { .. } => "Solver",
            Self::Cancelled { .. } => "Cancelled",
        }
    }

    /// Every field of the variant as (name, value), in declaration order, named as the
    /// bindings show them (the names the other crates use for the same role): the subject
    /// is `what` (`scenario`, `problem`), the cause `reason` (`message`, `status`); the OS
    /// error of `Io` and `Write` is `source`.
    #[must_use]
    pub fn fields(&self) -> Vec<(&'static str, FieldValue<'_>)> {
        use FieldValue::{Float, Text};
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
            Self::Parse { format, message } => {
                vec![("format", Text(format)), ("reason", Text(message))]
            }
            Self::Io { path, source } => vec![
                ("path", FieldValue::Path(path)),
                ("source", FieldValue::Io(source)),
            ],
            Self::UnknownPreset { name } => vec![("name", Text(name))],
            Self::Write { source } => vec![("source", FieldValue::Io(source))],
            Self::NoStaticEquilibrium { scenario, reason } => {
                vec![("what", Text(scenario)), ("reason", Text(reason))]
            }
            Self::TetherOverload {
                time_s,
                tension_n,
                rating_n,
            } => vec![
                ("time_s", Float(*time_s)),
                ("tension_n", Float(*tension_n)),
                ("rating_n", Float(*rating_n)),
            ],
            Self::Solver { problem, status } => {
                vec![("what", Text(problem)), ("reason", Text(status))]
            }
            Self::Cancelled { time_s } => vec![("time_s", Float(*time_s))],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{DynError as D, FieldValue};

    /// Checks `e`'s kind against its derived `Debug` (the variant's name comes first) and
    /// that its fields are `names`, each value the variant's own (found in its `Debug`).
    fn check(e: &D, names: &[&str]) {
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
                FieldValue::Float(x) => format!("{x:?}"),
                FieldValue::Text(s) => format!("{s:?}"),
                FieldValue::Path(p) => format!("{p:?}"),
                FieldValue::Io(io) => format!("{:?}", io.kind()),
            };
            assert!(debug.contains(&text), "{name} = {text} is not in {debug}");
        }
    }

    #[test]
    fn every_variant_lists_its_kind_and_all_its_fields() {
        let io = || std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        let samples: Vec<(D, &[&str])> = vec![
            (
                D::InvalidParameter {
                    name: "mass_kg",
                    value: f64::NAN,
                    reason: "must be finite",
                },
                &["name", "value", "reason"],
            ),
            (
                D::Parse {
                    format: "TOML",
                    message: "line 3".to_owned(),
                },
                &["format", "reason"],
            ),
            (
                D::Io {
                    path: "/rovers/axel.toml".into(),
                    source: io(),
                },
                &["path", "source"],
            ),
            (
                D::UnknownPreset {
                    name: "axel9".to_owned(),
                },
                &["name"],
            ),
            (D::Write { source: io() }, &["source"]),
            (
                D::NoStaticEquilibrium {
                    scenario: "ledge climb",
                    reason: "arm too short",
                },
                &["what", "reason"],
            ),
            (
                D::TetherOverload {
                    time_s: 1.25,
                    tension_n: 812.5,
                    rating_n: 800.0,
                },
                &["time_s", "tension_n", "rating_n"],
            ),
            (
                D::Solver {
                    problem: "contact forces",
                    status: "PrimalInfeasible".to_owned(),
                },
                &["what", "reason"],
            ),
            (D::Cancelled { time_s: 3.5 }, &["time_s"]),
        ];
        let mut kinds = std::collections::BTreeSet::new();
        for (e, names) in &samples {
            check(e, names);
            kinds.insert(e.kind());
        }
        assert_eq!(kinds.len(), 9, "one sample per variant: {kinds:?}");
    }
}
