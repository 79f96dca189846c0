"""The cart-pole's designs, declared: what each is for and the recipe its gains come from (the
report's weights, poles and PID gains), and the planned swing-up with its tracking. Plain
data: :mod:`pendsim.designs` computes them on the MuJoCo linearisation.

The report's designs are all at 1 ms on the Tustin model of the linearisation about upright
(the feed-through term ignored, as the report does); its weights are on its state
(x, ẋ, θ, θ̇) and carried over to MuJoCo's.
"""

from __future__ import annotations

from pendsim.declarations import (
    LQI,
    LQR,
    Balance,
    EnergySwingup,
    Kalman,
    LinearModel,
    Luenberger,
    MPCSwingup,
    PIDDesign,
    Placement,
    PlannedSwingup,
    PlanSpec,
    Tracking,
)
from pendsim.rigs.cartpole.model import pump_plant

TUSTIN = LinearModel(at="up", discretization="tustin")
PLACEMENT_POLES = (-2.0, -3.0, -4.0, -1000.0)  # continuous, mapped by z = e^(p·Ts)
LQR_WEIGHTS = LQR(q=(500.0, 0.0, 1000.0, 0.0), r=0.005)  # q on (x, ẋ, θ, θ̇)
SERVO_WEIGHTS = LQI(q=(2000.0, 0.0, 1000.0, 0.0), q_integral=5000.0, r=0.015, integrate="slider")
OBSERVER = Luenberger(poles=(-6.6, -6.6, -275.0, -500.0))
# process noise of covariance 10 entering through the input (G = B); measurement noise I₂
KALMAN = Kalman(process_noise=10.0, measurement_noise=1.0)
# The report's PID on θ (volts out), parallel form Kp + Ki·Ts/(z−1) + Kd/(Tf + Ts/(z−1)).
PID_GAINS = (("kp", -571.1), ("ki", -9031.0), ("kd", -8.698), ("tf", 0.001082))
# The swing-ups' hand-over to the LQG servo: catch inside 0.2 rad of upright, give the
# pendulum back to the swing-up beyond 0.6 rad.
CATCH_ANGLE, RELEASE_ANGLE = 0.2, 0.6

# The planned swing-up from hanging (shipped in plans/, solved by scripts/generate_plans.py):
# 3 s with the cart inside ±0.14 m of its ±0.16 m rail, the voltage held over 10 ms. From a
# straight-line guess IPOPT finds no 3 s plan; it is reached by continuation: 5 s on a free
# rail, then 5, 4 and 3.5 s inside ±0.14 m on a coarse grid (planning.COARSE_INTERVAL), each
# solution the next one's guess, and at last the 3 s plan itself at 10 ms.
PLANS = (
    PlanSpec(
        start="down",
        goal="up",
        horizon=3.0,
        interval=0.01,
        x_max=0.14,
        stages=((5.0, None), (5.0, 0.14), (4.0, 0.14), (3.5, 0.14)),
    ),
    # the re-planning swing-up's: 5 s, the voltage held over 20 ms, the first two stages'
    # continuation alone. With 2 s more the least-effort swing leaves the MPC voltage in hand
    # for a plant off the model: 92 % of the 100 perturbed plants caught (seed 0), against
    # 86 % along the 3 s plan. Held over 10 ms it solves cold in 9–12 s, over 20 ms in 4–7.
    PlanSpec(
        start="down",
        goal="up",
        horizon=5.0,
        interval=0.02,
        x_max=0.14,
        stages=((5.0, None), (5.0, 0.14)),
        label="gentle",
    ),
)
# Tracking it: time-varying LQR on (x, ẋ, θ, θ̇), the filter's input noise 1 V; caught by the
# LQG servo inside the energy swing-up's catch zone.
TRACKING = Tracking(q_report=(100.0, 1.0, 100.0, 1.0), r_weight=0.01, input_noise=1.0)

DESIGNS = (
    PIDDesign(
        name="pid",
        summary="the report's PID on θ (the cart drifts: it is not fed back)",
        output="hinge",
        gains=PID_GAINS,
        model=TUSTIN,
    ),
    Balance(
        name="pole_placement",
        kind="state_feedback",
        summary="Ackermann placement at e^(p·Ts) on the Luenberger observer",
        model=TUSTIN,
        gain=Placement(PLACEMENT_POLES),
        estimator=OBSERVER,
    ),
    Balance(
        name="lqr",
        kind="state_feedback",
        summary="discrete LQR on the report's weights, on the Luenberger observer",
        model=TUSTIN,
        gain=LQR_WEIGHTS,
        estimator=OBSERVER,
    ),
    Balance(
        name="servo",
        kind="integral_servo",
        summary="LQR with integral action on the cart's position, on the Luenberger observer",
        model=TUSTIN,
        gain=SERVO_WEIGHTS,
        estimator=OBSERVER,
        start=(0.1, 0.0, -0.05, 0.1),  # the report's servo step
    ),
    Balance(
        name="observer",
        kind="luenberger",
        summary="the Luenberger observer (its law: the LQR on its prediction)",
        model=TUSTIN,
        gain=LQR_WEIGHTS,
        estimator=OBSERVER,
        shows="estimator",
    ),
    Balance(
        name="kalman",
        kind="kalman",
        summary="the steady-state Kalman filter (its law: the LQR on its current estimate)",
        model=TUSTIN,
        gain=LQR_WEIGHTS,
        estimator=KALMAN,
        shows="estimator",
        start=(0.0, 0.0, 0.09, 0.2),  # the report's Kalman run
    ),
    Balance(
        name="lqg",
        kind="lqg_servo",
        summary="the integral servo on the Kalman filter's current estimate",
        model=TUSTIN,
        gain=SERVO_WEIGHTS,
        estimator=KALMAN,
        shows="both",
    ),
    PlannedSwingup(
        name="swingup",
        summary="along the shipped 3 s plan (time-varying LQR and Kalman filter), caught by "
        "the LQG servo",
        plan="down-up",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=8.0,
    ),
    MPCSwingup(
        name="nmpc",
        summary="re-planning: nonlinear MPC on the twin along the shipped 5 s plan (0.6 s "
        "ahead, 10 ms steps), rejoining it where lost; caught by the LQG servo",
        plan="down-up-gentle",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=12.0,
        horizon=0.6,
        step=0.01,
    ),
    EnergySwingup(
        name="swingup_energy",
        summary="energy pumping from hanging, caught by the LQG servo",
        start="down",
        goal="up",
        balance="lqg",
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
        duration=30.0,
        plant=pump_plant,
    ),
)
