"""The re-planning swing-up on a rig: the analytic twin as the MPC's model (casadi), the
shipped plan and its tracking arrays on MuJoCo, put together as a
:class:`controllers.predictive.PredictiveSwingup`.

The model's functions work on MuJoCo's state (``[qpos; qvel]``, relative angles): the twin's
rate in the report's coordinates is carried over by the rig's report map (a constant matrix).
It is integrated by classic Runge–Kutta with the input held, in substeps short enough for the
twin's fastest mode (``h·|λ| ≤`` :data:`RK4_REACH` at the plan's start and goal: the cart-pole's
belt drive, a pole near −536 /s, takes four substeps per 10 ms MPC step).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import scipy.linalg

from controllers.age import ReadingAge
from controllers.laws import Law
from controllers.predictive import REJOINS, PredictiveSwingup
from pendsim.collocation import casadi_dynamics
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.planning import Plan, mirror_symmetric
from pendsim.rig import Rig
from pendsim.tracking import TrackingAlong, tracking_along

# RK4's stability region reaches −2.79 on the real axis; a margin below it keeps the step's
# error on the fastest mode small as well (at h·λ = −1.5 RK4's factor is 0.27 against e^−1.5 =
# 0.22).
RK4_REACH = 1.5
# and no substep longer than this, s: the swings' fastest rates (~15 rad/s) turn 0.07 rad in
# it, where RK4's local error is ~1e-6 of the state
SUBSTEP = 0.005
RAIL_MARGIN = 0.01  # m: by default the MPC keeps a cart this far inside the rail's ends
# The readings' age, found on line (controllers.age): the age in use moves to a candidate
# whose score is under a twentieth of its own (on the pendubot's twin a true age fits to
# round-off, a first-order lag of the input at best to 0.28 of fresh: docs/swingups.md), and
# the scores keep every sample (an age is the rig's; scores that forget within a torque
# pulse's width are fooled by the law's answer to it).
AGE_MARGIN = 0.05
AGE_MEMORY = math.inf  # s


def twin_functions(
    rig: Rig, params: RigParams, step: float, horizon: int, *, substep: float = SUBSTEP
):
    """The twin on MuJoCo's state as casadi functions (Runge–Kutta substeps of at most
    ``substep`` s, more where the twin's fastest mode needs them): ``advance(x, u)`` one
    ``step`` with ``u`` held, ``slopes(x (n, H), u (1, H))`` → its Jacobians at ``H`` points, ``A``
    stacked ``(n, n·H)`` and ``B (n, H)``, ``predict(x, u)`` one control period, and
    ``closed(x0, p (2n+1, H))`` → the states after each of ``H`` steps ``(n, H)`` and their
    inputs ``(1, H)`` in closed loop, ``u_j = clip(feed_j − gain_j·(x_j − about_j), ±u_max)``
    with ``p_j = [feed_j; gain_j; about_j]``."""
    import casadi as ca

    dynamics, _ = casadi_dynamics(rig, params)
    matrix = rig.report_map.matrix
    inverse = np.linalg.inv(matrix)
    n = matrix.shape[0]
    x, u = ca.SX.sym("x", n), ca.SX.sym("u")
    rate = ca.Function("rate", [x, u], [ca.mtimes(inverse, dynamics(ca.mtimes(matrix, x), u))])
    jacobian = ca.Function("jacobian", [x, u], [ca.jacobian(rate(x, u), x)])
    fastest = max(
        float(
            np.max(np.abs(np.linalg.eigvals(np.asarray(jacobian(rig.equilibrium_state(e), 0.0)))))
        )
        for e in rig.equilibria
    )

    def integrated(length: float) -> ca.Function:
        substeps = max(1, math.ceil(length * fastest / RK4_REACH), round(length / substep))
        h, state = length / substeps, x
        for _ in range(substeps):
            k1 = rate(state, u)
            k2 = rate(state + h / 2 * k1, u)
            k3 = rate(state + h / 2 * k2, u)
            k4 = rate(state + h * k3, u)
            state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return ca.Function("advance", [x, u], [state])

    advance = integrated(step)
    predict = integrated(rig.control_period)
    slopes = ca.Function(
        "slopes", [x, u], [ca.jacobian(advance(x, u), x), ca.jacobian(advance(x, u), u)]
    )
    # one step in closed loop: u = clip(feed − gain·(x − about)), the step's parameters
    # stacked as [feed; gain; about]
    stacked = ca.SX.sym("p", 2 * n + 1)
    gain, about = stacked[1 : n + 1], stacked[n + 1 :]
    held = ca.fmin(ca.fmax(stacked[0] - ca.dot(gain, x - about), -params.u_max), params.u_max)
    looped = ca.Function("looped", [x, stacked], [advance(x, held), held])
    return advance, slopes.map(horizon), predict, looped.mapaccum(horizon)


def mpc_grid(rig: Rig, step: float, horizon: float) -> tuple[int, int]:
    """``(every, count)``: an MPC step of ``step`` s in the rig's control periods and a
    horizon of ``horizon`` s in MPC steps.

    Raises:
        InputError: a step that is not a whole number of control periods, or a horizon that
            is not a positive whole number of steps.
    """
    dt = rig.control_period
    every = _multiple(step, dt, 1, f"step must be a whole number of {dt:g} s control periods")
    count = _multiple(
        horizon, step, 1, f"horizon must be a whole number (≥ 1) of {step:g} s MPC steps"
    )
    return every, count


def numpy_steps(functions: Callable[[], Sequence]):
    """The twin's ``advance(x (n,), u)`` (one MPC step) and ``predict(x (N, n), u (N,))``
    (one control period, mapped over a batch) on numpy arrays, from the casadi functions
    ``functions()`` returns (:func:`twin_functions`' four, built when first called)."""
    maps: dict[int, object] = {}

    def advanced(x: np.ndarray, u: float) -> np.ndarray:
        return np.asarray(functions()[0](x, u)).ravel()

    def predicted(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        batch = x.shape[0]
        if batch not in maps:
            maps[batch] = functions()[2].map(batch)
        return np.asarray(maps[batch](x.T, np.asarray(u)[None, :])).T  # type: ignore[operator]

    return advanced, predicted


def _multiple(value: float, unit: float, least: int, what: str) -> int:
    # value as a whole number (>= least) of units, or InputError "<what>; got <value>"
    count = round(value / unit) if np.isfinite(value) else least - 1
    if count < least or abs(count * unit - value) > 1e-9:
        raise InputError(f"{what}; got {value}")
    return count


def predictive_swingup(
    rig: Rig,
    route: Plan,
    *,
    horizon: float,
    step: float,
    params: RigParams | None = None,
    iterations: int = 1,
    along: TrackingAlong | None = None,
    arrive_after: int | None = None,
    rejoins: float = REJOINS,
    delay: float = 0.0,
    rail_margin: float = RAIL_MARGIN,
) -> PredictiveSwingup:
    """The re-planning swing-up along plan ``route`` on ``rig``: MPC steps of ``step`` s (a
    whole number of control periods), ``horizon`` s ahead (a whole number of steps), the
    model the twin of ``params`` (default documented), the tracking the rig's declared one
    (``along``: its arrays, where they are in hand); ``arrive_after``: the plan's sample a
    catch may come from (default its end); ``rejoins``: the times a lost run may take the plan
    up before it is brought to rest (``math.inf``: no limit); ``delay``: the readings' age
    the estimator predicts across (s, whole control periods); ``rail_margin``: m the MPC keeps
    a cart inside the rail's ends (room for the plant's departure from the model). The twin's
    casadi functions are built at the first solve.

    Raises:
        InputError: a step or a delay that is not a whole number of control periods, a
            horizon that is not a positive whole number of steps, or a rail margin that leaves
            no rail.
    """
    params = rig.Params() if params is None else params
    dt = rig.control_period
    every, count = mpc_grid(rig, step, horizon)
    late = _multiple(delay, dt, 0, f"delay must be a whole number of {dt:g} s control periods")
    half = rig.rail_half_length(params) if rig.cart is not None else math.inf
    if not 0 <= rail_margin < half:  # (NaN too)
        raise InputError(
            f"rail_margin must be >= 0 m and less than the rail's half-length {half:g} m; "
            f"got {rail_margin}"
        )
    if along is None:
        along = tracking_along(rig, route, params=params)
    n = along.A.shape[1]
    built: list = []

    def functions():
        if not built:
            built.extend(twin_functions(rig, params, step, count))
        return built

    def linearised(x: np.ndarray, u: np.ndarray):
        a, b = functions()[1](np.asarray(x).T, np.asarray(u, dtype=float)[None, :])
        return np.asarray(a).reshape(n, count, n).transpose(1, 0, 2), np.asarray(b).T

    def closed(start: np.ndarray, feed: np.ndarray, gains: np.ndarray, about: np.ndarray):
        stacked = np.vstack([np.asarray(feed)[None, :], np.asarray(gains).T, about[:-1].T])
        states, inputs = functions()[3](start, stacked)
        return np.vstack([start, np.asarray(states).T]), np.asarray(inputs).ravel()

    advanced, predicted = numpy_steps(functions)
    rest_cost = scipy.linalg.solve_discrete_are(
        along.A[0], along.B[0], along.Q, np.array([[along.R]])
    )
    angles = tuple(i for i, j in enumerate(rig.joints) if j.kind == "hinge")
    _, twin = casadi_dynamics(rig, params)
    report_angles = [rig.report_map.order.index(i) for i in angles]
    start, goal = (
        rig.to_report(rig.equilibrium_state(e)) for e in (route.spec.start, route.spec.goal)
    )
    mirrored = mirror_symmetric(twin, start, goal, report_angles, params.u_max)
    pendulum = tuple(rig.joint_names.index(j.name) for j in rig.pendulum_joints)
    bound = None
    if rig.cart is not None:
        bound = (rig.joint_names.index(rig.cart.name), rig.rail_half_length(params) - rail_margin)
    return PredictiveSwingup(
        dt=dt,
        signals=along.signals,
        every=every,
        horizon=count,
        states=route.states,
        inputs=route.inputs,
        gains=along.gains,
        costs=along.costs,
        filters=along.filters,
        C=along.C,
        rest_cost=rest_cost,
        Q=along.Q,
        R=along.R,
        u_max=float(params.u_max),
        angles=angles,
        pendulum=pendulum,
        linearise=linearised,
        closed=closed,
        advance=advanced,
        predict=predicted,
        bound=bound,
        iterations=iterations,
        arrive_after=arrive_after,
        mirrored=mirrored,
        rejoins=rejoins,
        delay=late,
    )


def reading_age(
    rig: Rig, law: Law, swingup: PredictiveSwingup, along: TrackingAlong, *, longest: float
) -> ReadingAge:
    """``law`` (a swing-up on ``swingup``, its balance law after it) on readings of unknown
    age up to ``longest`` s (whole control periods), found on line with ``swingup``'s model
    (:class:`controllers.age.ReadingAge`). The readings scored are the measured rates, each
    by the variance its filters take (``along``): an input moves a rate within a period by
    ``B·dt``, an angle only by ``B·dt²/2``, far below its encoder's rounding.

    Raises:
        InputError: ``longest`` not a whole number (≥ 1) of control periods, readings that
            do not read every state (the present is predicted from them alone), or a
            swing-up that declares a known delay as well.
    """
    if swingup.delay:
        raise InputError(
            f"a reading age found on line replaces a declared delay; got delay "
            f"{swingup.delay} periods and reading_age {longest} s"
        )
    dt = rig.control_period
    what = f"reading_age must be a whole number (≥ 1) of {dt:g} s control periods"
    periods = _multiple(longest, dt, 1, what)
    c = np.asarray(along.C, dtype=float)
    if c.shape[0] != c.shape[1] or np.linalg.matrix_rank(c) < c.shape[1]:
        raise InputError(
            f"{rig.name}: an unknown reading age needs readings of every state (expected "
            f"{c.shape[1]} readings that determine the state, found {c.shape[0]} of rank "
            f"{np.linalg.matrix_rank(c)})"
        )
    rates = np.isin(along.signals.outputs, rig.rate_sensors)
    weights = np.where(rates, 1 / np.asarray(along.noise, dtype=float), 0.0)
    return ReadingAge(
        law=law,
        C=c,
        predict=swingup.predict,
        weights=weights,
        longest=periods,
        memory=AGE_MEMORY,
        margin=AGE_MARGIN,
    )


__all__ = [
    "AGE_MARGIN",
    "AGE_MEMORY",
    "RK4_REACH",
    "mpc_grid",
    "numpy_steps",
    "predictive_swingup",
    "reading_age",
    "twin_functions",
]
