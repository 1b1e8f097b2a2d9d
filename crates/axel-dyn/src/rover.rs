//! The rover description: masses, dimensions, inertias, motor limits, wheel friction and
//! tether properties of an Axel rover, in SI units, with the thesis's presets.
//!
//! Entry points: [`Rover`] (serde, TOML/JSON loadable, [`Rover::validate`]), the presets
//! [`Rover::axel1`] (§5.1), [`Rover::axel1_ledge`] (§5.2) and [`Rover::axel2`] (ch. 6),
//! [`TetherSpool`] (how unreeled tether length relates to the coordinates), and the gravity
//! constants [`EARTH_GRAVITY`] and [`MOON_GRAVITY`].
//!
//! Conventions: the thesis's caster length `L_c` (chapter 5, Fig. 5.1) is measured from the
//! body axis to the caster tip. Chapter 4 (Eq. 4.25–4.28) writes the tip at `r_b + 2 l_c`
//! and the arm's centre of mass at `r_b + l_c`, i.e. its `l_c` is the HALF length of the arm
//! beyond the body surface: `l_c = (L_c − r_b) / 2` ([`Rover::caster_half_length`]).
//! The thesis's `w_b` is half the distance between the wheels ([`Rover::half_wheel_base`]).
//!
//! Values the thesis does not give (mass split, body radius, wheel base, motor limits, tether
//! stiffness and damping) are physically plausible assumptions, marked "assumption" below.
//!
//! May touch: serde, toml, `serde_json`, `std::fs` and the crate's error type.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{DynError, Result};

/// Standard gravity on Earth \[m/s²\] (the thesis's field and lab tests were on Earth).
pub const EARTH_GRAVITY: f64 = 9.80665;
/// Surface gravity on the Moon \[m/s²\] (the Shackleton-crater scenario of §4.7).
pub const MOON_GRAVITY: f64 = 1.625;

/// Shortest free tether length the spring model uses \[m\]: `k = EA / max(l_t, 0.2 m)`,
/// so that the tether spring stays resolvable at a 1 ms step for the presets
/// (`√(k/m) ≲ 150 rad/s`) when the rover is reeled right up to its anchor.
pub const MIN_TETHER_SPRING_M: f64 = 0.2;

/// One inch in metres.
const INCH: f64 = 0.0254;
/// One pound-mass in kilograms (a weight of `mg` lb on Earth is a mass of `m` lbm).
const POUND_MASS: f64 = 0.45359237;
/// One pound-force in newtons.
const POUND_FORCE: f64 = 4.4482216152605;

/// How the unreeled tether length `l_t` is set (§4.2.4 and §6.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TetherSpool {
    /// Axel 1: the body is the winch (§2.2, §4.2.4). The thesis's remark under Eq. 4.29
    /// writes `l_t = l_t0 − β r_b`; the drum reels where the tether leaves it, at the caster
    /// arm, so the model uses the body's angle relative to the arm:
    /// `l_t = l_t0 + r_b (θ_c − θ_c0)` (derivation in `constraints.rs`).
    BodyWinch,
    /// Axel 2: a fourth motor reels the tether on its own drum, decoupling tether length from
    /// body pitch (§6.1). The drum is a degree of freedom of its own (unreeled length `l_t`,
    /// reel speed `l̇_t`) driven by a torque-limited motor: above `torque_max / drum_radius`
    /// of tension the drum turns and pays out whatever it is commanded.
    Motorized {
        /// Drum radius \[m\] (assumption: the tether drum inside the body, `≈ r_b`).
        drum_radius: f64,
        /// Spool motor torque limit at the drum \[N·m\] (assumption).
        torque_max: f64,
        /// Largest reel-in / pay-out rate \[m/s\] (assumption).
        rate_max: f64,
        /// Drum inertia about its axis, the motor rotor reflected through the gearbox
        /// included \[kg·m²\] (assumption).
        drum_inertia: f64,
    },
}

/// An Axel rover: the four rigid bodies of Fig. 4.1 (body, two wheels, caster arm) and its tether.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rover {
    /// Human-readable name of the rover description.
    pub name: String,
    /// Body mass `m_b` \[kg\] (uniform cylinder, §4.2.4).
    pub body_mass: f64,
    /// Mass of ONE wheel `m_w` \[kg\] (both wheels equal, §4.2.4).
    pub wheel_mass: f64,
    /// Caster-arm mass `m_c` \[kg\] (uniform thin rod, §4.2.4).
    pub caster_mass: f64,
    /// Body radius `r_b` \[m\] (the winch drum of Axel 1; Eq. 4.25–4.29).
    pub body_radius: f64,
    /// Wheel radius `r_w` \[m\] (Eq. 4.23, 5.1).
    pub wheel_radius: f64,
    /// Distance between the two wheels' mid-planes \[m\] (`2 w_b` in Eq. 4.23–4.24).
    pub wheel_base: f64,
    /// Caster length `L_c` from the body axis to the caster tip \[m\] (Eq. 5.1, Fig. 5.1).
    pub caster_length: f64,
    /// Stall-torque limit of each wheel motor \[N·m\] (τ₁, τ₂ of §4.2.4).
    pub wheel_torque_max: f64,
    /// Stall-torque limit of the caster/body motor \[N·m\] (`τ_c` of §4.2.4).
    pub caster_torque_max: f64,
    /// Coulomb friction coefficient μ between wheel and terrain (Eq. 4.16–4.17).
    pub wheel_friction: f64,
    /// Coulomb friction coefficient between the caster tip and the terrain (the caster's
    /// drag that gives the wheels their driving reaction on flat ground, §2.2); 0 (the
    /// frictionless contact §5.2 assumes) when a description omits it.
    #[serde(default)]
    pub caster_friction: f64,
    /// Tether axial rigidity `EA` \[N\] (Young's modulus × cross-section) of the spring–damper
    /// tether model (§4.2.2, Eq. 4.14): the unreeled length `l_t` has stiffness `k = EA / l_t`
    /// ([`Rover::tether_stiffness_at`]).
    pub tether_axial_rigidity: f64,
    /// Damping ratio ζ of the tether spring with the rover's whole mass on it:
    /// `c = 2 ζ √(k m)` ([`Rover::tether_damping_at`]).
    pub tether_damping_ratio: f64,
    /// Tether rating: largest allowed tension \[N\] (500 lb HPPE for Axel 1, §2.3.3, §5.1).
    pub tether_rating: f64,
    /// How tether length is reeled (Axel 1 body winch or Axel 2 spool motor).
    pub spool: TetherSpool,
    /// Gravitational acceleration `g` \[m/s²\] ([`EARTH_GRAVITY`], [`MOON_GRAVITY`]).
    pub gravity: f64,
}

impl Rover {
    /// Axel 1 as used for the static tension analysis of §5.1: `mg = 50 lb`, `r_w = 6.5 in`,
    /// `L_c = 27.5 in`, 500 lb HPPE tether, body winch, Earth gravity.
    pub fn axel1() -> Self {
        let total = 50.0 * POUND_MASS; // mg = 50 lb on Earth (§5.1).
        let wheel_mass = 2.5; // assumption: 12-in cleated aluminium rim with hub motor.
        let caster_mass = 1.2; // assumption: thin arm (§4.2.4 keeps it as thin as possible).
        Self {
            name: "axel1".to_owned(),
            body_mass: total - 2.0 * wheel_mass - caster_mass,
            wheel_mass,
            caster_mass,
            body_radius: 0.10, // assumption: ~8 in diameter central cylinder.
            wheel_radius: 6.5 * INCH, // §5.1.
            wheel_base: 0.60,  // assumption: body length between the wheels.
            caster_length: 27.5 * INCH, // §5.1.
            wheel_torque_max: 20.0, // assumption: fast, lower-torque wheel drives (§2.3.1).
            caster_torque_max: 60.0, // assumption: slower, higher-torque caster drive (§2.3.1).
            wheel_friction: 0.8, // assumption: rubber-cleated wheel on packed soil.
            caster_friction: 0.5, // assumption: metal skid on soil.
            tether_axial_rigidity: 2.0e5, // assumption: 2 mm HPPE cord, EA ≈ 2e5 N.
            tether_damping_ratio: 0.2, // assumption: a lightly damped cord.
            tether_rating: 500.0 * POUND_FORCE, // §2.3.3, §5.1.
            spool: TetherSpool::BodyWinch,
            gravity: EARTH_GRAVITY,
        }
    }

    /// Axel 1 with the 26-in grouser wheels as used for the ledge climb of §5.2:
    /// `r_w = 13 in` (wheel radius), `L_c = 29.5 in` (caster length); otherwise [`Rover::axel1`].
    pub fn axel1_ledge() -> Self {
        let wheel_mass = 3.5; // assumption: 26-in bike tyre with grousers (§3.1).
        let total = 50.0 * POUND_MASS;
        Self {
            name: "axel1_ledge".to_owned(),
            body_mass: total - 2.0 * wheel_mass - 1.2,
            wheel_mass,
            wheel_radius: 13.0 * INCH,  // §5.2.
            caster_length: 29.5 * INCH, // §5.2.
            ..Self::axel1()
        }
    }

    /// Axel 2 (chapter 6): about 100 lb, a fourth motor reels the tether (decoupled from body
    /// pitch), 1000 lb tether tolerance (§5.3), Earth gravity.
    pub fn axel2() -> Self {
        let total = 100.0 * POUND_MASS; // "the ~100 lb rover" (§5.3).
        let wheel_mass = 7.0; // assumption: grouser wheels housing the science bays (§6.1).
        let caster_mass = 2.5; // assumption.
        Self {
            name: "axel2".to_owned(),
            body_mass: total - 2.0 * wheel_mass - caster_mass,
            wheel_mass,
            caster_mass,
            body_radius: 0.15,                   // assumption.
            wheel_radius: 0.33,                  // assumption: ~26 in wheels as on late Axel 1.
            wheel_base: 0.80,                    // assumption.
            caster_length: 0.80,                 // assumption.
            wheel_torque_max: 60.0, // assumption: "motor torque capacity was increased" (§6.1).
            caster_torque_max: 150.0, // assumption.
            wheel_friction: 0.8,    // assumption.
            caster_friction: 0.5,   // assumption.
            tether_axial_rigidity: 4.0e5, // assumption: stiffer power/data tether.
            tether_damping_ratio: 0.2, // assumption.
            tether_rating: 1000.0 * POUND_FORCE, // §5.3.
            spool: TetherSpool::Motorized {
                drum_radius: 0.12,  // assumption.
                torque_max: 250.0,  // assumption: holds ~2 kN at the drum.
                rate_max: 0.5,      // assumption.
                drum_inertia: 0.05, // assumption: geared motor, rotor inertia × ratio².
            },
            gravity: EARTH_GRAVITY,
        }
    }

    /// The preset with this name (`axel1`, `axel1_ledge`, `axel2`).
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "axel1" => Ok(Self::axel1()),
            "axel1_ledge" | "axel1-ledge" => Ok(Self::axel1_ledge()),
            "axel2" => Ok(Self::axel2()),
            _ => Err(DynError::UnknownPreset {
                name: name.to_owned(),
            }),
        }
    }

    /// This rover under another gravitational acceleration \[m/s²\].
    #[must_use]
    pub fn with_gravity(mut self, gravity: f64) -> Self {
        self.gravity = gravity;
        self
    }

    /// A rover from a TOML description, validated.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let rover: Self = toml::from_str(text).map_err(|e| DynError::Parse {
            format: "TOML rover description",
            message: e.to_string(),
        })?;
        rover.validate()?;
        Ok(rover)
    }

    /// A rover from a JSON description, validated.
    pub fn from_json_str(text: &str) -> Result<Self> {
        let rover: Self = serde_json::from_str(text).map_err(|e| DynError::Parse {
            format: "JSON rover description",
            message: e.to_string(),
        })?;
        rover.validate()?;
        Ok(rover)
    }

    /// A rover from a `.toml` or `.json` file (by extension; anything else is read as TOML).
    pub fn from_path(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| DynError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if is_json {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        }
    }

    /// This rover as TOML text.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| DynError::Parse {
            format: "TOML rover description",
            message: e.to_string(),
        })
    }

    /// This rover as JSON text.
    pub fn to_json_string(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| DynError::Parse {
            format: "JSON rover description",
            message: e.to_string(),
        })
    }

    /// Checks every parameter is finite and in its physical range.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("body_mass", self.body_mass),
            ("wheel_mass", self.wheel_mass),
            ("body_radius", self.body_radius),
            ("wheel_radius", self.wheel_radius),
            ("wheel_base", self.wheel_base),
            ("caster_length", self.caster_length),
            ("tether_axial_rigidity", self.tether_axial_rigidity),
            ("tether_rating", self.tether_rating),
            ("gravity", self.gravity),
        ];
        for (name, value) in positive {
            check(name, value, value > 0.0, "must be finite and > 0")?;
        }
        let non_negative = [
            ("caster_mass", self.caster_mass),
            ("wheel_torque_max", self.wheel_torque_max),
            ("caster_torque_max", self.caster_torque_max),
            ("wheel_friction", self.wheel_friction),
            ("caster_friction", self.caster_friction),
            ("tether_damping_ratio", self.tether_damping_ratio),
        ];
        for (name, value) in non_negative {
            check(name, value, value >= 0.0, "must be finite and >= 0")?;
        }
        check(
            "caster_length",
            self.caster_length,
            self.caster_length > self.body_radius,
            "must exceed body_radius (the arm starts at the body surface)",
        )?;
        if let TetherSpool::Motorized {
            drum_radius,
            torque_max,
            rate_max,
            drum_inertia,
        } = self.spool
        {
            check(
                "spool.drum_inertia",
                drum_inertia,
                drum_inertia > 0.0,
                "must be finite and > 0",
            )?;
            check(
                "spool.drum_radius",
                drum_radius,
                drum_radius > 0.0,
                "must be finite and > 0",
            )?;
            check(
                "spool.torque_max",
                torque_max,
                torque_max > 0.0,
                "must be finite and > 0",
            )?;
            check(
                "spool.rate_max",
                rate_max,
                rate_max > 0.0,
                "must be finite and > 0",
            )?;
        }
        Ok(())
    }

    /// Tether stiffness `k = EA / l_t` \[N/m\] at unreeled length `l_t` \[m\]; lengths below
    /// [`MIN_TETHER_SPRING_M`] count as that length (the spring does not stiffen without bound).
    pub fn tether_stiffness_at(&self, unreeled_m: f64) -> f64 {
        self.tether_axial_rigidity / unreeled_m.max(MIN_TETHER_SPRING_M)
    }

    /// Tether damping `c = 2 ζ √(k m)` \[N·s/m\] at unreeled length `l_t` \[m\] (whole-rover mass).
    pub fn tether_damping_at(&self, unreeled_m: f64) -> f64 {
        2.0 * self.tether_damping_ratio
            * (self.tether_stiffness_at(unreeled_m) * self.total_mass()).sqrt()
    }

    /// Total mass `m_b + 2 m_w + m_c` \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.body_mass + 2.0 * self.wheel_mass + self.caster_mass
    }

    /// Weight `m g` \[N\].
    pub fn weight(&self) -> f64 {
        self.total_mass() * self.gravity
    }

    /// Half the wheel separation, the thesis's `w_b` (Eq. 4.23) \[m\].
    pub fn half_wheel_base(&self) -> f64 {
        0.5 * self.wheel_base
    }

    /// The thesis's chapter-4 `l_c`: half the arm length beyond the body, `(L_c − r_b)/2` \[m\].
    pub fn caster_half_length(&self) -> f64 {
        0.5 * (self.caster_length - self.body_radius)
    }

    /// Body inertia about its axis (pitch, `I_by`), uniform cylinder `m r_b²/2` \[kg·m²\].
    pub fn body_inertia_pitch(&self) -> f64 {
        0.5 * self.body_mass * self.body_radius * self.body_radius
    }

    /// Body inertia about the vertical through its centre (yaw, `I_bz`), uniform cylinder of
    /// length `wheel_base`: `m (3 r_b² + w²)/12` \[kg·m²\].
    pub fn body_inertia_yaw(&self) -> f64 {
        self.body_mass
            * (3.0 * self.body_radius * self.body_radius + self.wheel_base * self.wheel_base)
            / 12.0
    }

    /// Wheel inertia about its axle (`I_1y`), thin cylindrical shell `m r_w²` \[kg·m²\].
    pub fn wheel_inertia_spin(&self) -> f64 {
        self.wheel_mass * self.wheel_radius * self.wheel_radius
    }

    /// Wheel inertia about a diameter (`I_1z`), thin cylindrical shell `m r_w²/2` \[kg·m²\].
    pub fn wheel_inertia_yaw(&self) -> f64 {
        0.5 * self.wheel_mass * self.wheel_radius * self.wheel_radius
    }

    /// Caster inertia about its centre across the arm (`I_cy = I_cz`), thin rod of length
    /// `2 l_c`: `m (2 l_c)²/12` \[kg·m²\].
    pub fn caster_inertia(&self) -> f64 {
        let len = 2.0 * self.caster_half_length();
        self.caster_mass * len * len / 12.0
    }
}

/// `Ok` when `value` is finite and `ok`, else an [`DynError::InvalidParameter`].
fn check(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate_and_match_the_thesis() {
        for r in [Rover::axel1(), Rover::axel1_ledge(), Rover::axel2()] {
            r.validate().unwrap();
        }
        let a = Rover::axel1();
        // mg = 50 lb (§5.1).
        assert!((a.weight() / POUND_FORCE - 50.0).abs() < 1e-9);
        assert!((a.wheel_radius - 0.1651).abs() < 1e-12);
        assert!((a.caster_length - 0.6985).abs() < 1e-12);
        let l = Rover::axel1_ledge();
        assert!((l.wheel_radius - 0.3302).abs() < 1e-12);
        assert!((l.caster_length - 0.7493).abs() < 1e-12);
        assert!((l.weight() / POUND_FORCE - 50.0).abs() < 1e-9);
        let b = Rover::axel2();
        assert!((b.weight() / POUND_FORCE - 100.0).abs() < 1e-9);
        assert!(matches!(b.spool, TetherSpool::Motorized { .. }));
    }

    #[test]
    fn tether_softens_as_it_is_unreeled() {
        let r = Rover::axel1();
        // k = EA / l: 2e5 N over 10 m is 2e4 N/m; twice the length, half the stiffness.
        assert!((r.tether_stiffness_at(10.0) - 2.0e4).abs() < 1e-9);
        assert!((r.tether_stiffness_at(20.0) - 1.0e4).abs() < 1e-9);
        assert_eq!(
            r.tether_stiffness_at(0.0),
            r.tether_stiffness_at(MIN_TETHER_SPRING_M)
        );
        // ζ = c / (2 √(k m)).
        let c = r.tether_damping_at(10.0);
        assert!((c / (2.0 * (2.0e4 * r.total_mass()).sqrt()) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn toml_and_json_round_trip() {
        for r in [Rover::axel1(), Rover::axel2()] {
            let t = r.to_toml_string().unwrap();
            assert_eq!(Rover::from_toml_str(&t).unwrap(), r);
            let j = serde_json::to_string(&r).unwrap();
            assert_eq!(Rover::from_json_str(&j).unwrap(), r);
        }
    }

    #[test]
    fn invalid_inputs_are_named_errors() {
        let mut r = Rover::axel1();
        r.wheel_friction = -0.1;
        let t = r.to_toml_string().unwrap();
        match Rover::from_toml_str(&t) {
            Err(DynError::InvalidParameter { name, .. }) => assert_eq!(name, "wheel_friction"),
            other => panic!("{other:?}"),
        }
        let mut r = Rover::axel1();
        r.body_mass = f64::NAN;
        assert!(r.validate().is_err());
        assert!(matches!(
            Rover::from_json_str("{\"name\": 3}"),
            Err(DynError::Parse {
                format: "JSON rover description",
                ..
            })
        ));
        assert!(matches!(
            Rover::preset("axel9"),
            Err(DynError::UnknownPreset { .. })
        ));
    }

    #[test]
    fn from_path_reads_both_formats() {
        let dir = std::env::temp_dir().join(format!("axel-rover-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tp = dir.join("r.toml");
        std::fs::write(&tp, Rover::axel1().to_toml_string().unwrap()).unwrap();
        assert_eq!(Rover::from_path(&tp).unwrap(), Rover::axel1());
        let jp = dir.join("r.json");
        std::fs::write(&jp, serde_json::to_string(&Rover::axel2()).unwrap()).unwrap();
        assert_eq!(Rover::from_path(&jp).unwrap(), Rover::axel2());
        assert!(matches!(
            Rover::from_path(&dir.join("missing.toml")),
            Err(DynError::Io { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
