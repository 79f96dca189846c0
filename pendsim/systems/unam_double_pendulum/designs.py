"""The thesis's designs about up–up: pole placement (Ackermann) and a full-order observer on
both encoders, continuous, and digital (ZOH at 5 ms, poles mapped by e^(p·T)). pendsim's own:
LQR with the same observer about the two other unstable equilibria (down–up, up–down), and
the swing-ups from hanging along the shipped plans (time-varying LQR and Kalman filter),
caught by those balance designs."""

from __future__ import annotations

import numpy as np

import controllers as ctl
from pendsim.designs import (
    Design,
    observer_feedback,
    observer_poles,
    report_weights,
)
from pendsim.linearization import linearize_system
from pendsim.planning import PlanSpec
from pendsim.systems import unam_double_pendulum
from pendsim.systems.unam_double_pendulum.params import Params
from pendsim.tracking import Tracking, planned_swingup

CONTROLLER_POLES = (-5 + 1j, -5 - 1j, -14.0, -15.0)
OBSERVER_POLES = (-95.0, -96.0, -97.0, -98.0)


# The swing-ups from hanging (shipped in plans/, solved by scripts/generate_plans.py): 3 s
# each, the input held over 25 ms (five control periods).
PLANS = (
    PlanSpec(start="down_down", goal="up_up", horizon=3.0, interval=0.025),
    PlanSpec(start="down_down", goal="down_up", horizon=3.0, interval=0.025),
    PlanSpec(start="down_down", goal="up_down", horizon=3.0, interval=0.025),
)


# LQR about down–up and up–down, on the thesis's state (θ1, θ̇1, θ2, θ̇2), the observer's
# poles as above
BALANCE_Q = np.diag([10.0, 0.1, 10.0, 0.1])
BALANCE_R = 0.1
# Tracking the plans: time-varying LQR on the same state, the filter's input noise (V, one
# standard deviation: what the twin's drive law may be off by); caught inside 0.15 rad of
# the goal on both encoders, handed back beyond 0.5 rad.
TRACKING = Tracking(q_report=(10.0, 0.1, 10.0, 0.1), r_weight=0.1, input_noise=1.0)
CATCH_ANGLE, RELEASE_ANGLE = 0.15, 0.5
SWINGUPS = {"swingup": "up_up", "swingup_down_up": "down_up", "swingup_up_down": "up_down"}


def _balance(at: str, params: Params) -> tuple[Design, object]:
    dt = unam_double_pendulum.RIG.control_period
    lin = linearize_system(unam_double_pendulum, at=at, params=params, dt=dt)
    q = report_weights(unam_double_pendulum, BALANCE_Q)
    lqr = ctl.dlqr(lin.A, lin.B, q, [[BALANCE_R]], dt=dt)
    l_d = ctl.luenberger(lin.A, lin.C, ctl.map_poles(OBSERVER_POLES, dt=dt))
    law = observer_feedback(lin, K=lqr.K, L=l_d, u_max=params.u_max)
    design = Design(
        name=f"lqr_{at}",
        kind="observer_feedback",
        state_names=lin.state_names,
        dt=dt,
        discretization="zoh",
        closed_loop_poles=np.concatenate([lqr.poles, observer_poles(lin.A, l_d, lin.C)]),
        K=lqr.K,
        L=l_d,
        law=law,
    )
    return design, law


def designs(params: Params | None = None) -> dict[str, Design]:
    """The thesis's four designs, the two balance designs and the three swing-ups, on
    ``params`` (default: the documented values)."""
    params = Params() if params is None else params
    found = _thesis(params)
    balance = {"up_up": found["pole_placement_digital"].law}
    for at in ("down_up", "up_down"):
        design, balance[at] = _balance(at, params)
        found[design.name] = design
    for name, goal in SWINGUPS.items():
        _, found[name] = planned_swingup(
            unam_double_pendulum,
            name=name,
            plan=f"down_down-{goal}",
            balance=balance[goal],
            params=params,
            catch=CATCH_ANGLE,
            release=RELEASE_ANGLE,
        )
    return found


def _thesis(params: Params) -> dict[str, Design]:
    dt = unam_double_pendulum.RIG.control_period
    lin_c = linearize_system(unam_double_pendulum, at="up_up", params=params)
    lin_d = linearize_system(unam_double_pendulum, at="up_up", params=params, dt=dt)
    names = lin_c.state_names
    k_c = ctl.acker(lin_c.A, lin_c.B, CONTROLLER_POLES)
    l_c = ctl.luenberger(lin_c.A, lin_c.C, OBSERVER_POLES)
    k_d = ctl.acker(lin_d.A, lin_d.B, ctl.map_poles(CONTROLLER_POLES, dt=dt), dt=dt)
    l_d = ctl.luenberger(lin_d.A, lin_d.C, ctl.map_poles(OBSERVER_POLES, dt=dt))
    law = observer_feedback(lin_d, K=k_d.K, L=l_d, u_max=params.u_max)
    continuous = {"state_names": names, "dt": None, "discretization": None}
    digital = {"state_names": names, "dt": dt, "discretization": "zoh", "law": law}
    return {
        "pole_placement": Design(
            name="pole_placement",
            kind="state_feedback",
            closed_loop_poles=k_c.poles,
            K=k_c.K,
            **continuous,
        ),
        "observer": Design(
            name="observer",
            kind="luenberger",
            closed_loop_poles=observer_poles(lin_c.A, l_c, lin_c.C),
            L=l_c,
            **continuous,
        ),
        "pole_placement_digital": Design(
            name="pole_placement_digital",
            kind="state_feedback",
            closed_loop_poles=k_d.poles,
            K=k_d.K,
            **digital,
        ),
        "observer_digital": Design(
            name="observer_digital",
            kind="luenberger",
            closed_loop_poles=observer_poles(lin_d.A, l_d, lin_d.C),
            L=l_d,
            **digital,
        ),
    }
