"""An input schedule with no feedback: the open-loop experiments (a free response, a step)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers import _validate
from controllers.exceptions import InputError
from controllers.laws import Signals, Step, batch_size, no_estimate


@dataclass(frozen=True, kw_only=True)
class OpenLoop:
    """An input schedule, no feedback: ``u = level`` while ``start ≤ t < stop``, else ``u_rest``.

    State: the sample counter ``k`` (``(1,)`` or ``(N, 1)``), so time is ``k·dt``.
    """

    dt: float
    signals: Signals
    level: float = 0.0
    start: float = 0.0
    stop: float = np.inf
    u_rest: float = 0.0

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        if self.signals.estimates:
            raise InputError(
                "an open-loop schedule estimates nothing; signals.estimates must be empty"
            )

    def initial_state(self, batch: int | None = None) -> np.ndarray:
        """Sample 0."""
        return np.zeros(1 if batch is None else (batch, 1))

    def prediction(self, state: np.ndarray) -> np.ndarray:
        """Nothing is estimated."""
        return no_estimate(None if np.ndim(state) == 1 else np.shape(state)[0])

    def seeded_state(self, estimate: np.ndarray) -> np.ndarray:
        """Nothing to seed: sample 0."""
        return self.initial_state(None if np.ndim(estimate) == 1 else np.shape(estimate)[0])

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: ``Step(k + 1, u, empty)``; ``y`` and ``r`` are not used."""
        state = np.asarray(state, dtype=float)
        t = state[..., :1] * self.dt
        u = np.where((self.start <= t) & (t < self.stop), self.level, self.u_rest)
        return Step(state + 1.0, u, no_estimate(batch_size(y)))

    def linear(self) -> None:
        """A schedule in time is not a linear law of the readings."""
        return


__all__ = ["OpenLoop"]
