"""Gains from linear models: LQR, pole placement, integral servo, observers, Kalman filters.

Conventions: state feedback ``u = −K·x``; observers ``x̂' = A·x̂ + B·u + L·(y − C·x̂)``
(continuous) or the discrete one-step predictor ``x̂[k+1] = A·x̂[k] + B·u[k] + L·(y[k] − C·x̂[k])``.
Continuous time unless a function's name starts with ``d`` or it takes ``dt``. Every function
checks shapes, weights and controllability or observability (with the rank found) before any
solver runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from controllers import _validate
from controllers.exceptions import ControllabilityError, InputError, ObservabilityError


def _ctrb_rank(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.linalg.matrix_rank(control.ctrb(a, b)))


def require_controllable(a: np.ndarray, b: np.ndarray) -> None:
    """Raise :class:`ControllabilityError` with the Kalman rank unless (A, B) is controllable."""
    rank, n = _ctrb_rank(a, b), a.shape[0]
    if rank < n:
        raise ControllabilityError(f"(A, B) is not controllable: Kalman rank {rank} of {n}")


def require_observable(a: np.ndarray, c: np.ndarray) -> None:
    """Raise :class:`ObservabilityError` with the Kalman rank unless (A, C) is observable."""
    rank, n = int(np.linalg.matrix_rank(control.obsv(a, c))), a.shape[0]
    if rank < n:
        raise ObservabilityError(f"(A, C) is not observable: Kalman rank {rank} of {n}")


@dataclass(frozen=True)
class Gain:
    """A state-feedback gain ``K (m, n)`` for ``u = −K·x`` and the closed-loop poles it gives.

    ``S`` is the Riccati solution for LQR designs (None otherwise); ``dt`` the sample period
    (None: continuous).
    """

    K: np.ndarray
    poles: np.ndarray
    dt: float | None
    S: np.ndarray | None = None


def _closed_loop(a: np.ndarray, b: np.ndarray, k: np.ndarray) -> np.ndarray:
    return np.linalg.eigvals(a - b @ k)


def lqr(A, B, Q, R, N=None) -> Gain:
    """Continuous LQR: minimise ∫ xᵀQx + uᵀRu + 2xᵀNu; ``K = R⁻¹(BᵀS + Nᵀ)``."""
    a, b = _validate.pair(A, B)
    q, r = _validate.weights(Q, R, a.shape[0], b.shape[1])
    n_cross = np.zeros_like(b) if N is None else _validate.matrix(N, "N")
    require_controllable(a, b)
    s = scipy.linalg.solve_continuous_are(a, b, q, r, s=n_cross)
    k = np.linalg.solve(r, b.T @ s + n_cross.T)
    return Gain(K=k, poles=_closed_loop(a, b, k), dt=None, S=s)


def dlqr(A, B, Q, R, N=None, *, dt: float) -> Gain:
    """Discrete LQR at ``dt``: minimise Σ xᵀQx + uᵀRu + 2xᵀNu;
    ``K = (R + BᵀSB)⁻¹(BᵀSA + Nᵀ)``."""
    a, b = _validate.pair(A, B)
    dt = _validate.sample_period(dt)
    q, r = _validate.weights(Q, R, a.shape[0], b.shape[1])
    n_cross = np.zeros_like(b) if N is None else _validate.matrix(N, "N")
    require_controllable(a, b)
    s = scipy.linalg.solve_discrete_are(a, b, q, r, s=n_cross)
    k = np.linalg.solve(r + b.T @ s @ b, b.T @ s @ a + n_cross.T)
    return Gain(K=k, poles=_closed_loop(a, b, k), dt=dt, S=s)


def acker(A, B, poles, *, dt: float | None = None) -> Gain:
    """Single-input pole placement by Ackermann's formula, ``K = e_nᵀ·𝒞⁻¹·φ(A)``."""
    a, b = _validate.pair(A, B)
    if b.shape[1] != 1:
        raise InputError(f"acker needs a single input; B has {b.shape[1]} columns (use place)")
    p = _validate.poles(poles, a.shape[0])
    require_controllable(a, b)
    k = np.atleast_2d(np.asarray(control.acker(a, b, p), dtype=float))
    return Gain(K=k, poles=_closed_loop(a, b, k), dt=_validate.sample_period(dt))


def place(A, B, poles, *, dt: float | None = None) -> Gain:
    """Pole placement for one or several inputs (Ackermann for one, python-control's
    ``place`` otherwise, which cannot repeat a pole more often than the number of inputs)."""
    a, b = _validate.pair(A, B)
    if b.shape[1] == 1:
        return acker(a, b, poles, dt=dt)
    p = _validate.poles(poles, a.shape[0])
    require_controllable(a, b)
    _, counts = np.unique(np.round(p, 9), return_counts=True)
    if counts.max() > b.shape[1]:
        raise InputError(
            f"a pole repeats {counts.max()} times; with {b.shape[1]} inputs at most "
            f"{b.shape[1]} repeats can be placed"
        )
    k = np.asarray(control.place(a, b, p), dtype=float)
    return Gain(K=k, poles=_closed_loop(a, b, k), dt=_validate.sample_period(dt))


def servo_plant(A, B, C, *, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The plant augmented with ``ξ[k+1] = ξ[k] + dt·(r − C·x[k])`` (MATLAB ``lqi``, discrete).

    State ``[x; ξ]``; with ``u = −K·[x; ξ]`` the integrator drives ``C·x`` to ``r``.
    """
    a, b, c, _ = _validate.state_space(A, B, C)
    dt = _validate.sample_period(dt)
    n, p = a.shape[0], c.shape[0]
    a_aug = np.block([[a, np.zeros((n, p))], [-dt * c, np.eye(p)]])
    b_aug = np.vstack([b, np.zeros((p, b.shape[1]))])
    return a_aug, b_aug


def dlqi(A, B, C, Q, R, *, dt: float) -> Gain:
    """Discrete LQR with integral action on ``C·x`` (MATLAB ``lqi`` convention):
    ``Q`` weighs ``[x; ξ]``, ``K = [K_x, K_ξ]``."""
    a_aug, b_aug = servo_plant(A, B, C, dt=dt)
    return dlqr(a_aug, b_aug, Q, R, dt=dt)


def luenberger(A, C, poles) -> np.ndarray:
    """Full-order observer gain ``L (n, p)`` putting the eigenvalues of ``A − L·C`` at ``poles``
    (several outputs allowed, by duality with :func:`place`). The formula is the same in
    continuous and discrete time: the poles say which (s-plane or z-plane)."""
    a, c = _validate.matrix(A, "A"), _validate.matrix(C, "C")
    _validate.state_space(a, np.zeros((a.shape[0], 1)), c)
    p = _validate.poles(poles, a.shape[0])
    require_observable(a, c)
    if c.shape[0] == 1:
        return np.atleast_2d(np.asarray(control.acker(a.T, c.T, p), dtype=float)).T
    _, counts = np.unique(np.round(p, 9), return_counts=True)
    if counts.max() > c.shape[0]:
        raise InputError(
            f"a pole repeats {counts.max()} times; with {c.shape[0]} outputs at most "
            f"{c.shape[0]} repeats can be placed"
        )
    return np.asarray(control.place(a.T, c.T, p), dtype=float).T


@dataclass(frozen=True)
class KalmanGain:
    """Steady-state Kalman gains.

    ``L_predictor``: the one-step predictor ``x̂[k+1|k] = A·x̂[k|k−1] + B·u + L·(y − C·x̂[k|k−1])``
    (what python-control's ``dlqe`` returns). ``L_filter``: the innovation gain of the filter
    ``x̂[k|k] = x̂[k|k−1] + L_filter·(y − C·x̂[k|k−1])``, with ``L_predictor = A·L_filter``.
    ``P``: the a-priori error covariance. Continuous filters have ``L_filter = L_predictor``.
    """

    L_predictor: np.ndarray
    L_filter: np.ndarray
    P: np.ndarray
    dt: float | None


def kalman(A, G, C, Qn, Rn) -> KalmanGain:
    """Continuous steady-state Kalman–Bucy gain for ``ẋ = Ax + Bu + Gw``, ``y = Cx + v``."""
    a, g, c, _ = _validate.state_space(A, G, C)
    qn, rn = _validate.weights(Qn, Rn, g.shape[1], c.shape[0], names=("Qn", "Rn"))
    require_observable(a, c)
    p = scipy.linalg.solve_continuous_are(a.T, c.T, g @ qn @ g.T, rn)
    gain = p @ c.T @ np.linalg.inv(rn)
    return KalmanGain(L_predictor=gain, L_filter=gain, P=p, dt=None)


def dkalman(A, G, C, Qn, Rn, *, dt: float) -> KalmanGain:
    """Discrete steady-state Kalman filter for ``x⁺ = Ax + Bu + Gw``, ``y = Cx + v``."""
    a, g, c, _ = _validate.state_space(A, G, C)
    dt = _validate.sample_period(dt)
    qn, rn = _validate.weights(Qn, Rn, g.shape[1], c.shape[0], names=("Qn", "Rn"))
    require_observable(a, c)
    p = scipy.linalg.solve_discrete_are(a.T, c.T, g @ qn @ g.T, rn)
    filter_gain = p @ c.T @ np.linalg.inv(c @ p @ c.T + rn)
    return KalmanGain(L_predictor=a @ filter_gain, L_filter=filter_gain, P=p, dt=dt)


def dlqg(A, B, C, Q, R, Qn, Rn, *, dt: float, G=None) -> tuple[Gain, KalmanGain]:
    """Discrete LQG: :func:`dlqr` on ``(A, B, Q, R)`` and :func:`dkalman` with process noise
    ``Qn`` entering through ``G`` (default ``B``) and measurement noise ``Rn``.

    By the separation principle the loop's poles are the controller's and the estimator's.
    """
    gain = dlqr(A, B, Q, R, dt=dt)
    estimator = dkalman(A, B if G is None else G, C, Qn, Rn, dt=dt)
    return gain, estimator
