"""The sampled-data closed loop: MuJoCo every physics step, the controller every ``dt``.

Each sample the controller sees what the rig's sensors give: each encoder's reading rounded to
a whole count (the resolution in the model's ``<sensor>_resolution`` numerics), optional
Gaussian noise, and a delay of whole samples. Its output is clipped to the actuator's
``ctrlrange`` and held (ZOH) over the physics steps until the next sample. Disturbances add a
generalised force on a named joint over a time window. The result is one row per sample.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from pendsim.linearize import (
    get_state,
    input_names,
    output_names,
    set_state,
    state_names,
    steps_per_sample,
)


class Law(Protocol):
    """What the runner needs of a controller (see :class:`controllers.laws.ObserverFeedback`)."""

    dt: float

    def initial_state(self) -> np.ndarray: ...

    def step(self, state: np.ndarray, y: np.ndarray, r: np.ndarray | float): ...


@dataclass(frozen=True)
class Disturbance:
    """A generalised force ``value`` (N or N·m) on ``joint`` from ``time`` for ``duration`` s."""

    joint: str
    time: float
    value: float
    duration: float = 0.01


@dataclass(frozen=True)
class Sensing:
    """How the controller sees the rig: quantise to encoder counts, noise (std per sensor, in
    the sensor's unit), and a delay of whole samples."""

    quantize: bool = True
    noise_std: float | Sequence[float] = 0.0
    delay_samples: int = 0

    def __post_init__(self) -> None:
        if self.delay_samples < 0 or int(self.delay_samples) != self.delay_samples:
            raise ValueError(f"delay_samples must be a whole number >= 0; got {self.delay_samples}")
        if np.any(np.asarray(self.noise_std) < 0):
            raise ValueError(f"noise_std must be >= 0; got {self.noise_std}")


@dataclass(frozen=True)
class Trajectory:
    """One row per controller sample; ``columns`` names the columns of ``data``.

    Columns: ``time``; the true state by ``state_names`` (MuJoCo order); each sensor's
    measurement as ``<sensor>``; the estimate as ``<state>_hat`` where the law estimates;
    ``r`` the reference; ``u_cmd`` the input asked for; ``u`` the input applied.
    """

    columns: tuple[str, ...]
    data: np.ndarray
    state_names: tuple[str, ...] = field(default=())

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    @property
    def states(self) -> np.ndarray:
        """The true state, shape ``(nsample, nstate)``."""
        return np.column_stack([self[s] for s in self.state_names])


def quantize(reading: np.ndarray | float, step: np.ndarray | float) -> np.ndarray:
    """An encoder's reading: the position rounded to a whole number of counts of ``step``."""
    return step * np.round(np.asarray(reading) / step)


def _resolutions(model: mujoco.MjModel, sensors: Sequence[str]) -> np.ndarray:
    steps = []
    for sensor in sensors:
        try:
            steps.append(float(model.numeric(f"{sensor}_resolution").data[0]))
        except KeyError:
            raise ValueError(
                f"model has no numeric {sensor}_resolution for sensor {sensor!r}"
            ) from None
    return np.array(steps)


def simulate(
    model: mujoco.MjModel,
    law: Law,
    x0: Sequence[float],
    *,
    duration: float,
    sensing: Sensing = Sensing(),
    disturbances: Sequence[Disturbance] = (),
    reference: Callable[[float], float] | float = 0.0,
    input_disturbance: Callable[[float], float] | None = None,
    seed: int = 0,
) -> Trajectory:
    """Run ``law`` in closed loop on ``model`` from ``x0 = [qpos; qvel]`` for ``duration`` s.

    ``reference`` is a constant or a function of time; ``input_disturbance(t)`` is added to the
    controller's output before clipping (an input step, say). The same ``seed`` gives the same
    trajectory, bit for bit.
    """
    if not np.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration must be a positive number of seconds; got {duration}")
    n_steps = steps_per_sample(model, law.dt)
    names = state_names(model)
    unknown = sorted({d.joint for d in disturbances} - set(names))
    if unknown:
        raise ValueError(
            f"disturbances name unknown joints {unknown}; the model has "
            f"{', '.join(names[: len(names) // 2])}"
        )
    sensors = output_names(model)
    (actuator,) = input_names(model)
    low, high = model.actuator(actuator).ctrlrange
    step_size = _resolutions(model, sensors)
    noise = np.broadcast_to(np.asarray(sensing.noise_std, dtype=float), (len(sensors),))
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    set_state(model, data, np.asarray(x0, dtype=float), [0.0])
    mujoco.mj_forward(model, data)
    pending: list[np.ndarray] = []
    state = law.initial_state()
    rows = []
    n_samples = round(duration / law.dt)
    for k in range(n_samples + 1):
        t = data.time
        reading = np.array([data.sensor(s).data[0] for s in sensors])
        if sensing.quantize:
            reading = quantize(reading, step_size)
        reading = reading + noise * rng.standard_normal(len(sensors))
        pending.append(reading)
        y = pending.pop(0) if len(pending) > sensing.delay_samples else pending[0]
        r = reference(t) if callable(reference) else reference
        state, u_cmd, x_hat = law.step(state, y, r)
        u_cmd = float(np.asarray(u_cmd).reshape(-1)[0])
        offset = 0.0 if input_disturbance is None else float(input_disturbance(t))
        u = float(np.clip(u_cmd + offset, low, high))
        if x_hat is None:  # this law (or this mode of it) estimates nothing
            x_hat = np.full(len(names), np.nan)
        rows.append(np.concatenate([[t], get_state(model, data), y, x_hat, [r, u_cmd, u]]))
        if k == n_samples:
            break
        data.actuator(actuator).ctrl[0] = u
        for _ in range(n_steps):
            for d in disturbances:
                data.joint(d.joint).qfrc_applied[0] = 0.0
            for d in disturbances:
                if d.time <= data.time < d.time + d.duration:
                    data.joint(d.joint).qfrc_applied[0] += d.value
            mujoco.mj_step(model, data)
    columns = ("time", *names, *sensors, *(f"{s}_hat" for s in names), "r", "u_cmd", "u")
    table = np.array(rows)
    if np.all(np.isnan(table[:, [columns.index(f"{s}_hat") for s in names]])):
        keep = [i for i, c in enumerate(columns) if not c.endswith("_hat")]
        columns, table = tuple(columns[i] for i in keep), table[:, keep]
    return Trajectory(columns=columns, data=table, state_names=names)
