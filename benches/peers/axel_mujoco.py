"""axel's dynamics scenarios (thesis ch. 4-5) as MuJoCo models: the independent peer.

Entry points:

- ``slope_model_xml(rover, slope_rad, tether_length_m)``, ``settled_tension(...)``,
  ``tendon_limit_force(...)``: the original settled tethered-slope case (``Scenario::tethered_slope``
  with a rigid tendon limit); used by benches/peers/mujoco_step.py.
- ``Peer(rover, slope_rad, ...)``: a general model of the same rover -- chassis (body and, when
  the caster is rigid, the arm) on a free joint, the caster arm on its own hinge held by a joint
  spring and damper about its start angle (or free, or rigid), two wheels on hinges (free with
  viscous drag, spring-held, or welded), and the tether as MuJoCo's own element: a spatial
  tendon from the caster tip to the anchor site with the cord's stiffness ``EA / l0`` (the
  material's axial rigidity over the unstretched length) and a dead-band ``springlength="0 l0"``,
  so that it pulls only when stretched beyond ``l0`` and never pushes (one-sided; a damping
  coefficient, if given, is MuJoCo's tendon damping, which acts slack or taut). Nothing of
  axel's tether law is restated: no force is applied by this script. Rigid-body dynamics,
  wheel-ground contact and friction, the tendon and the integrator are MuJoCo's own; the
  inertias are MuJoCo's from the geoms (body a solid cylinder the wheel base long, arm a thin
  capsule) except the wheels', given as thin rims (the rover's description: a cleated rim on a
  hub, whose mass sits at the radius; no MuJoCo primitive is a ring). ``Peer.run(seconds)``
  returns time histories.

``rover`` is a mapping with the fields of ``axel.Rover`` (``Rover.to_json()``), SI units.

Frames: MuJoCo's world here has x up the slope, z OUT of the plane (gravity tilted), y across;
axel's thesis frame has z INTO the plane, so ``y_axel = -y_mj``, ``z_axel = -z_mj`` and a heading
``alpha`` in axel is ``-alpha`` here. The arm's pitch ``psi`` (tip height ``r_w + L_c sin psi``) is
the same number in both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def slope_model_xml(rover: dict, slope_rad: float, tether_length_m: float,
                    gravity: float = 9.80665, wheel_damping: float | None = None) -> str:
    """MJCF text of the tethered rover on a slope of ``slope_rad`` (rigid caster, tendon limit)."""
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


def total_mass(rover: dict) -> float:
    """``m_b + 2 m_w + m_c`` [kg]."""
    return rover["body_mass"] + 2.0 * rover["wheel_mass"] + rover["caster_mass"]


def caster_hold_gains(rover: dict) -> tuple[float, float]:
    """The caster PD hold of ``Scenario::tethered_slope``: ``kp = tau_max / 0.05``, critical ``kd``."""
    kp = rover["caster_torque_max"] / 0.05
    half = 0.5 * (rover["caster_length"] - rover["body_radius"])
    j = rover["caster_mass"] * (2.0 * half) ** 2 / 12.0 + rover["caster_mass"] * (
        rover["body_radius"] + half) ** 2
    return kp, 2.0 * math.sqrt(kp * j)


@dataclass
class Peer:
    """One axel scenario in MuJoCo (see the module doc). Angles in radians, axel's conventions."""

    rover: dict
    slope_rad: float
    #: Heading alpha in axel's thesis frame (0 = up-slope, pi/2 = across with wheel 1 up-slope).
    heading_rad: float = 0.0
    #: Arm pitch psi at t = 0 (axel's theta_c with beta = 0).
    arm_rad: float = 0.0
    #: "free" (viscous drag ``wheel_kd``), "hold" (spring ``wheel_kp``, damper ``wheel_kd``) or "welded".
    wheels: str = "free"
    wheel_kp: float = 0.0
    wheel_kd: float = 0.0
    #: "hold" (spring ``caster_kp``, damper ``caster_kd`` about ``arm_rad``), "free" or "rigid".
    caster: str = "hold"
    caster_kp: float = 0.0
    caster_kd: float = 0.0
    #: Anchor in axel's thesis frame (z into the slope) or None (untethered).
    anchor_in_slope: tuple[float, float, float] | None = None
    #: Unstretched tether length l0 [m] (the tendon's dead-band ends there).
    tether_length_m: float = 0.0
    #: The cord's axial rigidity EA [N]; None: the rover's ``tether_axial_rigidity``.
    tether_ea_n: float | None = None
    #: MuJoCo tendon damping [N s/m] (two-sided: it acts while slack too); 0 by default.
    tether_damping_ns_m: float = 0.0
    #: MuJoCo time step [s] and contact softness (solref time constant) [s].
    timestep: float = 5e-4
    solref_s: float = 0.002
    #: Wheel half-width [m] of the cylinder geoms (the contact line's length).
    wheel_half_width: float = 0.005
    gravity: float | None = None
    _model: object = field(default=None, init=False, repr=False)

    def tether_stiffness(self) -> float:
        """The tendon's stiffness ``EA / l0`` [N/m]."""
        ea = self.rover["tether_axial_rigidity"] if self.tether_ea_n is None else self.tether_ea_n
        return ea / self.tether_length_m

    def xml(self) -> str:
        """The MJCF text."""
        r = self.rover
        rb, rw, wb, lc = r["body_radius"], r["wheel_radius"], 0.5 * r["wheel_base"], r["caster_length"]
        mu = r["wheel_friction"]
        g = r["gravity"] if self.gravity is None else self.gravity
        gx, gz = -g * math.sin(self.slope_rad), -g * math.cos(self.slope_rad)
        c, s = math.cos(self.arm_rad), math.sin(self.arm_rad)
        yaw_deg = -math.degrees(self.heading_rad)
        arm_geom = (f'<geom name="arm" type="capsule" fromto="{rb * c} 0 {rb * s} {lc * c} 0 {lc * s}" '
                    f'size="0.005" mass="{r["caster_mass"]}" contype="0" conaffinity="0"/>'
                    f'<site name="tip" pos="{lc * c} 0 {lc * s}" size="0.01"/>')
        if self.caster == "rigid":
            caster_xml = arm_geom
        else:
            stiff = self.caster_kp if self.caster == "hold" else 0.0
            damp = self.caster_kd if self.caster == "hold" else 0.0
            caster_xml = (f'<body name="caster"><joint name="theta_c" type="hinge" axis="0 -1 0" '
                          f'stiffness="{stiff}" damping="{damp}"/>{arm_geom}</body>')

        mw = r["wheel_mass"]
        wheel_inertial = (f'<inertial pos="0 0 0" mass="{mw}" '
                          f'diaginertia="{0.5 * mw * rw * rw} {mw * rw * rw} {0.5 * mw * rw * rw}"/>')

        def wheel(name: str, y: float) -> str:
            geom = (f'{wheel_inertial}<geom type="cylinder" size="{rw} {self.wheel_half_width}" '
                    f'euler="90 0 0" mass="{mw}" friction="{mu} 0 0" condim="3"/>')
            if self.wheels == "welded":
                return f'<body name="{name}" pos="0 {y} 0">{geom}</body>'
            kp = self.wheel_kp if self.wheels == "hold" else 0.0
            return (f'<body name="{name}" pos="0 {y} 0"><joint name="{name}_phi" type="hinge" '
                    f'axis="0 -1 0" stiffness="{kp}" damping="{self.wheel_kd}"/>{geom}</body>')

        tendon = ""
        anchor_site = ""
        if self.anchor_in_slope is not None:
            ax, ay, az = self.anchor_in_slope
            anchor_site = f'<site name="anchor" pos="{ax} {-ay} {-az}" size="0.01"/>'
            l0 = self.tether_length_m
            tendon = (f'<tendon><spatial name="tether" stiffness="{self.tether_stiffness()}" '
                      f'springlength="0 {l0}" damping="{self.tether_damping_ns_m}">'
                      '<site site="tip"/><site site="anchor"/></spatial></tendon>')
        # Wheel 1 (axel's left) sits at +w_b along axel's axle (sin a, -cos a, 0): in this
        # frame (y flipped) that is +w_b along the chassis' local +y. The body's geom is the
        # wheel base long (its inertia MuJoCo's solid cylinder's); it collides with nothing.
        return f"""
<mujoco model="axel_peer">
  <option timestep="{self.timestep}" gravity="{gx} 0 {gz}" noslip_iterations="30" cone="elliptic" jacobian="dense"/>
  <default><geom solref="{self.solref_s} 1"/></default>
  <worldbody>
    <geom name="slope" type="plane" size="100 100 0.1" friction="{mu} 0 0"/>
    {anchor_site}
    <body name="chassis" pos="0 0 {rw}" euler="0 0 {yaw_deg}">
      <freejoint/>
      <geom name="body" type="cylinder" size="{rb} {wb}" euler="90 0 0"
            mass="{r['body_mass']}" contype="0" conaffinity="0"/>
      {caster_xml}
      {wheel("wheel1", wb)}
      {wheel("wheel2", -wb)}
    </body>
  </worldbody>
  {tendon}
</mujoco>
"""

    def run(self, seconds: float, record_every: int = 1) -> dict[str, np.ndarray]:
        """Simulates ``seconds``; returns ``time``, ``tension`` (the tendon's spring force
        ``k (L - l0)`` while stretched, from MuJoCo's tendon length), ``x``, ``y``, ``vx``
        (chassis in axel's thesis frame), ``psi`` (arm pitch) and ``wheel_load`` (N, 2) [N]
        (normal contact force per wheel, axel's left/right)."""
        import mujoco

        model = mujoco.MjModel.from_xml_string(self.xml())
        data = mujoco.MjData(model)
        tethered = self.anchor_in_slope is not None
        wheel_body = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in ("wheel1", "wheel2")]
        chassis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "chassis")
        arm_body = chassis if self.caster == "rigid" else mujoco.mj_name2id(
            model, mujoco.mjtObj.mjOBJ_BODY, "caster")
        if tethered:
            k = float(model.tendon_stiffness[0])
            l0 = float(model.tendon_lengthspring[0][1])
        steps = int(round(seconds / model.opt.timestep))
        out: dict[str, list] = {k: [] for k in ("time", "tension", "x", "y", "vx", "psi", "wheel_load")}
        force6 = np.zeros(6)
        mujoco.mj_forward(model, data)
        for step in range(steps + 1):
            if step % record_every == 0:
                tension = k * max(float(data.ten_length[0]) - l0, 0.0) if tethered else 0.0
                loads = [0.0, 0.0]
                for i in range(data.ncon):
                    con = data.contact[i]
                    b = model.geom_bodyid[con.geom2] if model.geom_bodyid[con.geom1] == 0 else model.geom_bodyid[con.geom1]
                    if b in wheel_body:
                        mujoco.mj_contactForce(model, data, i, force6)
                        loads[wheel_body.index(b)] += force6[0]
                xpos = data.xpos[chassis]
                rot = data.xmat[arm_body].reshape(3, 3)
                tip_dir = rot @ np.array([math.cos(self.arm_rad), 0.0, math.sin(self.arm_rad)])
                heading = np.array([math.cos(self.heading_rad), -math.sin(self.heading_rad), 0.0])
                horiz = float(tip_dir @ heading)
                out["time"].append(data.time)
                out["tension"].append(tension)
                out["x"].append(float(xpos[0]))
                out["y"].append(float(-xpos[1]))
                out["vx"].append(float(data.qvel[0]))
                out["psi"].append(math.atan2(tip_dir[2], horiz))
                out["wheel_load"].append(loads)
            mujoco.mj_step(model, data)
        return {k: np.asarray(v) for k, v in out.items()}
