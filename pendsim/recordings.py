"""Recordings of a rig: time, its encoder readings and the input applied (the format in
``docs/identification.md``), read and written with one-line errors; what the MJCF reads under a
recorded input; and synthetic recordings of a chosen rig, for testing a fit."""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from pendsim import rigs
from pendsim.encoders import quantize
from pendsim.errors import InputError
from pendsim.files import read_table, write_text
from pendsim.mjstate import StateMap, steps_per_sample
from pendsim.physics import RolloutPhysics
from pendsim.physics import threads as threads_for
from pendsim.rig import Rig

MIN_ROWS = 10


@dataclass(frozen=True)
class Recording:
    """``time (N,)``, ``readings {sensor: (N,)}`` (the encoders' values, rad or m) and the input
    ``u (N,)`` held from each sample to the next, of one rig."""

    rig: Rig
    time: np.ndarray
    readings: dict
    u: np.ndarray

    @property
    def dt(self) -> float:
        """The sample period, s."""
        return float(self.time[1] - self.time[0])

    def matrix(self) -> np.ndarray:
        """The readings as ``(N, p)`` in the rig's sensor order."""
        return np.column_stack([self.readings[s] for s in self.rig.sensors])


def columns(rig: Rig) -> list[str]:
    """A recording's columns for ``rig``: ``time``, each encoder, ``u``."""
    return ["time", *rig.sensors, "u"]


def read_recording(
    rig: str | Rig, path: str | os.PathLike, *, name: str = "--measured"
) -> Recording:
    """A recording of ``rig`` from CSV (header ``time,<sensors>,u``; ``#`` lines are
    comments).

    Raises:
        InputError: one line, naming ``name`` and, where it is one row's fault, the row (the
            file's line, comments counted): unreadable, a row not of numbers
            (:func:`pendsim.files.read_table`), missing columns, fewer than ten rows, time not
            increasing, or a sample period that is not the rig's control period.
    """
    rig = rigs.get(rig)
    expected = columns(rig)
    table = read_table(path, name=name)
    header, rows = table.header, table.lines
    missing = [c for c in expected if c not in header]
    if missing:
        raise InputError(
            f"{name} {str(path)!r} row {rows[0]}: missing column(s) {', '.join(missing)}; "
            f"expected {','.join(expected)}"
        )
    data = np.array(table.values, dtype=float).reshape(-1, len(header))
    if len(data) < MIN_ROWS:
        raise InputError(f"{name} {str(path)!r} has {len(data)} rows; at least {MIN_ROWS} needed")
    time = data[:, header.index("time")]
    dt = rig.control_period
    gaps = np.diff(time)
    for k in np.flatnonzero(gaps <= 0)[:1]:
        raise InputError(
            f"{name} {str(path)!r} row {rows[k + 2]}: time {time[k + 1]:g} s does not increase"
        )
    for k in np.flatnonzero(np.abs(gaps - dt) > 1e-6 * dt + 1e-9)[:1]:
        raise InputError(
            f"{name} {str(path)!r} row {rows[k + 2]}: a sample period of {gaps[k]:g} s; "
            f"the rig runs at {dt:g} s"
        )
    readings = {s: data[:, header.index(s)] for s in rig.sensors}
    return Recording(rig, time - time[0], readings, data[:, header.index("u")])


def recording_text(recording: Recording, *, comment: str = "") -> str:
    """``recording`` as the CSV :func:`read_recording` reads, ``comment`` lines first."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines.append(",".join(columns(recording.rig)))
    values = np.column_stack([recording.time, recording.matrix(), recording.u])
    lines += [",".join(f"{v:.10g}" for v in row) for row in values]
    return "\n".join(lines) + "\n"


def write_recording(recording: Recording, path: str | os.PathLike, *, comment: str = "") -> Path:
    """``recording`` as CSV, written atomically."""
    return write_text(path, recording_text(recording, comment=comment))


def simulate_readings(
    rig: Rig,
    params_list,
    recording: Recording,
    *,
    offsets: np.ndarray | None = None,
    delays: np.ndarray | None = None,
    threads: int | None = None,
) -> np.ndarray:
    """Each parameter set's encoder positions (unrounded) at every sample of ``recording``,
    its input held over each period, from rest at the first readings plus ``offsets``
    (``(B, p)``, rad or m; default none): ``(B, N, p)``.

    ``delays`` (``(B,)``, s, within a period; default none): each sample's input takes effect
    that long after its readings (the previous one, 0 before the first, held until then). The
    physics step it falls in takes the two inputs weighted by its share of the step, so the
    readings move smoothly with the delay (a fit's finite differences see it)."""
    joints = len(rig.joints)
    models = [_model(rig, p) for p in params_list]
    n_steps = steps_per_sample(models[0], rig.control_period)
    first = recording.matrix()[0] + (0.0 if offsets is None else np.asarray(offsets))
    first = np.broadcast_to(first, (len(models), joints))
    # encoders read joint positions; the rig is at rest; the batched runner's physics
    physics = RolloutPhysics(
        models,
        np.hstack([first, np.zeros_like(first)]),
        StateMap.of(models[0]),
        threads_for(threads),
    )
    positions = np.empty((len(models), len(recording.time), joints))
    positions[:, 0] = first
    held = np.broadcast_to(recording.u[None, :-1, None], (len(models), len(recording.u) - 1, 1))
    try:
        if delays is None:
            positions[:, 1:] = physics.run_held(held, n_steps)[:, :, :joints]
        else:
            steps = _late_inputs(recording.u, np.asarray(delays, dtype=float), n_steps, models)
            positions[:, 1:] = physics.run_steps(steps, n_steps)[:, :, :joints]
    finally:
        physics.close()
    return positions


def _late_inputs(u: np.ndarray, delays: np.ndarray, n_steps: int, models) -> np.ndarray:
    # every physics step's input, (B, (N − 1)·n_steps, 1): in period k the share w_j of step j
    # before the delay takes u[k − 1], the rest u[k]
    h = np.array([m.opt.timestep for m in models])
    j = np.arange(n_steps)
    before = np.clip(delays[:, None] / h[:, None] - j[None, :], 0.0, 1.0)  # (B, n_steps)
    previous = np.concatenate([[0.0], u[:-2]])  # the input before each period's, 0 at first
    now = u[:-1]
    steps = (
        before[:, None, :] * previous[None, :, None] + (1 - before[:, None, :]) * now[None, :, None]
    )
    return steps.reshape(len(models), -1, 1)


def random_steps(
    duration: float, dt: float, *, amplitude: float, hold=(0.1, 0.3), seed: int = 0
) -> np.ndarray:
    """An identification input: levels uniform in ±``amplitude``, each held a time uniform in
    ``hold`` (s), sampled every ``dt`` over ``duration``."""
    rng = np.random.default_rng([seed, 0])  # a stream of its own: not the noise's
    count = round(duration / dt)
    u = np.empty(count)
    k = 0
    while k < count:
        length = max(1, round(rng.uniform(*hold) / dt))
        u[k : k + length] = rng.uniform(-amplitude, amplitude)
        k += length
    return u


def synthetic_recording(
    rig: str | Rig,
    params,
    u,
    *,
    noise: float = 0.5,
    seed: int = 0,
    start=None,
    delay: float | None = None,
) -> Recording:
    """What ``rig`` with ``params`` would record under the input ``u`` (one value per
    sample) from rest at ``start`` (joint positions; default all 0): each encoder reads its
    joint plus Gaussian noise of ``noise`` counts σ, rounded to a whole count; with
    ``delay`` (s), each input applied that long after its readings."""
    rig = rigs.get(rig)
    u = np.asarray(u, dtype=float)
    time = np.arange(len(u)) * rig.control_period
    x0 = np.zeros(len(rig.sensors)) if start is None else np.asarray(start, dtype=float)
    at_rest = Recording(
        rig, time, {s: np.full(len(u), x0[i]) for i, s in enumerate(rig.sensors)}, u
    )
    delays = None if delay is None else np.array([delay])
    positions = simulate_readings(rig, [params], at_rest, delays=delays)[0]
    steps = np.array([rig.encoder_resolutions(params)[s] for s in rig.sensors])
    rng = np.random.default_rng([seed, 1])  # a stream of its own: not the input's
    read = quantize(positions + noise * steps * rng.standard_normal(positions.shape), steps)
    readings = {s: read[:, i] for i, s in enumerate(rig.sensors)}
    return Recording(rig, time, readings, u)


@lru_cache(maxsize=64)
def _model(rig: Rig, params) -> mujoco.MjModel:
    # a fit asks for the same parameter set again (the Jacobian's base point)
    return rig.physics_model(params)


__all__ = [
    "MIN_ROWS",
    "Recording",
    "columns",
    "random_steps",
    "read_recording",
    "recording_text",
    "simulate_readings",
    "synthetic_recording",
    "write_recording",
]
