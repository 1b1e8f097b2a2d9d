"""Streaming detection from Python: a DEM file read band by band gives the obstacle table,
counts and labels of the in-memory ``detect_obstacles`` on the same file; progress is
reported per band and Ctrl-C stops it; bad paths and arguments raise the package's
exceptions."""

import _thread
import threading
import time

import numpy as np
import pytest

import axel
from conftest import peer

WIDTH_M = 240.0


@pytest.fixture(scope="module")
def wall():
    """A strip of the synthetic wall across the crest: obstacles crossing band seams."""
    return axel.synthetic_wall(width_m=WIDTH_M, length_m=1400.0).window(0, 700, 240, 600)


def same_table(streamed, in_memory):
    a, b = streamed.obstacles, in_memory.obstacles
    assert a.columns == b.columns and len(a) == len(b) == len(in_memory)
    for key in b.columns:
        # Bit for bit: the streaming run adds the same numbers in the same order.
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        assert a[key].dtype == b[key].dtype, key
    assert len(streamed) == len(in_memory)
    assert (streamed.positive, streamed.negative) == (in_memory.positive, in_memory.negative)
    assert streamed.obstacle_cells == int((in_memory.labels > 0).sum())


@pytest.mark.parametrize("suffix", [".tif", ".npy", ".asc"])
def test_streamed_table_equals_the_in_memory_detection_of_the_same_file(wall, tmp_path, suffix):
    path = tmp_path / f"wall{suffix}"
    if suffix == ".npy":
        # Written by numpy itself: a plain float32 array, read as 1 m cells.
        np.save(path, wall.heights)
    else:
        wall.write(path)
    in_memory = axel.detect_obstacles(axel.Dem.read(path))
    assert len(in_memory) > 20 and in_memory.positive and in_memory.negative
    # Some obstacle crosses a seam of 96-row bands.
    t = in_memory.obstacles
    assert (t["row_min"] // 96 != t["row_max"] // 96).any()
    for band_rows in [96, 200, 10_000]:
        streamed = axel.terrain.detect_obstacles_streaming(path, band_rows=band_rows)
        same_table(streamed, in_memory)
        assert streamed.bands == -(-600 // streamed.band_rows)
        assert streamed.band_rows == -(-band_rows // 96) * 96
        assert streamed.shape == (600, 240) and streamed.labels_path is None
    assert streamed.stats["pair_components"] == streamed.pair_components > len(streamed)
    assert (streamed.cell_x_m, streamed.cell_y_m) == (1.0, 1.0)


def test_other_detection_parameters_and_a_georeference_carry_through(wall, tmp_path):
    path = tmp_path / "wall.tif"
    dem = axel.Dem(wall.heights.copy(), origin_m=(500.0, -4000.0))
    dem.write(path)
    in_memory = axel.detect_obstacles(axel.Dem.read(path), 0.3, 2.0, 35.0)
    streamed = axel.detect_obstacles_streaming(path, 0.3, 2.0, 35.0, band_rows=96)
    same_table(streamed, in_memory)
    assert len(streamed) != len(axel.detect_obstacles_streaming(path, band_rows=96))
    assert streamed.origin_m == (500.0, -4000.0)
    assert streamed.map_frame == axel.Dem.read(path).map_frame


def test_streamed_obstacles_pickle_whole(wall, tmp_path):
    import pickle

    path = tmp_path / "wall.tif"
    labels = tmp_path / "labels.tif"
    axel.Dem(wall.heights.copy(), origin_m=(500.0, -4000.0)).write(path)
    streamed = axel.detect_obstacles_streaming(path, 0.3, 2.0, 35.0, band_rows=96, labels_out=labels)
    back = pickle.loads(pickle.dumps(streamed))
    same_table(back, axel.detect_obstacles(axel.Dem.read(path), 0.3, 2.0, 35.0))
    for attr in ["shape", "cell_x_m", "cell_y_m", "origin_m", "map_frame", "bands", "band_rows",
                 "pass_seconds", "labels_path", "stats", "pair_components", "obstacle_cells"]:
        assert getattr(back, attr) == getattr(streamed, attr), attr


def test_labels_written_band_by_band_equal_the_in_memory_labels(wall, tmp_path):
    rasterio = peer("rasterio")
    path = tmp_path / "wall.tif"
    wall.write(path)
    out = tmp_path / "labels.tif"
    streamed = axel.detect_obstacles_streaming(path, band_rows=96, labels_out=out)
    assert streamed.labels_path == out
    in_memory = axel.detect_obstacles(axel.Dem.read(path))
    # rasterio (GDAL) reads the labels file: the oracle for what was written.
    with rasterio.open(out) as ds:
        assert ds.dtypes[0] == "uint32"
        labels = ds.read(1)
    np.testing.assert_array_equal(labels, in_memory.labels)


def test_a_memory_budget_picks_the_bands(wall, tmp_path):
    path = tmp_path / "wall.tif"
    wall.write(path)
    whole = axel.detect_obstacles(axel.Dem.read(path))
    # 240 × 600 points: the mask alone is 0.14 MB; a big budget takes one band of all rows.
    roomy = axel.detect_obstacles_streaming(path, memory_budget_mb=64.0)
    assert roomy.bands == 1
    # A tight one: the mask (144 000 B) and bands of heights + labels (9 B per point of
    # width 240, halo of a few rows) — fewer rows per band, the same table.
    tight = axel.detect_obstacles_streaming(path, memory_budget_mb=0.6)
    assert 1 < tight.bands < 7
    mb = 1 << 20
    assert 600 * 240 + 240 * tight.band_rows * 9 <= 0.6 * mb
    same_table(tight, whole)
    with pytest.raises(axel.DemError, match="memory_budget_mb") as info:
        axel.detect_obstacles_streaming(path, memory_budget_mb=0.1)
    assert info.value.name == "memory_budget_mb"


def fractions(events):
    out = []
    for stage, done, total in events:
        if stage == "obstacles":
            assert total is not None and total > 0
            out.append(done / total)
    return out


def test_progress_is_monotone_in_0_1_and_reaches_1(wall, tmp_path):
    path = tmp_path / "wall.tif"
    wall.write(path)
    events = []
    streamed = axel.detect_obstacles_streaming(path, band_rows=200, progress=lambda *e: events.append(e))
    fs = fractions(events)
    assert fs[0] == 0.0 and fs[-1] == 1.0, fs
    assert all(0.0 <= f <= 1.0 for f in fs) and all(a <= b for a, b in zip(fs, fs[1:])), fs
    # 600 rows in bands of 288: 3 bands in each of three passes, 7 scan bands of 96 rows,
    # one step for bridging, filling and grouping; each reported, after the (0, total).
    assert len(fs) == 1 + 3 * 3 + 7 + 1
    assert events[-1] == ("done", 1, 1)
    assert len(streamed) == len(axel.detect_obstacles_streaming(path, band_rows=200))


def cpu_while_idle(seconds):
    c0 = time.process_time()
    time.sleep(seconds)
    return time.process_time() - c0


@pytest.fixture(scope="module")
def long_file(tmp_path_factory):
    """A strip whose streaming detection takes about 4 s here."""
    d = tmp_path_factory.mktemp("long")
    probe = d / "probe.tif"
    axel.synthetic_wall(width_m=300.0, length_m=900.0).write(probe)
    t0 = time.monotonic()
    axel.detect_obstacles_streaming(probe)
    per_m = max(time.monotonic() - t0, 1e-3) / 900.0
    path = d / "long.tif"
    axel.synthetic_wall(width_m=300.0, length_m=min(4.0 / per_m, 60_000.0)).write(path)
    return path


@pytest.mark.parametrize("how", ["sigint", "callback raises"])
def test_ctrl_c_stops_the_streaming_run_mid_way(long_file, tmp_path, how):
    seen, interrupted = [], []
    out = tmp_path / "labels.tif"

    def sigint():
        interrupted.append(time.monotonic())
        _thread.interrupt_main()

    timer = threading.Timer(0.3, sigint)

    def progress(stage, done, total):
        if stage == "obstacles":
            seen.append(done / total)
            if how == "sigint" and len(seen) == 1:
                timer.start()
            if how == "callback raises" and done / total >= 0.1:
                interrupted.append(time.monotonic())
                raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        axel.detect_obstacles_streaming(long_file, band_rows=96, labels_out=out, progress=progress)
    returned = time.monotonic()
    if how == "sigint":
        timer.join()
    assert seen and seen[-1] < 0.9, seen
    assert returned - interrupted[0] < 1.0, (returned - interrupted[0], seen[-1])
    # The job's thread stopped too (a band is tens of ms), and left no labels file.
    time.sleep(0.3)
    assert cpu_while_idle(1.0) < 0.15
    assert not out.exists()


def test_bad_paths_and_arguments_raise_the_package_errors(wall, tmp_path):
    path = tmp_path / "wall.tif"
    wall.write(path)
    with pytest.raises(FileNotFoundError) as info:
        axel.detect_obstacles_streaming(tmp_path / "missing.tif")
    assert isinstance(info.value, axel.DemError) and info.value.path == str(tmp_path / "missing.tif")
    bad = tmp_path / "not_a_dem.tif"
    bad.write_bytes(b"this is no TIFF at all")
    with pytest.raises(axel.DemError) as info:
        axel.detect_obstacles_streaming(bad)
    assert info.value.path == str(bad)
    with pytest.raises(axel.DemError):
        axel.detect_obstacles_streaming(tmp_path / "dem.xyz")
    with pytest.raises(axel.DemError):
        axel.detect_obstacles_streaming(tmp_path)  # a directory
    calls = {
        "h_min NaN": lambda: axel.detect_obstacles_streaming(path, h_min_m=float("nan")),
        "h_max below h_min": lambda: axel.detect_obstacles_streaming(path, 1.0, 0.5),
        "theta 90": lambda: axel.detect_obstacles_streaming(path, theta_max_deg=90.0),
        "band_rows 0": lambda: axel.detect_obstacles_streaming(path, band_rows=0),
        "band_rows negative": lambda: axel.detect_obstacles_streaming(path, band_rows=-5),
        "budget NaN": lambda: axel.detect_obstacles_streaming(path, memory_budget_mb=float("nan")),
        "budget negative": lambda: axel.detect_obstacles_streaming(path, memory_budget_mb=-1.0),
        "both": lambda: axel.detect_obstacles_streaming(path, band_rows=96, memory_budget_mb=10.0),
        "progress": lambda: axel.detect_obstacles_streaming(path, progress=3),
        "labels_out dir": lambda: axel.detect_obstacles_streaming(path, labels_out=tmp_path / "no" / "x.tif"),
        "path type": lambda: axel.detect_obstacles_streaming(3.5),
        "labels_out is the DEM": lambda: axel.detect_obstacles_streaming(path, labels_out=path),
    }
    wrong = []
    for label, call in calls.items():
        try:
            call()
        except (axel.AxelError, ValueError, TypeError, OverflowError) as e:
            assert str(e), label
        except BaseException as e:  # PanicException derives from BaseException
            wrong.append(f"{label}: {type(e).__name__}: {e}")
        else:
            wrong.append(f"{label}: no error")
    assert not wrong, "\n".join(wrong)
    # The DEM refused as labels_out is untouched.
    np.testing.assert_array_equal(axel.Dem.read(path).heights, wall.heights)


def test_the_bad_file_corpus_streams_to_errors_never_a_panic():
    import pathlib

    bad = pathlib.Path(__file__).resolve().parents[2] / "axel-terrain" / "tests" / "assets" / "bad"
    files = sorted(p for p in bad.iterdir() if p.name != "expected.txt")
    assert len(files) >= 30
    for path in files:
        with pytest.raises(axel.DemError):
            axel.detect_obstacles_streaming(path)
