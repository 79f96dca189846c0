"""``unam_double_pendulum`` — UNAM's arm-driven double pendulum.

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

The rig's whole story is in this folder:

============  ==============================================================
params.py     ``Params``: the thesis's values, with units
model.py      motor law, encoder resolutions, the MJCF written from ``Params``
analytic.py   the Euler–Lagrange twin (sympy), independent of MuJoCo
designs.py    the thesis's pole placement and observer, continuous and at 5 ms; LQR
              about down-up and up-down; the three planned swing-ups
scenarios.py  the thesis's experiments, the two balances and the swing-ups, the
              studies' setup, the free response
plans/        the shipped swing-up plans
recordings/   a sample recording for pendsim identify (synthetic)
============  ==============================================================
"""

from __future__ import annotations

import math
from pathlib import Path

from pendsim.rig import Joint, ReportMap, Rig, RigParts
from pendsim.rigs.unam_double_pendulum import model
from pendsim.rigs.unam_double_pendulum.designs import DESIGNS, PLANS, TRACKING
from pendsim.rigs.unam_double_pendulum.params import DAMPING_CONVENTIONS, Params
from pendsim.rigs.unam_double_pendulum.scenarios import FREE_RESPONSE, SCENARIOS, STUDY
from pendsim.tasks import TaskSpec, task_pair

UP, DOWN = math.pi, 0.0  # absolute angles from hanging


def _analytic_model(rig: Rig, params: Params):
    from pendsim.rigs.unam_double_pendulum.analytic import analytic_model  # sympy: when asked

    return analytic_model(rig, params)


RIG = Rig(
    name="unam_double_pendulum",
    title="UNAM's arm-driven double pendulum",
    kind="arm",
    joints=(
        Joint(name="shoulder", kind="hinge", sensor="shoulder_encoder"),
        Joint(name="elbow", kind="hinge", sensor="elbow_encoder"),
    ),
    actuated="shoulder",
    actuator="motor",
    input_unit="V",
    control_period=5e-3,  # s, the DAQ card's sampling period
    angle_zero="hanging",
    report_map=ReportMap(
        state_names=("theta1", "theta1_dot", "theta2", "theta2_dot"),
        absolute=((1.0, 0.0), (1.0, 1.0)),  # θ2 = shoulder + elbow
        order=(0, 2, 1, 3),
    ),
    equilibria={  # MuJoCo joint coordinates: elbow = θ2 − θ1
        "down_down": {"shoulder": DOWN, "elbow": 0.0},
        "up_up": {"shoulder": UP, "elbow": 0.0},
        "down_up": {"shoulder": DOWN, "elbow": UP},
        "up_down": {"shoulder": UP, "elbow": -UP},
    },
    default_equilibrium="up_up",  # the thesis's operating point
    tips=("elbow", "tip"),
    tasks=(
        *task_pair(
            "balance",
            goal=(UP, UP),
            start=(UP, UP),
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep both links upright (up–up), 10 s",
            policy="pole_placement_digital",
        ),
        *task_pair(
            "swingup",
            goal=(UP, UP),
            start=(DOWN, DOWN),
            time_limit=20.0,
            tags=("hard",),
            summary="swing both links up from hanging and hold them, 20 s",
            policy="swingup",
        ),
        # the two other unstable equilibria, held by pendsim's LQR designs
        TaskSpec(
            name="balance_down_up",
            goal=(DOWN, UP),
            start=(DOWN, UP),
            sparse=False,
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep link 1 hanging and link 2 upright; smooth reward, 10 s",
            policy="lqr_down_up",
        ),
        TaskSpec(
            name="balance_up_down",
            goal=(UP, DOWN),
            start=(UP, DOWN),
            sparse=False,
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep link 1 upright and link 2 hanging; smooth reward, 10 s",
            policy="lqr_up_down",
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

__all__ = ["DAMPING_CONVENTIONS", "RIG", "Params"]
