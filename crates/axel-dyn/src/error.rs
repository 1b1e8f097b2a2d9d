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
}
