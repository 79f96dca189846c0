"""The thesis's designs about up–up: pole placement (Ackermann) and a full-order observer on
both encoders, continuous, and digital (ZOH at 5 ms, poles mapped by e^(p·T))."""

from __future__ import annotations

import controllers as ctl
from pendsim.designs import Design, observer_feedback, observer_poles
from pendsim.linearization import linearize_system
from pendsim.systems import unam_double_pendulum
from pendsim.systems.unam_double_pendulum.params import Params

CONTROLLER_POLES = (-5 + 1j, -5 - 1j, -14.0, -15.0)
OBSERVER_POLES = (-95.0, -96.0, -97.0, -98.0)


def designs(params: Params | None = None) -> dict[str, Design]:
    """The four designs, on ``params`` (default: the documented values)."""
    params = Params() if params is None else params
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
