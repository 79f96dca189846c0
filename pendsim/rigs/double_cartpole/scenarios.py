"""The double cart-pole report's experiments, the studies' setup and the free response.
Starts are the report's ``(x, θ1, θ2, ẋ, θ̇1, θ̇2)``."""

from __future__ import annotations

import math

from pendsim.declarations import FreeResponse, InputSchedule, Scenario, StudySetup

# The Monte Carlo studies (pendsim sweep): the region of attraction in the (θ1, θ2) plane about
# upright, trials perturbing both angles (the report's "about 70 % of trials from small
# perturbations"), robustness over the masses and lengths; kicks up to 1 N·m for 10 ms.
STUDY = StudySetup(
    plane=("theta1", "theta2"),
    span=(0.3, 0.3),
    perturbed=("theta1", "theta2"),
    sizes=(0.01, 0.3),
    model_factors=("m0", "m1", "m2", "L1", "L2"),
    encoder_factors=("encoder_ppr", "cart_encoder_resolution"),
    impulse=1.0,
)

SCENARIOS = (
    Scenario(
        name="swingup",
        summary="swing-up from hanging along the shipped 1.5 s plan (time-varying LQR and "
        "Kalman filter on the encoders), caught by the LQR + observer",
        start=(0.0, math.pi, math.pi, 0.0, 0.0, 0.0),
        duration=5.0,
        design="swingup",
        settle_joints=("hinge_1", "hinge_2"),
        band=0.05,
        equilibrium="up",
    ),
    Scenario(
        name="balance",
        summary="LQR + observer from θ1 = θ2 = 0.05 rad",
        start=(0.0, 0.05, 0.05, 0.0, 0.0, 0.0),
        duration=8.0,
        design="lqr",
        settle_joints=("hinge_1", "hinge_2"),
    ),
    Scenario(
        name="pulse",
        summary="open loop from upright: a 1 N force pulse for 2 s",
        start=(0.0,) * 6,
        duration=2.0,
        open_loop=InputSchedule(level=1.0, start=0.0, stop=2.0),
        equilibrium="up",
    ),
)

# pendsim validate: both rods released 10° from hanging with the cart clamped to the rail, no
# force; their swings' periods against a recording's (the two modes beat: crest to crest the
# periods wander, on the rig as in the model).
FREE_RESPONSE = FreeResponse(
    start=(0.0, math.pi - math.radians(10.0), math.pi - math.radians(10.0), 0.0, 0.0, 0.0),
    held=("slider",),
    angles=("theta1", "theta2"),
    duration=10.0,
    summary="both rods released from rest 10° from hanging, the cart held",
)
