"""Replanning from Python (`axel.replan`): continue past a new rock, retreat when the rover's
side of the box is closed, the same obstacle given as GeoJSON in map coordinates, and the
errors. The truths are geometric: the paths stay off the new obstacles, the side of the box a
path passes is read from its points, a retreat ends on the path already driven."""

import json
import math

import numpy as np
import pytest

import axel

BOX = (80.0, 120.0, 140.0, 160.0)  # x0, x1, y0, y1 of a 2 m box on a 20° plane
ANCHOR, GOAL = (100.0, 10.0), (100.0, 290.0)


def box_on_a_plane():
    y, x = np.mgrid[0:300, 0:200].astype(np.float64)
    z = -y * math.tan(math.radians(20.0))
    x0, x1, y0, y1 = BOX
    z[(x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)] += 2.0
    return axel.Dem(z, cell_x_m=1.0)


def rect(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def inside(r, p):
    return r[:, 0].min() <= p[0] <= r[:, 0].max() and r[:, 1].min() <= p[1] <= r[:, 1].max()


def nearest_row(path, y):
    return path[np.argmin(np.abs(path[:, 1] - y))]


def x_at(path, y):
    return path[np.argmax(path[:, 1] >= y)][0]


@pytest.fixture(scope="module")
def planned():
    planner = axel.Planner(box_on_a_plane())
    return planner, planner.plan(ANCHOR, GOAL)


def test_continues_past_a_rock_on_the_way(planned):
    planner, plan = planned
    at = tuple(nearest_row(plan.descent, 60.0))
    p = nearest_row(plan.descent, 100.0)
    rock = rect(p[0] - 3.2, p[1] - 3.2, p[0] + 3.2, p[1] + 3.2)
    r = axel.replan(planner, plan, at, obstacles=[rock])
    assert r.mode == "continue" and r.retreat_to is None and r.retreat_path.shape == (0, 2)
    assert r.btm_local
    assert r.new_obstacle_ids == [planner.obstacle_counts[0] + 1]
    new = r.plan
    assert np.abs(new.descent[0] - np.array(at)).max() <= 0.5
    assert np.allclose(new.descent[-1], GOAL) and np.allclose(new.ascent[-1], ANCHOR)
    assert not any(inside(rock, q) for q in np.vstack([new.descent, new.ascent]))
    assert r.laid_tether.shape[1] == 2 and np.allclose(r.laid_tether[0], ANCHOR)
    doc = json.loads(r.to_json())
    assert doc["mode"] == "continue" and doc["plan"]["goal"] == list(GOAL)


def test_the_same_rock_as_geojson_in_map_coordinates(planned):
    planner, plan = planned
    at = tuple(nearest_row(plan.descent, 60.0))
    p = nearest_row(plan.descent, 100.0)
    rock = rect(p[0] - 3.2, p[1] - 3.2, p[0] + 3.2, p[1] + 3.2)
    # North-up DEM: easting = x, northing = -y.
    ring = [[float(q[0]), -float(q[1])] for q in rock] + [[float(rock[0][0]), -float(rock[0][1])]]
    gj = json.dumps({"type": "Polygon", "coordinates": [ring]})
    a = axel.replan(planner, plan, at, obstacles=[rock])
    b = axel.replan(planner, plan, at, geojson=gj)
    assert np.array_equal(a.plan.descent, b.plan.descent)


def test_retreats_when_the_rovers_side_is_closed(planned):
    planner, plan = planned
    left = x_at(plan.descent, 150.0) < 100.0
    at = tuple(nearest_row(plan.descent, 150.0))
    # A wall from the border to 0.4 m short of the box's detected outline (the box grows by
    # rings of cells: its outline lies on the cell edge 2.5 m out): the tether could slip
    # through the gap, the rover cannot (the gap's cell is blocked by both).
    wall = rect(-2.0, 154.0, BOX[0] - 2.9, 157.0) if left else rect(BOX[1] + 2.9, 154.0, 202.0, 157.0)
    r = axel.replan(planner, plan, at, obstacles=[wall])
    assert r.mode == "retreat"
    to = r.retreat_to
    assert any(np.allclose(to, q) for q in plan.descent), "the retreat ends on the path driven"
    assert to[1] < BOX[2]
    assert np.allclose(r.retreat_path[0], at) and np.allclose(r.retreat_path[-1], to)
    assert (x_at(r.plan.descent, 150.0) < 100.0) != left
    assert not any(inside(wall, q) for q in np.vstack([r.plan.descent, r.plan.ascent]))


def test_errors_name_the_problem(planned):
    planner, plan = planned
    at = tuple(nearest_row(plan.descent, 100.0))
    far = rect(10.0, 250.0, 14.0, 254.0)
    with pytest.raises(axel.PlanError, match="descent path"):
        axel.replan(planner, plan, (at[0] + 30.0, at[1]), obstacles=[far])
    with pytest.raises(axel.PlanError, match="new obstacle"):
        axel.replan(planner, plan, at, obstacles=[rect(at[0] - 2, at[1] + 0.3, at[0] + 2, at[1] + 4)])
    with pytest.raises(axel.PlanError, match="malformed GeoJSON"):
        axel.replan(planner, plan, at, geojson="{")
    with pytest.raises(ValueError, match="obstacles\\[0\\]"):
        axel.replan(planner, plan, at, obstacles=[np.zeros((3, 3))])
