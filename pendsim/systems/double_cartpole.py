"""``double_cartpole`` — the double inverted pendulum on a cart (spec §2).

A cart pushed by a horizontal force carries two uniform rods in series, no friction anywhere.
The report gives no force limit, rail or encoders; pendsim's choices (±20 N, ±1 m of travel,
1024-line encoders ×4 on the hinges and a 0.1 mm linear scale) are parameters.

MuJoCo state ``[slider, hinge_1, hinge_2, slider_dot, hinge_1_dot, hinge_2_dot]``: ``slider`` = x
(m), ``hinge_1`` = θ1 (rad, from the upward vertical), ``hinge_2`` = φ = θ2 − θ1 (relative, what
the middle encoder measures). Report state ``(x, θ1, θ2, ẋ, θ̇1, θ̇2)`` with θ2 absolute.
Input: force u on the cart (N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import sympy as sp
import sympy.physics.mechanics as me

from pendsim.assets import model_path
from pendsim.systems._common import (
    POINT_MASS_INERTIA,
    ReportMap,
    set_encoder_resolutions,
    set_gravity,
)
from pendsim.systems._lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.systems._params import RigParams, param

NAME = "double_cartpole"
MODEL_FILE = "double_cartpole.xml"
JOINTS = ("slider", "hinge_1", "hinge_2")
ACTUATOR = "force"
INPUT_UNIT = "N"
SENSORS = ("slider_encoder", "hinge_1_encoder", "hinge_2_encoder")
CONTROL_PERIOD = 1e-3  # s; the report gives none, so the cart-pole's 1 kHz
EQUILIBRIA = {
    "up": {"slider": 0.0, "hinge_1": 0.0, "hinge_2": 0.0},
    "down": {"slider": 0.0, "hinge_1": math.pi, "hinge_2": 0.0},
}
DEFAULT_EQUILIBRIUM = "up"
REPORT_MAP = ReportMap(
    state_names=("x", "theta1", "theta2", "x_dot", "theta1_dot", "theta2_dot"),
    absolute=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)),  # θ2 = θ1 + φ
    order=(0, 1, 2, 3, 4, 5),
)
to_report = REPORT_MAP.to_report
from_report = REPORT_MAP.from_report


@dataclass(frozen=True)
class Params(RigParams):
    """The report's values (spec §2) and pendsim's choices where it gives none."""

    m0: float = param(1.0, "kg", "cart mass")
    m1: float = param(0.4, "kg", "lower pole, uniform rod")
    m2: float = param(0.2, "kg", "upper pole, uniform rod")
    L1: float = param(0.2, "m", "lower pole length")
    L2: float = param(0.4, "m", "upper pole length")
    g: float = param(9.8, "m/s²", "gravity", check="nonnegative")
    u_max: float = param(20.0, "N", "force limit (pendsim's choice: a bench belt drive)")
    travel: float = param(2.0, "m", "rail travel between the end stops (pendsim's choice)")
    encoder_ppr: int = param(1024, "pulses/rev", "hinge encoders (pendsim's choice)", check="count")
    quadrature: int = param(4, "counts/pulse", "hinge encoder decoding", check="count")
    cart_encoder_resolution: float = param(1e-4, "m", "linear scale step (pendsim's choice)")


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor: m/count (cart), rad/count (hinges)."""
    step = 2 * math.pi / (p.encoder_ppr * p.quadrature)
    return {
        "slider_encoder": p.cart_encoder_resolution,
        "hinge_1_encoder": step,
        "hinge_2_encoder": step,
    }


def _set_rod(body: mujoco.MjsBody, geom: mujoco.MjsGeom, mass: float, length: float) -> None:
    # Uniform rod along the body's +z: centre of mass at mid-length, m·L²/12 about x and y.
    body.mass = mass
    body.ipos = [0.0, 0.0, length / 2]
    transverse = mass * length**2 / 12
    body.inertia = [transverse, transverse, POINT_MASS_INERTIA]
    geom.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, length]


def build_spec(p: Params | None = None) -> mujoco.MjSpec:
    """The shipped MJCF with every parameter-derived value set from ``p`` (default: documented)."""
    p = Params() if p is None else p
    spec = mujoco.MjSpec.from_file(str(model_path(MODEL_FILE)))
    set_gravity(spec, p.g)
    spec.body("cart").mass = p.m0
    _set_rod(spec.body("pole_1"), spec.geom("pole_1"), p.m1, p.L1)
    pole_2 = spec.body("pole_2")
    pole_2.pos = [pole_2.pos[0], pole_2.pos[1], p.L1]
    _set_rod(pole_2, spec.geom("pole_2"), p.m2, p.L2)
    half = p.travel / 2
    spec.joint("slider").range = [-half, half]
    spec.actuator(ACTUATOR).ctrlrange = [-p.u_max, p.u_max]
    set_encoder_resolutions(spec, encoder_resolutions(p))
    return spec


def build_model(p: Params | None = None) -> mujoco.MjModel:
    """Compiled :func:`build_spec`."""
    return build_spec(p).compile()


@lru_cache(maxsize=1)
def _lagrangian() -> LagrangianModel:
    x, th1, th2 = me.dynamicsymbols("x theta1 theta2")
    m0, m1, m2, L1, L2, g, u = sp.symbols("m0 m1 m2 L1 L2 g u")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    cart = me.Point("cart")
    cart.set_pos(origin, x * frame.x)
    cart.set_vel(frame, cart.pos_from(origin).dt(frame))
    centres = {  # the report's centres of mass
        1: (x + L1 / 2 * sp.sin(th1)) * frame.x + L1 / 2 * sp.cos(th1) * frame.z,
        2: (x + L1 * sp.sin(th1) + L2 / 2 * sp.sin(th2)) * frame.x
        + (L1 * sp.cos(th1) + L2 / 2 * sp.cos(th2)) * frame.z,
    }
    bodies: list = [me.Particle("cart", cart, m0)]
    for i, angle, mass, length in ((1, th1, m1, L1), (2, th2, m2, L2)):
        rod_frame = frame.orientnew(f"rod{i}", "Axis", (angle, frame.y))
        centre = me.Point(f"c{i}")
        centre.set_pos(origin, centres[i])
        centre.set_vel(frame, centre.pos_from(origin).dt(frame))
        inertia = me.inertia(rod_frame, 0, mass * length**2 / 12, 0)
        rod = me.RigidBody(f"rod{i}", centre, rod_frame, mass, (inertia, centre))
        rod.potential_energy = mass * g * centre.pos_from(origin).dot(frame.z)
        bodies.append(rod)
    return derive(
        [x, th1, th2],
        me.Lagrangian(frame, *bodies),
        rayleigh=sp.Integer(0),
        input_forces=[u, sp.Integer(0), sp.Integer(0)],
        u=u,
        parameters=[m0, m1, m2, L1, L2, g],
    )


def analytic_model(p: Params | None = None) -> AnalyticModel:
    """The report's model, state ``(x, θ1, θ2, ẋ, θ̇1, θ̇2)``, input u (N), continuous time."""
    p = Params() if p is None else p
    return AnalyticModel.bind(_lagrangian(), p, REPORT_MAP, "u")
