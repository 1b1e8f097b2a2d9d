//! Python wrappers for tension prediction (chapter 5), the wheel models (chapter 3) and the
//! static Coulomb controllability test (Eq. 4.41).
//!
//! Entry points: `axel.static_tension`, `axel.held_pose_tension`, `axel.ledge_climb`, `axel.largest_surmountable_obstacle_m`,
//! `axel.steepest_climbable_slope_deg`, `axel.coulomb_max_tether_angle_deg`.
//! Degrees are the Python edge (`_deg`); everything is converted to radians before the call.
//! May touch: axel-dyn, numpy conversion, the exception classes in `errors`.

use axel_dyn::{
    HeldPose, LedgeParams, WheelDrive, WheelGeometry, ledge_climb, settle_held_pose,
    static_tension, static_tension_with_arm_weight,
};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::angles::Degrees;
use crate::r#dyn::rover::PyRover;
use crate::errors::Result;

/// Static tether tension on a slope (Eq. 5.1 as re-derived from Fig. 5.1; see axel-dyn).
///
/// Returns a dict with `tension_n`, `tension_lbf`, `normal_force_n`, `friction_force_n`
/// and `required_friction` (the μ the wheels need to hold).
#[pyfunction(name = "static_tension")]
pub fn static_tension_py<'py>(
    py: Python<'py>,
    rover: &PyRover,
    slope_deg: f64,
    caster_deg: f64,
    tether_deg: f64,
) -> Result<Bound<'py, PyDict>> {
    let result = static_tension(
        &rover.inner,
        Degrees::Statics.dyn_rad("slope_deg", slope_deg)?,
        Degrees::Caster.dyn_rad("caster_deg", caster_deg)?,
        Degrees::Signed.dyn_rad("tether_deg", tether_deg)?,
    )?;
    let out = PyDict::new(py);
    out.set_item("tension_n", result.tension_n)?;
    out.set_item("tension_lbf", result.tension_lbf())?;
    out.set_item("normal_force_n", result.normal_force_n)?;
    out.set_item("friction_force_n", result.friction_force_n)?;
    out.set_item("required_friction", result.required_friction)?;
    Ok(out)
}

/// A Table 5.1 pose in the full dynamic model, every joint held, anchor 1 m along the tether,
/// simulated until settled (`axel_dyn::settle_held_pose`).
///
/// Returns a dict with `simulated_tension_n`, `arm_weight_tension_n` (the static balance with
/// the arm's weight, what it must equal), the settled `caster_deg` and `tether_deg`,
/// `settle_time_s` to settle and `motor_torque_nm` (left wheel, right wheel, caster).
#[pyfunction(name = "held_pose_tension")]
pub fn held_pose_tension_py<'py>(
    py: Python<'py>,
    rover: &PyRover,
    slope_deg: f64,
    caster_deg: f64,
    tether_deg: f64,
) -> Result<Bound<'py, PyDict>> {
    let (s, c, t) = (
        Degrees::Statics.dyn_rad("slope_deg", slope_deg)?,
        Degrees::Caster.dyn_rad("caster_deg", caster_deg)?,
        Degrees::Signed.dyn_rad("tether_deg", tether_deg)?,
    );
    let inner = rover.inner.clone();
    let (arm, settled) = py.detach(|| {
        let arm = static_tension_with_arm_weight(&inner, s, c, t)?;
        settle_held_pose(&inner, &HeldPose::new(s, c, t)).map(|r| (arm, r))
    })?;
    let out = PyDict::new(py);
    out.set_item("simulated_tension_n", settled.tension_n)?;
    out.set_item("arm_weight_tension_n", arm.tension_n)?;
    out.set_item("caster_deg", settled.caster_rad.to_degrees())?;
    out.set_item("tether_deg", settled.tether_rad.to_degrees())?;
    out.set_item("settle_time_s", settled.seconds)?;
    out.set_item("motor_torque_nm", settled.motor_torque_nm.to_vec())?;
    Ok(out)
}

/// The quasi-static ledge climb of §5.2: tension and caster torque versus reeled tether.
///
/// Returns a dict of numpy arrays (`free_tether_m`, `tension_n`, `caster_torque_nm`,
/// `corner_force_n`, `wall_normal_n`, `wheels_on_wall`) plus `peak_tension_n` and `end`.
#[pyfunction(name = "ledge_climb")]
#[pyo3(signature = (rover, anchor_height_m, anchor_distance_m = None, driven_wheels = false, samples = None))]
pub fn ledge_climb_py<'py>(
    py: Python<'py>,
    rover: &PyRover,
    anchor_height_m: f64,
    anchor_distance_m: Option<f64>,
    driven_wheels: bool,
    samples: Option<usize>,
) -> Result<Bound<'py, PyDict>> {
    let mut params = LedgeParams::with_anchor_height(anchor_height_m);
    if let Some(d) = anchor_distance_m {
        params.anchor_distance_m = d;
    }
    if driven_wheels {
        params.wheel_drive = WheelDrive::Driven;
    }
    if let Some(n) = samples {
        params.samples = n;
    }
    let profile = py.detach(|| ledge_climb(&rover.inner, &params))?;
    let column = |f: fn(&axel_dyn::LedgeSample) -> f64| -> Vec<f64> {
        profile.samples.iter().map(f).collect()
    };
    let out = PyDict::new(py);
    out.set_item(
        "free_tether_m",
        column(|s| s.free_tether_m).into_pyarray(py),
    )?;
    out.set_item("tension_n", column(|s| s.tension_n).into_pyarray(py))?;
    out.set_item(
        "caster_torque_nm",
        column(|s| s.caster_torque_nm).into_pyarray(py),
    )?;
    out.set_item(
        "corner_force_n",
        column(|s| s.corner_force_n).into_pyarray(py),
    )?;
    out.set_item(
        "wall_normal_n",
        column(|s| s.wall_normal_n).into_pyarray(py),
    )?;
    let on_wall: Vec<bool> = profile
        .samples
        .iter()
        .map(|s| s.phase == axel_dyn::LedgePhase::WheelsOnWall)
        .collect();
    out.set_item("wheels_on_wall", on_wall.into_pyarray(py))?;
    out.set_item("peak_tension_n", profile.peak.tension_n)?;
    out.set_item("peak_caster_torque_nm", profile.peak.caster_torque_nm)?;
    out.set_item("end", profile.end.as_str())?;
    Ok(out)
}

/// The wheel geometry of a rover: smooth, or with grousers of the given length (metres).
fn wheel_of(rover: &PyRover, grouser_length_m: Option<f64>) -> WheelGeometry {
    grouser_length_m.map_or_else(
        || WheelGeometry::smooth(&rover.inner),
        |l| WheelGeometry::grouser(&rover.inner, l),
    )
}

/// Largest obstacle the wheels surmount, metres (chapter 3): detection's H_min.
#[pyfunction]
#[pyo3(signature = (rover, grouser_length_m = None))]
pub fn largest_surmountable_obstacle_m(
    rover: &PyRover,
    grouser_length_m: Option<f64>,
) -> Result<f64> {
    axel_dyn::largest_surmountable_obstacle_m(&rover.inner, &wheel_of(rover, grouser_length_m))
        .map_err(Into::into)
}

/// Steepest slope the rover climbs on its wheels, degrees (chapter 3): detection's θ_max.
#[pyfunction]
#[pyo3(signature = (rover, grouser_length_m = None))]
pub fn steepest_climbable_slope_deg(rover: &PyRover, grouser_length_m: Option<f64>) -> Result<f64> {
    axel_dyn::steepest_climbable_slope_rad(&rover.inner, &wheel_of(rover, grouser_length_m))
        .map(f64::to_degrees)
        .map_err(Into::into)
}

/// Largest controllable tether angle from the fall line, degrees (Eq. 4.41:
/// |θ_max| = asin(μ cot α)); 180 when every direction is controllable (μ cot α ≥ 1).
#[pyfunction]
pub fn coulomb_max_tether_angle_deg(mu: f64, slope_deg: f64) -> Result<f64> {
    let slope = Degrees::Signed.dyn_rad("slope_deg", slope_deg)?;
    Ok(axel_dyn::coulomb_max_tether_angle_checked(mu, slope)?.to_degrees())
}

/// Adds the statics functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> Result<()> {
    m.add_function(wrap_pyfunction!(static_tension_py, m)?)?;
    m.add_function(wrap_pyfunction!(held_pose_tension_py, m)?)?;
    m.add_function(wrap_pyfunction!(ledge_climb_py, m)?)?;
    m.add_function(wrap_pyfunction!(largest_surmountable_obstacle_m, m)?)?;
    m.add_function(wrap_pyfunction!(steepest_climbable_slope_deg, m)?)?;
    m.add_function(wrap_pyfunction!(coulomb_max_tether_angle_deg, m)?)?;
    Ok(())
}
