"""The rigs, one package each, and the registry that finds them.

A rig is a folder ``pendsim/systems/<rig>/`` holding its whole story (see any rig's
``__init__.py``): ``params.py`` (``Params``), ``model.py`` (the MJCF written from ``Params``,
``build_spec``, ``build_model``, ``encoder_resolutions``), ``analytic.py``
(``analytic_model``, the Euler–Lagrange twin), ``designs.py``, ``scenarios.py`` and
``task.py`` (its dm_control domain). Its ``__init__.py`` declares ``RIG`` (a
:class:`~pendsim.systems._rig.Rig`: kind, joints, actuator, sensors, angle zero, report map,
equilibria, tasks, headline scenario) and exposes ``NAME``, ``Params``, ``to_report``,
``from_report`` and, imported on first use, the functions above. Every folder here that does
not start with ``_`` is a rig; nothing else needs to be told about a new one.
"""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType

import numpy as np

from pendsim.errors import InputError


def _discover() -> dict[str, ModuleType]:
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.ispkg and not info.name.startswith("_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            if module.RIG.name != info.name:
                raise ImportError(f"rig folder {info.name!r} declares RIG.name {module.RIG.name!r}")
            found[info.name] = module
    return found


SYSTEMS: dict[str, ModuleType] = _discover()
globals().update(SYSTEMS)  # systems.cartpole, ... as attributes


def get(name: str) -> ModuleType:
    """The rig package called ``name``; ``InputError`` listing the valid names otherwise."""
    try:
        return SYSTEMS[name]
    except KeyError:
        raise InputError(
            f"unknown system {name!r}; expected one of: {', '.join(SYSTEMS)}"
        ) from None


def physics_model(system: ModuleType, params: object | None = None):
    """``system.build_model(params)`` without the sky's and floor's textures: they are
    drawing only and most of a compile (5.7 → 1.6 ms on the UNAM rig), and the dynamics are
    the rig's to the bit. For the many models of a fit or a study, never for rendering."""
    spec = system.build_spec(params)
    for material in spec.materials:
        material.textures = [""] * len(material.textures)
    for texture in list(spec.textures):
        spec.delete(texture)
    return spec.compile()


def equilibrium_state(
    system: ModuleType, name: str | None = None, *, model: object | None = None
) -> np.ndarray:
    """MuJoCo state ``[qpos; qvel]`` of a named equilibrium (at rest, zero input), read from
    the model's ``<keyframe>`` of that name.

    ``name=None`` is the rig's default equilibrium; ``model`` (default: the documented
    parameters' model) is the compiled model to read it from. An unknown name raises
    ``InputError`` listing the rig's equilibria.
    """
    rig = system.RIG
    name = rig.default_equilibrium if name is None else name
    if name not in rig.equilibria:
        raise InputError(
            f"unknown equilibrium {name!r} for {rig.name}; "
            f"expected one of: {', '.join(rig.equilibria)}"
        )
    model = system.build_model() if model is None else model
    key = model.key(name)
    qpos = [key.qpos[model.joint(j).qposadr[0]] for j in rig.joint_names]
    return np.concatenate([qpos, np.zeros(len(qpos))])


def analytic_linearization(
    system: ModuleType, x: np.ndarray, u: float, params: object | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The analytic model's ``(A, B)`` at MuJoCo state ``x``, expressed in MuJoCo's coordinates.

    With ``x_report = T·x``: ``A_mujoco = T⁻¹·A_report·T`` and ``B_mujoco = T⁻¹·B_report``.
    """
    t = system.RIG.report_map.matrix
    a, b = system.analytic_model(params).linearize(system.to_report(x), u)
    return np.linalg.solve(t, a @ t), np.linalg.solve(t, b)


__all__ = ["SYSTEMS", "analytic_linearization", "equilibrium_state", "get", *SYSTEMS]
