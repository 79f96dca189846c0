"""``double_cartpole`` — the double inverted pendulum on a cart.

A cart pushed by a horizontal force carries two uniform rods in series, no friction anywhere.
The report gives no force limit, rail or encoders; pendsim's choices (±20 N, ±1 m of travel,
1024-line encoders ×4 on the hinges and a 0.1 mm linear scale) are parameters.

MuJoCo state ``[slider, hinge_1, hinge_2, slider_dot, hinge_1_dot, hinge_2_dot]``: ``slider`` = x
(m), ``hinge_1`` = θ1 (rad, from the upward vertical), ``hinge_2`` = φ = θ2 − θ1 (relative, what
the middle encoder measures). Report state ``(x, θ1, θ2, ẋ, θ̇1, θ̇2)`` with θ2 absolute.
Input: force u on the cart (N).

The rig's whole story is in this folder:

============  ==============================================================
params.py     ``Params``: the report's values and pendsim's choices, with units
model.py      encoder resolutions, the MJCF written from ``Params``
analytic.py   the Euler–Lagrange twin (sympy), independent of MuJoCo
designs.py    LQR and an observer on the three encoders, and the planned swing-up
scenarios.py  the report's experiments, the swing-up, the studies, the free response
plans/        the shipped swing-up plan
============  ==============================================================
"""

from __future__ import annotations

import math
from pathlib import Path

from pendsim.rig import Joint, ReportMap, Rig, RigParts
from pendsim.rigs.double_cartpole import model
from pendsim.rigs.double_cartpole.designs import DESIGNS, PLANS, TRACKING
from pendsim.rigs.double_cartpole.params import Params
from pendsim.rigs.double_cartpole.scenarios import FREE_RESPONSE, SCENARIOS, STUDY
from pendsim.tasks import task_pair

UP, DOWN = 0.0, math.pi  # absolute angles from upright


def _analytic_model(rig: Rig, params: Params):
    from pendsim.rigs.double_cartpole.analytic import analytic_model  # sympy: when first asked

    return analytic_model(rig, params)


RIG = Rig(
    name="double_cartpole",
    title="double inverted pendulum on a cart",
    kind="cart",
    joints=(
        Joint(name="slider", kind="slide", sensor="slider_encoder"),
        Joint(name="hinge_1", kind="hinge", sensor="hinge_1_encoder"),
        Joint(name="hinge_2", kind="hinge", sensor="hinge_2_encoder"),
    ),
    actuated="slider",
    actuator="force",
    input_unit="N",
    control_period=1e-3,  # s; the report gives none, so the cart-pole's 1 kHz
    angle_zero="upright",
    report_map=ReportMap(
        state_names=("x", "theta1", "theta2", "x_dot", "theta1_dot", "theta2_dot"),
        absolute=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)),  # θ2 = θ1 + φ
        order=(0, 1, 2, 3, 4, 5),
    ),
    equilibria={
        "up": {"slider": 0.0, "hinge_1": UP, "hinge_2": 0.0},
        "down": {"slider": 0.0, "hinge_1": DOWN, "hinge_2": 0.0},
    },
    default_equilibrium="up",
    tips=("elbow", "tip"),
    tasks=(
        *task_pair(
            "balance",
            goal=(UP, UP),
            start=(UP, UP),
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep both poles upright from near upright, 10 s",
            policy="lqr",
        ),
        *task_pair(
            "swingup",
            goal=(UP, UP),
            start=(DOWN, DOWN),
            time_limit=20.0,
            tags=("hard",),
            summary="swing both poles up from hanging and hold them, 20 s",
            policy="swingup",
        ),
    ),
    Params=Params,
    designs=DESIGNS,
    scenarios=SCENARIOS,
    study=STUDY,
    plans=PLANS,
    tracking=TRACKING,
    free_response=FREE_RESPONSE,
    demo="swingup",
    folder=Path(__file__).parent,
    parts=RigParts(
        mjcf=model.mjcf,
        encoder_resolutions=model.encoder_resolutions,
        analytic_model=_analytic_model,
    ),
)

__all__ = ["RIG", "Params"]
