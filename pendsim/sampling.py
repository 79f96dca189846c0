"""The sampling swing-up on a rig: the analytic twin as the model its rollouts run on (casadi,
compiled to machine code where there is a C compiler), put together as a
:class:`controllers.sampling.SampledSwingup`.

The model works on MuJoCo's state (``[qpos; qvel]``, relative angles), integrated by classic
Runge–Kutta with the input held (:func:`pendsim.predictive.twin_functions`). The links'
angles the cost weighs are each hinge's angle plus the hinges' before it in the chain: the
absolute angle of each link on the rigs' serial chains.
"""

from __future__ import annotations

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


def links(rig: Rig) -> np.ndarray:
    """``(hinges, 2n)``: each link's absolute angle from MuJoCo's state, its hinge's angle
    and the hinges' before it."""
    n = len(rig.joints)
    hinges = [i for i, j in enumerate(rig.joints) if j.kind == "hinge"]
    matrix = np.zeros((len(hinges), 2 * n))
    for row, i in enumerate(hinges):
        matrix[row, [h for h in hinges if h <= i]] = 1.0
    return matrix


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
    **weights: Any,
) -> SampledSwingup:
    """MPPI towards equilibrium ``goal`` on ``rig``: MPC steps of ``step`` s (a whole number
    of control periods), ``horizon`` s ahead (a whole number of steps), ``samples`` input
    sequences of σ ``spread`` (the input's unit; a share ``colored`` of them correlated over
    ``correlation`` s) weighed at ``temperature``; the model the twin of ``params`` (default
    documented), in Runge–Kutta substeps of at most ``substep`` s; ``weights``: the cost's
    (:class:`controllers.sampling.SampledSwingup`'s ``angle``, ``rate``, ``near``,
    ``terminal``, ``effort``, ``miss``, ``up``, ``spin``, ``catch_rate``, ``link_weights``).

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

    hinges = [i for i, j in enumerate(rig.joints) if j.kind == "hinge"]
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


__all__ = ["links", "sampled_swingup", "sampled_switch"]
