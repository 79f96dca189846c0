"""The arithmetic of one real-time iteration (:mod:`controllers.predictive`): a time-varying
LQR along a linearised horizon, the condensed sensitivities of its states to its inputs, and
a dense QP with soft rows, solved by DAQP through casadi."""

from __future__ import annotations

import functools

import numpy as np


def riccati(a: np.ndarray, b: np.ndarray, weights: np.ndarray, r: float) -> np.ndarray:
    """The time-varying LQR gains ``(H, n)`` of ``x⁺ = a_j·x + b_j·u`` (one input) with stage
    weights ``weights[j]`` and ``r``, ended by ``weights[H]``."""
    p = weights[-1]
    gains = np.empty(b.shape)
    for j in range(len(b) - 1, -1, -1):
        pb = p @ b[j]
        gains[j] = (pb @ a[j]) / (r + b[j] @ pb)
        p = weights[j] + a[j].T @ p @ (a[j] - np.outer(b[j], gains[j]))
        p = (p + p.T) / 2
    return gains


def condense(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The sensitivities ``dx_j/du_i = a_{j−1}···a_{i+1}·b_i`` (``i < j``, else 0) of
    ``x⁺ = a_j·x + b_j·u`` from a fixed start, as ``(H+1, n, H)``."""
    count, n = b.shape
    out = np.zeros((count + 1, n, count))
    for j in range(1, count + 1):
        out[j] = a[j - 1] @ out[j - 1]
        out[j, :, j - 1] = b[j - 1]
    return out


@functools.lru_cache(maxsize=32)
def daqp_solver(size: int, rows: int):
    """``qp(h, g, a, lba, uba, lbx, ubx)`` → ``(x, ok)``: min ½·xᵀ·h·x + gᵀ·x with
    ``lba ≤ a·x ≤ uba`` and ``lbx ≤ x ≤ ubx``, dense, by DAQP (casadi's interface)."""
    import casadi as ca

    solver = ca.conic(
        "mpc_qp",
        "daqp",
        {"h": ca.Sparsity.dense(size, size), "a": ca.Sparsity.dense(rows, size)},
        {"error_on_fail": False},
    )

    def solve(h, g, a, lba, uba, lbx, ubx):
        out = solver(h=h, g=g, a=a, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        ok = bool(solver.stats()["success"])
        return np.asarray(out["x"]).ravel(), ok

    return solve


def rail_rows(
    x: np.ndarray, sensitivity: np.ndarray, bound: tuple[int, float] | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rail as rows of the condensed problem: ``(rows, lower, upper)`` keeping the cart
    (state ``bound[0]``) of the states ``x (H+1, n)``, moved by ``sensitivity (H+1, n, H)``,
    inside ±``bound[1]`` at every step after the start (no rows without a ``bound``)."""
    if bound is None:
        count = sensitivity.shape[2]
        return np.zeros((0, count)), np.zeros(0), np.zeros(0)
    index, limit = bound
    return sensitivity[1:, index, :], -limit - x[1:, index], limit - x[1:, index]


def soft_qp(hessian, gradient, su, u, u_max, rows, lower, upper, penalties):
    """The step ``δv (H,)`` and whether the QP solved: min ½·δvᵀ·hessian·δv + gradientᵀ·δv
    with the inputs ``u + su·δv`` inside ±``u_max`` and ``lower ≤ rows·δv ≤ upper`` softened
    by one slack per row, priced by ``penalties`` (linear, quadratic) far above the tracking
    cost so it gives way only where the model cannot keep it at all (by
    :func:`daqp_solver`, one per problem size)."""
    horizon, count = len(gradient), rows.shape[0]
    size = horizon + count
    h = np.zeros((size, size))
    h[:horizon, :horizon] = hessian
    h[horizon:, horizon:] = 2 * penalties[1] * np.eye(count)
    g = np.concatenate([gradient, np.full(count, penalties[0])])
    slack = np.eye(count)
    inputs = np.hstack([su, np.zeros((horizon, count))])
    a = np.vstack([inputs, np.hstack([rows, -slack]), np.hstack([rows, slack])])
    lba = np.concatenate([-u_max - u, np.full(count, -np.inf), lower])
    uba = np.concatenate([u_max - u, upper, np.full(count, np.inf)])
    lbx = np.concatenate([np.full(horizon, -np.inf), np.zeros(count)])
    z, ok = daqp_solver(size, a.shape[0])(h, g, a, lba, uba, lbx, np.full(size, np.inf))
    return z[:horizon], ok


__all__ = ["condense", "daqp_solver", "rail_rows", "riccati", "soft_qp"]
