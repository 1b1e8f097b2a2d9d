//! Angles as people type them, in degrees: clap value parsers that check an option's range in
//! degrees, so that a refusal names the option and the value as typed ("--slope-deg 95: …
//! [0, 90] degrees") instead of the library's radians after the conversion.
//!
//! Each range is the one the library checks after `to_radians` (named beside each parser);
//! `tests/cli_angles.rs` holds each option against its library at and just past its bounds.
//!
//! May touch: nothing (parsing only).

/// A range of degrees, each end allowed or not.
#[derive(Debug, Clone, Copy)]
pub struct Degrees {
    lo: f64,
    hi: f64,
    closed: bool,
}

impl Degrees {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            closed: true,
        }
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            closed: false,
        }
    }

    /// Parses `text` as degrees within the range.
    pub fn parse(self, text: &str) -> Result<f64, String> {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("{text:?} is not a number of degrees"))?;
        let inside = if self.closed {
            (self.lo..=self.hi).contains(&v)
        } else {
            v > self.lo && v < self.hi
        };
        if inside {
            Ok(v)
        } else {
            let (open, close) = if self.closed { ('[', ']') } else { ('(', ')') };
            Err(format!(
                "must lie in {open}{}, {}{close} degrees",
                self.lo, self.hi
            ))
        }
    }
}

/// A slope from the horizontal for the statics of Eq. 5.1: [0, 90]° (axel-dyn's
/// `static_tension` checks [0, π/2]).
pub fn statics_slope_deg(text: &str) -> Result<f64, String> {
    Degrees::closed(0.0, 90.0).parse(text)
}

/// A signed slope for the dynamics (a scenario, the simulated rover's plant): [−90, 90]°
/// (axel-dyn's `Scenario::validate` checks ±π/2); also the tether's elevation for the
/// statics (`static_tension` checks ±π/2).
pub fn signed_slope_deg(text: &str) -> Result<f64, String> {
    Degrees::closed(-90.0, 90.0).parse(text)
}

/// The caster arm's angle for the statics: [−180, 360]°, signed or counted on past a half
/// turn as Table 5.1 does (−16.9° to 196.9°) (axel-dyn's `static_tension` checks [−π, 2π]).
pub fn caster_deg(text: &str) -> Result<f64, String> {
    Degrees::closed(-180.0, 360.0).parse(text)
}

/// An angle strictly between level and vertical: θ_max, the largest tether-free slope
/// (0, 90)° (axel-terrain's `DetectionParams` and `PlaneParams` check (0, π/2)).
pub fn acute_deg(text: &str) -> Result<f64, String> {
    Degrees::open(0.0, 90.0).parse(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ends_are_kept_or_refused_as_the_range_says() {
        assert_eq!(statics_slope_deg("0"), Ok(0.0));
        assert_eq!(statics_slope_deg("90"), Ok(90.0));
        assert_eq!(
            statics_slope_deg("90.5"),
            Err("must lie in [0, 90] degrees".to_owned())
        );
        assert!(statics_slope_deg("-1").is_err());
        assert_eq!(signed_slope_deg("-90"), Ok(-90.0));
        assert!(acute_deg("0").is_err() && acute_deg("90").is_err());
        assert_eq!(acute_deg(" 40 "), Ok(40.0));
        for bad in ["NaN", "inf", "-inf"] {
            assert!(
                acute_deg(bad).is_err() && signed_slope_deg(bad).is_err(),
                "{bad}"
            );
        }
        assert_eq!(
            acute_deg("forty"),
            Err("\"forty\" is not a number of degrees".to_owned())
        );
    }
}
