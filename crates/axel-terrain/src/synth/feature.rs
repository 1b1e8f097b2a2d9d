//! Features laid on the slope (craters and boulders): a radial shape stamped in the local
//! slope plane, how many a population may hold, where centres are drawn, which bands of
//! rows each touches.
//!
//! Entry points: [`Feature`], [`feature_count`], [`drawing_area`], [`bin_by_band`].
//! May touch: the accumulator rows it is given.

use super::{BAND_ROWS, Layout, invalid};
use crate::error::Result;

/// A feature laid on the slope: centre, radius in the slope plane, shape heights, and the
/// cosine of the local slope that maps the slope plane to the DEM frame.
#[derive(Debug, Clone, Copy)]
pub(super) struct Feature {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) radius: f64,
    /// Heights of the shape: craters (depth, rim height); boulders (height, unused).
    pub(super) a: f64,
    pub(super) b: f64,
    /// Craters: floor radius over rim radius.
    pub(super) e: f64,
    /// Footprint radius in units of `radius`.
    pub(super) reach: f64,
    pub(super) cos_slope: f64,
}

impl Feature {
    /// Rows the footprint touches, clipped to the grid.
    pub(super) fn rows(&self, layout: &Layout) -> Option<(usize, usize)> {
        let half = self.reach * self.radius * self.cos_slope;
        let lo = ((self.y - half) / layout.cell).ceil().max(0.0);
        let hi = ((self.y + half) / layout.cell).floor();
        (hi >= lo && lo < layout.height as f64).then(|| {
            (
                lo as usize,
                (hi as usize).min(layout.height.saturating_sub(1)),
            )
        })
    }

    /// Adds the feature to rows r0..r0 + rows of `acc` (row-major, layout.width wide). The
    /// shape gives the height normal to the slope at squared normalised radius ρ².
    pub(super) fn stamp(
        &self,
        layout: &Layout,
        r0: usize,
        rows: usize,
        acc: &mut [f64],
        shape: impl Fn(&Self, f64) -> f64,
    ) {
        let w = layout.width;
        let reach = self.reach * self.radius;
        let c_lo = ((self.x - reach) / layout.cell).ceil().max(0.0);
        let c_hi = ((self.x + reach) / layout.cell).floor();
        if c_hi < c_lo || c_lo >= w as f64 {
            return;
        }
        let (c_lo, c_hi) = (c_lo as usize, (c_hi as usize).min(w - 1));
        let Some((f_lo, f_hi)) = self.rows(layout) else {
            return;
        };
        let (lo, hi) = (f_lo.max(r0), f_hi.min(r0 + rows - 1));
        let inv_r2 = 1.0 / (self.radius * self.radius);
        let inv_cos = 1.0 / self.cos_slope;
        for r in lo..=hi {
            let v = (layout.y(r) - self.y) * inv_cos;
            let v2 = v * v;
            let row = &mut acc[(r - r0) * w..(r - r0 + 1) * w];
            for (c, z) in row.iter_mut().enumerate().take(c_hi + 1).skip(c_lo) {
                let u = layout.x(c) - self.x;
                let rho2 = (u * u + v2) * inv_r2;
                if rho2 < self.reach * self.reach {
                    *z += shape(self, rho2) * inv_cos;
                }
            }
        }
    }
}

/// Most features accepted per grid point (guards against absurd parameter choices).
pub(super) const MAX_FEATURES_PER_POINT: f64 = 4.0;

/// Number of features expected on the strip and its margin, checked against the cap.
pub(super) fn feature_count(
    name: &'static str,
    value: f64,
    expected: f64,
    layout: &Layout,
) -> Result<usize> {
    let cap = MAX_FEATURES_PER_POINT * (layout.width * layout.height) as f64 + 1e4;
    if !expected.is_finite() || expected > cap {
        return Err(invalid(
            name,
            value,
            "gives more features than 4 per grid point",
        ));
    }
    Ok(expected.round() as usize)
}

/// Area over which feature centres are drawn: the strip and a margin all round, so that
/// features straddling the edges are as frequent as inside.
pub(super) fn drawing_area(layout: &Layout, margin: f64) -> (f64, f64, f64) {
    let (w, l) = layout.extent();
    (margin, w + 2.0 * margin, l + 2.0 * margin)
}

/// For each band of rows, the indices of the features whose footprint touches it, in
/// increasing order.
pub(super) fn bin_by_band(features: &[Feature], layout: &Layout, bands: usize) -> Vec<Vec<usize>> {
    let mut bins = vec![Vec::new(); bands];
    for (k, f) in features.iter().enumerate() {
        if let Some((lo, hi)) = f.rows(layout) {
            for bin in &mut bins[lo / BAND_ROWS..=hi / BAND_ROWS] {
                bin.push(k);
            }
        }
    }
    bins
}
