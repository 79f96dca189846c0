"""The double cart-pole's designs, declared: discrete LQR at 1 ms on the MuJoCo ZOH model about
upright, a full-order observer on x, θ1 and φ, and the planned swing-up. The report gives no
weights; these are pendsim's. Plain data: :mod:`pendsim.designs` computes them."""

from __future__ import annotations

import math

from pendsim.declarations import (
    LQR,
    Balance,
    LinearModel,
    Luenberger,
    MPCSwingup,
    PlannedSwingup,
    PlanSpec,
    Tracking,
)

ZOH = LinearModel(at="up", discretization="zoh")
# q on (x, θ1, θ2, ẋ, θ̇1, θ̇2): the angles weigh most, the cart's position enough to come back
# to the centre of the 2 m rail, the rates a little to damp; r so that a 0.1 rad lean asks for
# well under the 20 N limit.
LQR_WEIGHTS = LQR(q=(10.0, 100.0, 100.0, 1.0, 1.0, 1.0), r=0.1)
# Observer poles: 4–6× faster than the slowest closed-loop modes, slow enough that 0.1 mm and
# 0.09° quantisation does not turn into large rate estimates.
OBSERVER = Luenberger(poles=(-20.0, -22.0, -24.0, -26.0, -28.0, -30.0))

# The swing-up from hanging (shipped in plans/, solved by scripts/generate_plans.py): 1.5 s,
# the force held over 10 ms, the cart inside ±0.8 m of its ±1 m rail; and a gentler 2.5 s
# one for the re-planning swing-up, its least-effort force at most 12.4 of the 20 N and the
# cart within 0.3 m, so the MPC has force and rail in hand for a plant off the model (found
# from the same horizon without the rail on the coarse grid: 1.5 s cold, against 33 s
# from a straight line to the same optimum).
PLANS = (
    PlanSpec(start="down", goal="up", horizon=1.5, interval=0.01, x_max=0.8),
    PlanSpec(
        start="down",
        goal="up",
        horizon=2.5,
        interval=0.01,
        x_max=0.8,
        stages=((2.5, None),),
        label="gentle",
    ),
)
# Tracking it: time-varying LQR on (x, θ1, θ2, ẋ, θ̇1, θ̇2), the filter's input noise 1 N;
# caught by the LQR inside 0.15 rad of upright on both encoders, handed back beyond 0.5 rad.
TRACKING = Tracking(q_report=(10.0, 10.0, 10.0, 0.1, 0.1, 0.1), r_weight=0.01, input_noise=1.0)

DESIGNS = (
    Balance(
        name="lqr",
        kind="state_feedback",
        summary="discrete LQR on pendsim's weights, on the observer",
        model=ZOH,
        gain=LQR_WEIGHTS,
        estimator=OBSERVER,
        start=(0.0, 0.05, 0.05, 0.0, 0.0, 0.0),  # the balance scenario's
    ),
    Balance(
        name="observer",
        kind="luenberger",
        summary="the observer on the three encoders (its law: the LQR on it)",
        model=ZOH,
        gain=LQR_WEIGHTS,
        estimator=OBSERVER,
        shows="estimator",
    ),
    PlannedSwingup(
        name="swingup",
        summary="along the shipped 1.5 s plan (time-varying LQR and Kalman filter), caught by "
        "the LQR",
        plan="down-up",
        balance="lqr",
        catch=0.15,
        release=0.5,
        duration=5.0,
    ),
    MPCSwingup(
        name="nmpc",
        summary="re-planning: nonlinear MPC on the twin along the shipped 2.5 s plan (0.4 s "
        "ahead, 10 ms steps), rejoining it where lost; caught by the LQR",
        plan="down-up-gentle",
        balance="lqr",
        catch=0.15,
        release=0.5,
        duration=10.0,
        horizon=0.4,
        step=0.01,
        # no limit on rejoining, the cart kept 0.1 m inside the rail's ends (docs/swingups.md):
        # 95 % and 87 % of the 100 perturbed plants (seeds 0 and 1), 0 and 2 of them run into
        # an end stop; with 1 cm, 90 % and 85 % with 7 and 9 end stops, and with at most 4
        # rejoins as well 83 % and 81 % with 4 and 3
        rejoins=math.inf,
        rail_margin=0.1,
    ),
)
