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
designs.py    the report's controllers, designed on the MuJoCo linearisation, and the
              planned swing-up (PLANS, TRACKING)
scenarios.py  the report's experiments and the planned swing-up
plans/        the shipped swing-up plan
task.py       the dm_control domain (tasks, observations, rewards)
============  ==============================================================
"""

from __future__ import annotations

import math

from pendsim.systems._rig import Joint, ReportMap, Rig, lazy_exports, task_pair
from pendsim.systems.cartpole.params import Params

UP, DOWN = 0.0, math.pi  # θ from upright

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
    tasks=(
        *task_pair(
            "balance",
            goal=(UP,),
            start=(UP,),
            time_limit=10.0,
            tags=("benchmarking",),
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
            policy="swingup",
        ),
    ),
    demo="swingup",
)
NAME = RIG.name
to_report = RIG.report_map.to_report
from_report = RIG.report_map.from_report

__getattr__ = lazy_exports(__name__, {"drive_constants": "model", "dcmotor_constants": "model"})

__all__ = [
    "NAME",
    "RIG",
    "Params",
    "analytic_model",
    "build_model",
    "build_spec",
    "dcmotor_constants",
    "drive_constants",
    "encoder_resolutions",
    "from_report",
    "mjcf",
    "to_report",
]
