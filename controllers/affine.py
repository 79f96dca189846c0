"""One sample of a law that is affine in its state and readings, with its input clipped, as
data — and the straight-line code that runs it on Python floats or on numpy columns.

With ``v = [z; y; r]`` (the law's state, its absolute readings, the reference):

    o = offset + matrix·v            rows: u unclipped (m), z⁺ as if unclipped (nz),
                                     the estimate fed back (the rest)
    u = clip(o_u, ±u_max),   z⁺ = o_z + correction·(u − o_u)

The code is written out by one writer (:meth:`AffineSample.source`) as one line per row,
evaluated left to right with exact zeros left out, so Python floats (one run) and numpy
columns (a batch, one column per entry of ``v``) go through the same IEEE operations in the
same order: a batch member gets exactly the numbers it would get alone, and one run pays for a
few dozen float operations instead of numpy calls. The source is kept: ``print(sample.source(
floats=True))`` shows it, and it is registered with :mod:`linecache` under a name of its own,
so a traceback points at the generated line. The sample pickles as its arrays (the code is
written again where it is unpickled, on a Dask worker say).
"""

from __future__ import annotations

import functools
import hashlib
import linecache
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.exceptions import DimensionError


@dataclass(frozen=True, eq=False)
class AffineSample:
    """One sample as an affine map and a clip (see the module docstring).

    ``matrix (m + nz + e, nz + p + 1)`` and ``offset (m + nz + e,)`` over ``v = [z; y; r]``;
    ``correction (nz, m)`` carries the clipping into the next state; ``name`` names the
    generated functions (and their traceback lines); ``state_names`` what each entry of ``z``
    holds (what an export describes; empty: not given).
    """

    matrix: np.ndarray
    offset: np.ndarray
    correction: np.ndarray
    n_inputs: int
    n_states: int
    u_max: float
    name: str = "affine_sample"
    state_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        rows, columns = np.shape(self.matrix)
        m, nz = self.n_inputs, self.n_states
        if np.shape(self.offset) != (rows,):
            raise DimensionError(f"offset is {np.shape(self.offset)}; the matrix has {rows} rows")
        if np.shape(self.correction) != (nz, m):
            raise DimensionError(f"correction is {np.shape(self.correction)}; expected ({nz}, {m})")
        if rows < m + nz or columns < nz + 1:
            raise DimensionError(
                f"matrix is {rows}×{columns}; {m} inputs and {nz} states need at least "
                f"{m + nz} rows and {nz + 1} columns"
            )
        if not self.u_max > 0:
            raise DimensionError(f"u_max must be > 0; got {self.u_max}")
        if self.state_names and len(self.state_names) != nz:
            raise DimensionError(f"{len(self.state_names)} state names for {nz} states")

    @property
    def n_outputs(self) -> int:
        """How many readings ``y`` the sample takes."""
        return int(np.shape(self.matrix)[1]) - self.n_states - 1

    @property
    def n_estimates(self) -> int:
        """How many entries the estimate has."""
        return int(np.shape(self.matrix)[0]) - self.n_inputs - self.n_states

    def source(self, *, floats: bool) -> str:
        """The generated function: on Python floats (``floats=True``; returns three lists)
        or on numpy columns (returns a tuple of the u, z⁺ and estimate entries, each a column
        or a scalar where its row is constant)."""
        matrix = np.asarray(self.matrix, dtype=float)
        offset = np.asarray(self.offset, dtype=float)
        correction = np.asarray(self.correction, dtype=float)
        m, nz = self.n_inputs, self.n_states
        args = [*(f"z{j}" for j in range(nz)), *(f"y{j}" for j in range(self.n_outputs)), "r"]
        suffix = "floats" if floats else "columns"
        lines = [f"def {self.name}_{suffix}({', '.join(args)}):"]
        for i, row in enumerate(matrix):
            terms = [f"{float(c)!r} * {a}" for c, a in zip(row, args, strict=True) if c != 0.0]
            lines.append(f"    o{i} = " + " + ".join([repr(float(offset[i])), *terms]))
        bound = repr(float(self.u_max))
        finite = bool(np.isfinite(self.u_max))
        for j in range(m):
            gains = [(i, float(g)) for i, g in enumerate(correction[:, j]) if g != 0.0]
            if not finite:  # no limit: nothing to clip, nothing to correct
                lines.append(f"    u{j} = o{j}")
            elif floats:  # the correction only where the clip acted: z + g·0 is z
                lines += [
                    f"    u{j} = o{j}",
                    f"    if u{j} > {bound}:",
                    f"        u{j} = {bound}",
                    f"    elif u{j} < -{bound}:",
                    f"        u{j} = -{bound}",
                    f"    if u{j} != o{j}:",
                    f"        d = u{j} - o{j}",
                    *(f"        o{m + i} = o{m + i} + {g!r} * d" for i, g in gains),
                ]
            else:
                lines += [
                    f"    u{j} = minimum(maximum(o{j}, -{bound}), {bound})",
                    f"    d = u{j} - o{j}",
                    *(f"    o{m + i} = o{m + i} + {g!r} * d" for i, g in gains),
                ]
        states = [f"o{m + i}" for i in range(nz)]
        inputs = [f"u{j}" for j in range(m)]
        estimate = [f"o{i}" for i in range(m + nz, len(matrix))]
        if floats:
            parts = (", ".join(states), ", ".join(inputs), ", ".join(estimate))
            lines.append("    return [{}], [{}], [{}]".format(*parts))
        else:
            lines.append(
                "    return (" + "".join(f"{v}, " for v in inputs + states + estimate) + ")"
            )
        return "\n".join(lines) + "\n"

    @functools.cached_property
    def _floats(self) -> Callable:
        return _compiled(self.source(floats=True), f"{self.name}_floats")

    @functools.cached_property
    def _columns(self) -> Callable:
        return _compiled(self.source(floats=False), f"{self.name}_columns")

    def step_floats(
        self, z: list[float], y: list[float], r: float
    ) -> tuple[list[float], list[float], list[float]]:
        """One run's sample on Python floats: ``(z⁺, u, estimate)`` as lists."""
        return self._floats(*z, *y, r)

    def step(
        self, z: np.ndarray, y: np.ndarray, r: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A batch's sample: ``z (N, nz)``, ``y (N, p)``, ``r (N,)`` →
        ``(z⁺ (N, nz), u (N, m), estimate (N, e))``, each row the numbers
        :meth:`step_floats` gives that run alone."""
        batch = np.shape(y)[0]
        out = self._columns(*np.asarray(z, dtype=float).T, *np.asarray(y, dtype=float).T, r)
        columns = np.broadcast_arrays(*out, np.empty(batch))[:-1]
        m, nz = self.n_inputs, self.n_states
        return (
            _stack(columns[m : m + nz], batch),
            _stack(columns[:m], batch),
            _stack(columns[m + nz :], batch),
        )

    def __getstate__(self) -> dict[str, Any]:
        # the arrays; the compiled code is written again where it is needed
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_")}


def _stack(columns, batch: int) -> np.ndarray:
    return np.stack(columns, axis=-1) if len(columns) else np.zeros((batch, 0))


def _compiled(source: str, name: str) -> Callable:
    # compile under a file name of its own, registered with linecache (tracebacks show it)
    digest = hashlib.sha1(source.encode()).hexdigest()[:12]
    filename = f"<pendsim {name} {digest}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    namespace: dict[str, Any] = {"minimum": np.minimum, "maximum": np.maximum}
    exec(compile(source, filename, "exec"), namespace)
    return namespace[name]


__all__ = ["AffineSample"]
