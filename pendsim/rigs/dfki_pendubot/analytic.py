"""DFKI's pendubot's analytic twin: their equations of motion (two links with inertias about
their joints, the rotor through the gear, viscous and smooth dry friction, the shoulder
torque), derived with sympy.physics.mechanics, independent of MuJoCo."""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
import sympy.physics.mechanics as me

from pendsim.lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.rig import Rig
from pendsim.rigs.dfki_pendubot.model import ATAN_SLOPE
from pendsim.rigs.dfki_pendubot.params import Params


@lru_cache(maxsize=1)
def _lagrangian() -> LagrangianModel:
    q1, q2 = me.dynamicsymbols("q1 q2")
    m1, m2, l1, r1, r2, I1, I2, g, b1, b2, cf1, cf2, Ir, gr, tau = sp.symbols(
        "m1 m2 l1 r1 r2 I1 I2 g b1 b2 cf1 cf2 Ir gr tau"
    )
    w1, w2 = q1.diff(), q2.diff()
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    # link 2's centre of mass at l1·(sin q1, −cos q1) + r2·(sin(q1+q2), −cos(q1+q2))
    c2 = me.Point("c2")
    c2.set_pos(
        origin,
        (l1 * sp.sin(q1) + r2 * sp.sin(q1 + q2)) * frame.x
        - (l1 * sp.cos(q1) + r2 * sp.cos(q1 + q2)) * frame.z,
    )
    c2.set_vel(frame, c2.pos_from(origin).dt(frame))
    link2 = me.Particle("link2", c2, m2)
    link2.potential_energy = m2 * g * c2.pos_from(origin).dot(frame.z)
    # link 1 turns about the fixed shoulder (I1 about it); link 2 about its centre with
    # I2 − m2·r2²; rotor 1 at gr·q̇1, rotor 2 (on link 1) at q̇1 − gr·q̇2
    kinetic = (
        I1 * w1**2 / 2
        + (I2 - m2 * r2**2) * (w1 + w2) ** 2 / 2
        + Ir * (gr * w1) ** 2 / 2
        + Ir * (w1 - gr * w2) ** 2 / 2
    )
    potential = -m1 * g * r1 * sp.cos(q1)
    lagrangian = me.Lagrangian(frame, link2) + kinetic - potential
    return derive(
        [q1, q2],
        lagrangian,
        rayleigh=b1 * w1**2 / 2 + b2 * w2**2 / 2,
        input_forces=[
            tau - cf1 * sp.atan(ATAN_SLOPE * w1),
            -cf2 * sp.atan(ATAN_SLOPE * w2),
        ],
        u=tau,
        parameters=[m1, m2, l1, r1, r2, I1, I2, g, b1, b2, cf1, cf2, Ir, gr],
    )


def analytic_model(rig: Rig, p: Params) -> AnalyticModel:
    """DFKI's model, state ``(q1, q2, q̇1, q̇2)``, input the shoulder torque, continuous
    time."""
    return AnalyticModel.bind(_lagrangian(), p, rig.report_map, "tau")
