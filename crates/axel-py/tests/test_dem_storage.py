"""DEMs from numpy: copied unless the caller lends the array (`lend=True`, a promise never
to write to it again), the heights handed back read-only for good, and a pickled Dem keeping
its whole georeference."""

import gc
import json
import pickle

import numpy as np
import pytest

import axel
from conftest import peer


def rss_bytes():
    """Resident memory of this process, bytes (Linux /proc)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def plan_json(dem):
    """The whole plan of one anchor/goal pair on `dem` less its stage timings (wall-clock)."""
    doc = json.loads(axel.Planner(dem, mu=0.3).plan((150.0, 40.0), (160.0, 700.0)).to_json())
    del doc["timings"]
    return doc


def test_a_dem_copies_the_array_so_writing_to_it_changes_neither_the_dem_nor_a_plan():
    wall = axel.synthetic_wall(width_m=300.0, length_m=900.0).heights
    a = np.array(wall, dtype=np.float32)  # C order, aligned, owning its memory
    pristine = a.copy()
    dem = axel.Dem(a)
    planner = axel.Planner(dem, mu=0.3)
    before = planner.plan((150.0, 40.0), (160.0, 700.0)).to_json()
    # The array is the caller's: writable, and written (as anyone might, even after making it
    # writable again): a 3 m box in the path.
    a.flags.writeable = True
    a[0, 0] = 5.0
    a[300:320, 140:175] += 3.0
    np.testing.assert_array_equal(dem.heights, pristine)
    assert not dem.shares_heights and not np.shares_memory(dem.heights, a)
    # Neither a planner built before nor one built after sees the write: both plan as on a copy.
    want = plan_json(axel.Dem(pristine.copy()))
    got_before = json.loads(before)
    del got_before["timings"]
    assert got_before == want
    assert plan_json(dem) == want
    again = json.loads(planner.plan((150.0, 40.0), (160.0, 700.0)).to_json())
    del again["timings"]
    assert again == want
    # And the write does change a plan: the comparison can see one.
    assert plan_json(axel.Dem(a)) != want


def _holed():
    mask = np.zeros((3, 4), bool)
    mask[1, 2] = True
    return axel.Dem(np.arange(12, dtype=np.float32).reshape(3, 4), nodata=mask)


@pytest.mark.parametrize(
    "view",
    [
        lambda: axel.Dem(np.arange(12, dtype=np.float32).reshape(3, 4)).heights,
        lambda: axel.Dem(np.arange(12, dtype=np.float32).reshape(3, 4).copy(), lend=True).heights,
        lambda: _holed().heights,
        lambda: axel.detect_obstacles(axel.synthetic_wall(width_m=100.0, length_m=200.0)).labels,
    ],
    ids=["copied", "lent", "no-data", "obstacle-labels"],
)
def test_arrays_handed_back_read_only_cannot_be_made_writable(view):
    arr = view()
    assert not arr.flags.writeable
    with pytest.raises(ValueError):
        arr.flags.writeable = True
    with pytest.raises(ValueError):
        arr.setflags(write=True)
    with pytest.raises(ValueError, match="read-only"):
        arr[0, 0] = 1


def test_lend_true_lends_the_array_without_a_copy_and_makes_it_read_only():
    arr = np.random.default_rng(3).normal(size=(60, 80)).astype(np.float32)
    keep = arr.copy()
    dem = axel.Dem(arr, cell_x_m=2.0, lend=True)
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
    # An array already lent (read-only, owning its memory) may be lent again.
    twice = keep.copy()
    first, second = axel.Dem(twice, lend=True), axel.Dem(twice, lend=True)
    assert first.shares_heights and second.shares_heights and not twice.flags.writeable
    assert np.shares_memory(first.heights, second.heights)


def test_lending_a_large_array_costs_no_memory_and_copying_does():
    arr = np.ones((4096, 4096), np.float32)  # 64 MiB, touched
    size = arr.nbytes
    before = rss_bytes()
    lent = axel.Dem(arr, lend=True)
    lent_cost = rss_bytes() - before
    before = rss_bytes()
    copied = axel.Dem(np.ones((4096, 4096), np.float32))
    copy_cost = rss_bytes() - before
    assert lent.shares_heights and not copied.shares_heights
    assert lent_cost < size // 8, lent_cost
    # The copy: the argument (64 MiB) is freed after the call, the DEM's own 64 MiB stays.
    assert copy_cost > size // 2, copy_cost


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
        lambda b: np.frombuffer(b.astype(np.float32).tobytes(), np.float32).reshape(3, 4),
    ],
    ids=["float64", "fortran", "strided", "view", "big-endian", "int16", "list", "read-only-buffer"],
)
def test_other_dtypes_and_layouts_are_copied_and_left_alone_and_cannot_be_lent(make):
    base = np.arange(12.0).reshape(3, 4)
    like = make(base)
    writable = isinstance(like, np.ndarray) and like.flags.writeable
    dem = axel.Dem(like)
    assert not dem.shares_heights
    np.testing.assert_array_equal(dem.heights, base.astype(np.float32))
    if isinstance(like, np.ndarray):
        assert not np.shares_memory(dem.heights, like)
        assert like.flags.writeable == writable  # untouched
    with pytest.raises(ValueError, match="heights cannot be lent"):
        axel.Dem(like, lend=True)
    if isinstance(like, np.ndarray):
        assert like.flags.writeable == writable  # untouched


def test_a_refused_array_is_writable_again_and_holes_may_hold_nan():
    bad = np.zeros((3, 4), np.float32)
    bad[1, 2] = np.nan
    for lend in [False, True]:
        with pytest.raises(axel.TerrainError, match="row 1"):
            axel.Dem(bad, lend=lend)
        assert bad.flags.writeable
        with pytest.raises(ValueError, match="shape"):
            axel.Dem(bad, nodata=np.zeros((2, 2), bool), lend=lend)
        assert bad.flags.writeable
    mask = np.isnan(bad)
    holed = axel.Dem(bad, nodata=mask, lend=True)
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
                    map_frame=frame, lend=True)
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


def test_a_npy_takes_the_cell_size_given_and_warns_when_it_has_none(tmp_path):
    # numpy's own writer, its default dtype (float64): a file that places its grid nowhere.
    z = np.random.default_rng(11).normal(-50.0, 4.0, size=(15, 22))
    path = tmp_path / "heights.npy"
    np.save(path, z)
    dem = axel.Dem.read(path, dem_cell_m=5.0)
    assert (dem.cell_x_m, dem.cell_y_m, dem.origin_m) == (5.0, 5.0, (0.0, 0.0))
    np.testing.assert_array_equal(dem.heights, z.astype(np.float32))
    # The same array handed over in memory with the same cells is the same grid.
    same_dem(dem, axel.Dem(z, 5.0), CELLS)
    # A window in the given metres: x 20 .. 60 m, y 10 .. 40 m (map N = -y).
    part = axel.Dem.read(path, dem_cell_m=5.0, window=(20.0, -40.0, 60.0, -10.0))
    c0, r0 = round(part.origin_m[0] / 5.0), round(part.origin_m[1] / 5.0)
    np.testing.assert_array_equal(
        part.heights, z[r0:r0 + part.height, c0:c0 + part.width].astype(np.float32))
    assert abs(part.origin_m[0] - 20.0) <= 5.0 and abs(part.origin_m[1] - 10.0) <= 5.0
    with pytest.warns(UserWarning, match="gives no cell size: read with 1 m cells"):
        bare = axel.Dem.read(path)
    assert (bare.cell_x_m, bare.cell_y_m) == (1.0, 1.0)


def test_a_cell_size_for_a_file_with_its_own_is_refused_by_name(tmp_path):
    path = tmp_path / "placed.tif"
    axel.Dem(np.zeros((6, 8), np.float32), 2.0).write(path)
    with pytest.raises(axel.DemError) as err:
        axel.Dem.read(path, dem_cell_m=5.0)
    assert err.value.kind == "CellGivenTwice"
    assert (err.value.cell_x_m, err.value.cell_y_m) == (2.0, 2.0)
    assert "placed.tif gives its own cells (2 x 2 m)" in str(err.value)
