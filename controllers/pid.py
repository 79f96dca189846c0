"""Discrete PID in the parallel form the cart-pole report uses, as a pure step function.

``C(z) = Kp + Ki·Ts/(z − 1) + Kd / (Tf + Ts/(z − 1))`` on the error ``e = r − y``: forward-Euler
integrator and a first-order filtered derivative with time constant ``Tf``. Anti-windup by
conditional integration: the integrator holds while the output is saturated and the error
would drive it further into saturation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers import _validate
from controllers.exceptions import InputError


@dataclass(frozen=True, kw_only=True)
class PID:
    """Gains kp, ki (1/s), kd (s), derivative filter tf (s), period dt (s), output limit."""

    kp: float
    ki: float
    kd: float
    tf: float
    dt: float
    u_max: float = np.inf

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        for name in ("kp", "ki", "kd"):
            if not np.isfinite(getattr(self, name)):
                raise InputError(f"{name} must be finite; got {getattr(self, name)}")
        if not self.tf > 0:
            raise InputError(f"tf must be > 0 s (the derivative filter); got {self.tf}")
        if not self.u_max > 0:
            raise InputError(f"u_max must be > 0; got {self.u_max}")

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """``[integrator, derivative filter]``, both zero: shape ``(2,)`` or ``(batch, 2)``."""
        return np.zeros(2 if batch is None else (batch, 2))

    def step(self, state: np.ndarray, error: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """One sample: ``(state, e[k]) → (state⁺, u[k])``, ``u`` clipped to ±``u_max``.

        ``state`` is ``(2,)`` with a scalar error, or ``(N, 2)`` with errors ``(N,)``.
        Realisation: ``I[k] = I[k−1] + Ts·e[k−1]`` (the ``Ts/(z−1)`` term) and the derivative
        ``D[k] = (e[k] − w[k])/Tf`` with ``w[k+1] = w[k] + (Ts/Tf)·(e[k] − w[k])``, which is
        ``Kd·(z−1)/(Tf·(z−1) + Ts)`` exactly.
        """
        state = np.asarray(state, dtype=float)
        error = np.asarray(error, dtype=float)
        integral, filtered = state[..., 0], state[..., 1]
        derivative = (error - filtered) / self.tf
        unclipped = self.kp * error + self.ki * integral + self.kd * derivative
        u = np.clip(unclipped, -self.u_max, self.u_max)
        saturated = (u != unclipped) & (np.sign(self.ki * error) == np.sign(unclipped))
        new_integral = np.where(saturated, integral, integral + self.dt * error)
        new_filtered = filtered + (self.dt / self.tf) * (error - filtered)
        return np.stack([new_integral, new_filtered], axis=-1), u

    def transfer_function(self):
        """The linear controller (no saturation) as a python-control discrete TransferFunction."""
        import control

        z = control.TransferFunction.z
        ts = self.dt
        return self.kp + self.ki * ts / (z - 1) + self.kd / (self.tf + ts / (z - 1))

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The realisation :meth:`step` runs, ``(A, B, C, D)`` on state ``[I; w]`` from ``e`` to
        ``u`` (no saturation): ``I⁺ = I + Ts·e``, ``w⁺ = (1 − Ts/Tf)·w + (Ts/Tf)·e``,
        ``u = Ki·I − (Kd/Tf)·w + (Kp + Kd/Tf)·e``."""
        ratio = self.dt / self.tf
        a = np.array([[1.0, 0.0], [0.0, 1.0 - ratio]])
        b = np.array([[self.dt], [ratio]])
        c = np.array([[self.ki, -self.kd / self.tf]])
        d = np.array([[self.kp + self.kd / self.tf]])
        return a, b, c, d
