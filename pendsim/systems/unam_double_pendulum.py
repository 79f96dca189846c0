"""``unam_double_pendulum`` — UNAM's arm-driven double pendulum (spec §3).

Link 1 hangs from a DC motor's shaft at the shoulder (no gearbox); link 2 hangs from link 1's
tip on a ball bearing, unactuated. Both are point masses at their centres of mass. Viscous
friction b1, b2; 1200-count encoders on both joints; a PC samples every 5 ms and drives the motor
through a ±24 V stage with ``τ = (ka/R)·V − (ka·kb/R)·θ̇1``.

MuJoCo state ``[shoulder, elbow, shoulder_dot, elbow_dot]``: ``shoulder`` = θ1 (rad, 0 hanging,
counter-clockwise positive), ``elbow`` = γ = θ2 − θ1 (relative). Thesis state
``(θ1, θ̇1, θ2, θ̇2)`` with θ2 absolute. Input: motor voltage V (volts).

Damping convention (``Params.damping_convention``): ``"relative"`` (default) puts b2 on the
elbow's relative velocity, as a bearing does and as MuJoCo joint damping does; ``"absolute"`` is
the thesis's Rayleigh function ½·b1·θ̇1² + ½·b2·θ̇2², carried in MuJoCo by the fixed tendon
``link2_absolute`` (shoulder + elbow = θ2) with the elbow's own damping zero.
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
    ReportMap,
    set_damping,
    set_encoder_resolutions,
    set_gravity,
    set_point_mass,
)
from pendsim.systems._lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.systems._params import RigParams, param

NAME = "unam_double_pendulum"
MODEL_FILE = "unam_double_pendulum.xml"
JOINTS = ("shoulder", "elbow")
ACTUATOR = "motor"
INPUT_UNIT = "V"
SENSORS = ("shoulder_encoder", "elbow_encoder")
CONTROL_PERIOD = 5e-3  # s, the DAQ card's sampling period
DAMPING_CONVENTIONS = ("relative", "absolute")
EQUILIBRIA = {  # MuJoCo joint coordinates: elbow = θ2 − θ1
    "down_down": {"shoulder": 0.0, "elbow": 0.0},
    "up_up": {"shoulder": math.pi, "elbow": 0.0},
    "down_up": {"shoulder": 0.0, "elbow": math.pi},
    "up_down": {"shoulder": math.pi, "elbow": -math.pi},
}
DEFAULT_EQUILIBRIUM = "up_up"  # the thesis's operating point
REPORT_MAP = ReportMap(
    state_names=("theta1", "theta1_dot", "theta2", "theta2_dot"),
    absolute=((1.0, 0.0), (1.0, 1.0)),  # θ2 = shoulder + elbow
    order=(0, 2, 1, 3),
)
to_report = REPORT_MAP.to_report
from_report = REPORT_MAP.from_report


@dataclass(frozen=True)
class Params(RigParams):
    """The thesis's documented values (spec §3)."""

    m1: float = param(0.065, "kg", "link 1 mass")
    l1: float = param(0.15, "m", "shoulder to elbow")
    lc1: float = param(0.113, "m", "shoulder to link-1 centre of mass")
    m2: float = param(0.025, "kg", "link 2 mass")
    l2: float = param(0.173, "m", "elbow to link-2 centre of mass")
    l2T: float = param(0.235, "m", "overall length of link 2 (drawing only)")
    b1: float = param(0.002, "N·m·s/rad", "viscous friction, link 1", check="nonnegative")
    b2: float = param(0.0002, "N·m·s/rad", "viscous friction, link 2", check="nonnegative")
    g: float = param(9.78, "m/s²", "gravity", check="nonnegative")
    ka: float = param(0.07467, "N·m/A", "motor torque constant")
    kb: float = param(0.0567, "V·s/rad", "motor back-EMF constant", check="nonnegative")
    R: float = param(15.917, "Ω", "motor resistance")
    V_max: float = param(24.0, "V", "rated voltage and power-stage limit")
    I_stall: float = param(1.5, "A", "locked-rotor current at rated voltage (not in the model)")
    encoder_cpr: int = param(1200, "counts/rev", "both encoders (0.3°)", check="count")
    damping_convention: str = param(
        "relative",
        "",
        "where b2 acts: relative (joint) or absolute (thesis)",
        check=DAMPING_CONVENTIONS,
    )


def motor_coefficients(p: Params) -> tuple[float, float]:
    """``(ka/R, ka·kb/R)``: the thesis's ``τ = (ka/R)·V − (ka·kb/R)·θ̇1`` (N·m/V, N·m·s/rad)."""
    return p.ka / p.R, p.ka * p.kb / p.R


def dcmotor_constants(p: Params) -> tuple[float, float]:
    """``(K, R')`` of the native ``dcmotor`` that reproduces the thesis's law exactly.

    ``dcmotor`` has one motor constant K and gives ``τ = (K/R')·(V − K·θ̇1)``. Matching
    ``K/R' = ka/R`` and ``K²/R' = ka·kb/R`` gives ``K = kb`` and ``R' = R·kb/ka``. With
    ``kb = 0`` there is no back-EMF and the actuator becomes a plain gain (see :func:`build_spec`).
    """
    return p.kb, p.R * p.kb / p.ka


def encoder_resolutions(p: Params) -> dict[str, float]:
    """Quantisation step of each encoder sensor, rad/count."""
    step = 2 * math.pi / p.encoder_cpr
    return {"shoulder_encoder": step, "elbow_encoder": step}


def build_spec(p: Params | None = None) -> mujoco.MjSpec:
    """The shipped MJCF with every parameter-derived value set from ``p`` (default: documented)."""
    p = Params() if p is None else p
    spec = mujoco.MjSpec.from_file(str(model_path(MODEL_FILE)))
    set_gravity(spec, p.g)
    set_point_mass(spec.body("link_1"), p.m1, [0.0, 0.0, -p.lc1])
    spec.geom("link_1").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -p.l1]
    spec.geom("link_1_mass").pos = [0.0, 0.0, -p.lc1]
    link_2 = spec.body("link_2")
    link_2.pos = [link_2.pos[0], link_2.pos[1], -p.l1]
    set_point_mass(link_2, p.m2, [0.0, 0.0, -p.l2])
    spec.geom("link_2").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -p.l2T]
    spec.geom("link_2_mass").pos = [0.0, 0.0, -p.l2]
    set_damping(spec.joint("shoulder"), p.b1)
    absolute = p.damping_convention == "absolute"
    set_damping(spec.joint("elbow"), 0.0 if absolute else p.b2)
    set_damping(spec.tendon("link2_absolute"), p.b2 if absolute else 0.0)
    motor = spec.actuator(ACTUATOR)
    if p.kb > 0:
        k, resistance = dcmotor_constants(p)
        motor.set_to_dcmotor(motorconst=[k, k], resistance=resistance)
    else:  # no back-EMF: τ = (ka/R)·V
        motor.set_to_motor()
        motor.gear = [motor_coefficients(p)[0], 0, 0, 0, 0, 0]
    motor.ctrlrange = [-p.V_max, p.V_max]
    set_encoder_resolutions(spec, encoder_resolutions(p))
    return spec


def build_model(p: Params | None = None) -> mujoco.MjModel:
    """Compiled :func:`build_spec`."""
    return build_spec(p).compile()


@lru_cache(maxsize=len(DAMPING_CONVENTIONS))
def _lagrangian(damping_convention: str) -> LagrangianModel:
    th1, th2 = me.dynamicsymbols("theta1 theta2")
    m1, l1, lc1, m2, l2, g, b1, b2, ka, kb, R, V = sp.symbols("m1 l1 lc1 m2 l2 g b1 b2 ka kb R V")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    c1 = me.Point("c1")  # (lc1·sin θ1, −lc1·cos θ1)
    c1.set_pos(origin, lc1 * sp.sin(th1) * frame.x - lc1 * sp.cos(th1) * frame.z)
    c2 = me.Point("c2")  # (l1·sin θ1 + l2·sin θ2, −l1·cos θ1 − l2·cos θ2)
    c2.set_pos(
        origin,
        (l1 * sp.sin(th1) + l2 * sp.sin(th2)) * frame.x
        - (l1 * sp.cos(th1) + l2 * sp.cos(th2)) * frame.z,
    )
    particles = []
    for point, mass, name in ((c1, m1, "link1"), (c2, m2, "link2")):
        point.set_vel(frame, point.pos_from(origin).dt(frame))
        particle = me.Particle(name, point, mass)
        particle.potential_energy = mass * g * point.pos_from(origin).dot(frame.z)
        particles.append(particle)
    w1, w2 = th1.diff(), th2.diff()
    link2_rate = w2 if damping_convention == "absolute" else w2 - w1
    return derive(
        [th1, th2],
        me.Lagrangian(frame, *particles),
        rayleigh=b1 * w1**2 / 2 + b2 * link2_rate**2 / 2,
        input_forces=[(ka / R) * V - (ka * kb / R) * w1, sp.Integer(0)],
        u=V,
        parameters=[m1, l1, lc1, m2, l2, g, b1, b2, ka, kb, R],
    )


def analytic_model(p: Params | None = None) -> AnalyticModel:
    """The thesis's model, state ``(θ1, θ̇1, θ2, θ̇2)``, input V, continuous time, with ``p``'s
    damping convention."""
    p = Params() if p is None else p
    return AnalyticModel.bind(_lagrangian(p.damping_convention), p, REPORT_MAP, "V")
