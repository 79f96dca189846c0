"""Plans: minimum-effort trajectories from one named equilibrium to another, by direct
collocation on the analytic twin (casadi, IPOPT), sampled at the rig's control period.

The input is held over each collocation interval (a whole number of control periods), so the
plan is exactly what the digital controller can apply. The states are Radau IIA polynomials of
degree 5 on each interval: L-stable and stiffly accurate, so a fast mode such as the
cart-pole's belt drive (a pole near −536 /s) cannot be left unresolved by the plan while the
physics does something else. Bounds: the rig's input limit (with its drive law, back-EMF
included, as the twin models it) and, on a cart rig, the rail less a margin.

A plan is checked twice: each interval re-integrated from its start with the input held by a
stiff solver (CVODES's BDF) must land on the next knot (the ``defect`` of ``Plan.stats``);
and the MuJoCo closed loop of the plan with tracking feedback must reach the target (the
swing-up scenarios). Plans the scenarios use ship with each rig (``pendsim/rigs/<rig>/plans/``),
written by ``scripts/generate_plans.py``.
"""

from __future__ import annotations

import json
import math
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pendsim import problem_cache, rigs
from pendsim.collocation import (
    DEGREE,
    TOLERANCE,
    casadi_dynamics,
    defect,
    radau_matrices,
    sample,
    solve,
)
from pendsim.declarations import PlanSpec
from pendsim.errors import InputError
from pendsim.files import write_text
from pendsim.params import RigParams
from pendsim.rig import Rig

# How far a plan solved again may differ from the shipped one (rad, m, rad/s, m/s; the
# input's unit): IPOPT stops within 1e-9 on the collocation equations; the same problem on
# this machine solves to the same numbers, and elsewhere a different BLAS may move the last
# digits, amplified by the problem's conditioning.
PLAN_TOLERANCE = 1e-6
# A continuation's easier problems (a plan's declared stages) only lead the way to the last:
# they are solved on a coarse grid, 30 ms intervals of Radau degree 2 (a sixth of the
# unknowns of 10 ms of degree 5, and a narrower band in the KKT systems), and only the plan's
# own problem at its interval and degree. The cart-pole's plan is the same either way (to
# IPOPT's tolerance), five times sooner.
COARSE_INTERVAL, COARSE_DEGREE = 0.03, 2
_WARM_PLANS: Counter[str] = Counter()  # warm plans solved in this process, per rig


@dataclass(frozen=True)
class Plan:
    """A planned trajectory of rig ``rig`` (its name) at the control period: ``time (K+1,)``,
    MuJoCo states ``states (K+1, n)`` and the input ``inputs (K+1,)`` to hold from each sample
    (the last one is the goal's, zero); ``stats``: the solve's figures."""

    rig: str
    spec: PlanSpec
    time: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    stats: dict

    @property
    def dt(self) -> float:
        """The sample period, s."""
        return float(self.time[1] - self.time[0])


def mirror_symmetric(twin, x0, xg, angles, u_max: float) -> bool:
    """Whether a swing from ``x0`` to ``xg`` (report states) has a mirror image of the same
    cost: the twin odd under x → −x, u → −u (checked at a few seeded states; a rig with a bias
    would fail it) and start and goal their own mirrors modulo whole turns (equilibria at 0
    or π, every other state 0). The mirror of the problem x0 → target is then
    x0 → 2·x0 − target, and of a plan its states and inputs negated."""

    def own_mirror(x: np.ndarray) -> bool:  # −x is x: its angles 0 or π (mod 2π), the rest 0
        x = np.asarray(x, dtype=float)
        doubled = np.remainder(2 * x[angles] + math.pi, 2 * math.pi) - math.pi
        return bool(np.all(np.abs(doubled) < 1e-12) and np.all(np.delete(x, angles) == 0.0))

    if not (own_mirror(x0) and own_mirror(xg)):
        return False
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.uniform(-3.0, 3.0, len(x0))
        u = float(rng.uniform(-u_max, u_max))
        if not np.allclose(twin.f(-x, -u), -twin.f(x, u), rtol=1e-9, atol=1e-12):
            return False
    return True


def plan_spec(
    rig: Rig,
    start: str,
    goal: str,
    *,
    horizon: float | None = None,
    interval: float | None = None,
    x_max: float | None = None,
    label: str = "",
) -> PlanSpec:
    """The transition :func:`plan` would solve, checked: the rig's declared plan for it (the
    one labelled ``label``) where there is one, with any of ``horizon``, ``interval``,
    ``x_max`` replaced.

    Raises:
        InputError: an unknown equilibrium or label, or a horizon or interval that is not a
            whole number of control periods and intervals.
    """
    for name in (start, goal):
        rig.equilibrium_state(name)  # an unknown one fails here, listing the rig's
    if start == goal:
        raise InputError(f"start and goal are both {start!r}; a plan needs two equilibria")
    known = rig.plan_spec(start, goal, label)
    if label and known is None:
        labels = [p.label for p in rig.plans if (p.start, p.goal) == (start, goal) and p.label]
        raise InputError(
            f"label must name a shipped plan from {start} to {goal}; got {label!r} "
            f"(labelled: {', '.join(labels) or 'none'})"
        )
    dt = rig.control_period
    horizon = horizon if horizon is not None else (known.horizon if known else 3.0)
    interval = interval if interval is not None else (known.interval if known else 5 * dt)
    if x_max is None and known is not None:
        x_max = known.x_max
    if not np.isfinite(horizon) or horizon <= 0:
        raise InputError(f"horizon must be a positive number of seconds; got {horizon}")
    if not np.isfinite(interval) or interval <= 0:
        raise InputError(f"interval must be a positive number of seconds; got {interval}")
    per_interval = round(interval / dt)
    if per_interval < 1 or abs(per_interval * dt - interval) > 1e-9:
        raise InputError(f"interval must be a whole number of {dt:g} s periods; got {interval}")
    count = round(horizon / interval)
    if count < 2 or abs(count * interval - horizon) > 1e-9:
        raise InputError(
            f"horizon must be a whole number (≥ 2) of {interval:g} s intervals; got {horizon}"
        )
    if x_max is not None:
        if rig.cart is None:
            raise InputError(f"x_max applies to a cart rig; {rig.name} has no cart")
        half = rig.rail_half_length()
        if not np.isfinite(x_max) or x_max <= 0 or x_max >= half:
            raise InputError(
                f"x_max must be a positive distance inside the rail's ±{half:g} m; got {x_max}"
            )
    # the shipped plan's easier problems lead up to any horizon asked for
    stages = known.stages if known else ()
    return PlanSpec(
        start=start,
        goal=goal,
        horizon=horizon,
        interval=interval,
        x_max=x_max,
        stages=stages,
        label=label,
    )


def plan(
    rig: str | Rig,
    start: str,
    goal: str,
    *,
    horizon: float | None = None,
    interval: float | None = None,
    x_max: float | None = None,
    params: RigParams | None = None,
    warm: Plan | None = None,
    label: str | None = None,
) -> Plan:
    """The minimum-effort plan (∫u² dt) from equilibrium ``start`` to ``goal``.

    Defaults come from the rig's declared plan for this transition where there is one
    (:func:`plan_spec`; the one labelled ``label``, by default ``warm``'s label or none).
    Every angle of the goal may be reached modulo a whole turn: each combination within half
    a turn of the start is tried and the cheapest solution kept.
    ``warm``: a plan of the same transition, horizon and interval (the shipped one, solved for
    the documented rig) to start from instead: one solve from it, to the same whole turns,
    and no continuation — what a changed or identified parameter set needs.

    Raises:
        InputError: an unknown equilibrium, a bad horizon or interval, or no plan found (the
            solver's status is in the message).
    """
    rig = rigs.get(rig)
    if label is None:
        label = warm.spec.label if warm is not None else ""
    spec = plan_spec(rig, start, goal, horizon=horizon, interval=interval, x_max=x_max, label=label)
    dt = rig.control_period
    horizon, interval, x_max, stages = spec.horizon, spec.interval, spec.x_max, spec.stages
    per_interval = round(interval / dt)
    params = rig.Params() if params is None else params
    dynamics, twin = casadi_dynamics(rig, params)
    report = rig.report_map
    x0 = rig.to_report(rig.equilibrium_state(start))
    xg = rig.to_report(rig.equilibrium_state(goal))
    cart = report.state_names.index("x") if rig.cart is not None else None
    angles = [report.order.index(i) for i, joint in enumerate(rig.joints) if joint.kind == "hinge"]
    steps = (*stages, (horizon, x_max))
    best, tried, began = None, [], time.perf_counter()
    if warm is not None:
        return _warm_plan(rig, spec, params, dynamics, warm, x0, cart)
    first_horizon, first_rail = steps[0]

    def grid(final: bool) -> tuple[float, int]:  # the plan's own, or an easier problem's
        return (interval, DEGREE) if final else (COARSE_INTERVAL, COARSE_DEGREE)

    alone = len(steps) == 1  # the first problem the plan's own: no easier one before it
    first_step, first_degree = grid(alone)
    mirrored = mirror_symmetric(twin, x0, xg, angles, params.u_max)
    targets: list[np.ndarray] = []
    for turns in np.ndindex(*(3,) * len(angles)):
        target = xg.copy()
        for index, turn in zip(angles, turns, strict=True):
            target[index] += 2 * math.pi * (turn - 1)
        if np.max(np.abs(target - x0)[angles]) > math.pi + 1e-9:
            continue  # more than half a turn further than needed: never the cheapest
        if mirrored and any(np.allclose(2 * x0 - target, t, atol=1e-9) for t in targets):
            continue  # the mirror image of a problem tried: the same cost, mirrored
        targets.append(target)
        solved = solve(
            dynamics,
            x0,
            target,
            round(first_horizon / first_step),
            first_step,
            params.u_max,
            cart,
            first_rail,
            degree=first_degree,
            compiled=alone,
        )
        tried.append(solved["status"])
        # the cheapest; of two within the solver's tolerance (mirror images the symmetry
        # check could not see), the first tried, so the plan does not hang on round-off
        margin = TOLERANCE * max(1.0, abs(best["objective"])) if best is not None else 0.0
        if solved["ok"] and (best is None or solved["objective"] < best["objective"] - margin):
            best = solved
    for number, (stage_horizon, stage_rail) in enumerate(steps[1:], start=2):
        if best is None:  # continuation from the easier problem; the last one on the plan's grid
            break
        last = number == len(steps)
        step, degree = grid(last)
        best = solve(
            dynamics,
            x0,
            best["goal"],
            round(stage_horizon / step),
            step,
            params.u_max,
            cart,
            stage_rail,
            guess=best,
            degree=degree,
            compiled=last,
        )
        tried.append(best["status"])
        best = best if best["ok"] else None
    seconds = time.perf_counter() - began
    if best is None:
        raise InputError(
            f"no plan from {start} to {goal} in {horizon:g} s within ±{params.u_max:g} "
            f"{rig.input_unit}: IPOPT {', '.join(sorted(set(tried)))}"
        )
    times, states, inputs = sample(best, rig, per_interval, dt)
    stats = _stats(best, seconds, len(tried), False, inputs, states, cart, dynamics, interval)
    return Plan(rig=rig.name, spec=spec, time=times, states=states, inputs=inputs, stats=stats)


def _warm_plan(rig: Rig, spec: PlanSpec, params, dynamics, warm: Plan, x0, cart) -> Plan:
    # one solve from ``warm`` (same transition, horizon and interval), to its whole turns
    if (
        (warm.spec.start, warm.spec.goal) != (spec.start, spec.goal)
        or abs(warm.spec.horizon - spec.horizon) > 1e-9
        or abs(warm.spec.interval - spec.interval) > 1e-12
    ):
        raise InputError(
            f"a warm start needs a plan of the same transition, horizon and interval; "
            f"got {warm.spec.name} over {warm.spec.horizon:g} s held {warm.spec.interval:g} s"
        )
    dt = rig.control_period
    per_interval = round(spec.interval / dt)
    count = round(spec.horizon / spec.interval)
    began = time.perf_counter()
    guess = _guess_from(rig, warm, per_interval, count)
    # One compiled problem on the rig's family serves every parameter set: kept on disk
    # (pendsim.problem_cache), compiled whole, a later process loads it. Without that cache a
    # process's first warm plan of a rig solves sooner in casadi's virtual machine than its
    # problem compiles (`pendsim plan --param`: the double cart-pole's 1.4 s against 4.1 s);
    # the second on (the plants of a study) compile.
    again = _WARM_PLANS[rig.name] > 0 or problem_cache.directory() is not None
    solved = solve(
        dynamics,
        x0,
        guess["goal"],
        count,
        spec.interval,
        params.u_max,
        cart,
        spec.x_max,
        guess=guess,
        warm=True,
        shared=again,
        compiled=again,
    )
    _WARM_PLANS[rig.name] += 1
    seconds = time.perf_counter() - began
    if not solved["ok"]:
        raise InputError(
            f"no plan from {spec.start} to {spec.goal} near the warm start: IPOPT "
            f"{solved['status']} (plan it cold: without the warm start)"
        )
    times, states, inputs = sample(solved, rig, per_interval, dt)
    stats = _stats(solved, seconds, 1, True, inputs, states, cart, dynamics, spec.interval)
    return Plan(rig=rig.name, spec=spec, time=times, states=states, inputs=inputs, stats=stats)


def _stats(solved, seconds, tried, warm, inputs, states, cart, dynamics, interval) -> dict:
    # a plan's figures, as Plan.stats holds them
    return {
        "status": solved["status"],
        "iterations": solved["iterations"],
        "objective": solved["objective"],
        "constraint_violation": solved["violation"],
        "solve_seconds": seconds,
        "tried": tried,
        "warm_start": warm,
        "problem": solved["problem"],  # collocation.ORIGINS: how this process came by it
        "peak_input": float(np.max(np.abs(inputs))),
        "largest_cart": float(np.max(np.abs(states[:, 0]))) if cart is not None else None,
        "defect": defect(dynamics, solved, interval),
    }


def _guess_from(rig: Rig, warm: Plan, per_interval: int, count: int) -> dict:
    # the warm plan's samples as the collocation's unknowns: knots every interval, the Radau
    # points interpolated between samples, the held inputs (report coordinates)
    roots = radau_matrices(DEGREE)[0]
    report = np.array([rig.to_report(x) for x in warm.states])  # (K+1, n)
    sample = np.arange(len(report))
    knots = report[::per_interval].T
    at = np.array([(k + r) * per_interval for k in range(count) for r in roots[1:]])
    inner = np.array([np.interp(at, sample, column) for column in report.T])
    return {
        "knots": knots,
        "inner": inner,
        "u": warm.inputs[: count * per_interval : per_interval].copy(),
        "goal": report[-1],
    }


PLAN_HEADER = "time"


def write_plan(plan: Plan, directory: str | Path) -> Path:
    """``directory/<plan name>.csv`` (:attr:`PlanSpec.name`): time, the MuJoCo states by
    name, u; then, as a comment line, the spec and the solve's statistics (JSON). Written
    atomically."""
    rig = rigs.get(plan.rig)
    names = (*rig.joint_names, *(f"{j}_dot" for j in rig.joint_names))
    lines = ["# " + json.dumps({"spec": plan.spec.__dict__, "stats": plan.stats})]
    lines.append(",".join(["time", *names, "u"]))
    for t, x, u in zip(plan.time, plan.states, plan.inputs, strict=True):
        lines.append(",".join(f"{v:.17g}" for v in (t, *x, u)))
    Path(directory).mkdir(parents=True, exist_ok=True)
    return write_text(Path(directory) / f"{plan.spec.name}.csv", "\n".join(lines) + "\n")


def read_plan(rig: Rig, name: str, directory: str | Path | None = None) -> Plan:
    """A plan written by :func:`write_plan` (default: the rig's shipped one)."""
    path = Path(directory or rig.plans_dir) / f"{name}.csv"
    if not path.is_file():
        known = sorted(p.stem for p in path.parent.glob("*.csv"))
        raise InputError(f"no plan {name!r} for {rig.name}; shipped: {', '.join(known) or 'none'}")
    with open(path, encoding="utf-8") as handle:
        meta = json.loads(handle.readline().removeprefix("# "))
        header = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=2, ndmin=2)
    spec = PlanSpec(**(meta["spec"] | {"stages": tuple(map(tuple, meta["spec"]["stages"]))}))
    return Plan(
        rig=rig.name,
        spec=spec,
        time=data[:, 0],
        states=data[:, 1 : len(header) - 1],
        inputs=data[:, -1],
        stats=meta["stats"],
    )
