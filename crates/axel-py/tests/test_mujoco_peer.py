"""MuJoCo as an independent peer of axel's multiple-model dynamics (issue 4).

The same static slope scenario -- Axel 2 (tether spool decoupled from body pitch) hanging on
its tether on a 30 deg slope, free wheels, caster held -- simulated by MuJoCo (a spatial tendon
with a length limit, ``noslip_iterations`` on; model in benches/peers/axel_mujoco.py) and by
``axel.simulate`` must settle at the same tether tension within 0.5 %.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import sys

import pytest

if os.environ.get("CI") == "true":
    # In CI the peer is required: a missing wheel is a failure, never a silent skip.
    import mujoco
else:
    mujoco = pytest.importorskip(
        "mujoco",
        reason="the mujoco wheel is not installed (scripts/test installs mujoco==3.3.7); "
        "peer test skipped locally",
    )

import axel  # noqa: E402

PEERS = pathlib.Path(__file__).resolve().parents[3] / "benches" / "peers"
sys.path.insert(0, str(PEERS))
import axel_mujoco  # noqa: E402


@pytest.mark.parametrize("slope_deg", [20.0, 30.0, 45.0])
def test_settled_tension_matches_mujoco(slope_deg: float) -> None:
    rover = axel.Rover("axel2")
    fields = json.loads(rover.to_json())
    slope = math.radians(slope_deg)

    traj = axel.simulate(rover, slope_deg=slope_deg, seconds=8.0, dt=1e-3, tether_length_m=5.0)
    t_axel = float(traj["tension"][-1])
    t_mujoco = axel_mujoco.settled_tension(fields, slope, 5.0, seconds=8.0, gravity=fields["gravity"])

    assert t_axel > 0.0 and t_mujoco > 0.0
    assert abs(t_axel / t_mujoco - 1.0) < 5e-3, (t_axel, t_mujoco)
    # Both near the along-slope weight m g sin(theta_s) (anchor far, at axle height).
    mg_sin = rover.weight * math.sin(slope)
    assert abs(t_axel / mg_sin - 1.0) < 5e-3


def test_trajectory_arrays_have_consistent_shapes() -> None:
    rover = axel.Rover("axel1")
    traj = axel.simulate(rover, slope_deg=30.0, seconds=0.05, dt=1e-3)
    n = traj["time"].shape[0]
    assert n == 51
    assert traj["q"].shape == (n, 7) and traj["qd"].shape == (n, 7)
    assert traj["tension"].shape == (n,) and traj["slip"].shape == (n,)
    assert traj["forces"].shape == (n, 4)


def test_bad_input_raises_dynamics_error() -> None:
    rover = axel.Rover("axel1")
    with pytest.raises(axel.DynamicsError):
        axel.simulate(rover, slope_deg=30.0, seconds=1.0, dt=0.0)
    with pytest.raises(axel.DynamicsError):
        axel.Rover("axel9")
