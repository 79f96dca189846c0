"""Small pieces every rig module uses: its coordinate map and MjSpec edits by name."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

# MuJoCo refuses a principal inertia below mjMINVAL (1e-15 kg·m²). A point mass therefore
# carries this much about each axis: below 1e-8 of m·l² for every link of the three rigs.
POINT_MASS_INERTIA = 1e-12  # kg·m²


@dataclass(frozen=True)
class ReportMap:
    """The linear map from MuJoCo's state ``[qpos; qvel]`` to the report's state.

    ``absolute`` turns MuJoCo's joint coordinates (relative hinge angles) into the report's
    generalised coordinates (absolute angles); ``order`` then picks report state i as entry
    ``order[i]`` of ``[q_abs; q̇_abs]``.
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
            raise ValueError(f"state has shape {x.shape}; expected ({len(self.order)},)")
        return x


def set_point_mass(body: mujoco.MjsBody, mass: float, pos: Sequence[float]) -> None:
    """Make ``body``'s inertia a point mass at ``pos`` (body frame)."""
    body.mass = mass
    body.ipos = list(pos)
    body.inertia = [POINT_MASS_INERTIA] * 3


def set_encoder_resolutions(spec: mujoco.MjSpec, resolutions: dict[str, float]) -> None:
    """Write each sensor's quantisation step into its ``<numeric name="<sensor>_resolution">``."""
    for sensor, step in resolutions.items():
        spec.numeric(f"{sensor}_resolution").data = [step]


def set_gravity(spec: mujoco.MjSpec, g: float) -> None:
    """Gravity of ``g`` m/s² along −z."""
    spec.option.gravity = [0.0, 0.0, -g]


def set_damping(element: mujoco.MjsJoint | mujoco.MjsTendon, value: float) -> None:
    """Linear viscous damping of a joint or tendon (N·m·s/rad or N·s/m)."""
    damping = list(element.damping)
    damping[0] = value
    element.damping = damping
