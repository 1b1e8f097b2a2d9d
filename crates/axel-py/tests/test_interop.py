"""Dem.from_rasterio and Dem.to_xarray against the packages themselves."""

import numpy as np
import pytest

import axel
from conftest import peer


def test_from_rasterio_reads_what_rasterio_wrote_like_axel_does(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import from_origin

    rng = np.random.default_rng(3)
    heights = rng.normal(0.0, 4.0, size=(20, 30)).astype(np.float32)
    heights[4, 7] = -9999.0
    path = tmp_path / "dem.tif"
    transform = from_origin(1000.0, 5000.0, 2.0, 3.0)  # west, north, cell x, cell y
    with rasterio.open(path, "w", driver="GTiff", height=20, width=30, count=1, dtype="float32",
                       transform=transform, nodata=-9999.0, crs="EPSG:32633") as ds:
        ds.write(heights, 1)
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds)
        centre = ds.xy(0, 0)  # rasterio's centre of pixel (0, 0), (E, N)
    assert dem.shape == (20, 30) and (dem.cell_x_m, dem.cell_y_m) == (2.0, 3.0)
    assert dem.origin_m == (centre[0], -centre[1])
    assert dem.nodata_count == 1 and np.isnan(dem.heights[4, 7])
    assert dem.shares_heights  # the array rasterio read, lent without a copy
    # axel's own GeoTIFF reader agrees on every height and on the no-data cell.
    own = axel.Dem.read(path)
    np.testing.assert_array_equal(own.heights, dem.heights)
    assert own.nodata_count == 1


@pytest.mark.parametrize("angle_deg", [30.0, -115.0, 180.0])
def test_from_rasterio_places_a_rotated_grid_where_rasterio_does(tmp_path, angle_deg):
    rasterio = peer("rasterio")
    from rasterio.transform import Affine

    rows, cols = 12, 20
    heights = np.random.default_rng(7).normal(0.0, 3.0, size=(rows, cols)).astype(np.float32)
    # A rotation and unequal cell sizes (2 m across, 3 m down the rows).
    t = Affine.translation(512_000.0, 4_100_000.0) @ Affine.rotation(angle_deg) @ Affine.scale(2.0, -3.0)
    path = tmp_path / "rotated.tif"
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=cols, count=1, dtype="float32",
                       crs="EPSG:32611", transform=t) as out:
        out.write(heights, 1)
    with rasterio.open(path) as ds:
        dem = axel.Dem.from_rasterio(ds)
        cells = [(0, 0), (3, 7), (11, 19), (11, 0), (0, 19), (5, 11)]
        want = {(r, c): ds.xy(r, c) for r, c in cells}  # rasterio's cell centres, (E, N)
    assert dem.shape == (rows, cols)
    np.testing.assert_allclose((dem.cell_x_m, dem.cell_y_m), (2.0, 3.0), rtol=1e-12)
    assert dem.map_frame["kind"] == "affine"
    for (r, c), en in want.items():
        p_in_dem = (dem.origin_m[0] + c * dem.cell_x_m, dem.origin_m[1] + r * dem.cell_y_m)
        # float64 map coordinates of ~4e6 m: 1e-6 m is far below a cell and above rounding.
        np.testing.assert_allclose(dem.dem_to_map(p_in_dem), en, rtol=0, atol=1e-6)
        np.testing.assert_allclose(dem.map_to_dem(en), p_in_dem, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(dem.heights, heights)
    # axel's own GeoTIFF reader places the file the same way (GDAL writes the half turn as
    # negative pixel scales, the others as a ModelTransformation).
    own = axel.Dem.read(path)
    np.testing.assert_allclose(own.origin_m, dem.origin_m, rtol=0, atol=1e-6)
    for key in ("x_axis_map", "y_axis_map", "origin_map"):
        np.testing.assert_allclose(own.map_frame[key], dem.map_frame[key], rtol=0, atol=1e-12)


def test_from_rasterio_keeps_a_north_up_grid_plain():
    peer("rasterio")
    from affine import Affine

    class NorthUp:
        transform = Affine(2.0, 0.0, 1000.0, 0.0, -3.0, 5000.0)
        crs = None

        def read(self, band, masked=False):
            return np.ma.masked_array(np.zeros((4, 5), np.float32), mask=False)

    dem = axel.Dem.from_rasterio(NorthUp())
    assert dem.map_frame == {"kind": "affine", "origin_map": (0.0, 0.0), "x_axis_map": (1.0, 0.0),
                             "y_axis_map": (0.0, -1.0)}
    assert dem.origin_m == (1001.0, -4998.5)


def test_from_rasterio_refuses_sheared_and_mirrored_grids():
    peer("rasterio")
    from affine import Affine

    class Grid:
        crs = None

        def __init__(self, transform):
            self.transform = transform

        def read(self, band, masked=False):
            return np.ma.masked_array(np.zeros((4, 5), np.float32), mask=False)

    for transform, word in [
        (Affine.shear(10.0, 0.0) @ Affine.scale(1.0, -1.0), "sheared"),
        (Affine.scale(1.0, 1.0), "mirrored"),  # a south-up raster
        (Affine.rotation(20.0) @ Affine.scale(-1.0, -1.0), "mirrored"),
        (Affine.scale(0.0, -1.0), "length"),
    ]:
        with pytest.raises(axel.DemError, match=word) as info:
            axel.Dem.from_rasterio(Grid(transform))
        assert info.value.name == "transform"


def test_to_xarray_has_the_coordinates_in_metres():
    xr = peer("xarray")
    mask = np.zeros((4, 5), bool)
    mask[2, 3] = True
    dem = axel.Dem(np.arange(20.0).reshape(4, 5), cell_x_m=2.0, cell_y_m=0.5, origin_m=(10.0, 100.0), nodata=mask)
    da = dem.to_xarray()
    assert isinstance(da, xr.DataArray) and da.dims == ("y", "x") and da.attrs["units"] == "m"
    np.testing.assert_array_equal(da["x"].values, 10.0 + 2.0 * np.arange(5))
    np.testing.assert_array_equal(da["y"].values, 100.0 + 0.5 * np.arange(4))
    assert np.isnan(da.sel(x=16.0, y=101.0).item())
    assert da.sel(x=12.0, y=100.5).item() == 6.0


def test_a_geographic_dataset_is_refused_by_from_rasterio_and_read_resampled(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import from_origin

    # A smooth field on a lunar lon/lat grid (0.001° cells, about 30 m on the Moon).
    rows, cols = 40, 50
    lon0, lat0, step = 10.0, -20.0, 0.001  # north-west corner
    ii, jj = np.mgrid[0:rows, 0:cols]
    heights = (100.0 + 3.0 * jj - 2.0 * ii).astype(np.float32)  # linear in lon and lat
    path = tmp_path / "geo.tif"
    moon = "+proj=longlat +R=1737400 +no_defs"
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=cols, count=1,
                       dtype="float32", transform=from_origin(lon0, lat0, step, step),
                       crs=moon) as ds:
        ds.write(heights, 1)
    with rasterio.open(path) as ds:
        assert ds.crs.is_geographic
        # Degrees would be taken for metres: refused, naming the way that resamples.
        with pytest.raises(axel.DemError, match="geographic") as info:
            axel.Dem.from_rasterio(ds)
        assert "Dem.read" in str(info.value)
        lon_c, lat_c = ds.xy(rows // 2, cols // 2)  # centre of the middle pixel, degrees
    dem = axel.Dem.read(path, body_radius_m=1_737_400.0, resample_cell_m=20.0)
    assert dem.map_frame["kind"] == "geographic"
    assert (dem.cell_x_m, dem.cell_y_m) == (20.0, 20.0)
    # Where the resampled grid puts that pixel centre, and the height there: the field is
    # linear in (column, row), so bilinear resampling reproduces it to float32 rounding.
    x, y = dem.map_to_dem((lon_c, lat_c))
    c = round((x - dem.origin_m[0]) / dem.cell_x_m)
    r = round((y - dem.origin_m[1]) / dem.cell_y_m)
    lon, lat = dem.dem_to_map((dem.origin_m[0] + c * dem.cell_x_m, dem.origin_m[1] + r * dem.cell_y_m))
    col = (lon - lon0) / step - 0.5
    row = (lat0 - lat) / step - 0.5
    assert abs(col - cols // 2) < 1.0 and abs(row - rows // 2) < 1.0  # within a source cell
    expected = 100.0 + 3.0 * col - 2.0 * row
    assert dem.heights[r, c] == pytest.approx(expected, abs=1e-3)
