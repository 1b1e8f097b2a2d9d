//! Angles typed in degrees are checked in degrees at the CLI's edge: a value just past an
//! option's range is refused with exit code 2, naming the option, the value typed and the range
//! in degrees (before, the library's refusal named the radians of the conversion: "slope_rad =
//! 1.658…"). Each range is held against the library behind the option: the library refuses the
//! same value after `to_radians`, and takes the bound itself where the CLI's range is closed
//! (refuses it where open).

mod common;

use axel_dyn::{DynError, Rover, Scenario};
use axel_terrain::{Dem, DetectionParams, PlaneParams, TerrainModel};
use common::axel;

/// `axel args` exits 2 and its stderr names the option, the value typed and the range.
fn refused(args: &[&str], range: &str) {
    let out = axel().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    let (option, value) = (args[args.len() - 2], args[args.len() - 1]);
    for want in [option, &format!("'{value}'"), range] {
        assert!(err.contains(want), "{args:?}: {want:?} not in {err}");
    }
}

#[test]
fn the_statics_slope_is_0_to_90_degrees() {
    refused(&["tension", "--slope-deg", "90.5"], "[0, 90] degrees");
    refused(&["tension", "--slope-deg", "-1"], "[0, 90] degrees");
    let rover = Rover::axel1();
    let statics = |deg: f64| axel_dyn::static_tension(&rover, deg.to_radians(), 1.0, 0.05);
    for deg in [90.5, -1.0] {
        assert!(
            matches!(statics(deg), Err(DynError::InvalidParameter { .. })),
            "{deg}"
        );
    }
    for deg in [0.0, 90.0] {
        assert!(
            !matches!(statics(deg), Err(DynError::InvalidParameter { .. })),
            "{deg}"
        );
        // The CLI takes it too (its answer may be "no static equilibrium", not a refusal).
        let out = axel()
            .args(["tension", "--slope-deg", &deg.to_string()])
            .output()
            .unwrap();
        assert_ne!(out.status.code(), Some(2), "{deg}");
    }
}

#[test]
fn a_dynamics_slope_is_minus_90_to_90_degrees() {
    for command in [
        &["simulate", "--out", "unused.mcap"][..],
        &["hw", "sim"][..],
    ] {
        for deg in ["90.5", "-90.5"] {
            let mut args = command.to_vec();
            args.extend(["--slope-deg", deg]);
            refused(&args, "[-90, 90] degrees");
        }
    }
    let rover = Rover::axel2();
    let valid = |deg: f64| Scenario::tethered_slope(&rover, deg.to_radians(), 3.0).validate();
    assert!(valid(90.5).is_err() && valid(-90.5).is_err());
    assert!(valid(90.0).is_ok() && valid(-90.0).is_ok());
}

#[test]
fn theta_max_and_the_tether_free_limit_lie_strictly_between_0_and_90_degrees() {
    for deg in ["0", "90"] {
        refused(&["detect", "--theta-max-deg", deg], "(0, 90) degrees");
        refused(
            &[
                "terrain",
                "info",
                "x.tif",
                "--max-tether-free-slope-deg",
                deg,
            ],
            "(0, 90) degrees",
        );
    }
    let dem = Dem::from_fn(8, 8, 1.0, 1.0, |_, y| -0.5 * y).unwrap();
    let planes = |deg: f64| {
        TerrainModel::new(
            &dem,
            &PlaneParams {
                max_tether_free_slope_rad: f64::to_radians(deg),
            },
        )
    };
    let detection = |deg: f64| DetectionParams::new(0.1, 3.0, f64::to_radians(deg));
    for deg in [0.0, 90.0] {
        assert!(planes(deg).is_err() && detection(deg).is_err(), "{deg}");
    }
    for deg in [1e-6, 89.999] {
        assert!(planes(deg).is_ok() && detection(deg).is_ok(), "{deg}");
    }
}

#[test]
fn the_statics_caster_is_minus_180_to_360_degrees_and_the_tether_elevation_minus_90_to_90_degrees()
{
    // `--caster-deg 400` was taken as 40° and echoed as 400°.
    // Signed or counted on past a half turn, as Table 5.1 (−16.9° to 196.9°).
    for deg in ["360.5", "-180.5", "400"] {
        refused(&["tension", "--caster-deg", deg], "[-180, 360] degrees");
    }
    for deg in ["90.5", "-90.5"] {
        refused(&["tension", "--tether-deg", deg], "[-90, 90] degrees");
    }
    let rover = Rover::axel1();
    let slope = 30f64.to_radians();
    let statics = |caster_deg: f64, tether_deg: f64| {
        axel_dyn::static_tension(
            &rover,
            slope,
            caster_deg.to_radians(),
            tether_deg.to_radians(),
        )
    };
    let invalid = |r: Result<_, DynError>| matches!(r, Err(DynError::InvalidParameter { .. }));
    for caster in [360.5, -180.5, 400.0] {
        assert!(invalid(statics(caster, 3.3)), "{caster}");
    }
    for tether in [90.5, -90.5] {
        assert!(invalid(statics(57.9, tether)), "{tether}");
    }
    for (caster, tether) in [(360.0, 3.3), (-180.0, 3.3), (57.9, 90.0), (57.9, -90.0)] {
        assert!(!invalid(statics(caster, tether)), "{caster}, {tether}");
        // The CLI takes them (its answer may be "no static equilibrium", not a refusal).
        let out = axel()
            .args(["tension", "--slope-deg", "30"])
            .args(["--caster-deg", &caster.to_string()])
            .args(["--tether-deg", &tether.to_string()])
            .output()
            .unwrap();
        assert_ne!(out.status.code(), Some(2), "{caster}, {tether}");
    }
}
