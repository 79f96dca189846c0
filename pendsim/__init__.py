"""pendsim: three real pendulum rigs in MuJoCo, their analytic twins and their linear models.

>>> from pendsim import systems, linearize_system
>>> lin = linearize_system("cartpole", at="up")          # continuous A, B, C, D from MuJoCo
>>> model = systems.unam_double_pendulum.build_model()   # with documented parameters
"""

import os

# Offscreen rendering: MuJoCo picks its GL backend when first imported. With no display, EGL
# (pendsim.render falls back to OSMesa if EGL cannot start). A MUJOCO_GL already set wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from pendsim import systems
from pendsim.linearize import (
    Linearization,
    NotAnEquilibriumError,
    linearize,
    linearize_system,
)

__version__ = "0.1.0"


def _register_gymnasium() -> tuple[str, ...]:
    # Gymnasium IDs pendsim/<domain>-<task>-v0 for every suite task; dm_control and shimmy
    # are imported only when an environment is made.
    from pendsim import gymnasium_envs
    from pendsim.suite._tasks import TASK_NAMES

    return gymnasium_envs.register_all(TASK_NAMES)


GYMNASIUM_IDS = _register_gymnasium()

__all__ = [
    "GYMNASIUM_IDS",
    "Linearization",
    "NotAnEquilibriumError",
    "linearize",
    "linearize_system",
    "systems",
]
