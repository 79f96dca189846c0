"""Plans on the MuJoCo rigs: following one with time-varying LQR on a time-varying Kalman
filter from MuJoCo's own linearisation along it (:func:`trajectory_tracker`), the swing-up
designs that follow a shipped plan and hand over to a balance design
(:func:`planned_swingup`), and the check that a plan holds on MuJoCo
(:func:`check_on_mujoco`). The arithmetic is in :mod:`controllers.tracking`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from controllers.angles import wrap_angle
from controllers.observer import ObserverFeedback
from controllers.switch import CatchRegion, HysteresisSwitch
from controllers.tracking import TrajectoryTracker, tv_kalman, tvlqr
from pendsim import systems
from pendsim.designs import Design, law_signals, report_weights
from pendsim.errors import InputError
from pendsim.linearization import linearize, linearize_along
from pendsim.planning import Plan, read_plan
from pendsim.simulate import simulate

# How far from the plan's start a run may begin, as the tracking filter first believes it
# (one standard deviation, rad or m, and per second): a dm_control episode starts within 0.02.
START_SPREAD = 0.05


@dataclass(frozen=True, kw_only=True)
class Tracking:
    """How a rig follows its plans (each rig's ``designs.TRACKING``): time-varying LQR with
    weights ``q_report`` (the diagonal, on the report's state) and ``r_weight`` on the input,
    on a time-varying Kalman filter whose process noise is an input error of standard
    deviation ``input_noise`` (the input's unit) and whose measurement noise is the
    encoders' rounding (a variance of one count²/12)."""

    q_report: tuple[float, ...]
    r_weight: float
    input_noise: float


def trajectory_tracker(
    module: ModuleType,
    route: Plan,
    *,
    params: object | None = None,
    tracking: Tracking | None = None,
) -> TrajectoryTracker:
    """The :class:`~controllers.tracking.TrajectoryTracker` of plan ``route`` on ``module``'s
    rig: gains and filter from MuJoCo's own sampled linearisation at every sample of the plan
    (on ``params``, default documented); ``tracking`` defaults to the rig's."""
    rig = module.RIG
    params = module.Params() if params is None else params
    if tracking is None:
        tracking = importlib.import_module(f"{module.__name__}.designs").TRACKING
    model = module.build_model(params)
    dt = rig.control_period
    if abs(route.dt - dt) > 1e-12:
        raise InputError(
            f"plan {route.spec.name!r} is sampled at {route.dt} s; the rig runs at {dt} s"
        )
    a, b = linearize_along(model, route.states, route.inputs[:, None], dt=dt)
    q = report_weights(module, np.diag(tracking.q_report))
    gains, _ = tvlqr(a, b, q, [[tracking.r_weight]])
    lin = linearize(model, route.states[-1], np.zeros(1))
    steps = module.encoder_resolutions(params)
    n = a.shape[1]
    counts = np.array([steps[s] ** 2 for s in lin.output_names])
    start = START_SPREAD**2 * np.eye(n)
    filters = tv_kalman(
        a, b, lin.C, tracking.input_noise**2, 1e-10 * np.eye(n), np.diag(counts / 12), start
    )
    return TrajectoryTracker(
        dt=dt,
        signals=law_signals(lin),
        states=route.states,
        inputs=route.inputs[:, None],
        A=a,
        B=b,
        C=lin.C,
        gains=gains,
        filters=filters,
        u_max=float(params.u_max),
    )


def planned_swingup(
    module: ModuleType,
    *,
    name: str,
    plan: str,
    balance: ObserverFeedback,
    params: object,
    catch: float,
    release: float,
    catch_lead: float = 0.2,
) -> tuple[HysteresisSwitch, Design]:
    """A swing-up along the shipped plan ``plan``, tracked as the rig's ``TRACKING`` says
    (:func:`trajectory_tracker`), caught by ``balance``.

    It hands over to ``balance`` once every pendulum encoder reads within ``catch`` (rad) of
    the goal, and takes the run back beyond ``release`` (the tracker then holds the goal on
    its last gains). The catch is armed ``catch_lead`` seconds before the plan itself enters
    the catch zone for good, so a fast pass through the zone on the way up is not caught.
    """
    rig = module.RIG
    route = read_plan(rig.name, plan)
    tracker = trajectory_tracker(module, route, params=params)
    goal = systems.equilibrium_state(module, route.spec.goal)
    sensors = tuple(j.sensor for j in rig.pendulum_joints)
    columns = [rig.joint_names.index(j.name) for j in rig.pendulum_joints]
    centre = tuple(float(goal[c]) for c in columns)
    outside = np.any(np.abs(wrap_angle(route.states[:, columns] - centre)) >= catch, axis=1)
    entered = float(route.time[np.flatnonzero(outside)[-1] + 1]) if outside.any() else 0.0
    switch = HysteresisSwitch(
        catch_after=max(entered - catch_lead, 0.0),
        first=tracker,
        second=balance,
        region=CatchRegion(
            outputs=sensors,
            center=centre,
            catch=(catch,) * len(sensors),
            release=(release,) * len(sensors),
            wrap=(True,) * len(sensors),
            states=tuple(j.name for j in rig.pendulum_joints),
        ),
    )
    last_a, last_b, last_k = tracker.A[-1], tracker.B[-1], tracker.gains[-1]
    design = Design(
        name=name,
        kind="planned_swingup",
        state_names=tracker.signals.estimates,
        dt=rig.control_period,
        discretization="zoh",
        closed_loop_poles=np.linalg.eigvals(last_a - last_b @ last_k),
        K=tracker.gains[0],
        law=switch,
        gains={
            "horizon": float(route.spec.horizon),
            "samples": len(route.time),
            "catch_angle": catch,
            "catch_after": switch.catch_after,
            "release_angle": release,
            "peak_planned_input": float(np.max(np.abs(route.inputs))),
        },
    )
    return switch, design


GOAL_BAND = 0.05  # rad: every pendulum joint within this of the goal counts as arrived
HOLD = 2.0  # s: and stays there this long


def check_on_mujoco(
    route: Plan, *, params=None, band: float = GOAL_BAND, hold: float = HOLD, seed: int = 0
) -> dict:
    """Run the plan on the MuJoCo rig with its tracking feedback (time-varying LQR and
    Kalman filter on the quantised encoders, the rig's ``TRACKING``; the goal held on the
    last gains after the plan) for the horizon plus ``hold`` seconds.

    Returns ``reached`` (every pendulum joint inside ``band`` rad of the goal from
    ``arrived`` seconds to the end, at least ``hold`` seconds), ``arrived``, ``final_error``
    (rad), ``peak_input`` and, on a cart rig, ``largest_cart`` (m).
    """

    module = systems.get(route.system)
    rig = module.RIG
    tracker = trajectory_tracker(module, route, params=params)
    model = module.build_model(params)
    run = simulate(model, tracker, route.states[0], duration=route.spec.horizon + hold, seed=seed)
    goal = route.states[-1]
    errors = np.array(
        [
            np.abs(wrap_angle(run[j.name] - goal[rig.joint_names.index(j.name)]))
            for j in rig.pendulum_joints
        ]
    ).max(axis=0)
    outside = np.flatnonzero(errors > band)
    arrived = (
        0.0 if outside.size == 0 else float(run["time"][min(outside[-1] + 1, len(errors) - 1)])
    )
    reached = bool(errors[-1] <= band and run["time"][-1] - arrived >= hold - 1e-9)
    figures = {
        "reached": reached,
        "arrived": arrived if reached else None,
        "final_error": float(errors[-1]),
        "peak_input": float(np.max(np.abs(run["u"]))),
    }
    if rig.cart is not None:
        figures["largest_cart"] = float(np.max(np.abs(run[rig.cart.name])))
    return figures
