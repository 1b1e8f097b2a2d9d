"""axel.hw.SimRover: the simulated rover on its CAN bus from Python (checked against the
slope statics, the supervisor's fault reactions and bad input)."""

import math

import pytest

import axel
from axel.hw import HardwareError, SimRover

# Axel 2: 100 lb (axel-dyn's preset).
MASS_KG = 100 * 0.45359237
G = 9.80665


def test_parked_tension_matches_the_slope_statics():
    rover = SimRover(seed=1)
    rover.run(0.3)
    assert rover.drive_states == ["operation-enabled"] * 4
    # Hanging on a tether parallel to a 30° slope, wheels holding no load: T = m g sin θ,
    # plus what the held wheels and caster carry (within 10 %); the loop's set-point is 250 N.
    statics = MASS_KG * G * math.sin(math.radians(30))
    assert rover.true_tension_n == pytest.approx(statics, rel=0.15)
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
