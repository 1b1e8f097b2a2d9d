//! The one error type of `axel-plan`.
//!
//! May touch: nothing but std and thiserror. Add variants here; never panic on user input.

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
}
