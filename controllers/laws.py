"""The control-law contract, and the discrete laws that follow it.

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
state whose prediction is ``x`` — which is how :class:`HysteresisSwitch` passes a run from one
law to another without a jump. Linear laws also describe themselves as a discrete linear
system (``linear_controller()``) and name the plant model they were designed on.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, Generic, NamedTuple, Protocol, TypeVar

import numpy as np

from controllers import _validate
from controllers.angles import wrap_angle
from controllers.exceptions import DimensionError, InputError
from controllers.pid import PID

S = TypeVar("S")
ESTIMATOR_FORMS = ("predictor", "current")


@dataclass(frozen=True)
class Signals:
    """What a law reads, drives and estimates, by name and in order.

    ``outputs``: the sensors in ``y``; ``inputs``: the actuators in ``u``; ``estimates``: the
    states in ``Step.estimate`` (empty for a law that estimates nothing).
    """

    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    estimates: tuple[str, ...] = ()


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


def matvec(matrix: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x @ matrix.T`` for ``x`` of shape ``(..., n)``, summed in an order that does not depend
    on the leading axes (so a batch reproduces its members exactly)."""
    return np.sum(matrix * np.asarray(x, dtype=float)[..., None, :], axis=-1)


def batch_size(y: np.ndarray) -> int | None:
    """``None`` for one run's readings ``(p,)``, ``N`` for a batch ``(N, p)``."""
    ndim = np.ndim(y)
    if ndim not in (1, 2):
        raise DimensionError(f"y must be (p,) or (N, p); got shape {np.shape(y)}")
    return None if ndim == 1 else int(np.shape(y)[0])


def _no_estimate(batch: int | None) -> np.ndarray:
    return np.zeros((0,) if batch is None else (batch, 0))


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


def affine_kernel(matrix: np.ndarray, offset: np.ndarray, name: str = "kernel") -> Callable:
    """``f(v_0, …, v_k) -> (o_0, …)`` with ``o_i = offset_i + Σ_j matrix_ij·v_j``, written out as
    straight-line arithmetic, evaluated left to right.

    The same function takes Python floats (one run) or numpy arrays of the same shape (a
    batch, each ``v_j`` one column): it performs the same IEEE operations in the same order
    on each, so a batch member gets exactly the numbers it would get alone, and a single run
    pays for a few dozen float operations instead of numpy calls. Exact zeros are left out.
    """
    matrix, offset = np.asarray(matrix, dtype=float), np.asarray(offset, dtype=float)
    args = [f"v{j}" for j in range(matrix.shape[1])]
    lines = [f"def {name}({', '.join(args)}):"]
    for i, row in enumerate(matrix):
        terms = [f"{float(c)!r} * {a}" for c, a in zip(row, args, strict=True) if c != 0.0]
        lines.append(f"    o{i} = " + " + ".join([repr(float(offset[i])), *terms]))
    lines.append("    return (" + "".join(f"o{i}, " for i in range(len(matrix))) + ")")
    namespace: dict = {}
    exec(compile("\n".join(lines), f"<{name}>", "exec"), namespace)
    return namespace[name]


def _float_step_source(
    matrix: np.ndarray, offset: np.ndarray, correction: np.ndarray, m: int, nz: int, limit: float
) -> str:
    # One run's whole sample as straight-line float code: the affine map, the clip, the
    # correction of the state for the clip. The same operations, in the same order, as the
    # batched path applies to its columns (which also adds g·0 where nothing was clipped).
    args = [f"v{j}" for j in range(matrix.shape[1])]
    lines = [f"def observer_feedback_floats({', '.join(args)}):"]
    for i, row in enumerate(matrix):
        terms = [f"{float(c)!r} * {a}" for c, a in zip(row, args, strict=True) if c != 0.0]
        lines.append(f"    o{i} = " + " + ".join([repr(float(offset[i])), *terms]))
    bound = repr(float(limit))
    for j in range(m):
        if not np.isfinite(limit):  # no limit: nothing to clip, nothing to correct
            lines.append(f"    u{j} = o{j}")
            continue
        lines += [
            f"    u{j} = o{j}",
            f"    if u{j} > {bound}:",
            f"        u{j} = {bound}",
            f"    elif u{j} < -{bound}:",
            f"        u{j} = -{bound}",
            f"    if u{j} != o{j}:",
            f"        d = u{j} - o{j}",
        ]
        lines += [
            f"        o{m + i} = o{m + i} + {float(g)!r} * d"
            for i, g in enumerate(correction[:, j])
            if g != 0.0
        ]
    states = ", ".join(f"o{m + i}" for i in range(nz))
    inputs = ", ".join(f"u{j}" for j in range(m))
    estimate = ", ".join(f"o{i}" for i in range(m + nz, len(matrix)))
    lines.append(f"    return [{states}], [{inputs}], [{estimate}]")
    return "\n".join(lines)


def _rebuild(cls, fields: dict):
    return cls(**fields)


@dataclass(frozen=True, kw_only=True)
class ObserverFeedback:
    """State feedback on an observer's estimate, with optional integral action.

    Plant model (discrete at ``dt``, deviations): ``x⁺ = A·x + B·u``, ``y = C·x``.
    Estimator ``form``:
      * ``"predictor"``: ``x̂[k+1] = A·x̂[k] + B·u[k] + L·(y[k] − C·x̂[k])``, feedback on ``x̂[k]``;
      * ``"current"``: ``x̄ = x̂⁻ + L·(y[k] − C·x̂⁻)`` (``L`` the filter/innovation gain), feedback
        on ``x̄``, then ``x̂⁻[k+1] = A·x̄ + B·u[k]``.
    Integral action (``Ci`` given): ``ξ[k+1] = ξ[k] + dt·(r − Ci·x̂)`` (MATLAB lqi), and
    ``u = u_op − K·[x̂; ξ]``; otherwise ``u = u_op − K·x̂`` (the reference is not used).
    The applied input is clipped to ``±u_max`` and the estimator is fed the clipped value.
    State: ``[x̂ − x_op; ξ]``, shape ``(n + n_int,)`` or ``(N, n + n_int)``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    K: np.ndarray
    L: np.ndarray
    dt: float
    x_op: np.ndarray
    y_op: np.ndarray
    u_op: np.ndarray
    signals: Signals
    u_max: float = np.inf
    form: str = "predictor"
    Ci: np.ndarray | None = None
    _kernel: Callable = dataclasses.field(init=False, repr=False, compare=False)
    _correction: list = dataclasses.field(init=False, repr=False, compare=False)
    _sizes: tuple[int, int] = dataclasses.field(init=False, repr=False, compare=False)
    _floats: Callable = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        a, b, c, _ = _validate.state_space(self.A, self.B, self.C)
        _validate.sample_period(self.dt)
        n, m, p = a.shape[0], b.shape[1], c.shape[0]
        n_int = 0 if self.Ci is None else np.atleast_2d(self.Ci).shape[0]
        if np.shape(self.K) != (m, n + n_int):
            raise DimensionError(f"K is {np.shape(self.K)}; expected ({m}, {n + n_int})")
        if np.shape(self.L) != (n, p):
            raise DimensionError(f"L is {np.shape(self.L)}; expected ({n}, {p})")
        if self.form not in ESTIMATOR_FORMS:
            raise InputError(f"form must be one of {', '.join(ESTIMATOR_FORMS)}; got {self.form!r}")
        sizes = (len(self.signals.outputs), len(self.signals.inputs), len(self.signals.estimates))
        if sizes != (p, m, n):
            raise DimensionError(
                f"signals name {sizes[0]} outputs, {sizes[1]} inputs and {sizes[2]} estimates; "
                f"C, B and A make it {p}, {m} and {n}"
            )
        matrix, offset, correction = self._affine()
        object.__setattr__(self, "_kernel", affine_kernel(matrix, offset, "observer_feedback"))
        namespace: dict = {}
        source = _float_step_source(matrix, offset, correction, m, n + n_int, self.u_max)
        exec(compile(source, "<observer_feedback_floats>", "exec"), namespace)
        object.__setattr__(self, "_floats", namespace["observer_feedback_floats"])
        object.__setattr__(self, "_correction", correction.T.tolist())
        object.__setattr__(self, "_sizes", (m, n + n_int))

    @property
    def n_plant(self) -> int:
        """Length of the plant estimate ``x̂``."""
        return int(np.shape(self.A)[0])

    @property
    def n_states(self) -> int:
        """Length of the law's state ``[x̂; ξ]``."""
        return self.n_plant + (0 if self.Ci is None else np.atleast_2d(self.Ci).shape[0])

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Estimate at the operating point, integrator empty."""
        return np.zeros(self.n_states if batch is None else (batch, self.n_states))

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """The estimate held for the next sample (absolute)."""
        return np.asarray(state, dtype=float)[..., : self.n_plant] + self.x_op

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """A state predicting ``estimate`` (absolute), integrator empty; NaN rows start fresh."""
        estimate = np.asarray(estimate, dtype=float)
        batch = None if estimate.ndim == 1 else estimate.shape[0]
        state = self.initial_state(batch)
        deviation = estimate - self.x_op
        known = np.all(np.isfinite(deviation), axis=-1, keepdims=True)
        state[..., : self.n_plant] = np.where(known, deviation, 0.0)
        return state

    def _affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # One sample as an affine map of [z; y; r] (z = [x̂ − x_op; ξ], y and r absolute) onto
        # [u unclipped; z⁺ if u were not clipped; the estimate fed back (absolute)], and the
        # column G that corrects z⁺ for the clipping: z⁺ += G·(u − u_unclipped).
        a, b, c = (np.asarray(v, dtype=float) for v in (self.A, self.B, self.C))
        l_gain = np.asarray(self.L, dtype=float)
        k = np.atleast_2d(np.asarray(self.K, dtype=float))
        n, m, p = self.n_plant, b.shape[1], c.shape[0]
        ci = np.zeros((0, n)) if self.Ci is None else np.atleast_2d(np.asarray(self.Ci, float))
        q = ci.shape[0]
        y_op, x_op = np.asarray(self.y_op, float), np.asarray(self.x_op, float)
        u_op = np.asarray(self.u_op, float)
        k_x, k_i = k[:, :n], k[:, n:]
        # the estimate fed back, x_u = P·x̂ + Q·y + q0
        if self.form == "current":
            p_used, q_used, q0 = np.eye(n) - l_gain @ c, l_gain, -l_gain @ y_op
        else:
            p_used, q_used, q0 = np.eye(n), np.zeros((n, p)), np.zeros(n)
        u_z = np.hstack([-k_x @ p_used, -k_i])
        u_y, u_0 = -k_x @ q_used, u_op - k_x @ q0
        if self.form == "current":
            x_z = np.hstack([a @ p_used, np.zeros((n, q))]) + b @ u_z
            x_y, x_0 = a @ q_used + b @ u_y, a @ q0 + b @ (u_0 - u_op)
        else:
            x_z = np.hstack([a - l_gain @ c, np.zeros((n, q))]) + b @ u_z
            x_y, x_0 = b @ u_y + l_gain, b @ (u_0 - u_op) - l_gain @ y_op
        i_z = np.hstack([-self.dt * ci @ p_used, np.eye(q)])
        i_y, i_0 = -self.dt * ci @ q_used, -self.dt * ci @ (x_op + q0)
        e_z = np.hstack([p_used, np.zeros((n, q))])
        matrix = np.block(
            [
                [u_z, u_y, np.zeros((m, 1))],
                [x_z, x_y, np.zeros((n, 1))],
                [i_z, i_y, np.full((q, 1), self.dt)],
                [e_z, q_used, np.zeros((n, 1))],
            ]
        )
        offset = np.concatenate([u_0, x_0, i_0, q0 + x_op])
        return matrix, offset, np.vstack([b, np.zeros((q, m))])

    def __reduce__(self):
        # the generated kernel is rebuilt, not pickled (Dask sends laws to its workers)
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        return _rebuild, (type(self), fields)

    def step_floats(
        self, state: list[float], y: list[float], r: float
    ) -> tuple[list[float], list[float], list[float]]:
        """:meth:`step` of one run on Python floats, ``(state⁺, u, x̂)`` as lists: the same
        numbers, without numpy's per-call cost (what the single-run loop calls)."""
        return self._floats(*state, *y, r)

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(state⁺, u, x̂)`` with ``x̂`` the absolute estimate fed back."""
        if isinstance(y, list) or np.ndim(y) == 1:  # one run
            z, u, estimate = self.step_floats(
                np.asarray(state, dtype=float).tolist(),
                y if isinstance(y, list) else np.asarray(y, dtype=float).tolist(),
                float(r),
            )
            return Step(np.array(z), np.array(u), np.array(estimate))
        kernel, correction, (m, nz) = self._kernel, self._correction, self._sizes
        limit = self.u_max
        batch = batch_size(y)
        state, y = np.asarray(state, dtype=float), np.asarray(y, dtype=float)
        reference = np.broadcast_to(np.asarray(r, dtype=float), (batch,))
        out = np.broadcast_arrays(*kernel(*state.T, *y.T, reference), np.empty(batch))[:-1]
        raw = out[:m]
        u = [np.minimum(np.maximum(v, -limit), limit) for v in raw]
        z_next = list(out[m : m + nz])
        for j in range(m):
            du = u[j] - raw[j]  # zero where not clipped: z + g·0 is z
            z_next = [z + g * du for z, g in zip(z_next, correction[j], strict=True)]
        return Step(
            np.stack(z_next, axis=-1), np.stack(u, axis=-1), np.stack(out[m + nz :], axis=-1)
        )

    def without_feedback(self) -> ObserverFeedback:
        """The same observer with the feedback gain zeroed: the input stays at ``u_op`` while
        the estimate runs (an estimator test on a free plant)."""
        return replace(self, K=np.zeros_like(np.asarray(self.K, dtype=float)))

    def design_model(self) -> LinearPlant:
        """The plant model the law was designed on (and its observer runs)."""
        return LinearPlant(
            A=np.asarray(self.A, dtype=float),
            B=np.asarray(self.B, dtype=float),
            C=np.asarray(self.C, dtype=float),
            dt=self.dt,
            x_op=np.asarray(self.x_op, dtype=float),
            y_op=np.asarray(self.y_op, dtype=float),
            u_op=np.asarray(self.u_op, dtype=float),
        )

    def linear_controller(self) -> LinearController:
        """The law as a linear system from ``[y − y_op; r − Ci·x_op]`` to ``u − u_op``
        (saturation left out), on its own state ``[x̂ − x_op; ξ]``."""
        a, b, c = (np.asarray(v, dtype=float) for v in (self.A, self.B, self.C))
        l_gain, k = np.asarray(self.L, dtype=float), np.atleast_2d(np.asarray(self.K, float))
        n, p, m = self.n_plant, c.shape[0], b.shape[1]
        ci = np.zeros((0, n)) if self.Ci is None else np.atleast_2d(np.asarray(self.Ci, float))
        q = ci.shape[0]
        k_x, k_i = k[:, :n], k[:, n:]
        # the estimate fed back, x_u = P·x̂ + Q·ỹ
        if self.form == "current":
            p_used, q_used = np.eye(n) - l_gain @ c, l_gain
        else:
            p_used, q_used = np.eye(n), np.zeros((n, p))
        a_x = (a - b @ k_x) @ p_used
        b_x = (a - b @ k_x) @ q_used
        if self.form == "predictor":
            a_x, b_x = a_x - l_gain @ c, b_x + l_gain
        a_cl = np.block([[a_x, -b @ k_i], [-self.dt * ci @ p_used, np.eye(q)]])
        b_cl = np.block(
            [[b_x, np.zeros((n, 1))], [-self.dt * ci @ q_used, self.dt * np.ones((q, 1))]]
        )
        c_cl = np.hstack([-k_x @ p_used, -k_i])
        d_cl = np.hstack([-k_x @ q_used, np.zeros((m, 1))])
        r_op = float(matvec(ci, self.x_op)[0]) if q else 0.0
        return LinearController(
            A=a_cl,
            B=b_cl,
            C=c_cl,
            D=d_cl,
            dt=self.dt,
            y_op=np.asarray(self.y_op, dtype=float),
            u_op=np.asarray(self.u_op, dtype=float),
            r_op=r_op,
        )


@dataclass(frozen=True, kw_only=True)
class OutputPID:
    """A :class:`~controllers.pid.PID` on one measured output: ``e = r − (y[output] − y_op)``.

    ``output`` names one of ``signals.outputs``. State: the PID's ``[integrator, filter]``;
    it estimates nothing.
    """

    pid: PID
    output: str
    signals: Signals
    y_op: float = 0.0

    def __post_init__(self) -> None:
        if self.output not in self.signals.outputs:
            raise InputError(
                f"output {self.output!r} is not read; signals.outputs are "
                f"{', '.join(self.signals.outputs)}"
            )
        if self.signals.estimates:
            raise InputError("a PID estimates nothing; signals.estimates must be empty")

    @property
    def dt(self) -> float:
        """The PID's sample period, s."""
        return self.pid.dt

    @property
    def _index(self) -> int:
        return self.signals.outputs.index(self.output)

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Integrator and derivative filter empty."""
        return self.pid.initial_state(batch)

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """Nothing is estimated: shape ``(0,)`` or ``(N, 0)``."""
        return _no_estimate(None if np.ndim(state) == 1 else np.shape(state)[0])

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """Nothing to seed: a fresh state."""
        return self.initial_state(None if np.ndim(estimate) == 1 else np.shape(estimate)[0])

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(state⁺, u, empty)``."""
        y = np.asarray(y, dtype=float)
        error = np.asarray(r, dtype=float) - (y[..., self._index] - self.y_op)
        state, u = self.pid.step(state, error)
        return Step(state, u[..., None], _no_estimate(batch_size(y)))

    def linear_controller(self) -> LinearController:
        """The PID as a linear system from ``[y − y_op; r]`` to ``u`` (saturation left out)."""
        a, b, c, d = self.pid.state_space()
        p = len(self.signals.outputs)
        picks = np.zeros((1, p + 1))
        picks[0, self._index], picks[0, p] = -1.0, 1.0  # e = r − ỹ[output]
        y_op = np.zeros(p)
        y_op[self._index] = self.y_op
        return LinearController(
            A=a, B=b @ picks, C=c, D=d @ picks, dt=self.dt, y_op=y_op, u_op=np.zeros(1)
        )


@dataclass(frozen=True, kw_only=True)
class OpenLoop:
    """An input schedule, no feedback: ``u = level`` while ``start ≤ t < stop``, else ``u_rest``.

    State: the sample counter ``k`` (``(1,)`` or ``(N, 1)``), so time is ``k·dt``.
    """

    dt: float
    signals: Signals
    level: float = 0.0
    start: float = 0.0
    stop: float = np.inf
    u_rest: float = 0.0

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        if self.signals.estimates:
            raise InputError(
                "an open-loop schedule estimates nothing; signals.estimates must be empty"
            )

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Sample 0."""
        return np.zeros(1 if batch is None else (batch, 1))

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """Nothing is estimated."""
        return _no_estimate(None if np.ndim(state) == 1 else np.shape(state)[0])

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """Nothing to seed: sample 0."""
        return self.initial_state(None if np.ndim(estimate) == 1 else np.shape(estimate)[0])

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(k + 1, u, empty)``; ``y`` and ``r`` are not used."""
        state = np.asarray(state, dtype=float)
        t = state[..., :1] * self.dt
        u = np.where((self.start <= t) & (t < self.stop), self.level, self.u_rest)
        return Step(state + 1.0, u, _no_estimate(batch_size(y)))


@dataclass(frozen=True, kw_only=True)
class CatchRegion:
    """Where a :class:`HysteresisSwitch` hands a run to its second law, and when it hands back.

    The second law takes over once every output in ``outputs`` (sensor names) is within
    ``catch`` of ``center``; it gives the run back once any is farther than ``release``. Those
    marked in ``wrap`` are angles, compared modulo 2π about the centre and passed on to the
    second law wrapped into ``center ± π`` (an incremental encoder may have counted whole
    turns while swinging). ``states`` names the estimated state each output reads (or is
    empty): at a hand-over those estimates move by the same whole turns as the readings, so
    the incoming law's estimate is in its own frame.
    """

    outputs: tuple[str, ...]
    center: tuple[float, ...]
    catch: tuple[float, ...]
    release: tuple[float, ...]
    wrap: tuple[bool, ...]
    states: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.states and len(self.states) != len(self.outputs):
            raise DimensionError(
                f"states needs one entry per output ({len(self.outputs)}) or none; "
                f"got {len(self.states)}"
            )
        sizes = {len(v) for v in (self.center, self.catch, self.release, self.wrap)}
        if sizes != {len(self.outputs)}:
            raise DimensionError(
                f"center, catch, release and wrap need one entry per output "
                f"({len(self.outputs)}); got lengths {sorted(sizes)}"
            )
        for c, r in zip(self.catch, self.release, strict=True):
            if not 0 < c < r:
                raise InputError(
                    f"need 0 < catch < release for hysteresis; got catch={c}, release={r}"
                )


class SwitchState(NamedTuple):
    """A :class:`HysteresisSwitch`'s state: ``mode`` 0 (first law) or 1 (second), per run,
    each law's own state (the inactive one's is left as it was), and the samples stepped."""

    mode: np.ndarray
    first: Any
    second: Any
    samples: np.ndarray


def _tree_map(function: Callable, *trees):
    # Apply to every array of equally shaped states (arrays or NamedTuples of them).
    head = trees[0]
    if isinstance(head, tuple):
        parts = [_tree_map(function, *leaves) for leaves in zip(*trees, strict=True)]
        return type(head)(*parts) if hasattr(head, "_fields") else tuple(parts)
    return function(*trees)


def take_runs(state, rows: np.ndarray):
    """The rows ``rows`` of a batched law state (an array, or a NamedTuple of arrays)."""
    return _tree_map(lambda a: np.asarray(a)[rows], state)


def put_runs(state, rows: np.ndarray, part):
    """A copy of a batched law state with rows ``rows`` replaced by ``part``."""

    def put(whole, piece):
        whole = np.array(whole, copy=True)
        whole[rows] = piece
        return whole

    return _tree_map(put, state, part)


@dataclass(frozen=True, kw_only=True)
class HysteresisSwitch:
    """Two laws combined: ``first`` runs until the readings enter ``region``'s catch zone,
    then ``second`` runs until they leave its release zone, and so on (a swing-up and a
    balance law, say).

    Both laws read the same outputs and drive the same inputs at the same period. At each
    hand-over the incoming law starts from the outgoing law's prediction (by state name, so
    both must estimate the same states, or the incoming one nothing) and then takes this
    sample's reading itself, so the estimate does not jump. The switch's estimate is the
    active law's, in ``first``'s order and in the encoders' frame (see
    :attr:`CatchRegion.states`). No run is caught before ``catch_after`` seconds.
    """

    first: Law
    second: Law
    region: CatchRegion
    # no catch before this many seconds (a swing-up whose path passes the catch zone fast on
    # its way)
    catch_after: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.catch_after) and self.catch_after >= 0):
            raise InputError(
                f"catch_after must be a finite number of seconds ≥ 0; got {self.catch_after}"
            )
        one, two = self.first.signals, self.second.signals
        if (one.outputs, one.inputs) != (two.outputs, two.inputs):
            raise InputError(
                f"both laws must read and drive the same signals; first reads {one.outputs} "
                f"and drives {one.inputs}, second reads {two.outputs} and drives {two.inputs}"
            )
        if abs(self.first.dt - self.second.dt) > 1e-12 * self.first.dt:
            raise InputError(f"both laws need one period; got {self.first.dt} and {self.second.dt}")
        for law in (self.first, self.second):
            names = law.signals.estimates
            if names and set(names) != set(one.estimates or names):
                raise InputError(
                    f"the laws estimate different states: {one.estimates} and {two.estimates}"
                )
        unknown = [o for o in self.region.outputs if o not in one.outputs]
        if unknown:
            raise InputError(f"region outputs {unknown} are not read; outputs: {one.outputs}")
        unknown = [n for n in self.region.states if n not in self.signals.estimates]
        if unknown:
            raise InputError(
                f"region states {unknown} are not estimated; estimates: {self.signals.estimates}"
            )

    @property
    def dt(self) -> float:
        """The laws' common period, s."""
        return self.first.dt

    @property
    def signals(self) -> Signals:
        """The first law's signals; estimates are the states either law estimates."""
        one, two = self.first.signals, self.second.signals
        return Signals(one.outputs, one.inputs, one.estimates or two.estimates)

    def _order(self, law: Law) -> np.ndarray:
        # indices taking the switch's estimate order to ``law``'s
        names = self.signals.estimates
        return np.array([names.index(n) for n in law.signals.estimates], dtype=int)

    def _in_switch_order(self, law: Law, estimate: np.ndarray) -> np.ndarray:
        names = self.signals.estimates
        if not law.signals.estimates:
            return np.full((*estimate.shape[:-1], len(names)), np.nan)
        out = np.empty((*estimate.shape[:-1], len(names)))
        out[..., self._order(law)] = estimate
        return out

    def initial_state(self, batch: int | None = None) -> SwitchState:
        """Every run starts with the first law."""
        shape = () if batch is None else (batch,)
        return SwitchState(
            np.zeros(shape, dtype=np.int8),
            self.first.initial_state(batch),
            self.second.initial_state(batch),
            np.zeros(shape, dtype=np.int64),
        )

    def prediction(self, state: SwitchState) -> np.ndarray:
        """The active law's prediction, in the switch's estimate order (the second law's in
        its own frame: the region's angles about the centre)."""
        first = self._in_switch_order(self.first, self.first.prediction(state.first))
        second = self._in_switch_order(self.second, self.second.prediction(state.second))
        return np.where(np.expand_dims(state.mode == 1, -1), second, first)

    def seeded_state(self, estimate: np.ndarray) -> SwitchState:
        """With the first law active, seeded with ``estimate``."""
        estimate = np.asarray(estimate, dtype=float)
        batch = None if estimate.ndim == 1 else estimate.shape[0]
        fresh = self.initial_state(batch)
        return fresh._replace(first=self._seed(self.first, estimate))

    def _seed(self, law: Law, estimate: np.ndarray):
        if not law.signals.estimates:
            return law.seeded_state(estimate[..., :0])
        return law.seeded_state(estimate[..., self._order(law)])

    def _next_mode(
        self, before: np.ndarray, deviation: np.ndarray, samples: np.ndarray
    ) -> np.ndarray:
        inside = np.all(np.abs(deviation) < np.array(self.region.catch), axis=-1)
        inside &= samples * self.dt >= self.catch_after - 1e-9 * self.dt
        outside = np.any(np.abs(deviation) > np.array(self.region.release), axis=-1)
        mode = np.where((before == 0) & inside, 1, np.where((before == 1) & outside, 0, before))
        return mode.astype(np.int8)

    def _turned(self, estimate: np.ndarray, shift: np.ndarray, sign: float) -> np.ndarray:
        # the estimates the region's outputs read, moved by the readings' whole turns
        if not self.region.states:
            return estimate
        rows = [self.signals.estimates.index(n) for n in self.region.states]
        moved = np.array(estimate, dtype=float, copy=True)
        moved[..., rows] += sign * shift
        return moved

    def _step_one(self, state: SwitchState, y: np.ndarray, r) -> Step:
        # one run: the same decisions as the batch path, without gathering and scattering
        deviation, columns = self._deviation(y[None])
        shift = np.array(self.region.center) + deviation[0] - y[columns]
        before = np.asarray(state.mode)
        mode = self._next_mode(before, deviation[0], np.asarray(state.samples))
        first, second = state.first, state.second
        if mode != before:
            handed = self.prediction(state)  # in the outgoing law's frame
            if mode == 1:
                second = self._seed(self.second, self._turned(handed, shift, 1.0))
            else:
                first = self._seed(self.first, self._turned(handed, shift, -1.0))
        if mode == 1:
            readings = y.copy()
            readings[columns] = np.array(self.region.center) + deviation[0]
            part = self.second.step(second, readings, r)
            second, law = part.state, self.second
            estimate = self._turned(self._in_switch_order(law, part.estimate), shift, -1.0)
        else:
            part = self.first.step(first, y, r)
            first, law = part.state, self.first
            estimate = self._in_switch_order(law, part.estimate)
        return Step(SwitchState(mode, first, second, state.samples + 1), part.u, estimate)

    def _deviation(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        columns = [self.signals.outputs.index(o) for o in self.region.outputs]
        wrap = np.array(self.region.wrap)
        raw = y[:, columns] - np.array(self.region.center)
        return np.where(wrap, wrap_angle(raw), raw), np.array(columns, dtype=int)

    def step(self, state: SwitchState, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: choose each run's law (with hysteresis), hand over where the choice
        changed, step each law on its runs."""
        batch = batch_size(y)
        if batch is None:
            return self._step_one(state, np.asarray(y, dtype=float), r)
        y = np.asarray(y, dtype=float)
        r = np.broadcast_to(np.asarray(r, dtype=float), (batch,))
        deviation, columns = self._deviation(y)
        shift = np.array(self.region.center) + deviation - y[:, columns]
        before = np.asarray(state.mode)
        mode = self._next_mode(before, deviation, np.asarray(state.samples))
        first, second = state.first, state.second
        entering = np.flatnonzero((mode == 1) & (before == 0))
        if entering.size:
            handed = self._turned(self.prediction(take_runs(state, entering)), shift[entering], 1)
            second = put_runs(second, entering, self._seed(self.second, handed))
        leaving = np.flatnonzero((mode == 0) & (before == 1))
        if leaving.size:
            handed = self._turned(self.prediction(take_runs(state, leaving)), shift[leaving], -1)
            first = put_runs(first, leaving, self._seed(self.first, handed))
        # the second law sees the region's angles wrapped about the centre
        y_second = y.copy()
        y_second[:, columns] = np.array(self.region.center) + deviation
        u = np.empty((batch, len(self.signals.inputs)))
        estimate = np.empty((batch, len(self.signals.estimates)))
        for law, which, readings in ((self.first, 0, y), (self.second, 1, y_second)):
            rows = np.flatnonzero(mode == which)
            if rows.size == 0:
                continue
            whole = rows.size == batch
            own = first if which == 0 else second
            part_state = own if whole else take_runs(own, rows)
            part = law.step(part_state, readings if whole else readings[rows], r[rows])
            new_state = part.state if whole else put_runs(own, rows, part.state)
            if which == 0:
                first = new_state
            else:
                second = new_state
            u[rows] = part.u
            estimate[rows] = self._in_switch_order(law, part.estimate)
            if which == 1:
                estimate[rows] = self._turned(estimate[rows], shift[rows], -1.0)
        return Step(SwitchState(mode, first, second, state.samples + 1), u, estimate)


__all__ = [
    "CatchRegion",
    "HysteresisSwitch",
    "Law",
    "LinearController",
    "LinearPlant",
    "ObserverFeedback",
    "OpenLoop",
    "OutputPID",
    "Signals",
    "Step",
    "SwitchState",
    "batch_size",
    "closed_loop_matrix",
    "matvec",
    "put_runs",
    "simulate_linear",
    "take_runs",
]
