"""Augmented random search (ARS, Mania et al. 2018) over linear policies, numpy only.

The policy is ``u = M·(o − μ)/σ``; with ``μ, σ`` running statistics of the observations seen
this is V2-t, and with the statistics held at (0, 1) and the observations pre-scaled by the
caller it is V1-t.
Each iteration perturbs ``M`` along ``n_directions`` random directions both ways, keeps the
``top_directions`` best by ``max(r₊, r₋)``, and steps along them scaled by the standard
deviation of their returns. Learning needs only ``rollout(policy) -> (return, observations)``;
it knows nothing of the system behind it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from controllers.exceptions import InputError


@dataclass(frozen=True)
class ARSConfig:
    """Step size α, exploration noise ν, directions N and the best b of them used."""

    step_size: float = 0.02
    noise: float = 0.03
    n_directions: int = 8
    top_directions: int = 4

    def __post_init__(self) -> None:
        if not 1 <= self.top_directions <= self.n_directions:
            raise InputError(
                f"need 1 <= top_directions <= n_directions; got "
                f"{self.top_directions} and {self.n_directions}"
            )
        if not (self.step_size > 0 and self.noise > 0):
            raise InputError("step_size and noise must be > 0")


@dataclass(frozen=True)
class LinearPolicy:
    """``u = M·(o − mean)/std``: ``M (n_act, n_obs)``."""

    M: np.ndarray
    mean: np.ndarray
    std: np.ndarray

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The action for one flat observation."""
        return self.M @ ((np.asarray(observation, dtype=float) - self.mean) / self.std)


@dataclass(frozen=True)
class RunningStats:
    """Count, mean and sum of squared deviations (Welford), per observation entry."""

    count: float
    mean: np.ndarray
    m2: np.ndarray

    @classmethod
    def empty(cls, n: int) -> RunningStats:
        """No observations yet."""
        return cls(0.0, np.zeros(n), np.zeros(n))

    def update(self, observations: np.ndarray) -> RunningStats:
        """Merged with a batch ``(k, n)`` of observations (Chan et al.'s parallel update)."""
        batch = np.atleast_2d(observations)
        k = batch.shape[0]
        if k == 0:
            return self
        b_mean, b_m2 = batch.mean(axis=0), ((batch - batch.mean(axis=0)) ** 2).sum(axis=0)
        total = self.count + k
        delta = b_mean - self.mean
        mean = self.mean + delta * k / total
        m2 = self.m2 + b_m2 + delta**2 * self.count * k / total
        return RunningStats(total, mean, m2)

    @property
    def std(self) -> np.ndarray:
        """Standard deviation, 1 where too few samples or no spread."""
        if self.count < 2:
            return np.ones_like(self.mean)
        std = np.sqrt(self.m2 / (self.count - 1))
        return np.where(std > 1e-8, std, 1.0)


def ars_iteration(
    M: np.ndarray,
    stats: RunningStats,
    rollout: Callable[[LinearPolicy], tuple[float, np.ndarray]],
    rng: np.random.Generator,
    config: ARSConfig = ARSConfig(),
) -> tuple[np.ndarray, RunningStats, float]:
    """One ARS step: ``(M, stats) → (M⁺, stats⁺, mean return of the perturbed rollouts)``."""
    mean, std = stats.mean, stats.std
    deltas = rng.standard_normal((config.n_directions, *M.shape))
    returns: dict[float, list[float]] = {1.0: [], -1.0: []}
    seen = []
    for delta in deltas:
        for sign in (1.0, -1.0):
            ret, observations = rollout(LinearPolicy(M + sign * config.noise * delta, mean, std))
            returns[sign].append(ret)
            seen.append(np.atleast_2d(observations))
    plus, minus = np.array(returns[1.0]), np.array(returns[-1.0])
    best = np.argsort(-np.maximum(plus, minus))[: config.top_directions]
    spread = np.concatenate([plus[best], minus[best]]).std()
    spread = spread if spread > 0 else 1.0
    step = np.tensordot(plus[best] - minus[best], deltas[best], axes=1)
    M = M + config.step_size / (config.top_directions * spread) * step
    stats = stats.update(np.concatenate(seen)) if seen else stats
    return M, stats, float(np.mean(np.concatenate([plus, minus])))
