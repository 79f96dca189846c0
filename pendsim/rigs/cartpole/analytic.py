"""The cart-pole's analytic twin: the report's Euler–Lagrange model, derived with
sympy.physics.mechanics, independent of MuJoCo."""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
import sympy.physics.mechanics as me

from pendsim.lagrange import AnalyticModel, LagrangianModel, derive
from pendsim.rig import Rig
from pendsim.rigs.cartpole.model import drive_law
from pendsim.rigs.cartpole.params import Params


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
    c_u, c_v = drive_law(M=M, m=m, r=r, J=J, Kp=Kp, Kb=Kb, R=R, B=B)
    return derive(
        [x, theta],
        lagrangian,
        rayleigh=sp.Integer(0),
        input_forces=[c_u * V - c_v * x.diff(), sp.Integer(0)],
        u=V,
        parameters=[M, m, l, g, Kp, Kb, R, r, J, B],
    )


def analytic_model(rig: Rig, p: Params) -> AnalyticModel:
    """The report's model, state ``(x, ẋ, θ, θ̇)``, input V, continuous time."""
    return AnalyticModel.bind(_lagrangian(), p, rig.report_map, "V", dry=(p.fc_cart, p.fc_pivot))
