"""Control design and analysis on matrices and signals. Never imports MuJoCo.

Conventions: state feedback ``u = −K·x``; continuous time unless a sample period ``dt`` is
given; arrays are 2-D ``(rows, columns)``. The discrete laws that run in closed loop, and
their contract, are in :mod:`controllers.laws`.

Names are imported on first use (python-control takes over a second to import), so
``from controllers.laws import ObserverFeedback`` costs numpy only.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# public name -> the submodule defining it
_EXPORTS = {
    "Analysis": "analysis",
    "Channel": "analysis",
    "analyze": "analysis",
    "condition_number": "analysis",
    "Gain": "design",
    "KalmanGain": "design",
    "acker": "design",
    "dkalman": "design",
    "dlqg": "design",
    "dlqi": "design",
    "dlqr": "design",
    "kalman": "design",
    "lqr": "design",
    "luenberger": "design",
    "place": "design",
    "servo_plant": "design",
    "c2d": "discretize",
    "map_poles": "discretize",
    "ControllabilityError": "exceptions",
    "DimensionError": "exceptions",
    "InputError": "exceptions",
    "ObservabilityError": "exceptions",
    "PID": "pid",
    "wrap_angle": "angles",
}

if TYPE_CHECKING:  # pragma: no cover - for type checkers and editors only
    from controllers.analysis import Analysis, Channel, analyze, condition_number
    from controllers.angles import wrap_angle
    from controllers.design import (
        Gain,
        KalmanGain,
        acker,
        dkalman,
        dlqg,
        dlqi,
        dlqr,
        kalman,
        lqr,
        luenberger,
        place,
        servo_plant,
    )
    from controllers.discretize import c2d, map_poles
    from controllers.exceptions import (
        ControllabilityError,
        DimensionError,
        InputError,
        ObservabilityError,
    )
    from controllers.pid import PID


def __getattr__(name: str) -> Any:
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'controllers' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f"controllers.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


__all__ = [
    "PID",
    "Analysis",
    "Channel",
    "ControllabilityError",
    "DimensionError",
    "Gain",
    "InputError",
    "KalmanGain",
    "ObservabilityError",
    "acker",
    "analyze",
    "c2d",
    "condition_number",
    "dkalman",
    "dlqg",
    "dlqi",
    "dlqr",
    "kalman",
    "lqr",
    "luenberger",
    "map_poles",
    "place",
    "servo_plant",
    "wrap_angle",
]
