import numpy as np
import pytest

import axel


def test_dem_from_numpy_round_trips_through_every_format(tmp_path):
    rng = np.random.default_rng(1)
    heights = rng.normal(0.0, 5.0, size=(30, 40)).astype(np.float32)
    dem = axel.Dem(heights, cell_x_m=2.0)
    assert dem.shape == (30, 40)
    assert dem.cell_y_m == 2.0
    for name in ("g.tif", "g.asc", "g.npy"):
        path = tmp_path / name
        dem.write(str(path))
        back = axel.Dem.read(str(path))
        np.testing.assert_allclose(back.heights, heights, rtol=0, atol=1e-5 if name.endswith(".asc") else 0)


def test_nodata_is_nan_in_numpy_and_counted():
    heights = np.arange(12, dtype=np.float32).reshape(3, 4)
    mask = np.zeros((3, 4), dtype=bool)
    mask[1, 2] = True
    dem = axel.Dem(heights, nodata=mask)
    assert dem.nodata_count == 1
    assert np.isnan(dem.heights[1, 2])
    assert dem.heights[2, 3] == 11


def test_bad_input_raises_terrain_error():
    with pytest.raises(axel.TerrainError):
        axel.Dem(np.zeros((0, 3), dtype=np.float32))
    with pytest.raises(axel.TerrainError):
        axel.Dem(np.array([[0.0, np.inf]], dtype=np.float32))
    with pytest.raises(axel.TerrainError, match="nonexistent"):
        axel.Dem.read("/nonexistent/dem.tif")


def test_planes_of_an_inclined_plane_match_numpy():
    # z = -tan(30 deg) * y: every row's plane has slope -30 degrees (Definition 4.4's alpha).
    rows, cols = 50, 20
    y = np.arange(rows, dtype=np.float64)[:, None] * np.ones((1, cols))
    heights = (-np.tan(np.radians(30.0)) * y).astype(np.float32)
    model = axel.TerrainModel(axel.Dem(heights), max_tether_free_slope_deg=20.0)
    assert len(model) == rows
    np.testing.assert_allclose(np.degrees(model.slopes_rad), -30.0, atol=1e-3)
    assert model.tether_demand.all()


def test_synthetic_wall_is_deterministic():
    a = axel.synthetic_wall(seed=5, width_m=50.0, length_m=300.0)
    b = axel.synthetic_wall(seed=5, width_m=50.0, length_m=300.0)
    c = axel.synthetic_wall(seed=6, width_m=50.0, length_m=300.0)
    assert a.shape == (300, 50)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)


def test_float64_heights_are_accepted_and_stored_as_float32():
    heights = np.linspace(0.0, 1.0, 12).reshape(3, 4)  # float64, as numpy makes them
    dem = axel.Dem(heights)
    assert dem.heights.dtype == np.float32
    np.testing.assert_array_equal(dem.heights, heights.astype(np.float32))
    # Any 2-D numeric array: integers and float16 go through float64.
    ints = np.arange(12, dtype=np.int64).reshape(3, 4)
    np.testing.assert_array_equal(axel.Dem(ints).heights, ints.astype(np.float32))
    with pytest.raises(ValueError, match="heights"):
        axel.Dem(np.array([["a", "b"], ["c", "d"]]))
