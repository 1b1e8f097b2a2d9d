"""Tension prediction (chapter 5), wheel limits (chapter 3) and Eq. 4.41 from Python."""

import math

import numpy as np
import pytest

import axel


def test_static_tension_reproduces_table_5_1_reference_row():
    # Table 5.1, slope 30.0 deg, caster 57.9 deg, tether 3.3 deg: theoretical 4.88 lb.
    # axel gives 4.90 lb; the 0.02 lb gap is the thesis's pi ~ 3.14 rounding (see axel-dyn).
    result = axel.static_tension(axel.Rover("axel1"), slope_deg=30.0, caster_deg=57.9, tether_deg=3.3)
    assert result["tension_lbf"] == pytest.approx(4.88, abs=0.1)
    assert result["tension_n"] == pytest.approx(result["tension_lbf"] * 4.4482216152605, rel=1e-12)
    # The ground holds the rest of the weight: normal and friction are the slope components
    # of (weight - tether pull), so their magnitudes stay below the weight.
    assert 0.0 < result["normal_force_n"] < axel.Rover("axel1").weight_n


def test_ledge_peak_tension_falls_as_the_anchor_rises():
    rover = axel.Rover("axel1_ledge")
    peaks = [axel.ledge_climb(rover, anchor_height_m=h)["peak_tension_n"] for h in (0.25, 0.5, 1.0, 2.0)]
    assert all(a > b for a, b in zip(peaks, peaks[1:])), peaks
    profile = axel.ledge_climb(rover, anchor_height_m=1.0)
    assert profile["tension_n"].shape == profile["free_tether_m"].shape
    assert profile["tension_n"].max() == pytest.approx(profile["peak_tension_n"])


def test_coulomb_angle_is_eq_4_41():
    for mu, slope_deg in [(0.3, 30.0), (0.3, 45.0), (0.5, 60.0), (0.1, 80.0)]:
        expected = math.degrees(math.asin(mu / math.tan(math.radians(slope_deg))))
        assert axel.coulomb_max_tether_angle_deg(mu, slope_deg) == pytest.approx(expected, rel=1e-12)
    # mu cot(alpha) >= 1: every direction is controllable.
    assert axel.coulomb_max_tether_angle_deg(0.8, 30.0) == pytest.approx(180.0)


def test_wheel_limits_are_physical():
    rover = axel.Rover("axel1")
    smooth = axel.largest_surmountable_obstacle_m(rover)
    grouser = axel.largest_surmountable_obstacle_m(rover, grouser_length_m=0.05)
    assert 0.0 < smooth < grouser
    assert 0.0 < axel.steepest_climbable_slope_deg(rover) < 90.0


def test_bad_angles_raise_dynamics_error():
    with pytest.raises(axel.DynamicsError):
        axel.static_tension(axel.Rover("axel1"), slope_deg=120.0, caster_deg=57.9, tether_deg=3.3)
    with pytest.raises(axel.DynamicsError):
        axel.coulomb_max_tether_angle_deg(-1.0, 30.0)
    with pytest.raises(axel.DynamicsError):
        axel.static_tension(axel.Rover("axel1"), slope_deg=float("nan"), caster_deg=0.0, tether_deg=0.0)
    assert np.isfinite(axel.static_tension(axel.Rover("axel1"), 30.0, 57.9, 3.3)["tension_n"])
