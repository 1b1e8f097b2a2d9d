//! The macroscopic profile z₀(y) of §4.3's three planes: rim, crest, wall, floor, joined
//! by linear slope bends.
//!
//! Entry point: [`Profile`]. May touch: nothing outside the generator.

use super::{WallParams, invalid, non_negative, positive};
use crate::error::Result;

/// The macroscopic profile z₀(y): rim, crest, wall, floor (§4.3's three planes), with the
/// slope dz₀/dy turning linearly over `bend` at the crest and at the toe.
pub(super) struct Profile {
    pub(super) rim: f64,
    /// Slope changes (of dz/dy) at the crest bend and the toe bend.
    pub(super) turn: [f64; 2],
    /// Centres of the two bends, m.
    pub(super) centre: [f64; 2],
    pub(super) bend: f64,
    /// z₀ at the crest, subtracted so that the crest is at height 0.
    pub(super) z_crest: f64,
}

impl Profile {
    pub(super) fn new(p: &WallParams) -> Result<Self> {
        let right = std::f64::consts::FRAC_PI_2;
        if !(p.rim_upslope_rad.is_finite() && p.rim_upslope_rad > 0.0 && p.rim_upslope_rad < right)
        {
            return Err(invalid(
                "rim_upslope_rad",
                p.rim_upslope_rad,
                "must lie in (0, pi/2): the rim rises to the crest",
            ));
        }
        if !(p.wall_slope_rad.is_finite()
            && p.wall_slope_rad > 0.0
            && p.wall_slope_rad < right * (80.0 / 90.0))
        {
            return Err(invalid(
                "wall_slope_rad",
                p.wall_slope_rad,
                "must lie in (0, 80 degrees)",
            ));
        }
        if !p.crest_y_m.is_finite() {
            return Err(invalid("crest_y_m", p.crest_y_m, "must be finite"));
        }
        let depth = non_negative("depth_m", p.depth_m)?;
        let bend = positive("bend_m", p.bend_m)?;
        let rim = p.rim_upslope_rad.tan();
        let wall = -p.wall_slope_rad.tan();
        // Crest: where the crest bend's slope, rim + (wall - rim)·ramp, passes through 0.
        let f = rim / (rim - wall);
        let c1 = p.crest_y_m - bend * (f - 0.5);
        let mut profile = Self {
            rim,
            turn: [wall - rim, -wall],
            centre: [c1, f64::INFINITY],
            bend,
            z_crest: 0.0,
        };
        profile.z_crest = profile.z_raw(p.crest_y_m);
        // Floor level far down: z = rim·y + turn₀(y − c₁) + turn₁(y − c₂) = −turn₀c₁ − turn₁c₂
        // (the slopes sum to 0); solve c₂ for a floor `depth` below the crest.
        let c2 = (depth - profile.turn[0] * c1 - profile.z_crest) / profile.turn[1];
        if c2 - bend / 2.0 < p.crest_y_m || c2 - bend / 2.0 < c1 + bend / 2.0 {
            return Err(invalid(
                "depth_m",
                depth,
                "too shallow for the bends: the toe bend would start above the crest",
            ));
        }
        profile.centre[1] = c2;
        Ok(profile)
    }

    /// ∫ ramp from −∞ to t, ramp(t) = clamp(t + ½, 0, 1).
    pub(super) fn ramp_integral(t: f64) -> f64 {
        if t <= -0.5 {
            0.0
        } else if t < 0.5 {
            0.5 * (t + 0.5) * (t + 0.5)
        } else {
            t
        }
    }

    pub(super) fn z_raw(&self, y: f64) -> f64 {
        let mut z = self.rim * y;
        for (turn, centre) in self.turn.iter().zip(&self.centre) {
            if centre.is_finite() {
                z += turn * self.bend * Self::ramp_integral((y - centre) / self.bend);
            }
        }
        z
    }

    /// Height z₀(y), m, 0 at the crest.
    pub(super) fn z(&self, y: f64) -> f64 {
        self.z_raw(y) - self.z_crest
    }

    /// Slope dz₀/dy at y.
    pub(super) fn dzdy(&self, y: f64) -> f64 {
        let ramp = |t: f64| (t + 0.5).clamp(0.0, 1.0);
        let mut g = self.rim;
        for (turn, centre) in self.turn.iter().zip(&self.centre) {
            if centre.is_finite() {
                g += turn * ramp((y - centre) / self.bend);
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic profile: slope zero at the crest, crest at height 0, floor `depth` below,
    /// the rim and wall slopes away from the bends.
    #[test]
    fn profile_reaches_the_floor_at_the_documented_depth() {
        let p = WallParams::default();
        let profile = Profile::new(&p).unwrap();
        assert!(profile.dzdy(p.crest_y_m).abs() < 1e-12);
        assert!(profile.z(p.crest_y_m).abs() < 1e-9);
        assert!((profile.z(11_000.0) + p.depth_m).abs() < 1e-6);
        assert!((profile.dzdy(500.0) - p.rim_upslope_rad.tan()).abs() < 1e-12);
        assert!((profile.dzdy(4_000.0) + p.wall_slope_rad.tan()).abs() < 1e-12);
        assert!(profile.dzdy(9_000.0).abs() < 1e-12);
        // The wall runs the thesis's ~7 km: 4 km / tan 30° = 6.93 km plus the share of the
        // crest bend below the crest; the toe bend is centred near 8.0 km.
        assert!(
            (profile.centre[1] - 8_000.0).abs() < 50.0,
            "{}",
            profile.centre[1]
        );
        // z is the integral of dz/dy (midpoint rule across the bends).
        let mut z = profile.z(0.0);
        for i in 0..12_000 {
            z += profile.dzdy(f64::from(i) + 0.5);
        }
        assert!((z - profile.z(12_000.0)).abs() < 1e-6);
    }
}
