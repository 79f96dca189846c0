"""pendsim: three real pendulum rigs in MuJoCo, their analytic twins and their linear models.

>>> from pendsim import systems, linearize_system
>>> lin = linearize_system("cartpole", at="up")          # continuous A, B, C, D from MuJoCo
>>> model = systems.unam_double_pendulum.build_model()   # with documented parameters
"""

from pendsim import systems
from pendsim.linearize import Linearization, NotAnEquilibriumError, linearize, linearize_system

__version__ = "0.1.0"

__all__ = [
    "Linearization",
    "NotAnEquilibriumError",
    "linearize",
    "linearize_system",
    "systems",
]
