"""The one place that finite-differences MuJoCo: continuous and sampled-data linear models.

State ``x = [qpos; qvel]`` in MuJoCo's joint order (every joint of the rigs is a hinge or a
slide, so ``nq = nv``), input ``u = ctrl``, output ``y = sensordata``:

* continuous time: ``ẋ ≈ A·δx + B·δu``, ``y ≈ C·δx + D·δu`` by central differences of
  ``qacc`` and ``sensordata`` from ``mj_forward``;
* sampled data at ``Ts = N·h``: ``x[k+1] ≈ A·x[k] + B·u[k]`` with ``u`` held over the ``N``
  physics steps (zero-order hold), by central differences of the ``N`` steps. This works with
  RK4, which ``mujoco.mjd_transitionFD`` refuses; for the other integrators and ``N = 1`` that
  function is used.

Step: ``EPS = 1e-6`` (absolute; the states are O(1) rad, m and rad/s). Central differences
err by ~``EPS²·|f'''|`` ≈ 1e-12 from truncation and ~``ε_mach·|f|/EPS`` ≈ 1e-10 from rounding,
so A and B are good to about 1e-9 relative; a smaller step trades truncation for rounding.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from types import ModuleType

import mujoco
import numpy as np

from pendsim import systems

EPS = 1e-6
# |f(x0, u0)| above this (in the units of ẋ) is a drift, not an equilibrium's rounding:
# sin(π) in floating point leaves ~1e-16·g/l ≈ 1e-14.
EQUILIBRIUM_TOL = 1e-9


def _drift_size(drift: np.ndarray) -> float:
    return float(np.max(np.abs(drift), initial=0.0))


class NotAnEquilibriumError(ValueError):
    """Linearising about a point where the model is not at rest."""


@dataclass(frozen=True)
class Linearization:
    """A linear model of a MuJoCo rig about ``(x0, u0)``.

    ``A (n, n)``, ``B (n, m)``, ``C (p, n)``, ``D (p, m)``; continuous time when ``dt`` is None,
    else discrete at ``dt`` seconds with the input held. ``drift`` is ``f(x0, u0)`` (continuous)
    or ``x[1] − x0`` (discrete): zero at an equilibrium.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None
    x0: np.ndarray
    u0: np.ndarray
    drift: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    system: str | None = None
    equilibrium: str | None = None

    @property
    def is_equilibrium(self) -> bool:
        """Whether ``x0, u0`` is a rest point to within :data:`EQUILIBRIUM_TOL`."""
        return _drift_size(self.drift) <= EQUILIBRIUM_TOL


def _names(model: mujoco.MjModel, obj: mujoco.mjtObj, count: int, what: str) -> tuple[str, ...]:
    names = tuple(mujoco.mj_id2name(model, obj, i) for i in range(count))
    unnamed = [i for i, n in enumerate(names) if not n]
    if unnamed:
        raise ValueError(f"every {what} must be named; {what} ids {unnamed} have no name")
    return names


def joint_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """The joint names in MuJoCo order; each must be a hinge or slide (one qpos, one dof)."""
    names = _names(model, mujoco.mjtObj.mjOBJ_JOINT, model.njnt, "joint")
    scalar = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    for name in names:
        if int(model.joint(name).type[0]) not in scalar:
            raise ValueError(f"joint {name!r} is not a hinge or slide; only those are supported")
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
            raise ValueError(f"sensor {name!r} has dimension {model.sensor(name).dim[0]}; need 1")
    return names


def set_state(model: mujoco.MjModel, data: mujoco.MjData, x: np.ndarray, u: np.ndarray) -> None:
    """Write ``x = [qpos; qvel]`` and ``u`` into ``data`` by joint and actuator name."""
    joints = joint_names(model)
    n = len(joints)
    for i, joint in enumerate(joints):
        data.joint(joint).qpos[0] = x[i]
        data.joint(joint).qvel[0] = x[n + i]
    for i, actuator in enumerate(input_names(model)):
        data.actuator(actuator).ctrl[0] = u[i]


def get_state(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """``[qpos; qvel]`` read by joint name."""
    joints = joint_names(model)
    qpos = [data.joint(j).qpos[0] for j in joints]
    qvel = [data.joint(j).qvel[0] for j in joints]
    return np.array(qpos + qvel)


def _derivative(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    joints = joint_names(model)
    return np.array(
        [data.joint(j).qvel[0] for j in joints] + [data.joint(j).qacc[0] for j in joints]
    )


def _outputs(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    return np.array([data.sensor(s).data[0] for s in output_names(model)])


def _check_vector(value: Sequence[float] | None, size: int, name: str) -> np.ndarray:
    if value is None:
        return np.zeros(size)
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (size,):
        raise ValueError(f"{name} has {array.size} entries; the model needs {size}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite; got {array}")
    return array


def steps_per_sample(model: mujoco.MjModel, dt: float, *, name: str = "dt") -> int:
    """``N`` with ``dt = N·timestep``; ``ValueError`` (naming the argument ``name``) unless
    ``dt`` is a positive whole multiple of the physics timestep."""
    h = model.opt.timestep
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"{name} must be a positive number of seconds; got {dt}")
    n = round(dt / h)
    if n < 1 or abs(n * h - dt) > 1e-9 * dt:
        raise ValueError(f"{name} = {dt} s is not a whole number of physics steps of {h} s")
    return n


def linearize(
    model: mujoco.MjModel,
    x0: Sequence[float] | None = None,
    u0: Sequence[float] | None = None,
    *,
    dt: float | None = None,
    allow_drift: bool = False,
) -> Linearization:
    """Linearise ``model`` about ``x0 = [qpos; qvel]`` (default 0) and ``u0 = ctrl`` (default 0).

    Args:
        dt: ``None`` for continuous time, else the sample period (a whole number of timesteps).
        allow_drift: linearise even where ``f(x0, u0) ≠ 0``; the result's ``drift`` says how far
            from rest it is. Without it such a point raises :class:`NotAnEquilibriumError`.
    """
    names = state_names(model)
    n, m = len(names), model.nu
    x0 = _check_vector(x0, n, "x0")
    u0 = _check_vector(u0, m, "u0")
    data = mujoco.MjData(model)

    if dt is None:

        def evaluate(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            set_state(model, data, x, u)
            mujoco.mj_forward(model, data)
            return _derivative(model, data), _outputs(model, data)
    else:
        n_steps = steps_per_sample(model, dt)

        def evaluate(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            mujoco.mj_resetData(model, data)
            set_state(model, data, x, u)
            mujoco.mj_forward(model, data)
            y = _outputs(model, data)
            for _ in range(n_steps):
                mujoco.mj_step(model, data)
            return get_state(model, data), y

    f0, _ = evaluate(x0, u0)
    drift = f0 if dt is None else f0 - x0
    if not allow_drift and _drift_size(drift) > EQUILIBRIUM_TOL:
        raise NotAnEquilibriumError(
            f"(x0, u0) is not an equilibrium: max |drift| = {_drift_size(drift):.3g} "
            f"(> {EQUILIBRIUM_TOL:g}); drift = {np.array2string(drift, precision=4)}; "
            "pass allow_drift=True to linearise there anyway"
        )

    def columns(center: np.ndarray, perturb: Callable) -> tuple[np.ndarray, np.ndarray]:
        df, dy = [], []
        for i in range(center.size):
            step = np.zeros(center.size)
            step[i] = EPS
            fp, yp = perturb(center + step)
            fm, ym = perturb(center - step)
            df.append((fp - fm) / (2 * EPS))
            dy.append((yp - ym) / (2 * EPS))
        return np.array(df).T, np.array(dy).T

    a, c = columns(x0, lambda x: evaluate(x, u0))
    b, d = columns(u0, lambda u: evaluate(x0, u))
    return Linearization(
        A=a,
        B=b,
        C=c,
        D=d,
        dt=dt,
        x0=x0,
        u0=u0,
        drift=drift,
        state_names=names,
        input_names=input_names(model),
        output_names=output_names(model),
    )


def linearize_system(
    system: str | ModuleType,
    *,
    at: str | None = None,
    params: object | None = None,
    dt: float | None = None,
) -> Linearization:
    """Linearise a named rig about one of its named equilibria (default: DEFAULT_EQUILIBRIUM).

    ``params`` is the rig's ``Params`` (default: the documented values).
    """
    module = systems.get(system) if isinstance(system, str) else system
    x0 = systems.equilibrium_state(module, at)
    model = module.build_model(params)
    result = linearize(model, x0, np.zeros(model.nu), dt=dt)
    return replace(result, system=module.NAME, equilibrium=at or module.DEFAULT_EQUILIBRIUM)
