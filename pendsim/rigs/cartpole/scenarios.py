"""The cart-pole report's experiments, the studies' setup and the free response. Starts are
the report's ``(x, ẋ, θ, θ̇)``."""

from __future__ import annotations

import math

from pendsim.declarations import Disturbance, FreeResponse, Scenario, Sensing, StudySetup

START = (0.05, 0.0, 0.05, 0.0)  # the report's start for the disturbance and input tests

# The Monte Carlo studies (pendsim sweep): the region of attraction in the pole's (θ, θ̇)
# plane about upright, trials perturbing x and θ, robustness over the report's masses,
# length, motor constants and friction; kicks up to 1 N·m for 10 ms.
STUDY = StudySetup(
    plane=("theta", "theta_dot"),
    span=(0.3, 2.0),
    perturbed=("x", "theta"),
    sizes=(0.01, 0.3),
    model_factors=("M", "m", "l", "Kp", "Kb", "R", "r", "J", "B"),
    encoder_factors=("pivot_encoder_ppr", "cart_encoder_pulses"),
    impulse=1.0,
)

SCENARIOS = (
    Scenario(
        name="disturbance",
        summary="LQR on the observer from (0.05, 0, 0.05, 0); a 0.05 N·m kick at 4 s",
        start=START,
        duration=8.0,
        design="lqr",
        disturbances=(Disturbance("hinge", 4.0, 0.05, 0.01),),
        settle_joints=("hinge",),
    ),
    # The controller does not know the 7 V: the observer's model is then wrong by a constant
    # force, and with 5 V of authority left the cart reaches its end stop (the report's linear,
    # unlimited simulation cannot show this).
    Scenario(
        name="step_input",
        summary="integral servo from (0.05, 0, 0.05, 0); an unknown 7 V added to the input "
        "from 1 s",
        start=START,
        duration=8.0,
        design="servo",
        input_step=(1.0, 7.0),
        settle_joints=("hinge",),
    ),
    Scenario(
        name="servo_step",
        summary="integral servo, step to r = −0.15 m from (0.1, 0, −0.05, 0.1)",
        start=(0.1, 0.0, -0.05, 0.1),
        duration=8.0,
        design="servo",
        reference=-0.15,
        settle_joints=("hinge",),
    ),
    # The pendulum leaves the linear range within 0.6 s, so the test is that short.
    Scenario(
        name="observer",
        summary="observer from (0, 0, 0, 1) with zero input: the pendulum falls",
        start=(0.0, 0.0, 0.0, 1.0),
        duration=0.6,
        design="observer",
        feedback=False,
    ),
    Scenario(
        name="kalman",
        summary="LQR on the Kalman filter from (0, 0, 0.09, 0.2), noisy encoders",
        start=(0.0, 0.0, 0.09, 0.2),
        duration=8.0,
        design="kalman",
        sensing=Sensing(noise_std=(2e-5, 1.3e-3)),
        settle_joints=("hinge",),
    ),
    Scenario(
        name="swingup",
        summary="swing-up from hanging along the shipped 3 s plan (time-varying LQR and Kalman "
        "filter on the encoders, the cart inside ±0.14 m), caught by the LQG servo",
        start=(0.0, 0.0, math.pi, 0.0),
        duration=8.0,
        design="swingup",
        settle_joints=("hinge",),
    ),
    Scenario(
        name="swingup_energy",
        summary="energy swing-up from hanging at rest, caught by the LQG servo",
        start=(0.0, 0.0, math.pi, 0.0),
        duration=30.0,
        design="swingup_energy",
        settle_joints=("hinge",),
    ),
)

# pendsim validate: the pendulum released 30° from hanging with the cart clamped to the rail,
# no voltage; its swing's period against a recording's.
FREE_RESPONSE = FreeResponse(
    start=(0.0, 0.0, math.pi - math.radians(30.0), 0.0),
    held=("slider",),
    angles=("theta",),
    duration=10.0,
    summary="the pendulum released from rest 30° from hanging, the cart held",
)
