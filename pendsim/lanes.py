"""What the sampled-data loop carries per run (:mod:`pendsim.simulate`), compacted together
when runs stop: each value a *lane*, a Python float for one run and a numpy column ``(N,)``
for a batch."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pendsim.declarations import Disturbance
from pendsim.runs import Delay, Noise


@dataclass
class Lanes:
    """Everything the loop carries per run, compacted together (once) when runs stop: each
    value a float (one run) or a column ``(N,)`` (a batch), per sensor where it is a list."""

    # (a lane: a float for one run, a column for a batch; typed Any)
    alive: np.ndarray  # the original index of each running run
    steps: list[Any]  # each sensor's encoder step, a lane (None: read exactly)
    low: Any  # the actuator's range, lanes
    high: Any
    reference: Any
    pushes: list[list[tuple[int, Disturbance]]]  # each run's (dof, Disturbance) pairs
    noise: Noise | None
    jitter: Noise | None
    delay: Delay | None
    peak: Any = 0.0  # the largest |u| applied so far, a lane
    saturated: Any = 0  # samples at the whole authority so far, a lane
    # the input's first-order response (None: none), the input applied last, and the force
    # per unit input beyond the range (lanes)
    response: Any = None
    applied: Any = 0.0
    gain: Any = 0.0
    # each joint's smooth dry friction (cf, slope), lanes; None: none on any run
    friction: list[tuple[Any, Any]] | None = None

    def values(self, read: list[int]) -> tuple[Any, ...]:
        """The loop's locals: the running runs, (state index, encoder step) per sensor, the
        input range, the references, the kicks, the peaks and saturated counts so far."""
        # an exact sensor's step is None: it is read as it is
        encoders = list(zip(read, self.steps, strict=True))
        return (
            self.alive,
            encoders,
            self.low,
            self.high,
            self.reference,
            self.pushes,
            self.peak,
            self.saturated,
        )

    def keep(self, rows: np.ndarray) -> None:
        """Go on with the running runs ``rows`` (batch lanes only)."""
        self.alive = self.alive[rows]
        self.steps = [None if c is None else c[rows] for c in self.steps]
        self.low, self.high = self.low[rows], self.high[rows]
        self.reference = self.reference[rows]
        self.pushes = [self.pushes[i] for i in rows]
        self.peak, self.saturated = self.peak[rows], self.saturated[rows]
        if self.response is not None:
            self.response, self.applied = self.response[rows], self.applied[rows]
            self.gain = self.gain[rows]
        if self.friction is not None:
            self.friction = [(cf[rows], slope[rows]) for cf, slope in self.friction]
        for part in (self.noise, self.jitter, self.delay):
            if part is not None:
                part.keep(rows)


__all__ = ["Lanes"]
