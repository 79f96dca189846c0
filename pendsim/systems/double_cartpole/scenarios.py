"""The double cart-pole report's experiments. Starts are the report's
``(x, θ1, θ2, ẋ, θ̇1, θ̇2)``."""

from __future__ import annotations

import math

from controllers.openloop import OpenLoop
from pendsim.scenarios import Scenario
from pendsim.studies import StudySetup
from pendsim.systems.double_cartpole import RIG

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
        system="double_cartpole",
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
        system="double_cartpole",
        name="balance",
        summary="LQR + observer from θ1 = θ2 = 0.05 rad",
        start=(0.0, 0.05, 0.05, 0.0, 0.0, 0.0),
        duration=8.0,
        design="lqr",
        settle_joints=("hinge_1", "hinge_2"),
    ),
    Scenario(
        system="double_cartpole",
        name="pulse",
        summary="open loop from upright: a 1 N force pulse for 2 s",
        start=(0.0,) * 6,
        duration=2.0,
        open_loop=OpenLoop(
            dt=RIG.control_period, signals=RIG.signals, level=1.0, start=0.0, stop=2.0
        ),
        equilibrium="up",
    ),
)
