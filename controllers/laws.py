"""Discrete control laws as pure step functions: ``(state, y, r) → (state⁺, u, x̂)``.

A law holds only arrays; its step has no side effects and touches nothing but its arguments,
so a batch of runs can later call it with a leading batch axis. All signals are absolute
(not deviations): the law subtracts its operating point ``(x_op, y_op, u_op)`` itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers import _validate
from controllers.exceptions import DimensionError

ESTIMATOR_FORMS = ("predictor", "current")


@dataclass(frozen=True)
class ObserverFeedback:
    """State feedback on an observer's estimate, with optional integral action.

    Plant model (discrete at ``dt``, deviations): ``x⁺ = A·x + B·u``, ``y = C·x``.
    Estimator ``form``:
      * ``"predictor"``: ``x̂[k+1] = A·x̂[k] + B·u[k] + L·(y[k] − C·x̂[k])``, feedback on ``x̂[k]``;
      * ``"current"``: ``x̄ = x̂⁻ + L·(y[k] − C·x̂⁻)`` (``L`` the filter/innovation gain), feedback
        on ``x̄``, then ``x̂⁻[k+1] = A·x̄ + B·u[k]``.
    Integral action (``Ci`` given): ``ξ[k+1] = ξ[k] + dt·(r − Ci·x̂)`` (MATLAB lqi), and
    ``u = u_op − K·[x̂; ξ]``; otherwise ``u = u_op − K·(x̂ − x_ref)`` with ``x_ref`` zero.
    The applied input is clipped to ``±u_max`` and the estimator is fed the clipped value.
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
    u_max: float = np.inf
    form: str = "predictor"
    Ci: np.ndarray | None = None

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
            raise ValueError(f"form must be one of {', '.join(ESTIMATOR_FORMS)}; got {self.form!r}")

    @property
    def n_states(self) -> int:
        """Length of the law's state ``[x̂; ξ]``."""
        return np.shape(self.A)[0] + (0 if self.Ci is None else np.atleast_2d(self.Ci).shape[0])

    def initial_state(self) -> np.ndarray:
        """Estimate at the operating point, integrator empty."""
        return np.zeros(self.n_states)

    def seeded_state(self, x_estimate: np.ndarray) -> np.ndarray:
        """A state whose estimate is ``x_estimate`` (absolute), integrator empty."""
        state = self.initial_state()
        state[: np.shape(self.A)[0]] = np.asarray(x_estimate, dtype=float) - self.x_op
        return state

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0):
        """One sample: returns ``(state⁺, u, x̂)`` with ``x̂`` the absolute estimate used."""
        n = np.shape(self.A)[0]
        x_hat, xi = state[:n], state[n:]
        innovation = np.asarray(y, dtype=float) - self.y_op - self.C @ x_hat
        if self.form == "current":
            x_hat = x_hat + self.L @ innovation
        feedback = x_hat if self.Ci is None else np.concatenate([x_hat, xi])
        u = np.clip(self.u_op - self.K @ feedback, -self.u_max, self.u_max)
        du = u - self.u_op
        if self.form == "current":
            x_next = self.A @ x_hat + self.B @ du
        else:
            x_next = self.A @ x_hat + self.B @ du + self.L @ innovation
        if self.Ci is not None:
            reference = np.atleast_1d(np.asarray(r, dtype=float)) - self.Ci @ self.x_op
            xi = xi + self.dt * (reference - self.Ci @ x_hat)
        return np.concatenate([x_next, xi]), u, x_hat + self.x_op


@dataclass(frozen=True)
class OutputPID:
    """A :class:`controllers.pid.PID` on one measured output: ``e = r − (y[index] − y_op)``.

    Its state is the PID's ``[integrator, filter]``; it estimates nothing (``x̂`` is None).
    """

    pid: object  # controllers.pid.PID
    output: int
    y_op: float = 0.0

    @property
    def dt(self) -> float:
        """The PID's sample period, s."""
        return self.pid.dt

    def initial_state(self) -> np.ndarray:
        """Integrator and derivative filter empty."""
        return self.pid.initial_state()

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0):
        """One sample: ``(state⁺, u, None)``."""
        error = float(np.asarray(r).reshape(-1)[0]) - (float(y[self.output]) - self.y_op)
        state, u = self.pid.step(state, error)
        return state, np.array([u]), None


@dataclass(frozen=True)
class OpenLoop:
    """An input schedule, no feedback: ``u = level`` while ``start ≤ t < stop``, else ``u_rest``.

    Its state is the sample counter, so time is ``k·dt``.
    """

    dt: float
    level: float = 0.0
    start: float = 0.0
    stop: float = np.inf
    u_rest: float = 0.0

    def initial_state(self) -> np.ndarray:
        """Sample 0."""
        return np.zeros(1)

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0):
        """One sample: ``(state⁺, u, None)``; ``y`` and ``r`` are ignored."""
        t = state[0] * self.dt
        u = self.level if self.start <= t < self.stop else self.u_rest
        return state + 1.0, np.array([u]), None
