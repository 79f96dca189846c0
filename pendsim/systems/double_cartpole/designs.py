"""The double cart-pole's designs: discrete LQR at 1 ms on the MuJoCo ZOH model about upright,
and a full-order observer on x, θ1 and φ. The report gives no weights; these are pendsim's."""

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
from pendsim.systems import double_cartpole
from pendsim.systems.double_cartpole.params import Params
from pendsim.tracking import Tracking, planned_swingup

# Q on (x, θ1, θ2, ẋ, θ̇1, θ̇2): the angles weigh most, the cart's position enough to come back
# to the centre of the 2 m rail, the rates a little to damp; R so that a 0.1 rad lean asks for
# well under the 20 N limit.
LQR_Q = np.diag([10.0, 100.0, 100.0, 1.0, 1.0, 1.0])
LQR_R = 0.1
# Observer poles: 4–6× faster than the slowest closed-loop modes, slow enough that 0.1 mm and
# 0.09° quantisation does not turn into large rate estimates.
OBSERVER_POLES = (-20.0, -22.0, -24.0, -26.0, -28.0, -30.0)


# The swing-up from hanging (shipped in plans/, solved by scripts/generate_plans.py): 1.5 s,
# the force held over 10 ms, the cart inside ±0.8 m of its ±1 m rail.
PLANS = (PlanSpec(start="down", goal="up", horizon=1.5, interval=0.01, x_max=0.8),)
# Tracking it: time-varying LQR on (x, θ1, θ2, ẋ, θ̇1, θ̇2), the filter's input noise 1 N;
# caught by the LQR inside 0.15 rad of upright on both encoders, handed back beyond 0.5 rad.
TRACKING = Tracking(q_report=(10.0, 10.0, 10.0, 0.1, 0.1, 0.1), r_weight=0.01, input_noise=1.0)
CATCH_ANGLE, RELEASE_ANGLE = 0.15, 0.5


def designs(params: Params | None = None) -> dict[str, Design]:
    """LQR and its observer, and the swing-up along the shipped plan caught by them, on
    ``params`` (default: the documented values)."""
    params = Params() if params is None else params
    dt = double_cartpole.RIG.control_period
    lin = linearize_system(double_cartpole, at="up", params=params, dt=dt)
    names = lin.state_names
    lqr = ctl.dlqr(lin.A, lin.B, report_weights(double_cartpole, LQR_Q), [[LQR_R]], dt=dt)
    l_obs = ctl.luenberger(lin.A, lin.C, ctl.map_poles(OBSERVER_POLES, dt=dt))
    law = observer_feedback(lin, K=lqr.K, L=l_obs, u_max=params.u_max)
    zoh = {"state_names": names, "dt": dt, "discretization": "zoh", "law": law}
    _, swingup = planned_swingup(
        double_cartpole,
        name="swingup",
        plan="down-up",
        balance=law,
        params=params,
        catch=CATCH_ANGLE,
        release=RELEASE_ANGLE,
    )
    return {
        "swingup": swingup,
        "lqr": Design(
            name="lqr", kind="state_feedback", closed_loop_poles=lqr.poles, K=lqr.K, **zoh
        ),
        "observer": Design(
            name="observer",
            kind="luenberger",
            closed_loop_poles=observer_poles(lin.A, l_obs, lin.C),
            L=l_obs,
            **zoh,
        ),
    }
