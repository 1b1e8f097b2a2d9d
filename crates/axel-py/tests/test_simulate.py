"""axel.simulate from Python: array shapes and bad input (no peer needed; the MuJoCo
comparisons are in test_mujoco_peer.py)."""

import pytest

import axel


def test_trajectory_arrays_have_consistent_shapes() -> None:
    rover = axel.Rover("axel1")
    traj = axel.simulate(rover, slope_deg=30.0, seconds=0.05, dt=1e-3)
    n = traj["time_s"].shape[0]
    assert n == 51
    assert traj["q"].shape == (n, 7) and traj["qd"].shape == (n, 7)
    assert traj["tension_n"].shape == (n,) and traj["slip"].shape == (n,)
    assert traj["forces_n"].shape == (n, 4)


def test_bad_input_raises_dynamics_error() -> None:
    rover = axel.Rover("axel1")
    with pytest.raises(axel.DynamicsError):
        axel.simulate(rover, slope_deg=30.0, seconds=1.0, dt=0.0)
    with pytest.raises(axel.DynamicsError):
        axel.Rover("axel9")
