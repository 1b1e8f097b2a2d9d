"""Angles given in degrees (`*_deg`) are checked in degrees, before the conversion: a value
just past a parameter's range raises the library's error naming the parameter and the value
as given, with the range in degrees (before: "slope_rad = 1.658...: ... pi/2"), and a value at
a closed range's end is taken. The ranges are the libraries' (`tests/cli_angles.rs` holds the
same four against them for the CLI): [0, 90] for the statics' slope, [-90, 90] for a signed
slope of the dynamics and the statics' tether elevation, [-180, 360] for the statics' caster
(signed or counted on past a half turn as Table 5.1 does; 400 once passed for 40), (0, 90) for θ_max and the tether-free limit."""

import math

import numpy as np
import pytest

import axel
import axel.hw

STATICS, SIGNED, ACUTE = "[0, 90] degrees", "[-90, 90] degrees", "(0, 90) degrees"
CASTER = "[-180, 360] degrees"


def dem():
    y, x = np.mgrid[0:40, 0:20].astype(np.float64)
    return axel.Dem(-0.5 * y, cell_x_m=1.0)


ROVER = axel.Rover("axel1")

# (call of one angle, the parameter, the error class, the range, values refused, values taken)
CASES = [
    (lambda d: axel.static_tension(ROVER, d, 57.9, 3.3), "slope_deg", axel.DynError, STATICS,
     [-0.5, 90.5], [0.0, 30.0]),
    (lambda d: axel.held_pose_tension(ROVER, d, 57.9, 3.3), "slope_deg", axel.DynError, STATICS,
     [-0.5, 90.5], []),
    (lambda d: axel.static_tension(ROVER, 30.0, d, 3.3), "caster_deg", axel.DynError, CASTER,
     [-180.5, 360.5, 400.0], [57.9, 90.0, -16.9]),
    # Table 5.1's last pose on 30 deg: the caster counted on past a half turn.
    (lambda d: axel.static_tension(ROVER, 30.0, d, 51.8), "caster_deg", axel.DynError, CASTER,
     [400.0], [196.9]),
    (lambda d: axel.static_tension(ROVER, 30.0, 57.9, d), "tether_deg", axel.DynError, SIGNED,
     [-90.5, 90.5], [0.0, 3.3]),
    (lambda d: axel.held_pose_tension(ROVER, 30.0, d, 3.3), "caster_deg", axel.DynError, CASTER,
     [400.0], []),
    (lambda d: axel.coulomb_max_tether_angle_deg(0.3, d), "slope_deg", axel.DynError, SIGNED,
     [-90.5, 100.0], [-90.0, 90.0, 30.0]),
    (lambda d: axel.simulate(axel.Rover("axel2"), slope_deg=d, seconds=0.01), "slope_deg",
     axel.DynError, SIGNED, [-90.5, 90.5], [-90.0, 30.0]),
    (lambda d: axel.hw.SimRover(slope_deg=d), "slope_deg", axel.hw.HardwareValueError, SIGNED,
     [91.0], [30.0]),
    (lambda d: axel.TerrainModel(dem(), max_tether_free_slope_deg=d), "max_tether_free_slope_deg",
     axel.DemError, ACUTE, [0.0, 90.0, 120.0], [1e-6, 20.0, 89.999]),
    (lambda d: axel.detect_obstacles(dem(), theta_max_deg=d), "theta_max_deg", axel.DemError,
     ACUTE, [0.0, 90.0], [40.0, 89.999]),
]


@pytest.mark.parametrize("call,name,error,range_,refused,taken", CASES,
                         ids=[f"{c[1]}-{i}" for i, c in enumerate(CASES)])
def test_an_angle_is_checked_in_degrees(call, name, error, range_, refused, taken):
    for deg in refused + [math.nan, math.inf]:
        with pytest.raises(error) as info:
            call(deg)
        e = info.value
        assert e.kind == "InvalidParameter" and e.name == name, (deg, e.name)
        got = float(e.value)
        assert got == deg or (math.isnan(got) and math.isnan(deg)), (deg, e.value)
        assert name in str(e) and range_ in str(e), str(e)
    for deg in taken:
        call(deg)


def test_the_streaming_detection_checks_theta_max_in_degrees(tmp_path):
    path = tmp_path / "wall.npy"
    np.save(path, -0.5 * np.mgrid[0:40, 0:20][0].astype(np.float64))
    with pytest.raises(axel.DemError) as info:
        axel.detect_obstacles_streaming(path, theta_max_deg=90.0)
    assert (info.value.name, info.value.value) == ("theta_max_deg", 90.0)
    assert ACUTE in str(info.value)
