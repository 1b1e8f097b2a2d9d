//! Angles as Python callers give them, in degrees (`*_deg`): each is checked in degrees
//! before its conversion to radians, so that a refusal names the parameter and the value as
//! given ("slope_deg = 95: must lie in [0, 90] degrees") instead of the library's radians.
//! The errors are the library crates' own `InvalidParameter` (the exception class and fields
//! are those of the library the value goes to).
//!
//! Each range is the one the library behind the parameter checks after `to_radians` (the CLI's
//! `commands::angles` holds the same four; `tests/test_angles.py` checks each parameter).
//!
//! May touch: the error types of axel-dyn, axel-terrain and axel-hw (building them only).

/// The ranges of degrees the library crates take.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Degrees {
    /// [0, 90]: a slope for the statics (axel-dyn's `static_tension`).
    Statics,
    /// [−90, 90]: a signed slope for the dynamics (a scenario, the simulated rover's plant),
    /// or the tether's elevation for the statics.
    Signed,
    /// [−180, 360]: the caster arm's angle for the statics, signed or counted on past a half
    /// turn (Table 5.1: −16.9 to 196.9).
    Caster,
    /// (0, 90): θ_max, the largest tether-free slope (axel-terrain's detection and planes).
    Acute,
}

impl Degrees {
    fn holds(self, deg: f64) -> bool {
        match self {
            Self::Statics => (0.0..=90.0).contains(&deg),
            Self::Signed => (-90.0..=90.0).contains(&deg),
            Self::Caster => (-180.0..=360.0).contains(&deg),
            Self::Acute => deg > 0.0 && deg < 90.0,
        }
    }

    fn reason(self) -> &'static str {
        match self {
            Self::Statics => "must lie in [0, 90] degrees",
            Self::Signed => "must lie in [-90, 90] degrees",
            Self::Caster => "must lie in [-180, 360] degrees",
            Self::Acute => "must lie in (0, 90) degrees",
        }
    }

    /// `deg` in radians, or axel-dyn's refusal naming `name` and `deg`.
    pub(crate) fn dyn_rad(self, name: &'static str, deg: f64) -> Result<f64, axel_dyn::DynError> {
        if self.holds(deg) {
            Ok(deg.to_radians())
        } else {
            Err(axel_dyn::DynError::InvalidParameter {
                name,
                value: deg,
                reason: self.reason(),
            })
        }
    }

    /// `deg` in radians, or axel-terrain's refusal naming `name` and `deg`.
    pub(crate) fn terrain_rad(
        self,
        name: &'static str,
        deg: f64,
    ) -> Result<f64, axel_terrain::TerrainError> {
        if self.holds(deg) {
            Ok(deg.to_radians())
        } else {
            Err(axel_terrain::TerrainError::InvalidParameter {
                name,
                value: deg,
                reason: self.reason(),
            })
        }
    }

    /// `deg` in radians, or axel-hw's refusal naming `name` and `deg`.
    pub(crate) fn hw_rad(self, name: &'static str, deg: f64) -> Result<f64, axel_hw::HwError> {
        if self.holds(deg) {
            Ok(deg.to_radians())
        } else {
            Err(axel_hw::HwError::InvalidParameter {
                name,
                value: deg.to_string(),
                reason: self.reason(),
            })
        }
    }
}
