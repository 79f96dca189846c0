"""Discrete PID in the parallel form the cart-pole report uses, as a pure step function, and
the law that runs one on a measured output.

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
from controllers.laws import (
    LinearController,
    Signals,
    Step,
    batch_size,
    no_estimate,
)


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


@dataclass(frozen=True)
class PIDSample:
    """A PID law's sample as data (what the C export writes): the :class:`PID` on reading
    ``index`` about ``y_op``, ``e = r − (y[index] − y_op)``; state ``[integrator, filter]``."""

    pid: PID
    index: int
    y_op: float

    def step_floats(
        self, state: list[float], y: list[float], r: float
    ) -> tuple[list[float], list[float], list[float]]:
        """One run's sample on Python floats: the IEEE operations :meth:`PID.step` performs
        on arrays, in the same order, so the numbers are the same."""
        pid = self.pid
        integral, filtered = state
        error = r - (y[self.index] - self.y_op)
        derivative = (error - filtered) / pid.tf
        unclipped = pid.kp * error + pid.ki * integral + pid.kd * derivative
        u = min(max(unclipped, -pid.u_max), pid.u_max)
        push = pid.ki * error
        same_way = (push > 0) - (push < 0) == (unclipped > 0) - (unclipped < 0)
        if not (u != unclipped and same_way):
            integral = integral + pid.dt * error
        filtered = filtered + (pid.dt / pid.tf) * (error - filtered)
        return [integral, filtered], [u], []


@dataclass(frozen=True, kw_only=True)
class OutputPID:
    """A :class:`PID` on one measured output: ``e = r − (y[output] − y_op)``.

    ``output`` names one of ``signals.outputs``. State: the PID's ``[integrator, filter]``;
    it estimates nothing.
    """

    pid: PID
    output: str
    signals: Signals
    y_op: float = 0.0

    def __post_init__(self) -> None:
        if self.output not in self.signals.outputs:
            raise InputError(
                f"output {self.output!r} is not read; signals.outputs are "
                f"{', '.join(self.signals.outputs)}"
            )
        if self.signals.estimates:
            raise InputError("a PID estimates nothing; signals.estimates must be empty")

    @property
    def dt(self) -> float:
        """The PID's sample period, s."""
        return self.pid.dt

    @property
    def u_max(self) -> float:
        """The PID's output limit."""
        return self.pid.u_max

    @property
    def _index(self) -> int:
        return self.signals.outputs.index(self.output)

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Integrator and derivative filter empty."""
        return self.pid.initial_state(batch)

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """Nothing is estimated: shape ``(0,)`` or ``(N, 0)``."""
        return no_estimate(None if np.ndim(state) == 1 else np.shape(state)[0])

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """Nothing to seed: a fresh state."""
        return self.initial_state(None if np.ndim(estimate) == 1 else np.shape(estimate)[0])

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(state⁺, u, empty)``."""
        y = np.asarray(y, dtype=float)
        error = np.asarray(r, dtype=float) - (y[..., self._index] - self.y_op)
        state, u = self.pid.step(state, error)
        return Step(state, u[..., None], no_estimate(batch_size(y)))

    # --- the law as a linear system -------------------------------------------------------

    def linear(self) -> OutputPID:
        """A PID is linear (with its output clipped and its integrator held there)."""
        return self

    def sample(self) -> PIDSample:
        """The PID on its output, as data."""
        return PIDSample(pid=self.pid, index=self._index, y_op=float(self.y_op))

    def linear_controller(self) -> LinearController:
        """The PID as a linear system from ``[y − y_op; r]`` to ``u`` (saturation left out)."""
        a, b, c, d = self.pid.state_space()
        p = len(self.signals.outputs)
        picks = np.zeros((1, p + 1))
        picks[0, self._index], picks[0, p] = -1.0, 1.0  # e = r − ỹ[output]
        y_op = np.zeros(p)
        y_op[self._index] = self.y_op
        return LinearController(
            A=a, B=b @ picks, C=c, D=d @ picks, dt=self.dt, y_op=y_op, u_op=np.zeros(1)
        )

    def design_model(self) -> None:
        """A PID runs no plant model."""
        return

    def state_feedback(self) -> None:
        """A PID feeds back an output, not the state."""
        return

    def estimator(self) -> None:
        """A PID estimates nothing."""
        return


__all__ = ["PID", "OutputPID", "PIDSample"]
