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


def test_from_rasterio_refuses_a_rotated_grid():
    peer("rasterio")
    from affine import Affine

    class Rotated:
        transform = Affine.rotation(10.0) @ Affine.scale(1.0, -1.0)

    with pytest.raises(ValueError, match="rotated"):
        axel.Dem.from_rasterio(Rotated())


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
