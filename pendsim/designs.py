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

from controllers.laws import Law, Signals
from controllers.observer import ObserverFeedback
from pendsim import systems
from pendsim.errors import InputError
from pendsim.linearization import Linearization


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
