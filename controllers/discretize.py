"""Continuous to discrete: zero-order hold, Tustin, and the pole map z = e^(p·Ts)."""

from __future__ import annotations

import control
import numpy as np

from controllers import _validate
from controllers.exceptions import InputError

METHODS = ("zoh", "tustin")


def c2d(A, B, C=None, D=None, *, dt: float, method: str = "zoh"):
    """Discretise ``(A, B, C, D)`` at ``dt`` by ``"zoh"`` or ``"tustin"`` (bilinear).

    Returns ``(Ad, Bd, Cd, Dd)``; C and D default to identity output and zero feed-through.
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    a, b, c, d = _validate.state_space(A, B, np.eye(np.shape(A)[0]) if C is None else C, D)
    dt = _validate.sample_period(dt)
    sysd = control.c2d(control.ss(a, b, c, d), dt, method=method)
    return (np.asarray(sysd.A), np.asarray(sysd.B), np.asarray(sysd.C), np.asarray(sysd.D))


def map_poles(poles, *, dt: float) -> np.ndarray:
    """Continuous poles to the z-plane: ``z = exp(p·dt)``."""
    dt = _validate.sample_period(dt)
    return np.exp(np.asarray(poles, dtype=complex) * dt)
