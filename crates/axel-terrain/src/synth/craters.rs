//! Small impact craters: bowls with a flat floor, straight walls, raised rims and ejecta,
//! with a power-law size–frequency distribution.
//!
//! Entry points: [`craters`] (the population), [`crater_shape`]. May touch: nothing.

use rayon::prelude::*;

use super::feature::{Feature, drawing_area, feature_count};
use super::profile::Profile;
use super::random::{stream, uniform};
use super::{Layout, WallParams, invalid, non_negative, positive};
use crate::error::Result;

/// Crater: flat floor −d out to ρ_f, straight wall up to the rim hᵣ at ρ = 1, ejecta
/// hᵣ(ρ⁻³ − ⅛)/(⅞) out to ρ = 2 (thickness ∝ r⁻³: McGetchin et al. 1973; continuous
/// ejecta about one radius beyond the rim).
#[allow(clippy::doc_markdown, reason = "an author's name, not code")]
pub(super) fn crater_shape(f: &Feature, rho2: f64) -> f64 {
    let (d, h) = (f.a, f.b);
    if rho2 < 1.0 {
        let rho = rho2.sqrt();
        if rho <= f.e {
            -d
        } else {
            -d + (d + h) * (rho - f.e) / (1.0 - f.e)
        }
    } else {
        let inv = 1.0 / (rho2 * rho2.sqrt());
        h * (inv - 0.125) / 0.875
    }
}

/// The crater population: N(≥D) = K·D^−b per m², truncated to [`D_min`, `D_max`].
pub(super) fn craters(p: &WallParams, layout: &Layout, profile: &Profile) -> Result<Vec<Feature>> {
    let k = non_negative("crater_density", p.crater_density)?;
    let b = positive("crater_exponent", p.crater_exponent)?;
    let d_min = positive("crater_min_diameter_m", p.crater_min_diameter_m)?;
    if d_min < layout.cell {
        return Err(invalid(
            "crater_min_diameter_m",
            d_min,
            "must be at least one cell: the grid cannot show smaller craters",
        ));
    }
    let d_max = positive("crater_max_diameter_m", p.crater_max_diameter_m)?;
    if d_max <= d_min {
        return Err(invalid(
            "crater_max_diameter_m",
            d_max,
            "must exceed crater_min_diameter_m",
        ));
    }
    let kappa_lo = positive("crater_depth_ratio_min", p.crater_depth_ratio_min)?;
    let kappa_hi = positive("crater_depth_ratio_max", p.crater_depth_ratio_max)?;
    if kappa_hi < kappa_lo || kappa_hi > 1.0 {
        return Err(invalid(
            "crater_depth_ratio_max",
            kappa_hi,
            "must lie in [crater_depth_ratio_min, 1]",
        ));
    }
    let rim_ratio = non_negative("crater_rim_ratio", p.crater_rim_ratio)?;
    let floor_max = non_negative("crater_floor_ratio_max", p.crater_floor_ratio_max)?;
    if floor_max >= 1.0 {
        return Err(invalid(
            "crater_floor_ratio_max",
            floor_max,
            "must be below 1: a crater needs a wall",
        ));
    }
    let (margin, aw, al) = drawing_area(layout, d_max);
    let (lo, hi) = (d_min.powf(-b), d_max.powf(-b));
    let n = feature_count("crater_density", k, aw * al * k * (lo - hi), layout)?;
    let seed = p.seed;
    Ok((0..n as u64)
        .into_par_iter()
        .map(|i| {
            let u = |j| uniform(seed, stream::CRATER, i, j);
            let x = u(0) * aw - margin;
            let y = u(1) * al - margin;
            // Inverse CDF of the truncated power law.
            let diameter = (lo - u(2) * (lo - hi)).powf(-1.0 / b);
            let depth = (kappa_lo + u(3) * (kappa_hi - kappa_lo)) * diameter;
            Feature {
                x,
                y,
                radius: diameter / 2.0,
                a: depth,
                b: rim_ratio * depth,
                e: floor_max * u(4),
                reach: 2.0,
                cos_slope: profile.dzdy(y).atan().cos(),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Progress;
    use crate::synth::render;
    use crate::synth::roughness::Roughness;
    use crate::synth::test_support::small;

    /// The crater sampler follows N(≥D) = K·D^−b: the exponent fitted to the cumulative
    /// counts is b, and the density inside the strip is K·D^−b at the smallest D.
    #[test]
    fn crater_counts_follow_the_power_law() {
        let p = WallParams {
            width_m: 1_000.0,
            length_m: 1_000.0,
            crater_density: 10f64.powf(-1.1),
            crater_max_diameter_m: 200.0,
            ..WallParams::default()
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let all = craters(&p, &layout, &profile).unwrap();
        let inside: Vec<f64> = all
            .iter()
            .filter(|c| (0.0..1_000.0).contains(&c.x) && (0.0..1_000.0).contains(&c.y))
            .map(|c| 2.0 * c.radius)
            .collect();
        let expected = 1e6 * p.crater_density * 2f64.powf(-2.0);
        let n = inside.len() as f64;
        assert!(
            (n - expected).abs() < 4.0 * expected.sqrt(),
            "{n} vs {expected}"
        );
        // Least-squares slope of ln N(≥D) against ln D over D = 2 … 16 m.
        let pts: Vec<(f64, f64)> = (0..7)
            .map(|i| {
                let d = 2.0 * 2f64.powf(f64::from(i) / 2.0);
                let count = inside.iter().filter(|&&x| x >= d).count() as f64;
                (d.ln(), count.ln())
            })
            .collect();
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / 7.0;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / 7.0;
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!(
            (slope + p.crater_exponent).abs() < 0.06,
            "fitted exponent {slope}"
        );
        for c in &all {
            let ratio = c.a / (2.0 * c.radius);
            assert!((0.1..=0.2).contains(&ratio), "{ratio}");
            assert!((c.b - 0.18 * c.a).abs() < 1e-12);
            assert!((0.0..0.6).contains(&c.e));
        }
    }
    /// A crater on the 30° wall is laid in the slope plane: its depth normal to the slope is
    /// d, and its footprint in the DEM frame is shortened down the slope by cos 30°.
    #[test]
    fn crater_on_the_wall_is_laid_in_the_slope_frame() {
        let p = WallParams {
            roughness_m: 0.0,
            ..small(1)
        };
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let roughness = Roughness::new(&p, &layout).unwrap();
        let (xc, yc, radius, depth) = (100.0, 150.0, 30.0, 9.0);
        let cos = p.wall_slope_rad.cos();
        let crater = Feature {
            x: xc,
            y: yc,
            radius,
            a: depth,
            b: 0.18 * depth,
            e: 0.3,
            reach: 2.0,
            cos_slope: profile.dzdy(yc).atan().cos(),
        };
        assert!((crater.cos_slope - cos).abs() < 1e-12);
        let dem = render(
            &layout,
            &profile,
            &roughness,
            &[crater],
            &[],
            &Progress::none(),
        )
        .unwrap();
        let rel = |c: usize, r: usize| dem.get(c, r).unwrap() - profile.z(layout.y(r));
        // Normal depth at the centre: d (vertical d / cos α).
        assert!(
            (rel(100, 150) * cos + depth).abs() < 1e-3,
            "{}",
            rel(100, 150)
        );
        // Untouched beyond the ejecta (ρ > 2).
        assert!(rel(100 + 61, 150).abs() < 1e-3);
        assert!(rel(100, 150 + 53).abs() < 1e-3);
        // Below-ground extent across (x) and down (y) the slope.
        let across = (0..200).filter(|&c| rel(c, 150) < -1e-3).count() as f64;
        let down = (0..300).filter(|&r| rel(100, r) < -1e-3).count() as f64;
        assert!((down / across - cos).abs() < 0.05, "{down} / {across}");
    }
}
