"""Control design and analysis on matrices and signals. Never imports MuJoCo.

Conventions: state feedback ``u = −K·x``; continuous time unless a sample period ``dt`` is
given; arrays are 2-D ``(rows, columns)``.
"""

from controllers.analysis import Analysis, Channel, analyze, condition_number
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
from controllers.exceptions import ControllabilityError, DimensionError, ObservabilityError
from controllers.pid import PID

__all__ = [
    "PID",
    "Analysis",
    "Channel",
    "ControllabilityError",
    "DimensionError",
    "Gain",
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
]
