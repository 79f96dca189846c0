"""The UNAM pendulum's MuJoCo model, written from its parameters: motor law, friction,
encoders, MJCF.

Link 1 hangs from the motor shaft at the shoulder, link 2 from link 1's tip on a bearing; both
are point masses at their centres of mass, as in the thesis. The motor law
``τ = (ka/R)·V − (ka·kb/R)·θ̇1`` is a native ``dcmotor`` (see :func:`dcmotor_constants`).
Every number in the MJCF comes from ``Params``.
"""

from __future__ import annotations

import math

from pendsim.mjcf import (
    FRICTION_SOLREF,
    POINT_MASS_INERTIA,
    actuator_element,
    camera_distance,
    head,
    num,
    tail,
    vec,
)
from pendsim.rig import Rig
from pendsim.rigs.unam_double_pendulum.params import Params

# Drawing sizes (m), not physics: the visual geoms carry no mass.
LINK_RADII = (0.008, 0.006)
MASS_RADII = (0.012, 0.01)
CLEARANCE = 0.2  # between link 2's lowest reach and the floor
ELBOW_OFFSET = 0.02  # link 2 swings this far in front of link 1 (towards the camera)


def motor_coefficients(p: Params) -> tuple[float, float]:
    """``(ka/R, ka·kb/R)``: the thesis's ``τ = (ka/R)·V − (ka·kb/R)·θ̇1`` (N·m/V, N·m·s/rad)."""
    return p.ka / p.R, p.ka * p.kb / p.R


def dcmotor_constants(p: Params) -> tuple[float, float]:
    """``(K, R')`` of the native ``dcmotor`` that reproduces the thesis's law exactly.

    ``dcmotor`` has one motor constant K and gives ``τ = (K/R')·(V − K·θ̇1)``. Matching
    ``K/R' = ka/R`` and ``K²/R' = ka·kb/R`` gives ``K = kb`` and ``R' = R·kb/ka``. With
    ``kb = 0`` there is no back-EMF and the actuator is a plain gain ``ka/R`` instead.
    """
    return p.kb, p.R * p.kb / p.ka


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor, rad/count."""
    step = 2 * math.pi / p.encoder_cpr
    return {"shoulder_encoder": step, "elbow_encoder": step}


def _actuator(p: Params) -> tuple[str, str]:
    # the element, and one line of the header saying how it carries the motor law
    dcmotor = dcmotor_constants(p) if p.kb > 0 else None
    gain = motor_coefficients(p)[0]
    element = actuator_element(
        name="motor", joint="shoulder", limit=p.u_max, dcmotor=dcmotor, gain=gain
    )
    if dcmotor is None:
        return element, f"a plain gain ka/R = {num(gain)} N·m/V (no back-EMF)."
    k, resistance = dcmotor
    law = (
        f"a native dcmotor with K = kb = {num(k)} and R' = R·kb/ka = {num(resistance)},\n"
        "    since dcmotor gives τ = (K/R')·(V − K·θ̇1) with one constant."
    )
    return element, law


def mjcf(rig: Rig, p: Params) -> str:
    """The UNAM pendulum's MJCF for ``p``, as text."""
    steps = encoder_resolutions(p)
    torque, damping = motor_coefficients(p)
    actuator, law = _actuator(p)
    absolute = p.damping_convention == "absolute"
    elbow_damping, tendon_damping = (0.0, p.b2) if absolute else (p.b2, 0.0)
    reach = p.l1 + p.l2T + LINK_RADII[1]
    height = reach + CLEARANCE
    track = camera_distance(reach)
    fixed = camera_distance(height)
    point = vec([POINT_MASS_INERTIA] * 3)
    return f"""<!--
  pendsim · unam_double_pendulum — {rig.title}.
  Generated from pendsim.rigs.unam_double_pendulum.Params by scripts/generate_models.py;
  do not edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [shoulder, elbow], qvel = [shoulder_dot, elbow_dot].
    shoulder  θ1 in rad, link 1 from the downward vertical, counter-clockwise positive as seen
              by the cameras (they look along +y, so the hinge axis is −y): link 1's centre of
              mass is at (lc1·sin θ1, −lc1·cos θ1).
    elbow     γ = θ2 − θ1 in rad, link 2 relative to link 1 (what the elbow encoder measures);
              link 2's centre of mass is at (l1·sin θ1 + l2·sin θ2, −l1·cos θ1 − l2·cos θ2).
  qpos = 0 is both links hanging straight down. Thesis state order (θ1, θ̇1, θ2, θ̇2), θ2
  absolute: pendsim.rigs.unam_double_pendulum.RIG.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±{num(p.u_max)} V (the power
    stage). The thesis's law τ = (ka/R)·V − (ka·kb/R)·θ̇1, with ka/R = {num(torque)} N·m/V and
    ka·kb/R = {num(damping)} N·m·s/rad, has ka ≠ kb; it is
    {law}

  Friction ({p.damping_convention} convention): b1 = {num(p.b1)} N·m·s/rad on the shoulder. Relative:
    b2 = {num(p.b2)} on the elbow (a bearing's). Absolute (the thesis's Rayleigh function
    ½·b1·θ̇1² + ½·b2·θ̇2²): b2 on the fixed tendon link2_absolute (shoulder + elbow = θ2)
    instead, the elbow's own damping zero.

  Sensors: shoulder_encoder and elbow_encoder (jointpos), {p.encoder_cpr} counts/rev
    ({num(steps["shoulder_encoder"])} rad) each: the custom numerics, for the runner.

  Inertias: both links are point masses at their centres of mass, as in the thesis
    (m1 = {num(p.m1)} kg at lc1 = {num(p.lc1)} m, m2 = {num(p.m2)} kg at l2 = {num(p.l2)} m past the
    elbow at l1 = {num(p.l1)} m), each carrying {num(POINT_MASS_INERTIA)} kg·m² because MuJoCo refuses
    a smaller principal inertia. Visual geoms are massless and contacts are off.
-->
{head(rig, steps, gravity=p.g)}
    <default class="link">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule"/>
    </default>
    <default class="point_mass">
      <geom type="sphere" material="yellow"/>
    </default>
  </default>

  <worldbody>
    <geom name="stand" type="box" pos="{vec([0, 0.06, height / 2])}" size="{vec([0.02, 0.01, height / 2])}"
          material="metal"/>
    <geom name="motor" type="cylinder" fromto="{vec([0, 0.045, height, 0, 0.01, height])}" size="0.025"
          material="dark"/>
    <camera name="fixed" pos="{vec([0, -fixed, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="track" pos="{vec([0, -track, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="link_1" pos="0 0 {num(height)}" childclass="link">
      <joint name="shoulder" damping="{num(p.b1)}" frictionloss="{num(p.fc1)}" solreffriction="{FRICTION_SOLREF["smooth"]}"/>
      <inertial pos="0 0 {num(-p.lc1)}" mass="{num(p.m1)}" diaginertia="{point}"/>
      <geom name="link_1" fromto="0 0 0 0 0 {num(-p.l1)}" size="{num(LINK_RADII[0])}" material="blue"/>
      <geom name="link_1_mass" class="point_mass" pos="0 0 {num(-p.lc1)}" size="{num(MASS_RADII[0])}"/>
      <site name="elbow" pos="0 0 {num(-p.l1)}"/>

      <body name="link_2" pos="0 {num(-ELBOW_OFFSET)} {num(-p.l1)}">
        <joint name="elbow" damping="{num(elbow_damping)}" frictionloss="{num(p.fc2)}" solreffriction="{FRICTION_SOLREF["smooth"]}"/>
        <inertial pos="0 0 {num(-p.l2)}" mass="{num(p.m2)}" diaginertia="{point}"/>
        <geom name="bearing" type="cylinder" fromto="0 0.012 0 0 -0.012 0" size="0.012" material="dark"/>
        <geom name="link_2" fromto="0 0 0 0 0 {num(-p.l2T)}" size="{num(LINK_RADII[1])}" material="orange"/>
        <geom name="link_2_mass" class="point_mass" pos="0 0 {num(-p.l2)}" size="{num(MASS_RADII[1])}"/>
        <site name="tip" pos="0 0 {num(-reach + p.l1)}"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="link2_absolute" damping="{num(tendon_damping)}">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="1"/>
    </fixed>
  </tendon>

{tail(rig, actuator)}"""
