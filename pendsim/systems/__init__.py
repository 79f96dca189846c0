"""The three rigs, one module each, and the registry that names them.

Every rig module exposes the same names: ``NAME``, ``MODEL_FILE``, ``JOINTS``, ``ACTUATOR``,
``INPUT_UNIT``, ``SENSORS``, ``CONTROL_PERIOD``, ``EQUILIBRIA``, ``DEFAULT_EQUILIBRIUM``,
``REPORT_MAP`` (with ``to_report``/``from_report``), ``Params``, ``encoder_resolutions``,
``build_spec``, ``build_model`` and ``analytic_model``.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

from pendsim.systems import cartpole, double_cartpole, unam_double_pendulum

SYSTEMS: dict[str, ModuleType] = {
    module.NAME: module for module in (cartpole, double_cartpole, unam_double_pendulum)
}


def get(name: str) -> ModuleType:
    """The rig module called ``name``; ``ValueError`` listing the valid names otherwise."""
    try:
        return SYSTEMS[name]
    except KeyError:
        raise ValueError(
            f"unknown system {name!r}; expected one of: {', '.join(SYSTEMS)}"
        ) from None


def equilibrium_state(system: ModuleType, name: str | None = None) -> np.ndarray:
    """MuJoCo state ``[qpos; qvel]`` of a named equilibrium (at rest, zero input).

    ``name=None`` is the rig's ``DEFAULT_EQUILIBRIUM``; an unknown name raises ``ValueError``
    listing the rig's equilibria.
    """
    name = system.DEFAULT_EQUILIBRIUM if name is None else name
    try:
        positions = system.EQUILIBRIA[name]
    except KeyError:
        raise ValueError(
            f"unknown equilibrium {name!r} for {system.NAME}; "
            f"expected one of: {', '.join(system.EQUILIBRIA)}"
        ) from None
    qpos = [positions[joint] for joint in system.JOINTS]
    return np.concatenate([qpos, np.zeros(len(qpos))])


def analytic_linearization(
    system: ModuleType, x: np.ndarray, u: float, params: object | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The analytic model's ``(A, B)`` at MuJoCo state ``x``, expressed in MuJoCo's coordinates.

    With ``x_report = T·x``: ``A_mujoco = T⁻¹·A_report·T`` and ``B_mujoco = T⁻¹·B_report``.
    """
    t = system.REPORT_MAP.matrix
    a, b = system.analytic_model(params).linearize(system.to_report(x), u)
    return np.linalg.solve(t, a @ t), np.linalg.solve(t, b)


__all__ = [
    "SYSTEMS",
    "analytic_linearization",
    "cartpole",
    "double_cartpole",
    "equilibrium_state",
    "get",
    "unam_double_pendulum",
]
