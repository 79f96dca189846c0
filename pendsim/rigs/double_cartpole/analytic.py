"""The double cart-pole's analytic twin: the report's Euler–Lagrange model (two uniform rods
on a cart, no friction), derived with sympy.physics.mechanics, independent of MuJoCo."""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
import sympy.physics.mechanics as me

from pendsim.lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.rig import Rig
from pendsim.rigs.double_cartpole.params import Params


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


def analytic_model(rig: Rig, p: Params) -> AnalyticModel:
    """The report's model, state ``(x, θ1, θ2, ẋ, θ̇1, θ̇2)``, input u (N), continuous time."""
    return AnalyticModel.bind(_lagrangian(), p, rig.report_map, "u", dry=(p.fc_cart, p.fc1, p.fc2))
