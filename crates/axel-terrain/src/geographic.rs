//! Geographic (latitude/longitude) grids and their resampling to a local metric grid.
//!
//! Entry points: [`GeoGrid`] (the samples of a degree grid as read: `GeoTIFF` in EPSG:4326
//! or a planetary geographic CRS, PDS3 `SIMPLE CYLINDRICAL`), [`Body`] (what the file says
//! about the body), [`LocalGrid`] (what to resample), [`GeoGrid::to_local_metric`] and its
//! [`ResampleReport`].
//!
//! The local grid is the spherical azimuthal equidistant projection ([`Aeqd`]) centred on
//! the window (the normalised mean of unit vectors over it, so a polar cap is centred on
//! the pole), sampled bilinearly at every output cell centre; a cell whose four source
//! neighbours are not all valid is no-data (holes are never invented). Across a pole of a
//! grid that spans 360° of longitude, the neighbour beyond the last row is the same row
//! half way round. Heights are the file's (above its reference surface), not re-measured
//! from the tangent plane. The body radius is, in order: the caller's, the file's (semi-
//! major axis; for an ellipsoid, the Gaussian mean radius √(MN) at the window's centre),
//! the body's mean radius by name; else [`TerrainError::NoBodyRadius`].
//!
//! May touch: nothing outside this crate's error type.

use std::f64::consts::{PI, TAU};

use rayon::prelude::*;
use serde::Serialize;

use crate::dem::Dem;
use crate::error::{Result, TerrainError};
use crate::georef::{Aeqd, MapFrame, body_radius_m};

/// What a geographic file says about its body.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Body {
    /// The body's name (TARGET_NAME, or found in a `GeogCitation`), if given.
    pub name: Option<String>,
    /// Semi-major axis, metres, if the file gives one.
    pub semi_major_m: Option<f64>,
    /// Semi-minor (polar) axis, metres, if the file gives one (else a sphere).
    pub semi_minor_m: Option<f64>,
    /// The reference radius taken off the file's values, metres, when they were radii (a
    /// PDS3 `OFFSET` of a body's radius, as LOLA's LDEMs have 1737400): the grid's heights
    /// are then heights above the sphere of this radius.
    pub height_datum_m: Option<f64>,
}

impl Body {
    /// An unnamed body of the ellipsoid a CRS gives: the semi-major axis `a`, and the
    /// semi-minor axis `b` or else the inverse flattening `1/f` (`b = a·(1 − f)`; `1/f = 0`
    /// is a sphere); a sphere of radius `a` when neither is given. Axes that are not finite
    /// and positive count as not given.
    #[must_use]
    pub fn of_ellipsoid(
        semi_major_m: Option<f64>,
        semi_minor_m: Option<f64>,
        inverse_flattening: Option<f64>,
    ) -> Self {
        let axis = |v: Option<f64>| v.filter(|v| v.is_finite() && *v > 0.0);
        let a = axis(semi_major_m);
        let b = axis(semi_minor_m).or_else(|| {
            let inv_f = inverse_flattening.filter(|v| v.is_finite())?;
            Some(if inv_f == 0.0 {
                a?
            } else {
                a? * (1.0 - 1.0 / inv_f)
            })
        });
        Self {
            name: None,
            semi_major_m: a,
            semi_minor_m: b.or(a),
            height_datum_m: None,
        }
    }
}

/// A grid of heights on latitude/longitude cells: row 0 northernmost, columns eastward.
#[derive(Debug, Clone, PartialEq)]
pub struct GeoGrid {
    /// The samples (heights and holes by column and row); its cell size and origin are
    /// placeholders (1, 0): this is not a metric grid.
    samples: Dem,
    /// Longitude of cell (0, 0)'s centre, radians.
    lon0_rad: f64,
    /// Latitude of cell (0, 0)'s centre, radians.
    lat0_rad: f64,
    /// Longitude step per column (eastward), radians, > 0.
    dlon_rad: f64,
    /// Latitude step per row (southward), radians, > 0.
    dlat_rad: f64,
    /// The body.
    body: Body,
}

/// The size and placement of a geographic grid, without its samples (what a file's
/// header gives before any data is read).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoGeometry {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Longitude of cell (0, 0)'s centre, radians.
    pub lon0_rad: f64,
    /// Latitude of cell (0, 0)'s centre, radians.
    pub lat0_rad: f64,
    /// Longitude step per column (eastward), radians.
    pub dlon_rad: f64,
    /// Latitude step per row (southward), radians.
    pub dlat_rad: f64,
}

impl GeoGeometry {
    /// Outer cell edges [lon_min, lat_min, lon_max, lat_max], degrees.
    pub fn bounds_deg(&self) -> [f64; 4] {
        let lon_min = self.lon0_rad - self.dlon_rad / 2.0;
        let lat_max = self.lat0_rad + self.dlat_rad / 2.0;
        [
            lon_min.to_degrees(),
            (lat_max - self.height as f64 * self.dlat_rad).to_degrees(),
            (lon_min + self.width as f64 * self.dlon_rad).to_degrees(),
            lat_max.to_degrees(),
        ]
    }

    /// Whether the columns span the whole 360° of longitude.
    pub fn is_global(&self) -> bool {
        (self.width as f64 * self.dlon_rad - TAU).abs() < 1e-9 * TAU
    }

    /// The columns and rows (col0, row0, width, height) holding the window
    /// [lon_min, lat_min, lon_max, lat_max] (degrees) and one cell around it, for reading
    /// only that part of a file; the whole width when the window crosses the grid's
    /// longitude seam or reaches a pole of a global grid.
    pub fn pixel_window(&self, window_deg: [f64; 4]) -> Result<[usize; 4]> {
        let [lon_a, lat_a, lon_b, lat_b] = check_window(window_deg)?;
        let (w, h) = (self.width as f64, self.height as f64);
        let row_of = |lat: f64| (self.lat0_rad - lat.to_radians()) / self.dlat_rad;
        let r0 = (row_of(lat_b).floor() - 1.0).clamp(0.0, h - 1.0) as usize;
        let r1 = (row_of(lat_a).ceil() + 1.0).clamp(0.0, h - 1.0) as usize;
        let [left, ..] = self.bounds_deg();
        let mut lo = lon_a;
        if self.is_global() {
            lo = left + (lon_a - left).rem_euclid(360.0);
        }
        let hi = lo + (lon_b - lon_a);
        let col_of = |lon: f64| (lon.to_radians() - self.lon0_rad) / self.dlon_rad;
        let polar = self.is_global() && (lat_b >= 90.0 - 1e-9 || lat_a <= -90.0 + 1e-9);
        let (c0, c1) = if polar || (self.is_global() && hi > left + 360.0) {
            (0, self.width - 1)
        } else {
            (
                (col_of(lo).floor() - 1.0).clamp(0.0, w - 1.0) as usize,
                (col_of(hi).ceil() + 1.0).clamp(0.0, w - 1.0) as usize,
            )
        };
        let off_cols = !self.is_global() && (col_of(hi) < -1.0 || col_of(lo) > w);
        if row_of(lat_b) > h || row_of(lat_a) < -1.0 || off_cols {
            let [x0, y0, x1, y1] = self.bounds_deg();
            return Err(TerrainError::WindowOffDem {
                x_min: lon_a,
                y_min: lat_a,
                x_max: lon_b,
                y_max: lat_b,
                dem_x_min: x0,
                dem_y_min: y0,
                dem_x_max: x1,
                dem_y_max: y1,
                units: "longitude and latitude, degrees",
            });
        }
        Ok([c0, r0, c1 - c0 + 1, r1 - r0 + 1])
    }
}

/// What to resample: a window, a cell size and, when the file lacks one, the body radius.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LocalGrid {
    /// [lon_min, lat_min, lon_max, lat_max] degrees; `None` = the whole grid.
    pub window_deg: Option<[f64; 4]>,
    /// Output cell size, metres; `None` = the source's north-south cell (R · Δlat).
    pub cell_m: Option<f64>,
    /// Sphere radius, metres, overriding the file and the body name.
    pub body_radius_m: Option<f64>,
}

/// How a geographic window was resampled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResampleReport {
    /// Projection centre, degrees.
    pub centre_lon_deg: f64,
    /// Projection centre, degrees.
    pub centre_lat_deg: f64,
    /// Sphere radius used, metres.
    pub radius_m: f64,
    /// Where the radius came from: "argument", "file", "body name".
    pub radius_source: &'static str,
    /// Output cell size, metres.
    pub cell_m: f64,
    /// Largest scale error over the output grid (c / sin c − 1 at its farthest corner).
    pub max_scale_error: f64,
    /// The window resampled, degrees [lon_min, lat_min, lon_max, lat_max].
    pub window_deg: [f64; 4],
    /// The reference radius taken off the file's values (they were radii), metres: the
    /// heights are above the sphere of this radius ([`Body::height_datum_m`]).
    pub height_datum_m: Option<f64>,
}

/// A parameter error.
fn bad(name: &'static str, value: f64, reason: &'static str) -> TerrainError {
    TerrainError::InvalidParameter {
        name,
        value,
        reason,
    }
}

impl GeoGrid {
    /// A geographic grid: `samples` by column and row, cell (0, 0)'s centre at
    /// (`lon0_deg`, `lat0_deg`), steps `dlon_deg` east and `dlat_deg` south (both > 0).
    pub fn new(
        samples: Dem,
        lon0_deg: f64,
        lat0_deg: f64,
        dlon_deg: f64,
        dlat_deg: f64,
        body: Body,
    ) -> Result<Self> {
        for (name, v) in [("lon0_deg", lon0_deg), ("lat0_deg", lat0_deg)] {
            if !v.is_finite() {
                return Err(bad(name, v, "must be finite"));
            }
        }
        for (name, v) in [("dlon_deg", dlon_deg), ("dlat_deg", dlat_deg)] {
            if !(v.is_finite() && v > 0.0 && v <= 360.0) {
                return Err(bad(name, v, "a degree cell must be finite, > 0 and <= 360"));
            }
        }
        let top = lat0_deg + dlat_deg / 2.0;
        let bottom = lat0_deg - (samples.height() as f64 - 0.5) * dlat_deg;
        let tol = 1e-6 * dlat_deg;
        if top > 90.0 + tol || bottom < -90.0 - tol {
            return Err(bad(
                "lat0_deg",
                lat0_deg,
                "the grid's rows run past a pole (latitudes beyond +-90 degrees)",
            ));
        }
        if samples.width() as f64 * dlon_deg > 360.0 * (1.0 + 1e-9) {
            return Err(bad(
                "dlon_deg",
                dlon_deg,
                "the grid's columns span more than 360 degrees of longitude",
            ));
        }
        for (name, v) in [
            ("semi_major_m", body.semi_major_m),
            ("semi_minor_m", body.semi_minor_m),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(bad(name, v, "a body axis must be finite and > 0"));
            }
        }
        Ok(Self {
            samples,
            lon0_rad: lon0_deg.to_radians(),
            lat0_rad: lat0_deg.to_radians(),
            dlon_rad: dlon_deg.to_radians(),
            dlat_rad: dlat_deg.to_radians(),
            body,
        })
    }

    /// Columns (longitudes).
    pub fn width(&self) -> usize {
        self.samples.width()
    }

    /// Rows (latitudes).
    pub fn height(&self) -> usize {
        self.samples.height()
    }

    /// The samples by column and row (cell size and origin are placeholders).
    pub fn samples(&self) -> &Dem {
        &self.samples
    }

    /// What the file says about the body.
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// Cell steps [east, south], degrees.
    pub fn cell_deg(&self) -> [f64; 2] {
        [self.dlon_rad.to_degrees(), self.dlat_rad.to_degrees()]
    }

    /// Longitude of column `col`'s centre, degrees.
    pub fn lon_deg(&self, col: usize) -> f64 {
        (self.lon0_rad + col as f64 * self.dlon_rad).to_degrees()
    }

    /// Latitude of row `row`'s centre, degrees.
    pub fn lat_deg(&self, row: usize) -> f64 {
        (self.lat0_rad - row as f64 * self.dlat_rad).to_degrees()
    }

    /// Outer cell edges [lon_min, lat_min, lon_max, lat_max], degrees.
    pub fn bounds_deg(&self) -> [f64; 4] {
        self.geometry().bounds_deg()
    }

    /// Whether the columns span the whole 360° of longitude.
    pub fn is_global(&self) -> bool {
        self.geometry().is_global()
    }

    /// The grid's size and placement, without its samples.
    pub fn geometry(&self) -> GeoGeometry {
        GeoGeometry {
            width: self.width(),
            height: self.height(),
            lon0_rad: self.lon0_rad,
            lat0_rad: self.lat0_rad,
            dlon_rad: self.dlon_rad,
            dlat_rad: self.dlat_rad,
        }
    }

    /// See [`GeoGeometry::pixel_window`].
    pub fn pixel_window(&self, window_deg: [f64; 4]) -> Result<[usize; 4]> {
        self.geometry().pixel_window(window_deg)
    }

    /// The columns `col0..col0 + width` and rows `row0..row0 + height` of this grid.
    pub fn crop(&self, col0: usize, row0: usize, width: usize, height: usize) -> Result<Self> {
        Ok(Self {
            samples: self
                .samples
                .window(col0, row0, width, height)?
                .with_origin([0.0, 0.0]),
            lon0_rad: self.lon0_rad + col0 as f64 * self.dlon_rad,
            lat0_rad: self.lat0_rad - row0 as f64 * self.dlat_rad,
            dlon_rad: self.dlon_rad,
            dlat_rad: self.dlat_rad,
            body: self.body.clone(),
        })
    }

    /// The sphere radius for a window centred at latitude `lat_rad`, and its source.
    pub(crate) fn radius(&self, req: &LocalGrid, lat_rad: f64) -> Result<(f64, &'static str)> {
        if let Some(r) = req.body_radius_m {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad("body_radius_m", r, "must be finite and > 0"));
            }
            return Ok((r, "argument"));
        }
        if let Some(a) = self.body.semi_major_m {
            let b = self.body.semi_minor_m.unwrap_or(a);
            if a == b {
                return Ok((a, "file"));
            }
            // Gaussian mean radius √(M N) of the ellipsoid at the window's latitude.
            let e2 = 1.0 - (b / a).powi(2);
            let w2 = 1.0 - e2 * lat_rad.sin().powi(2);
            let m = a * (1.0 - e2) / w2.powf(1.5);
            let n = a / w2.sqrt();
            return Ok(((m * n).sqrt(), "file"));
        }
        if let Some(r) = self.body.name.as_deref().and_then(body_radius_m) {
            return Ok((r, "body name"));
        }
        Err(TerrainError::NoBodyRadius {
            body: self.body.name.clone(),
        })
    }

    /// Bilinear height at (lat, lon) radians; `None` unless all four neighbours hold data.
    fn sample(&self, lat: f64, lon: f64) -> Option<f32> {
        let (w, h) = (self.width() as i64, self.height() as i64);
        let global = self.is_global();
        let mut fc = (lon - self.lon0_rad) / self.dlon_rad;
        if global {
            fc = fc.rem_euclid(w as f64);
        }
        let fr = (self.lat0_rad - lat) / self.dlat_rad;
        let (c0, r0) = (fc.floor(), fr.floor());
        let (tx, ty) = (fc - c0, fr - r0);
        let north_pole = (self.lat0_rad + self.dlat_rad / 2.0 - PI / 2.0).abs() < 1e-9;
        let south_pole = (self.lat0_rad - (h as f64 - 0.5) * self.dlat_rad + PI / 2.0).abs() < 1e-9;
        let get = |c: i64, r: i64| -> Option<f64> {
            let (mut c, mut r) = (c, r);
            if global && w % 2 == 0 {
                if r < 0 && north_pole {
                    r = -1 - r;
                    c += w / 2;
                } else if r >= h && south_pole {
                    r = 2 * h - 1 - r;
                    c += w / 2;
                }
            }
            if global {
                c = c.rem_euclid(w);
            }
            if c < 0 || r < 0 || c >= w || r >= h {
                return None;
            }
            self.samples.get(c as usize, r as usize)
        };
        let (c0, r0) = (c0 as i64, r0 as i64);
        let v00 = get(c0, r0)?;
        let v10 = get(c0 + 1, r0)?;
        let v01 = get(c0, r0 + 1)?;
        let v11 = get(c0 + 1, r0 + 1)?;
        let top = v00 + tx * (v10 - v00);
        let bot = v01 + tx * (v11 - v01);
        Some((top + ty * (bot - top)) as f32)
    }

    /// Resamples the window of `req` to a local metric grid (azimuthal equidistant centred
    /// on the window; module doc) whose georeference maps DEM-frame points back to
    /// (longitude, latitude).
    ///
    /// Long (about 120 lines): the window, its centre, the extent from the projected edges,
    /// the resampling loop and the report, each step using the previous one's values.
    pub fn to_local_metric(&self, req: &LocalGrid) -> Result<(Dem, ResampleReport)> {
        // Sub-boxes per side for the centre; samples per edge for the extent.
        const N: usize = 16;
        const EDGE: usize = 256;
        let window = match req.window_deg {
            Some(w) => check_window(w)?,
            None => self.bounds_deg(),
        };
        let [lon_a, lat_a, lon_b, lat_b] = window;
        // Centre: the normalised mean of unit vectors over the window (sampled at the
        // midpoints of N x N sub-boxes, so a 360-degree window counts no meridian twice).
        let mut v = [0.0f64; 3];
        for i in 0..N {
            for j in 0..N {
                let lat = (lat_a + (lat_b - lat_a) * (i as f64 + 0.5) / N as f64).to_radians();
                let lon = (lon_a + (lon_b - lon_a) * (j as f64 + 0.5) / N as f64).to_radians();
                v[0] += lat.cos() * lon.cos();
                v[1] += lat.cos() * lon.sin();
                v[2] += lat.sin();
            }
        }
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if norm < 0.5 * (N * N) as f64 {
            return Err(bad(
                "window_deg",
                lon_b - lon_a,
                "the window is too large for one tangent-plane grid (more than about a \
                 hemisphere); give a smaller --window",
            ));
        }
        let lat_c = (v[2] / norm).clamp(-1.0, 1.0).asin();
        let lon_c = if v[0].hypot(v[1]) < 1e-9 * norm {
            0.0
        } else {
            v[1].atan2(v[0])
        };
        let (radius_m, radius_source) = self.radius(req, lat_c)?;
        let proj = Aeqd::new(lat_c, lon_c, radius_m)?;
        let cell_m = req.cell_m.unwrap_or(radius_m * self.dlat_rad);
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(bad("cell_m", cell_m, "must be finite and > 0"));
        }
        // Extent: the bounding box of the window's boundary on the plane.
        let (mut e_min, mut e_max, mut n_min, mut n_max) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for k in 0..=EDGE {
            let t = k as f64 / EDGE as f64;
            let lon = lon_a + (lon_b - lon_a) * t;
            let lat = lat_a + (lat_b - lat_a) * t;
            for (la, lo) in [(lat_a, lon), (lat_b, lon), (lat, lon_a), (lat, lon_b)] {
                let (e, n) = proj.forward(la.to_radians(), lo.to_radians());
                e_min = e_min.min(e);
                e_max = e_max.max(e);
                n_min = n_min.min(n);
                n_max = n_max.max(n);
            }
        }
        let cols = ((e_max - e_min) / cell_m).ceil() + 1.0;
        let rows = ((n_max - n_min) / cell_m).ceil() + 1.0;
        if !(cols.is_finite() && rows.is_finite()) || cols * rows > Dem::MAX_POINTS as f64 {
            return Err(TerrainError::TooLarge {
                width: cols.min(usize::MAX as f64) as usize,
                height: rows.min(usize::MAX as f64) as usize,
                max: Dem::MAX_POINTS,
            });
        }
        let (w, h) = (cols as usize, rows as usize);
        Dem::checked_len(w, h)?;
        // Centre the output grid on the box.
        let e0 = f64::midpoint(e_min, e_max) - (w - 1) as f64 * cell_m / 2.0;
        let n0 = f64::midpoint(n_min, n_max) + (h - 1) as f64 * cell_m / 2.0;
        let rows_out: Vec<(Vec<f32>, Vec<bool>)> = (0..h)
            .into_par_iter()
            .map(|r| {
                let n = n0 - r as f64 * cell_m;
                let mut hs = Vec::with_capacity(w);
                let mut holes = Vec::with_capacity(w);
                for c in 0..w {
                    let e = e0 + c as f64 * cell_m;
                    let v = proj
                        .inverse(e, n)
                        .ok()
                        .and_then(|(lat, lon)| self.sample(lat, lon));
                    hs.push(v.unwrap_or(f32::NAN));
                    holes.push(v.is_none());
                }
                (hs, holes)
            })
            .collect();
        let mut heights = Vec::with_capacity(w * h);
        let mut mask = Vec::with_capacity(w * h);
        for (hs, holes) in rows_out {
            heights.extend(hs);
            mask.extend(holes);
        }
        let max_scale_error = [(e0, n0), (e0 + (w - 1) as f64 * cell_m, n0)]
            .into_iter()
            .chain([
                (e0, n0 - (h - 1) as f64 * cell_m),
                (e0 + (w - 1) as f64 * cell_m, n0 - (h - 1) as f64 * cell_m),
            ])
            .map(|(e, n)| proj.scale_error(e, n))
            .fold(0.0, f64::max);
        let dem = Dem::with_nodata(w, h, cell_m, cell_m, heights, Some(mask))?
            .with_origin([e0, -n0])
            .with_map_frame(MapFrame::Geographic(proj))
            .with_crs_name(self.samples.crs_name().map(str::to_owned));
        Ok((
            dem,
            ResampleReport {
                centre_lon_deg: lon_c.to_degrees(),
                centre_lat_deg: lat_c.to_degrees(),
                radius_m,
                radius_source,
                cell_m,
                max_scale_error,
                window_deg: window,
                height_datum_m: self.body.height_datum_m,
            },
        ))
    }
}

/// Checks a [lon_min, lat_min, lon_max, lat_max] window in degrees.
fn check_window(w: [f64; 4]) -> Result<[f64; 4]> {
    let [lon_a, lat_a, lon_b, lat_b] = w;
    if !w.iter().all(|v| v.is_finite()) {
        return Err(bad("window_deg", lon_a, "window corners must be finite"));
    }
    if !(lon_a < lon_b && lon_b - lon_a <= 360.0) {
        return Err(bad(
            "window_deg",
            lon_b - lon_a,
            "need lon_min < lon_max, at most 360 degrees apart",
        ));
    }
    if !(-90.0..=90.0).contains(&lat_a) || !(-90.0..=90.0).contains(&lat_b) || lat_a >= lat_b {
        return Err(bad(
            "window_deg",
            lat_a,
            "need -90 <= lat_min < lat_max <= 90 degrees",
        ));
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::georef::great_circle_m;

    const MOON: f64 = 1_737_400.0;

    /// Gaussian bumps of σ = 6 km at known (lat, lon) degrees; heights from great-circle
    /// distances on the sphere (the independent truth).
    const BUMPS: [(f64, f64); 4] = [(-89.2, 0.0), (-88.9, 100.0), (-89.5, 220.0), (-88.6, 300.0)];

    fn polar_grid(d_deg: f64) -> GeoGrid {
        let w = (360.0 / d_deg).round() as usize;
        let h = (3.0 / d_deg).round() as usize; // -87 .. -90
        let lat0 = -87.0 - d_deg / 2.0;
        let lon0 = d_deg / 2.0;
        let samples = Dem::from_fn(w, h, 1.0, 1.0, |c, r| {
            let lat = (lat0 - r * d_deg).to_radians();
            let lon = (lon0 + c * d_deg).to_radians();
            BUMPS
                .iter()
                .map(|&(la, lo)| {
                    let d = great_circle_m((lat, lon), (la.to_radians(), lo.to_radians()), MOON);
                    1000.0 * (-(d / 6000.0).powi(2)).exp()
                })
                .sum()
        })
        .unwrap();
        let body = Body {
            name: Some("MOON".to_owned()),
            ..Body::default()
        };
        GeoGrid::new(samples, lon0, lat0, d_deg, d_deg, body).unwrap()
    }

    /// Sub-cell peak position: centroid of heights above half the peak around the maximum.
    fn peak_near(dem: &Dem, p_in_dem: [f64; 2]) -> [f64; 2] {
        let [fc, fr] = dem.cell_of(p_in_dem);
        let (c0, r0) = (fc.round() as usize, fr.round() as usize);
        let win = 12;
        let mut best = (c0, r0, f64::MIN);
        for r in r0 - win..=r0 + win {
            for c in c0 - win..=c0 + win {
                if let Some(v) = dem.get(c, r)
                    && v > best.2
                {
                    best = (c, r, v);
                }
            }
        }
        let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
        for r in best.1 - win..=best.1 + win {
            for c in best.0 - win..=best.0 + win {
                let v = dem.get(c, r).unwrap() - best.2 / 2.0;
                if v > 0.0 {
                    sx += v * dem.x_m(c);
                    sy += v * dem.y_m(r);
                    sw += v;
                }
            }
        }
        [sx / sw, sy / sw]
    }

    #[test]
    fn ellipsoids_from_axes_or_inverse_flattening() {
        // WGS 84: a = 6378137 m, 1/f = 298.257223563 gives b = 6356752.314245 m (EPSG).
        let wgs = Body::of_ellipsoid(Some(6_378_137.0), None, Some(298.257_223_563));
        assert!((wgs.semi_minor_m.unwrap() - 6_356_752.314_245).abs() < 1e-6);
        assert_eq!(wgs.semi_major_m, Some(6_378_137.0));
        // A given b wins over 1/f; 1/f = 0 is a sphere; no b and no 1/f is a sphere.
        let given = Body::of_ellipsoid(Some(10.0), Some(9.0), Some(2.0));
        assert_eq!(given.semi_minor_m, Some(9.0));
        assert_eq!(
            Body::of_ellipsoid(Some(1_737_400.0), None, Some(0.0)).semi_minor_m,
            Some(1_737_400.0)
        );
        assert_eq!(
            Body::of_ellipsoid(Some(3_396_190.0), None, None).semi_minor_m,
            Some(3_396_190.0)
        );
        // No (usable) semi-major axis: nothing.
        for a in [None, Some(0.0), Some(-1.0), Some(f64::NAN)] {
            let none = Body::of_ellipsoid(a, None, Some(298.0));
            assert_eq!((none.semi_major_m, none.semi_minor_m), (None, None));
        }
    }

    #[test]
    fn polar_window_distances_match_great_circles() {
        // 0.02 deg = 606 m cells; the window is the polar cap south of -88 degrees.
        let grid = polar_grid(0.02);
        let req = LocalGrid {
            window_deg: Some([-180.0, -90.0, 180.0, -88.2]),
            cell_m: Some(500.0),
            body_radius_m: None,
        };
        let (dem, rep) = grid.to_local_metric(&req).unwrap();
        assert_eq!(rep.radius_source, "body name");
        assert!((rep.centre_lat_deg + 90.0).abs() < 1e-9);
        // c = 54.6 km / R at the grid corner farthest out: c^2/6 ≈ 1.6e-4 (x sqrt2^2).
        assert!(rep.max_scale_error > 1e-4 && rep.max_scale_error < 5e-4);
        assert_eq!(
            dem.nodata_count(),
            0,
            "the cap has data everywhere, pole included"
        );
        let peaks: Vec<[f64; 2]> = BUMPS
            .iter()
            .map(|&(la, lo)| peak_near(&dem, dem.map_to_dem([lo, la]).unwrap()))
            .collect();
        for i in 0..BUMPS.len() {
            for j in i + 1..BUMPS.len() {
                let (a, b) = (BUMPS[i], BUMPS[j]);
                let gc = great_circle_m(
                    (a.0.to_radians(), a.1.to_radians()),
                    (b.0.to_radians(), b.1.to_radians()),
                    MOON,
                );
                let grid_d = (peaks[i][0] - peaks[j][0]).hypot(peaks[i][1] - peaks[j][1]);
                // Peak location: a tenth of a source cell (606 m) per peak for a bilinear
                // sample of a bump 10 cells wide; plus the projection's scale error.
                let tol = rep.max_scale_error * gc + 2.0 * 61.0;
                assert!(
                    (grid_d - gc).abs() < tol,
                    "bumps {i},{j}: grid {grid_d:.1} m vs great circle {gc:.1} m (tol {tol:.1})"
                );
            }
        }
    }

    #[test]
    fn radius_order_and_missing_radius() {
        let mut grid = polar_grid(0.5);
        let req = LocalGrid {
            window_deg: Some([0.0, -89.0, 10.0, -88.0]),
            ..LocalGrid::default()
        };
        grid.body = Body::default();
        assert!(matches!(
            grid.to_local_metric(&req),
            Err(TerrainError::NoBodyRadius { body: None })
        ));
        let r = LocalGrid {
            body_radius_m: Some(1000.0),
            ..req
        };
        assert_eq!(
            grid.to_local_metric(&r).unwrap().1.radius_source,
            "argument"
        );
        grid.body.semi_major_m = Some(3_396_190.0);
        grid.body.semi_minor_m = Some(3_376_200.0);
        let (_, rep) = grid.to_local_metric(&req).unwrap();
        assert_eq!(rep.radius_source, "file");
        assert!(rep.radius_m > 3_376_200.0 && rep.radius_m < 3_396_190.0 * 1.01);
    }

    #[test]
    fn pixel_window_reads_only_the_needed_cells() {
        let grid = polar_grid(0.5); // 720 x 6
        let [c0, r0, w, h] = grid.pixel_window([10.0, -89.0, 20.0, -88.0]).unwrap();
        assert!(c0 <= 19 && c0 + w >= 41 && w < 30, "{c0} {w}");
        assert!(r0 <= 2 && r0 + h >= 4);
        // A polar window needs every longitude.
        assert_eq!(
            grid.pixel_window([0.0, -90.0, 10.0, -89.0]).unwrap()[2],
            720
        );
        assert!(grid.pixel_window([0.0, 10.0, 1.0, 11.0]).is_err());
        // A regional grid: windows east or west of it do not overlap it.
        let regional = grid.crop(0, 0, 40, 6).unwrap(); // 0 .. 20 degrees east
        assert!(regional.pixel_window([30.0, -89.0, 40.0, -88.0]).is_err());
        assert!(regional.pixel_window([-40.0, -89.0, -30.0, -88.0]).is_err());
        assert!(regional.pixel_window([5.0, -89.0, 6.0, -88.0]).is_ok());
    }
}
