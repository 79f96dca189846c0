"""DFKI's pendubot's designs, declared: LQR about upright on the measured state, and the
swing-up from hanging along the shipped plan (time-varying LQR along it, on the measured
state through a time-varying Kalman filter), caught by that LQR — the design the RealAIGym
leaderboard's TVLQR entry is. Plain data: :mod:`pendsim.designs` computes them on the MuJoCo
linearisation."""

from __future__ import annotations

import math

from pendsim.declarations import (
    LQR,
    Balance,
    Kalman,
    LinearModel,
    Measured,
    MPCSwingup,
    PlannedSwingup,
    PlanSpec,
    SampledSwingup,
    Tracking,
)
from pendsim.rigs.dfki_pendubot.params import Params

UPRIGHT = LinearModel(at="upright", discretization="zoh")
# LQR on DFKI's state (q1, q2, q̇1, q̇2) by Bryson's rule: 0.3 rad on either angle and
# 1.5 rad/s on either rate weigh as much as 3 N·m of torque (half the limit).
BALANCE_WEIGHTS = LQR(q=(1 / 0.3**2, 1 / 0.3**2, 1 / 1.5**2, 1 / 1.5**2), r=1 / 3.0**2)
NEAR_UPRIGHT = (math.pi - 0.1, 0.1, 0.0, 0.0)

# The swing-up from hanging (shipped in plans/, solved by scripts/generate_plans.py): 3 s,
# the torque held over 10 ms (five control periods); and a fast one in 1 s for the
# re-planning swing-up (its least-effort input peaks at 3.5 of the 6 N·m, leaving the MPC
# room; a swing restarted after a reset is up sooner).
PLANS = (
    PlanSpec(start="hanging", goal="upright", horizon=3.0, interval=0.01),
    PlanSpec(start="hanging", goal="upright", horizon=1.0, interval=0.01, label="fast"),
)
# The filters' readings. The real rig's motors read each joint by a 12-bit absolute encoder
# (a step of 2π/4096 rad, rounding variance step²/12) and report its rate too; a rate is
# taken as no better than the difference of two such readings one 2 ms period apart,
# σ = step/(√6·dt) ≈ 0.31 rad/s. Read so, the filters lean on the angles and the model for
# the rates, and noise on the rates (the leaderboard's velocity-noise criterion) is filtered
# out instead of fed back.
ENCODER_STEP = 2 * math.pi / 4096  # rad
RATE_NOISE = ENCODER_STEP / (math.sqrt(6) * 2e-3)  # rad/s
INPUT_NOISE = 0.5  # N·m: what the twin's torque may be off by (the filters' process noise)
# Leaning on the model along a swing, the filter must allow for the model's error on both
# joints, the passive elbow's too (the torque's noise reaches it only through the coupling):
# 10 rad/s² on each rate, about a tenth of the fast plan's peak accelerations (72 and 117
# rad/s²), what a model 10 % off gives. Without it, the model error of a perturbed plant
# biases the rates' estimate and a swing the unfiltered rates would have made is lost.
MODEL_NOISE = 10.0  # rad/s²
# Tracking it: time-varying LQR with the balance weights' angles and rates, on the filter
# above; caught inside 0.2 rad of upright on both joints, handed back beyond 0.6 rad.
TRACKING = Tracking(
    q_report=(1 / 0.1**2, 1 / 0.1**2, 1 / 1.0**2, 1 / 1.0**2),
    r_weight=1 / 3.0**2,
    input_noise=INPUT_NOISE,
    rate_noise=RATE_NOISE,
    model_noise=MODEL_NOISE,
)
CATCH_ANGLE, RELEASE_ANGLE = 0.2, 0.6

DESIGNS = (
    Balance(
        name="lqr",
        kind="state_feedback",
        summary="discrete LQR at 2 ms about upright on the measured state",
        model=UPRIGHT,
        gain=BALANCE_WEIGHTS,
        estimator=Measured(),
        start=NEAR_UPRIGHT,
    ),
    Balance(
        name="lqg",
        kind="output_feedback",
        summary="lqr's gain on a steady-state Kalman filter that reads the rates as "
        f"σ {RATE_NOISE:.2f} rad/s readings",
        model=UPRIGHT,
        gain=BALANCE_WEIGHTS,
        estimator=Kalman(
            process_noise=INPUT_NOISE**2,
            measurement_noise=(ENCODER_STEP**2 / 12,) * 2 + (RATE_NOISE**2,) * 2,
        ),
        shows="both",
        start=NEAR_UPRIGHT,
    ),
    PlannedSwingup(
        name="swingup",
        summary="along the shipped 3 s plan from hanging (time-varying LQR), caught by lqg",
        plan="hanging-upright",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=10.0,
    ),
    MPCSwingup(
        name="nmpc",
        summary="re-planning: nonlinear MPC on the twin along the shipped 1 s plan (0.4 s "
        "ahead, 10 ms steps), rejoining it where lost, its readings' age (up to 40 ms) found "
        "on line; caught by lqg",
        plan="hanging-upright-fast",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=12.0,
        horizon=0.4,
        step=0.01,
        # no limit on rejoining (docs/swingups.md): 90 % of the perturbed study against 82 %
        # with at most 4 (and no envelope), global uptime 0.637 against 0.457. Without the speed
        # envelope it spun the elbow up to the divergence stop in 5 of the 722 RealAIGym
        # runs; with it, only at the torque response doubled (spinning with 4 rejoins too)
        rejoins=math.inf,
        # its readings' age unknown up to the leaderboard's longest delay, found on line
        # (controllers.age; docs/swingups.md): every delay level passes, against 0–14 ms
        reading_age=0.04,
    ),
    SampledSwingup(
        name="mppi",
        summary="sampling: MPPI on the twin from any state, no plan (256 torque sequences of "
        "σ 3 N·m, a quarter correlated over 50 ms, 0.5 s ahead in 10 ms steps; near the top "
        "the balance LQR's among them); caught by lqg",
        start="hanging",
        goal="upright",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=12.0,
        horizon=0.5,
        step=0.01,
        samples=256,
        spread=3.0,
        temperature=0.5,
        # one Runge–Kutta step per 10 ms: half the solve of two (5 ms substeps), the same
        # global uptime (0.793 against 0.795, seed 0, white noise and no price on the time down)
        substep=0.01,
        # the angle term weighs each link by its length: the tip's height below the goal's
        # (global uptime 0.795 against 0.789 with the links alike, with σ 2 N·m at 1.0)
        link_weights=(Params().l1, Params().l2),
        # a quarter of the sequences with their noise correlated over 50 ms: whole pushes one
        # way, which white noise about the sequence in hand seldom tries, with the rates
        # priced everywhere (global uptime 0.799 against 0.797 with white noise and the rates
        # priced near the top only, seed 0; 0.794 against 0.792, seed 1; docs/swingups.md)
        colored=0.25,
        correlation=0.05,
        # each second with the tip more than 2.5 cm below its top priced (inside the global
        # test's 5 cm), and the rates everywhere lightly (a run pumped to spinning is not on
        # its way up)
        # the terminal state's energy above the top's priced (a run that ends its horizon with
        # more than the top's swings past it: without, one swing-up in 30 stalls for a second
        # with the arm tilted and link 2 up), and near the top the balance LQR's own closed
        # loop on the twin tried among the sequences (docs/swingups.md)
        weights=(("miss", 2.0), ("up", 0.1), ("spin", 0.0005), ("energy", 6.0)),
        guided=True,
    ),
)
