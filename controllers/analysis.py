"""Structural analysis of a linear model: modes, controllability, observability, transfer zeros.

Everything works on arrays; continuous time when ``dt`` is None, discrete at ``dt`` otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from controllers import _validate
from controllers.exceptions import InputError


@dataclass(frozen=True)
class Channel:
    """The SISO transfer function from one input to one output: its poles and zeros."""

    input_name: str
    output_name: str
    poles: np.ndarray
    zeros: np.ndarray


@dataclass(frozen=True)
class Analysis:
    """Eigenvalues, Kalman ranks with condition numbers, and each channel's poles and zeros."""

    eigenvalues: np.ndarray
    controllability_rank: int
    controllability_condition: float
    observability_rank: int
    observability_condition: float
    n_states: int
    channels: tuple[Channel, ...]
    dt: float | None

    @property
    def controllable(self) -> bool:
        """Kalman rank of ``[B, AB, …]`` equals the state dimension."""
        return self.controllability_rank == self.n_states

    @property
    def observable(self) -> bool:
        """Kalman rank of ``[C; CA; …]`` equals the state dimension."""
        return self.observability_rank == self.n_states

    @property
    def unstable_eigenvalues(self) -> np.ndarray:
        """Modes outside the stability region (Re > 0, or |z| > 1 when discrete)."""
        if self.dt is None:
            return self.eigenvalues[self.eigenvalues.real > 0]
        return self.eigenvalues[np.abs(self.eigenvalues) > 1]


def condition_number(matrix: np.ndarray) -> float:
    """2-norm condition number ``σ_max/σ_min`` (``inf`` when rank-deficient)."""
    singular = np.linalg.svd(matrix, compute_uv=False)
    return float(singular[0] / singular[-1]) if singular[-1] > 0 else float("inf")


def analyze(
    A: object,
    B: object,
    C: object,
    D: object | None = None,
    *,
    dt: float | None = None,
    input_names: Sequence[str] | None = None,
    output_names: Sequence[str] | None = None,
) -> Analysis:
    """Analyse ``(A, B, C, D)``: shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``."""
    a, b, c, d = _validate.state_space(A, B, C, D)
    dt = _validate.sample_period(dt)
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    inputs = list(input_names) if input_names is not None else [f"u{i}" for i in range(m)]
    outputs = list(output_names) if output_names is not None else [f"y{i}" for i in range(p)]
    if len(inputs) != m:
        raise InputError(f"input_names has {len(inputs)} names; B has {m} columns")
    if len(outputs) != p:
        raise InputError(f"output_names has {len(outputs)} names; C has {p} rows")
    ctrb = control.ctrb(a, b)
    obsv = control.obsv(a, c)
    system = control.ss(a, b, c, d, dt if dt is not None else 0)
    channels = []
    for j, input_name in enumerate(inputs):
        for i, output_name in enumerate(outputs):
            siso = system[i, j]  # invariant zeros of the state-space channel, not of ss2tf's
            channels.append(  # numerator, whose rounding leaves spurious zeros near 1e14
                Channel(input_name, output_name, np.asarray(siso.poles()), np.asarray(siso.zeros()))
            )
    return Analysis(
        eigenvalues=np.linalg.eigvals(a),
        controllability_rank=int(np.linalg.matrix_rank(ctrb)),
        controllability_condition=condition_number(ctrb),
        observability_rank=int(np.linalg.matrix_rank(obsv)),
        observability_condition=condition_number(obsv),
        n_states=n,
        channels=tuple(channels),
        dt=dt,
    )
