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
