"""Two laws combined: the first runs until the readings enter a catch region, the second until
they leave a wider release region (a swing-up and a balance law, say)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from controllers.angles import wrap_angle
from controllers.exceptions import DimensionError, InputError
from controllers.laws import Law, Signals, Step, batch_size, put_runs, take_runs


@dataclass(frozen=True, kw_only=True)
class CatchRegion:
    """Where a :class:`HysteresisSwitch` hands a run to its second law, and when it hands back.

    The second law takes over once every output in ``outputs`` (sensor names) is within
    ``catch`` of ``center``; it gives the run back once any is farther than ``release``. Those
    marked in ``wrap`` are angles, compared modulo 2π about the centre and passed on to the
    second law wrapped into ``center ± π`` (an incremental encoder may have counted whole
    turns while swinging). ``states`` names the estimated state each output reads (or is
    empty): at a hand-over those estimates move by the same whole turns as the readings, so
    the incoming law's estimate is in its own frame.
    """

    outputs: tuple[str, ...]
    center: tuple[float, ...]
    catch: tuple[float, ...]
    release: tuple[float, ...]
    wrap: tuple[bool, ...]
    states: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.states and len(self.states) != len(self.outputs):
            raise DimensionError(
                f"states needs one entry per output ({len(self.outputs)}) or none; "
                f"got {len(self.states)}"
            )
        sizes = {len(v) for v in (self.center, self.catch, self.release, self.wrap)}
        if sizes != {len(self.outputs)}:
            raise DimensionError(
                f"center, catch, release and wrap need one entry per output "
                f"({len(self.outputs)}); got lengths {sorted(sizes)}"
            )
        for c, r in zip(self.catch, self.release, strict=True):
            if not 0 < c < r:
                raise InputError(
                    f"need 0 < catch < release for hysteresis; got catch={c}, release={r}"
                )


class SwitchState(NamedTuple):
    """A :class:`HysteresisSwitch`'s state: ``mode`` 0 (first law) or 1 (second), per run,
    each law's own state (the inactive one's is left as it was), and the samples stepped."""

    mode: np.ndarray
    first: Any
    second: Any
    samples: np.ndarray


@dataclass(frozen=True, kw_only=True)
class HysteresisSwitch:
    """Two laws combined: ``first`` runs until the readings enter ``region``'s catch zone,
    then ``second`` runs until they leave its release zone, and so on (a swing-up and a
    balance law, say).

    Both laws read the same outputs and drive the same inputs at the same period. At each
    hand-over the incoming law starts from the outgoing law's prediction (by state name, so
    both must estimate the same states, or the incoming one nothing) and then takes this
    sample's reading itself, so the estimate does not jump. The switch's estimate is the
    active law's, in ``first``'s order and in the encoders' frame (see
    :attr:`CatchRegion.states`). No run is caught before ``catch_after`` seconds, nor while
    ``arrived`` (given) says of the first law's state that it has not arrived.
    """

    first: Law
    second: Law
    region: CatchRegion
    # no catch before this many seconds (a swing-up whose path passes the catch zone fast on
    # its way)
    catch_after: float = 0.0
    # the first law's own word that a run may be caught: its state → a bool per run (a
    # re-planning swing-up that has arrived and settled); None: the region alone decides
    arrived: Callable[[Any], np.ndarray] | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.catch_after) and self.catch_after >= 0):
            raise InputError(
                f"catch_after must be a finite number of seconds ≥ 0; got {self.catch_after}"
            )
        one, two = self.first.signals, self.second.signals
        if (one.outputs, one.inputs) != (two.outputs, two.inputs):
            raise InputError(
                f"both laws must read and drive the same signals; first reads {one.outputs} "
                f"and drives {one.inputs}, second reads {two.outputs} and drives {two.inputs}"
            )
        if abs(self.first.dt - self.second.dt) > 1e-12 * self.first.dt:
            raise InputError(f"both laws need one period; got {self.first.dt} and {self.second.dt}")
        for law in (self.first, self.second):
            names = law.signals.estimates
            if names and set(names) != set(one.estimates or names):
                raise InputError(
                    f"the laws estimate different states: {one.estimates} and {two.estimates}"
                )
        unknown = [o for o in self.region.outputs if o not in one.outputs]
        if unknown:
            raise InputError(f"region outputs {unknown} are not read; outputs: {one.outputs}")
        unknown = [n for n in self.region.states if n not in self.signals.estimates]
        if unknown:
            raise InputError(
                f"region states {unknown} are not estimated; estimates: {self.signals.estimates}"
            )

    @property
    def dt(self) -> float:
        """The laws' common period, s."""
        return self.first.dt

    def linear(self) -> None:
        """Two laws and a switch between them are not one linear law."""
        return

    @property
    def signals(self) -> Signals:
        """The first law's signals; estimates are the states either law estimates."""
        one, two = self.first.signals, self.second.signals
        return Signals(one.outputs, one.inputs, one.estimates or two.estimates)

    def _order(self, law: Law) -> np.ndarray:
        # indices taking the switch's estimate order to ``law``'s
        names = self.signals.estimates
        return np.array([names.index(n) for n in law.signals.estimates], dtype=int)

    def _in_switch_order(self, law: Law, estimate: np.ndarray) -> np.ndarray:
        names = self.signals.estimates
        if not law.signals.estimates:
            return np.full((*estimate.shape[:-1], len(names)), np.nan)
        out = np.empty((*estimate.shape[:-1], len(names)))
        out[..., self._order(law)] = estimate
        return out

    def initial_state(self, batch: int | None = None) -> SwitchState:
        """Every run starts with the first law."""
        shape = () if batch is None else (batch,)
        return SwitchState(
            np.zeros(shape, dtype=np.int8),
            self.first.initial_state(batch),
            self.second.initial_state(batch),
            np.zeros(shape, dtype=np.int64),
        )

    def prediction(self, state: SwitchState) -> np.ndarray:
        """The active law's prediction, in the switch's estimate order (the second law's in
        its own frame: the region's angles about the centre)."""
        first = self._in_switch_order(self.first, self.first.prediction(state.first))
        second = self._in_switch_order(self.second, self.second.prediction(state.second))
        return np.where(np.expand_dims(state.mode == 1, -1), second, first)

    def seeded_state(self, estimate: np.ndarray) -> SwitchState:
        """With the first law active, seeded with ``estimate``."""
        estimate = np.asarray(estimate, dtype=float)
        batch = None if estimate.ndim == 1 else estimate.shape[0]
        fresh = self.initial_state(batch)
        return fresh._replace(first=self._seed(self.first, estimate))

    def _seed(self, law: Law, estimate: np.ndarray):
        if not law.signals.estimates:
            return law.seeded_state(estimate[..., :0])
        return law.seeded_state(estimate[..., self._order(law)])

    def _next_mode(
        self, before: np.ndarray, deviation: np.ndarray, samples: np.ndarray, first: Any
    ) -> np.ndarray:
        inside = np.all(np.abs(deviation) < np.array(self.region.catch), axis=-1)
        inside &= samples * self.dt >= self.catch_after - 1e-9 * self.dt
        if self.arrived is not None:
            inside &= np.asarray(self.arrived(first), dtype=bool)
        outside = np.any(np.abs(deviation) > np.array(self.region.release), axis=-1)
        mode = np.where((before == 0) & inside, 1, np.where((before == 1) & outside, 0, before))
        return mode.astype(np.int8)

    def _turned(self, estimate: np.ndarray, shift: np.ndarray, sign: float) -> np.ndarray:
        # the estimates the region's outputs read, moved by the readings' whole turns
        if not self.region.states:
            return estimate
        rows = [self.signals.estimates.index(n) for n in self.region.states]
        moved = np.array(estimate, dtype=float, copy=True)
        moved[..., rows] += sign * shift
        return moved

    def _step_one(self, state: SwitchState, y: np.ndarray, r) -> Step:
        # one run: the same decisions as the batch path, without gathering and scattering
        deviation, columns = self._deviation(y[None])
        shift = np.array(self.region.center) + deviation[0] - y[columns]
        before = np.asarray(state.mode)
        mode = self._next_mode(before, deviation[0], np.asarray(state.samples), state.first)
        first, second = state.first, state.second
        if mode != before:
            handed = self.prediction(state)  # in the outgoing law's frame
            if mode == 1:
                second = self._seed(self.second, self._turned(handed, shift, 1.0))
            else:
                first = self._seed(self.first, self._turned(handed, shift, -1.0))
        if mode == 1:
            readings = y.copy()
            readings[columns] = np.array(self.region.center) + deviation[0]
            part = self.second.step(second, readings, r)
            second, law = part.state, self.second
            estimate = self._turned(self._in_switch_order(law, part.estimate), shift, -1.0)
        else:
            part = self.first.step(first, y, r)
            first, law = part.state, self.first
            estimate = self._in_switch_order(law, part.estimate)
        return Step(SwitchState(mode, first, second, state.samples + 1), part.u, estimate)

    def _deviation(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        columns = [self.signals.outputs.index(o) for o in self.region.outputs]
        wrap = np.array(self.region.wrap)
        raw = y[:, columns] - np.array(self.region.center)
        return np.where(wrap, wrap_angle(raw), raw), np.array(columns, dtype=int)

    def step(self, state: SwitchState, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: choose each run's law (with hysteresis), hand over where the choice
        changed, step each law on its runs."""
        batch = batch_size(y)
        if batch is None:
            return self._step_one(state, np.asarray(y, dtype=float), r)
        y = np.asarray(y, dtype=float)
        r = np.broadcast_to(np.asarray(r, dtype=float), (batch,))
        deviation, columns = self._deviation(y)
        shift = np.array(self.region.center) + deviation - y[:, columns]
        before = np.asarray(state.mode)
        mode = self._next_mode(before, deviation, np.asarray(state.samples), state.first)
        first, second = state.first, state.second
        entering = np.flatnonzero((mode == 1) & (before == 0))
        if entering.size:
            handed = self._turned(self.prediction(take_runs(state, entering)), shift[entering], 1)
            second = put_runs(second, entering, self._seed(self.second, handed))
        leaving = np.flatnonzero((mode == 0) & (before == 1))
        if leaving.size:
            handed = self._turned(self.prediction(take_runs(state, leaving)), shift[leaving], -1)
            first = put_runs(first, leaving, self._seed(self.first, handed))
        # the second law sees the region's angles wrapped about the centre
        y_second = y.copy()
        y_second[:, columns] = np.array(self.region.center) + deviation
        u = np.empty((batch, len(self.signals.inputs)))
        estimate = np.empty((batch, len(self.signals.estimates)))
        for law, which, readings in ((self.first, 0, y), (self.second, 1, y_second)):
            rows = np.flatnonzero(mode == which)
            if rows.size == 0:
                continue
            whole = rows.size == batch
            own = first if which == 0 else second
            part_state = own if whole else take_runs(own, rows)
            part = law.step(part_state, readings if whole else readings[rows], r[rows])
            new_state = part.state if whole else put_runs(own, rows, part.state)
            if which == 0:
                first = new_state
            else:
                second = new_state
            u[rows] = part.u
            estimate[rows] = self._in_switch_order(law, part.estimate)
            if which == 1:
                estimate[rows] = self._turned(estimate[rows], shift[rows], -1.0)
        return Step(SwitchState(mode, first, second, state.samples + 1), u, estimate)


__all__ = ["CatchRegion", "HysteresisSwitch", "SwitchState"]
