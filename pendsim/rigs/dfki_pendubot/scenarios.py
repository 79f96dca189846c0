"""DFKI's pendubot's experiments and the studies' setup. Starts are DFKI's
``(q1, q2, q̇1, q̇2)``."""

from __future__ import annotations

import math

from pendsim.declarations import (
    Disturbance,
    FreeResponse,
    InputSchedule,
    ModelLevel,
    Scenario,
    Sensing,
    StudySetup,
)
from pendsim.rigs.dfki_pendubot.designs import NEAR_UPRIGHT

HANGING = (0.0, 0.0, 0.0, 0.0)
RELEASE = (0.5235987755982988, 0.0, 0.0, 0.0)  # q1 = 30°, q2 = 0, at rest

# The Monte Carlo studies (pendsim sweep): the region of attraction in the (q1, q2) plane about
# upright, trials perturbing both angles, robustness over DFKI's masses, lengths and
# inertias; kicks up to 1 N·m for 10 ms. The readings are exact: no encoder counts to vary.
# The RealAIGym leaderboard's model criterion, as its own code applies it: the rotor inertia
# (through the gear) as a value; m1·r1 by moving r1 (m1, I1 kept), I1 alone, m2·r2 by moving
# r2 (m2, I2 kept), m2 (r2, I2 kept), I2 alone, each ×0.75 … ×1.25; viscous and dry friction
# as values, negative ones applied as they are.
LEADERBOARD_MODEL = (
    ModelLevel("Ir", 0.0, 1e-4, relative=False),
    ModelLevel("r1", 0.75, 1.25, label="m1·r1"),
    ModelLevel("I1", 0.75, 1.25),
    ModelLevel("r2", 0.75, 1.25, label="m2·r2"),
    ModelLevel("m2", 0.75, 1.25),
    ModelLevel("I2", 0.75, 1.25),
    ModelLevel("b1", -0.1, 0.1, relative=False),
    ModelLevel("b2", -0.1, 0.1, relative=False),
    ModelLevel("cf1", -0.2, 0.2, relative=False),
    ModelLevel("cf2", -0.2, 0.2, relative=False),
)

STUDY = StudySetup(
    plane=("q1", "q2"),
    span=(0.6, 0.6),
    perturbed=("q1", "q2"),
    sizes=(0.02, 0.5),
    model_factors=("m1", "m2", "l1", "r1", "r2", "I1", "I2"),
    encoder_factors=(),
    impulse=1.0,
    duration=5.0,
    benchmark_model=LEADERBOARD_MODEL,
)

SCENARIOS = (
    Scenario(
        name="swingup",
        summary="the leaderboard's run: from hanging at rest along the shipped 3 s plan "
        "(time-varying LQR on the measured state), caught by the LQR, 10 s",
        start=HANGING,
        duration=10.0,
        design="swingup",
        settle_joints=("shoulder", "elbow"),
        band=0.05,
        equilibrium="upright",
    ),
    Scenario(
        name="balance",
        summary="LQR at 2 ms on the measured state from 0.1 rad off on both joints",
        start=NEAR_UPRIGHT,
        duration=5.0,
        design="lqr",
        settle_joints=("shoulder", "elbow"),
        band=0.01,
    ),
    Scenario(
        name="kick",
        summary="LQR holding upright through a 0.5 N·m, 50 ms push on the passive elbow at 1 s",
        start=(math.pi, 0.0, 0.0, 0.0),
        duration=8.0,
        design="lqr",
        disturbances=(Disturbance(joint="elbow", time=1.0, value=0.5, duration=0.05),),
        settle_joints=("shoulder", "elbow"),
        band=0.01,
    ),
    Scenario(
        name="free_response",
        summary="released from rest at q1 = 30°, q2 = 0, no torque",
        start=RELEASE,
        duration=10.0,
        open_loop=InputSchedule(),
        equilibrium="hanging",
        sensing=Sensing(quantize=False),
    ),
)

# pendsim validate: link 1 released from rest at 30° with link 2 hanging straight on, no
# torque; both joints' periods crest to crest against a recording of the rig's encoders.
FREE_RESPONSE = FreeResponse(
    start=RELEASE,
    angles=("q1", "q2"),
    duration=10.0,
    summary="released from rest at q1 = 30°, q2 = 0, no torque",
)
