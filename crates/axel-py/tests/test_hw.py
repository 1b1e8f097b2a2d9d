"""axel.hw: the simulated rover on its CAN bus from Python (checked against the slope
statics, the supervisor's fault reactions and bad input), and a planner's plan followed by
it (``follow_plan``; checked against the plan's geometry lifted onto the slope and the
closed-form statics, both computed here in numpy)."""

import functools
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import axel
from axel.hw import HardwareError, HardwareValueError, PlanRun, SimRover, follow_plan

# Axel 2: 100 lb (axel-dyn's preset).
MASS_KG = 100 * 0.45359237
G = 9.80665


def test_parked_tension_matches_the_slope_statics():
    rover = SimRover(seed=1)
    # The plant alone, before the tension loop has run a cycle: the rover was set down just
    # taut on a tether parallel to the 30° slope and settled on it with free (damped) wheels,
    # so it hangs at the statics, T = m g sin θ (222 N), to the settling's 1e-4; 1 %. The
    # loop's set-point (250 N, 12 % away) cannot pass for it.
    statics = MASS_KG * G * math.sin(math.radians(30))
    assert rover.time_s < 0.25
    assert rover.true_tension_n == pytest.approx(statics, rel=0.01)
    # Then the loop takes over and holds its set-point (the wheels take up the difference).
    rover.run(3.0)
    assert rover.drive_states == ["operation-enabled"] * 4
    assert rover.true_tension_n == pytest.approx(250.0, rel=0.02)
    # The master's measurement (load cell through its calibration) agrees with the plant.
    assert rover.tension_n == pytest.approx(rover.true_tension_n, abs=10.0)


def test_driving_down_pays_out_and_a_fault_quick_stops_every_drive():
    rover = SimRover(seed=2)
    x0 = rover.x_m
    rover.set_drive_speed(0.1)
    rover.run(1.5)
    assert x0 - rover.x_m > 0.05
    rover.inject_fault("emcy")
    rover.run(0.05)
    states = rover.drive_states
    assert states.count("fault") == 1
    assert states.count("quick-stop-active") == 3
    assert rover.events()[0][1] == "emcy"
    # Restart only by an explicit fault reset.
    rover.run(0.2)
    assert "operation-enabled" not in rover.drive_states
    assert rover.fault_reset()
    rover.run(0.05)
    assert rover.drive_states == ["operation-enabled"] * 4


def test_a_slope_the_anchor_cannot_hold_is_refused_with_the_statics_margin():
    # The simulated DuAxel anchor (90 kg, braked mu 0.8, on 5 deg) holds
    # mu m g cos 5 - m g sin 5 = 626.5 N; the parked rover pulls m g sin(slope): under the
    # supervisor's margin of 1.5 past 69.9 deg. 65 deg starts; 75 deg is refused before the
    # drives are enabled, naming the margin (capacity / tension), the statics' to 0.5 %.
    five = math.radians(5)
    capacity = 90 * G * (0.8 * math.cos(five) - math.sin(five))
    margin = capacity / (MASS_KG * G * math.sin(math.radians(75)))
    assert SimRover(slope_deg=65).drive_states == ["operation-enabled"] * 4
    with pytest.raises(HardwareError) as e:
        SimRover(slope_deg=75)
    assert e.value.kind == "SupervisorStop"
    assert "before the drives were enabled" in e.value.what
    named = float(e.value.reason.split("anchor holding margin ")[1].split()[0])
    assert named == pytest.approx(margin, rel=0.005)
    assert named < 1.5


def test_a_speed_or_set_point_that_is_no_number_is_refused():
    rover = SimRover(seed=1)
    for call, name in [
        (lambda: rover.set_drive_speed(float("nan")), "speed_m_s"),
        (lambda: rover.set_drive_speed(1.5), "speed_m_s"),
        (lambda: rover.set_drive(0.1, float("inf")), "steer_m_s"),
        (lambda: rover.set_drive(0.6, 0.6), "speed_m_s + steer_m_s"),
        (lambda: rover.set_setpoint(float("nan")), "tension_n"),
        (lambda: rover.set_setpoint(-5.0), "tension_n"),
    ]:
        with pytest.raises(HardwareValueError) as e:
            call()
        assert e.value.name == name
    # In range: taken (negative speed drives up-slope).
    rover.set_drive(-0.1, 0.05)
    rover.set_setpoint(240.0)


def test_bad_input_raises_with_the_name():
    rover = SimRover()
    with pytest.raises(HardwareError, match="fire"):
        rover.inject_fault("fire")
    with pytest.raises(ValueError, match="seconds"):
        rover.run(-1.0)
    assert issubclass(HardwareError, axel.AxelError)


def test_unequal_wheel_speeds_turn_the_rover():
    # Flat ground, so that the tether does not turn it back: the left wheel's rim speed
    # speed + steer, the right's speed - steer; the heading turns at -steer / (b / 2)
    # (b = 0.8 m, axel-dyn's Axel 2), the unicycle's rate, within the drives' ramp-up.
    rover = SimRover(seed=3, slope_deg=0.0)
    a0, x0, y0 = rover.heading_rad, rover.x_m, rover.y_m
    rover.set_setpoint(50.0)
    rover.set_drive(0.0, 0.04)
    rover.run(1.0)
    rate = -0.04 / 0.4
    assert rover.heading_rad - a0 == pytest.approx(rate * 1.0, rel=0.1)
    # Zero mean speed: it turns in place (the axle centre stays within 1 cm; the tether
    # pulls the held wheels).
    assert math.hypot(rover.x_m - x0, rover.y_m - y0) < 0.01


# ---- following a planner's plan (axel.hw.follow_plan) -------------------------------------

SLOPE = math.radians(30.0)
# Lunar surface gravity, m/s² (the planner's default rover is Axel 2 under it).
MOON_G = 1.625
# The executor's arrival tolerance (axel_hw::executor::ARRIVAL_M) and speed ramp
# (ACCEL_MAX.0), m and m/s².
ARRIVAL_M = 0.02
ACCEL_MAX_M_S2 = 0.2


@functools.cache
def plane_plan() -> axel.Plan:
    """The planner's plan on a plain 30° plane (100 × 80 cells of 1 m, heights −y tan 30°)
    from a₀ = (50, 5) to (60, 60), as crates/axel-hw/tests/plan_tension.rs has it, with
    waypoints every metre (short stretches to follow)."""
    y = np.arange(80, dtype=np.float64)[:, None] * np.ones((1, 100))
    dem = axel.Dem(-y * math.tan(SLOPE), cell_x_m=1.0)
    return axel.Planner(dem, waypoint_spacing_m=1.0).plan((50.0, 5.0), (60.0, 60.0))


def band_n(t: float, m: float) -> float:
    """The band the measured tension keeps round a prediction ``t`` (N) for a rover of mass
    ``m`` (kg), plan_tension.rs's: the tension loop's ±15 % (at least ±2 N) plus the rover's
    inertia at the executor's speed ramp."""
    return max(0.15 * t, 2.0) + m * ACCEL_MAX_M_S2


def onto_slope(p_in_dem: np.ndarray, from_in_dem: np.ndarray) -> np.ndarray:
    """DEM-frame points (x across, y down the rows) relative to ``from_in_dem``, lifted onto
    the 30° plane in the thesis frame: x up-slope = −Δy / cos 30°, y = −Δx."""
    d = np.asarray(p_in_dem, dtype=np.float64) - np.asarray(from_in_dem, dtype=np.float64)
    return np.stack([-d[..., 1] / math.cos(SLOPE), -d[..., 0]], axis=-1)


def first_with_tether(plan: axel.Plan, metres: float) -> int:
    return int(np.argmax(plan.descent_tether_length_m >= metres))


def test_a_plans_descent_is_followed_at_its_predicted_tension():
    plan = plane_plan()
    start = first_with_tether(plan, 10.0)
    assert plan.descent_tether_length_m[start] >= 10.0
    count = 3
    run = follow_plan(plan, start=start, count=count, speed_m_s=0.1, seed=21)
    assert isinstance(run, PlanRun)
    assert len(run) == count, run
    assert run.all_reached and run.reached.all(), run
    assert run.events == [], run.events
    assert list(run.index) == list(range(start, start + count))  # along the descent

    # Where the rover arrived: the plan's waypoints lifted onto the slope, independently.
    wps = plan.descent[start : start + count]
    want = onto_slope(wps, plan.descent[start])
    assert run.p_in_slope_m.shape == (count, 2)
    err = np.hypot(*(run.p_in_slope_m - want).T)
    assert (err < ARRIVAL_M).all(), (run.p_in_slope_m, want)

    # The plan's prediction is the closed form of the statics on one plane: the weight's
    # component along the tether, m g sin 30° cos θ (θ the tether's angle from up-slope, from
    # the plan's anchor and waypoint geometry), to the plan's f32 heights: 1e-4.
    rover = axel.Rover("axel2")
    m = rover.total_mass_kg
    to_anchor = onto_slope(np.asarray(plan.anchor), wps)
    cos_theta = to_anchor[:, 0] / np.hypot(to_anchor[:, 0], to_anchor[:, 1])
    closed = m * MOON_G * math.sin(SLOPE) * cos_theta
    predicted = plan.descent_tension_n[start : start + count]
    np.testing.assert_allclose(predicted, closed, rtol=1e-4)
    np.testing.assert_array_equal(run.predicted_n, predicted)

    # The measured tension within the loop's band of the prediction, on arrival and all the
    # way there.
    band = np.array([band_n(t, m) for t in predicted])
    assert (np.abs(run.measured_n - predicted) <= band).all(), (run.measured_n, predicted)
    assert (run.max_error_n <= band).all(), run.max_error_n

    # Straight from a₀ on a plane: no wraps, the tether pulls from a₀ throughout, and the
    # path within the pure-pursuit bound (ARRIVAL_M + LOOKAHEAD_M / 2).
    assert not run.wrap_pending.any() and not run.unwrap_pending.any()
    np.testing.assert_array_equal(run.anchor_in_slope_m, np.zeros((count, 2)))
    assert (run.max_cross_track_m <= ARRIVAL_M + 0.075).all(), run.max_cross_track_m
    assert (run.rms_cross_track_m <= run.max_cross_track_m).all()
    assert np.all(np.diff(run.t_s) > 0)

    # The rover after the run is a SimRover to keep using, at the run's end.
    r = run.rover
    assert isinstance(r, SimRover)
    assert r is run.rover
    assert r.drive_states == ["operation-enabled"] * 4
    assert r.time_s >= run.t_s[-1]
    r.run(0.05)
    assert r.tension_n == pytest.approx(predicted[-1], abs=band[-1])


def test_a_plans_ascent_is_followed_up_from_the_goal():
    # The ascent from its first waypoint (the goal, the default start of the leg) up the
    # next metre, against its own waypoints lifted onto the slope and its own tensions.
    plan = plane_plan()
    run = follow_plan(plan, leg="ascent", count=2, speed_m_s=0.2, seed=5)
    assert run.all_reached and len(run) == 2, run
    want = onto_slope(plan.ascent[:2], plan.ascent[0])
    assert want[1, 0] > 0.5  # up the slope
    assert (np.hypot(*(run.p_in_slope_m - want).T) < ARRIVAL_M).all(), (run.p_in_slope_m, want)
    m = axel.Rover("axel2").total_mass_kg
    predicted = plan.ascent_tension_n[:2]
    np.testing.assert_array_equal(run.predicted_n, predicted)
    band = np.array([band_n(t, m) for t in predicted])
    assert (run.max_error_n <= band).all(), (run.max_error_n, predicted)


def test_a_fault_ends_the_run_early_with_a_quick_stop():
    plan = plane_plan()
    start = first_with_tether(plan, 10.0)
    run = follow_plan(plan, start=start, count=3, faults=("emcy@1.0",), seed=4)
    assert not run.all_reached
    # The first waypoint is the start itself (reached at once); the run gives up on the
    # second when the supervisor stops it.
    assert len(run) == 2 and list(run.reached) == [True, False], run
    causes = [cause for _, cause in run.events]
    assert causes[0] == "emcy", run.events
    t_event = run.events[0][0]
    assert 1.0 <= t_event < 1.1, run.events
    assert run.t_s[1] == pytest.approx(t_event, abs=0.01)
    (fault,) = run.faults
    assert fault["kind"] == "emcy" and fault["cause"] == "emcy"
    assert 1.0 <= fault["injected_s"] <= t_event
    # The run returned once every drive had quick-stopped (the faulted one in fault),
    # within the supervisor's 20 ms.
    assert fault["all_drives_stopped"] and not fault["already_stopped"], fault
    assert 0.0 < fault["latency_ms"] <= 20.0, fault
    # Its own trip: the supervisor's event, after the injection.
    assert fault["trip_s"] == pytest.approx(t_event, abs=1e-9) and fault["trip_s"] >= fault["injected_s"], fault
    states = run.rover.drive_states
    assert states.count("fault") == 1, states
    assert states.count("quick-stop-active") == 3, states


def test_follow_plan_refuses_bad_input_by_name():
    plan = plane_plan()
    n = len(plan.descent)
    with pytest.raises(ValueError, match="sideways") as e:
        follow_plan(plan, leg="sideways")
    assert isinstance(e.value, HardwareValueError) and e.value.name == "leg"
    with pytest.raises(HardwareValueError, match=f"start waypoint {n} of {n} waypoints"):
        follow_plan(plan, start=n)
    for speed in (0.0, 0.6, float("nan"), -0.1):
        with pytest.raises(HardwareValueError, match="speed_m_s"):
            follow_plan(plan, speed_m_s=speed)
    for timeout in (-1.0, 0.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="timeout_per_waypoint_s"):
            follow_plan(plan, timeout_per_waypoint_s=timeout)
    with pytest.raises(ValueError, match="count"):
        follow_plan(plan, count=0)
    with pytest.raises(HardwareValueError, match="fire"):
        follow_plan(plan, faults=("fire@1.0",))
    with pytest.raises(HardwareValueError, match="KIND@SECONDS"):
        follow_plan(plan, faults=("emcy",))
    # A plan whose waypoints lack their tensions (a static model without equilibrium there).
    doc = json.loads(plan.to_json())
    for w in doc["descent"]:
        w["tension_n"] = None
    untensioned = axel.Plan.from_json(json.dumps(doc))
    with pytest.raises(HardwareValueError, match="no predicted tension"):
        follow_plan(untensioned, start=first_with_tether(plan, 10.0))
    # A HardwareValueError is still a HardwareError (an OSError) and an AxelError.
    assert issubclass(HardwareValueError, HardwareError)
    assert issubclass(HardwareValueError, axel.AxelError)


def axel_cli() -> str | None:
    """The ``axel`` program given as ``$AXEL_BIN``, else the newer of the ones ``cargo
    test``/``cargo build`` left (a stale build of the other profile would disagree)."""
    given = os.environ.get("AXEL_BIN")
    if given and pathlib.Path(given).is_file():
        return given
    root = pathlib.Path(__file__).resolve().parents[3]
    built = [p for p in (root / "target/debug/axel", root / "target/release/axel") if p.is_file()]
    return str(max(built, key=lambda p: p.stat().st_mtime)) if built else None


def test_the_same_run_through_the_cli_gives_the_same_reports(tmp_path):
    # `axel hw sim --plan` on the same plan (its descent cut after the stretch, so that the
    # program follows just those waypoints), start, speed and seed: the same set-up and
    # run, so the same reports.
    cli = axel_cli()
    if cli is None:
        if os.environ.get("CI") == "true":
            pytest.fail("no axel program in CI (scripts/test's cargo test builds target/debug/axel)")
        pytest.skip("no target/debug/axel (run `cargo build`); the numpy checks stand alone")
    plan = plane_plan()
    start = first_with_tether(plan, 10.0)
    doc = json.loads(plan.to_json())
    doc["descent"] = doc["descent"][: start + 3]
    cut = axel.Plan.from_json(json.dumps(doc))
    path = tmp_path / "plan.json"
    path.write_text(cut.to_json())
    run = follow_plan(cut, start=start, speed_m_s=0.2, seed=7, timeout_per_waypoint_s=30.0)
    args = ["--plan", str(path), "--plan-start", str(start), "--plan-speed-m-s", "0.2"]
    args += ["--seed", "7", "--seconds", "30", "--json"]
    out = subprocess.run([cli, "hw", "sim", *args], capture_output=True, text=True, check=True)
    wps = json.loads(out.stdout)["waypoints"]
    assert len(wps) == len(run) == 3 and run.all_reached
    np.testing.assert_allclose([w["p_in_slope_m"] for w in wps], run.p_in_slope_m, atol=1e-9)
    for key in ("t_s", "predicted_n", "measured_n", "max_error_n", "max_cross_track_m"):
        np.testing.assert_allclose([w[key] for w in wps], getattr(run, key), atol=1e-9, err_msg=key)
    assert [w["reached"] for w in wps] == list(run.reached)


def test_follow_plan_reports_progress_per_waypoint_and_stops_when_the_callback_raises():
    plan = plane_plan()
    start = first_with_tether(plan, 10.0)
    seen = []
    run = follow_plan(plan, start=start, count=3, progress=lambda stage, done, total: seen.append((stage, done, total)))
    # After each waypoint: done counts up to the waypoints followed, total is their number.
    assert [d for s, d, t in seen if s == "waypoints"] == [1, 2, 3], seen
    assert {t for s, d, t in seen if s == "waypoints"} == {3}, seen
    assert len(run) == 3

    class Stop(Exception):
        pass

    def stop_after_first(stage, done, total):
        if stage == "waypoints" and done >= 1:
            raise Stop

    with pytest.raises(Stop):
        follow_plan(plan, start=start, count=3, progress=stop_after_first)


def test_a_plan_run_pickles_without_its_rover():
    import pickle

    plan = plane_plan()
    run = follow_plan(plan, start=first_with_tether(plan, 10.0), count=2, faults=("emcy@1.0",))
    back = pickle.loads(pickle.dumps(run))
    assert back.rover is None and run.rover is not None
    assert repr(back) == repr(run) and len(back) == len(run)
    for name in ("index", "reached", "t_s", "p_in_slope_m", "predicted_n", "measured_n", "max_error_n",
                 "max_cross_track_m", "rms_cross_track_m", "anchor_in_slope_m", "wrap_pending", "unwrap_pending"):
        np.testing.assert_array_equal(getattr(back, name), getattr(run, name), err_msg=name)
    assert back.events == run.events and back.faults == run.faults and run.faults
    with pytest.raises(ValueError, match="pickled PlanRun"):
        axel._axel._plan_run_from_json("{")
