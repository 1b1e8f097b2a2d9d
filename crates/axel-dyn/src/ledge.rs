//! Quasi-static climb over a 90° ledge (thesis §5.2, Fig. 5.4–5.6): tether tension and caster torque versus reeled length.
//!
//! Entry points: [`ledge_climb`] with [`LedgeParams`] returns a [`LedgeProfile`] (the sampled
//! curve of Fig. 5.5 and its peak, whose dependence on the anchor height is Fig. 5.6).
//!
//! # Model (Fig. 5.4, with the thesis's two assumptions)
//! Vertical section; the ledge corner `K` is the origin, the wall is `x = 0, y ≤ 0` facing `+x`,
//! the plateau is `y = 0, x ≤ 0`, the anchor `A = (−d, h)` (distance `d` behind the edge,
//! height `h` above the plateau). The rover's weight `W = m g` acts at the wheel axis `C`
//! (assumption 2: light caster); the caster arm (length `L_c` from the axis to the tip) runs
//! from `C` over the corner, which touches it without friction (assumption 1: the corner's
//! force `F_k` is normal to the arm, `F_k ≥ 0`); the tether runs from the tip `P` to `A`.
//!
//! * Phase 1, wheels on the wall: `C = (r_w, y_c)`. The wall pushes with `N_w ≥ 0` and a
//!   friction `f_w` set by [`WheelDrive`]. Force and moment balance of the whole rover give
//!   a 3×3 linear system in `(T, F_k, N_w)`.
//! * Phase 2, wheels off the wall (when `N_w` reaches 0): the rover hangs from the corner and
//!   the tether; with `s = |CK|` the arm's contact distance, balance along the arm and of
//!   moments about `K` fix the arm angle and `T` for each `s`. If the wheels swing back onto
//!   the wall, phase 1 resumes there.
//!
//! The sweep starts with the arm tip at the corner and reels in until one of the
//! [`LedgeEnd`] events. For an anchor above the tip's line the climb ends when the arm line
//! passes through the anchor: `F_k → 0`, the arm lifts off the corner, and at that point
//! vertical balance alone gives `T = W / sin(tether elevation)` — a low anchor means a
//! nearly horizontal tether and a large tension (the thesis's explanation of Fig. 5.5's
//! peak, and of Fig. 5.6: raising `h` lowers it). For an anchor at or below the tip's line
//! the tension grows without bound as the wheels reach the lip, so the sweep stops a
//! clearance [`LedgeParams::lip_clearance_m`] short of it.
//!
//! Caster torque: Axel 1's body is the winch (radius `r_b`); with the arm braced on the corner
//! the caster motor turns the body against the tether, `τ_c = T r_b`, less the moment
//! `r_w f_w` that driven wheels add at the wall. With a motorised spool (Axel 2) the spool
//! motor reels and `τ_c = −r_w f_w`. Sign: positive reels in.
//!
//! May touch: [`Rover`] (read only), the crate error type.

use crate::error::{DynError, Result};
use crate::rover::{Rover, TetherSpool};

/// What the wheels do at the wall during the climb (§5.2: "the force can be mitigated by actively driving Axel's wheels").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WheelDrive {
    /// The wheels roll freely up the wall: no wall friction, `f_w = 0`.
    #[default]
    Rolling,
    /// The wheels are driven upward at their traction limit, `f_w = +μ N_w`.
    Driven,
}

/// Geometry of the ledge climb of Fig. 5.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LedgeParams {
    /// Anchor height `h` above the plateau \[m\].
    pub anchor_height_m: f64,
    /// Anchor distance `d` behind the ledge edge \[m\].
    pub anchor_distance_m: f64,
    /// Wheel behaviour at the wall.
    pub wheel_drive: WheelDrive,
    /// How far below the lip the wheel axis stops when nothing else ends the climb \[m\].
    pub lip_clearance_m: f64,
    /// Number of samples of the sweep (≥ 2).
    pub samples: usize,
}

impl LedgeParams {
    /// An anchor `h` metres above the plateau and 3 m behind the edge, rolling wheels,
    /// 1 cm lip clearance, 200 samples.
    pub fn with_anchor_height(anchor_height_m: f64) -> Self {
        Self {
            anchor_height_m,
            anchor_distance_m: 3.0,
            wheel_drive: WheelDrive::Rolling,
            lip_clearance_m: 0.01,
            samples: 200,
        }
    }
}

/// Which contact state a ledge sample is in (Fig. 5.4: "they may separate as winching progresses").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LedgePhase {
    /// Wheels on the wall, caster arm on the corner.
    WheelsOnWall,
    /// Wheels off the wall, the rover hangs from the corner and the tether.
    WheelsOffWall,
}

/// Why the sweep ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LedgeEnd {
    /// The arm line passed through the anchor: the caster lifts off the corner (`F_k = 0`).
    CasterLiftsOff,
    /// The wheel axis reached the lip (less the clearance) or, hanging, the rim reached the corner.
    WheelsAtLip,
    /// Hanging from the corner, the wheels swung back onto the wall more often than the
    /// sweep follows (phase changes are followed up to a fixed count).
    WheelsTouchWall,
    /// Wheels on the wall, the tension grows without bound (the balance becomes singular);
    /// the peak is the last regular sample, so it depends on the sampling density.
    TensionDiverges,
}

impl LedgeEnd {
    /// The snake-case name the CLI's report and the Python dict give (`"caster_lifts_off"`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::CasterLiftsOff => "caster_lifts_off",
            Self::WheelsAtLip => "wheels_at_lip",
            Self::WheelsTouchWall => "wheels_touch_wall",
            Self::TensionDiverges => "tension_diverges",
        }
    }
}

/// One quasi-static configuration of the ledge climb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LedgeSample {
    /// Tether length from the caster tip to the anchor \[m\] (Fig. 5.5 plots its negative).
    pub free_tether_m: f64,
    /// Wheel axis position `C` relative to the corner \[m\] (`x` out of the wall, `y` up).
    pub wheel_axis_m: [f64; 2],
    /// Tether tension `T` \[N\].
    pub tension_n: f64,
    /// Caster motor torque `τ_c` \[N·m\] (positive reels in).
    pub caster_torque_nm: f64,
    /// Corner force on the arm `F_k` \[N\].
    pub corner_force_n: f64,
    /// Wall normal force on the wheels `N_w` \[N\] (0 when off the wall).
    pub wall_normal_n: f64,
    /// Contact state.
    pub phase: LedgePhase,
}

/// Tension and caster torque along the ledge climb (Fig. 5.5) and its peak (Fig. 5.6).
#[derive(Debug, Clone, PartialEq)]
pub struct LedgeProfile {
    /// Samples in climbing order (reeling in: `free_tether_m` decreasing).
    pub samples: Vec<LedgeSample>,
    /// The sample of largest tension.
    pub peak: LedgeSample,
    /// Why the climb ended.
    pub end: LedgeEnd,
}

/// Plain-number description of the problem.
#[derive(Debug, Clone, Copy)]
struct Setup {
    weight: f64,
    r_w: f64,
    l_c: f64,
    mu: f64,
    winch_radius: f64,
    drive: f64,
    anchor: [f64; 2],
}

/// Quasi-static ledge climb of §5.2 for a rover (use [`Rover::axel1_ledge`] for the thesis's case).
pub fn ledge_climb(rover: &Rover, params: &LedgeParams) -> Result<LedgeProfile> {
    rover.validate()?;
    let finite = |name: &'static str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(DynError::InvalidParameter {
                name,
                value: v,
                reason: "must be finite",
            })
        }
    };
    let h = finite("anchor_height_m", params.anchor_height_m)?;
    let d = finite("anchor_distance_m", params.anchor_distance_m)?;
    let clearance = finite("lip_clearance_m", params.lip_clearance_m)?;
    if d <= 0.0 {
        return Err(DynError::InvalidParameter {
            name: "anchor_distance_m",
            value: d,
            reason: "the anchor must lie behind the edge (d > 0)",
        });
    }
    if params.samples < 2 {
        return Err(DynError::InvalidParameter {
            name: "samples",
            value: params.samples as f64,
            reason: "need at least 2 samples",
        });
    }
    if rover.caster_length <= rover.wheel_radius {
        return Err(DynError::InvalidParameter {
            name: "caster_length",
            value: rover.caster_length,
            reason: "the caster must be longer than the wheel radius to reach over the ledge",
        });
    }
    let y_start = -(rover.caster_length.powi(2) - rover.wheel_radius.powi(2)).sqrt();
    if !(0.0..-y_start).contains(&clearance) {
        return Err(DynError::InvalidParameter {
            name: "lip_clearance_m",
            value: clearance,
            reason: "clearance must lie in [0, sqrt(L_c^2 - r_w^2))",
        });
    }
    let setup = Setup {
        weight: rover.weight(),
        r_w: rover.wheel_radius,
        l_c: rover.caster_length,
        mu: rover.wheel_friction,
        winch_radius: match rover.spool {
            TetherSpool::BodyWinch => rover.body_radius,
            TetherSpool::Motorized { .. } => 0.0,
        },
        drive: match params.wheel_drive {
            WheelDrive::Rolling => 0.0,
            WheelDrive::Driven => 1.0,
        },
        anchor: [-d, h],
    };
    let mut samples = Vec::with_capacity(params.samples + 2);
    let y_end = -clearance;
    let n = params.samples;
    let dy = (y_end - y_start) / ((n - 1) as f64);
    // Alternate wall and hanging phases; a swing back onto the wall resumes phase 1 there.
    let mut y_from = y_start;
    let mut switches = 0;
    let end = loop {
        match wall_sweep(&setup, y_from, y_end, dy, &mut samples) {
            WallOutcome::Ended(end) => break end,
            WallOutcome::Released(y_sep) => match hang(&setup, y_sep, n, &mut samples) {
                (_, Some(y_touch)) if switches < MAX_SWITCHES && y_touch > y_from + 0.5 * dy => {
                    y_from = y_touch;
                    switches += 1;
                }
                (end, _) => break end,
            },
        }
    };
    let Some(&first) = samples.first() else {
        return Err(DynError::NoStaticEquilibrium {
            scenario: "ledge climb (§5.2)",
            reason: "no admissible configuration with the arm on the corner",
        });
    };
    let peak = samples
        .iter()
        .copied()
        .fold(first, |a, b| if b.tension_n > a.tension_n { b } else { a });
    Ok(LedgeProfile { samples, peak, end })
}

/// Most wall/hanging phase changes followed in one climb.
const MAX_SWITCHES: usize = 8;

/// The three ways phase 1 ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WallEvent {
    CornerLift,
    WallRelease,
    Singular,
}

/// How a phase-1 sweep ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum WallOutcome {
    /// The climb is over.
    Ended(LedgeEnd),
    /// The wheels leave the wall at this axis height.
    Released(f64),
}

/// Phase 1 from wheel-axis height `y_from` up to `y_end` in steps `dy`, pushing samples.
fn wall_sweep(
    p: &Setup,
    y_from: f64,
    y_end: f64,
    dy: f64,
    samples: &mut Vec<LedgeSample>,
) -> WallOutcome {
    let mut prev_y: Option<f64> = None;
    let mut y = y_from;
    loop {
        match on_wall(p, y) {
            Some(sample) if sample.corner_force_n >= 0.0 && sample.wall_normal_n >= 0.0 => {
                samples.push(sample);
                prev_y = Some(y);
            }
            _ => {
                let Some(good) = prev_y else {
                    // Inadmissible at once: on re-entry the wheels only graze the wall.
                    return match on_wall(p, y) {
                        Some(s) if s.wall_normal_n < 0.0 && s.corner_force_n >= 0.0 => {
                            WallOutcome::Released(y)
                        }
                        Some(s) if s.corner_force_n < 0.0 => {
                            WallOutcome::Ended(LedgeEnd::CasterLiftsOff)
                        }
                        _ => WallOutcome::Ended(LedgeEnd::TensionDiverges),
                    };
                };
                // Locate the event between the last good height and y by bisection.
                let (yb, event) = bisect_event(p, good, y);
                if event != WallEvent::Singular
                    && let Some(sample) = on_wall(p, yb)
                {
                    samples.push(sample);
                }
                return match event {
                    WallEvent::CornerLift => WallOutcome::Ended(LedgeEnd::CasterLiftsOff),
                    WallEvent::WallRelease => WallOutcome::Released(yb),
                    WallEvent::Singular => WallOutcome::Ended(LedgeEnd::TensionDiverges),
                };
            }
        }
        if y >= y_end {
            return WallOutcome::Ended(LedgeEnd::WheelsAtLip);
        }
        y = (y + dy).min(y_end);
    }
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn unit_towards(from: [f64; 2], to: [f64; 2]) -> ([f64; 2], f64) {
    let v = [to[0] - from[0], to[1] - from[1]];
    let len = v[0].hypot(v[1]);
    ([v[0] / len, v[1] / len], len)
}

/// Phase 1 at wheel-axis height `y` (< 0): solve `(T, F_k, N_w)`; `None` if singular.
fn on_wall(p: &Setup, y: f64) -> Option<LedgeSample> {
    let c = [p.r_w, y];
    let s = p.r_w.hypot(y);
    let e = [-c[0] / s, -c[1] / s]; // arm direction, C → K
    let nrm = [e[1], -e[0]]; // corner normal, away from the rock
    let tip = [c[0] + p.l_c * e[0], c[1] + p.l_c * e[1]];
    let (et, free) = unit_towards(tip, p.anchor);
    let kf = p.drive * p.mu; // f_w = kf N_w
    // Rows: x force, y force, moment about C.
    let m = [
        [et[0], nrm[0], 1.0],
        [et[1], nrm[1], kf],
        [p.l_c * cross(e, et), -s, -p.r_w * kf],
    ];
    let rhs = [0.0, p.weight, 0.0];
    let [t, fk, nw] = solve3(m, rhs)?;
    if t <= 0.0 {
        return None;
    }
    Some(LedgeSample {
        free_tether_m: free,
        wheel_axis_m: c,
        tension_n: t,
        caster_torque_nm: t * p.winch_radius - p.r_w * kf * nw,
        corner_force_n: fk,
        wall_normal_n: nw,
        phase: LedgePhase::WheelsOnWall,
    })
}

/// Bisection for the first inadmissible configuration in `(good, bad]`.
fn bisect_event(p: &Setup, mut good: f64, mut bad: f64) -> (f64, WallEvent) {
    for _ in 0..60 {
        let mid = 0.5 * (good + bad);
        match on_wall(p, mid) {
            Some(s) if s.corner_force_n >= 0.0 && s.wall_normal_n >= 0.0 => good = mid,
            _ => bad = mid,
        }
    }
    let event = match on_wall(p, bad) {
        Some(s) if s.corner_force_n < 0.0 => WallEvent::CornerLift,
        Some(s) if s.wall_normal_n < 0.0 => WallEvent::WallRelease,
        _ => WallEvent::Singular,
    };
    (good, event)
}

/// Phase 2: the rover hangs from the corner; `s` runs from the separation value down to `r_w`.
///
/// Returns how it ended and, when the wheels swing back onto the wall, the axis height there.
fn hang(
    p: &Setup,
    y_sep: f64,
    n: usize,
    samples: &mut Vec<LedgeSample>,
) -> (LedgeEnd, Option<f64>) {
    let s0 = p.r_w.hypot(y_sep);
    let mut phi = (-y_sep).atan2(-p.r_w); // direction C → K
    let mut prev = (s0, phi);
    for k in 1..n {
        let s = s0 + (p.r_w - s0) * (k as f64) / ((n - 1) as f64);
        let Some(next) = hang_angle(p, s, phi) else {
            return (LedgeEnd::CasterLiftsOff, None);
        };
        phi = next;
        let h = hanging(p, s, phi);
        if h.wheel_axis_m[0] < p.r_w {
            // Bisect on s for the re-contact C_x = r_w, following the equilibrium branch.
            let (mut lo, mut hi, mut phi_lo) = (prev.0, s, prev.1);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                match hang_angle(p, mid, phi_lo) {
                    Some(ph) if hanging(p, mid, ph).wheel_axis_m[0] >= p.r_w => {
                        lo = mid;
                        phi_lo = ph;
                    }
                    _ => hi = mid,
                }
            }
            let touch = hanging(p, lo, phi_lo).wheel_axis_m[1];
            return (LedgeEnd::WheelsTouchWall, Some(touch));
        }
        if h.corner_force_n < 0.0 || h.tension_n <= 0.0 {
            return (LedgeEnd::CasterLiftsOff, None);
        }
        samples.push(h);
        prev = (s, phi);
    }
    (LedgeEnd::WheelsAtLip, None)
}

/// The hanging configuration with contact distance `s` and arm direction `phi`.
fn hanging(p: &Setup, s: f64, phi: f64) -> LedgeSample {
    let e = [phi.cos(), phi.sin()];
    let c = [-s * e[0], -s * e[1]];
    let tip = [(p.l_c - s) * e[0], (p.l_c - s) * e[1]];
    let (et, free) = unit_towards(tip, p.anchor);
    let t = p.weight * e[1] / (et[0] * e[0] + et[1] * e[1]);
    let nrm = [e[1], -e[0]];
    // Normal balance: T e_t·n + F_k − W n_y = 0.
    let fk = p.weight * nrm[1] - t * (et[0] * nrm[0] + et[1] * nrm[1]);
    LedgeSample {
        free_tether_m: free,
        wheel_axis_m: c,
        tension_n: t,
        caster_torque_nm: t * p.winch_radius,
        corner_force_n: fk,
        wall_normal_n: 0.0,
        phase: LedgePhase::WheelsOffWall,
    }
}

/// Arm angle near `phi0` at which moments about the corner balance for contact distance `s`.
fn hang_angle(p: &Setup, s: f64, phi0: f64) -> Option<f64> {
    let residual = |phi: f64| -> f64 {
        let e = [phi.cos(), phi.sin()];
        let tip = [(p.l_c - s) * e[0], (p.l_c - s) * e[1]];
        let (et, _) = unit_towards(tip, p.anchor);
        let t = p.weight * e[1] / (et[0] * e[0] + et[1] * e[1]);
        // Weight at C = −s e: moment −W C_x = W s e_x; tether at the tip.
        p.weight * s * e[0] + (p.l_c - s) * cross(e, et) * t
    };
    // Search outward from phi0 for the nearest sign change, then bisect.
    let step = 1e-3;
    let r0 = residual(phi0);
    if r0 == 0.0 {
        return Some(phi0);
    }
    for k in 1..=600 {
        for dir in [1.0, -1.0] {
            let a = phi0 + dir * step * f64::from(k - 1);
            let b = phi0 + dir * step * f64::from(k);
            let (ra, rb) = (residual(a), residual(b));
            if ra.is_finite() && rb.is_finite() && ra * rb <= 0.0 {
                let (mut lo, mut hi, mut rlo) = (a, b, ra);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let rm = residual(mid);
                    if rm * rlo <= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                        rlo = rm;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
        }
    }
    None
}

/// Cramer's rule for a 3×3 system; `None` when (nearly) singular.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let scale: f64 = m.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if d.abs() <= 1e-12 * scale.powi(3) {
        return None;
    }
    let mut out = [0.0; 3];
    for (col, slot) in out.iter_mut().enumerate() {
        let mut a = m;
        for row in 0..3 {
            a[row][col] = b[row];
        }
        *slot = det(a) / d;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent balance check: rebuild every force on the rover in world coordinates and
    /// sum forces and moments about an arbitrary point.
    fn assert_balanced(rover: &Rover, params: &LedgeParams, s: &LedgeSample) {
        let w = rover.weight();
        let c = s.wheel_axis_m;
        let d = c[0].hypot(c[1]);
        let e = [-c[0] / d, -c[1] / d];
        let tip = [
            c[0] + rover.caster_length * e[0],
            c[1] + rover.caster_length * e[1],
        ];
        let a = [-params.anchor_distance_m, params.anchor_height_m];
        let len = (a[0] - tip[0]).hypot(a[1] - tip[1]);
        let t = [
            s.tension_n * (a[0] - tip[0]) / len,
            s.tension_n * (a[1] - tip[1]) / len,
        ];
        let fk = [s.corner_force_n * e[1], -s.corner_force_n * e[0]];
        let mu = match params.wheel_drive {
            WheelDrive::Rolling => 0.0,
            WheelDrive::Driven => rover.wheel_friction,
        };
        let wall = [s.wall_normal_n, mu * s.wall_normal_n];
        let contact = [0.0, c[1]];
        let o = [0.37, -1.3]; // arbitrary moment centre
        let forces = [(c, [0.0, -w]), (tip, t), ([0.0, 0.0], fk), (contact, wall)];
        let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
        for (at, f) in forces {
            fx += f[0];
            fy += f[1];
            mz += (at[0] - o[0]) * f[1] - (at[1] - o[1]) * f[0];
        }
        let tol = 1e-7 * (w + s.tension_n);
        assert!(
            fx.abs() < tol && fy.abs() < tol && mz.abs() < tol,
            "{fx} {fy} {mz}"
        );
        assert!(s.corner_force_n >= -tol && s.wall_normal_n >= -tol);
    }

    #[test]
    fn every_sample_is_in_static_equilibrium() {
        let rover = Rover::axel1_ledge();
        for drive in [WheelDrive::Rolling, WheelDrive::Driven] {
            for h in [0.0, 0.3, 1.0, 2.5] {
                let params = LedgeParams {
                    wheel_drive: drive,
                    ..LedgeParams::with_anchor_height(h)
                };
                let prof = ledge_climb(&rover, &params).unwrap();
                assert!(prof.samples.len() > 10);
                for s in &prof.samples {
                    assert_balanced(&rover, &params, s);
                }
            }
        }
    }

    #[test]
    fn peak_at_lift_off_is_weight_over_sine_of_tether_elevation() {
        let rover = Rover::axel1_ledge();
        let params = LedgeParams::with_anchor_height(0.5);
        let prof = ledge_climb(&rover, &params).unwrap();
        assert_eq!(prof.end, LedgeEnd::CasterLiftsOff);
        let last = *prof.samples.last().unwrap();
        assert!(last.corner_force_n.abs() < 1e-6 * rover.weight());
        // With F_k = 0 only T, N_w (horizontal) and W act: T sin(elevation) = W.
        let c = last.wheel_axis_m;
        let d = c[0].hypot(c[1]);
        let tip = [
            c[0] - rover.caster_length * c[0] / d,
            c[1] - rover.caster_length * c[1] / d,
        ];
        let elevation = (0.5 - tip[1]).atan2(tip[0] + 3.0);
        assert!((last.tension_n * elevation.sin() - rover.weight()).abs() < 1e-6 * rover.weight());
        assert_eq!(prof.peak, last);
    }

    #[test]
    fn fig_5_6_peak_tension_falls_as_the_anchor_rises() {
        let rover = Rover::axel1_ledge();
        let mut last = f64::INFINITY;
        for h in [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0] {
            let peak = ledge_climb(&rover, &LedgeParams::with_anchor_height(h))
                .unwrap()
                .peak
                .tension_n;
            assert!(peak < last, "h = {h}: {peak} !< {last}");
            last = peak;
        }
    }

    #[test]
    fn fig_5_5_shape_starts_near_twice_the_weight_and_peaks_higher() {
        // §5.2: early tension "hovers at around twice the weight", then "peaks rapidly ...
        // reaching up to five times the rover's weight" for a low anchor.
        let rover = Rover::axel1_ledge();
        let w = rover.weight();
        let prof = ledge_climb(&rover, &LedgeParams::with_anchor_height(0.5)).unwrap();
        let start = prof.samples[0].tension_n / w;
        assert!((1.5..=2.5).contains(&start), "{start}");
        let peak = prof.peak.tension_n / w;
        assert!((3.0..=8.0).contains(&peak), "{peak}");
        // Reeling in: free tether shortens monotonically.
        for pair in prof.samples.windows(2) {
            assert!(pair[1].free_tether_m < pair[0].free_tether_m);
        }
        // Axel 1's body winch: the caster torque follows the tension (Fig. 5.5b).
        for s in &prof.samples {
            assert!((s.caster_torque_nm - s.tension_n * rover.body_radius).abs() < 1e-9);
        }
    }

    #[test]
    fn driving_the_wheels_lowers_the_tension() {
        let rover = Rover::axel1_ledge();
        let roll = ledge_climb(&rover, &LedgeParams::with_anchor_height(1.0)).unwrap();
        let driven = ledge_climb(
            &rover,
            &LedgeParams {
                wheel_drive: WheelDrive::Driven,
                ..LedgeParams::with_anchor_height(1.0)
            },
        )
        .unwrap();
        assert!(driven.samples[0].tension_n < roll.samples[0].tension_n);
    }

    #[test]
    fn close_low_anchor_separates_the_wheels() {
        let rover = Rover::axel1_ledge();
        let params = LedgeParams {
            anchor_distance_m: 0.5,
            ..LedgeParams::with_anchor_height(0.0)
        };
        let prof = ledge_climb(&rover, &params).unwrap();
        let off: Vec<_> = prof
            .samples
            .iter()
            .filter(|s| s.phase == LedgePhase::WheelsOffWall)
            .collect();
        assert!(!off.is_empty(), "end {:?}", prof.end);
        for s in off {
            // Hanging: wheels clear of the wall, forces still balance.
            assert!(s.wheel_axis_m[0] >= rover.wheel_radius - 1e-9);
            assert_balanced(&rover, &params, s);
        }
    }

    #[test]
    fn swinging_back_onto_the_wall_resumes_phase_one() {
        let rover = Rover::axel1_ledge();
        let params = LedgeParams {
            anchor_distance_m: 1.0,
            ..LedgeParams::with_anchor_height(0.0)
        };
        let prof = ledge_climb(&rover, &params).unwrap();
        let mut phases = vec![];
        for s in &prof.samples {
            if phases.last() != Some(&s.phase) {
                phases.push(s.phase);
            }
            assert_balanced(&rover, &params, s);
        }
        assert_eq!(
            phases,
            [
                LedgePhase::WheelsOnWall,
                LedgePhase::WheelsOffWall,
                LedgePhase::WheelsOnWall
            ]
        );
        // The wheel axis never enters the wall and the wheels climb throughout.
        for pair in prof.samples.windows(2) {
            assert!(pair[1].wheel_axis_m[0] >= rover.wheel_radius - 1e-9);
            assert!(pair[1].wheel_axis_m[1] >= pair[0].wheel_axis_m[1] - 1e-9);
        }
    }

    #[test]
    fn bad_params_are_errors() {
        let rover = Rover::axel1_ledge();
        let mut p = LedgeParams::with_anchor_height(f64::NAN);
        assert!(ledge_climb(&rover, &p).is_err());
        p = LedgeParams::with_anchor_height(1.0);
        p.anchor_distance_m = -1.0;
        assert!(ledge_climb(&rover, &p).is_err());
        p = LedgeParams::with_anchor_height(1.0);
        p.samples = 1;
        assert!(ledge_climb(&rover, &p).is_err());
    }
}
