//! A point given off the DEM that the DEM's map would place on it: the caller most likely
//! typed map coordinates (E, N as QGIS shows them) where the planner takes DEM-frame points.
//! The exception gets a note saying so and giving the DEM-frame point (PEP 678's `add_note`,
//! Python 3.11 on; older Pythons get the exception alone).
//!
//! May touch: the DEM (read only), axel-plan's `ShownFrame` and point check, the exception.

use axel_plan::PlanError;
use axel_plan::io::ShownFrame;
use axel_terrain::Dem;
use pyo3::prelude::*;

use super::Error;

/// `err`, with a note when it is a point off `dem` whose map coordinates lie on it.
pub(crate) fn noted(py: Python<'_>, err: Error, dem: &Dem) -> Error {
    let Error::Plan(PlanError::PointOffDem { what, x, y, .. }) = &err else {
        return err;
    };
    let Some(note) = note(dem, what, [*x, *y]) else {
        return err;
    };
    let py_err = PyErr::from(err);
    let value = py_err.value(py);
    if value.hasattr("add_note").unwrap_or(false) {
        // A note that cannot be added leaves the exception as it was.
        let _ = value.call_method1("add_note", (note,));
    }
    Error::Py(py_err)
}

/// The note for `what` at `p` (as given), when `p` read as map coordinates is on the DEM.
fn note(dem: &Dem, what: &str, p: [f64; 2]) -> Option<String> {
    let shown = ShownFrame::of(dem);
    shown.map()?;
    let in_dem = dem.map_to_dem(p).ok()?;
    axel_plan::check_point_in_dem(dem, in_dem, "point").ok()?;
    Some(format!(
        "the {what} ({}, {}) lies on the DEM read as map coordinates (E, N, {}): the planner \
         takes DEM-frame points (x across, y down the rows); dem.map_to_dem(({}, {})) gives \
         ({:.3}, {:.3})",
        p[0],
        p[1],
        shown.crs(),
        p[0],
        p[1],
        in_dem[0],
        in_dem[1]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UTM-placed grid: a point typed in map coordinates gets the note with its DEM-frame
    /// point; one off the map too, or on a grid without a map, gets none.
    #[test]
    fn a_map_point_off_the_dem_frame_is_named_with_its_dem_frame_point() {
        let dem = Dem::new(10, 20, 2.0, 2.0, vec![0.0; 200])
            .unwrap()
            .with_origin([500_001.0, -4_000_039.0])
            .with_crs_epsg(Some(32633));
        // Cell (3, 5)'s centre: x 500007, y −4000029, map (500007, 4000029).
        let n = note(&dem, "goal", [500_007.0, 4_000_029.0]).unwrap();
        assert!(n.contains("the goal (500007, 4000029)"), "{n}");
        assert!(n.contains("EPSG:32633"), "{n}");
        assert!(n.contains("(500007.000, -4000029.000)"), "{n}");
        assert!(note(&dem, "goal", [10.0, 20.0]).is_none());
        let bare = Dem::new(10, 20, 2.0, 2.0, vec![0.0; 200]).unwrap();
        assert!(note(&bare, "goal", [5.0, -20.0]).is_none());
    }
}
