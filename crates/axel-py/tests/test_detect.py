"""Obstacle detection from Python: analytic cases and the exports."""

import json

import numpy as np
import pytest

import axel


def plane_with(feature_height: float, slope_deg: float = 0.0, n: int = 40) -> axel.Dem:
    """A plane sloping down with y at slope_deg, with a 3 x 3 m box (or pit) raised by
    feature_height normal to the plane in its middle."""
    y, x = np.mgrid[0:n, 0:n].astype(np.float64)
    a = np.radians(slope_deg)
    # Raise the feature along the plane's normal so it looks the same on any slope.
    box = (abs(x - 20) < 2) & (abs(y - 20) < 2)
    z = -np.tan(a) * y + np.where(box, feature_height / np.cos(a), 0.0)
    return axel.Dem(z.astype(np.float32))


def test_a_box_is_one_positive_obstacle_with_its_footprint():
    dem = plane_with(1.0)
    found = axel.detect_obstacles(dem)
    assert len(found) == 1 and found.positive == 1 and found.negative == 0
    labels = found.labels
    assert labels.shape == dem.shape
    # Definition 4.4 pairs each rim cell of the 3 x 3 m box with its free edge neighbour:
    # the obstacle is the box plus that one-cell ring, corners excluded.
    expected = np.zeros(dem.shape, dtype=bool)
    expected[18:23, 19:22] = True
    expected[19:22, 18:23] = True
    np.testing.assert_array_equal(labels != 0, expected)


def test_a_box_on_a_45_degree_wall_is_still_one_positive_obstacle():
    found = axel.detect_obstacles(plane_with(1.0, slope_deg=45.0))
    assert len(found) == 1 and found.positive == 1


def test_a_pit_is_negative_and_a_small_step_is_nothing():
    assert axel.detect_obstacles(plane_with(-1.0)).negative == 1
    assert len(axel.detect_obstacles(plane_with(0.05))) == 0


def test_outlines_and_geojson_describe_the_same_obstacles(tmp_path):
    found = axel.detect_obstacles(axel.TerrainModel(plane_with(1.0)))
    outlines = found.outlines()
    assert len(outlines) == 1
    obstacle_id, cls, ring = outlines[0]
    assert cls == "positive" and ring.shape[1] == 2
    # Counter-clockwise in the (x, y) frame: positive shoelace area.
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area > 0
    table = found.obstacles
    assert table["id"].tolist() == [obstacle_id]
    features = json.loads(found.to_geojson())["features"]
    assert len(features) == 1
    found.write_png(str(tmp_path / "obstacles.png"))
    assert (tmp_path / "obstacles.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    found.write_labels(str(tmp_path / "labels.tif"))
    assert (tmp_path / "labels.tif").stat().st_size > 0


def test_bad_parameters_raise():
    dem = plane_with(1.0)
    with pytest.raises(axel.TerrainError):
        axel.detect_obstacles(dem, h_min_m=-1.0)
    with pytest.raises(TypeError):
        axel.detect_obstacles("not a dem")
    with pytest.raises(ValueError):
        axel.detect_obstacles(dem).outlines(only="sideways")
