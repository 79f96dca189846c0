"""A law whose input reaches the plant a fixed time after its sample: its computation and
transfer time, declared (:class:`controllers.laws.LateInput`). No MuJoCo here."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.exceptions import InputError
from controllers.laws import Law, Signals, Step


@dataclass(frozen=True, eq=False)
class Delayed:
    """``law`` with its every input applied ``delay`` seconds after its sample (0 ≤ delay ≤
    the period); one run at a time, as every late input is."""

    law: Law
    delay: float

    def __post_init__(self) -> None:
        if not 0 <= self.delay <= self.law.dt:
            raise InputError(
                f"delay must be within one period, 0 to {self.law.dt} s; got {self.delay}"
            )

    @property
    def dt(self) -> float:
        """The law's period."""
        return self.law.dt

    @property
    def signals(self) -> Signals:
        """The law's signals."""
        return self.law.signals

    def initial_state(self, batch: int | None = None):
        """The law's."""
        if batch is not None:
            raise InputError("a law whose input arrives late runs one run at a time")
        return self.law.initial_state()

    def prediction(self, state) -> np.ndarray:
        """The law's."""
        return self.law.prediction(state)

    def seeded_state(self, estimate: np.ndarray):
        """The law's."""
        return self.law.seeded_state(estimate)

    def linear(self) -> None:
        """A late input is not the law's linear sample."""
        return

    def step(self, state, y, r=0.0) -> Step:
        """The law's step."""
        return self.law.step(state, y, r)

    def input_delay(self, state) -> float:
        """The declared delay."""
        return self.delay


__all__ = ["Delayed"]
