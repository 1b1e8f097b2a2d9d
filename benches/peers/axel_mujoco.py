"""The tethered-slope scenario of axel's dynamics (thesis ch. 5) as a MuJoCo model.

Entry points: ``slope_model_xml(rover, slope_rad, tether_length_m)`` builds the MJCF text;
``settled_tension(rover, slope_rad, tether_length_m, seconds)`` simulates it and returns the
tendon-limit force [N] at the end. ``rover`` is a mapping with the fields of ``axel.Rover``
(SI units): body_mass, wheel_mass, caster_mass, body_radius, wheel_radius, wheel_base,
caster_length, wheel_friction.

The model matches ``axel_dyn::Scenario::tethered_slope``: gravity tilted by the slope
(x up-slope, z out of the plane), the body and caster arm one rigid chassis on a free
joint (the caster held, the tether attached at the caster tip), two free wheels with the
same viscous drag, and the tether a spatial tendon from the tip to an anchor at axle height
``tether_length_m`` beyond the tip, with a length limit (unilateral: slack -> no force).
Used by crates/axel-py/tests/test_mujoco_peer.py and benches/peers/mujoco_step.py.
"""

from __future__ import annotations

import math


def slope_model_xml(rover: dict, slope_rad: float, tether_length_m: float,
                    gravity: float = 9.80665, wheel_damping: float | None = None) -> str:
    """MJCF text of the tethered rover on a slope of ``slope_rad``."""
    rb = rover["body_radius"]
    rw = rover["wheel_radius"]
    wb = 0.5 * rover["wheel_base"]
    lc = rover["caster_length"]
    mu = rover["wheel_friction"]
    g = gravity
    gx, gz = -g * math.sin(slope_rad), -g * math.cos(slope_rad)
    kd = 0.2 * rover["wheel_torque_max"] if wheel_damping is None else wheel_damping
    anchor_x = lc + tether_length_m
    body_len = 2.0 * wb - 0.06
    return f"""
<mujoco model="axel_tethered_slope">
  <option timestep="0.001" gravity="{gx} 0 {gz}" noslip_iterations="20" cone="elliptic"/>
  <worldbody>
    <geom name="slope" type="plane" size="50 50 0.1" friction="{mu} 0.0 0.0"/>
    <site name="anchor" pos="{anchor_x} 0 {rw}" size="0.02"/>
    <body name="chassis" pos="0 0 {rw}">
      <freejoint/>
      <geom name="body" type="cylinder" size="{rb} {0.5 * body_len}" euler="90 0 0"
            mass="{rover['body_mass']}" contype="0" conaffinity="0"/>
      <geom name="caster" type="capsule" fromto="{rb} 0 0 {lc} 0 0" size="0.01"
            mass="{rover['caster_mass']}" contype="0" conaffinity="0"/>
      <site name="tip" pos="{lc} 0 0" size="0.02"/>
      <body name="wheel1" pos="0 {wb} 0">
        <joint name="phi1" type="hinge" axis="0 1 0" damping="{kd}"/>
        <geom type="cylinder" size="{rw} 0.02" euler="90 0 0" mass="{rover['wheel_mass']}"
              friction="{mu} 0.0 0.0" condim="3"/>
      </body>
      <body name="wheel2" pos="0 {-wb} 0">
        <joint name="phi2" type="hinge" axis="0 1 0" damping="{kd}"/>
        <geom type="cylinder" size="{rw} 0.02" euler="90 0 0" mass="{rover['wheel_mass']}"
              friction="{mu} 0.0 0.0" condim="3"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="tether" limited="true" range="0 {tether_length_m}">
      <site site="tip"/>
      <site site="anchor"/>
    </spatial>
  </tendon>
</mujoco>
"""


def tendon_limit_force(model, data) -> float:
    """Sum of the tendon-limit constraint forces [N] (the tether tension)."""
    import mujoco

    total = 0.0
    for i in range(data.nefc):
        if data.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_LIMIT_TENDON:
            total += data.efc_force[i]
    return float(total)


def settled_tension(rover: dict, slope_rad: float, tether_length_m: float,
                    seconds: float = 10.0, gravity: float = 9.80665) -> float:
    """Tether tension [N] after ``seconds`` of simulation (the rover settles on the tether)."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(slope_model_xml(rover, slope_rad, tether_length_m, gravity))
    data = mujoco.MjData(model)
    steps = int(round(seconds / model.opt.timestep))
    for _ in range(steps):
        mujoco.mj_step(model, data)
    # Average over the last 0.5 s to remove any residual contact chatter.
    acc, n = 0.0, int(round(0.5 / model.opt.timestep))
    for _ in range(n):
        mujoco.mj_step(model, data)
        acc += tendon_limit_force(model, data)
    return acc / n
