"""Planning geometry from Python, checked against shapely as an independent oracle."""

import itertools
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

import axel


def square(cx, cy, half):
    return np.array(
        [[cx - half, cy - half], [cx + half, cy - half], [cx + half, cy + half], [cx - half, cy + half]],
        dtype=np.float64,
    )


def random_region(seed, holes=25):
    rng = np.random.default_rng(seed)
    outer = np.array([[0, 0], [100, 0], [100, 300], [0, 300]], dtype=np.float64)
    placed = []
    while len(placed) < holes:
        cx, cy = rng.uniform(8, 92), rng.uniform(20, 280)
        half = rng.uniform(1, 4)
        # Keep holes apart so that the region keeps them as given (no merging).
        if all(max(abs(cx - x), abs(cy - y)) > half + h + 1 for x, y, h in placed):
            placed.append((cx, cy, half))
    return outer, [square(*p) for p in placed]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_btm_tiles_the_region_exactly_like_shapely_says(seed):
    outer, holes = random_region(seed)
    region = axel.Region(outer, holes)
    btm = region.triangulate()
    polygon = Polygon(outer, holes)
    pts, tris = btm.points, btm.triangles
    assert btm.hole_count == len(holes)
    triangles = [Polygon(pts[t]) for t in tris]
    assert sum(t.area for t in triangles) == pytest.approx(polygon.area, rel=1e-9)
    assert btm.area == pytest.approx(polygon.area, rel=1e-9)
    union = shapely.union_all(triangles)
    assert union.symmetric_difference(polygon).area < 1e-6 * polygon.area
    # Euler: V - E + F = 1 - holes with F = triangles (the outer face not counted).
    edges = {tuple(sorted((int(t[i]), int(t[(i + 1) % 3])))) for t in tris for i in range(3)}
    assert len(pts) - len(edges) + len(tris) == 1 - len(holes)


def test_sleeves_come_best_first_and_their_shp_stays_inside():
    outer, holes = random_region(7)
    btm = axel.Region(outer, holes).triangulate()
    anchor, goal = (50.0, 2.0), (50.0, 298.0)
    polygon = Polygon(outer, holes)
    lengths = []
    for sleeve in itertools.islice(btm.sleeves(anchor, goal), 6):
        shp = sleeve.shp()
        assert shp.length_m == pytest.approx(sleeve.shp_length_m, rel=1e-12)
        line = LineString(shp.path)
        assert line.length == pytest.approx(shp.length_m, rel=1e-12)
        assert polygon.buffer(1e-7).contains(line)
        assert shp.length_m >= math.dist(anchor, goal) - 1e-9
        # Every intermediate anchor is a corner of the hole it names, which the tether wraps.
        for a in shp.anchors:
            assert a["hole"] is not None and a["side"] in ("left", "right")
            corners = holes[a["hole"]]
            assert min(math.dist(a["point"], c) for c in corners) < 1e-9, a
        lengths.append(shp.length_m)
    assert lengths == sorted(lengths)


def test_detour_round_one_square_is_the_analytic_shortest_path():
    outer = np.array([[0, 0], [20, 0], [20, 40], [0, 40]], dtype=np.float64)
    btm = axel.Region(outer, [square(10, 20, 4)]).triangulate()
    sleeves = list(btm.sleeves((10.0, 2.0), (10.0, 38.0)))
    assert len(sleeves) == 2  # left or right of the one obstacle
    # Straight to a corner, along the side, straight to the goal.
    expected = 2 * math.hypot(4.0, 14.0) + 8.0
    for sleeve in sleeves:
        assert sleeve.shp().length_m == pytest.approx(expected, rel=1e-12)
        assert len(sleeve.shp().anchors) == 2


def test_a_slack_tether_pulls_taut_to_the_sleeve_shp():
    outer = np.array([[0, 0], [20, 0], [20, 40], [0, 40]], dtype=np.float64)
    btm = axel.Region(outer, [square(10, 20, 4)]).triangulate()
    wiggly = np.array([[10, 2], [3, 10], [5, 20], [2, 30], [10, 38]], dtype=np.float64)
    sleeve, shp = btm.tether_sleeve(wiggly)
    assert shp.length_m <= LineString(wiggly).length
    assert shp.length_m == pytest.approx(2 * math.hypot(4.0, 14.0) + 8.0, rel=1e-12)
    assert all(a["side"] == "left" or a["side"] == "right" for a in shp.anchors)
    assert len(sleeve) > 0


def test_the_crater_wall_case_end_to_end():
    dem = axel.synthetic_wall(seed=0, width_m=200.0, length_m=1600.0)
    found = axel.detect_obstacles(dem)
    region = axel.Region.from_obstacles(found, anchor=(110.0, 1100.0), goal=(100.0, 1500.0))
    btm = region.triangulate()
    search = btm.sleeves((110.0, 1100.0), (100.0, 1500.0))
    first = next(search)
    assert first.shp().length_m >= math.dist((110.0, 1100.0), (100.0, 1500.0))
    assert search.status["expansions"] > 0


def test_bad_geometry_raises_plan_error():
    outer = np.array([[0, 0], [20, 0], [20, 40], [0, 40]], dtype=np.float64)
    btm = axel.Region(outer, [square(10, 20, 4)]).triangulate()
    with pytest.raises(axel.PlanError):
        btm.sleeves((100.0, 2.0), (10.0, 38.0))  # anchor outside the region
    with pytest.raises(axel.PlanError):
        btm.sleeves((10.0, 20.0), (10.0, 38.0))  # anchor inside the obstacle
    with pytest.raises(ValueError):
        axel.Region(np.zeros((4, 3)))
    with pytest.raises(axel.PlanError):
        axel.Region(np.array([[0.0, 0.0], [1.0, 1.0]]))
