"""One package: submodules mirroring the crates, the old top-level names, docstrings on every
public name, numpy in (any 2-D array-like) and out, None instead of sentinels."""

import inspect
import pydoc

import numpy as np
import pytest

import axel

SUBMODULES = ["terrain", "dyn", "plan", "hw", "errors", "sweep"]


def test_submodules_mirror_the_crates_and_the_top_level_names_still_work():
    for name in SUBMODULES:
        module = getattr(axel, name)
        assert module.__name__ == f"axel.{name}"
        for public in module.__all__:
            assert hasattr(module, public), (name, public)
    assert axel.terrain.Dem is axel.Dem and axel.dyn.Rover is axel.Rover
    assert axel.plan.Planner is axel.Planner and axel.hw.SimRover is axel._axel.SimRover
    # axel.plan is the module and, called, the plan function users had before.
    assert callable(axel.plan) and axel.plan.plan is axel._axel.plan


def test_every_public_name_has_a_docstring():
    missing = []
    for name in SUBMODULES + ["plot"]:
        module = getattr(axel, name)
        assert module.__doc__ and len(module.__doc__) > 80, name
        for public in getattr(module, "__all__", []):
            obj = getattr(module, public)
            if not inspect.getdoc(obj):
                missing.append(f"axel.{name}.{public}")
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if not inspect.getdoc(member):
                        missing.append(f"axel.{name}.{public}.{attr}")
    assert not missing, missing


def test_help_of_axel_plan_reads_well():
    text = pydoc.render_doc(axel.plan, renderer=pydoc.plaintext)
    for word in ["Planner", "InfeasiblePlan", "progress", "pickles", "Dask"]:
        assert word in text, word


def test_help_of_axel_terrain_reads_well():
    text = pydoc.render_doc(axel.terrain, renderer=pydoc.plaintext)
    for word in ["detect_obstacles_streaming", "StreamedObstacles", "band_rows", "memory_budget_mb",
                 "labels_out", "progress", "Ctrl-C", "rotated", "from_rasterio", "DemError"]:
        assert word in text, word


def test_dems_from_any_2d_array_like():
    base = np.arange(12, dtype=np.float64).reshape(3, 4)
    want = base.astype(np.float32)
    for like in [
        base,
        base.astype(np.float32),
        base.astype(np.float16),
        base.astype(np.int32),
        base.tolist(),
        np.asfortranarray(base),
        np.arange(24, dtype=np.float64).reshape(3, 8)[:, ::2] / 2.0 * 0 + base,  # strided view
    ]:
        np.testing.assert_array_equal(axel.Dem(like).heights, want)
    # An unaligned buffer (what pickle protocol 5 can hand back) is read, not a panic.
    raw = np.zeros(12 * 8 + 1, dtype=np.uint8)
    unaligned = np.frombuffer(raw.data, dtype=np.float64, count=12, offset=1).reshape(3, 4)
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(axel.Dem(unaligned).heights, np.zeros((3, 4), np.float32))
    dem = axel.Dem(base, cell_x_m=2.0, cell_y_m=3.0, origin_m=(100.0, -50.0))
    assert (dem.cell_x_m, dem.cell_y_m, dem.origin_m) == (2.0, 3.0, (100.0, -50.0))


def test_labels_are_made_once_and_read_only():
    dem = axel.synthetic_wall(width_m=120.0, length_m=300.0)
    found = axel.detect_obstacles(dem)
    a, b = found.labels, found.labels
    assert a is b and a.shape == dem.shape and a.dtype == np.uint32
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1


def test_btm_neighbours_are_masked_where_there_is_none():
    # Brute force: the neighbour across edge k (opposite vertex k) shares that edge's two
    # vertices; a boundary edge is shared by no other triangle.
    outer = np.array([[0.0, 0.0], [40.0, 0.0], [40.0, 30.0], [0.0, 30.0]])
    hole = np.array([[10.0, 10.0], [20.0, 10.0], [20.0, 20.0], [10.0, 20.0]])
    btm = axel.Region(outer, [hole]).triangulate()
    tris, nbrs = btm.triangles, btm.neighbors
    assert isinstance(nbrs, np.ma.MaskedArray) and nbrs.shape == tris.shape
    for t, tri in enumerate(tris):
        for k in range(3):
            edge = {int(tri[(k + 1) % 3]), int(tri[(k + 2) % 3])}
            others = [u for u, o in enumerate(tris) if u != t and edge <= set(map(int, o))]
            if others:
                assert not nbrs.mask[t, k] and int(nbrs[t, k]) == others[0]
            else:
                assert nbrs.mask[t, k]
    assert nbrs.mask.any() and not nbrs.mask.all()
    assert btm.locate((-5.0, 5.0)) is None


def test_paths_are_n_by_2_arrays_and_units_are_suffixed():
    dem = axel.synthetic_wall(width_m=300.0, length_m=900.0)
    p = axel.Planner(dem).plan((150.0, 120.0), (140.0, 850.0))
    for arr in (p.descent, p.ascent, p.shp, p.intermediate_anchors):
        assert arr.ndim == 2 and arr.shape[1] == 2 and arr.dtype == np.float64
    traj = axel.simulate(axel.Rover("axel1"), seconds=0.02, dt=1e-3)
    assert {"time_s", "tension_n", "tether_length_m", "forces_n", "normal_n", "q", "qd", "slip", "events"} == set(traj)
    rover = axel.Rover("axel2")
    for name in ["total_mass_kg", "weight_n", "wheel_radius_m", "caster_length_m", "tether_rating_n", "gravity_m_s2"]:
        assert getattr(rover, name) > 0, name
    assert len(axel.hw.SimRover().drive_velocities_rad_s) == 4


def test_heights_are_a_read_only_view_without_a_copy():
    dem = axel.Dem(np.arange(12.0).reshape(3, 4))
    a, b = dem.heights, dem.heights
    assert np.shares_memory(a, b)  # both views of the DEM's own storage
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 5.0
    with pytest.raises(ValueError):
        a.setflags(write=True)  # the storage belongs to the DEM, not to numpy
    del dem
    np.testing.assert_array_equal(a, np.arange(12.0, dtype=np.float32).reshape(3, 4))  # kept alive
    mask = np.zeros((3, 4), bool)
    mask[0, 1] = True
    holed = axel.Dem(np.arange(12.0).reshape(3, 4), nodata=mask)
    assert np.isnan(holed.heights[0, 1]) and not holed.heights.flags.writeable
