"""The documented controller designs, and the parts every rig's ``designs.py`` builds them from.

Each rig package has a ``designs.py`` whose ``designs(params)`` returns its documented designs
by name, computed from the MuJoCo linearisation. Every gain is for ``u = −K·(x − x_op)`` with
``x`` MuJoCo's state ``[qpos; qvel]`` (the order ``state_names`` gives); weights a report states
in its own coordinates are carried over with the rig's report map ``T``
(``Q_mujoco = Tᵀ·Q_report·T``). A design that runs in closed loop carries its discrete law.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from types import ModuleType

import numpy as np

from controllers.laws import CatchRegion, HysteresisSwitch, Law, ObserverFeedback, Signals
from pendsim import systems
from pendsim.errors import InputError
from pendsim.linearization import Linearization, linearize


@dataclass(frozen=True, kw_only=True)
class Design:
    """One design: gains, where they live, and the closed-loop poles they give.

    ``dt`` None is continuous time; ``law`` is the runnable discrete law (None for a design
    that is only a continuous gain); ``gains`` holds scalar gains of designs that are not
    matrices (a PID, a swing-up).
    """

    name: str
    kind: str
    state_names: tuple[str, ...]
    dt: float | None
    discretization: str | None
    closed_loop_poles: np.ndarray
    K: np.ndarray | None = None
    L: np.ndarray | None = None
    L_filter: np.ndarray | None = None
    law: Law | None = None
    gains: Mapping[str, float] | None = None

    def to_json(self) -> dict:
        """The ``pendsim gains --json`` entry: arrays as lists, poles as ``[re, im]`` pairs."""
        out: dict = {
            "kind": self.kind,
            "state_names": list(self.state_names),
            "dt": self.dt,
            "discretization": self.discretization,
        }
        for key in ("K", "L", "L_filter"):
            value = getattr(self, key)
            if value is not None:
                out[key] = np.asarray(value).tolist()
        if self.gains is not None:
            out["gains"] = dict(self.gains)
        out["closed_loop_poles"] = [[float(p.real), float(p.imag)] for p in self.closed_loop_poles]
        return out


def designs_for(system: str | ModuleType, params: object | None = None) -> dict[str, Design]:
    """Every documented design of ``system`` (designed on ``params``, default documented).

    Designs are values: the last few parameter sets' designs are kept, so asking again
    costs nothing (a swing-up linearises MuJoCo at every sample of its plan).
    """
    module = systems.get(system) if isinstance(system, str) else system
    return dict(_designs(module.NAME, params))


@lru_cache(maxsize=8)
def _designs(name: str, params: object | None) -> dict[str, Design]:
    module = systems.get(name)
    return importlib.import_module(f"{module.__name__}.designs").designs(params)


def runnable_law(system: str, name: str, params: object | None = None) -> Law:
    """The discrete law of one design; ``InputError`` naming the runnable ones otherwise."""
    found = designs_for(system, params)
    if name not in found or found[name].law is None:
        runnable = ", ".join(n for n, d in found.items() if d.law is not None)
        raise InputError(f"unknown design {name!r} for {system}; expected one of: {runnable}")
    return found[name].law


def operating_point(lin: Linearization) -> tuple[np.ndarray, np.ndarray]:
    """``(x_op, y_op)``: the linearisation's state and the outputs there."""
    return lin.x0, lin.C @ lin.x0 + lin.D @ lin.u0


def law_signals(lin: Linearization) -> Signals:
    """A state-estimating law's signals on ``lin``'s rig: its sensors, actuator and states."""
    return Signals(outputs=lin.output_names, inputs=lin.input_names, estimates=lin.state_names)


def observer_feedback(
    lin: Linearization,
    *,
    K: np.ndarray,
    L: np.ndarray,
    u_max: float,
    model: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    dt: float | None = None,
    form: str = "predictor",
    Ci: np.ndarray | None = None,
) -> ObserverFeedback:
    """State feedback on an observer about ``lin``'s operating point.

    The law runs on ``lin``'s own sampled model, or on ``model = (A, B, C)`` at ``dt`` (a
    Tustin model of a continuous ``lin``, say).
    """
    a, b, c = (lin.A, lin.B, lin.C) if model is None else model
    dt = lin.dt if dt is None else dt
    if dt is None:
        raise InputError("a continuous linearisation needs dt (and its discrete model)")
    x_op, y_op = operating_point(lin)
    return ObserverFeedback(
        A=a,
        B=b,
        C=c,
        K=K,
        L=L,
        dt=dt,
        x_op=x_op,
        y_op=y_op,
        u_op=lin.u0,
        signals=law_signals(lin),
        u_max=u_max,
        form=form,
        Ci=Ci,
    )


def report_weights(module: ModuleType, q_report: np.ndarray) -> np.ndarray:
    """A weight on the report's state, carried over to MuJoCo's: ``Tᵀ·Q·T``."""
    t = module.RIG.report_map.matrix
    return t.T @ np.asarray(q_report, dtype=float) @ t


def observer_poles(a: np.ndarray, l_gain: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The eigenvalues of ``A − L·C``."""
    return np.linalg.eigvals(a - l_gain @ c)


def planned_swingup(
    module: ModuleType,
    *,
    name: str,
    plan: str,
    balance: ObserverFeedback,
    params: object,
    q_report: np.ndarray,
    r_weight: float,
    catch: float,
    release: float,
    input_noise: float,
    catch_lead: float = 0.2,
) -> tuple[HysteresisSwitch, Design]:
    """A swing-up along a shipped plan, caught by ``balance``.

    The tracker is time-varying LQR (weights ``q_report`` on the report's state, ``r_weight``
    on the input) on a time-varying Kalman filter (input noise of standard deviation
    ``input_noise`` in the input's unit, the encoders' rounding as measurement noise), both
    from MuJoCo's own sampled linearisation at every sample of the plan. It hands over to
    ``balance`` once every pendulum encoder reads within ``catch`` (rad) of the goal, and takes
    the run back beyond ``release`` (the tracker then holds the goal on its last gains). The
    catch is armed ``catch_lead`` seconds before the plan itself enters the catch zone for
    good, so a fast pass through the zone on the way up is not caught.
    """
    from controllers.tracking import TrajectoryTracker, tv_kalman, tvlqr
    from pendsim.linearization import linearize_along
    from pendsim.planning import read_plan

    rig = module.RIG
    route = read_plan(rig.name, plan)
    model = module.build_model(params)
    dt = rig.control_period
    if abs(route.dt - dt) > 1e-12:
        raise InputError(f"plan {plan!r} is sampled at {route.dt} s; the rig runs at {dt} s")
    a, b = linearize_along(model, route.states, route.inputs[:, None], dt=dt)
    q = report_weights(module, q_report)
    gains, _ = tvlqr(a, b, q, [[r_weight]])
    goal = systems.equilibrium_state(module, route.spec.goal, model=model)
    lin = linearize(model, goal, np.zeros(1))
    steps = module.encoder_resolutions(params)
    rounding = np.diag([steps[s] ** 2 / 12 for s in lin.output_names])
    n = a.shape[1]
    positions = np.diag([steps[s] ** 2 for s in lin.output_names] + [0.0] * (n - len(steps)))
    filters = tv_kalman(
        a,
        b,
        lin.C,
        input_noise**2,
        1e-10 * np.eye(n),
        rounding,
        positions + np.diag([0.0] * (n // 2) + [1e-4] * (n // 2)),
    )
    tracker = TrajectoryTracker(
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
    sensors = tuple(j.sensor for j in rig.pendulum_joints)
    columns = [rig.joint_names.index(j.name) for j in rig.pendulum_joints]
    centre = tuple(float(goal[c]) for c in columns)
    from controllers.angles import wrap_angle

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
    design = Design(
        name=name,
        kind="planned_swingup",
        state_names=lin.state_names,
        dt=dt,
        discretization="zoh",
        closed_loop_poles=np.linalg.eigvals(a[-1] - b[-1] @ gains[-1]),
        K=gains[0],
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
