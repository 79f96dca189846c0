"""The cart-pole report's designs, all at 1 ms on the Tustin model of the MuJoCo linearisation
about upright (the feed-through term ignored, as the report does).

PID on θ, pole placement, discrete LQR, the integral servo, the Luenberger observer, the
steady-state Kalman filter, the LQG servo, and the energy swing-up handing over to the LQG
servo (``swingup_energy``). The report's weights are on its state (x, ẋ, θ, θ̇) and carried
over to MuJoCo's. pendsim's own: the swing-up along the shipped 3 s plan (time-varying LQR
and Kalman filter), caught by the same LQG servo (``swingup``).
"""

from __future__ import annotations

import numpy as np

import controllers as ctl
from controllers.laws import Signals, closed_loop_matrix
from controllers.pid import OutputPID
from controllers.swingup import CartPendulumPlant, EnergyPump
from controllers.switch import CatchRegion, HysteresisSwitch
from pendsim.designs import (
    Design,
    law_signals,
    observer_feedback,
    observer_poles,
    operating_point,
    report_weights,
)
from pendsim.linearization import linearize_system
from pendsim.planning import PlanSpec
from pendsim.systems import cartpole
from pendsim.systems.cartpole.model import drive_constants
from pendsim.systems.cartpole.params import Params
from pendsim.tracking import Tracking, planned_swingup

PLACEMENT_POLES = (-2.0, -3.0, -4.0, -1000.0)  # continuous, mapped by z = e^(p·Ts)
LQR_Q = np.diag([500.0, 0.0, 1000.0, 0.0])  # on (x, ẋ, θ, θ̇)
LQR_R = 0.005
SERVO_Q = np.diag([2000.0, 0.0, 1000.0, 0.0, 5000.0])  # on (x, ẋ, θ, θ̇, ξ)
SERVO_R = 0.015
OBSERVER_POLES = (-6.6, -6.6, -275.0, -500.0)
PROCESS_NOISE = 10.0  # covariance, entering through the input (G = B); measurement noise I₂
# The report's PID on θ (volts out), parallel form Kp + Ki·Ts/(z−1) + Kd/(Tf + Ts/(z−1)).
PID_GAINS = {"kp": -571.1, "ki": -9031.0, "kd": -8.698, "tf": 0.001082}
# The swing-up's hand-over to the LQG servo: catch inside 0.2 rad of upright, give the
# pendulum back to the pump beyond 0.6 rad.
CATCH_ANGLE, RELEASE_ANGLE = 0.2, 0.6

# The planned swing-up from hanging (shipped in plans/, solved by scripts/generate_plans.py):
# 3 s with the cart inside ±0.14 m of its ±0.16 m rail, the voltage held over 10 ms. From a
# straight-line guess IPOPT finds no 3 s plan; it is reached by continuation: 5 s on a free
# rail, then 5, 4, 3.5 and 3 s inside ±0.14 m, each solution the next one's guess.
PLANS = (
    PlanSpec(
        start="down",
        goal="up",
        horizon=3.0,
        interval=0.01,
        x_max=0.14,
        stages=((5.0, None), (5.0, 0.14), (4.0, 0.14), (3.5, 0.14)),
    ),
)
# Tracking it: time-varying LQR on (x, ẋ, θ, θ̇), the filter's input noise 1 V; caught by the
# LQG servo inside the energy swing-up's catch zone.
TRACKING = Tracking(q_report=(100.0, 1.0, 100.0, 1.0), r_weight=0.01, input_noise=1.0)


def designs(params: Params | None = None) -> dict[str, Design]:
    """Every documented design, on ``params`` (default: the documented values)."""
    params = Params() if params is None else params
    rig = cartpole.RIG
    dt = rig.control_period
    lin = linearize_system(cartpole, at="up", params=params)
    a, b, c, _ = ctl.c2d(lin.A, lin.B, lin.C, lin.D, dt=dt, method="tustin")  # D ignored
    names = lin.state_names
    common = {"model": (a, b, c), "dt": dt, "u_max": params.u_max}

    placement = ctl.acker(a, b, ctl.map_poles(PLACEMENT_POLES, dt=dt), dt=dt)
    lqr = ctl.dlqr(a, b, report_weights(cartpole, LQR_Q), [[LQR_R]], dt=dt)
    q_servo = np.zeros((5, 5))
    q_servo[:4, :4] = report_weights(cartpole, SERVO_Q[:4, :4])
    q_servo[4, 4] = SERVO_Q[4, 4]
    slider = np.array([[1.0 if n == "slider" else 0.0 for n in names]])
    servo = ctl.dlqi(a, b, slider, q_servo, [[SERVO_R]], dt=dt)
    l_obs = ctl.luenberger(a, c, ctl.map_poles(OBSERVER_POLES, dt=dt))
    kalman = ctl.dkalman(a, b, c, [[PROCESS_NOISE]], np.eye(c.shape[0]), dt=dt)

    observer_law = observer_feedback(lin, K=lqr.K, L=l_obs, **common)
    kalman_law = observer_feedback(lin, K=lqr.K, L=kalman.L_filter, form="current", **common)
    lqg_law = observer_feedback(
        lin, K=servo.K, L=kalman.L_filter, form="current", Ci=slider, **common
    )
    x_op, y_op = operating_point(lin)
    theta = rig.joint("hinge").sensor
    pid_law = OutputPID(
        pid=ctl.PID(dt=dt, u_max=params.u_max, **PID_GAINS),
        output=theta,
        signals=Signals(outputs=lin.output_names, inputs=lin.input_names),
        y_op=float(y_op[lin.output_names.index(theta)]),
    )
    c_u, c_v = drive_constants(params)
    pump = EnergyPump(
        plant=CartPendulumPlant(M=params.M, m=params.m, l=params.l, g=params.g, c_u=c_u, c_v=c_v),
        dt=dt,
        u_max=params.u_max,
        signals=law_signals(lin),
        x_output=rig.joint("slider").sensor,
        theta_output=theta,
    )
    swingup = HysteresisSwitch(
        first=pump,
        second=lqg_law,
        region=CatchRegion(
            outputs=(theta,),
            center=(float(x_op[names.index("hinge")]),),
            catch=(CATCH_ANGLE,),
            release=(RELEASE_ANGLE,),
            wrap=(True,),
        ),
    )

    tustin = {"dt": dt, "discretization": "tustin"}
    servo_names = (*names, "integral")
    lqg = {
        "state_names": servo_names,
        "closed_loop_poles": np.concatenate(
            [servo.poles, observer_poles(a, kalman.L_predictor, c)]
        ),
        "K": servo.K,
        "L": kalman.L_predictor,
        "L_filter": kalman.L_filter,
        **tustin,
    }
    _, planned = planned_swingup(
        cartpole,
        name="swingup",
        plan="down-up",
        balance=lqg_law,
        params=params,
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
    )
    plant = lqg_law.design_model()
    pid_poles = np.linalg.eigvals(closed_loop_matrix(plant, pid_law.linear_controller()))
    return {
        "pid": Design(
            name="pid",
            kind="pid",
            state_names=("hinge",),
            closed_loop_poles=pid_poles,
            law=pid_law,
            gains=dict(PID_GAINS),
            **tustin,
        ),
        "pole_placement": Design(
            name="pole_placement",
            kind="state_feedback",
            state_names=names,
            closed_loop_poles=placement.poles,
            K=placement.K,
            law=observer_feedback(lin, K=placement.K, L=l_obs, **common),
            **tustin,
        ),
        "lqr": Design(
            name="lqr",
            kind="state_feedback",
            state_names=names,
            closed_loop_poles=lqr.poles,
            K=lqr.K,
            law=observer_law,
            **tustin,
        ),
        "servo": Design(
            name="servo",
            kind="integral_servo",
            state_names=servo_names,
            closed_loop_poles=servo.poles,
            K=servo.K,
            law=observer_feedback(lin, K=servo.K, L=l_obs, Ci=slider, **common),
            **tustin,
        ),
        "observer": Design(
            name="observer",
            kind="luenberger",
            state_names=names,
            closed_loop_poles=observer_poles(a, l_obs, c),
            L=l_obs,
            law=observer_law,
            **tustin,
        ),
        "kalman": Design(
            name="kalman",
            kind="kalman",
            state_names=names,
            closed_loop_poles=observer_poles(a, kalman.L_predictor, c),
            L=kalman.L_predictor,
            L_filter=kalman.L_filter,
            law=kalman_law,
            **tustin,
        ),
        "lqg": Design(name="lqg", kind="lqg_servo", law=lqg_law, **lqg),
        "swingup": planned,
        # the energy swing-up hands over to the LQG servo: its gains are the LQG's
        "swingup_energy": Design(
            name="swingup_energy",
            kind="energy_swingup",
            law=swingup,
            gains={
                "a_max": pump.a_max,
                "travel": pump.travel,
                "catch_angle": CATCH_ANGLE,
                "release_angle": RELEASE_ANGLE,
            },
            **lqg,
        ),
    }
