"""The UNAM pendulum's analytic twin: the thesis's Euler–Lagrange model (two point masses, the
motor law, viscous friction in either damping convention), derived with sympy.physics.mechanics,
independent of MuJoCo."""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
import sympy.physics.mechanics as me

from pendsim.lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.rig import Rig
from pendsim.rigs.unam_double_pendulum.params import DAMPING_CONVENTIONS, Params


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


def analytic_model(rig: Rig, p: Params) -> AnalyticModel:
    """The thesis's model, state ``(θ1, θ̇1, θ2, θ̇2)``, input V, continuous time, with ``p``'s
    damping convention."""
    return AnalyticModel.bind(
        _lagrangian(p.damping_convention), p, rig.report_map, "V", dry=(p.fc1, p.fc2)
    )
