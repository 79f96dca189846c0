"""The sampled-data closed loop: MuJoCo every physics step, the controller every ``dt``.

Each sample the law (any :class:`controllers.laws.Law`) sees what the rig's sensors give at
that instant (``mj_step`` evaluates sensors before it integrates, so they are brought up to
the sampled state first):
each encoder's reading rounded to a whole count (the resolution in the model's
``<sensor>_resolution`` numerics), optional Gaussian noise, and a delay of whole samples. Its
output is clipped to the actuator's ``ctrlrange`` and held (ZOH) over the physics steps until
the next sample. Disturbances add a generalised force on a named joint over a time window.
The result is one row per sample.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from controllers.laws import Law
from pendsim.encoders import quantize, resolutions
from pendsim.errors import InputError
from pendsim.mjstate import StateMap, steps_per_sample


@dataclass(frozen=True)
class Disturbance:
    """A generalised force ``value`` (N or N·m) on ``joint`` from ``time`` for ``duration`` s."""

    joint: str
    time: float
    value: float
    duration: float = 0.01


@dataclass(frozen=True, kw_only=True)
class Sensing:
    """How the controller sees the rig: readings rounded to encoder counts (``quantize``),
    Gaussian noise of standard deviation ``noise_std`` (per sensor, in the sensor's unit) added
    after rounding, and a delay of ``delay_samples`` whole samples."""

    quantize: bool = True
    noise_std: float | Sequence[float] = 0.0
    delay_samples: int = 0

    def __post_init__(self) -> None:
        if self.delay_samples < 0 or int(self.delay_samples) != self.delay_samples:
            raise InputError(f"delay_samples must be a whole number >= 0; got {self.delay_samples}")
        if np.any(np.asarray(self.noise_std) < 0):
            raise InputError(f"noise_std must be >= 0; got {self.noise_std}")


@dataclass(frozen=True)
class Trajectory:
    """One row per controller sample; ``columns`` names the columns of ``data``.

    Columns: ``time``; the true state by ``state_names`` (MuJoCo order); each sensor's
    measurement as ``<sensor>`` (what the law was given); the law's estimate as ``<state>_hat``
    for each state it estimates; ``r`` the reference; ``u_cmd`` the input the law asked for
    (within its own limit); ``u`` the input applied (after any input disturbance, clipped to
    the actuator's range).
    """

    columns: tuple[str, ...]
    data: np.ndarray
    state_names: tuple[str, ...] = ()

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    @property
    def states(self) -> np.ndarray:
        """The true state, shape ``(nsample, nstate)``."""
        return np.column_stack([self[s] for s in self.state_names])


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
    law's output before clipping (an input step, say). The same ``seed`` gives the same
    trajectory, bit for bit.

    Raises:
        InputError: a non-positive duration, a law period that is not a whole number of
            physics steps, a law reading sensors or driving actuators the model lacks, or a
            disturbance on a joint the model lacks.
    """
    if not np.isfinite(duration) or duration <= 0:
        raise InputError(f"duration must be a positive number of seconds; got {duration}")
    n_steps = steps_per_sample(model, law.dt, name="the law's dt")
    names = StateMap.of(model)
    signals = law.signals
    missing = sorted(set(signals.outputs) - set(names.output_names))
    if missing or tuple(signals.inputs) != names.input_names:
        raise InputError(
            f"the law reads {signals.outputs} and drives {signals.inputs}; the model has "
            f"sensors {names.output_names} and actuators {names.input_names}"
        )
    joints = names.state_names[: len(names.state_names) // 2]
    unknown = sorted({d.joint for d in disturbances} - set(joints))
    if unknown:
        raise InputError(
            f"disturbances name unknown joints {unknown}; the model has {', '.join(joints)}"
        )
    read = [names.output_names.index(s) for s in signals.outputs]
    (actuator,) = names.input_names
    low, high = model.actuator(actuator).ctrlrange
    step_size = resolutions(model, signals.outputs)
    noise = np.broadcast_to(np.asarray(sensing.noise_std, dtype=float), (len(read),))
    pushes = [(model.joint(d.joint).dofadr[0], d) for d in disturbances]
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    names.set(data, np.asarray(x0, dtype=float), [0.0])
    mujoco.mj_forward(model, data)
    pending: deque[np.ndarray] = deque()
    state = law.initial_state()
    rows = []
    n_samples = round(duration / law.dt)
    for k in range(n_samples + 1):
        t = data.time
        reading = names.readings(data)[read]
        if sensing.quantize:
            reading = quantize(reading, step_size)
        reading = reading + noise * rng.standard_normal(len(read))
        pending.append(reading)
        y = pending.popleft() if len(pending) > sensing.delay_samples else pending[0]
        r = float(reference(t)) if callable(reference) else float(reference)
        state, u_cmd, estimate = law.step(state, y, r)
        u_cmd = float(u_cmd[0])
        offset = 0.0 if input_disturbance is None else float(input_disturbance(t))
        u = float(np.clip(u_cmd + offset, low, high))
        rows.append(np.concatenate([[t], names.get(data), y, estimate, [r, u_cmd, u]]))
        if k == n_samples:
            break
        names.set_input(data, [u])
        for _ in range(n_steps):
            for dof, _d in pushes:
                data.qfrc_applied[dof] = 0.0
            for dof, d in pushes:
                if d.time <= data.time < d.time + d.duration:
                    data.qfrc_applied[dof] += d.value
            mujoco.mj_step(model, data)
        # mj_step evaluates the sensors before it integrates: bring them to the new state
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_sensorPos(model, data)
    columns = (
        "time",
        *names.state_names,
        *signals.outputs,
        *(f"{s}_hat" for s in signals.estimates),
        "r",
        "u_cmd",
        "u",
    )
    return Trajectory(columns=columns, data=np.array(rows), state_names=names.state_names)


def saturated_samples(trajectory: Trajectory, limit: float) -> np.ndarray:
    """The samples at which the law asked for its whole authority: ``|u_cmd| ≥ limit``
    (to rounding; a law clips its own output at its limit)."""
    return np.flatnonzero(np.abs(trajectory["u_cmd"]) >= limit * (1 - 1e-12))
