"""Control design and analysis on matrices and signals. Never imports MuJoCo.

Conventions: state feedback ``u = −K·x``; continuous time unless a sample period ``dt`` is
given; arrays are 2-D ``(rows, columns)``.
"""

from controllers.analysis import Analysis, Channel, analyze, condition_number
from controllers.exceptions import DimensionError

__all__ = ["Analysis", "Channel", "DimensionError", "analyze", "condition_number"]
