//! Boulders: half-ellipsoids with the Golombek–Rapp size–frequency distribution.
//!
//! Entry points: [`boulders`] (the population), [`boulder_shape`]. May touch: nothing.

use rayon::prelude::*;

use super::feature::{Feature, drawing_area, feature_count};
use super::profile::Profile;
use super::random::{stream, uniform};
use super::{Layout, WallParams, invalid, non_negative, positive};
use crate::error::Result;

/// Boulder: half-ellipsoid of height h, h·√(1 − ρ²).
pub(super) fn boulder_shape(f: &Feature, rho2: f64) -> f64 {
    f.a * (1.0 - rho2).max(0.0).sqrt()
}

/// Golombek–Rapp number density of rocks of diameter D per m² per m:
/// n(D) = −dF/dD · 4/(πD²) = (4kq/π) e^(−qD)/D².
pub(super) fn golombek_rapp_density(k: f64, q: f64, d: f64) -> f64 {
    4.0 * k * q / std::f64::consts::PI * (-q * d).exp() / (d * d)
}

/// Number of rocks per m² with D in [`d_min`, `d_max`]: Simpson's rule on ln D.
pub(super) fn golombek_rapp_count(k: f64, q: f64, d_min: f64, d_max: f64) -> f64 {
    pub(super) const STEPS: usize = 2048;
    let (a, b) = (d_min.ln(), d_max.ln());
    let h = (b - a) / STEPS as f64;
    let f = |t: f64| {
        let d = t.exp();
        golombek_rapp_density(k, q, d) * d
    };
    let inner: f64 = (1..STEPS)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// The boulder population: Golombek–Rapp, truncated to [`D_min`, `D_max`].
pub(super) fn boulders(p: &WallParams, layout: &Layout, profile: &Profile) -> Result<Vec<Feature>> {
    let k = non_negative("rock_cover", p.rock_cover)?;
    if k >= 1.0 {
        return Err(invalid("rock_cover", k, "must be a fraction below 1"));
    }
    let d_min = positive("boulder_min_diameter_m", p.boulder_min_diameter_m)?;
    let d_max = positive("boulder_max_diameter_m", p.boulder_max_diameter_m)?;
    if d_max <= d_min {
        return Err(invalid(
            "boulder_max_diameter_m",
            d_max,
            "must exceed boulder_min_diameter_m",
        ));
    }
    let height_ratio = non_negative("boulder_height_ratio", p.boulder_height_ratio)?;
    if k == 0.0 {
        return Ok(Vec::new());
    }
    let q = 1.79 + 0.152 / k;
    let (margin, aw, al) = drawing_area(layout, d_max);
    let n = feature_count(
        "rock_cover",
        k,
        aw * al * golombek_rapp_count(k, q, d_min, d_max),
        layout,
    )?;
    let seed = p.seed;
    // Rejection sampling: proposal ∝ e^(−qD) on [D_min, D_max] (inverse CDF), accepted
    // with probability (D_min/D)², which leaves ∝ e^(−qD)/D². Acceptance ≥ (D_min/D_max)².
    let tail = 1.0 - (-q * (d_max - d_min)).exp();
    Ok((0..n as u64)
        .into_par_iter()
        .map(|i| {
            let u = |j| uniform(seed, stream::BOULDER, i, j);
            let mut diameter = d_min;
            for attempt in 0..10_000u64 {
                let j = 3 + 2 * attempt;
                let d = d_min - (1.0 - u(j) * tail).ln() / q;
                diameter = d;
                if u(j + 1) * d * d < d_min * d_min {
                    break;
                }
            }
            let y = u(1) * al - margin;
            Feature {
                x: u(0) * aw - margin,
                y,
                radius: diameter / 2.0,
                a: height_ratio * diameter,
                b: 0.0,
                e: 0.0,
                reach: 1.0,
                cos_slope: profile.dzdy(y).atan().cos(),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boulder sampler follows Golombek–Rapp: the cumulative fraction of area covered by
    /// rocks of diameter ≥ D is k·exp(−q D), q = 1.79 + 0.152/k.
    #[test]
    fn boulder_cover_follows_golombek_rapp() {
        let p = WallParams {
            width_m: 2_000.0,
            length_m: 2_000.0,
            rock_cover: 0.15,
            ..WallParams::default()
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let rocks: Vec<f64> = boulders(&p, &layout, &profile)
            .unwrap()
            .iter()
            .filter(|b| (0.0..2_000.0).contains(&b.x) && (0.0..2_000.0).contains(&b.y))
            .map(|b| 2.0 * b.radius)
            .collect();
        let q = 1.79 + 0.152 / p.rock_cover;
        let cover = |d: f64| {
            rocks
                .iter()
                .filter(|&&x| x >= d)
                .map(|x| std::f64::consts::PI * x * x / 4.0)
                .sum::<f64>()
                / 4e6
        };
        for (d, tol) in [(1.0, 0.05), (1.5, 0.08), (2.0, 0.12)] {
            let law = p.rock_cover * ((-q * d).exp() - (-q * p.boulder_max_diameter_m).exp());
            let got = cover(d);
            assert!((got / law - 1.0).abs() < tol, "D {d}: {got} vs {law}");
        }
        let q_fit = (cover(1.0) / cover(2.0)).ln();
        assert!((q_fit - q).abs() < 0.2, "q {q_fit} vs {q}");
        assert!(rocks.iter().all(|&d| (1.0..=10.0).contains(&d)));
    }
}
