"""The double cart-pole's MuJoCo model, written from its parameters: encoders and MJCF.

Two uniform rods in series on a cart pushed by a horizontal force (a plain ``motor`` actuator,
gear 1: the input is the force in newtons). Every number in the MJCF comes from ``Params``.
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
    rail_defaults,
    rail_geoms,
    tail,
    vec,
)
from pendsim.rig import Rig
from pendsim.rigs.double_cartpole.params import Params

# Drawing sizes (m), not physics: the visual geoms carry no mass.
CART_HALF = (0.07, 0.04, 0.03)
POLE_RADII = (0.012, 0.009)
CLEARANCE = 0.15  # between the hanging upper pole's tip and the floor
CART_INERTIA = 1e-3  # kg·m²: the cart only slides, so its rotational inertia never acts


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor: m/count (cart), rad/count (hinges)."""
    step = 2 * math.pi / (p.encoder_ppr * p.quadrature)
    return {
        "slider_encoder": p.cart_encoder_resolution,
        "hinge_1_encoder": step,
        "hinge_2_encoder": step,
    }


def rod_inertia(mass: float, length: float) -> tuple[float, float, float]:
    """A uniform rod along z: ``m·L²/12`` about x and y through its centre; about its own axis
    the point-mass floor (MuJoCo refuses less)."""
    transverse = mass * length**2 / 12
    return transverse, transverse, POINT_MASS_INERTIA


def mjcf(rig: Rig, p: Params) -> str:
    """The double cart-pole's MJCF for ``p``, as text."""
    steps = encoder_resolutions(p)
    half = p.travel / 2
    reach = p.L1 + p.L2 + POLE_RADII[1]
    height = reach + CLEARANCE
    stop = half + CART_HALF[0]
    rail = stop + 0.01
    track = camera_distance(reach)
    fixed = camera_distance(reach, half_width=half + reach)
    actuator = actuator_element(name="force", joint="slider", limit=p.u_max, dcmotor=None, gain=1.0)
    return f"""<!--
  pendsim · double_cartpole — {rig.title}.
  Generated from pendsim.rigs.double_cartpole.Params by scripts/generate_models.py; do not
  edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [slider, hinge_1, hinge_2], qvel = [slider_dot, hinge_1_dot,
  hinge_2_dot].
    slider   cart position x in m; 0 at the rail centre, + to the right (+x). Travel ±{num(half)} m
             (pendsim's choice; the report gives no rail), end stops as the joint's range.
    hinge_1  lower pole θ1 in rad from the upward vertical, positive about +y (leaning to +x).
    hinge_2  φ = θ2 − θ1 in rad: the upper pole relative to the lower (what the middle
             encoder measures); θ2, the report's absolute angle, is θ1 + φ.
  Report state order (x, θ1, θ2, ẋ, θ̇1, θ̇2): pendsim.rigs.double_cartpole.RIG.to_report.

  Actuator `force`: a horizontal force u on the cart in N (gear 1), ctrlrange ±{num(p.u_max)} N
    (pendsim's choice, a bench belt drive; the report gives no limit). No friction anywhere.

  Sensors: slider_encoder ({num(steps["slider_encoder"])} m steps), hinge_1_encoder and
    hinge_2_encoder ({num(steps["hinge_1_encoder"])} rad per count, {p.encoder_ppr} lines ×{p.quadrature}),
    jointpos; the resolutions are the custom numerics, for the runner.

  Inertias: cart m0 = {num(p.m0)} kg; each pole a uniform rod, centre of mass at mid-length and
    m·L²/12 about it (m1 = {num(p.m1)} kg, L1 = {num(p.L1)} m; m2 = {num(p.m2)} kg, L2 = {num(p.L2)} m), with
    {num(POINT_MASS_INERTIA)} kg·m² about its own axis (MuJoCo's floor). Visual geoms are massless
    and contacts are off.
-->
{head(rig, steps, gravity=p.g)}
{rail_defaults(stop_size=(0.01, 0.03, 0.04), post_radius=0.012)}
    <default class="hub">
      <geom type="cylinder" fromto="0 -0.015 0 0 0.015 0" material="dark"/>
    </default>
  </default>

  <worldbody>
{rail_geoms(height=height, stop=stop, rail_size=(rail, 0.015, 0.01), post_offset=0.04)}
    <camera name="fixed" pos="{vec([0, -fixed, height])}" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="cart" pos="0 0 {num(height)}">
      <joint name="slider" type="slide" axis="1 0 0" range="{vec([-half, half])}" frictionloss="{num(p.fc_cart)}" solreffriction="{FRICTION_SOLREF["smooth"]}"/>
      <inertial pos="0 0 0" mass="{num(p.m0)}" diaginertia="{vec([CART_INERTIA] * 3)}"/>
      <geom name="cart" type="box" size="{vec(CART_HALF)}" material="blue"/>
      <camera name="track" mode="track" pos="{vec([0, -track, 0])}" xyaxes="1 0 0 0 0 1"
              fovy="45"/>

      <body name="pole_1" pos="0 -0.05 0">
        <joint name="hinge_1" type="hinge" axis="0 1 0" frictionloss="{num(p.fc1)}" solreffriction="{FRICTION_SOLREF["smooth"]}"/>
        <inertial pos="0 0 {num(p.L1 / 2)}" mass="{num(p.m1)}"
                  diaginertia="{vec(rod_inertia(p.m1, p.L1))}"/>
        <geom name="pole_1" type="capsule" fromto="0 0 0 0 0 {num(p.L1)}" size="{num(POLE_RADII[0])}"
              material="orange"/>
        <geom name="hub_1" class="hub" size="0.018"/>
        <site name="elbow" pos="0 0 {num(p.L1)}"/>

        <body name="pole_2" pos="0 -0.03 {num(p.L1)}">
          <joint name="hinge_2" type="hinge" axis="0 1 0" frictionloss="{num(p.fc2)}" solreffriction="{FRICTION_SOLREF["smooth"]}"/>
          <inertial pos="0 0 {num(p.L2 / 2)}" mass="{num(p.m2)}"
                    diaginertia="{vec(rod_inertia(p.m2, p.L2))}"/>
          <geom name="pole_2" type="capsule" fromto="0 0 0 0 0 {num(p.L2)}" size="{num(POLE_RADII[1])}"
                material="green"/>
          <geom name="hub_2" class="hub" size="0.015"/>
          <site name="tip" pos="0 0 {num(p.L2 + POLE_RADII[1])}"/>
        </body>
      </body>
    </body>
  </worldbody>

{tail(rig, actuator)}"""
