//! The two frames of this crate and the one place they are converted.
//!
//! - The SLOPE frame of the Lagrangian model (thesis Eq. 4.26–4.30): `x` up the slope, `y`
//!   across it, `z` INTO the slope (heights are `−z`). Every `Model`, `Scenario` and
//!   `Simulator` quantity is in it (`anchor_in_slope`); headings `α` turn from `+x` toward `+y`.
//! - The MAP frame of the design map and the terrain crate (a DEM's plane): `x` across the
//!   slope, `y` DOWN the slope (the DEM's row index grows with it), `z` up. A
//!   [`crate::CellQuery`]'s angles live here: measured from up-slope (`−y`), positive toward
//!   `+x`, so an angle `θ` is the map direction `(sin θ, −cos θ)`.
//!
//! The map's `+x` is the slope frame's `−y`, its `+y` the slope frame's `−x`, its `+z` the
//! slope frame's `−z`: `p_in_slope = (−y, −x, −z)` of `p_in_map`, a proper rotation.
//!
//! Entry points: [`slope_from_map`], [`heading_in_slope`], [`direction_in_slope`].
//!
//! May touch: nothing but std.

/// A point or vector of the map frame (x across, y down-slope, z up) in the slope frame
/// (x up-slope, y across, z into the slope): `(−y, −x, −z)`.
pub fn slope_from_map(v_in_map: [f64; 3]) -> [f64; 3] {
    [-v_in_map[1], -v_in_map[0], -v_in_map[2]]
}

/// The model heading `α` (slope frame) of a map angle from up-slope, positive toward map `+x`.
pub fn heading_in_slope(angle_in_map_rad: f64) -> f64 {
    -angle_in_map_rad
}

/// The in-plane unit vector `(x, y)` in the slope frame of a map angle from up-slope,
/// positive toward map `+x`: `(cos θ, −sin θ)`.
pub fn direction_in_slope(angle_in_map_rad: f64) -> [f64; 2] {
    let (s, c) = angle_in_map_rad.sin_cos();
    [c, -s]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_conversion_is_a_proper_rotation_and_agrees_with_the_angles() {
        let ex = slope_from_map([1.0, 0.0, 0.0]);
        let ey = slope_from_map([0.0, 1.0, 0.0]);
        let ez = slope_from_map([0.0, 0.0, 1.0]);
        // Right-handed in, right-handed out: ex × ey = ez.
        let cross = [
            ex[1] * ey[2] - ex[2] * ey[1],
            ex[2] * ey[0] - ex[0] * ey[2],
            ex[0] * ey[1] - ex[1] * ey[0],
        ];
        assert_eq!(cross, ez);
        // Up-slope in the map (−y) is +x in the slope frame; "up" is out of the slope (−z).
        assert_eq!(slope_from_map([0.0, -1.0, 0.0]), [1.0, 0.0, 0.0]);
        assert_eq!(slope_from_map([0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]);
        for theta in [-2.0_f64, -0.4, 0.0, 0.7, 1.9] {
            let map = [theta.sin(), -theta.cos(), 0.0];
            let s = slope_from_map(map);
            let d = direction_in_slope(theta);
            assert!((s[0] - d[0]).abs() < 1e-15 && (s[1] - d[1]).abs() < 1e-15);
            let a = heading_in_slope(theta);
            assert!((a.cos() - d[0]).abs() < 1e-15 && (a.sin() - d[1]).abs() < 1e-15);
        }
    }
}
