"""pendsim: real pendulum rigs in MuJoCo, their analytic twins and their linear models.

>>> from pendsim import rigs, linearize_rig
>>> lin = linearize_rig(rigs.get("cartpole"), at="up")   # continuous A, B, C, D from MuJoCo
>>> model = rigs.get("unam_double_pendulum").build_model()   # with documented parameters

Importing pendsim is cheap: the names below load MuJoCo, sympy or python-control only when
first used. It registers every task as a Gymnasium environment (``pendsim/<rig>-<task>-v0``);
dm_control and shimmy are imported only when one is made.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

# Offscreen rendering: MuJoCo and dm_control pick their GL backend from MUJOCO_GL when first
# imported. With no display, EGL (pendsim.render falls back to OSMesa if EGL cannot start).
# This is the one place pendsim sets it; a MUJOCO_GL already set wins.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from pendsim import gymnasium_envs, rigs

__version__ = "0.1.0"

GYMNASIUM_IDS = gymnasium_envs.register_all()

_LAZY = {
    "Linearization": "pendsim.linearization",
    "linearize": "pendsim.linearization",
    "linearize_rig": "pendsim.linearization",
    "NotAnEquilibriumError": "pendsim.errors",
    "InputError": "pendsim.errors",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in ("suite", "designs", "scenarios", "simulate", "policies", "studies"):
        return importlib.import_module(f"pendsim.{name}")
    raise AttributeError(f"module 'pendsim' has no attribute {name!r}")


__all__ = [
    "GYMNASIUM_IDS",
    "InputError",
    "Linearization",
    "NotAnEquilibriumError",
    "linearize",
    "linearize_rig",
    "rigs",
]
