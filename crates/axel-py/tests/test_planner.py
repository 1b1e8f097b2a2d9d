"""The planner from Python: the §4.6 simple example built with numpy, its analytic reasons,
and tensions against the free-body value on a plane."""

import json
import math

import numpy as np
import pytest

import axel

A1, A2 = math.radians(20.0), math.radians(35.0)


# mu of the §4.6 plans: the thesis's 0.3. The continuous physics holds the route round B1 and
# B2 there (the taut tether from B1's corner to B2's, straight on the unfolded planes, at 21.7
# deg against theta_max 25.4 deg on the 35 deg plane); as the Rust tests,
# crates/axel-plan/tests/planner.rs MU_SIMPLE.
MU_SIMPLE = 0.3


def developed_y(y):
    """Distance down the unfolded row planes of the simple example from y = 0 (the taut
    tether is straight once they are unfolded)."""
    c1, c2 = math.cos(A1), math.cos(A2)
    if y <= 20:
        return y
    if y <= 120:
        return 20 + (y - 20) / c1
    return 20 + 100 / c1 + (y - 120) / c2


def simple_example():
    """Horizontal y <= 20 m, 20° to y = 120 m, then 35°; 2 m boxes B1 and B2 (see the Rust test)."""
    y, x = np.mgrid[0:250, 0:240].astype(np.float64)
    z = np.where(y <= 20, 0.0, np.where(y <= 120, -(y - 20) * math.tan(A1), -100 * math.tan(A1) - (y - 120) * math.tan(A2)))
    for x0, x1, y0, y1 in [(104, 130, 100, 110), (158, 168, 180, 190)]:
        z[(x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)] += 2.0
    return axel.Dem(z, cell_x_m=1.0)


def theta_max_deg(mu, alpha):
    v = mu / math.tan(alpha)
    return 180.0 if v >= 1 else math.degrees(math.asin(v))


def test_simple_example_is_planned_through_both_boxes():
    plan = axel.plan(simple_example(), (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE)
    assert plan.feasible
    assert plan.sleeve_rank >= 1  # the naive shortest sleeve is rejected
    anchors = plan.intermediate_anchors
    assert anchors.shape[1] == 2 and len(anchors) >= 2
    # Every anchor is near one of the two boxes' upper-right corners.
    for a in anchors:
        d = min(math.dist(a, c) for c in [(131.5, 98.5), (168.5, 178.5)])
        assert d <= 2.0, a
    assert np.allclose(plan.descent[0], (30.0, 10.0)) and np.allclose(plan.descent[-1], (180.0, 230.0))
    assert np.allclose(plan.ascent[0], (180.0, 230.0)) and np.allclose(plan.ascent[-1], (30.0, 10.0))
    assert plan.descent_tension_n.shape == (len(plan.descent),)
    doc = json.loads(plan.to_json())
    assert doc["sleeve_rank"] == plan.sleeve_rank
    gj = json.loads(plan.to_geojson())
    kinds = {f["properties"]["kind"] for f in gj["features"]}
    assert {"sleeve", "descent", "ascent", "anchor", "goal", "intermediate_anchor"} <= kinds


def test_little_friction_raises_infeasible_with_the_analytic_miss():
    with pytest.raises(axel.InfeasiblePlan) as info:
        axel.plan(simple_example(), (30.0, 10.0), (180.0, 230.0), mu=0.05)
    assert isinstance(info.value, axel.PlanError)
    details = info.value.details
    # No tether vertex holds the goal at mu = 0.05: the search drops every sleeve, and the
    # shortest one's failure is reported.
    assert details["verdicts"] == []
    assert details["search"]["goal_unreachable"] >= 1
    first = details["shortest"]["failure"]
    assert first["kind"] == "goal_not_controllable"
    # The tether's angle at the goal: the geodesic of the unfolded row planes.
    angle = math.degrees(math.atan2(150, developed_y(230) - developed_y(10)))
    want = angle - theta_max_deg(0.05, A2)
    assert abs(first["miss_deg"] - want) < 0.1


def test_tension_on_a_plane_is_the_weight_component():
    # A 30° plane, no obstacles, the goal straight down-slope: T = m g sin 30° under the
    # Moon's gravity (the static balance of a rover whose tether lies along the fall line).
    alpha = math.radians(30.0)
    y, x = np.mgrid[0:200, 0:100].astype(np.float64)
    dem = axel.Dem(-y * math.tan(alpha), cell_x_m=1.0)
    plan = axel.plan(dem, (50.0, 5.0), (50.0, 190.0), gravity_m_s2=1.62)
    rover = axel.Rover("axel2")
    want = rover.total_mass_kg * 1.62 * math.sin(alpha)
    t = plan.descent_tension_n[1:-1]
    assert np.allclose(t, want, rtol=1e-3), (t.min(), t.max(), want)


def test_bad_input_raises_named_errors():
    dem = simple_example()
    with pytest.raises(axel.PlanError, match="anchor"):
        axel.plan(dem, (-40.0, 10.0), (180.0, 230.0))
    with pytest.raises(ValueError, match="controllability"):
        axel.plan(dem, (30.0, 10.0), (180.0, 230.0), controllability="magic")
    with pytest.raises(axel.PlanError, match="mu"):
        axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=float("nan"))


def test_a_planner_is_built_once_and_plans_many_goals(tmp_path):
    planner = axel.Planner(simple_example(), mu=MU_SIMPLE)
    total, positive, negative = planner.obstacle_counts
    assert total == positive + negative and positive >= 2
    a = planner.plan((30.0, 10.0), (180.0, 230.0))
    b = planner.plan((30.0, 10.0), (60.0, 200.0))
    assert a.descent_length_m != b.descent_length_m
    path = tmp_path / "plan.png"
    a.write_png(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_tether_friction_raises_the_anchor_side_tension():
    dem = simple_example()
    smooth = axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE)
    rough = axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE, tether_friction=0.2)
    assert np.allclose(smooth.descent_anchor_tension_n, smooth.descent_tension_n)
    assert rough.max_anchor_tension_n > rough.max_tension_n
    with pytest.raises(axel.PlanError, match="tether_friction"):
        axel.plan(dem, (30.0, 10.0), (180.0, 230.0), tether_friction=-1.0)


def test_snag_height_decides_what_holds_the_tether():
    dem = simple_example()
    held = axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE)
    assert len(held.intermediate_anchors) >= 2  # it wraps the two 2 m boxes
    # A snag height above the boxes: the tether rides over them; the rover still avoids them,
    # and with no wrap the goal's tether angle is the straight line's, beyond Eq. 4.41 here.
    with pytest.raises(axel.InfeasiblePlan):
        axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE, snag_height_m=5.0)
    with pytest.raises(axel.PlanError, match="snag_height_m"):
        axel.plan(dem, (30.0, 10.0), (180.0, 230.0), snag_height_m=float("nan"))
    with pytest.raises(axel.PlanError, match="min_distinctness_m"):
        axel.Planner(dem, min_distinctness_m=-1.0)
    # Every homotopy class instead of corridors: the same plan on this small example.
    every = axel.plan(dem, (30.0, 10.0), (180.0, 230.0), mu=MU_SIMPLE, all_classes=True)
    assert np.allclose(every.intermediate_anchors, held.intermediate_anchors)


def test_a_plan_read_from_json_draws_and_georeferences_with_its_planner(tmp_path):
    # Byte-equal PNGs (one encoder) are pixel-equal pictures: paths, anchors, reachable sets.
    wall = axel.synthetic_wall(width_m=300.0, length_m=900.0)
    # The same wall placed on a rotated map frame (rows running south-east).
    c, s = math.cos(math.radians(25.0)), math.sin(math.radians(25.0))
    frame = {"kind": "affine", "origin_map": (400_000.0, 3_000_000.0), "x_axis_map": (c, s), "y_axis_map": (s, -c)}
    dem = axel.Dem(wall.heights, map_frame=frame)
    planner = axel.Planner(dem)
    plan = planner.plan((150.0, 120.0), (140.0, 850.0))
    read = axel.Plan.from_json(plan.to_json())
    with pytest.raises(ValueError, match="planner="):
        read.write_png(tmp_path / "none.png")
    plan.write_png(tmp_path / "original.png")
    read.write_png(tmp_path / "read.png", planner=planner)
    original = (tmp_path / "original.png").read_bytes()
    assert original[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "read.png").read_bytes() == original  # same encoder: same pixels
    plan.write_png(tmp_path / "half.png", px_per_m=0.5)
    read.write_png(tmp_path / "read_half.png", 0.5, planner=planner)
    assert (tmp_path / "read_half.png").read_bytes() == (tmp_path / "half.png").read_bytes()
    # The GeoJSON in the DEM's map coordinates, as the original plan gives it.
    assert json.loads(read.to_geojson(planner=planner)) == json.loads(plan.to_geojson())
    assert json.loads(read.to_geojson()) != json.loads(plan.to_geojson())  # north-up without it
    # Another planner (other options) does not reproduce the plan: refused by name.
    with pytest.raises(ValueError, match="another plan"):
        read.write_png(tmp_path / "other.png", planner=axel.Planner(dem, waypoint_spacing_m=4.0))


def test_docking_distance_decides_a_docked_goal():
    """docking_distance_m= on a plain 30 deg plane, the anchor on a cell corner (60.5, 30.5),
    mu = 0.3: a goal 3 m straight across holds only docked (its tether runs across the slope,
    90 deg from up-slope against theta_max = asin(0.3 cot 30 deg) = 31.3 deg). The default
    (the rover's length, 1.13 m; the goal's cells lie >= 2.55 m from the anchor) refuses it, 4 m
    (every cell round the goal within 3.54 m) plans it; below half a cell's diagonal (0.71 m)
    is refused by name."""
    y, _ = np.mgrid[0:200, 0:120].astype(np.float64)
    dem = axel.Dem(-y * math.tan(math.radians(30.0)), cell_x_m=1.0)
    anchor, across = (60.5, 30.5), (63.5, 30.5)
    cells = [math.dist(anchor, (c, r)) for c in (63, 64) for r in (30, 31)]
    assert 1.13 < min(cells) and max(cells) < 4.0
    with pytest.raises(axel.InfeasiblePlan):
        axel.plan(dem, anchor, across)
    plan = axel.plan(dem, anchor, across, docking_distance_m=4.0)
    assert plan.feasible
    planner = axel.Planner(dem, docking_distance_m=4.0)
    assert planner.plan(anchor, across).feasible
    with pytest.raises(axel.PlanError, match="docking_distance_m"):
        axel.Planner(dem, docking_distance_m=0.5)
