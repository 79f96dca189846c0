"""``cartpole`` — the belt-driven cart-pole of the Arduino report (spec §1).

A cart on a 0.32 m rail (±0.16 m, hard end stops) is pulled by a DC motor through a toothed
belt; an aluminium rod with a mass at its tip swings on the cart. The report reduces motor and
belt to a force on the cart, ``F = c_u·V − c_v·ẋ``, and models the pendulum as a point mass.

MuJoCo state ``[slider, hinge, slider_dot, hinge_dot]``: ``slider`` = x (m, + right),
``hinge`` = θ (rad, 0 upright, the mass at ``(x + l·sin θ, l·cos θ)``). Report state
``(x, ẋ, θ, θ̇)``. Input: motor voltage V (volts, ±12 V). Encoders: 600 pulses/rev on the pivot
and 1850 pulses over the travel on the carriage, both decoded ×4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import sympy as sp
import sympy.physics.mechanics as me

from pendsim.assets import model_path
from pendsim.systems._common import ReportMap, set_encoder_resolutions, set_gravity, set_point_mass
from pendsim.systems._lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.systems._params import RigParams, param

NAME = "cartpole"
MODEL_FILE = "cartpole.xml"
JOINTS = ("slider", "hinge")
ACTUATOR = "motor"
INPUT_UNIT = "V"
SENSORS = ("slider_encoder", "hinge_encoder")
CONTROL_PERIOD = 1e-3  # s, the Arduino's 1 kHz loop
EQUILIBRIA = {
    "up": {"slider": 0.0, "hinge": 0.0},
    "down": {"slider": 0.0, "hinge": math.pi},
}
DEFAULT_EQUILIBRIUM = "up"
REPORT_MAP = ReportMap(
    state_names=("x", "x_dot", "theta", "theta_dot"),
    absolute=((1.0, 0.0), (0.0, 1.0)),  # the hinge angle is already absolute
    order=(0, 2, 1, 3),
)
to_report = REPORT_MAP.to_report
from_report = REPORT_MAP.from_report


@dataclass(frozen=True)
class Params(RigParams):
    """The cart-pole's documented values (spec §1)."""

    M: float = param(0.1, "kg", "cart mass")
    m: float = param(0.5, "kg", "pendulum point mass at the tip")
    l: float = param(0.4, "m", "pivot to point mass")
    g: float = param(9.81, "m/s²", "gravity", check="nonnegative")
    Kp: float = param(0.0494, "N·m/A", "motor torque constant")
    Kb: float = param(0.0308, "V·s/rad", "motor back-EMF constant", check="nonnegative")
    R: float = param(6.84, "Ω", "armature resistance")
    L: float = param(0.0105, "H", "armature inductance (neglected in the model)")
    r: float = param(0.005, "m", "belt pulley radius")
    J: float = param(1.5e-5, "kg·m²", "inertia seen by the motor, the report's (M+m)·r²")
    B: float = param(
        3e-4, "N·m·s/rad", "viscous friction fitted by the report", check="nonnegative"
    )
    V_max: float = param(12.0, "V", "supply voltage, the input saturation")
    travel: float = param(0.32, "m", "rail travel between the end stops")
    pivot_encoder_ppr: int = param(600, "pulses/rev", "pivot encoder", check="count")
    cart_encoder_pulses: int = param(
        1850, "pulses", "linear encoder over the travel", check="count"
    )
    quadrature: int = param(4, "counts/pulse", "decoding, both channels and edges", check="count")


def drive_constants(p: Params) -> tuple[float, float]:
    """``(c_u, c_v)`` of the report's drive law ``F = c_u·V − c_v·ẋ`` (N/V, N·s/m).

    ``c_u = Kp·(M+m)·r / (J + r²)`` and ``c_v = (R·B + Kp·Kb)·(M+m) / (J + r²)``, exactly as the
    report writes them. They are not dimensionally clean (J is added to r²) but every gain in the
    report, and the fitted B, rest on them, so they are kept.
    """
    return _drive_law(M=p.M, m=p.m, r=p.r, J=p.J, Kp=p.Kp, Kb=p.Kb, R=p.R, B=p.B)


def _drive_law(*, M, m, r, J, Kp, Kb, R, B):  # numbers or sympy symbols
    # The one place the law is written; the analytic model calls it on symbols.
    denominator = J + r**2
    return Kp * (M + m) * r / denominator, (R * B + Kp * Kb) * (M + m) / denominator


def dcmotor_constants(p: Params) -> tuple[float, float]:
    """``(K, R')`` of the native ``dcmotor`` that reproduces the drive law exactly.

    ``dcmotor`` gives ``F = (K/R')·(V − K·ẋ)``; matching ``c_u = K/R'`` and ``c_v = K²/R'``
    gives ``K = c_v/c_u`` and ``R' = c_v/c_u²``. With no friction and no back-EMF (``c_v = 0``)
    there is no such motor and the actuator becomes a plain gain (see :func:`build_spec`).
    """
    c_u, c_v = drive_constants(p)
    return c_v / c_u, c_v / c_u**2


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor: m/count (cart), rad/count (pivot)."""
    return {
        "slider_encoder": p.travel / (p.cart_encoder_pulses * p.quadrature),
        "hinge_encoder": 2 * math.pi / (p.pivot_encoder_ppr * p.quadrature),
    }


def build_spec(p: Params | None = None) -> mujoco.MjSpec:
    """The shipped MJCF with every parameter-derived value set from ``p`` (default: documented)."""
    p = Params() if p is None else p
    spec = mujoco.MjSpec.from_file(str(model_path(MODEL_FILE)))
    set_gravity(spec, p.g)
    spec.body("cart").mass = p.M
    set_point_mass(spec.body("pole"), p.m, [0.0, 0.0, p.l])
    spec.geom("pole").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, p.l]
    spec.geom("bob").pos = [0.0, 0.0, p.l]
    half = p.travel / 2
    spec.joint("slider").range = [-half, half]
    motor = spec.actuator(ACTUATOR)
    c_u, c_v = drive_constants(p)
    if c_v > 0:
        k, resistance = dcmotor_constants(p)
        motor.set_to_dcmotor(motorconst=[k, k], resistance=resistance)
    else:  # an ideal force source: F = c_u·V
        motor.set_to_motor()
        motor.gear = [c_u, 0, 0, 0, 0, 0]
    motor.ctrlrange = [-p.V_max, p.V_max]
    set_encoder_resolutions(spec, encoder_resolutions(p))
    return spec


def build_model(p: Params | None = None) -> mujoco.MjModel:
    """Compiled :func:`build_spec`."""
    return build_spec(p).compile()


@lru_cache(maxsize=1)
def _lagrangian() -> LagrangianModel:
    x, theta = me.dynamicsymbols("x theta")
    M, m, l, g, V = sp.symbols("M m l g V")
    Kp, Kb, R, r, J, B = sp.symbols("Kp Kb R r J B")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    cart = me.Point("cart")
    cart.set_pos(origin, x * frame.x)
    cart.set_vel(frame, cart.pos_from(origin).dt(frame))
    bob = me.Point("bob")  # the report's (x + l·sin θ, l·cos θ)
    bob.set_pos(origin, (x + l * sp.sin(theta)) * frame.x + l * sp.cos(theta) * frame.z)
    bob.set_vel(frame, bob.pos_from(origin).dt(frame))
    cart_p = me.Particle("cart", cart, M)
    bob_p = me.Particle("bob", bob, m)
    bob_p.potential_energy = m * g * l * sp.cos(theta)
    lagrangian = me.Lagrangian(frame, cart_p, bob_p)
    c_u, c_v = _drive_law(M=M, m=m, r=r, J=J, Kp=Kp, Kb=Kb, R=R, B=B)
    return derive(
        [x, theta],
        lagrangian,
        rayleigh=sp.Integer(0),
        input_forces=[c_u * V - c_v * x.diff(), sp.Integer(0)],
        u=V,
        parameters=[M, m, l, g, Kp, Kb, R, r, J, B],
    )


def analytic_model(p: Params | None = None) -> AnalyticModel:
    """The report's model, state ``(x, ẋ, θ, θ̇)``, input V, continuous time."""
    p = Params() if p is None else p
    return AnalyticModel.bind(_lagrangian(), p, REPORT_MAP, "V")
