"""The rig: one typed object for everything pendsim knows about one real pendulum rig.

Each rig folder (``pendsim/rigs/<rig>/``) builds ``RIG = Rig(...)`` in its ``__init__.py``:
what the rig is (kind, joints and which is driven, sensors, the zero of its angles, the map
to its report's coordinates, its named equilibria), its parameter set (``Params``), what it
declares (tasks, designs with their recipes, experiments, studies, plans, tracking, free
response: the plain data of :mod:`pendsim.declarations`) and how it is built (its MJCF writer,
its encoder resolutions and its analytic twin: :class:`RigParts`, from the folder's own
``model.py`` and ``analytic.py``).

The registry (:mod:`pendsim.rigs`) turns a name into the rig once, where a name comes in (the
CLI, ``suite.load``, the public functions, which accept either); everything below takes the
rig itself. Nothing here imports MuJoCo until a model is built.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from controllers.laws import Signals
from pendsim.assets import spec_from_text
from pendsim.declarations import (
    DesignSpec,
    FreeResponse,
    PlanFreeSwingup,
    PlannedSwingup,
    PlanSpec,
    Scenario,
    StudySetup,
    Tracking,
)
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.tasks import TaskSpec

if TYPE_CHECKING:
    import mujoco

    from pendsim.lagrange import AnalyticModel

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

    def to_report(self, x_mujoco: ArrayLike) -> np.ndarray:
        """MuJoCo ``[qpos; qvel]`` (relative angles) → report state (absolute angles)."""
        return self.matrix @ self._vector(x_mujoco)

    def from_report(self, x_report: ArrayLike) -> np.ndarray:
        """Report state → MuJoCo ``[qpos; qvel]``; the inverse of :meth:`to_report`."""
        return np.linalg.solve(self.matrix, self._vector(x_report))

    def _vector(self, x: ArrayLike) -> np.ndarray:
        array = np.asarray(x, dtype=float)
        if array.shape != (len(self.order),):
            raise InputError(f"state has shape {array.shape}; expected ({len(self.order)},)")
        return array


@dataclass(frozen=True, kw_only=True)
class Joint:
    """One joint: its MJCF name, ``kind`` ("slide": metres, "hinge": radians), the encoder
    sensor that reads its position and, where the rig measures it, the sensor that reads its
    velocity (``rate_sensor``, a ``jointvel``; None: the law estimates it)."""

    name: str
    kind: str
    sensor: str
    rate_sensor: str | None = None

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
class RigParts:
    """How a rig is built, from its folder's modules.

    ``mjcf(rig, params) -> str``: the MJCF text (every number from ``params``);
    ``encoder_resolutions(params)``: each encoder sensor's step (m or rad per count);
    ``analytic_model(rig, params)``: the Euler–Lagrange twin (sympy: the folder imports it
    when first asked).
    """

    mjcf: Callable[[Rig, Any], str]
    encoder_resolutions: Callable[[Any], dict[str, float]]
    analytic_model: Callable[[Rig, Any], AnalyticModel]


@dataclass(frozen=True, kw_only=True, eq=False)
class Rig:
    """One rig (see the module docstring). Frozen; compared by identity (one per name)."""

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
    Params: type[RigParams]
    tasks: tuple[TaskSpec, ...]
    designs: tuple[DesignSpec, ...]
    scenarios: tuple[Scenario, ...]
    study: StudySetup
    demo: str
    folder: Path
    parts: RigParts
    plans: tuple[PlanSpec, ...] = ()
    tracking: Tracking | None = None
    free_response: FreeResponse | None = None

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
        for kind, found in (
            ("scenario", [s.name for s in self.scenarios]),
            ("design", [d.name for d in self.designs]),
            ("task", [t.name for t in self.tasks]),
        ):
            if len(set(found)) != len(found):
                raise InputError(f"{self.name}: a {kind} name is declared twice in {found}")
        designs = {d.name for d in self.designs}
        for used, by in (
            *((s.design, f"scenario {s.name!r}") for s in self.scenarios),
            *((t.policy, f"task {t.name!r}") for t in self.tasks),
        ):
            if used is not None and used not in designs:
                raise InputError(f"{self.name}: {by} names design {used!r}, which is not declared")
        declared: dict[str, DesignSpec] = {}
        for spec in self.designs:
            named = (spec.goal, spec.start if isinstance(spec.start, str) else None)
            for eq in (e for e in named if e is not None):
                if eq not in self.equilibria:
                    raise InputError(
                        f"{self.name}: design {spec.name!r} names equilibrium {eq!r}, "
                        "which is not declared"
                    )
            match spec:
                case PlannedSwingup() | PlanFreeSwingup():  # caught by a design declared before
                    caught = declared.get(spec.balance)
                    if caught is None or not caught.runs:
                        raise InputError(
                            f"{self.name}: design {spec.name!r} hands over to "
                            f"{spec.balance!r}, which must be a runnable design declared "
                            "before it"
                        )
            if isinstance(spec, PlannedSwingup) and spec.plan not in {p.name for p in self.plans}:
                raise InputError(
                    f"{self.name}: design {spec.name!r} follows plan {spec.plan!r}, which is not "
                    "declared"
                )
            declared[spec.name] = spec
        if self.demo not in {s.name for s in self.scenarios}:
            raise InputError(f"{self.name}: the demo {self.demo!r} is not a declared scenario")

    def __repr__(self) -> str:
        return f"<rig {self.name}: {self.title}>"

    # --- what the rig is ------------------------------------------------------------------

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints in MuJoCo order."""
        return tuple(j.name for j in self.joints)

    @property
    def sensors(self) -> tuple[str, ...]:
        """Every sensor in MuJoCo order: the encoders (one per joint), then the velocity
        sensors of the joints that have one."""
        return self.encoders + self.rate_sensors

    @property
    def rate_sensors(self) -> tuple[str, ...]:
        """The velocity sensors, in joint order (none where the rig measures positions only)."""
        return tuple(j.rate_sensor for j in self.joints if j.rate_sensor)

    def readings(self, x: ArrayLike) -> np.ndarray:
        """What the sensors read at MuJoCo state ``x = [qpos; qvel]``, unrounded, in
        :attr:`sensors` order: each joint's position, then the measured velocities."""
        x = np.asarray(x, dtype=float)
        n = len(self.joints)
        rates = [n + i for i, j in enumerate(self.joints) if j.rate_sensor]
        return np.concatenate([x[:n], x[rates]])

    @property
    def encoders(self) -> tuple[str, ...]:
        """The position sensors (one per joint), in joint order."""
        return tuple(j.sensor for j in self.joints)

    @property
    def signals(self) -> Signals:
        """What a law on this rig reads and drives."""
        return Signals(outputs=self.sensors, inputs=(self.actuator,))

    @property
    def cart(self) -> Joint | None:
        """The slide joint of a cart rig; None for an arm."""
        return self.joints[0] if self.kind == "cart" else None

    def rail_half_length(self, params: RigParams | None = None) -> float:
        """How far the cart may go either side of the rail's centre (m): the slide joint's
        range in the model built from ``params``. ``InputError`` for an arm."""
        if self.cart is None:
            raise InputError(f"{self.name} is an arm; it has no rail")
        return float(self.build_model(params).joint(self.cart.name).range[1])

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

    def to_report(self, x: ArrayLike) -> np.ndarray:
        """MuJoCo ``[qpos; qvel]`` → the report's state."""
        return self.report_map.to_report(x)

    def from_report(self, x: ArrayLike) -> np.ndarray:
        """The report's state → MuJoCo ``[qpos; qvel]``."""
        return self.report_map.from_report(x)

    def report_angle(self, joint: str) -> str:
        """The report state holding the absolute angle of hinge ``joint``."""
        index = self.joint_names.index(self.joint(joint).name)
        return self.report_map.state_names[self.report_map.order.index(index)]

    def absolute_angles(self, qpos: ArrayLike) -> np.ndarray:
        """The pendulum's absolute angles (the report's) from MuJoCo joint positions,
        ``(..., n_joints)`` → ``(..., n_hinges)``."""
        rows = [i for i, j in enumerate(self.joints) if j.kind == "hinge"]
        absolute = np.asarray(self.report_map.absolute, dtype=float)[rows]
        return np.asarray(qpos, dtype=float) @ absolute.T

    def joint_positions(self, angles: ArrayLike, cart: float = 0.0) -> np.ndarray:
        """MuJoCo joint positions from absolute pendulum angles (and the cart's position):
        the inverse of :meth:`absolute_angles`."""
        generalised = np.zeros(len(self.joints))
        hinges = [i for i, j in enumerate(self.joints) if j.kind == "hinge"]
        generalised[hinges] = angles
        if self.kind == "cart":
            generalised[0] = cart
        return np.linalg.solve(np.asarray(self.report_map.absolute, dtype=float), generalised)

    def equilibrium_state(self, name: str | None = None) -> np.ndarray:
        """MuJoCo state ``[qpos; qvel]`` of a named equilibrium (at rest, zero input; the
        model's ``<keyframe>`` of that name is written from the same declaration).

        ``name=None`` is the rig's default; an unknown name raises ``InputError`` listing the
        rig's equilibria.
        """
        name = self.default_equilibrium if name is None else name
        if name not in self.equilibria:
            raise InputError(
                f"unknown equilibrium {name!r} for {self.name}; "
                f"expected one of: {', '.join(self.equilibria)}"
            )
        qpos = [float(self.equilibria[name][j]) for j in self.joint_names]
        return np.concatenate([qpos, np.zeros(len(qpos))])

    # --- what it declares -----------------------------------------------------------------

    def task(self, name: str) -> TaskSpec:
        """A task by name; ``InputError`` listing the rig's tasks otherwise."""
        return _named(self.tasks, name, "task", self.name)

    def design(self, name: str) -> DesignSpec:
        """A design's declaration by name; ``InputError`` listing the runnable ones otherwise."""
        for spec in self.designs:
            if spec.name == name:
                return spec
        runnable = ", ".join(d.name for d in self.designs if d.runs)
        raise InputError(f"unknown design {name!r} for {self.name}; expected one of: {runnable}")

    def runnable(self, name: str) -> DesignSpec:
        """:meth:`design`, refusing one with no discrete law (a continuous-time gain)."""
        spec = self.design(name)
        if not spec.runs:
            runnable = ", ".join(d.name for d in self.designs if d.runs)
            raise InputError(
                f"design {name!r} of {self.name} is a continuous-time gain with no law to run; "
                f"expected one of: {runnable}"
            )
        return spec

    def scenario(self, name: str) -> Scenario:
        """A scenario by name; ``InputError`` listing the rig's scenarios otherwise."""
        return _named(self.scenarios, name, "scenario", self.name)

    def plan_spec(self, start: str, goal: str, label: str = "") -> PlanSpec | None:
        """The shipped plan from ``start`` to ``goal`` labelled ``label``, if the rig ships
        one."""
        wanted = (start, goal, label)
        return next((p for p in self.plans if (p.start, p.goal, p.label) == wanted), None)

    @property
    def plans_dir(self) -> Path:
        """Where the rig's shipped plans live."""
        return self.folder / "plans"

    def report_weights(self, q_report: np.ndarray) -> np.ndarray:
        """A weight on the report's state, carried over to MuJoCo's: ``Tᵀ·Q·T``."""
        t = self.report_map.matrix
        return t.T @ np.asarray(q_report, dtype=float) @ t

    # --- how it is built ------------------------------------------------------------------

    def mjcf(self, params: RigParams | None = None) -> str:
        """The MJCF of ``params`` (default: documented), as text."""
        return self.parts.mjcf(self, self._params(params))

    def build_spec(self, params: RigParams | None = None) -> mujoco.MjSpec:
        """The MJCF of ``params`` (default: documented) as an ``MjSpec``."""
        return spec_from_text(self.mjcf(params))

    def build_model(self, params: RigParams | None = None) -> mujoco.MjModel:
        """The compiled model of ``params`` (default: documented)."""
        return self.build_spec(params).compile()

    def physics_model(self, params: RigParams | None = None) -> mujoco.MjModel:
        """:meth:`build_model` without the sky's and floor's textures: they are drawing only
        and most of a compile (5.7 → 1.6 ms on the UNAM rig), and the dynamics are the rig's
        to the bit. For the many models of a fit or a study, never for rendering."""
        spec = self.build_spec(params)
        for material in spec.materials:
            material.textures = [""] * len(material.textures)
        for texture in list(spec.textures):
            spec.delete(texture)
        return spec.compile()

    def encoder_resolutions(self, params: RigParams | None = None) -> dict[str, float]:
        """Each sensor's quantisation step (m or rad per count; 0: read exactly, as every
        velocity sensor is)."""
        steps = dict(self.parts.encoder_resolutions(self._params(params)))
        steps.update(dict.fromkeys(self.rate_sensors, 0.0))
        return steps

    def analytic_model(self, params: RigParams | None = None) -> AnalyticModel:
        """The Euler–Lagrange twin in the report's coordinates (independent of MuJoCo)."""
        return self.parts.analytic_model(self, self._params(params))

    def analytic_linearization(
        self, x: np.ndarray, u: float, params: RigParams | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The analytic model's ``(A, B)`` at MuJoCo state ``x``, in MuJoCo's coordinates:
        with ``x_report = T·x``, ``A_mujoco = T⁻¹·A_report·T`` and ``B_mujoco = T⁻¹·B_report``."""
        t = self.report_map.matrix
        a, b = self.analytic_model(params).linearize(self.to_report(x), u)
        return np.linalg.solve(t, a @ t), np.linalg.solve(t, b)

    def _params(self, params: RigParams | None) -> RigParams:
        if params is None:
            return self.Params()
        if not isinstance(params, self.Params):  # a value check, not a dispatch on kinds
            raise InputError(
                f"params for {self.name} must be its Params; got {type(params).__name__}"
            )
        return params


def _named(items, name: str, what: str, rig: str):
    for item in items:
        if item.name == name:
            return item
    known = ", ".join(i.name for i in items)
    raise InputError(f"unknown {what} {name!r} for {rig}; expected one of: {known}")


__all__ = ["ANGLE_ZEROS", "JOINT_KINDS", "RIG_KINDS", "Joint", "ReportMap", "Rig", "RigParts"]
