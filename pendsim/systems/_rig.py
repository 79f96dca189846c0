"""What a rig declares about itself, as data the shared code reads (never guessed from names).

Each rig package (``pendsim/systems/<rig>/``) defines ``RIG = Rig(...)`` in its
``__init__.py``: what kind of rig it is, its joints and which one is driven, its sensors, the
zero of its angles, the map to its report's coordinates, its named equilibria, its tasks and
its headline scenario. Nothing here imports MuJoCo.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.exceptions import InputError
from controllers.laws import Signals

RIG_KINDS = ("cart", "arm")  # a pendulum on a cart pushed along a rail / an arm driven at its base
JOINT_KINDS = ("slide", "hinge")
ANGLE_ZEROS = ("upright", "hanging")


@dataclass(frozen=True)
class ReportMap:
    """The linear map from MuJoCo's state ``[qpos; qvel]`` to the report's state.

    ``absolute`` turns MuJoCo's joint coordinates (relative hinge angles) into the report's
    generalised coordinates (absolute angles), one row per joint in MuJoCo's order; ``order``
    then picks report state i as entry ``order[i]`` of ``[q_abs; q̇_abs]``.
    """

    state_names: tuple[str, ...]
    absolute: tuple[tuple[float, ...], ...]
    order: tuple[int, ...]

    @property
    def matrix(self) -> np.ndarray:
        """``T`` with ``x_report = T @ x_mujoco``, shape ``(2n, 2n)``."""
        s = np.asarray(self.absolute, dtype=float)
        n = s.shape[0]
        block = np.zeros((2 * n, 2 * n))
        block[:n, :n] = s
        block[n:, n:] = s
        return block[list(self.order), :]

    def to_report(self, x_mujoco: Sequence[float]) -> np.ndarray:
        """MuJoCo ``[qpos; qvel]`` (relative angles) → report state (absolute angles)."""
        return self.matrix @ self._vector(x_mujoco)

    def from_report(self, x_report: Sequence[float]) -> np.ndarray:
        """Report state → MuJoCo ``[qpos; qvel]``; the inverse of :meth:`to_report`."""
        return np.linalg.solve(self.matrix, self._vector(x_report))

    def _vector(self, x: Sequence[float]) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self.order),):
            raise InputError(f"state has shape {x.shape}; expected ({len(self.order)},)")
        return x


@dataclass(frozen=True, kw_only=True)
class Joint:
    """One joint: its MJCF name, ``kind`` ("slide": metres, "hinge": radians) and the encoder
    sensor that reads it."""

    name: str
    kind: str
    sensor: str

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise InputError(
                f"joint kind must be one of {', '.join(JOINT_KINDS)}; got {self.kind!r}"
            )

    @property
    def unit(self) -> str:
        """``"m"`` for a slide, ``"rad"`` for a hinge."""
        return "m" if self.kind == "slide" else "rad"


@dataclass(frozen=True, kw_only=True)
class TaskSpec:
    """One dm_control task of a rig.

    ``goal`` and ``start`` are the pendulum's absolute angles (the report's, from the rig's
    ``angle_zero``) that the reward asks for and that an episode starts near; ``policy`` is
    the documented design its default policy runs (None: there is none).
    """

    name: str
    goal: tuple[float, ...]
    start: tuple[float, ...]
    sparse: bool
    time_limit: float
    tags: tuple[str, ...]
    policy: str | None = None


def task_pair(
    name: str,
    *,
    goal: tuple[float, ...],
    start: tuple[float, ...],
    time_limit: float,
    tags: tuple[str, ...],
    policy: str | None = None,
) -> tuple[TaskSpec, TaskSpec]:
    """A task and its sparse-reward twin ``<name>_sparse``: same goal, start, limit and tags."""
    common = {"goal": goal, "start": start, "time_limit": time_limit, "tags": tags}
    return (
        TaskSpec(name=name, sparse=False, policy=policy, **common),
        TaskSpec(name=f"{name}_sparse", sparse=True, policy=policy, **common),
    )


@dataclass(frozen=True, kw_only=True)
class Rig:
    """A rig's declaration (see the module docstring)."""

    name: str
    title: str
    kind: str
    joints: tuple[Joint, ...]
    actuated: str
    actuator: str
    input_unit: str
    control_period: float
    angle_zero: str
    report_map: ReportMap
    equilibria: Mapping[str, Mapping[str, float]]
    default_equilibrium: str
    tips: tuple[str, ...]
    tasks: tuple[TaskSpec, ...]
    demo: str

    def __post_init__(self) -> None:
        if self.kind not in RIG_KINDS:
            raise InputError(f"rig kind must be one of {', '.join(RIG_KINDS)}; got {self.kind!r}")
        if self.angle_zero not in ANGLE_ZEROS:
            raise InputError(
                f"angle_zero must be one of {', '.join(ANGLE_ZEROS)}; got {self.angle_zero!r}"
            )
        names = self.joint_names
        if self.actuated not in names:
            raise InputError(f"actuated joint {self.actuated!r} is not one of {names}")
        slides = [j.name for j in self.joints if j.kind == "slide"]
        if (self.kind == "cart") != (slides == [names[0]]):
            raise InputError(
                f"a cart rig has one slide joint, first; an arm has none; got slides {slides}"
            )
        if len(self.report_map.absolute) != len(names):
            raise InputError(f"report_map.absolute needs one row per joint ({len(names)})")
        for eq, positions in self.equilibria.items():
            if set(positions) != set(names):
                raise InputError(f"equilibrium {eq!r} must give every joint {names}")
        if self.default_equilibrium not in self.equilibria:
            raise InputError(f"default_equilibrium {self.default_equilibrium!r} is not declared")

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints in MuJoCo order."""
        return tuple(j.name for j in self.joints)

    @property
    def sensors(self) -> tuple[str, ...]:
        """The encoder sensors in MuJoCo order (one per joint)."""
        return tuple(j.sensor for j in self.joints)

    @property
    def signals(self) -> Signals:
        """What a law on this rig reads and drives."""
        return Signals(outputs=self.sensors, inputs=(self.actuator,))

    @property
    def cart(self) -> Joint | None:
        """The slide joint of a cart rig; None for an arm."""
        return self.joints[0] if self.kind == "cart" else None

    @property
    def pendulum_joints(self) -> tuple[Joint, ...]:
        """The hinges, in MuJoCo order."""
        return tuple(j for j in self.joints if j.kind == "hinge")

    @property
    def upright(self) -> float:
        """The absolute angle of a link standing straight up (0 or π, by ``angle_zero``)."""
        return 0.0 if self.angle_zero == "upright" else float(np.pi)

    @property
    def hanging(self) -> float:
        """The absolute angle of a link hanging straight down."""
        return float(np.pi) if self.angle_zero == "upright" else 0.0

    def joint(self, name: str) -> Joint:
        """A joint by name; ``InputError`` listing the joints otherwise."""
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise InputError(
            f"unknown joint {name!r} for {self.name}; expected one of {self.joint_names}"
        )

    def absolute_angles(self, qpos: Sequence[float]) -> np.ndarray:
        """The pendulum's absolute angles (the report's) from MuJoCo joint positions,
        ``(..., n_joints)`` → ``(..., n_hinges)``."""
        rows = [i for i, j in enumerate(self.joints) if j.kind == "hinge"]
        absolute = np.asarray(self.report_map.absolute, dtype=float)[rows]
        return np.asarray(qpos, dtype=float) @ absolute.T

    def joint_positions(self, angles: Sequence[float], cart: float = 0.0) -> np.ndarray:
        """MuJoCo joint positions from absolute pendulum angles (and the cart's position):
        the inverse of :meth:`absolute_angles`."""
        generalised = np.zeros(len(self.joints))
        hinges = [i for i, j in enumerate(self.joints) if j.kind == "hinge"]
        generalised[hinges] = angles
        if self.kind == "cart":
            generalised[0] = cart
        return np.linalg.solve(np.asarray(self.report_map.absolute, dtype=float), generalised)

    def task(self, name: str) -> TaskSpec:
        """A task by name; ``InputError`` listing the rig's tasks otherwise."""
        for task in self.tasks:
            if task.name == name:
                return task
        known = ", ".join(t.name for t in self.tasks)
        raise InputError(f"unknown task {name!r} for {self.name}; expected one of: {known}")


# The names every rig package exposes, and the module of the package that defines each. A
# rig's __init__ stays cheap (no MuJoCo, no sympy) and imports these on first use.
RIG_EXPORTS = {
    "build_spec": "model",
    "build_model": "model",
    "mjcf": "model",
    "encoder_resolutions": "model",
    "analytic_model": "analytic",
}


def lazy_exports(package: str, extra: Mapping[str, str] = ()) -> Callable[[str], Any]:
    """A module ``__getattr__`` for the rig package ``package``: the names of
    :data:`RIG_EXPORTS` (and ``extra``, name → submodule) imported when first asked for."""
    where = {**RIG_EXPORTS, **dict(extra)}

    def __getattr__(name: str) -> Any:
        try:
            module = where[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        return getattr(importlib.import_module(f"{package}.{module}"), name)

    return __getattr__
