"""``dfki_pendubot`` — DFKI's double pendulum driven at the shoulder (a pendubot).

Two links on horizontal axes; a T-Motor AK80-6 (6:1 gear) drives link 1 at the shoulder with
up to 6 N·m, link 2 turns freely at the elbow. The model is DFKI's design C.1, model 1.0 (their
identified masses, lengths and inertias) as the RealAIGym leaderboard simulates it: no
friction and no rotor inertia, RK4 at 2 ms, control every 2 ms, the whole state measured.

MuJoCo state ``[shoulder, elbow, shoulder_dot, elbow_dot]`` is DFKI's ``(q1, q2, q̇1, q̇2)``:
q1 of link 1 from hanging, q2 of link 2 relative to link 1, counter-clockwise positive. Input:
the shoulder torque (N·m).

The rig's whole story is in this folder:

============  ==============================================================
params.py     ``Params``: DFKI's values, with units
model.py      rotor, friction, sensors, the MJCF written from ``Params``
analytic.py   DFKI's equations of motion (sympy), independent of MuJoCo
designs.py    LQR about upright, the planned swing-up with time-varying LQR
scenarios.py  the leaderboard's swing-up, balances, a kick, the free response,
              the studies' setup
plans/        the shipped swing-up plan
============  ==============================================================
"""

from __future__ import annotations

import math
from pathlib import Path

from pendsim.rig import Joint, ReportMap, Rig, RigParts
from pendsim.rigs.dfki_pendubot import model
from pendsim.rigs.dfki_pendubot.designs import DESIGNS, PLANS, TRACKING
from pendsim.rigs.dfki_pendubot.params import Params
from pendsim.rigs.dfki_pendubot.scenarios import FREE_RESPONSE, SCENARIOS, STUDY
from pendsim.tasks import task_pair

UP, DOWN = math.pi, 0.0


def _analytic_model(rig: Rig, params: Params):
    from pendsim.rigs.dfki_pendubot.analytic import analytic_model  # sympy: when asked

    return analytic_model(rig, params)


RIG = Rig(
    name="dfki_pendubot",
    title="DFKI's pendubot (the RealAIGym double pendulum, driven at the shoulder)",
    kind="arm",
    joints=(
        Joint(
            name="shoulder", kind="hinge", sensor="shoulder_encoder", rate_sensor="shoulder_rate"
        ),
        Joint(name="elbow", kind="hinge", sensor="elbow_encoder", rate_sensor="elbow_rate"),
    ),
    actuated="shoulder",
    actuator="motor",
    input_unit="N·m",
    control_period=2e-3,  # s, the leaderboard's 500 Hz
    angle_zero="hanging",
    report_map=ReportMap(  # DFKI's coordinates are MuJoCo's: q2 relative
        state_names=("q1", "q2", "q1_dot", "q2_dot"),
        absolute=((1.0, 0.0), (0.0, 1.0)),
        order=(0, 1, 2, 3),
    ),
    equilibria={
        "hanging": {"shoulder": DOWN, "elbow": 0.0},
        "upright": {"shoulder": UP, "elbow": 0.0},
    },
    default_equilibrium="upright",
    tips=("elbow", "tip"),
    tasks=(
        *task_pair(
            "balance",
            goal=(UP, 0.0),
            start=(UP, 0.0),
            time_limit=10.0,
            tags=("benchmarking",),
            summary="keep both links upright, 10 s",
            policy="lqr",
        ),
        *task_pair(
            "swingup",
            goal=(UP, 0.0),
            start=(DOWN, 0.0),
            time_limit=10.0,
            tags=("hard",),
            summary="swing both links up from hanging and hold them (the leaderboard's 10 s)",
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
