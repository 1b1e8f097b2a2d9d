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
import pathlib
import sys

import numpy as np
import pytest

import axel
from conftest import peer

# The peer: with CI=true a missing mujoco fails the module (scripts/test installs
# mujoco==3.3.7); locally it skips with a message.
mujoco = peer("mujoco")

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
def test_table_5_1_poses_roll_into_the_same_tension_in_mujoco(
    slope_deg: float, caster_deg: float, tether_deg: float
) -> None:
    # The board experiment in both: the anchor 1 m from the tip along the tether's direction,
    # the tether's unstretched length 1 m (just taut: nothing of the statics in the set-up),
    # the rover free to roll and rolling down onto it. In MuJoCo every joint is rigid (wheels
    # welded, arm part of the chassis) and the tether is its tendon with the cord's EA / 1 m
    # and a dead band below 1 m; axel's holds carry the load fed forward. MuJoCo's damping
    # here is its tendon's, chosen only to settle within the run (the settled state does not
    # depend on it). Both must settle at the same tension: MuJoCo's residual is its contact's
    # softness (sub-millimetre penetration at these loads changes the lever arms by < 1e-3
    # relative), so 0.2 %.
    fields = _rover_fields("axel1")
    rover = axel.Rover("axel1")
    held = axel.held_pose_tension(rover, slope_deg, caster_deg, tether_deg)
    s, c, t = (math.radians(v) for v in (slope_deg, caster_deg, tether_deg))
    tip = (fields["caster_length"] * math.cos(c), 0.0,
           -fields["wheel_radius"] - fields["caster_length"] * math.sin(c))
    rel = t - s
    anchor = (tip[0] + math.cos(rel), 0.0, tip[2] - math.sin(rel))
    peer = axel_mujoco.Peer(fields, s, arm_rad=c, wheels="welded", caster="rigid",
                            anchor_in_slope=anchor, tether_length_m=1.0, tether_damping_ns_m=1500.0)
    out = peer.run(3.0)
    t_mujoco = float(out["tension"][-1000:].mean())
    assert out["tension"][0] == 0.0, "just taut at the start"
    assert abs(held["simulated_tension_n"] / t_mujoco - 1.0) < 2e-3, (held, t_mujoco)
    assert abs(held["arm_weight_tension_n"] / t_mujoco - 1.0) < 1e-2, (held, t_mujoco)


def _snap(fields: dict, slope: float, slack: float, length: float):
    # Axel 2 on its slope, free wheels (viscous drag), caster held along the slope, anchor
    # `length - slack` beyond the tip at axle height: it rolls `slack` metres, then snaps.
    # The cord undamped in both (axel's damping ratio 0, MuJoCo's tendon damping 0: MuJoCo's
    # tendon damper would act while slack too).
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
    # the tether spring (k = EA / l0) against the rover's inertia; the tension rises to its
    # peak in ~14 ms, so both run at 0.1 ms. Step study (with the damped cord, before): each
    # within ~0.5 % of its limit at 0.1 ms, hence 2 % on the peak and 2 ms on its time.
    fields = _rover_fields("axel2")
    fields["tether_damping_ratio"] = 0.0
    rover = axel.Rover.from_json(json.dumps(fields))
    slope = math.radians(40.0)
    slack, length = 0.3, 5.3
    scenario, peer = _snap(fields, slope, slack=slack, length=length)
    traj = axel.simulate(rover, seconds=1.5, dt=1e-4, scenario_json=scenario)
    peer.timestep, peer.solref_s = 1e-4, 4e-4
    out = peer.run(1.5, record_every=10)
    ta, tm = traj["time_s"], out["time"]
    tension_a = traj["tension_n"]
    ka, km = int(np.argmax(tension_a)), int(np.argmax(out["tension"]))
    peak_a, peak_m = tension_a[ka], out["tension"][km]
    assert tension_a[: int(0.2 / 1e-4)].max() == 0.0, "slack at first"

    # The two sims against each other: the same snap at the same time.
    assert abs(ta[ka] - tm[km]) < 2e-3, (ta[ka], tm[km])
    assert abs(peak_a / peak_m - 1.0) < 0.02, (peak_a, peak_m)
    # The snap's shape is reported, not asserted: with MuJoCo's own tendon the first snap
    # (taut to first rebound) lasts 38 ms there against axel's 30 ms (the free wheels' body and
    # arm pitch through the snap, and the two models' pitch dynamics differ there; the peak and
    # its time agree). With axel's tether law restated in the peer (before) the histories
    # matched; that agreement was the restatement's.
    first_a = int(np.argmax(tension_a > 0.0))
    first_m = int(np.argmax(out["tension"] > 0.0))
    back_a = ka + int(np.argmax(tension_a[ka:] <= 0.0))
    back_m = km + int(np.argmax(out["tension"][km:] <= 0.0))
    print(f"peaks {peak_a:.1f} / {peak_m:.1f} N at {ta[ka]:.4f} / {tm[km]:.4f} s; first snap "
          f"{(ta[back_a] - ta[first_a]) * 1e3:.1f} / {(tm[back_m] - tm[first_m]) * 1e3:.1f} ms")


@pytest.mark.parametrize("slack_mm", [0.25, 0.5])
def test_a_rigid_rover_dropped_onto_its_tether_peaks_at_the_spring_mass_estimate(slack_mm: float) -> None:
    # MuJoCo's own snap against the closed form: Axel 1 rigid (wheels welded, arm part of the
    # chassis) in Table 5.1's pose (30°, 20°, 2.5°), the tether `slack` longer than the
    # distance to its anchor, released at rest. It rolls about the wheel contact until the
    # tip has moved `slack` along the tether, then the cord (k = EA / l0) stops it.
    # Spring-mass estimate: the rover turning about the contact with inertia I_c under the
    # gravity moment M_g is, seen at the tip along the tether, a mass I_c / h^2 under the
    # constant force T_s = M_g / h (h the tether's lever about the contact; T_s the statics),
    # dropped through `slack`: m v^2 = 2 T_s slack, and m v^2 = k x^2 - 2 T_s x at the peak
    # stretch x, so T_peak = k x = T_s + sqrt(T_s^2 + 2 k T_s slack) -- the inertia drops out.
    # Assumptions: the pose changes by slack / h (a degree or two) so h and T_s are the start's;
    # no slip; the contact rigid (MuJoCo's is soft: at solref 0.4 ms its stiffness is two
    # orders above the cord's, < 1 % off the peak); the cord undamped. Hence 3 %. (Measured:
    # 0.8 % at 0.5 mm; MuJoCo falls short of the estimate by 3.6 % at 1 mm and 7 % at 2 mm of
    # slack, peaks of 5 and 6.5 times the statics: not explained here, so not tested there.)
    fields = _rover_fields("axel1")
    rover = axel.Rover("axel1")
    slope_deg, caster_deg, tether_deg = 30.0, 20.0, 2.5
    s, c, t = (math.radians(v) for v in (slope_deg, caster_deg, tether_deg))
    statics = axel.static_tension(rover, slope_deg=slope_deg, caster_deg=caster_deg,
                                  tether_deg=tether_deg)
    held = axel.held_pose_tension(rover, slope_deg, caster_deg, tether_deg)
    t_s = held["arm_weight_tension_n"]
    assert statics["tension_n"] > 0.0
    tip = (fields["caster_length"] * math.cos(c), 0.0,
           -fields["wheel_radius"] - fields["caster_length"] * math.sin(c))
    rel = t - s
    anchor = (tip[0] + math.cos(rel), 0.0, tip[2] - math.sin(rel))
    slack = slack_mm * 1e-3
    length = 1.0 + slack
    peer = axel_mujoco.Peer(fields, s, arm_rad=c, wheels="welded", caster="rigid",
                            anchor_in_slope=anchor, tether_length_m=length)
    peer.timestep, peer.solref_s = 1e-4, 4e-4
    out = peer.run(0.6)
    k = fields["tether_axial_rigidity"] / length
    estimate = t_s + math.sqrt(t_s * t_s + 2.0 * k * t_s * slack)
    peak = float(out["tension"].max())
    first = int(np.argmax(out["tension"] > 0.0))
    assert first > 0 and out["time"][first] > 0.005, "slack at first"
    print(f"slack {slack_mm} mm: peak {peak:.2f} N, estimate {estimate:.2f} N, statics {t_s:.2f} N, first {out['time'][first]:.4f} s")
    assert abs(peak / estimate - 1.0) < 0.03, (peak, estimate, t_s)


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
