"""Discrete PID in the parallel form the cart-pole report uses, as a pure step function.

``C(z) = Kp + Ki·Ts/(z − 1) + Kd / (Tf + Ts/(z − 1))`` on the error ``e = r − y``: forward-Euler
integrator and a first-order filtered derivative with time constant ``Tf``. Anti-windup by
conditional integration: the integrator holds while the output is saturated and the error
would drive it further into saturation.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from controllers import _validate


@dataclass(frozen=True)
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
                raise ValueError(f"{name} must be finite; got {getattr(self, name)}")
        if not self.tf > 0:
            raise ValueError(f"tf must be > 0 s (the derivative filter); got {self.tf}")
        if not self.u_max > 0:
            raise ValueError(f"u_max must be > 0; got {self.u_max}")

    def initial_state(self) -> np.ndarray:
        """``[integrator, derivative filter state]``, both zero."""
        return np.zeros(2)

    def step(self, state: np.ndarray, error: float) -> tuple[np.ndarray, float]:
        """One sample: ``(state, e[k]) → (state⁺, u[k])``, ``u`` clipped to ±``u_max``.

        Realisation: ``I[k] = I[k−1] + Ts·e[k−1]`` (the ``Ts/(z−1)`` term) and the derivative
        ``D[k] = (e[k] − w[k])/Tf`` with ``w[k+1] = w[k] + (Ts/Tf)·(e[k] − w[k])``, which is
        ``Kd·(z−1)/(Tf·(z−1) + Ts)`` exactly.
        """
        integral, filtered = state
        derivative = (error - filtered) / self.tf
        unclipped = self.kp * error + self.ki * integral + self.kd * derivative
        u = float(np.clip(unclipped, -self.u_max, self.u_max))
        saturated = u != unclipped and np.sign(self.ki * error) == np.sign(unclipped)
        new_integral = integral if saturated else integral + self.dt * error
        new_filtered = filtered + (self.dt / self.tf) * (error - filtered)
        return np.array([new_integral, new_filtered]), u

    def transfer_function(self):
        """The linear controller (no saturation) as a python-control discrete TransferFunction."""
        z = control.TransferFunction.z
        ts = self.dt
        return self.kp + self.ki * ts / (z - 1) + self.kd / (self.tf + ts / (z - 1))
