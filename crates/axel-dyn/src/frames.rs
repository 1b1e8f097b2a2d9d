//! The frames where the terrain meets the model, and the one place each conversion between
//! them is written.
//!
//! The workspace's vocabulary (`docs/architecture.md`, "Frames"):
//! - The DEM FRAME of the terrain and the planner (a DEM's grid, `Plan` points): `x` across
//!   the slope, `y` down the rows (DOWN the slope on the crater wall), `z` up, horizontal
//!   metres. A [`crate::CellQuery`]'s angles are DEM-frame angles: measured from up-slope
//!   (`−y`), positive toward `+x`, so an angle `θ` is the DEM direction `(sin θ, −cos θ)`.
//! - The MAP FRAME is the file's CRS only (axel-terrain's `MapFrame`, DEM frame ↔ easting and
//!   northing); nothing in this crate sees it.
//! - A SLOPE PLANE is one row's tilted plane, of signed slope `α` (negative: the terrain falls
//!   with `y`, up-slope is `−y`, the crater wall; positive: it rises with `y`). Tether angles
//!   (Eq. 4.41) are measured in it; [`SlopePlaneOffset`] is an offset on it.
//! - The THESIS FRAME of the Lagrangian model (thesis Eq. 4.26–4.30): `x` up the slope, `y`
//!   across it, `z` INTO the slope (heights are `−z`). Every `Model`, `Scenario` and
//!   `Simulator` quantity is in it; headings `α` turn from `+x` toward `+y`. Names ending
//!   `_in_slope` throughout the workspace (`anchor_in_slope`, axel-hw's `p_in_slope_m`,
//!   `anchor0_in_slope_m`, …) are thesis-frame quantities on the plant's one plane: they
//!   keep the older name because they are public fields and JSON keys.
//!
//! Conversions:
//! - DEM → thesis ([`thesis_from_dem`]): the DEM's `+x` is the thesis frame's `−y`, its `+y`
//!   the thesis frame's `−x`, its `+z` the thesis frame's `−z`: `v_in_thesis = (−y, −x, −z)`
//!   of `v_in_dem`, determinant +1. DEM-frame angles to thesis headings and directions:
//!   [`heading_in_thesis`], [`direction_in_thesis`].
//! - DEM → slope plane ([`slope_plane_from_dem`]): a horizontal DEM offset `(dx, dy)` lifted
//!   onto the plane of a row, whose up-slope unit vector projects to `(0, ∓cos α)`: across
//!   `dx`, up the fall line `∓dy / cos α`. The planner's tether angles and axel-hw's plan
//!   onto the plant (`OntoPlane`) both lift through it.
//!
//! [`DemVector`] and [`ThesisVector`] keep the two 3-vectors of [`thesis_from_dem`] apart (the
//! same `[f64; 3]` either side, and turning one twice or the wrong way round is silent);
//! [`SlopePlaneOffset`] names its fields because its order (across, up) is the reverse of
//! the thesis frame's (up, across).
//!
//! Entry points: [`thesis_from_dem`], [`slope_plane_from_dem`], [`heading_in_thesis`],
//! [`direction_in_thesis`].
//!
//! May touch: nothing but std.

/// A point or vector of the DEM frame (x across, y down the rows, z up) \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemVector(pub [f64; 3]);

/// A point or vector of the thesis frame (x up-slope, y across, z into the slope) \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisVector(pub [f64; 3]);

/// An offset on a row's slope plane \[m\]: `across_m` along the DEM's `+x` (horizontal, as
/// the DEM has it), `up_m` along the plane up its fall line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopePlaneOffset {
    /// Across the slope, along the DEM's `+x` \[m\].
    pub across_m: f64,
    /// Up the fall line, measured along the plane \[m\].
    pub up_m: f64,
}

/// A point or vector of the DEM frame in the thesis frame: `(−y, −x, −z)`.
pub fn thesis_from_dem(v: DemVector) -> ThesisVector {
    let [x, y, z] = v.0;
    ThesisVector([-y, -x, -z])
}

/// The horizontal DEM-frame offset `d_in_dem` = `(dx, dy)` lifted onto the slope plane of
/// signed slope `alpha_rad` (negative: the terrain falls with `y`): across `dx`, up the fall
/// line `−dy / cos α` where up-slope is `−y`, `dy / cos α` where it is `+y`.
#[inline]
pub fn slope_plane_from_dem(alpha_rad: f64, d_in_dem: [f64; 2]) -> SlopePlaneOffset {
    let [dx, dy] = d_in_dem;
    let up_m = if alpha_rad <= 0.0 {
        -dy / alpha_rad.cos()
    } else {
        dy / alpha_rad.cos()
    };
    SlopePlaneOffset { across_m: dx, up_m }
}

/// The model heading `α` (thesis frame) of a DEM-frame angle from up-slope, positive toward
/// the DEM's `+x`.
pub fn heading_in_thesis(angle_in_dem_rad: f64) -> f64 {
    -angle_in_dem_rad
}

/// The in-plane unit vector `(x, y)` in the thesis frame of a DEM-frame angle from
/// up-slope, positive toward the DEM's `+x`: `(cos θ, −sin θ)`.
pub fn direction_in_thesis(angle_in_dem_rad: f64) -> [f64; 2] {
    let (s, c) = angle_in_dem_rad.sin_cos();
    [c, -s]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turned(v: [f64; 3]) -> [f64; 3] {
        thesis_from_dem(DemVector(v)).0
    }

    #[test]
    fn the_conversion_is_a_proper_rotation_and_agrees_with_the_angles() {
        let ex = turned([1.0, 0.0, 0.0]);
        let ey = turned([0.0, 1.0, 0.0]);
        let ez = turned([0.0, 0.0, 1.0]);
        // Determinant +1: the images of the DEM axes keep ex × ey = ez.
        let cross = [
            ex[1] * ey[2] - ex[2] * ey[1],
            ex[2] * ey[0] - ex[0] * ey[2],
            ex[0] * ey[1] - ex[1] * ey[0],
        ];
        assert_eq!(cross, ez);
        // Up-slope in the DEM (−y) is +x in the thesis frame; "up" is out of the slope (−z).
        assert_eq!(turned([0.0, -1.0, 0.0]), [1.0, 0.0, 0.0]);
        assert_eq!(turned([0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]);
        for theta in [-2.0_f64, -0.4, 0.0, 0.7, 1.9] {
            let s = turned([theta.sin(), -theta.cos(), 0.0]);
            let d = direction_in_thesis(theta);
            assert!((s[0] - d[0]).abs() < 1e-15 && (s[1] - d[1]).abs() < 1e-15);
            let a = heading_in_thesis(theta);
            assert!((a.cos() - d[0]).abs() < 1e-15 && (a.sin() - d[1]).abs() < 1e-15);
        }
    }

    /// On a 30° plane a horizontal step `dy` is a step `dy / cos 30°` along the plane (the
    /// plane's rise `dy tan 30°` with it: Pythagoras), up-slope where the step goes against
    /// the terrain's fall; across steps stay as they are.
    #[test]
    fn the_lift_follows_the_plane_up_its_fall_line() {
        let alpha = 30f64.to_radians();
        for (signed, up_is_minus_y) in [(-alpha, true), (alpha, false)] {
            for (dx, dy) in [(0.0, -4.0), (0.0, 4.0), (3.0, 0.0), (-2.5, 7.0)] {
                let l = slope_plane_from_dem(signed, [dx, dy]);
                assert_eq!(l.across_m, dx);
                let rise = dy * alpha.tan();
                let along = dy.hypot(rise);
                assert!(
                    (l.up_m.abs() - along).abs() < 1e-12 * (1.0 + along),
                    "{l:?}"
                );
                let uphill = if up_is_minus_y { dy < 0.0 } else { dy > 0.0 };
                assert!(dy == 0.0 || (l.up_m > 0.0) == uphill, "{signed} {dy} {l:?}");
            }
        }
        // A level row (α = 0, no fall line) takes −y as up-slope, as the crater wall's rows.
        assert_eq!(slope_plane_from_dem(0.0, [1.0, -2.0]).up_m, 2.0);
    }
}
