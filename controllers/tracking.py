"""Tracking a planned trajectory: time-varying LQR, a time-varying Kalman filter, and the law
that runs them (no MuJoCo: the linear models along the plan are given as arrays).

Along a nominal trajectory ``x_k, u_k`` (k = 0 … K, the last one the goal, held), the error
``e = x − x_k`` obeys ``e⁺ ≈ A_k·e + B_k·(u − u_k)``. The LQR recursion runs backwards from
the goal's steady-state Riccati solution, the Kalman recursion forwards from a stated initial
covariance; both at the law's sample period.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from controllers import _validate
from controllers.laws import Signals, Step, batch_size


def tvlqr(
    A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Gains ``K (K+1, m, n)`` for ``u = u_k − K_k·e`` along ``A (K+1, n, n)``, ``B (K+1, n, m)``.

    The last model is the goal's: its steady-state LQR (``P`` from the discrete Riccati
    equation) ends the recursion ``P_k = Q + A_kᵀ·P_{k+1}·(A_k − B_k·K_k)``,
    ``K_k = (R + B_kᵀ·P_{k+1}·B_k)⁻¹·B_kᵀ·P_{k+1}·A_k``. Returns the gains and ``P (K+1, n, n)``.
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    q, r = _validate.weights(Q, R, A.shape[1], B.shape[2])
    count = A.shape[0]
    p_next = scipy.linalg.solve_discrete_are(A[-1], B[-1], q, r)
    gains = np.empty((count, B.shape[2], A.shape[1]))
    costs = np.empty((count, A.shape[1], A.shape[1]))
    gains[-1] = np.linalg.solve(r + B[-1].T @ p_next @ B[-1], B[-1].T @ p_next @ A[-1])
    costs[-1] = p_next
    for k in range(count - 2, -1, -1):
        a, b = A[k], B[k]
        gains[k] = np.linalg.solve(r + b.T @ p_next @ b, b.T @ p_next @ a)
        p_next = q + a.T @ p_next @ (a - b @ gains[k])
        p_next = (p_next + p_next.T) / 2  # keep it symmetric against rounding
        costs[k] = p_next
    return gains, costs


def tv_kalman(
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    input_noise: float,
    state_noise: np.ndarray,
    measurement_noise: np.ndarray,
    initial: np.ndarray,
) -> np.ndarray:
    """Filter gains ``L (K+1, n, p)`` for ``ē = e⁻ + L_k·(y − ŷ)`` along the models: process
    noise of variance ``input_noise`` entering through ``B_k`` plus ``state_noise (n, n)``,
    measurement noise ``measurement_noise (p, p)``, the prediction's covariance at k = 0
    ``initial (n, n)``."""
    A, B, C = (np.asarray(v, dtype=float) for v in (A, B, C))
    rn = np.asarray(measurement_noise, dtype=float)
    p_prior = np.asarray(initial, dtype=float)
    gains = np.empty((A.shape[0], A.shape[1], C.shape[0]))
    for k in range(A.shape[0]):
        innovation = C @ p_prior @ C.T + rn
        gains[k] = np.linalg.solve(innovation, C @ p_prior).T
        posterior = (np.eye(A.shape[1]) - gains[k] @ C) @ p_prior
        p_prior = A[k] @ posterior @ A[k].T + input_noise * (B[k] @ B[k].T) + state_noise
        p_prior = (p_prior + p_prior.T) / 2
    return gains


def _apply(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    # matrices[..., i, j]·vectors[..., j], summed in an order that does not depend on the batch
    return np.sum(matrices * vectors[..., None, :], axis=-1)


@dataclass(frozen=True, kw_only=True)
class TrajectoryTracker:
    """Follows a nominal trajectory with time-varying LQR on a time-varying Kalman filter.

    Sample k reads ``y``, corrects the predicted error ``e⁻`` to ``ē = e⁻ + L_k·(y − C·(x_k +
    e⁻))``, applies ``u = clip(u_k − K_k·ē)`` and predicts ``e⁻ = A_k·ē + B_k·(u − u_k)``. After
    the last sample it holds the goal (the last model, gain and filter). State:
    ``[k, e⁻]``, shape ``(1 + n,)`` or ``(N, 1 + n)``; its estimate is ``x_k + ē``.
    """

    dt: float
    signals: Signals
    states: np.ndarray  # (K+1, n) nominal, absolute
    inputs: np.ndarray  # (K+1, m) nominal
    A: np.ndarray  # (K+1, n, n)
    B: np.ndarray  # (K+1, n, m)
    C: np.ndarray  # (p, n)
    gains: np.ndarray  # (K+1, m, n)
    filters: np.ndarray  # (K+1, n, p)
    u_max: float = np.inf
    _readings: np.ndarray = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        count, n = np.shape(self.states)
        m, p = np.shape(self.inputs)[1], np.shape(self.C)[0]
        expected = {
            "inputs": (count, m),
            "A": (count, n, n),
            "B": (count, n, m),
            "C": (p, n),
            "gains": (count, m, n),
            "filters": (count, n, p),
        }
        _validate.shapes(self, expected, self.signals)
        object.__setattr__(self, "_readings", self.states @ np.asarray(self.C, float).T)

    def linear(self) -> None:
        """Following a plan is time-varying: not one linear law."""
        return

    @property
    def samples(self) -> int:
        """Samples in the plan (the last one is the goal)."""
        return int(np.shape(self.states)[0])

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """At the plan's first sample, no error predicted."""
        n = np.shape(self.states)[1]
        return np.zeros(1 + n if batch is None else (batch, 1 + n))

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """``x_k + e⁻``, the estimate held for the coming sample."""
        state = np.asarray(state, dtype=float)
        k = state[..., 0].astype(int)
        return self.states[k] + state[..., 1:]

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """Holding the goal (the plan's last sample), predicting ``estimate``: how a run
        handed back by a balance law is taken on (the plan is not started again); NaN rows
        predict the goal itself."""
        estimate = np.asarray(estimate, dtype=float)
        state = self.initial_state(None if estimate.ndim == 1 else estimate.shape[0])
        state[..., 0] = self.samples - 1
        error = estimate - self.states[-1]
        state[..., 1:] = np.where(np.all(np.isfinite(error), axis=-1, keepdims=True), error, 0.0)
        return state

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample; ``r`` is not used."""
        batch_size(y)
        state = np.asarray(state, dtype=float)
        k = np.minimum(state[..., 0], self.samples - 1).astype(int)
        error = state[..., 1:]
        innovation = np.asarray(y, dtype=float) - self._readings[k] - _apply(self.C, error)
        corrected = error + _apply(self.filters[k], innovation)
        u = np.clip(self.inputs[k] - _apply(self.gains[k], corrected), -self.u_max, self.u_max)
        predicted = _apply(self.A[k], corrected) + _apply(self.B[k], u - self.inputs[k])
        following = np.minimum(k + 1, self.samples - 1).astype(float)
        next_state = np.concatenate([np.expand_dims(following, -1), predicted], axis=-1)
        return Step(next_state, u, self.states[k] + corrected)


__all__ = ["TrajectoryTracker", "tv_kalman", "tvlqr"]
