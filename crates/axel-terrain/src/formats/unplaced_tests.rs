//! Grids whose file places them nowhere (a `.npy`, a TIFF without georeferencing tags): read
//! with the cells [`LoadOptions::unplaced_cell_m`] gives, their windows in those metres, and
//! refused for files that give their own cells. The truth is the array itself: every cell's
//! height at its own position.

use super::*;
use crate::formats::geotiff::test_support::tiff_with;

/// A `w` × `h` grid of distinct heights, a hole every 11th cell.
fn array(w: usize, h: usize) -> Dem {
    let z: Vec<f32> = (0..w * h).map(|i| i as f32 * 0.5 - 40.0).collect();
    let holes: Vec<bool> = (0..w * h).map(|i| i % 11 == 3).collect();
    Dem::with_nodata(w, h, 1.0, 1.0, z, Some(holes)).unwrap()
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("axel-unplaced-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every cell of `got` holds the height (or the hole) of the array's cell at its position,
/// `cell_m` a cell.
fn assert_placed_on(got: &Dem, truth: &Dem, cell_m: f64) {
    assert_eq!((got.cell_x_m(), got.cell_y_m()), (cell_m, cell_m));
    for r in 0..got.height() {
        for c in 0..got.width() {
            let (x, y) = (got.x_m(c), got.y_m(r));
            let (tc, tr) = ((x / cell_m).round() as usize, (y / cell_m).round() as usize);
            assert!((x - tc as f64 * cell_m).abs() < 1e-9, "x {x} off the grid");
            assert!((y - tr as f64 * cell_m).abs() < 1e-9, "y {y} off the grid");
            assert_eq!(
                got.is_valid(c, r),
                truth.is_valid(tc, tr),
                "hole at ({x}, {y})"
            );
            assert_eq!(got.get(c, r), truth.get(tc, tr), "height at ({x}, {y})");
        }
    }
}

#[test]
fn a_npy_takes_the_cells_given_and_its_window_is_in_their_metres() {
    let truth = array(40, 30);
    let path = temp("given.npy");
    std::fs::write(&path, npy::encode(&truth)).unwrap();
    let opts = LoadOptions {
        unplaced_cell_m: Some(2.5),
        ..LoadOptions::default()
    };
    let whole = load_dem(&path, &opts).unwrap();
    assert_eq!(whole.cell_source, CellSource::Given);
    assert_eq!((whole.dem.width(), whole.dem.height()), (40, 30));
    assert_eq!(whole.dem.origin_m(), [0.0, 0.0]);
    assert_placed_on(&whole.dem, &truth, 2.5);
    // Map (E, N) = (x, -y): x 20 .. 60 m, y 10 .. 45 m of the 2.5 m grid.
    let window = load_dem(
        &path,
        &LoadOptions {
            window: Some([20.0, -45.0, 60.0, -10.0]),
            ..opts
        },
    )
    .unwrap();
    let d = &window.dem;
    assert_placed_on(d, &truth, 2.5);
    let (x0, x1) = (d.x_m(0), d.x_m(d.width() - 1));
    let (y0, y1) = (d.y_m(0), d.y_m(d.height() - 1));
    // The window's edges lie within a cell of the first and last cells' centres.
    let near = |edge: f64, centre: f64| (edge - 2.5..=edge + 2.5).contains(&centre);
    assert!(
        near(20.0, x0) && near(60.0, x1),
        "columns at x {x0} .. {x1}"
    );
    assert!(near(10.0, y0) && near(45.0, y1), "rows at y {y0} .. {y1}");
    // Without the option the same file is read in 1 m cells, said to be assumed.
    let bare = load_dem(&path, &LoadOptions::default()).unwrap();
    assert_eq!(bare.cell_source, CellSource::Assumed);
    assert_placed_on(&bare.dem, &truth, 1.0);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_tiff_without_georeference_is_unplaced_and_a_geotiff_refuses_a_cell() {
    // No holes: a TIFF without GDAL's no-data tag has none.
    let truth = Dem::new(12, 9, 1.0, 1.0, array(12, 9).heights().to_vec()).unwrap();
    let data = truth.heights().to_vec();
    let plain = temp("plain.tif");
    std::fs::write(&plain, tiff_with(12, 9, &data, &|_| {})).unwrap();
    let opts = LoadOptions {
        unplaced_cell_m: Some(5.0),
        ..LoadOptions::default()
    };
    assert_eq!(
        cell_source(&plain, &LoadOptions::default()).unwrap(),
        CellSource::Assumed
    );
    let read = load_dem(&plain, &opts).unwrap();
    assert_eq!(read.cell_source, CellSource::Given);
    assert_placed_on(&read.dem, &truth, 5.0);

    // A GeoTIFF with its own 2 m cells: the option is an error naming the file's cells.
    let geo = temp("placed.tif");
    let placed = Dem::new(12, 9, 2.0, 2.0, truth.heights().to_vec())
        .unwrap()
        .with_origin([300.0, -500.0]);
    write_dem(&placed, &geo).unwrap();
    assert_eq!(
        cell_source(&geo, &LoadOptions::default()).unwrap(),
        CellSource::File
    );
    let err = load_dem(&geo, &opts).unwrap_err();
    assert!(
        matches!(
            err,
            TerrainError::CellGivenTwice {
                cell_x: 2.0,
                cell_y: 2.0,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("placed.tif gives its own cells (2 x 2 m)"),
        "{err}"
    );
    // So is a size that is not one.
    let bad = LoadOptions {
        unplaced_cell_m: Some(-1.0),
        ..LoadOptions::default()
    };
    assert!(matches!(
        load_dem(&plain, &bad),
        Err(TerrainError::InvalidParameter {
            name: "unplaced_cell_m",
            ..
        })
    ));
    std::fs::remove_file(&plain).unwrap();
    std::fs::remove_file(&geo).unwrap();
}

/// A window off such a grid is named in the metres it was asked in, with the grid's extent
/// in them (before: both divided by the cell size, the unit cells it is read in).
#[test]
fn a_window_off_the_grid_is_named_in_the_metres_given() {
    let path = temp("off.npy");
    std::fs::write(&path, npy::encode(&array(40, 30))).unwrap();
    for (cell_m, source) in [(Some(2.5), CellSource::Given), (None, CellSource::Assumed)] {
        let c = cell_m.unwrap_or(1.0);
        let err = load_dem(
            &path,
            &LoadOptions {
                window: Some([0.0, 100.0, 50.0, 200.0]),
                unplaced_cell_m: cell_m,
                ..LoadOptions::default()
            },
        )
        .err()
        .unwrap_or_else(|| panic!("{source:?}: the window is north of the grid"));
        match err {
            TerrainError::WindowOffDem {
                x_min,
                y_min,
                x_max,
                y_max,
                dem_x_min,
                dem_y_min,
                dem_x_max,
                dem_y_max,
                units,
            } => {
                assert_eq!([x_min, y_min, x_max, y_max], [0.0, 100.0, 50.0, 200.0]);
                // Cell edges: x −c/2 .. (40 − ½) c, northing −(30 − ½) c .. c/2.
                let want = [-0.5 * c, -29.5 * c, 39.5 * c, 0.5 * c];
                let got = [dem_x_min, dem_y_min, dem_x_max, dem_y_max];
                for (g, w) in got.iter().zip(want) {
                    assert!((g - w).abs() < 1e-9, "{source:?}: {got:?} vs {want:?}");
                }
                assert!(units.contains("places its grid nowhere"), "{units}");
            }
            e => panic!("{source:?}: {e}"),
        }
    }
}
