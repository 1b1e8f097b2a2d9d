//! Strips of a DEM along any direction: a grid whose rows run from one map point to
//! another, resampled bilinearly, georeferenced as a rotated grid.
//!
//! Entry points: [`strip`] and [`Dem::sample_bilinear`].
//!
//! Frames: the strip's rows run along `to − from` in the map (row 0 through `from`, the
//! anchor's side), its columns across with the handedness of a north-up raster (rows
//! running south have x pointing east). Its map frame is an [`AffineFrame`] with map
//! origin (0, 0), so the DEM frame is the map rotated ([`AffineFrame::along`]); a `GeoTIFF`
//! of it carries a `ModelTransformation`.
//!
//! May touch: the source [`Dem`] (read only).

use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::georef::{Aeqd, AffineFrame, MapFrame};

impl Dem {
    /// Bilinear height at the DEM-frame point `p_in_dem`; `None` outside the grid's cell
    /// centres or when one of the four neighbours is no-data.
    pub fn sample_bilinear(&self, p_in_dem: [f64; 2]) -> Option<f64> {
        let [fc, fr] = self.cell_of(p_in_dem);
        let (w, h) = (self.width() as f64, self.height() as f64);
        // A hair of slack so that a point on the last centre line is inside.
        let eps = 1e-9;
        if !(fc >= -eps && fr >= -eps && fc <= w - 1.0 + eps && fr <= h - 1.0 + eps) {
            return None;
        }
        let (fc, fr) = (fc.clamp(0.0, w - 1.0), fr.clamp(0.0, h - 1.0));
        let (c0, r0) = (fc.floor() as usize, fr.floor() as usize);
        let (c1, r1) = (
            (c0 + 1).min(self.width() - 1),
            (r0 + 1).min(self.height() - 1),
        );
        let (tx, ty) = (fc - c0 as f64, fr - r0 as f64);
        let v00 = self.get(c0, r0)?;
        let v10 = self.get(c1, r0)?;
        let v01 = self.get(c0, r1)?;
        let v11 = self.get(c1, r1)?;
        let top = v00 + tx * (v10 - v00);
        let bot = v01 + tx * (v11 - v01);
        Some(top + ty * (bot - top))
    }
}

/// The map box [E_min, N_min, E_max, N_max] a strip from `from_map` to `to_map`, `width_m`
/// wide, needs from its source, grown by `margin_m` (a cell or two, for the bilinear
/// neighbours): the window to read from a large mosaic.
pub fn strip_window(from_map: [f64; 2], to_map: [f64; 2], width_m: f64, margin_m: f64) -> [f64; 4] {
    let d = [to_map[0] - from_map[0], to_map[1] - from_map[1]];
    let n = d[0].hypot(d[1]).max(f64::MIN_POSITIVE);
    let half = width_m / 2.0 + margin_m;
    let across = [-d[1] / n * half, d[0] / n * half];
    let (mut e0, mut n0, mut e1, mut n1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in [from_map, to_map] {
        for s in [-1.0, 1.0] {
            let q = [p[0] + s * across[0], p[1] + s * across[1]];
            e0 = e0.min(q[0]);
            n0 = n0.min(q[1]);
            e1 = e1.max(q[0]);
            n1 = n1.max(q[1]);
        }
    }
    [e0 - margin_m, n0 - margin_m, e1 + margin_m, n1 + margin_m]
}

/// The strip of `dem` whose rows run from the map point `from_map` to `to_map` (E, N in the
/// DEM's CRS), `width_m` wide across, with square cells of `cell_m` (default: the source's
/// smaller cell); heights resampled bilinearly, no-data outside the source or next to its
/// holes. Row 0 lies on `from_map`; the last row is the last whole cell before `to_map`.
///
/// A grid resampled from a geographic one ([`MapFrame::Geographic`]) takes `from_map` and
/// `to_map` as (longitude, latitude) degrees: they are projected onto its azimuthal
/// equidistant plane and the strip is cut in that plane's metres (its map frame then
/// places it in that plane, and its CRS is named after the projection).
pub fn strip(
    dem: &Dem,
    from_map: [f64; 2],
    to_map: [f64; 2],
    width_m: f64,
    cell_m: Option<f64>,
) -> Result<Dem> {
    // The plane the strip is cut in, and the source's DEM frame from it: the file's map
    // for a projected grid; the azimuthal equidistant plane (DEM frame = (E, -N)) for a
    // resampled geographic one.
    let (from_plane, to_plane, src_frame, crs_name) = match dem.map_frame() {
        MapFrame::Affine(f) => (from_map, to_map, *f, dem.crs_name().map(str::to_owned)),
        MapFrame::Geographic(p) => {
            for (name, q) in [("from_deg", from_map), ("to_deg", to_map)] {
                if !(q.iter().all(|v| v.is_finite()) && q[1].abs() <= 90.0) {
                    return Err(TerrainError::InvalidParameter {
                        name,
                        value: q[1],
                        reason: "a geographic strip's end is longitude, latitude in degrees \
                                 (latitude within +-90)",
                    });
                }
            }
            let fwd = |q: [f64; 2]| {
                let (e, n) = p.forward(q[1].to_radians(), q[0].to_radians());
                [e, n]
            };
            (
                fwd(from_map),
                fwd(to_map),
                AffineFrame::NORTH_UP,
                Some(aeqd_name(p)),
            )
        }
    };
    let cell = cell_m.unwrap_or(dem.cell_x_m().min(dem.cell_y_m()));
    if !(cell.is_finite() && cell > 0.0) {
        return Err(TerrainError::InvalidParameter {
            name: "cell_m",
            value: cell,
            reason: "must be finite and > 0",
        });
    }
    if !(width_m.is_finite() && width_m >= cell) {
        return Err(TerrainError::InvalidParameter {
            name: "width_m",
            value: width_m,
            reason: "must be finite and at least one cell",
        });
    }
    let down = [to_plane[0] - from_plane[0], to_plane[1] - from_plane[1]];
    let frame = AffineFrame::along([0.0, 0.0], down)?;
    let length = down[0].hypot(down[1]);
    let rows = (length / cell).floor() + 1.0;
    let cols = (width_m / cell).round().max(1.0);
    if rows * cols > Dem::MAX_POINTS as f64 {
        return Err(TerrainError::TooLarge {
            width: cols as usize,
            height: rows as usize,
            max: Dem::MAX_POINTS,
        });
    }
    let (w, h) = (cols as usize, rows as usize);
    let start = frame.to_dem(from_plane);
    let origin = [start[0] - (w - 1) as f64 * cell / 2.0, start[1]];
    let mut heights = Vec::with_capacity(Dem::checked_len(w, h)?);
    let mut holes = Vec::with_capacity(w * h);
    for r in 0..h {
        for c in 0..w {
            let p_out = [origin[0] + c as f64 * cell, origin[1] + r as f64 * cell];
            let p_in_src = src_frame.to_dem(frame.to_map(p_out));
            let v = dem.sample_bilinear(p_in_src);
            heights.push(v.map_or(f32::NAN, |v| v as f32));
            holes.push(v.is_none());
        }
    }
    let plane = match dem.map_frame() {
        MapFrame::Geographic(p) => Some(*p),
        MapFrame::Affine(_) => None,
    };
    Ok(Dem::with_nodata(w, h, cell, cell, heights, Some(holes))?
        .with_origin(origin)
        .with_map_frame(MapFrame::Affine(frame))
        // The strip is in the source's CRS (its map coordinates are the source's), or in
        // the azimuthal equidistant plane a geographic grid was resampled through.
        .with_crs_epsg(dem.crs_epsg())
        .with_crs_name(crs_name)
        .with_local_plane(plane))
}

/// The name of the azimuthal equidistant plane `p` as a CRS: its centre and sphere.
pub fn aeqd_name(p: &Aeqd) -> String {
    format!(
        "azimuthal equidistant, centre lat {:.6} lon {:.6} deg, sphere of radius {} m",
        p.lat0_rad.to_degrees(),
        p.lon0_rad.to_degrees(),
        p.radius_m
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane h = a E + b N is reproduced exactly by bilinear resampling; the strip's
    /// slope along its rows is the plane's gradient along `to − from`.
    #[test]
    fn strip_of_a_plane_has_the_plane_heights_in_map_coordinates() {
        let (a, b) = (0.3, -0.7);
        // North-up source: DEM frame (x, y) = (E, -N); origin at E 1000, N 5000.
        let src = Dem::from_fn(200, 150, 2.0, 2.0, |x, y| {
            a * (1000.0 + x) + b * (5000.0 - y)
        })
        .unwrap()
        .with_origin([1000.0, -5000.0]);
        let from = [1100.0, 4900.0];
        let to = [1300.0, 4800.0]; // east-south-east
        let s = strip(&src, from, to, 40.0, Some(1.0)).unwrap();
        assert_eq!(s.width(), 40);
        assert_eq!(s.height(), (223.606_797_749_979f64).floor() as usize + 1);
        assert_eq!(s.nodata_count(), 0);
        for (c, r) in [(0, 0), (39, 0), (17, 100), (39, 223)] {
            let m = s.dem_to_map([s.x_m(c), s.y_m(r)]).unwrap();
            let want = a * m[0] + b * m[1];
            let got = s.get(c, r).unwrap();
            assert!((got - want).abs() < 1e-3, "({c},{r}) {got} vs {want}");
        }
        // Row 0's centre line passes through `from`.
        let mid = s
            .dem_to_map([f64::midpoint(s.x_m(19), s.x_m(20)), s.y_m(0)])
            .unwrap();
        assert!((mid[0] - from[0]).abs() < 1e-9 && (mid[1] - from[1]).abs() < 1e-9);
        // Outside the source: no-data, never zero.
        let off = strip(&src, [1390.0, 4900.0], [1500.0, 4900.0], 4.0, None).unwrap();
        assert!(off.nodata_count() > 0);
        assert!(strip(&src, from, from, 10.0, None).is_err());
        // The same strip cut from only the window it needs.
        let [e0, n0, e1, n1] = strip_window(from, to, 40.0, 2.0);
        let [c0, r0, w, h] = crate::map_window_cells(&src, [e0, n0, e1, n1]).unwrap();
        let part = src.window(c0, r0, w, h).unwrap();
        assert!(part.len() < src.len() / 2);
        let s2 = strip(&part, from, to, 40.0, Some(1.0)).unwrap();
        assert_eq!(s2.heights(), s.heights());
    }
}
