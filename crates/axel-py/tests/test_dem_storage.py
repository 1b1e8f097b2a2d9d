"""DEMs from numpy without a copy where the layout allows (and a copy otherwise), and a
pickled Dem keeping its whole georeference."""

import gc
import pickle

import numpy as np
import pytest

import axel
from conftest import peer


def rss_bytes():
    """Resident memory of this process, bytes (Linux /proc)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def test_a_float32_array_is_lent_without_a_copy_and_made_read_only():
    arr = np.random.default_rng(3).normal(size=(60, 80)).astype(np.float32)
    keep = arr.copy()
    dem = axel.Dem(arr, cell_x_m=2.0)
    assert dem.shares_heights
    assert np.shares_memory(dem.heights, arr)
    assert dem.heights.ctypes.data == arr.ctypes.data
    assert not arr.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        arr[0, 0] = 1.0
    del arr
    gc.collect()
    np.testing.assert_array_equal(dem.heights, keep)  # the DEM keeps the memory alive
    # A lent array works like any other DEM.
    model = axel.TerrainModel(dem)
    assert len(model) == 60
    assert axel.Dem(keep, cell_x_m=2.0, copy=True).shares_heights is False


def test_lending_a_large_array_costs_no_memory_and_copying_does():
    arr = np.ones((4096, 4096), np.float32)  # 64 MiB, touched
    size = arr.nbytes
    before = rss_bytes()
    lent = axel.Dem(arr)
    lent_cost = rss_bytes() - before
    before = rss_bytes()
    copied = axel.Dem(np.ones((4096, 4096), np.float32), copy=True)
    copy_cost = rss_bytes() - before
    assert lent.shares_heights and not copied.shares_heights
    assert lent_cost < size // 8, lent_cost
    # The copy: the argument (64 MiB) is freed after the call, the DEM's own 64 MiB stays.
    assert copy_cost > size // 2, copy_cost


def test_copy_true_leaves_the_array_writable_and_the_dem_unchanged():
    arr = np.arange(12, dtype=np.float32).reshape(3, 4).copy()
    dem = axel.Dem(arr, copy=True)
    assert not dem.shares_heights and arr.flags.writeable
    arr[0, 0] = 100.0
    assert dem.heights[0, 0] == 0.0


@pytest.mark.parametrize(
    "make",
    [
        lambda b: b,  # float64
        lambda b: np.asfortranarray(b.astype(np.float32)),
        lambda b: np.repeat(b.astype(np.float32), 2, axis=1)[:, ::2],  # strided view
        lambda b: b.astype(np.float32).ravel().reshape(3, 4),  # a view of another array
        lambda b: b.astype(">f4"),  # big-endian float32
        lambda b: b.astype(np.int16),
        lambda b: b.tolist(),
        lambda b: np.require(b.astype(np.float32), requirements="O"),  # read-only below
    ],
    ids=["float64", "fortran", "strided", "view", "big-endian", "int16", "list", "read-only"],
)
def test_other_dtypes_and_layouts_are_copied_and_left_alone(make):
    base = np.arange(12.0).reshape(3, 4)
    like = make(base)
    if isinstance(like, np.ndarray) and like.flags.owndata and like.dtype == np.float32:
        like.setflags(write=False)
    writable = isinstance(like, np.ndarray) and like.flags.writeable
    dem = axel.Dem(like)
    assert not dem.shares_heights
    np.testing.assert_array_equal(dem.heights, base.astype(np.float32))
    if isinstance(like, np.ndarray):
        assert not np.shares_memory(dem.heights, like)
        assert like.flags.writeable == writable  # untouched


def test_a_refused_array_is_writable_again_and_holes_may_hold_nan():
    bad = np.zeros((3, 4), np.float32)
    bad[1, 2] = np.nan
    with pytest.raises(axel.TerrainError, match="row 1"):
        axel.Dem(bad)
    assert bad.flags.writeable
    with pytest.raises(ValueError, match="shape"):
        axel.Dem(bad, nodata=np.zeros((2, 2), bool))
    assert bad.flags.writeable
    mask = np.isnan(bad)
    holed = axel.Dem(bad, nodata=mask)
    assert holed.shares_heights and holed.nodata_count == 1
    assert np.isnan(holed.heights[1, 2]) and holed.heights[2, 3] == 0.0


def round_trip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def same_dem(a, b, cells):
    np.testing.assert_array_equal(a.heights, b.heights)
    assert (a.shape, a.cell_x_m, a.cell_y_m, a.origin_m, a.nodata_count) == (
        b.shape, b.cell_x_m, b.cell_y_m, b.origin_m, b.nodata_count)
    assert a.map_frame == b.map_frame
    for col, row in cells:
        p = (a.origin_m[0] + col * a.cell_x_m, a.origin_m[1] + row * a.cell_y_m)
        assert a.dem_to_map(p) == b.dem_to_map(p)
        m = a.dem_to_map(p)
        assert a.map_to_dem(m) == b.map_to_dem(m)


CELLS = [(0, 0), (7, 3), (19, 11), (5, 11)]


def test_a_rotated_geotiff_keeps_its_frame_through_pickle(tmp_path):
    rasterio = peer("rasterio")
    from rasterio.transform import Affine

    heights = np.random.default_rng(5).normal(0.0, 3.0, size=(12, 20)).astype(np.float32)
    t = Affine.translation(512_000.0, 4_100_000.0) @ Affine.rotation(30.0) @ Affine.scale(2.0, -2.0)
    path = tmp_path / "rotated.tif"
    with rasterio.open(path, "w", driver="GTiff", height=12, width=20, count=1, dtype="float32",
                       crs="EPSG:32611", transform=t) as out:
        out.write(heights, 1)
    dem = axel.Dem.read(str(path))
    frame = dem.map_frame
    assert frame["kind"] == "affine" and frame["y_axis_map"] != (0.0, -1.0)
    # rasterio's transform is the oracle for where each cell's centre lies on the map.
    for col, row in CELLS:
        want = t @ (col + 0.5, row + 0.5)
        got = dem.dem_to_map((dem.origin_m[0] + col * dem.cell_x_m, dem.origin_m[1] + row * dem.cell_y_m))
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    back = round_trip(dem)
    same_dem(back, dem, CELLS)
    # And a rotated DEM made from numpy with that frame, with holes, lent without a copy.
    mask = np.zeros((12, 20), bool)
    mask[4, 4] = True
    made = axel.Dem(heights.copy(), cell_x_m=2.0, cell_y_m=2.0, origin_m=dem.origin_m, nodata=mask,
                    map_frame=frame)
    assert made.shares_heights
    same_dem(round_trip(made), made, CELLS)


def test_a_geographic_dem_keeps_its_projection_through_pickle():
    lat0, lon0, radius = np.radians(-89.9), np.radians(123.4), 1_737_400.0
    frame = {"kind": "geographic", "lat0_rad": lat0, "lon0_rad": lon0, "radius_m": radius}
    dem = axel.Dem(np.zeros((12, 20)), cell_x_m=5.0, origin_m=(-50.0, -30.0), map_frame=frame)
    assert dem.map_frame == frame
    # The projection's centre is the DEM frame's (0, 0).
    np.testing.assert_allclose(dem.dem_to_map((0.0, 0.0)), (np.degrees(lon0), np.degrees(lat0)), atol=1e-9)
    back = round_trip(dem)
    same_dem(back, dem, CELLS)


def test_bad_map_frames_are_refused_by_name():
    z = np.zeros((3, 4))
    with pytest.raises(ValueError, match="kind"):
        axel.Dem(z, map_frame={"kind": "polar"})
    with pytest.raises(ValueError, match="y_axis_map"):
        axel.Dem(z, map_frame={"kind": "affine", "origin_map": (0, 0), "x_axis_map": (1, 0)})
    with pytest.raises(ValueError, match="orthogonal"):
        axel.Dem(z, map_frame={"kind": "affine", "origin_map": (0, 0), "x_axis_map": (1, 0),
                                "y_axis_map": (0.6, -0.8)})
    with pytest.raises(ValueError, match="handedness"):
        axel.Dem(z, map_frame={"kind": "affine", "origin_map": (0, 0), "x_axis_map": (1, 0),
                                "y_axis_map": (0, 1)})
    with pytest.raises(axel.TerrainError, match="radius"):
        axel.Dem(z, map_frame={"kind": "geographic", "lat0_rad": 0.0, "lon0_rad": 0.0, "radius_m": -1.0})
