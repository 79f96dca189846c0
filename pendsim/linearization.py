"""The one place that finite-differences MuJoCo: continuous and sampled-data linear models.

State ``x = [qpos; qvel]`` in MuJoCo's joint order (every joint of the rigs is a hinge or a
slide, so ``nq = nv``), input ``u = ctrl``, output ``y = sensordata``:

* continuous time: ``ẋ ≈ A·δx + B·δu``, ``y ≈ C·δx + D·δu`` by central differences of
  ``qacc`` and ``sensordata`` from ``mj_forward``;
* sampled data at ``Ts = N·h``: ``x[k+1] ≈ A·x[k] + B·u[k]`` with ``u`` held over the ``N``
  physics steps (zero-order hold), by central differences of ``N`` calls of ``mj_step``. This
  works with the rigs' RK4 integrator, which ``mujoco.mjd_transitionFD`` refuses, so that
  function is not used.

Step: ``EPS = 1e-6`` (absolute; the states are O(1) rad, m and rad/s). Central differences
err by ~``EPS²·|f'''|`` ≈ 1e-12 from truncation and ~``ε_mach·|f|/EPS`` ≈ 1e-10 from rounding,
so A and B are good to about 1e-9 relative; a smaller step trades truncation for rounding.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from controllers.laws import Signals
from pendsim.errors import InputError, NotAnEquilibriumError
from pendsim.mjstate import StateMap, steps_per_sample
from pendsim.params import RigParams
from pendsim.rig import Rig

EPS = 1e-6
# |f(x0, u0)| above this (in the units of ẋ) is a drift, not an equilibrium's rounding:
# sin(π) in floating point leaves ~1e-16·g/l ≈ 1e-14.
EQUILIBRIUM_TOL = 1e-9


def _drift_size(drift: np.ndarray) -> float:
    return float(np.max(np.abs(drift), initial=0.0))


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
    rig: str | None = None
    equilibrium: str | None = None

    @property
    def is_equilibrium(self) -> bool:
        """Whether ``x0, u0`` is a rest point to within :data:`EQUILIBRIUM_TOL`."""
        return _drift_size(self.drift) <= EQUILIBRIUM_TOL

    @property
    def signals(self) -> Signals:
        """What a state-estimating law on this model reads, drives and estimates: its
        sensors, its actuators and its states."""
        return Signals(
            outputs=self.output_names, inputs=self.input_names, estimates=self.state_names
        )


def _check_vector(value: ArrayLike | None, size: int, name: str) -> np.ndarray:
    if value is None:
        return np.zeros(size)
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (size,):
        raise InputError(f"{name} has {array.size} entries; the model needs {size}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name} must be finite; got {array}")
    return array


def linearize(
    model: mujoco.MjModel,
    x0: ArrayLike | None = None,
    u0: ArrayLike | None = None,
    *,
    dt: float | None = None,
    allow_drift: bool = False,
) -> Linearization:
    """Linearise ``model`` about ``x0 = [qpos; qvel]`` (default 0) and ``u0 = ctrl`` (default 0).

    Args:
        dt: ``None`` for continuous time, else the sample period (a whole number of timesteps).
        allow_drift: linearise even where ``f(x0, u0) ≠ 0``; the result's ``drift`` says how far
            from rest it is. Without it such a point raises :class:`NotAnEquilibriumError`.

    Dry friction (``frictionloss``) is left out, as the analytic twin's linearisation leaves it
    out: at rest it is a constraint holding the joint (finite differences would see its
    reference damping, hundreds per second), not a force with a slope.
    """
    if np.any(model.dof_frictionloss > 0):
        model = copy.copy(model)  # the caller's model keeps its friction
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    names = StateMap.of(model)
    n, m = len(names.state_names), model.nu
    x0 = _check_vector(x0, n, "x0")
    u0 = _check_vector(u0, m, "u0")
    data = mujoco.MjData(model)

    if dt is None:

        def evaluate(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            names.set(data, x, u)
            mujoco.mj_forward(model, data)
            return names.derivative(data), names.readings(data)
    else:
        n_steps = steps_per_sample(model, dt)

        def evaluate(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            mujoco.mj_resetData(model, data)
            names.set(data, x, u)
            mujoco.mj_forward(model, data)
            y = names.readings(data)
            for _ in range(n_steps):
                mujoco.mj_step(model, data)
            return names.get(data), y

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
        state_names=names.state_names,
        input_names=names.input_names,
        output_names=names.output_names,
    )


def linearize_along(
    model: mujoco.MjModel, states: np.ndarray, inputs: np.ndarray, *, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The sampled linear models ``(A (K, n, n), B (K, n, m))`` of ``model`` about each
    ``(states[k], inputs[k])`` of a trajectory (points that are not equilibria: the drift is
    the trajectory itself), the input held over ``dt``; central differences as in
    :func:`linearize`.

    The actuators' control ranges are lifted while differencing: a plan may ride its input
    limit, and there the sensitivity wanted (a law clips its own output) is the motor's, not
    half of it."""
    names = StateMap.of(model)
    model = copy.copy(model)  # a copy: the caller's model keeps its limits
    for actuator in names.input_names:
        model.actuator(actuator).ctrllimited = 0
    n, m = len(names.state_names), model.nu
    states = np.asarray(states, dtype=float).reshape(-1, n)
    inputs = np.asarray(inputs, dtype=float).reshape(len(states), m)
    n_steps = steps_per_sample(model, dt)
    data = mujoco.MjData(model)

    def advance(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        mujoco.mj_resetData(model, data)
        names.set(data, x, u)
        mujoco.mj_step(model, data, n_steps)
        return names.get(data)

    a = np.empty((len(states), n, n))
    b = np.empty((len(states), n, m))
    for k, (x, u) in enumerate(zip(states, inputs, strict=True)):
        for i in range(n):
            step = np.zeros(n)
            step[i] = EPS
            a[k, :, i] = (advance(x + step, u) - advance(x - step, u)) / (2 * EPS)
        for j in range(m):
            step = np.zeros(m)
            step[j] = EPS
            b[k, :, j] = (advance(x, u + step) - advance(x, u - step)) / (2 * EPS)
    return a, b


def linearize_rig(
    rig: Rig,
    *,
    at: str | None = None,
    params: RigParams | None = None,
    dt: float | None = None,
) -> Linearization:
    """Linearise a rig about one of its named equilibria (default:
    the rig's ``default_equilibrium``), continuous or sampled at ``dt``.

    ``params`` is the rig's ``Params`` (default: the documented values).
    """
    model = rig.build_model(params)
    name = at or rig.default_equilibrium
    x0 = rig.equilibrium_state(name)
    result = linearize(model, x0, np.zeros(model.nu), dt=dt)
    return replace(result, rig=rig.name, equilibrium=name)
