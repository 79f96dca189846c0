"""The UNAM pendulum's designs, declared. The thesis's: pole placement (Ackermann) and a
full-order observer on both encoders about up–up, continuous, and digital (ZOH at 5 ms, poles
mapped by e^(p·T)). pendsim's own: LQR with the same observer about the two other unstable
equilibria (down–up, up–down), and the swing-ups from hanging along the shipped plans
(time-varying LQR and Kalman filter), caught by those balance designs. Plain data:
:mod:`pendsim.designs` computes them on the MuJoCo linearisation."""

from __future__ import annotations

import math

from pendsim.declarations import (
    LQR,
    Balance,
    LinearModel,
    Luenberger,
    MPCSwingup,
    Placement,
    PlannedSwingup,
    PlanSpec,
    Tracking,
)

CONTROLLER = Placement(poles=(-5 + 1j, -5 - 1j, -14.0, -15.0))
OBSERVER = Luenberger(poles=(-95.0, -96.0, -97.0, -98.0))
CONTINUOUS = LinearModel(at="up_up", discretization=None)
DIGITAL = LinearModel(at="up_up", discretization="zoh")
# LQR about down–up and up–down, on the thesis's state (θ1, θ̇1, θ2, θ̇2), the observer's
# poles as above
BALANCE_WEIGHTS = LQR(q=(10.0, 0.1, 10.0, 0.1), r=0.1)
UP_MINUS_5 = (math.pi - math.radians(5.0), 0.0, math.pi, 0.0)  # θ1 − π = −5°, the thesis's

# The swing-ups from hanging (shipped in plans/, solved by scripts/generate_plans.py): 3 s
# each, the input held over 25 ms (five control periods).
PLANS = (
    PlanSpec(start="down_down", goal="up_up", horizon=3.0, interval=0.025),
    PlanSpec(start="down_down", goal="down_up", horizon=3.0, interval=0.025),
    PlanSpec(start="down_down", goal="up_down", horizon=3.0, interval=0.025),
)
# Tracking the plans: time-varying LQR on the same state, the filter's input noise (V, one
# standard deviation: what the twin's drive law may be off by); caught inside 0.15 rad of
# the goal on both encoders, handed back beyond 0.5 rad.
TRACKING = Tracking(q_report=(10.0, 0.1, 10.0, 0.1), r_weight=0.1, input_noise=1.0)
CATCH_ANGLE, RELEASE_ANGLE = 0.15, 0.5


def _balance(goal: str, start: tuple[float, ...]) -> Balance:
    return Balance(
        name=f"lqr_{goal}",
        kind="observer_feedback",
        summary=f"LQR + the thesis's observer poles at 5 ms about {goal.replace('_', '-')}",
        model=LinearModel(at=goal, discretization="zoh"),
        gain=BALANCE_WEIGHTS,
        estimator=OBSERVER,
        shows="both",
        start=start,
    )


def _swingup(name: str, goal: str, balance: str) -> PlannedSwingup:
    return PlannedSwingup(
        name=name,
        summary=f"along the shipped 3 s plan to {goal.replace('_', '-')}, caught by {balance}",
        plan=f"down_down-{goal}",
        balance=balance,
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=8.0,
    )


DESIGNS = (
    Balance(
        name="pole_placement",
        kind="state_feedback",
        summary="the thesis's continuous-time pole placement",
        model=CONTINUOUS,
        gain=CONTROLLER,
        estimator=None,
    ),
    Balance(
        name="observer",
        kind="luenberger",
        summary="the thesis's continuous-time observer",
        model=CONTINUOUS,
        gain=None,
        estimator=OBSERVER,
        shows="estimator",
    ),
    Balance(
        name="pole_placement_digital",
        kind="state_feedback",
        summary="the thesis's digital pole placement on its digital observer, at 5 ms",
        model=DIGITAL,
        gain=CONTROLLER,
        estimator=OBSERVER,
        start=UP_MINUS_5,
    ),
    Balance(
        name="observer_digital",
        kind="luenberger",
        summary="the thesis's digital observer (its law: the digital pole placement on it)",
        model=DIGITAL,
        gain=CONTROLLER,
        estimator=OBSERVER,
        shows="estimator",
    ),
    _balance("down_up", (0.05, 0.0, math.pi, 0.0)),
    _balance("up_down", (math.pi - 0.05, 0.0, 0.0, 0.0)),
    _swingup("swingup", "up_up", "pole_placement_digital"),
    MPCSwingup(
        name="nmpc",
        summary="re-planning: nonlinear MPC on the twin along the shipped plan to up-up "
        "(0.3 s ahead, 10 ms steps of two SQP iterations), rejoining it whenever lost; "
        "caught by pole_placement_digital",
        plan="down_down-up_up",
        balance="pole_placement_digital",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=12.0,
        horizon=0.3,
        step=0.01,
        # one iteration's solves take a third of the step, so a second fits (5.1 ms median,
        # 7.4 ms worst): 86 % of the 100 perturbed plants (seed 0) caught, one iteration 83 %
        iterations=2,
        # no limit on rejoining: 91 % of those plants caught (93 % with the supervisor's
        # speed envelope), against 86 % with at most 4 rejoins and 85 % with 1, the failed
        # runs at full voltage about as long (11 % of the run, against 10 % with 4)
        rejoins=math.inf,
    ),
    _swingup("swingup_down_up", "down_up", "lqr_down_up"),
    _swingup("swingup_up_down", "up_down", "lqr_up_down"),
)
