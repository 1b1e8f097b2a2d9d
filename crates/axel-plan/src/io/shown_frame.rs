//! The frame the pictures and the reports show points in: a georeferenced DEM's map
//! coordinates (easting and northing, its CRS named), or else the DEM frame (x across, y down
//! the rows), named as such. One choice for plan.png, mission.png and the HTML reports, so a
//! point reads the same in each and as a person typed it (`--anchor-map`, QGIS's status bar).
//!
//! Entry points: [`ShownFrame::of`], [`ShownFrame::dem_frame`], [`ShownFrame::error_message`]
//! (a planner's point error with its point in the frame), [`ShownFrame::infeasibility_summary`].
//! May touch: axel-terrain's `Dem` and `AffineFrame` (read only), [`super::chart`]'s `AxisMap`,
//! [`crate::error`] and [`crate::model`]'s `Infeasibility` (read only).

use axel_terrain::{AffineFrame, Dem, MapFrame};
use serde_json::{Value, json};

use super::chart::AxisMap;
use crate::error::PlanError;
use crate::model::Infeasibility;

/// Where the shown points are: the DEM's map frame, or the DEM frame itself.
#[derive(Debug, Clone)]
pub struct ShownFrame {
    /// The DEM frame → map affine map where the DEM is georeferenced.
    map: Option<AffineFrame>,
    /// The map's CRS in a few words ("EPSG:32611", a file's CRS name), empty without a map.
    crs: String,
}

impl ShownFrame {
    /// The frame of `dem`: its affine map frame where it is georeferenced (a file's CRS:
    /// named, or a grid not at the bare north-up origin, such as a strip); the DEM frame for
    /// the synthetic wall and other grids whose map is just (x, −y), and for grids resampled
    /// from geographic ones (their map is longitude and latitude, not metres).
    pub fn of(dem: &Dem) -> Self {
        let MapFrame::Affine(f) = dem.map_frame() else {
            return Self::dem_frame();
        };
        let bare = f.is_north_up() && f.origin_map == [0.0, 0.0] && dem.origin_m() == [0.0, 0.0];
        let named =
            dem.crs_epsg().is_some() || dem.crs_name().is_some() || dem.local_plane().is_some();
        if bare && !named {
            return Self::dem_frame();
        }
        let crs = match (dem.crs_epsg(), dem.crs_name()) {
            (Some(code), _) => format!("EPSG:{code}"),
            (None, Some(name)) => name.to_owned(),
            (None, None) => "the file's CRS".to_owned(),
        };
        Self { map: Some(*f), crs }
    }

    /// The DEM frame (no DEM at hand, or one without a map).
    pub fn dem_frame() -> Self {
        Self {
            map: None,
            crs: String::new(),
        }
    }

    /// The affine map frame, where the points are shown in map coordinates.
    pub fn map(&self) -> Option<&AffineFrame> {
        self.map.as_ref()
    }

    /// The CRS's name ("" in the DEM frame).
    pub fn crs(&self) -> &str {
        &self.crs
    }

    /// `p_in_dem` as shown: map (E, N) or the DEM frame's (x, y), metres.
    pub fn shown(&self, p_in_dem: [f64; 2]) -> [f64; 2] {
        self.map.map_or(p_in_dem, |f| f.to_map(p_in_dem))
    }

    /// `p_in_dem` in words, whole metres: "(E 500150, N 4100790)" or "(550, 1100)".
    pub fn point(&self, p_in_dem: [f64; 2]) -> String {
        self.point_to(p_in_dem, 0)
    }

    /// `p_in_dem` to a tenth of a metre, its coordinates named on a map: "(E 500150.3, N
    /// 4100790.0)" or "(550.0, 1100.0)".
    pub fn point_dm(&self, p_in_dem: [f64; 2]) -> String {
        self.point_to(p_in_dem, 1)
    }

    /// `p_in_dem` with `decimals` places, its coordinates named on a map.
    fn point_to(&self, p_in_dem: [f64; 2], decimals: usize) -> String {
        let q = self.shown(p_in_dem);
        let d = decimals;
        if self.map.is_some() {
            format!("(E {:.d$}, N {:.d$})", q[0], q[1])
        } else {
            format!("({:.d$}, {:.d$})", q[0], q[1])
        }
    }

    /// The map axes of a picture in this frame (`to_map`: [`ShownFrame::shown`] as a
    /// closure), `None` in the DEM frame.
    pub(crate) fn axis_map<'a>(
        &self,
        to_map: &'a dyn Fn([f64; 2]) -> [f64; 2],
    ) -> Option<AxisMap<'a>> {
        self.map.map(|f| AxisMap {
            to_map,
            crs: self.crs.clone(),
            rotated: !f.is_north_up(),
        })
    }

    /// What the shown metres are, after a title's points: "m, EPSG:32611" or "m, DEM frame".
    pub fn unit_note(&self) -> String {
        if self.map.is_some() {
            format!("m, {}", self.crs)
        } else {
            "m, DEM frame".to_owned()
        }
    }

    /// `why` in one line ([`Infeasibility::summary`]) with its points in this frame: "no
    /// feasible round trip from (E 350750.0, N 6199950.0) to …"; in the DEM frame, as it
    /// displays.
    pub fn infeasibility_summary(&self, why: &Infeasibility) -> String {
        if self.map.is_some() {
            why.summary_in(&|p| self.point_dm(p))
        } else {
            why.summary()
        }
    }

    /// `err` in words with its point in this frame: "goal at (E 400230.0, N 4998580.0) m,
    /// EPSG:32618, is on a no-data cell: …"; for a point off the DEM, the DEM's extent in this
    /// frame too. In the DEM frame, and for an error about no one point, as it displays.
    pub fn error_message(&self, err: &PlanError) -> String {
        let (Some(map), Some((p, rest))) = (self.map.as_ref(), err.point_and_rest()) else {
            return err.to_string();
        };
        let what = match err {
            PlanError::PointOutsideRegion { what, .. }
            | PlanError::PointOffDem { what, .. }
            | PlanError::PointBlocked { what, .. } => what,
            _ => "the rover",
        };
        let at = format!("{what} at {} {}", self.point_dm(p), self.unit_note());
        match err {
            PlanError::PointOffDem { extent, .. } => {
                let corners = [
                    [extent[0], extent[2]],
                    [extent[1], extent[2]],
                    [extent[0], extent[3]],
                    [extent[1], extent[3]],
                ]
                .map(|c| map.to_map(c));
                let range = |k: usize| {
                    let lo = corners.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
                    let hi = corners
                        .iter()
                        .map(|c| c[k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    format!("{lo:.1} .. {hi:.1}")
                };
                format!("{at}, {rest} (E {}, N {})", range(0), range(1))
            }
            _ => format!("{at}, {rest}"),
        }
    }

    /// The frame for the report's viewer: whether it is a map, the names of its two
    /// coordinates and what they are in, and the affine map (origin and the DEM axes' map
    /// directions) that takes a DEM-frame point to the shown one.
    pub fn viewer_json(&self) -> Value {
        let f = self.map.unwrap_or(AffineFrame {
            origin_map: [0.0, 0.0],
            x_axis_map: [1.0, 0.0],
            y_axis_map: [0.0, 1.0],
        });
        let (names, what) = if self.map.is_some() {
            (["E", "N"], self.crs.clone())
        } else {
            (
                ["x", "y"],
                "DEM frame: x across, y down the rows".to_owned(),
            )
        };
        json!({
            "map": self.map.is_some(),
            "names": names,
            "what": what,
            "origin": f.origin_map,
            "x_axis": f.x_axis_map,
            "y_axis": f.y_axis_map,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall() -> Dem {
        Dem::from_fn(20, 30, 1.0, 1.0, |x, y| x + y).unwrap()
    }

    #[test]
    fn a_bare_grid_is_shown_in_the_dem_frame() {
        let f = ShownFrame::of(&wall());
        assert!(f.map().is_none());
        assert_eq!(f.point([3.0, 4.0]), "(3, 4)");
        assert_eq!(f.point_dm([3.0, 4.25]), "(3.0, 4.2)");
        assert_eq!(f.unit_note(), "m, DEM frame");
        assert_eq!(f.viewer_json()["names"], json!(["x", "y"]));
    }

    #[test]
    fn a_georeferenced_grid_is_shown_in_its_map_coordinates() {
        // A north-up grid whose cell (0, 0) centre is at E 500000.5, N 4100029.5.
        let dem = wall().with_map_frame(MapFrame::Affine(
            AffineFrame::along([500_000.5, 4_100_029.5], [0.0, -1.0]).unwrap(),
        ));
        let f = ShownFrame::of(&dem);
        assert!(f.map().is_some());
        // DEM frame (x, y) = map (E0 + x, N0 − y).
        assert_eq!(f.shown([3.0, 4.0]), [500_003.5, 4_100_025.5]);
        assert_eq!(f.point([3.5, 4.5]), "(E 500004, N 4100025)");
        assert_eq!(f.point_dm([3.0, 4.0]), "(E 500003.5, N 4100025.5)");
        let v = f.viewer_json();
        assert_eq!(v["names"], json!(["E", "N"]));
        // The viewer's own sum gives the same point.
        let o = [
            v["origin"][0].as_f64().unwrap(),
            v["origin"][1].as_f64().unwrap(),
        ];
        let ax = [
            v["x_axis"][0].as_f64().unwrap(),
            v["x_axis"][1].as_f64().unwrap(),
        ];
        let ay = [
            v["y_axis"][0].as_f64().unwrap(),
            v["y_axis"][1].as_f64().unwrap(),
        ];
        let p = [3.0, 4.0];
        let q = [
            o[0] + ax[0] * p[0] + ay[0] * p[1],
            o[1] + ax[1] * p[0] + ay[1] * p[1],
        ];
        assert_eq!(q, f.shown(p));
    }
}
