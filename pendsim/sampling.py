"""The sampling swing-up on a rig: the analytic twin as the model its rollouts run on (casadi,
compiled to machine code where there is a C compiler), put together as a
:class:`controllers.sampling.SampledSwingup`.

The model works on MuJoCo's state (``[qpos; qvel]``, relative angles), integrated by classic
Runge–Kutta with the input held (:func:`pendsim.predictive.twin_functions`). The links'
angles the cost weighs are each hinge's angle plus the hinges' before it in the chain: the
absolute angle of each link on the rigs' serial chains.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from controllers.laws import Law
from controllers.sampling import SampledSwingup
from controllers.switch import HysteresisSwitch
from pendsim import declarations
from pendsim.collocation import compiled_options
from pendsim.errors import InputError
from pendsim.linearization import linearize_rig
from pendsim.params import RigParams
from pendsim.predictive import SUBSTEP, mpc_grid, numpy_steps, twin_functions
from pendsim.rig import Rig
from pendsim.tracking import catch_region


def _hinges(rig: Rig) -> list[int]:
    # the hinges' indices in MuJoCo's joint order
    return [i for i, j in enumerate(rig.joints) if j.kind == "hinge"]


def links(rig: Rig) -> np.ndarray:
    """``(hinges, 2n)``: each link's absolute angle from MuJoCo's state, its hinge's angle
    and the hinges' before it."""
    n = len(rig.joints)
    hinges = _hinges(rig)
    matrix = np.zeros((len(hinges), 2 * n))
    for row, i in enumerate(hinges):
        matrix[row, [h for h in hinges if h <= i]] = 1.0
    return matrix


def energy_gap(rig: Rig, goal: str, params: RigParams | None = None) -> Callable:
    """``gap(x (..., 2n))`` on MuJoCo's states: the twin's energy less that of equilibrium
    ``goal``, over ``goal``'s less the lowest of the rig's equilibria (the energy a swing-up
    from rest adds): 0 at the goal, −1 at rest.

    Raises:
        InputError: a goal that is the rig's lowest equilibrium (no energy to add).
    """
    twin = rig.analytic_model(params)
    matrix = np.asarray(rig.report_map.matrix, dtype=float)

    def energy(states: np.ndarray) -> np.ndarray:
        return twin.energy(np.asarray(states, dtype=float) @ matrix.T)

    top = float(energy(rig.equilibrium_state(goal)))  # an unknown goal fails here, naming all
    levels = {name: float(energy(rig.equilibrium_state(name))) for name in rig.equilibria}
    rest = min(levels.values())
    if not top > rest:
        raise InputError(
            f"goal {goal!r} is the rig's lowest equilibrium ({', '.join(levels)}): a swing-up "
            "adds no energy to reach it; expected a goal above rest"
        )
    return lambda states: (energy(states) - top) / (top - rest)


def balance_guide(
    rig: Rig, goal: str, functions, step: float, weights: tuple[np.ndarray, float]
) -> Callable:
    """``guide(x (2n,))``: the inputs ``(H,)`` of the discrete LQR about equilibrium ``goal``
    (``weights``: ``Q`` on MuJoCo's state and ``R``) designed for one MPC step of ``step`` s on
    the twin (``functions``: :func:`pendsim.predictive.twin_functions`' four), each clipped
    to the limit, along the twin in closed loop from ``x`` (about the goal turned by ``x``'s
    whole turns on each hinge)."""
    import casadi as ca

    from controllers.design import dlqr

    target = np.asarray(rig.equilibrium_state(goal), dtype=float)
    n = len(target)
    _, slopes, _, looped = functions
    count = int(slopes.size2_out(1))  # the horizon, one B column per step
    x0, stacked = ca.MX.sym("x0", n), ca.MX.sym("p", 2 * n + 1, count)
    closed = ca.Function("guided", [x0, stacked], looped(x0, stacked), compiled_options())
    a, b = (np.asarray(m) for m in slopes(np.tile(target[:, None], count), np.zeros((1, count))))
    gain = dlqr(a[:, :n], b[:, :1], weights[0], [[weights[1]]], dt=step).K.ravel()
    hinges = _hinges(rig)

    def guide(x: np.ndarray) -> np.ndarray:
        about = target.copy()
        about[hinges] += 2 * np.pi * np.round((x[hinges] - target[hinges]) / (2 * np.pi))
        steps = np.concatenate([[0.0], gain, about])
        _, inputs = closed(x, np.tile(steps[:, None], count))
        return np.asarray(inputs).ravel()

    return guide


def sampled_swingup(
    rig: Rig,
    *,
    goal: str,
    step: float,
    horizon: float,
    samples: int,
    spread: float,
    temperature: float,
    params: RigParams | None = None,
    substep: float = SUBSTEP,
    colored: float = 0.0,
    correlation: float = 0.05,
    guide_weights: tuple[np.ndarray, float] | None = None,
    **weights: Any,
) -> SampledSwingup:
    """MPPI towards equilibrium ``goal`` on ``rig``: MPC steps of ``step`` s (a whole number
    of control periods), ``horizon`` s ahead (a whole number of steps), ``samples`` input
    sequences of σ ``spread`` (the input's unit; a share ``colored`` of them correlated over
    ``correlation`` s) weighed at ``temperature``; the model the twin of ``params`` (default
    documented), in Runge–Kutta substeps of at most ``substep`` s; ``weights``: the cost's
    (:class:`controllers.sampling.SampledSwingup`'s ``angle``, ``rate``, ``near``,
    ``terminal``, ``effort``, ``miss``, ``up``, ``spin``, ``energy``, ``catch_rate``,
    ``link_weights``; the energy the twin's, :func:`energy_gap`); ``guide_weights``: ``(Q on
    MuJoCo's state, R)`` of an LQR whose closed loop on the twin is tried near the goal
    (:func:`balance_guide`; None: none).

    Raises:
        InputError: a step that is not a whole number of control periods, or a horizon that
            is not a positive whole number of steps.
    """
    import casadi as ca

    params = rig.Params() if params is None else params
    every, count = mpc_grid(rig, step, horizon)
    lin = linearize_rig(rig, at=goal, params=params)
    functions = twin_functions(rig, params, step, count, substep=substep)
    advance = functions[0]
    n = 2 * len(rig.joints)
    x0, u = ca.MX.sym("x0", n), ca.MX.sym("u", 1, count * int(samples))
    along = advance.mapaccum("along", count).map(int(samples))
    rolled = ca.Function("rollouts", [x0, u], [along(x0, u)], compiled_options())

    def rollouts(start: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        k, h = inputs.shape
        if (k, h) != (int(samples), count):  # the function is built for one shape
            raise InputError(f"rollouts take ({samples}, {count}) inputs; got {inputs.shape}")
        states = np.asarray(rolled(start, inputs.reshape(1, k * h)))  # (n, K·H)
        states = states.reshape(n, k, h).transpose(1, 2, 0)
        return np.concatenate([np.broadcast_to(start, (k, 1, n)), states], axis=1)

    advanced, predicted = numpy_steps(lambda: functions)

    hinges = _hinges(rig)
    return SampledSwingup(
        dt=rig.control_period,
        signals=lin.signals,
        every=every,
        horizon=count,
        samples=int(samples),
        spread=float(spread),
        temperature=float(temperature),
        u_max=float(params.u_max),
        C=np.asarray(lin.C, dtype=float),
        goal=np.asarray(rig.equilibrium_state(goal), dtype=float),
        links=links(rig),
        rates=tuple(len(rig.joints) + i for i in hinges),
        rollouts=rollouts,
        advance=advanced,
        predict=predicted,
        colored=float(colored),
        correlation=float(correlation),
        energy_gap=energy_gap(rig, goal, params) if weights.get("energy") else None,
        guide=None
        if guide_weights is None
        else balance_guide(rig, goal, functions, step, guide_weights),
        **weights,
    )


def sampled_switch(
    rig: Rig, spec: declarations.SampledSwingup, balance: Law, *, params: RigParams
) -> tuple[HysteresisSwitch, dict]:
    """``spec``'s law on ``params`` (:func:`sampled_swingup`), caught by ``balance`` once
    every pendulum encoder reads within ``spec.catch`` rad of the goal and the rates are
    within the law's ``catch_rate`` (handed back beyond ``spec.release``), and the figures a
    design reports of it."""
    law = sampled_swingup(
        rig,
        goal=spec.goal,
        step=spec.step,
        horizon=spec.horizon,
        samples=spec.samples,
        spread=spec.spread,
        temperature=spec.temperature,
        params=params,
        substep=spec.substep,
        colored=spec.colored,
        correlation=spec.correlation,
        guide_weights=_balance_weights(rig, spec) if spec.guided else None,
        link_weights=spec.link_weights,
        **dict(spec.weights),
    )
    region = catch_region(rig, spec.goal, spec.catch, spec.release, states=True)
    switch = HysteresisSwitch(first=law, second=balance, region=region, arrived=law.arrived)
    figures = {
        "mpc_step": law.every * law.dt,
        "mpc_horizon": law.horizon * law.every * law.dt,
        "latency": law.latency,
        "samples": law.samples,
        "spread": law.spread,
        "temperature": law.temperature,
        "colored": law.colored,
        "catch_angle": spec.catch,
        "release_angle": spec.release,
    }
    return switch, figures


def _balance_weights(rig: Rig, spec: declarations.SampledSwingup) -> tuple[np.ndarray, float]:
    # the balance design's LQR weights on MuJoCo's state
    balance = next(d for d in rig.designs if d.name == spec.balance)
    gain = getattr(balance, "gain", None)
    if not isinstance(gain, declarations.LQR):
        raise InputError(
            f"{rig.name}: design {spec.name!r} is guided by its balance design's LQR; "
            f"{spec.balance!r} has {type(gain).__name__}"
        )
    return rig.report_weights(np.diag(gain.q)), float(gain.r)


__all__ = ["balance_guide", "energy_gap", "links", "sampled_swingup", "sampled_switch"]
