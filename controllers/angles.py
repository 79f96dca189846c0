"""Angles on the circle: wrapping, whole turns, the nearest of a path's samples. A leaf
module: numpy only, importable from anywhere."""

from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """``angle`` (rad) mapped into (−π, π], elementwise; shapes are kept."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


def whole_turns(x: np.ndarray, reference: np.ndarray, angles) -> np.ndarray:
    """The whole turns (2π·k on each index in ``angles``, 0 elsewhere) that bring
    ``reference``'s angles (``(n,)``, or ``(K, n)``: each row its own) nearest ``x``'s."""
    gap = np.asarray(x, dtype=float) - np.asarray(reference, dtype=float)
    turns = np.zeros_like(gap)
    index = list(angles)
    turns[..., index] = 2 * np.pi * np.round(gap[..., index] / (2 * np.pi))
    return turns


def nearest_sample(
    x: np.ndarray,
    states: np.ndarray,
    angles,
    scales: np.ndarray,
    box: float,
    *,
    bounds: np.ndarray | None = None,
) -> tuple[int, np.ndarray] | None:
    """The row of ``states (K, n)`` nearest ``x`` in the norm Σ((x − s − turns)/scales)²,
    each angle by its own whole turns, among the rows within ``box`` scales of ``x`` on every
    state and, where given, within ``bounds (n,)`` of it (each state's own, inf: none):
    ``(row, its turns)``, or None where no row is."""
    turns = whole_turns(x[None, :], states, angles)
    gap = x[None, :] - states - turns
    scaled = gap / scales
    near = np.abs(scaled) <= box
    if bounds is not None:
        near &= np.abs(gap) <= np.asarray(bounds, dtype=float)[None, :]
    inside = np.flatnonzero(np.all(near, axis=1))
    if inside.size == 0:
        return None
    best = int(inside[np.argmin(np.sum(scaled[inside] ** 2, axis=1))])
    return best, turns[best]
