"""The UNAM thesis's experiments, the studies' setup and the free response. Starts are the
thesis's ``(θ1, θ̇1, θ2, θ̇2)``."""

from __future__ import annotations

import math

from pendsim.declarations import FreeResponse, InputSchedule, Scenario, Sensing, StudySetup
from pendsim.rigs.unam_double_pendulum.designs import UP_MINUS_5

RELEASE = (math.radians(30.0), 0.0, 0.0, 0.0)  # θ1 = 30°, θ2 = 0, at rest

# The Monte Carlo studies (pendsim sweep): the region of attraction in the (θ1, θ2) plane about
# up-up, trials perturbing both angles, robustness over the thesis's masses, lengths, friction
# and motor constants; kicks up to 0.2 N·m for 10 ms.
STUDY = StudySetup(
    plane=("theta1", "theta2"),
    span=(0.6, 0.6),
    perturbed=("theta1", "theta2"),
    sizes=(0.02, 0.4),
    model_factors=("m1", "l1", "lc1", "m2", "l2", "b1", "b2", "ka", "kb", "R"),
    encoder_factors=("encoder_cpr",),
    impulse=0.2,
)

HANGING = (0.0, 0.0, 0.0, 0.0)


def _swingup(name: str, design: str, goal: str, words: str) -> Scenario:
    return Scenario(
        name=name,
        summary=f"swing-up from hanging to {words} along the shipped 3 s plan (time-varying "
        "LQR and Kalman filter on the encoders), caught by the balance design",
        start=HANGING,
        duration=8.0,
        design=design,
        settle_joints=("shoulder", "elbow"),
        band=0.05,
        equilibrium=goal,
    )


def _balance(name: str, goal: str, start: tuple[float, ...], words: str) -> Scenario:
    return Scenario(
        name=name,
        summary=f"LQR + observer at 5 ms about {goal.replace('_', '-')} ({words}), 0.3° "
        "encoders, from 0.05 rad off on both joints",
        start=start,
        duration=8.0,
        design=f"lqr_{goal}",
        settle_joints=("shoulder", "elbow"),
        band=0.05,
        equilibrium=goal,
    )


SCENARIOS = (
    _swingup("swingup", "swingup", "up_up", "up-up"),
    _swingup("swingup_down_up", "swingup_down_up", "down_up", "down-up"),
    _swingup("swingup_up_down", "swingup_up_down", "up_down", "up-down"),
    _balance(
        "balance_down_up", "down_up", (0.05, 0.0, math.pi, 0.0), "link 1 hanging, link 2 inverted"
    ),
    _balance(
        "balance_up_down",
        "up_down",
        (math.pi - 0.05, 0.0, 0.0, 0.0),
        "link 1 inverted, link 2 hanging",
    ),
    Scenario(
        name="linear_vs_nonlinear",
        summary="digital pole placement + observer from θ1 − π = −5°, MuJoCo against the "
        "linear sampled model, unquantised",
        start=UP_MINUS_5,
        duration=10.0,
        design="pole_placement_digital",
        sensing=Sensing(quantize=False),
        linear_twin=True,
        settle_joints=("shoulder", "elbow"),
    ),
    Scenario(
        name="free_response",
        summary="released from rest at θ1 = 30°, θ2 = 0, 0 V",
        start=RELEASE,
        duration=15.0,
        open_loop=InputSchedule(),
        equilibrium="down_down",
    ),
    Scenario(
        name="balance",
        summary="digital pole placement + observer at 5 ms, 0.3° encoders, from θ1 − π = −5°",
        start=UP_MINUS_5,
        duration=10.0,
        design="pole_placement_digital",
        settle_joints=("shoulder", "elbow"),
        band=0.02,
    ),
)

# pendsim validate: the thesis's check, link 1 released from rest at 30° with link 2 hanging
# (θ2 = 0), 0 V; both links' periods crest to crest against the rig's recording.
FREE_RESPONSE = FreeResponse(
    start=RELEASE,
    angles=("theta1", "theta2"),
    duration=15.0,
    summary="released from rest at θ1 = 30°, θ2 = 0, 0 V",
)
