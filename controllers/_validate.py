"""Input checks shared by the design functions: shapes, finiteness, sample period."""

from __future__ import annotations

import numpy as np

from controllers.exceptions import DimensionError


def matrix(value: object, name: str) -> np.ndarray:
    """``value`` as a finite 2-D float array (a 1-D one is taken as a column)."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2:
        raise DimensionError(f"{name} must be 2-D; got {array.ndim}-D with shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def state_space(
    A: object, B: object, C: object | None = None, D: object | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Check ``A (n, n)``, ``B (n, m)``, ``C (p, n)``, ``D (p, m)``; missing D is zeros."""
    a, b = matrix(A, "A"), matrix(B, "B")
    n = a.shape[0]
    if a.shape != (n, n):
        raise DimensionError(f"A must be square; got {a.shape[0]}×{a.shape[1]}")
    if b.shape[0] != n:
        raise DimensionError(f"B has {b.shape[0]} rows; A is {n}×{n}")
    if C is None:
        return a, b, None, None
    c = matrix(C, "C")
    if c.shape[1] != n:
        raise DimensionError(f"C has {c.shape[1]} columns; A is {n}×{n}")
    d = np.zeros((c.shape[0], b.shape[1])) if D is None else matrix(D, "D")
    if d.shape != (c.shape[0], b.shape[1]):
        raise DimensionError(
            f"D is {d.shape[0]}×{d.shape[1]}; C and B make it {c.shape[0]}×{b.shape[1]}"
        )
    return a, b, c, d


def sample_period(dt: float | None) -> float | None:
    """``None`` (continuous) or a positive finite period in seconds."""
    if dt is None:
        return None
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be None (continuous) or a positive number of seconds; got {dt}")
    return float(dt)
