"""Missions from Python (`axel.mission`, `Planner.mission`): targets in a line below the anchor
are visited by depth and the tour is the column down and back; a target beyond the tether is
reported with its reason; the numpy columns per leg agree with the tour's totals; the GeoJSON
is in map coordinates (north-up: northing = -y); the picture is a PNG; bad options raise.
The truths are geometric: on a plane the column is 2 x the deepest target's depth."""

import json
import math

import numpy as np
import pytest

import axel


def plane(w=120, h=260):
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    return axel.Dem(-y * math.tan(math.radians(20.0)), cell_x_m=1.0)


ANCHOR = (60.0, 10.0)
LINE = np.array([[60.0, 150.0], [60.0, 230.0], [60.0, 70.0]])


def test_targets_in_a_line_go_by_depth_and_the_columns_add_up(tmp_path):
    m = axel.mission(plane(), ANCHOR, LINE)
    assert m.visited == 3
    assert m.order == [2, 0, 1]
    # Down the column to the deepest target (220 m) and back.
    assert m.length_m == pytest.approx(440.0, abs=1e-6)
    legs = m.legs()
    assert list(legs["target"]) == [2, 0, 1]
    assert legs["mode"] == ["continue"] * 3
    # The legs' lengths and the ascent home (from the deepest target) make the tour.
    assert legs["length_m"].sum() + 220.0 == pytest.approx(m.length_m, abs=1e-6)
    assert (legs["margin_deg"] >= 0).all()
    assert (legs["wraps"] == 0).all()
    assert m.check() == []
    assert m.time_s == pytest.approx(440.0 / 0.1 + 3 * 600.0)
    path = m.leg_path(0)
    assert path.shape[1] == 2 and tuple(path[-1]) == (60.0, 70.0)
    gj = json.loads(m.to_geojson())
    targets = [f for f in gj["features"] if f["properties"]["kind"] == "target"]
    assert len(targets) == 3
    for f in targets:
        x, y = f["properties"]["x_m"], f["properties"]["y_m"]
        assert f["geometry"]["coordinates"] == [x, -y]
    out = tmp_path / "mission.png"
    m.write_png(out)
    assert out.read_bytes()[1:4] == b"PNG"
    assert json.loads(m.to_json())["order"] == [2, 0, 1]


def test_named_targets_keep_their_names_in_the_mission():
    names = ["middle", "deepest", ""]
    planner = axel.Planner(plane(), tether_length_m=150.0)
    m = planner.mission(ANCHOR, LINE, order="given", names=names)
    assert m.target_names == names
    assert json.loads(m.to_json())["target_names"] == names
    gj = json.loads(m.to_geojson())
    got = {f["properties"]["target"]: f["properties"]["name"]
           for f in gj["features"] if f["properties"]["kind"] == "target"}
    assert got == {0: "middle", 1: "deepest", 2: None}
    # Unnamed: None, and the file has no names.
    plain = axel.mission(plane(), ANCHOR, LINE)
    assert plain.target_names is None
    assert "target_names" not in json.loads(plain.to_json())
    with pytest.raises(ValueError, match="names holds 2 names for 3 goals"):
        axel.mission(plane(), ANCHOR, LINE, names=["a", "b"])


def test_a_planner_mission_reports_what_it_cannot_visit():
    planner = axel.Planner(plane(), tether_length_m=150.0)
    # The deepest target needs 220 / cos 20° = 234 m of tether.
    m = planner.mission(ANCHOR, LINE, order="given")
    assert m.visited == 2
    assert m.order == [0, 2]
    (u,) = m.unvisited
    assert u["target"] == 1 and u["kind"] == "not_alone"
    assert "150.0 m" in u["message"]


def test_bad_options_raise():
    planner = axel.Planner(plane(60, 80))
    with pytest.raises(ValueError, match="order"):
        planner.mission((30.0, 5.0), [[30.0, 50.0]], order="sideways")
    with pytest.raises(ValueError, match="speed_m_s"):
        planner.mission((30.0, 5.0), [[30.0, 50.0]], speed_m_s=0.0)
    with pytest.raises(ValueError, match="target"):
        planner.mission((30.0, 5.0), [[30.0, 500.0]])


def test_a_wrap_on_a_no_data_hole_warns_once_with_its_visits():
    # A 30° wall with a no-data block across the line from the anchor to both targets (the
    # Rust test `tether_holes` has the same case): the legs wrap the block's corners, and the
    # plan's warning about it reaches the mission, each text once, with the visits giving it.
    # On the same wall without the hole, no warning.
    w, h = 120, 200
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    heights = -y * math.tan(math.radians(30.0))
    block = (x >= 40) & (x <= 62) & (y >= 70) & (y <= 85)
    anchor, targets = (60.0, 3.0), np.array([[55.0, 160.0], [56.0, 190.0]])
    m = axel.mission(axel.Dem(heights, cell_x_m=1.0, nodata=block), anchor, targets)
    assert m.visited == 2
    warned = [w for w in m.warnings if "no-data hole" in w["text"]]
    assert warned, m.warnings
    texts = [w["text"] for w in m.warnings]
    assert len(texts) == len(set(texts)), texts
    for w in m.warnings:
        assert w["visits"] and all(1 <= v <= m.visited for v in w["visits"]), w
        assert w["visits"] == sorted(set(w["visits"])), w
    assert axel.mission(axel.Dem(heights, cell_x_m=1.0), anchor, targets).warnings == []
