"""Plain results pickle (Dem, TerrainModel, ObstacleMap, Planner, Plan, Rover, trajectories);
long calls report progress, release the GIL and honour Ctrl-C."""

import _thread
import json
import pickle
import threading
import time

import numpy as np
import pytest

import axel


@pytest.fixture(scope="module")
def wall():
    return axel.synthetic_wall(width_m=300.0, length_m=900.0)


def without_timings(plan):
    doc = json.loads(plan.to_json())
    doc.pop("timings", None)
    return doc


def round_trip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def test_dem_and_terrain_model_pickle(wall):
    mask = np.zeros((3, 4), bool)
    mask[1, 1] = True
    holed = axel.Dem(np.arange(12.0).reshape(3, 4), cell_x_m=2.0, cell_y_m=0.5, origin_m=(7.0, -3.0), nodata=mask)
    for dem in (wall, holed):
        back = round_trip(dem)
        np.testing.assert_array_equal(back.heights, dem.heights)  # NaN under the mask on both
        assert (back.cell_x_m, back.cell_y_m, back.origin_m, back.nodata_count) == (
            dem.cell_x_m, dem.cell_y_m, dem.origin_m, dem.nodata_count)
    model = axel.TerrainModel(wall, max_tether_free_slope_deg=15.0)
    back = round_trip(model)
    np.testing.assert_array_equal(back.slopes_rad, model.slopes_rad)
    assert back.max_tether_free_slope_deg == pytest.approx(15.0)


def test_obstacle_maps_pickle(wall):
    found = axel.detect_obstacles(axel.TerrainModel(wall), h_min_m=0.2)
    back = round_trip(found)
    np.testing.assert_array_equal(back.labels, found.labels)
    for k, v in found.obstacles.items():
        np.testing.assert_array_equal(back.obstacles[k], v)
    # The obstacle table itself is a dict of numpy columns: it pickles as it is.
    table = round_trip(found.obstacles)
    np.testing.assert_array_equal(table["centroid_x_m"], found.obstacles["centroid_x_m"])


def test_planners_and_plans_pickle(wall):
    planner = axel.Planner(wall, mu=0.25, waypoint_spacing_m=4.0)
    plan = planner.plan((150.0, 120.0), (140.0, 850.0))
    back = round_trip(plan)
    assert back.to_json() == plan.to_json()
    np.testing.assert_array_equal(back.descent, plan.descent)
    # A planner rebuilt from its pickle plans the same round trip.
    again = round_trip(planner)
    assert json.loads(again.params_json()) == json.loads(planner.params_json())
    assert without_timings(again.plan((150.0, 120.0), (140.0, 850.0))) == without_timings(plan)


def test_the_callable_plan_module_pickles_as_itself():
    # `axel.plan` is a module that can be called; cloudpickle (Dask) takes it along with any
    # function that uses `axel` and an attribute named `plan`, so it must pickle.
    assert pickle.loads(pickle.dumps(axel.plan)) is axel.plan


def test_rovers_and_trajectories_pickle():
    rover = axel.Rover("axel2")
    rover.wheel_friction = 0.55
    back = round_trip(rover)
    assert back.to_json() == rover.to_json()
    traj = axel.simulate(rover, seconds=0.05, dt=1e-3)
    again = round_trip(traj)
    for k in ("time_s", "tension_n", "q"):
        np.testing.assert_array_equal(again[k], traj[k])
    assert again["events"] == traj["events"]


def test_progress_callbacks_see_every_stage(wall, capsys):
    planner = axel.Planner(wall)
    events = []
    plan = planner.plan((150.0, 120.0), (140.0, 850.0), progress=lambda *e: events.append(e))
    stages = [e[0] for e in events]
    assert stages[0] == "region" and stages[-1] == "done" and "paths" in stages
    sleeves = [e for e in events if e[0] == "sleeve"]
    assert len(sleeves) == plan.sleeves_considered and all(e[2] == 25 for e in sleeves)
    for call in (
        lambda p: axel.synthetic_wall(width_m=50.0, length_m=100.0, progress=p),
        lambda p: axel.detect_obstacles(wall, progress=p),
        lambda p: axel.simulate(axel.Rover(), seconds=0.01, progress=p),
        lambda p: axel.Planner(wall, progress=p),
    ):
        seen = []
        call(lambda *e: seen.append(e))
        assert seen[-1][0] == "done" and len(seen) >= 2
    axel.detect_obstacles(wall, progress=True)
    assert "detection:" in capsys.readouterr().err
    with pytest.raises(ZeroDivisionError):  # a callback's own error comes through
        planner.plan((150.0, 120.0), (140.0, 850.0), progress=lambda *e: 1 / 0)


def seconds_for(wall_s, dt=1e-4):
    """Simulated seconds that take about ``wall_s`` of wall time on this machine, at most the
    1e7 recorded steps ``simulate`` accepts (on a fast, idle machine the call is then shorter)."""
    rover = axel.Rover("axel1")
    t0 = time.monotonic()
    axel.simulate(rover, seconds=0.5, dt=dt)
    per_sim_s = max(time.monotonic() - t0, 1e-4) / 0.5
    return min(wall_s / per_sim_s, 0.99e7 * dt), 0.5 * per_sim_s


def test_long_calls_release_the_gil():
    sim_s, _ = seconds_for(0.5)
    ticks = []
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    t = threading.Thread(target=counter)
    t.start()
    start = time.monotonic()
    axel.simulate(axel.Rover("axel1"), seconds=sim_s, dt=1e-4)
    end = time.monotonic()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # Held GIL: the counter could not run at all during the call.
    assert end - start > 0.1 and len(during) >= 5, (end - start, len(during))


def test_ctrl_c_interrupts_a_long_call():
    # A call of about 6 s, interrupted (SIGINT to the main thread) after 0.3 s.
    sim_s, _ = seconds_for(6.0)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        axel.simulate(axel.Rover("axel1"), seconds=sim_s, dt=1e-4)
    waited = time.monotonic() - start
    timer.join()
    assert waited < 0.3 + 1.5, waited
