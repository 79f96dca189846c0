"""The arithmetic of one real-time iteration (:mod:`controllers.predictive`): a time-varying
LQR along a linearised horizon, the condensed sensitivities of its states to its inputs, and
a dense QP solver (DAQP through casadi)."""

from __future__ import annotations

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


__all__ = ["condense", "daqp_solver", "riccati"]
