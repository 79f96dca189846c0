"""DFKI's pendubot's MuJoCo model, written from its parameters: links, rotor, friction,
sensors, MJCF.

Two links on horizontal axes; the shoulder motor (a T-Motor AK80-6, 6:1) is a torque source
bounded to ±``u_max``, the elbow is passive. Each link is its mass at its centre of mass plus
its rotational inertia about that centre (``I − m·r²``: DFKI gives each inertia about its own
joint). Every number in the MJCF comes from ``Params``.

Two of DFKI's terms are not ordinary MJCF elements and are written as follows:

* the motors' rotor inertia ``Ir`` seen through the gear ``gr`` adds ``(gr² + 1)·Ir`` to M11,
  ``−gr·Ir`` to M12 and ``gr²·Ir`` to M22 (rotor 1 turns at ``gr·q̇1``, rotor 2, on link 1, at
  ``q̇1 − gr·q̇2``): the shoulder's ``armature`` ``gr²·Ir`` and the fixed tendon ``rotor_2``
  (shoulder − gr·elbow) with ``armature`` ``Ir`` give exactly that;
* a link inertia below ``m·r²`` (no rigid body has it, but the leaderboard's model levels ask
  for it, e.g. m2 × 1.25 with I2 kept) cannot be a body's inertia. The deficit ``d < 0`` of
  link 1 goes onto the shoulder's armature; link 2's, which acts on ``q̇1 + q̇2``
  (``d·[[1, 1], [1, 1]]``), is written as ``|d|`` on the fixed tendon ``link2_deficit``
  (shoulder − elbow) and ``−2·|d|`` on both joints' armatures, the same matrix.
* DFKI's dry friction ``cf·atan(100·q̇)`` is smooth and, in the leaderboard's studies,
  sometimes negative: neither is MuJoCo's ``frictionloss``. Each joint's ``(cf, 100)`` is
  the numeric ``<joint>_atan_friction``; pendsim's runner applies ``−cf·atan(100·q̇)`` on the
  joint each control period (one physics step here). MuJoCo alone (a dm_control task, a
  linearisation) leaves it out; at the documented ``cf = 0`` there is nothing to leave.
"""

from __future__ import annotations

import math

from pendsim.mjcf import POINT_MASS_INERTIA, camera_distance, head, num, tail, vec
from pendsim.rig import Rig
from pendsim.rigs.dfki_pendubot.params import Params

TIMESTEP = 0.002  # s: the leaderboard's RK4 step, one per control period
ATAN_SLOPE = 100.0  # s/rad: DFKI's cf·atan(100·q̇)
# Drawing sizes (m), not physics: the visual geoms carry no mass.
LINK_RADII = (0.012, 0.01)
MASS_RADII = (0.03, 0.025)
CLEARANCE = 0.15  # between link 2's lowest reach and the floor
ELBOW_OFFSET = 0.04  # link 2 swings this far in front of link 1 (towards the camera)


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Each absolute encoder's step, rad (0: read exactly, the leaderboard's sensing)."""
    step = 2 * math.pi / 2**p.encoder_bits if p.encoder_bits else 0.0
    return {"shoulder_encoder": step, "elbow_encoder": step}


def inertia_about_centres(p: Params) -> tuple[float, float]:
    """Each link's rotational inertia about its centre of mass, ``I − m·r²`` (kg·m²)."""
    return p.I1 - p.m1 * p.r1**2, p.I2 - p.m2 * p.r2**2


def armatures(p: Params) -> dict[str, float]:
    """The shoulder's and elbow's armature and the two tendons' (kg·m²): the rotor and any
    link inertia below ``m·r²`` (see the module docstring)."""
    c1, c2 = inertia_about_centres(p)
    d1, d2 = min(c1, 0.0), -min(c2, 0.0)
    return {
        "shoulder": p.gr**2 * p.Ir + d1 - 2 * d2,
        "elbow": -2 * d2,
        "rotor_2": p.Ir,
        "link2_deficit": d2,
    }


def atan_friction(p: Params) -> dict[str, tuple[float, float]]:
    """Each joint's ``(cf, slope)`` of DFKI's dry friction ``cf·atan(slope·q̇)``."""
    return {"shoulder": (p.cf1, ATAN_SLOPE), "elbow": (p.cf2, ATAN_SLOPE)}


def _body_inertia(centre: float) -> str:
    # a rod along the link: `centre` about the two axes across it, the floor along it
    about = max(centre, POINT_MASS_INERTIA)
    return vec([about, about, POINT_MASS_INERTIA])


def mjcf(rig: Rig, p: Params) -> str:
    """DFKI's pendubot's MJCF for ``p``, as text."""
    steps = encoder_resolutions(p)
    c1, c2 = inertia_about_centres(p)
    arm = armatures(p)
    reach = p.l1 + p.l2 + LINK_RADII[1]
    height = reach + CLEARANCE
    track = camera_distance(reach)
    fixed = camera_distance(height)
    friction = "\n".join(
        f'    <numeric name="{joint}_atan_friction" data="{vec(values)}"/>'
        for joint, values in atan_friction(p).items()
    )
    bits = f"{p.encoder_bits}-bit absolute encoders" if p.encoder_bits else "read exactly"
    return f"""<!--
  pendsim · dfki_pendubot — {rig.title}.
  Generated from pendsim.rigs.dfki_pendubot.Params by scripts/generate_models.py;
  do not edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [shoulder, elbow], qvel = [shoulder_dot, elbow_dot], which is
  DFKI's own x = (q1, q2, q̇1, q̇2).
    shoulder  q1 in rad, link 1 from hanging, counter-clockwise positive as seen by the
              cameras (they look along +y, so the hinge axis is −y).
    elbow     q2 in rad, link 2 relative to link 1.
  qpos = 0 is both links hanging; upright is q = (π, 0).

  Actuator `motor`: the shoulder torque in N·m, ctrlrange ±{num(p.u_max)} N·m; the elbow is passive.

  Friction: viscous b1 = {num(p.b1)}, b2 = {num(p.b2)} N·m·s/rad as the joints' damping; dry
    cf·atan(100·q̇) with cf1 = {num(p.cf1)}, cf2 = {num(p.cf2)} N·m in the numerics
    <joint>_atan_friction, applied by pendsim's runner (not by MuJoCo alone).

  Sensors: shoulder_encoder, elbow_encoder (jointpos; {bits}) and shoulder_rate, elbow_rate
    (jointvel, exact): the leaderboard's controllers see the whole state.

  Inertias: each link is its mass at its centre of mass (m1 = {num(p.m1)} kg at r1 = {num(p.r1)} m,
    m2 = {num(p.m2)} kg at r2 = {num(p.r2)} m past the elbow at l1 = {num(p.l1)} m) with I − m·r²
    about that centre ({num(c1)} and {num(c2)} kg·m²; DFKI's I1, I2 are about the joints).
    Rotor inertia Ir = {num(p.Ir)} kg·m² through the gear gr = {num(p.gr)}: the shoulder's armature
    gr²·Ir and the tendon rotor_2 (shoulder − gr·elbow) with armature Ir. A link inertia below
    m·r² goes onto the armatures (link2_deficit; models/README.md). Contacts are off.
-->
{head(rig, steps, gravity=p.g, timestep=TIMESTEP)}
    <default class="link">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule"/>
    </default>
    <default class="mass">
      <geom type="sphere" material="yellow"/>
    </default>
  </default>

  <custom>
{friction}
  </custom>

  <worldbody>
    <geom name="stand" type="box" pos="{vec([0, 0.08, height / 2])}" size="{vec([0.03, 0.015, height / 2])}"
          material="metal"/>
    <geom name="motor" type="cylinder" fromto="{vec([0, 0.065, height, 0, 0.015, height])}" size="0.04"
          material="dark"/>
    <camera name="fixed" pos="{vec([0, -fixed, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="track" pos="{vec([0, -track, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="link_1" pos="0 0 {num(height)}" childclass="link">
      <joint name="shoulder" damping="{num(p.b1)}" armature="{num(arm["shoulder"])}"/>
      <inertial pos="0 0 {num(-p.r1)}" mass="{num(p.m1)}" diaginertia="{_body_inertia(c1)}"/>
      <geom name="link_1" fromto="0 0 0 0 0 {num(-p.l1)}" size="{num(LINK_RADII[0])}" material="blue"/>
      <geom name="link_1_mass" class="mass" pos="0 0 {num(-p.r1)}" size="{num(MASS_RADII[0])}"/>
      <site name="elbow" pos="0 0 {num(-p.l1)}"/>

      <body name="link_2" pos="0 {num(-ELBOW_OFFSET)} {num(-p.l1)}">
        <joint name="elbow" damping="{num(p.b2)}" armature="{num(arm["elbow"])}"/>
        <inertial pos="0 0 {num(-p.r2)}" mass="{num(p.m2)}" diaginertia="{_body_inertia(c2)}"/>
        <geom name="elbow_motor" type="cylinder" fromto="0 0.03 0 0 -0.01 0" size="0.035" material="dark"/>
        <geom name="link_2" fromto="0 0 0 0 0 {num(-p.l2)}" size="{num(LINK_RADII[1])}" material="orange"/>
        <geom name="link_2_mass" class="mass" pos="0 0 {num(-p.r2)}" size="{num(MASS_RADII[1])}"/>
        <site name="tip" pos="0 0 {num(-p.l2)}"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="rotor_2" armature="{num(arm["rotor_2"])}">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="{num(-p.gr)}"/>
    </fixed>
    <fixed name="link2_deficit" armature="{num(arm["link2_deficit"])}">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="-1"/>
    </fixed>
  </tendon>

{tail(rig, f'<motor name="motor" joint="shoulder" gear="1" ctrlrange="{vec([-p.u_max, p.u_max])}"/>')}"""
