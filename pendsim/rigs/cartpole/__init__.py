"""``cartpole`` — the belt-driven cart-pole of the Arduino report.

A cart on a 0.32 m rail (±0.16 m, hard end stops) is pulled by a DC motor through a toothed
belt; an aluminium rod with a mass at its tip swings on the cart. The report reduces motor and
belt to a force on the cart, ``F = c_u·V − c_v·ẋ``, and models the pendulum as a point mass.

MuJoCo state ``[slider, hinge, slider_dot, hinge_dot]``: ``slider`` = x (m, + right),
``hinge`` = θ (rad, 0 upright, the mass at ``(x + l·sin θ, l·cos θ)``). Report state
``(x, ẋ, θ, θ̇)``. Input: motor voltage V (volts, ±12 V). Encoders: 600 pulses/rev on the pivot
and 1850 pulses over the travel on the carriage, both decoded ×4.

The rig's whole story is in this folder:

============  ==============================================================
params.py     ``Params``: the report's values, with units
model.py      drive law, encoder resolutions, the MJCF written from ``Params``
analytic.py   the Euler–Lagrange twin (sympy), independent of MuJoCo
designs.py    what each design is for and its recipe (the report's weights, poles and
              gains), the planned swing-up and its tracking
scenarios.py  the report's experiments, the studies' setup, the free response
plans/        the shipped swing-up plan
============  ==============================================================
"""

from __future__ import annotations

import math
from pathlib import Path

from pendsim.rig import Joint, ReportMap, Rig, RigParts
from pendsim.rigs.cartpole import model
from pendsim.rigs.cartpole.designs import DESIGNS, PLANS, TRACKING
from pendsim.rigs.cartpole.params import Params
from pendsim.rigs.cartpole.scenarios import FREE_RESPONSE, SCENARIOS, STUDY
from pendsim.tasks import task_pair

UP, DOWN = 0.0, math.pi  # θ from upright


def _analytic_model(rig: Rig, params: Params):
    from pendsim.rigs.cartpole.analytic import analytic_model  # sympy: when first asked

    return analytic_model(rig, params)


RIG = Rig(
    name="cartpole",
    title="belt-driven cart-pole (Arduino rig)",
    kind="cart",
    joints=(
        Joint(name="slider", kind="slide", sensor="slider_encoder"),
        Joint(name="hinge", kind="hinge", sensor="hinge_encoder"),
    ),
    actuated="slider",
    actuator="motor",
    input_unit="V",
    control_period=1e-3,  # s, the Arduino's 1 kHz loop
    angle_zero="upright",
    report_map=ReportMap(
        state_names=("x", "x_dot", "theta", "theta_dot"),
        absolute=((1.0, 0.0), (0.0, 1.0)),  # the hinge angle is already absolute
        order=(0, 2, 1, 3),
    ),
    equilibria={
        "up": {"slider": 0.0, "hinge": UP},
        "down": {"slider": 0.0, "hinge": DOWN},
    },
    default_equilibrium="up",
    tips=("tip",),
    Params=Params,
    tasks=(
        *task_pair(
            "balance",
            goal=(UP,),
            start=(UP,),
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep the pole upright from near upright, 10 s",
            policy="lqg",
        ),
        # the planned swing-up is caught in about 3 s, the energy pump needs 21–25 s on this
        # rail
        *task_pair(
            "swingup",
            goal=(UP,),
            start=(DOWN,),
            time_limit=30.0,
            tags=("benchmarking",),
            summary="swing the pole up from hanging and hold it, 30 s",
            policy="swingup",
        ),
    ),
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
