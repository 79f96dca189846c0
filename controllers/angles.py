"""Angles on the circle. A leaf module: numpy only, importable from anywhere."""

from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """``angle`` (rad) mapped into (−π, π], elementwise; shapes are kept."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)
