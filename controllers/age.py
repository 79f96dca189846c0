"""A law fed readings of unknown age: the age estimated on line, the readings predicted to the
present across it.

A rig whose readings arrive late by a time it does not know (a bus, a filter, a driver's
buffer) — up to ``longest`` control periods — reads, every sample, a state some whole number
``d`` of periods old. :class:`ReadingAge` finds ``d`` from the readings and the inputs it has
applied, and hands the law it wraps the readings predicted from their sample to the present
with the model, across the ``d`` inputs applied since.

**Finding the age.** Each candidate age ``d = 0 … longest`` predicts this sample's readings
from the previous sample's, one period on under the input applied ``d`` periods before it::

    ŷ_d(t) = C·F(C⁻¹·y(t−1), u(t−1−d)),     s_d ← λ·s_d + Σ w·(y(t) − ŷ_d(t))²

(``F`` the model over one period, ``w`` the readings' weights: those an input moves within a
period, by their noise; ``λ = exp(−dt/memory)``, 1 for a ``memory`` of ``inf``: every sample
counts alike, an age being the rig's and not drifting within a run). The true age's
residual is the model's error and the noise; a wrong age's adds the input's change between
the two samples. The age in use moves only to a candidate whose score is below ``margin``
times its own (``margin < 1``), and only once ``longest + 1`` samples are scored (each
candidate's input in hand at least once): at rest, or with the model off and nothing to
tell the ages apart, it stays where it was (at first 0: the readings taken as fresh). A
small margin asks for a candidate that explains the readings, not one that explains them
a little better: a lag of the input (an actuator's first-order response) is fitted by an
age only in part.

What a feedback law does against a disturbance it does not model (a torque pulse) is a
lagged input that a wrong age can take for an explanation of it: a pulse makes the true
age's residual large and a wrong one's smaller. Scores that forget within a pulse's width
are moved by it; scores that keep the swing's evidence (a swing's inputs tell the ages
apart by far) are not.

**The present.** ``x(t) = F^d(C⁻¹·y(t), u(t−d), …, u(t−1))``, read back through ``C``. The
law wrapped sees fresh readings; its catch regions and estimators are unchanged.

No MuJoCo here: the model's period step ``predict(x (N, n), u (N,)) → (N, n)`` is given.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from controllers import _validate
from controllers.exceptions import InputError
from controllers.laws import Law, Signals, Step, batch_size, matvec


class AgeState(NamedTuple):
    """A :class:`ReadingAge`'s state (batch axis first in a batch): ``law``, the wrapped law's
    state; ``last``, the previous readings (NaN: none yet); ``inputs``, the last
    ``longest + 1`` inputs applied, oldest first; ``scores``, each candidate age's weighted
    residual (``s_d``, index ``d``); ``scored``, the samples scored; ``age``, the age in
    use, periods."""

    law: Any
    last: np.ndarray
    inputs: np.ndarray
    scores: np.ndarray
    scored: np.ndarray
    age: np.ndarray


@dataclass(frozen=True, kw_only=True)
class ReadingAge:
    """``law`` on readings of unknown age up to ``longest`` periods, estimated on line (see the
    module docstring). ``C (p, n)``: the readings' matrix, square and invertible (every state
    read); ``predict``: the model one period on; ``weights (p,)``: each reading's weight in the
    residual (≥ 0, one at least positive); ``memory``: the scores' time constant, s (inf:
    none); ``margin``: the score ratio below which the age in use moves."""

    law: Law
    C: np.ndarray
    predict: Callable[[np.ndarray, np.ndarray], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    weights: np.ndarray
    longest: int
    memory: float
    margin: float

    def __post_init__(self) -> None:
        c = np.asarray(self.C, dtype=float)
        p = len(self.law.signals.outputs)
        if c.shape != (p, p) or not np.all(np.isfinite(c)) or np.linalg.cond(c) > 1e12:
            raise InputError(
                f"C must be an invertible ({p}, {p}) matrix (every state read); got shape {c.shape}"
            )
        w = np.asarray(self.weights, dtype=float)
        if w.shape != (p,) or not (np.all(w >= 0) and np.any(w > 0)):
            raise InputError(
                f"weights must be {p} values >= 0, one at least positive; got {self.weights}"
            )
        _validate.samples(self.longest, "longest")
        if not self.memory >= self.law.dt:  # (NaN too; inf: no forgetting)
            raise InputError(
                f"memory must be a time constant of at least one period ({self.law.dt} s), "
                f"or inf; got {self.memory}"
            )
        if not 0 < self.margin < 1:  # (NaN too)
            raise InputError(f"margin must be a score ratio in (0, 1); got {self.margin}")

    @property
    def dt(self) -> float:
        """The law's period."""
        return self.law.dt

    @property
    def signals(self) -> Signals:
        """The law's signals."""
        return self.law.signals

    def linear(self) -> None:
        """The age is chosen on line: not a linear law."""
        return

    def initial_state(self, batch: int | None = None) -> AgeState:
        """The law's fresh state; no readings yet, the readings taken as fresh."""
        return self._around(self.law.initial_state(batch), batch)

    def prediction(self, state: AgeState) -> np.ndarray:
        """The law's (of the present)."""
        return self.law.prediction(state.law)

    def seeded_state(self, estimate: np.ndarray) -> AgeState:
        """The law seeded at ``estimate``; the age found afresh."""
        estimate = np.asarray(estimate, dtype=float)
        return self._around(self.law.seeded_state(estimate), batch_size(estimate))

    def _around(self, inner: Any, batch: int | None) -> AgeState:
        rows = 1 if batch is None else batch
        p, d = len(self.signals.outputs), self.longest + 1
        state = AgeState(
            law=inner,
            last=np.full((rows, p), np.nan),
            inputs=np.zeros((rows, d)),
            scores=np.zeros((rows, d)),
            scored=np.zeros(rows, dtype=int),
            age=np.zeros(rows, dtype=int),
        )
        if batch is None:
            return state._replace(**{f: getattr(state, f)[0] for f in state._fields[1:]})
        return state

    def step(self, state: AgeState, y: np.ndarray, r: np.ndarray | float = 0.0) -> Step:
        """One sample: score the ages, pick one, step the law on the readings brought to the
        present."""
        y = np.asarray(y, dtype=float)
        alone = batch_size(y) is None
        rows = y[None] if alone else y
        last, inputs, scores, scored, age = (
            (np.asarray(f)[None] if alone else np.asarray(f)) for f in state[1:]
        )
        c = np.asarray(self.C, dtype=float)
        inverse = np.linalg.inv(c)
        count, ages = len(rows), self.longest + 1
        seen = np.all(np.isfinite(last), axis=1)
        if np.any(seen):
            # every candidate's one-period prediction of these readings, (count·ages, n)
            start = np.repeat(matvec(inverse, last[seen]), ages, 0)
            lagged = inputs[seen][:, ::-1].reshape(-1)  # u(t−1−d), d = 0 … longest
            guessed = matvec(c, self.predict(start, lagged)).reshape(int(seen.sum()), ages, -1)
            miss = (rows[seen][:, None, :] - guessed) ** 2
            residual = np.sum(miss * np.asarray(self.weights, dtype=float), axis=-1)
            kept = np.exp(-self.dt / self.memory)
            scores = scores.copy()
            scores[seen] = kept * scores[seen] + residual
            scored = scored + seen
            best = np.argmin(scores, axis=1)
            held = scores[np.arange(count), age]
            better = scores[np.arange(count), best] < self.margin * held
            # not on the first few samples' say: every candidate's input in hand at least once
            age = np.where(seen & better & (scored > self.longest), best, age)
        present = matvec(inverse, rows)
        for j in range(int(np.max(age, initial=0))):  # row i: u(t − age_i + j), j < age_i
            among = np.flatnonzero(age > j)
            applied = inputs[among, ages - age[among] + j]
            present[among] = self.predict(present[among], applied)
        fresh = matvec(c, present)
        out = self.law.step(state.law, fresh[0] if alone else fresh, r)
        u = np.atleast_2d(np.asarray(out.u, dtype=float)).reshape(count, -1)
        new = AgeState(
            law=out.state,
            last=rows,
            inputs=np.concatenate([inputs[:, 1:], u[:, :1]], axis=1),
            scores=scores,
            scored=scored,
            age=age,
        )
        if alone:
            new = new._replace(**{f: getattr(new, f)[0] for f in new._fields[1:]})
        return Step(new, out.u, out.estimate)


__all__ = ["AgeState", "ReadingAge"]
