"""A MuJoCo rig's state, input and readings by name, and its sample timing. A leaf module:
mujoco and numpy only.

State ``x = [qpos; qvel]`` in MuJoCo's joint order (every joint of the rigs is a hinge or a
slide, so ``nq = nv``), input ``u = ctrl`` in actuator order, readings ``y = sensordata`` in
sensor order. Every element is found by its name, once, when a :class:`StateMap` is made.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from controllers.exceptions import InputError


def _names(model: mujoco.MjModel, obj: mujoco.mjtObj, count: int, what: str) -> tuple[str, ...]:
    names = tuple(mujoco.mj_id2name(model, obj, i) for i in range(count))
    unnamed = [i for i, n in enumerate(names) if not n]
    if unnamed:
        raise InputError(f"every {what} must be named; {what} ids {unnamed} have no name")
    return names


def joint_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """The joint names in MuJoCo order; each must be a hinge or slide (one qpos, one dof)."""
    names = _names(model, mujoco.mjtObj.mjOBJ_JOINT, model.njnt, "joint")
    scalar = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    for name in names:
        if int(model.joint(name).type[0]) not in scalar:
            raise InputError(f"joint {name!r} is not a hinge or slide; only those are supported")
    return names


def state_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """``[joint names..., joint names + "_dot"...]``, the order of ``x``."""
    joints = joint_names(model)
    return (*joints, *(f"{j}_dot" for j in joints))


def input_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """The actuator names, the order of ``u``."""
    return _names(model, mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu, "actuator")


def output_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """The sensor names, the order of ``y`` (each sensor must be scalar)."""
    names = _names(model, mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor, "sensor")
    for name in names:
        if model.sensor(name).dim[0] != 1:
            raise InputError(f"sensor {name!r} has dimension {model.sensor(name).dim[0]}; need 1")
    return names


@dataclass(frozen=True)
class StateMap:
    """Where each named joint, actuator and sensor of a model lives, resolved once by name."""

    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    _qpos: np.ndarray
    _qvel: np.ndarray
    _ctrl: np.ndarray
    _sensor: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel) -> StateMap:
        """The map of ``model``'s joints, actuators and sensors."""
        joints = joint_names(model)
        inputs, outputs = input_names(model), output_names(model)
        return cls(
            state_names=state_names(model),
            input_names=inputs,
            output_names=outputs,
            _qpos=np.array([model.joint(j).qposadr[0] for j in joints], dtype=int),
            _qvel=np.array([model.joint(j).dofadr[0] for j in joints], dtype=int),
            _ctrl=np.array([model.actuator(a).id for a in inputs], dtype=int),
            _sensor=np.array([model.sensor(s).adr[0] for s in outputs], dtype=int),
        )

    def get(self, data: mujoco.MjData) -> np.ndarray:
        """``x = [qpos; qvel]``, a copy."""
        return np.concatenate([data.qpos[self._qpos], data.qvel[self._qvel]])

    def set(self, data: mujoco.MjData, x: ArrayLike, u: ArrayLike | None = None) -> None:
        """Write ``x = [qpos; qvel]`` (and ``u``, if given) into ``data``."""
        x = np.asarray(x, dtype=float)
        n = len(self._qpos)
        if x.shape != (2 * n,):
            raise InputError(f"x has shape {x.shape}; the model's state is ({2 * n},)")
        data.qpos[self._qpos] = x[:n]
        data.qvel[self._qvel] = x[n:]
        if u is not None:
            data.ctrl[self._ctrl] = np.asarray(u, dtype=float)

    def set_input(self, data: mujoco.MjData, u: ArrayLike) -> None:
        """Write ``u`` into ``data.ctrl``."""
        data.ctrl[self._ctrl] = np.asarray(u, dtype=float)

    def readings(self, data: mujoco.MjData) -> np.ndarray:
        """``y``: every sensor's value, a copy."""
        return data.sensordata[self._sensor].copy()

    def addresses(self) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's ``qpos`` and ``qvel`` address, in joint order."""
        return self._qpos, self._qvel

    def state_columns(self, model: mujoco.MjModel) -> np.ndarray:
        """Where ``x = [qpos; qvel]`` sits in ``model``'s full-physics state vector
        (``mjSTATE_FULLPHYSICS``: time, qpos, qvel, …), as column indices."""
        start = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME)
        return np.concatenate([start + self._qpos, start + model.nq + self._qvel])

    def derivative(self, data: mujoco.MjData) -> np.ndarray:
        """``ẋ = [qvel; qacc]`` after ``mj_forward``."""
        return np.concatenate([data.qvel[self._qvel], data.qacc[self._qvel]])


def set_state(model: mujoco.MjModel, data: mujoco.MjData, x: ArrayLike, u: ArrayLike) -> None:
    """Write ``x = [qpos; qvel]`` and ``u`` into ``data`` by joint and actuator name."""
    StateMap.of(model).set(data, x, u)


def get_state(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """``[qpos; qvel]`` read by joint name."""
    return StateMap.of(model).get(data)


def steps_per_sample(model: mujoco.MjModel, dt: float, *, name: str = "dt") -> int:
    """``N`` with ``dt = N·timestep``.

    Raises:
        InputError: naming the argument ``name``, unless ``dt`` is a positive whole multiple
            of the physics timestep.
    """
    h = model.opt.timestep
    if not np.isfinite(dt) or dt <= 0:
        raise InputError(f"{name} must be a positive number of seconds; got {dt}")
    n = round(dt / h)
    if n < 1 or abs(n * h - dt) > 1e-9 * dt:
        raise InputError(f"{name} = {dt} s is not a whole number of physics steps of {h} s")
    return n
