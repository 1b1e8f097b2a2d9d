"""MuJoCo as an independent peer of axel's multiple-model dynamics (issues 4 and 10).

Models in benches/peers/axel_mujoco.py. MuJoCo brings its own rigid-body dynamics, wheel-ground
contact and friction (soft contacts, elliptic cones, ``noslip_iterations``) and integrator
(semi-implicit Euler at 0.5 ms); the tether is the same unilateral spring-damper as axel's,
applied through MuJoCo's tendon Jacobian. Scenarios chosen so that the two could disagree:

- the settled free-wheel slope case (tendon limit; T = m g sin theta also follows from statics);
- Table 5.1 poses with every joint held (arm raised: the arm's weight and the tether's lever
  about the wheel contact decide the tension);
- a taut snap after 0.3 m of slack (peak tension and its time, and the tension history);
- a cross-slope slip onset (both wheels sliding sideways; displacement history);
- the tip-over threshold across the slope (uphill wheel unloading).

Tolerances are argued per test from the peer's accuracy: MuJoCo's contacts are soft (solref
time constant 2 ms), its integrator first order at 0.5 ms against axel's RK4 at 1 ms.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import sys

import numpy as np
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
    t_axel = float(traj["tension_n"][-1])
    t_mujoco = axel_mujoco.settled_tension(fields, slope, 5.0, seconds=8.0, gravity=fields["gravity"])

    assert t_axel > 0.0 and t_mujoco > 0.0
    assert abs(t_axel / t_mujoco - 1.0) < 5e-3, (t_axel, t_mujoco)
    # Both near the along-slope weight m g sin(theta_s) (anchor far, at axle height).
    mg_sin = rover.weight_n * math.sin(slope)
    assert abs(t_axel / mg_sin - 1.0) < 5e-3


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


def _rover_fields(name: str) -> dict:
    return json.loads(axel.Rover(name).to_json())


def _scenario(fields: dict, **kw) -> str:
    base = {
        "slope": 0.0,
        "q0": [0.0] * 7,
        "qd0": [0.0] * 7,
        "anchor_in_slope": None,
        "tether_length": 0.0,
        "wheels": {"mode": "free"},
        "caster": {"mode": "free"},
        "tip_stiffness": 2.0e4,
        "tip_damping": 2.0e2,
    }
    base.update(kw)
    return json.dumps(base)


@pytest.mark.parametrize(
    "slope_deg,caster_deg,tether_deg",
    [(30.0, 20.0, 2.5), (30.0, 90.0, 1.3), (30.0, 145.8, 8.8), (35.2, 62.2, 3.3), (40.6, 126.6, 6.1)],
)
def test_held_table_5_1_poses_settle_at_the_same_tension_as_mujoco(
    slope_deg: float, caster_deg: float, tether_deg: float
) -> None:
    # Every joint rigid in MuJoCo (wheels welded, arm part of the chassis), held by axel's PD
    # holds with the load fed forward: both must settle at the same tension. MuJoCo's
    # residual is its contact's softness (sub-millimetre penetration at these loads changes
    # the lever arms by < 1e-3 relative), so 0.2 %.
    fields = _rover_fields("axel1")
    rover = axel.Rover("axel1")
    held = axel.held_pose_tension(rover, slope_deg, caster_deg, tether_deg)
    s, c, t = (math.radians(v) for v in (slope_deg, caster_deg, tether_deg))
    tip = (fields["caster_length"] * math.cos(c), 0.0,
           -fields["wheel_radius"] - fields["caster_length"] * math.sin(c))
    rel = t - s
    anchor = (tip[0] + math.cos(rel), 0.0, tip[2] - math.sin(rel))
    k = fields["tether_axial_rigidity"] / 1.0
    peer = axel_mujoco.Peer(fields, s, arm_rad=c, wheels="welded", caster="rigid",
                            anchor_in_slope=anchor,
                            tether_length_m=1.0 - held["arm_weight_tension_n"] / k)
    out = peer.run(3.0)
    t_mujoco = float(out["tension"][-1000:].mean())
    assert abs(held["simulated_tension_n"] / t_mujoco - 1.0) < 2e-3, (held, t_mujoco)


def _snap(fields: dict, slope: float, slack: float, length: float):
    # Axel 2 on its slope, free wheels (viscous drag), caster PD-held along the slope, anchor
    # `length - slack` beyond the tip at axle height: it rolls `slack` metres, then snaps.
    kp, kd = axel_mujoco.caster_hold_gains(fields)
    anchor = (fields["caster_length"] + length - slack, 0.0, -fields["wheel_radius"])
    wheel_kd = 0.2 * fields["wheel_torque_max"]
    scenario = _scenario(
        fields, slope=slope, anchor_in_slope=list(anchor), tether_length=length,
        wheels={"mode": "hold", "kp": 0.0, "kd": wheel_kd},
        caster={"mode": "hold", "kp": kp, "kd": kd},
    )
    peer = axel_mujoco.Peer(fields, slope, wheels="free", wheel_kd=wheel_kd, caster="hold",
                            caster_kp=kp, caster_kd=kd, anchor_in_slope=anchor,
                            tether_length_m=length)
    return scenario, peer


def test_taut_snap_peak_and_history_match_mujoco() -> None:
    # Time to the snap is set by the rolling dynamics (mass, wheel inertia, drag), the peak by
    # the tether spring (k = EA / l_t = 75 kN/m) against the rover's inertia; the tension rises
    # to its peak in about 5 ms, so both run at 0.1 ms. Step study (peak tension): axel RK4
    # 1747 / 1783 / 1794 N at 1 / 0.25 / 0.1 ms, MuJoCo Euler 1885 / 1803 N at 0.5 / 0.1 ms: at
    # 0.1 ms each is within ~0.5 % of its limit, hence 2 % on the peak and 2 ms on its time.
    fields = _rover_fields("axel2")
    rover = axel.Rover("axel2")
    slope = math.radians(40.0)
    scenario, peer = _snap(fields, slope, slack=0.3, length=5.3)
    traj = axel.simulate(rover, seconds=1.5, dt=1e-4, scenario_json=scenario)
    peer.timestep, peer.solref_s = 1e-4, 4e-4
    out = peer.run(1.5, record_every=10)
    ta, tm = traj["time_s"], out["time"]
    ka, km = int(np.argmax(traj["tension_n"])), int(np.argmax(out["tension"]))
    peak_a, peak_m = traj["tension_n"][ka], out["tension"][km]
    assert traj["tension_n"][: int(0.2 / 1e-4)].max() == 0.0, "slack at first"
    assert abs(ta[ka] - tm[km]) < 2e-3, (ta[ka], tm[km])
    assert abs(peak_a / peak_m - 1.0) < 0.02, (peak_a, peak_m)
    # The whole history at matching times (MuJoCo interpolated onto axel's samples):
    # RMS difference within 3 % of the peak over the 1.5 s (snap and rebounds).
    on_axel = np.interp(ta, tm, out["tension"])
    rms = float(np.sqrt(np.mean((on_axel - traj["tension_n"]) ** 2)))
    assert rms < 0.03 * peak_m, (rms, peak_m)


@pytest.mark.parametrize("slope_deg", [35.0, 45.0])
def test_cross_slope_slip_onset_matches_mujoco(slope_deg: float) -> None:
    # Heading across the slope, arm held straight up, untethered: the wheels hold below
    # atan(mu) = 38.7 deg and both slide sideways above it with a = g (sin - mu cos).
    # Displacement down the slope at matching times: MuJoCo's soft contact creeps by well
    # under a millimetre when holding; sliding, its first-order integrator and contact
    # softness give ~1 % (and 2 mm) at 1 s.
    fields = _rover_fields("axel1")
    rover = axel.Rover("axel1")
    slope = math.radians(slope_deg)
    kp, kd = axel_mujoco.caster_hold_gains(fields)
    q0 = [0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0, math.pi / 2]
    scenario = _scenario(fields, slope=slope, q0=q0, caster={"mode": "hold", "kp": kp, "kd": kd})
    traj = axel.simulate(rover, seconds=1.0, dt=1e-3, scenario_json=scenario)
    peer = axel_mujoco.Peer(fields, slope, heading_rad=math.pi / 2, arm_rad=math.pi / 2,
                            wheels="free", caster="hold", caster_kp=kp, caster_kd=kd)
    out = peer.run(1.0)
    mu = fields["wheel_friction"]
    accel = fields["gravity"] * (math.sin(slope) - mu * math.cos(slope))
    for t in (0.25, 0.5, 0.75, 1.0):
        xa = float(np.interp(t, traj["time_s"], traj["q"][:, 0]))
        xm = float(np.interp(t, out["time"], out["x"]))
        if accel <= 0.0:
            assert abs(xa) < 1e-6 and abs(xm) < 1e-3, (t, xa, xm)
        else:
            expect = -0.5 * accel * t * t
            assert abs(xa / expect - 1.0) < 0.01, (t, xa, expect)
            assert abs(xm - xa) < 0.01 * abs(expect) + 2e-3, (t, xa, xm)


def test_tip_over_threshold_matches_mujoco() -> None:
    # Across the slope with friction high enough not to slide, arm straight up: the uphill
    # wheel unloads where the centre of mass passes over the downhill contact,
    # tan(theta) = w_b / h_cm. MuJoCo's wheels are 10 mm wide cylinders (the contact edge sits
    # 5 mm further out) -- well inside the +-2 deg bracket tested.
    fields = _rover_fields("axel1")
    fields["wheel_friction"] = 3.0
    rover = axel.Rover("axel1")
    rover_json = json.loads(rover.to_json())
    rover_json["wheel_friction"] = 3.0
    rover3 = axel.Rover.from_json(json.dumps(rover_json))
    m = axel_mujoco.total_mass(fields)
    half = 0.5 * (fields["caster_length"] - fields["body_radius"])
    h_arm = fields["wheel_radius"] + fields["body_radius"] + half
    h_cm = ((m - fields["caster_mass"]) * fields["wheel_radius"] + fields["caster_mass"] * h_arm) / m
    tip_deg = math.degrees(math.atan(0.5 * fields["wheel_base"] / h_cm))
    kp, kd = axel_mujoco.caster_hold_gains(fields)
    q0 = [0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0, math.pi / 2]
    for slope_deg, tips in ((tip_deg - 2.0, False), (tip_deg + 2.0, True)):
        slope = math.radians(slope_deg)
        scenario = _scenario(fields, slope=slope, q0=q0,
                             caster={"mode": "hold", "kp": kp, "kd": kd})
        traj = axel.simulate(rover3, seconds=0.01, dt=1e-3, scenario_json=scenario)
        axel_tips = any(e["event"] == "tip_over" for e in traj["events"])
        peer = axel_mujoco.Peer(fields, slope, heading_rad=math.pi / 2, arm_rad=math.pi / 2,
                                wheels="free", caster="hold", caster_kp=kp, caster_kd=kd)
        out = peer.run(0.3)
        # Wheel 1 (axel's left) is the uphill one at heading +pi/2. Its contact chatters as
        # the soft contacts settle, so its load is averaged over the last 0.1 s: about zero
        # (under 2 % of the weight across the slope) means it has lifted.
        uphill = out["wheel_load"][:, 0]
        last = out["time"] > out["time"][-1] - 0.1
        weight_across = m * fields["gravity"] * math.cos(slope)
        mujoco_tips = bool(uphill[last].mean() < 0.02 * weight_across)
        assert axel_tips == tips, (slope_deg, traj["events"])
        assert mujoco_tips == tips, (slope_deg, uphill[-5:])
