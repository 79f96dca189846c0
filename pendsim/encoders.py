"""What an incremental encoder reports. A leaf module: numpy, and MuJoCo for reading the
resolutions a model stores (``<numeric name="<sensor>_resolution">``)."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from controllers.exceptions import InputError


def quantize(reading: np.ndarray | float, step: np.ndarray | float) -> np.ndarray:
    """An encoder's reading: the position rounded to the nearest whole count of ``step``."""
    return step * np.round(np.asarray(reading) / step)


def resolutions(model: mujoco.MjModel, sensors: Sequence[str]) -> np.ndarray:
    """Each sensor's quantisation step, from the model's ``<sensor>_resolution`` numerics."""
    steps = []
    for sensor in sensors:
        try:
            steps.append(float(model.numeric(f"{sensor}_resolution").data[0]))
        except KeyError:
            raise InputError(
                f"model has no numeric {sensor}_resolution for sensor {sensor!r}"
            ) from None
    return np.array(steps)
