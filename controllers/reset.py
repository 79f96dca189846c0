"""A law interrupted on a schedule: at given instants a PID takes the rig to a given position of
one joint for a short while, then the law starts afresh from wherever that left the rig (the
ICRA 2025 competition's "global policy" test, where a swing-up must recover from any state)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from controllers.angles import wrap_angle
from controllers.exceptions import DimensionError, InputError
from controllers.laws import Law, Signals, Step, batch_size, put_runs


class ResetState(NamedTuple):
    """Per run: the law's own state, the PID's integral and last reading, the run's schedule
    ``(resets, 3)`` of ``[start s, duration s, target]``, the samples stepped, and whether the
    last sample was inside a reset."""

    inner: Any
    integral: np.ndarray
    previous: np.ndarray
    schedule: np.ndarray
    samples: np.ndarray
    resetting: np.ndarray


@dataclass(frozen=True, kw_only=True)
class ResetSchedule:
    """``inner``, except inside each run's reset windows, where a PID on ``output`` drives
    it towards the window's target: ``u = kp·e + ki·∫e dt − kd·ẏ`` with ``e`` the target
    minus the reading (wrapped when ``angle``) and ``ẏ`` read from ``rate_output`` (None: the
    reading's one-sample difference). When a window ends the inner law starts from a fresh
    state. ``schedule (runs, resets, 3)``: each run's ``[start, duration, target]`` rows; a
    batch of ``N`` takes the first ``N`` runs' schedules, one run the first.
    """

    inner: Law
    output: str
    rate_output: str | None
    gains: tuple[float, float, float]  # kp, ki, kd (the input's unit per unit of the output)
    schedule: np.ndarray
    angle: bool = True

    def __post_init__(self) -> None:
        outputs = self.inner.signals.outputs
        for name in (self.output, self.rate_output):
            if name is not None and name not in outputs:
                raise InputError(f"output {name!r} is not read; the law reads {outputs}")
        schedule = np.asarray(self.schedule, dtype=float)
        if schedule.ndim != 3 or schedule.shape[2] != 3:
            raise DimensionError(
                f"schedule needs shape (runs, resets, 3); got {np.shape(self.schedule)}"
            )
        if np.any(schedule[:, :, 1] <= 0):
            raise InputError("every reset needs a duration > 0 s")

    @property
    def dt(self) -> float:
        """The inner law's period, s."""
        return self.inner.dt

    @property
    def signals(self) -> Signals:
        """The inner law's signals."""
        return self.inner.signals

    def linear(self) -> None:
        """A law interrupted is not linear."""
        return

    def initial_state(self, batch: int | None = None) -> ResetState:
        """Every run starts with the inner law (a run of one is a batch of one)."""
        n = 1 if batch is None else batch
        schedule = np.asarray(self.schedule, dtype=float)
        if n > schedule.shape[0]:
            raise DimensionError(f"{n} runs; the schedule has {schedule.shape[0]}")
        return ResetState(
            self.inner.initial_state(n),
            np.zeros(n),
            np.full(n, np.nan),
            schedule[:n].copy(),
            np.zeros(n, dtype=np.int64),
            np.zeros(n, dtype=bool),
        )

    def prediction(self, state: ResetState) -> np.ndarray:
        """The inner law's prediction."""
        return self.inner.prediction(state.inner)

    def seeded_state(self, estimate: np.ndarray) -> ResetState:
        """A fresh state whose inner law is seeded with ``estimate``."""
        estimate = np.asarray(estimate, dtype=float)
        fresh = self.initial_state(None if estimate.ndim == 1 else estimate.shape[0])
        return fresh._replace(inner=self.inner.seeded_state(np.atleast_2d(estimate)))

    def active(self, state: ResetState) -> tuple[np.ndarray, np.ndarray]:
        """Per run: whether this sample lies in a reset window, and that window's target."""
        t = (state.samples * self.dt)[:, None]
        start, length, target = (state.schedule[:, :, i] for i in range(3))
        inside = (start <= t + 1e-9 * self.dt) & (t + 1e-9 * self.dt < start + length)
        which = np.argmax(inside, axis=1)
        rows = np.arange(len(which))
        return inside.any(axis=1), target[rows, which]

    def step(self, state: ResetState, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: the PID where a run is inside a reset, the inner law elsewhere (from a
        fresh state where a reset has just ended)."""
        one = batch_size(y) is None
        y = np.atleast_2d(np.asarray(y, dtype=float))
        n = y.shape[0]
        r = np.broadcast_to(np.asarray(r, dtype=float), (n,))
        outputs = self.signals.outputs
        reading = y[:, outputs.index(self.output)]
        inside, target = self.active(state)
        ended = np.flatnonzero(state.resetting & ~inside)
        inner = state.inner
        if ended.size:  # the law starts afresh from wherever the reset left the rig
            inner = put_runs(inner, ended, self.inner.initial_state(ended.size))
        part = self.inner.step(inner, y, r)
        error = target - reading
        if self.angle:
            error = wrap_angle(error)
        if self.rate_output is not None:
            rate = y[:, outputs.index(self.rate_output)]
        else:
            rate = np.where(np.isnan(state.previous), 0.0, (reading - state.previous) / self.dt)
        started = inside & ~state.resetting
        integral = np.where(started, 0.0, state.integral) + np.where(inside, error * self.dt, 0.0)
        kp, ki, kd = self.gains
        pid = kp * error + ki * integral - kd * rate
        u = np.where(inside[:, None], pid[:, None], part.u)
        new = ResetState(part.state, integral, reading, state.schedule, state.samples + 1, inside)
        if one:
            return Step(new, u[0], np.asarray(part.estimate)[0])
        return Step(new, u, part.estimate)


__all__ = ["ResetSchedule", "ResetState"]
