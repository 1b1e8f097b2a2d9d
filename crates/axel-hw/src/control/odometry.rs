//! Wheel odometry: the rover's pose in the slope plane from its two wheels' angles, as a
//! real rover knows it (it has no ground truth). Each wheel's rim travels `r Δθ`; the axle
//! centre moves by the mean `Δs` backwards along the heading (a positive wheel rate rolls
//! the rover away from its caster arm, down-slope at α = 0) and the heading turns by
//! `Δα = −(Δs_l − Δs_r) / (2 w_b)` — the kinematics the master's feed-forward uses. Each
//! update is taken as an arc of constant curvature (exact for constant wheel rates between
//! samples). Slip of the wheels on the ground is not seen: the pose drifts by what they
//! slip.
//!
//! May touch: nothing outside this module.

/// The odometry's state.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelOdometry {
    wheel_radius_m: f64,
    half_wheel_base_m: f64,
    last_angles_rad: Option<[f64; 2]>,
    p_in_slope_m: [f64; 2],
    heading_rad: f64,
}

impl WheelOdometry {
    /// Odometry of wheels of radius `wheel_radius_m` at `half_wheel_base_m` from the axle
    /// centre, starting at `p_in_slope_m` with heading `heading_rad`; the first angles it
    /// is given are its reference.
    pub fn new(
        wheel_radius_m: f64,
        half_wheel_base_m: f64,
        p_in_slope_m: [f64; 2],
        heading_rad: f64,
    ) -> Self {
        Self {
            wheel_radius_m,
            half_wheel_base_m,
            last_angles_rad: None,
            p_in_slope_m,
            heading_rad,
        }
    }

    /// Advances by the wheels' angles now (left, right) \[rad\].
    pub fn update(&mut self, angles_rad: [f64; 2]) {
        let Some(last) = self.last_angles_rad.replace(angles_rad) else {
            return;
        };
        let r = self.wheel_radius_m;
        let (sl, sr) = (r * (angles_rad[0] - last[0]), r * (angles_rad[1] - last[1]));
        let ds = 0.5 * (sl + sr);
        let da = -0.5 * (sl - sr) / self.half_wheel_base_m;
        // The chord of an arc of length ds turning by da: ds · sin(da/2) / (da/2), along
        // the heading halfway through the turn.
        let half = 0.5 * da;
        let chord = if half.abs() < 1e-9 {
            ds
        } else {
            ds * half.sin() / half
        };
        let mid = self.heading_rad + half;
        self.p_in_slope_m[0] -= chord * mid.cos();
        self.p_in_slope_m[1] -= chord * mid.sin();
        self.heading_rad += da;
    }

    /// Whether it has its reference angles (a first update).
    pub fn started(&self) -> bool {
        self.last_angles_rad.is_some()
    }

    /// The axle centre's position, thesis frame \[m\].
    pub fn p_in_slope_m(&self) -> [f64; 2] {
        self.p_in_slope_m
    }

    /// The heading α \[rad\].
    pub fn heading_rad(&self) -> f64 {
        self.heading_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight back: both wheels by θ move the axle by r θ against the heading. A turn on
    /// the spot (wheels opposite) moves nothing and turns by −2 r θ / (2 w_b). Constant
    /// unequal rates: a circle of radius w_b (v_l + v_r) / (v_r − v_l)… checked against the
    /// closed form of the arc, sampled coarsely and finely (the arc update is exact).
    #[test]
    fn odometry_follows_the_kinematics_of_differential_steering() {
        let (r, wb) = (0.3, 0.35);
        let mut o = WheelOdometry::new(r, wb, [0.0, 0.0], 0.0);
        o.update([0.0, 0.0]);
        o.update([2.0, 2.0]);
        assert!((o.p_in_slope_m()[0] + 0.6).abs() < 1e-12, "{o:?}");
        assert!(o.p_in_slope_m()[1].abs() < 1e-12 && o.heading_rad().abs() < 1e-12);
        let mut o = WheelOdometry::new(r, wb, [1.0, 2.0], 0.3);
        o.update([5.0, -5.0]);
        o.update([6.0, -6.0]);
        assert!((o.p_in_slope_m()[0] - 1.0).abs() < 1e-12);
        assert!((o.p_in_slope_m()[1] - 2.0).abs() < 1e-12);
        assert!((o.heading_rad() - (0.3 - 2.0 * r / (2.0 * wb))).abs() < 1e-12);
        // Left at 1 rad/s, right at 3 rad/s for 2 s, from heading α0 at the origin: v =
        // r (1 + 3) / 2 backwards, α̇ = −r (1 − 3) / (2 w_b); the axle moves by
        // −(v / α̇) [sin(α0 + α̇ t) − sin α0, cos α0 − cos(α0 + α̇ t)].
        let (wl, wr, t, a0) = (1.0, 3.0, 2.0, 0.4_f64);
        let (v, w) = (0.5 * r * (wl + wr), -0.5 * r * (wl - wr) / wb);
        let want = [
            -(v / w) * ((a0 + w * t).sin() - a0.sin()),
            -(v / w) * (a0.cos() - (a0 + w * t).cos()),
        ];
        for samples in [1, 7, 1000] {
            let mut o = WheelOdometry::new(r, wb, [0.0, 0.0], a0);
            for k in 0..=samples {
                let s = t * f64::from(k) / f64::from(samples);
                o.update([wl * s, wr * s]);
            }
            let p = o.p_in_slope_m();
            assert!(
                (p[0] - want[0]).hypot(p[1] - want[1]) < 1e-12,
                "{samples}: {p:?}"
            );
            assert!((o.heading_rad() - (a0 + w * t)).abs() < 1e-12);
        }
    }
}
