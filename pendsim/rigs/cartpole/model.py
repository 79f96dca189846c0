"""The cart-pole's MuJoCo model, written from its parameters: drive law, encoders, MJCF.

The report reduces motor and belt to a force on the cart, ``F = c_u·V − c_v·ẋ``; a native
``dcmotor`` on the slider reproduces it exactly (see :func:`dcmotor_constants`). The
pendulum is a point mass at the rod's tip. Every number in the MJCF comes from ``Params``.
"""

from __future__ import annotations

import math

from controllers.swingup import CartPendulumPlant
from pendsim.mjcf import (
    FRICTION_SOLREF,
    POINT_MASS_INERTIA,
    actuator_element,
    camera_distance,
    head,
    num,
    rail_defaults,
    rail_geoms,
    tail,
    vec,
)
from pendsim.rig import Rig
from pendsim.rigs.cartpole.params import Params

# Drawing sizes (m), not physics: the visual geoms carry no mass.
BOB_RADIUS = 0.02
CART_HALF = (0.03, 0.02, 0.015)
STOP_HALF_WIDTH = 0.006
POLE_OFFSET = 0.03  # the pole swings this far in front of the cart (towards the camera)
CLEARANCE = 0.15  # between the hanging bob and the floor


def drive_constants(p: Params) -> tuple[float, float]:
    """``(c_u, c_v)`` of the report's drive law ``F = c_u·V − c_v·ẋ`` (N/V, N·s/m).

    ``c_u = Kp·(M+m)·r / (J + r²)`` and ``c_v = (R·B + Kp·Kb)·(M+m) / (J + r²)``, exactly as the
    report writes them. They are not dimensionally clean (J is added to r²) but every gain in the
    report, and the fitted B, rest on them, so they are kept.
    """
    return drive_law(M=p.M, m=p.m, r=p.r, J=p.J, Kp=p.Kp, Kb=p.Kb, R=p.R, B=p.B)


def drive_law(*, M, m, r, J, Kp, Kb, R, B):  # numbers or sympy symbols
    """``(c_u, c_v)`` from the constants: the one place the law is written (the analytic twin
    calls it on symbols)."""
    denominator = J + r**2
    return Kp * (M + m) * r / denominator, (R * B + Kp * Kb) * (M + m) / denominator


def pump_plant(p: Params) -> CartPendulumPlant:
    """What the energy swing-up knows of the rig: the point-mass cart-pole and its drive."""
    c_u, c_v = drive_constants(p)
    return CartPendulumPlant(M=p.M, m=p.m, l=p.l, g=p.g, c_u=c_u, c_v=c_v)


def dcmotor_constants(p: Params) -> tuple[float, float]:
    """``(K, R')`` of the native ``dcmotor`` that reproduces the drive law exactly.

    ``dcmotor`` gives ``F = (K/R')·(V − K·ẋ)``; matching ``c_u = K/R'`` and ``c_v = K²/R'``
    gives ``K = c_v/c_u`` and ``R' = c_v/c_u²``. With no friction and no back-EMF (``c_v = 0``)
    there is no such motor and the actuator is a plain gain ``c_u`` instead.
    """
    c_u, c_v = drive_constants(p)
    return c_v / c_u, c_v / c_u**2


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor: m/count (cart), rad/count (pivot)."""
    return {
        "slider_encoder": p.travel / (p.cart_encoder_pulses * p.quadrature),
        "hinge_encoder": 2 * math.pi / (p.pivot_encoder_ppr * p.quadrature),
    }


def _actuator(p: Params) -> tuple[str, str]:
    # the element, and one line of the header saying how it carries the drive law
    c_u, c_v = drive_constants(p)
    dcmotor = dcmotor_constants(p) if c_v > 0 else None
    element = actuator_element(
        name="motor", joint="slider", limit=p.u_max, dcmotor=dcmotor, gain=c_u
    )
    if dcmotor is None:
        return element, f"a plain gain c_u = {num(c_u)} N/V (no friction, no back-EMF)."
    k, resistance = dcmotor
    law = (
        f"a native dcmotor with K = c_v/c_u = {num(k)} and R' = c_v/c_u² = "
        f"{num(resistance)},\n    since dcmotor gives F = (K/R')·(V − K·ẋ)."
    )
    return element, law


def mjcf(rig: Rig, p: Params) -> str:
    """The cart-pole's MJCF for ``p``, as text."""
    c_u, c_v = drive_constants(p)
    steps = encoder_resolutions(p)
    actuator, law = _actuator(p)
    half = p.travel / 2
    reach = p.l + BOB_RADIUS
    height = reach + CLEARANCE
    stop = half + CART_HALF[0] + STOP_HALF_WIDTH
    rail = stop + 0.01
    track = camera_distance(reach)
    fixed = camera_distance(reach, half_width=half + reach)
    return f"""<!--
  pendsim · cartpole — {rig.title}.
  Generated from pendsim.rigs.cartpole.Params by scripts/generate_models.py; do not edit.
  Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [slider, hinge], qvel = [slider_dot, hinge_dot].
    slider  cart position x in m; 0 at the rail centre, + to the right (+x).
            Travel ±{num(half)} m, hard end stops modelled as the joint's limited range.
    hinge   pendulum angle θ in rad; 0 = upright; positive rotation about +y, so the
            point mass sits at (x + l·sin θ, l·cos θ), as the report writes it
            (the cameras look along +y: positive θ leans the pole to +x).
  Report state order (x, ẋ, θ, θ̇): pendsim.rigs.cartpole.RIG.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±{num(p.u_max)} V (the supply).
    The report's drive law F = c_u·V − c_v·ẋ, with c_u = {num(c_u)} N/V and
    c_v = {num(c_v)} N·s/m from pendsim.rigs.cartpole.model.drive_constants, is
    {law}

  Sensors: slider_encoder and hinge_encoder (jointpos). MuJoCo does not quantise; the
    encoder resolutions ({num(steps["slider_encoder"])} m and {num(steps["hinge_encoder"])} rad
    per count, ×{p.quadrature} decoding included) are the custom numerics, for the runner.

  Inertias: cart M = {num(p.M)} kg; the pendulum is a point mass m = {num(p.m)} kg at
    l = {num(p.l)} m (rod mass neglected), carrying {num(POINT_MASS_INERTIA)} kg·m² because MuJoCo
    refuses a smaller principal inertia. Visual geoms are massless and contacts are off.
-->
{head(rig, steps, gravity=p.g)}
{rail_defaults(stop_size=(STOP_HALF_WIDTH, 0.02, 0.025), post_radius=0.008)}
  </default>

  <worldbody>
{rail_geoms(height=height, stop=stop, rail_size=(rail, 0.012, 0.008), post_offset=0.03)}
    <camera name="fixed" pos="{vec([0, -fixed, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="cart" pos="0 0 {num(height)}">
      <joint name="slider" type="slide" axis="1 0 0" range="{vec([-half, half])}" frictionloss="{num(p.fc_cart)}" solreffriction="{FRICTION_SOLREF["belt"]}"/>
      <inertial pos="0 0 0" mass="{num(p.M)}" diaginertia="1e-05 1e-05 1e-05"/>
      <geom name="cart" type="box" size="{vec(CART_HALF)}" material="blue"/>
      <camera name="track" mode="track" pos="{vec([0, -track, 0])}" xyaxes="1 0 0 0 0 1"
              fovy="45"/>

      <body name="pole" pos="0 {num(-POLE_OFFSET)} 0">
        <joint name="hinge" type="hinge" axis="0 1 0" frictionloss="{num(p.fc_pivot)}" solreffriction="{FRICTION_SOLREF["belt"]}"/>
        <inertial pos="0 0 {num(p.l)}" mass="{num(p.m)}" diaginertia="{vec([POINT_MASS_INERTIA] * 3)}"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 {num(p.l)}" size="0.005" material="orange"/>
        <geom name="bob" type="sphere" pos="0 0 {num(p.l)}" size="{num(BOB_RADIUS)}" material="yellow"/>
        <site name="tip" pos="0 0 {num(reach)}"/>
      </body>
    </body>
  </worldbody>

{tail(rig, actuator)}"""
