"""Plans on the MuJoCo rigs: following one with time-varying LQR on a time-varying Kalman
filter from MuJoCo's own linearisation along it (:func:`trajectory_tracker`), handing the run
over to a balance law (:func:`catch_region`, :func:`armed_at`, :func:`planned_switch`), and
the check that a plan holds on MuJoCo (:func:`check_on_mujoco`). The arithmetic is in
:mod:`controllers.tracking`; the swing-up designs that follow a shipped plan are built in
:mod:`pendsim.designs`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.angles import wrap_angle
from controllers.laws import Law, Signals
from controllers.switch import CatchRegion, HysteresisSwitch
from controllers.tracking import TrajectoryTracker, tv_kalman, tvlqr
from pendsim.declarations import PlannedSwingup, Tracking
from pendsim.errors import InputError
from pendsim.linearization import linearize, linearize_along
from pendsim.params import RigParams
from pendsim.planning import Plan
from pendsim.rig import Rig
from pendsim.simulate import simulate

# How far from the plan's start a run may begin, as the tracking filter first believes it
# (one standard deviation, rad or m, and per second): a dm_control episode starts within 0.02.
START_SPREAD = 0.05
EXACT = 1e-6  # the standard deviation the filter gives a reading that is exact (no rounding)


def trajectory_tracker(
    rig: Rig,
    route: Plan,
    *,
    params: RigParams | None = None,
    tracking: Tracking | None = None,
    along: TrackingAlong | None = None,
) -> TrajectoryTracker:
    """The :class:`~controllers.tracking.TrajectoryTracker` of plan ``route`` on ``rig``:
    gains and filter from MuJoCo's own sampled linearisation at every sample of the plan (on
    ``params``, default documented); ``tracking`` defaults to the rig's declared one;
    ``along``: the plan's arrays (:func:`tracking_along`) where they are in hand."""
    params = rig.Params() if params is None else params
    if along is None:
        along = tracking_along(rig, route, params=params, tracking=tracking)
    return TrajectoryTracker(
        dt=rig.control_period,
        signals=along.signals,
        states=route.states,
        inputs=route.inputs[:, None],
        A=along.A,
        B=along.B,
        C=along.C,
        gains=along.gains,
        filters=along.filters,
        u_max=float(params.u_max),
    )


@dataclass(frozen=True)
class TrackingAlong:
    """A plan's tracking arrays on MuJoCo: the sampled linearisation ``A (K+1, n, n)``,
    ``B (K+1, n, 1)`` at every sample, the time-varying LQR ``gains (K+1, 1, n)`` and its
    cost-to-go ``costs (K+1, n, n)``, the Kalman ``filters (K+1, n, p)``, the readings'
    ``C (p, n)``, ``signals`` and the variances ``noise (p,)`` the filters take them to have,
    and the weights per sample ``Q (n, n)`` (MuJoCo's state), ``R``."""

    A: np.ndarray
    B: np.ndarray
    gains: np.ndarray
    costs: np.ndarray
    filters: np.ndarray
    C: np.ndarray
    signals: Signals
    Q: np.ndarray
    R: float
    noise: np.ndarray


def tracking_along(
    rig: Rig,
    route: Plan,
    *,
    params: RigParams | None = None,
    tracking: Tracking | None = None,
) -> TrackingAlong:
    """The arrays :func:`trajectory_tracker` builds its law from (see :class:`TrackingAlong`)."""
    params = rig.Params() if params is None else params
    tracking = rig.tracking if tracking is None else tracking
    if tracking is None:
        raise InputError(f"{rig.name} declares no tracking for its plans")
    model = rig.build_model(params)
    dt = rig.control_period
    if abs(route.dt - dt) > 1e-12:
        raise InputError(
            f"plan {route.spec.name!r} is sampled at {route.dt} s; the rig runs at {dt} s"
        )
    a, b = linearize_along(model, route.states, route.inputs[:, None], dt=dt)
    q = rig.report_weights(np.diag(tracking.q_report))
    gains, costs = tvlqr(a, b, q, np.array([[tracking.r_weight]]))
    lin = linearize(model, route.states[-1], np.zeros(1))
    steps = rig.encoder_resolutions(params)
    n = a.shape[1]
    # a sensor read exactly (step 0) is trusted to 1e-6 of its unit; a measured rate to no
    # better than the declared rate noise
    variances = np.array(
        [
            max(
                steps[s] ** 2 / 12,
                EXACT**2,
                tracking.rate_noise**2 if s in rig.rate_sensors else 0.0,
            )
            for s in lin.output_names
        ]
    )
    start = START_SPREAD**2 * np.eye(n)
    # the model's error on each rate (the states named <joint>_dot)
    rated = {f"{j.name}_dot" for j in rig.joints}
    error = [(tracking.model_noise * dt) ** 2 if s in rated else 0.0 for s in lin.state_names]
    drift = 1e-10 * np.eye(n) + np.diag(error)
    filters = tv_kalman(a, b, lin.C, tracking.input_noise**2, drift, np.diag(variances), start)
    return TrackingAlong(
        A=a,
        B=b,
        gains=gains,
        costs=costs,
        filters=filters,
        C=lin.C,
        signals=lin.signals,
        Q=q,
        R=float(tracking.r_weight),
        noise=variances,
    )


# s: a planned swing-up's catch is armed this long before the plan enters the catch zone
CATCH_LEAD = 0.2


def catch_region(rig: Rig, goal: str, catch: float, release: float, *, states: bool) -> CatchRegion:
    """Where a swing-up hands over: every pendulum encoder within ``catch`` rad of ``goal``
    (handed back beyond ``release``), angles wrapped; ``states``: the estimates move with the
    readings' whole turns."""
    x_goal = rig.equilibrium_state(goal)
    sensors = tuple(j.sensor for j in rig.pendulum_joints)
    centre = tuple(float(x_goal[rig.joint_names.index(j.name)]) for j in rig.pendulum_joints)
    return CatchRegion(
        outputs=sensors,
        center=centre,
        catch=(catch,) * len(sensors),
        release=(release,) * len(sensors),
        wrap=(True,) * len(sensors),
        states=tuple(j.name for j in rig.pendulum_joints) if states else (),
    )


def armed_at(rig: Rig, route: Plan, region: CatchRegion, catch: float) -> float:
    """The time a catch is armed: CATCH_LEAD s before ``route`` enters the catch zone for good,
    so a fast pass through the zone on the way up is not caught."""
    columns = [rig.joint_names.index(j.name) for j in rig.pendulum_joints]
    outside = np.any(
        np.abs(wrap_angle(route.states[:, columns] - np.array(region.center))) >= catch,
        axis=1,
    )
    entered = float(route.time[np.flatnonzero(outside)[-1] + 1]) if outside.any() else 0.0
    return max(entered - CATCH_LEAD, 0.0)


def planned_switch(
    rig: Rig,
    spec: PlannedSwingup,
    route: Plan,
    balance: Law,
    *,
    params: RigParams,
    along: TrackingAlong | None = None,
) -> HysteresisSwitch:
    """Plan ``route`` followed by the rig's tracking on ``params`` and caught by ``balance``
    as ``spec`` says (its catch and release angles): the law of a planned swing-up."""
    region = catch_region(rig, route.spec.goal, spec.catch, spec.release, states=True)
    return HysteresisSwitch(
        first=trajectory_tracker(rig, route, params=params, along=along),
        second=balance,
        region=region,
        catch_after=armed_at(rig, route, region, spec.catch),
    )


GOAL_BAND = 0.05  # rad: every pendulum joint within this of the goal counts as arrived
HOLD = 2.0  # s: and stays there this long


def check_on_mujoco(
    rig: Rig,
    route: Plan,
    *,
    params: RigParams | None = None,
    band: float = GOAL_BAND,
    hold: float = HOLD,
    seed: int = 0,
) -> dict:
    """Run the plan on the MuJoCo rig with its tracking feedback (time-varying LQR and
    Kalman filter on the quantised encoders, the rig's ``TRACKING``; the goal held on the
    last gains after the plan) for the horizon plus ``hold`` seconds.

    Returns ``reached`` (every pendulum joint inside ``band`` rad of the goal from
    ``arrived`` seconds to the end, at least ``hold`` seconds), ``arrived``, ``final_error``
    (rad), ``peak_input`` and, on a cart rig, ``largest_cart`` (m).
    """
    tracker = trajectory_tracker(rig, route, params=params)
    model = rig.build_model(params)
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
