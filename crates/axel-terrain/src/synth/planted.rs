//! The generator's ground truth: where it planted each crater and boulder, how large, and the
//! relief each adds, for tests and tools that check a detector against what was planted.
//!
//! Entry points: [`planted_features`] (every crater and boulder of a [`WallParams`], in the
//! order the renderer stamps them: craters, then boulders), [`PlantedFeature`] and its
//! [`PlantedFeature::relief_m`]. The population is drawn exactly as [`super::synthetic_wall`]
//! draws it (the same functions), without rendering the grid.
//!
//! May touch: nothing outside the generator.

use serde::{Deserialize, Serialize};

use super::boulders::{boulder_shape, boulders};
use super::craters::{crater_shape, craters};
use super::feature::Feature;
use super::profile::Profile;
use super::{Layout, WallParams};
use crate::error::Result;

/// What kind of feature was planted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureKind {
    /// An impact crater: flat floor, straight wall, raised rim, ejecta (a negative obstacle).
    Crater,
    /// A boulder: a half-ellipsoid standing on the slope (a positive obstacle).
    Boulder,
}

/// One planted crater or boulder. Sizes are measured in the local slope plane (a circle on the
/// slope, heights normal to it), as the generator lays them; positions in the DEM frame (the
/// strip's metres, x across, y down the slope, cell (0, 0) at the origin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantedFeature {
    /// Crater or boulder.
    pub kind: FeatureKind,
    /// Centre [x, y], m (DEM frame; it may lie outside the strip: features straddle its edges).
    pub centre_m: [f64; 2],
    /// Diameter in the slope plane, m: the rim's for a crater, the base's for a boulder.
    pub diameter_m: f64,
    /// Normal to the slope, m: a crater's depth below the surrounding plane, a boulder's height.
    pub height_m: f64,
    /// Normal to the slope, m: a crater's rim height above the surrounding plane (0 for a
    /// boulder).
    pub rim_height_m: f64,
    /// Diameter of a crater's flat floor in the slope plane, m (0 for a boulder).
    pub floor_diameter_m: f64,
    /// Radius in the slope plane beyond which the feature adds nothing, m: twice the rim radius
    /// for a crater (its ejecta), the base radius for a boulder.
    pub footprint_radius_m: f64,
    /// Slope of the macroscopic profile at the centre, atan(dz₀/dy), rad (negative down the
    /// wall, as [`crate::TerrainModel::slope_rad`]): the slope plane's tilt. A DEM point (x, y)
    /// lies at (x − x_c, (y − y_c) / cos α) in the slope plane.
    pub slope_rad: f64,
}

impl PlantedFeature {
    /// The relief the feature adds at the map point (x, y), m, normal to the slope (positive
    /// up): 0 outside its footprint. The DEM's height there gains this divided by cos α (the
    /// generator stamps it vertically).
    pub fn relief_m(&self, x_m: f64, y_m: f64) -> f64 {
        let f = self.as_feature();
        let u = x_m - f.x;
        let v = (y_m - f.y) / f.cos_slope;
        let rho2 = (u * u + v * v) / (f.radius * f.radius);
        if rho2 >= f.reach * f.reach {
            return 0.0;
        }
        match self.kind {
            FeatureKind::Crater => crater_shape(&f, rho2),
            FeatureKind::Boulder => boulder_shape(&f, rho2),
        }
    }

    fn as_feature(&self) -> Feature {
        let radius = self.diameter_m / 2.0;
        let (a, b, e, reach) = match self.kind {
            FeatureKind::Crater => (
                self.height_m,
                self.rim_height_m,
                self.floor_diameter_m / self.diameter_m,
                self.footprint_radius_m / radius,
            ),
            FeatureKind::Boulder => (self.height_m, 0.0, 0.0, self.footprint_radius_m / radius),
        };
        Feature {
            x: self.centre_m[0],
            y: self.centre_m[1],
            radius,
            a,
            b,
            e,
            reach,
            cos_slope: self.slope_rad.cos(),
        }
    }

    fn from_feature(kind: FeatureKind, f: &Feature, slope_rad: f64) -> Self {
        let crater = kind == FeatureKind::Crater;
        Self {
            kind,
            centre_m: [f.x, f.y],
            diameter_m: 2.0 * f.radius,
            height_m: f.a,
            rim_height_m: if crater { f.b } else { 0.0 },
            floor_diameter_m: if crater { 2.0 * f.radius * f.e } else { 0.0 },
            footprint_radius_m: f.reach * f.radius,
            slope_rad,
        }
    }
}

/// Every crater and boulder [`super::synthetic_wall`] plants for `params` (the same draws,
/// without rendering), craters first, each in the order it is stamped. Errs as the generator
/// does on bad parameters.
pub fn planted_features(params: &WallParams) -> Result<Vec<PlantedFeature>> {
    let layout = Layout::new(params)?;
    let profile = Profile::new(params)?;
    let slope = |f: &Feature| profile.dzdy(f.y).atan();
    let craters = craters(params, &layout, &profile)?;
    let boulders = boulders(params, &layout, &profile)?;
    Ok(craters
        .iter()
        .map(|f| PlantedFeature::from_feature(FeatureKind::Crater, f, slope(f)))
        .chain(
            boulders
                .iter()
                .map(|f| PlantedFeature::from_feature(FeatureKind::Boulder, f, slope(f))),
        )
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Progress;
    use crate::synth::test_support::busy;
    use crate::synth::{render, roughness::Roughness, synthetic_wall};

    /// The planted list is the population the wall is rendered from: the strip without
    /// roughness minus its profile is, at every cell, the sum of the listed reliefs over
    /// cos α (to f32 rounding of the heights).
    #[test]
    fn the_planted_reliefs_sum_to_the_rendered_wall() {
        let p = WallParams {
            roughness_m: 0.0,
            ..busy(5)
        };
        let planted = planted_features(&p).unwrap();
        assert!(planted.iter().any(|f| f.kind == FeatureKind::Crater));
        assert!(planted.iter().any(|f| f.kind == FeatureKind::Boulder));
        let layout = Layout::new(&p).unwrap();
        let profile = Profile::new(&p).unwrap();
        let flat = render(
            &layout,
            &profile,
            &Roughness::new(&p, &layout).unwrap(),
            &[],
            &[],
            &Progress::none(),
        )
        .unwrap();
        let dem = synthetic_wall(&p).unwrap();
        let (w, h) = (dem.width(), dem.height());
        let mut want = vec![0.0f64; w * h];
        for f in &planted {
            // The footprint's box on the grid (cells 1 m, origin 0).
            let reach_y = f.footprint_radius_m * f.slope_rad.cos();
            let cols = (f.centre_m[0] - f.footprint_radius_m).floor().max(0.0) as usize
                ..=((f.centre_m[0] + f.footprint_radius_m).ceil().max(0.0) as usize).min(w - 1);
            let rows = (f.centre_m[1] - reach_y).floor().max(0.0) as usize
                ..=((f.centre_m[1] + reach_y).ceil().max(0.0) as usize).min(h - 1);
            for r in rows {
                for c in cols.clone() {
                    want[r * w + c] += f.relief_m(c as f64, r as f64) / f.slope_rad.cos();
                }
            }
        }
        let mut worst = 0.0f64;
        for r in 0..h {
            for c in 0..w {
                let got = dem.get(c, r).unwrap() - flat.get(c, r).unwrap();
                worst = worst.max((got - want[r * w + c]).abs());
            }
        }
        // Heights to about 100 m stored in f32: 2 × 2⁻²⁴ × 128 m ≈ 1.5e-5 m per difference.
        assert!(worst < 5e-5, "worst {worst} m");
    }
}
