"""The control-law contract: what every discrete law provides, and what a linear one adds.

A law is a frozen value whose :meth:`~Law.step` is a pure function of its arguments::

    state⁺, u, estimate = law.step(state, y, r)          # a Step named tuple

Every law accepts one run or a batch of ``N`` runs advanced together; a batch member's
result is bit for bit the one it would get alone (products are written as elementwise sums
over the last axis, whose order does not depend on the batch size):

====================  ======================  ==================================================
argument              one run / batch of N     meaning
====================  ======================  ==================================================
``y``                 ``(p,)`` / ``(N, p)``    the readings of ``signals.outputs``, absolute
``r``                 scalar / ``(N,)``         the reference, one number per run
``Step.u``            ``(m,)`` / ``(N, m)``    the input asked for, limited to ±``u_max``
``Step.estimate``     ``(e,)`` / ``(N, e)``    absolute estimate of ``signals.estimates``
                                               at this sample; NaN where the law (or its active
                                               part) estimates nothing
``state``             array or NamedTuple      every array with the batch axis first
====================  ======================  ==================================================

Signals are absolute, not deviations: a law subtracts its own operating point. Besides
``step`` a law says what it reads and returns (:class:`Signals`), gives a fresh state
(``initial_state``), and hands its estimate over: ``prediction(state)`` is the estimate the
state holds for the next sample, before that sample's reading, and ``seeded_state(x)`` is a
state whose prediction is ``x`` — which is how a switch passes a run from one law to another
without a jump.

A law also declares whether it is linear: ``law.linear()`` returns the law as a
:class:`LinearLaw` (its input limit, its discrete linear system, the plant model it was
designed on, its state feedback, its estimator alone, and the exact arithmetic of one sample)
or ``None`` for a law that is not one (time-varying, nonlinear, switched). Callers read these
declarations; none of them asks what class a law is.

The laws: :mod:`controllers.observer` (observer feedback, with integral action),
:mod:`controllers.pid` (a PID on one output), :mod:`controllers.switch` (two laws and a
hysteresis between them), :mod:`controllers.openloop` (an input schedule),
:mod:`controllers.swingup` (energy pumping), :mod:`controllers.tracking` (time-varying LQR
along a plan), :mod:`controllers.predictive` (re-planning MPC); :mod:`controllers.age` runs a
law on readings of unknown age.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, NamedTuple, Protocol, TypeVar, runtime_checkable

import numpy as np

from controllers.exceptions import DimensionError

S = TypeVar("S")


@dataclass(frozen=True)
class Signals:
    """What a law reads, drives and estimates, by name and in order.

    ``outputs``: the sensors in ``y``; ``inputs``: the actuators in ``u``; ``estimates``: the
    states in ``Step.estimate`` (empty for a law that estimates nothing).
    """

    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    estimates: tuple[str, ...] = ()

    def without_estimates(self) -> Signals:
        """The same readings and inputs, no estimate reported."""
        return Signals(outputs=self.outputs, inputs=self.inputs)


class Opaque:
    """What a law provides that runs one run at a time from its own fresh state, reports no
    estimate and is not described as linear (compiled C, integers, a chip in the loop): its
    ``prediction`` is empty, ``seeded_state`` a fresh ``initial_state()``, ``linear()`` None."""

    def initial_state(self, batch: int | None = None) -> Any:
        """A fresh state (one run)."""
        raise NotImplementedError

    def prediction(self, state: Any) -> np.ndarray:
        """Nothing is reported: shape ``(0,)``."""
        return np.zeros(0)

    def seeded_state(self, estimate: np.ndarray) -> Any:
        """A fresh state: nothing is carried over."""
        return self.initial_state()

    def linear(self) -> None:
        """Not described as a linear system."""
        return


class Step(NamedTuple, Generic[S]):
    """One sample of a law: the next state, the input asked for, the estimate it used."""

    state: S
    u: np.ndarray
    estimate: np.ndarray


class Law(Protocol[S]):
    """What every discrete law provides (see the module docstring for shapes)."""

    @property
    def dt(self) -> float:
        """The sample period the law was designed for, s."""
        ...

    @property
    def signals(self) -> Signals:
        """Names of ``y``, ``u`` and ``Step.estimate``, in order."""
        ...

    def initial_state(self, batch: int | None = None) -> S:
        """A fresh state for one run (``batch=None``) or for ``batch`` runs."""
        ...

    def prediction(self, state: S) -> np.ndarray:
        """The absolute estimate ``state`` holds for the next sample, ``(e,)`` or ``(N, e)``;
        NaN where it holds none."""
        ...

    def seeded_state(self, estimate: np.ndarray) -> S:
        """A fresh state whose :meth:`prediction` is ``estimate`` (``(e,)`` or ``(N, e)``);
        rows holding NaN, and laws estimating nothing, give :meth:`initial_state`."""
        ...

    def step(self, state: S, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step[S]:
        """One sample."""
        ...

    def linear(self) -> LinearLaw | None:
        """The law as a :class:`LinearLaw`, or None where it is not linear."""
        ...


@runtime_checkable
class LateInput(Protocol):
    """What a law declares whose input reaches the plant some time after its sample (a law on
    a processor in the loop, which computes and sends it): the plant keeps its previous input
    until ``input_delay(state)`` seconds after the sample of the step that returned ``state``
    (at most the period; an input later than that is the next period's, returned by the next
    step). One run at a time."""

    def input_delay(self, state: Any) -> float:
        """Seconds after the last sample at which that step's input took effect."""
        ...


@dataclass(frozen=True)
class LinearPlant:
    """A discrete plant model about an operating point: ``x⁺ − x_op = A·(x − x_op) +
    B·(u − u_op)``, ``y − y_op = C·(x − x_op)``, at ``dt`` seconds."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    dt: float
    x_op: np.ndarray
    y_op: np.ndarray
    u_op: np.ndarray


@dataclass(frozen=True)
class LinearController:
    """A linear law as a discrete system, saturation left out:
    ``z⁺ = A·z + B·[y − y_op; r − r_op]``, ``u − u_op = C·z + D·[y − y_op; r − r_op]``.

    ``B`` and ``D`` have one column per output and then one for the reference.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    y_op: np.ndarray
    u_op: np.ndarray
    r_op: float = 0.0


@dataclass(frozen=True)
class StateFeedback:
    """State feedback on the true state: ``u = u_op − K·[x − x_op; ξ]`` with, where ``Ci`` is
    given, the integrator ``ξ⁺ = ξ + dt·(r − Ci·x)`` (MATLAB lqi); the loop a design's gain
    makes before any estimator is added."""

    K: np.ndarray
    Ci: np.ndarray | None
    dt: float

    def loop(self, plant: LinearPlant) -> np.ndarray:
        """The state matrix of ``plant`` under this feedback, on ``[x − x_op; ξ]``."""
        k = np.atleast_2d(np.asarray(self.K, dtype=float))
        if self.Ci is None:
            return plant.A - plant.B @ k
        from controllers.design import servo_plant

        a, b = servo_plant(plant.A, plant.B, self.Ci, dt=self.dt)
        return a - b @ k


class Sample(Protocol):
    """The exact arithmetic of one sample of a linear law, as data (an
    :class:`~controllers.affine.AffineSample`, a :class:`~controllers.pid.PIDSample`)."""

    def step_floats(
        self, state: list[float], y: list[float], r: float
    ) -> tuple[list[float], list[float], list[float]]:
        """One run's sample on Python floats: ``(state⁺, u, estimate)`` as lists, the numbers
        the law's ``step`` gives."""
        ...


class LinearLaw(Law[Any], Protocol):
    """A law that is a linear system with its input clipped (what ``Law.linear`` returns)."""

    @property
    def u_max(self) -> float:
        """The input limit: the law clips its output to ±``u_max``."""
        ...

    def linear_controller(self) -> LinearController:
        """The law as a discrete linear system from its readings and reference to its input,
        saturation left out."""
        ...

    def design_model(self) -> LinearPlant | None:
        """The plant model the law was designed on and estimates with; None for a law that
        runs no model (a PID)."""
        ...

    def state_feedback(self) -> StateFeedback | None:
        """Its gain on the true state; None for output feedback (a PID)."""
        ...

    def estimator(self) -> LinearLaw | None:
        """The same law with its feedback gain zeroed, so the input stays at the operating
        point while the estimate runs (an estimator test on a free plant); None for a law
        that estimates nothing."""
        ...

    def sample(self) -> Sample:
        """The exact arithmetic of one sample, as data: what the C export writes, and what
        one run steps on Python floats (``sample().step_floats``)."""
        ...


def closed_loop_matrix(plant: LinearPlant, controller: LinearController) -> np.ndarray:
    """The state matrix of ``plant`` in feedback with ``controller`` (reference held at
    ``r_op``), on the state ``[x − x_op; z]``: its eigenvalues are the loop's poles."""
    p = plant.C.shape[0]
    b_y, d_y = controller.B[:, :p], controller.D[:, :p]
    top = np.hstack([plant.A + plant.B @ d_y @ plant.C, plant.B @ controller.C])
    bottom = np.hstack([b_y @ plant.C, controller.A])
    return np.vstack([top, bottom])


def simulate_linear(
    law: Law, plant: LinearPlant, x0: np.ndarray, n_samples: int, *, r: float = 0.0
) -> np.ndarray:
    """Close ``law`` around the linear ``plant`` from the absolute state ``x0``: the plant's
    absolute states, shape ``(n_samples, n)``, the first being ``x0``. The law's saturation
    acts; nothing quantises its readings."""
    x = np.asarray(x0, dtype=float) - plant.x_op
    state, rows = law.initial_state(), []
    for _ in range(n_samples):
        rows.append(x + plant.x_op)
        state, u, _ = law.step(state, matvec(plant.C, x) + plant.y_op, r)
        x = matvec(plant.A, x) + matvec(plant.B, u - plant.u_op)
    return np.array(rows)


def matvec(matrix: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x @ matrix.T`` for ``x`` of shape ``(..., n)``, summed in an order that does not depend
    on the leading axes (so a batch reproduces its members exactly)."""
    return np.sum(matrix * np.asarray(x, dtype=float)[..., None, :], axis=-1)


def batch_size(y: np.ndarray | list[float]) -> int | None:
    """``None`` for one run's readings ``(p,)``, ``N`` for a batch ``(N, p)``."""
    ndim = np.ndim(y)
    if ndim not in (1, 2):
        raise DimensionError(f"y must be (p,) or (N, p); got shape {np.shape(y)}")
    return None if ndim == 1 else int(np.shape(y)[0])


def no_estimate(batch: int | None) -> np.ndarray:
    """The estimate of a law that estimates nothing: shape ``(0,)`` or ``(N, 0)``."""
    return np.zeros((0,) if batch is None else (batch, 0))


def tree_map(function: Callable, *trees):
    """``function`` applied to every array of equally shaped law states (arrays, or
    NamedTuples of them)."""
    head = trees[0]
    if isinstance(head, tuple):  # a NamedTuple state: map over its fields
        parts = [tree_map(function, *leaves) for leaves in zip(*trees, strict=True)]
        return type(head)(*parts) if hasattr(head, "_fields") else tuple(parts)
    return function(*trees)


def take_runs(state, rows: np.ndarray):
    """The rows ``rows`` of a batched law state (an array, or a NamedTuple of arrays)."""
    return tree_map(lambda a: np.asarray(a)[rows], state)


def put_runs(state, rows: np.ndarray, part):
    """A copy of a batched law state with rows ``rows`` replaced by ``part``."""

    def put(whole, piece):
        whole = np.array(whole, copy=True)
        whole[rows] = piece
        return whole

    return tree_map(put, state, part)


__all__ = [
    "Law",
    "LinearController",
    "LinearLaw",
    "LinearPlant",
    "Sample",
    "Signals",
    "StateFeedback",
    "Step",
    "batch_size",
    "closed_loop_matrix",
    "matvec",
    "no_estimate",
    "put_runs",
    "simulate_linear",
    "take_runs",
    "tree_map",
]
