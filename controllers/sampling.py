"""A swing-up that samples: model-predictive path integral control (MPPI) on a model of the
rig, from any state, with no plan.

Every ``every`` control samples (one *MPC step*) the law draws ``samples`` input sequences
over ``horizon`` MPC steps about the sequence in hand (Gaussian, σ ``spread`` in the input's
unit, each clipped to ±``u_max``; the first sequence drawn is the one in hand itself), runs
the model along each (``rollouts``) and averages them weighted by ``exp(−cost/temperature)``
(the cost less the least, so the best sequence weighs 1). The noise is white (independent
from one MPC step to the next), except on a share ``colored`` of the sequences, where it is
correlated over ``correlation`` s (first-order: each step's is ``a`` times the step before's
plus ``√(1 − a²)`` times a fresh draw, ``a = exp(−h/correlation)``, the same σ): white noise
refines a swing, correlated noise tries whole pushes one way or the other. The cost of a run
of states ``x_0 … x_H`` and inputs ``u_0 … u_{H−1}``, per MPC step ``h`` s:

    Σ_{j<H} h·c(x_j) + terminal·(c(x_H) + energy·max(0, e(x_H))) + Σ_j h·effort·u_j²,
    c(x) = angle·d(x) + miss·[d(x) > up] + spin·|ẋ_angles|²
           + rate·|ẋ_angles|²   (where Σ_i (1 − cos) < near),
    d(x) = Σ_i w_i·(1 − cos(θ_i − θ_i*))

with ``θ = links·x`` the links' angles from the state (absolute angles, whatever the state's
own convention), ``θ*`` theirs at the goal, ``w`` the ``link_weights`` scaled to a mean of 1
(each link's length: ``d`` is then the tip's height below the goal's over the mean link's
length), ``miss`` a price on each second with the tip lower than ``up`` allows (the time it
is not up), ``spin`` a light price on the rates everywhere (a run pumped to spinning is not
on its way up), the rates weighed harder only close to the goal (a swing needs speed on
its way up), and ``e`` the model's energy above the goal's, over what a swing-up from rest
adds (``energy_gap``, given): a run that ends its horizon with more energy than the goal's
has too much to stop there and swings past it. The average, shifted one MPC step on, is the
next MPC step's sequence in hand: a warm start.

**Near the goal** (Σ_i (1 − cos) < ``near`` at the start of a solve) the last sequence drawn
is replaced by ``guide``'s, where given: the inputs a feedback law about the goal gives along
the model from that start (the balance design's gain, :mod:`pendsim.sampling`). Noise about a
sequence seldom balances the pendulum it starts beside, least of all from the fresh start a
run taken over there has; the feedback's sequence is one the weighted mean can lean on.

**Real time.** A solve starts from the readings at the beginning of an MPC step and the model's
state one MPC step ahead under the input already committed; its first input takes effect at
the next MPC step. The latency, :attr:`SampledSwingup.latency`, is one MPC step, whatever the
solve's wall time below it.

**The readings** must determine the state (``C`` square and invertible): the law runs on the
state they give, with no filter. The random numbers are each run's own, drawn from
``(seed, MPC steps solved)``: a run in a batch draws what it draws alone.

No MuJoCo here: the model's functions are given (:mod:`pendsim.sampling` builds them from the
analytic twin with casadi).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from controllers import _validate
from controllers.exceptions import DimensionError, InputError
from controllers.laws import Signals, Step, batch_size


class SampledState(NamedTuple):
    """A :class:`SampledSwingup`'s state (each field with the batch axis first in a batch).

    ``phase``: samples since the last solve; ``held``: the input held over this MPC step;
    ``sequence``: the inputs from the next MPC step on ``(H,)``; ``solved``: the MPC steps
    solved (the random numbers' stream); ``estimate``: the state predicted for the coming
    sample."""

    phase: np.ndarray
    held: np.ndarray
    sequence: np.ndarray
    solved: np.ndarray
    estimate: np.ndarray


@dataclass(frozen=True, kw_only=True)
class SampledSwingup:
    """MPPI from any state (see the module docstring).

    ``rollouts(x (n,), u (K, H))`` returns the model's states along each of ``K`` input
    sequences held over each MPC step, ``(K, H + 1, n)`` with ``x`` first; ``advance(x (n,),
    u)`` one MPC step; ``predict(x (N, n), u (N,))`` one control period. ``links (m, n)``
    gives the links' angles from the state, ``goal (n,)`` is the state aimed at, ``rates``
    the indices of the angle rates weighed near it. ``energy_gap(x (..., n))``: the model's
    energy less the goal's, over the goal's less the lowest equilibrium's (needed where
    ``energy`` prices it). ``guide(x (n,))``: the inputs ``(H,)`` a feedback law about the goal
    gives along the model from ``x``, tried near the goal (None: not tried).
    """

    dt: float
    signals: Signals
    every: int
    horizon: int
    samples: int
    spread: float
    temperature: float
    u_max: float
    C: np.ndarray
    goal: np.ndarray
    links: np.ndarray
    rates: tuple[int, ...]
    rollouts: Callable[[np.ndarray, np.ndarray], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    advance: Callable[[np.ndarray, float], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    predict: Callable[[np.ndarray, np.ndarray], np.ndarray] = dataclasses.field(
        repr=False, compare=False
    )
    angle: float = 5.0
    rate: float = 0.01
    near: float = 0.4
    terminal: float = 5.0
    effort: float = 0.001
    catch_rate: float = 2.0  # rad/s: the rates a catch may come at (arrived)
    link_weights: tuple[float, ...] = ()  # one per link (empty: each 1)
    miss: float = 0.0  # per second with d(x) above ``up`` (the tip not up)
    up: float = 0.2  # d(x) below which the tip counts as up
    spin: float = 0.0  # on the rates' squares everywhere
    colored: float = 0.0  # the share of the sequences whose noise is correlated
    correlation: float = 0.05  # s: that noise's correlation time
    energy: float = 0.0  # on the terminal state's energy above the goal's (energy_gap)
    energy_gap: Callable[[np.ndarray], np.ndarray] | None = dataclasses.field(
        default=None, repr=False, compare=False
    )
    guide: Callable[[np.ndarray], np.ndarray] | None = dataclasses.field(
        default=None, repr=False, compare=False
    )
    seed: int = 0

    def __post_init__(self) -> None:
        _validate.sample_period(self.dt)
        _validate.whole(self.every, "every", " of samples")
        _validate.whole(self.horizon, "horizon", f" of MPC steps ({self.every} periods each)")
        if int(self.samples) != self.samples or self.samples < 2:
            raise InputError(f"samples must be a whole number >= 2; got {self.samples}")
        for name in ("spread", "temperature", "u_max", "catch_rate", "up", "correlation"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"{name} must be finite and > 0; got {value}")
        for name in ("angle", "rate", "near", "terminal", "effort", "miss", "spin", "energy"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise InputError(f"{name} must be finite and >= 0; got {value}")
        if self.energy > 0 and self.energy_gap is None:
            raise InputError(
                f"energy={self.energy} prices the model's energy: give energy_gap; got None"
            )
        if not 0.0 <= self.colored <= 1.0:
            raise InputError(f"colored must be a share in [0, 1]; got {self.colored}")
        n = len(self.signals.estimates)
        c = np.asarray(self.C, dtype=float)
        if c.shape != (len(self.signals.outputs), n):
            raise DimensionError(
                f"C needs shape ({len(self.signals.outputs)}, {n}) (outputs, states); got {c.shape}"
            )
        if c.shape[0] != n or np.linalg.matrix_rank(c) < n:
            raise InputError(
                f"the readings must determine the state: expected {n} readings of rank {n}, "
                f"found {c.shape[0]} of rank {np.linalg.matrix_rank(c)}"
            )
        if np.shape(self.goal) != (n,):
            raise DimensionError(f"goal needs shape ({n},); got {np.shape(self.goal)}")
        if np.ndim(self.links) != 2 or np.shape(self.links)[1] != n:
            raise DimensionError(f"links needs shape (m, {n}); got {np.shape(self.links)}")
        weights = np.asarray(self.link_weights, dtype=float)
        if weights.size and (
            weights.shape != (np.shape(self.links)[0],)
            or not np.all(np.isfinite(weights) & (weights > 0))
        ):
            raise InputError(
                f"link_weights needs {np.shape(self.links)[0]} finite weights > 0 (or none); "
                f"got {self.link_weights}"
            )

    # --- the contract ---------------------------------------------------------------------

    def linear(self) -> None:
        """A sampling, re-planning law: not one linear law."""
        return

    @property
    def latency(self) -> float:
        """Seconds from the readings a solve starts at to its inputs taking effect: one MPC
        step (``every`` control periods)."""
        return self.every * self.dt

    def initial_state(self, batch: int | None = None) -> SampledState:
        """Nothing in hand: no input held, a sequence of zeros."""
        n = len(self.signals.estimates)
        one = SampledState(
            phase=np.asarray(0),
            held=np.asarray(0.0),
            sequence=np.zeros(self.horizon),
            solved=np.asarray(0),
            estimate=np.full(n, np.nan),
        )
        if batch is None:
            return one
        return SampledState(*(np.repeat(np.asarray(f)[None], batch, 0) for f in one))

    def seeded_state(self, estimate: np.ndarray) -> SampledState:
        """A run taken over at ``estimate`` (handed back by a balance law): as it starts."""
        estimate = np.asarray(estimate, dtype=float)
        state = self.initial_state(None if estimate.ndim == 1 else estimate.shape[0])
        return state._replace(estimate=estimate.copy())

    def prediction(self, state: SampledState) -> np.ndarray:
        """The state predicted for the coming sample."""
        return np.asarray(state.estimate, dtype=float)

    def arrived(self, state: SampledState) -> np.ndarray:
        """Whether each run may be caught (:attr:`controllers.switch.HysteresisSwitch.
        arrived`): its angle rates within ``catch_rate`` of the goal's; the angles are the
        switch's catch region's to judge."""
        estimate = np.asarray(state.estimate, dtype=float)
        gap = np.abs(estimate[..., list(self.rates)] - self.goal[list(self.rates)])
        return np.all(gap <= self.catch_rate, axis=-1)

    def step(
        self, state: SampledState, y: np.ndarray, r: np.ndarray | float = 0.0
    ) -> Step[SampledState]:
        """One sample; ``r`` is not used."""
        batch = batch_size(y)
        if batch is None:
            whole = SampledState(*(np.asarray(f)[None] for f in state))
            out = self.step(whole, np.asarray(y, dtype=float)[None], r)
            return Step(SampledState(*(f[0] for f in out.state)), out.u[0], out.estimate[0])
        y = np.asarray(y, dtype=float)
        x = np.linalg.solve(np.asarray(self.C, dtype=float), y.T).T
        held, sequence = state.held.astype(float), state.sequence.astype(float)
        solved = state.solved.copy()
        for i in np.flatnonzero(state.phase == 0):  # an MPC step begins: solve the next
            held[i] = sequence[i][0]
            warm = np.concatenate([sequence[i][1:], sequence[i][-1:]])
            ahead = np.asarray(self.advance(x[i], float(held[i])), dtype=float)
            sequence[i] = self.improve(ahead, warm, int(solved[i]))
            solved[i] += 1
        u = np.clip(held, -self.u_max, self.u_max)
        new = SampledState(
            phase=(state.phase + 1) % self.every,
            held=held,
            sequence=sequence,
            solved=solved,
            estimate=self.predict(x, u),
        )
        return Step(new, u[:, None], x)

    # --- the solve -------------------------------------------------------------------------

    def improve(self, start: np.ndarray, sequence: np.ndarray, draw: int) -> np.ndarray:
        """One MPPI update of ``sequence (H,)`` from ``start``, with the random numbers of
        stream ``draw``."""
        rng = np.random.default_rng([self.seed, draw])
        noise = rng.normal(0.0, self.spread, (self.samples, self.horizon))
        smooth = round(self.colored * self.samples)  # the first ones: correlated
        noise[:smooth] = self.correlated(noise[:smooth])
        noise[0] = 0.0  # the sequence in hand is one of the samples
        inputs = np.clip(sequence[None] + noise, -self.u_max, self.u_max)
        if self.guide is not None and self.nearby(start):
            inputs[-1] = np.clip(self.guide(start), -self.u_max, self.u_max)
        states = np.asarray(self.rollouts(start, inputs), dtype=float)
        costs = self.cost(states, inputs)
        weights = np.exp(-(costs - np.min(costs)) / self.temperature)
        return weights @ inputs / np.sum(weights)

    def nearby(self, x: np.ndarray) -> bool:
        """Whether state ``x (n,)`` is near the goal: Σ_i (1 − cos(θ_i − θ_i*)) < ``near``."""
        return bool(np.sum(self._per_link(np.asarray(x, dtype=float))) < self.near)

    def _per_link(self, states: np.ndarray) -> np.ndarray:
        # each link's 1 − cos of its angle from the goal's, (..., m)
        return 1 - np.cos((states - self.goal) @ np.asarray(self.links, dtype=float).T)

    def correlated(self, white: np.ndarray) -> np.ndarray:
        """``white (K, H)`` noise made first-order correlated over :attr:`correlation` s along
        each sequence, with the same σ in every step."""
        a = np.exp(-self.every * self.dt / self.correlation)
        noise = np.array(white, dtype=float)
        for j in range(1, noise.shape[1]):
            noise[:, j] = a * noise[:, j - 1] + np.sqrt(1 - a * a) * white[:, j]
        return noise

    def cost(self, states: np.ndarray, inputs: np.ndarray) -> np.ndarray:
        """Each run's cost (the module docstring): ``states (K, H+1, n)``, ``inputs (K, H)``
        → ``(K,)``."""
        h = self.every * self.dt
        links = np.asarray(self.links, dtype=float)
        per_link = self._per_link(states)
        weights = np.asarray(self.link_weights or np.ones(len(links)), dtype=float)
        away = per_link @ (weights / np.mean(weights))
        rates = np.sum((states[..., list(self.rates)] - self.goal[list(self.rates)]) ** 2, -1)
        near = np.sum(per_link, axis=-1) < self.near
        stage = (
            self.angle * away
            + self.miss * (away > self.up)
            + (self.spin + self.rate * near) * rates
        )
        final = stage[:, -1]
        if self.energy > 0 and self.energy_gap is not None:
            excess = np.asarray(self.energy_gap(states[:, -1]), dtype=float)
            final = final + self.energy * np.maximum(excess, 0.0)
        return (
            h * np.sum(stage[:, :-1], axis=1)
            + self.terminal * final
            + h * self.effort * np.sum(inputs**2, axis=1)
        )


__all__ = ["SampledState", "SampledSwingup"]
