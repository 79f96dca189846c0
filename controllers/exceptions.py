"""Errors raised by :mod:`controllers` (and by pendsim, which builds on them).

Every error that means "the caller asked for something that is not allowed" derives from
:class:`InputError`, itself a ``ValueError``: a command line catches ``InputError`` and prints
one line, while any other exception is a bug and keeps its traceback.
"""


class InputError(ValueError):
    """Bad input: a value, name or shape the caller gave is not one that is allowed."""


class DimensionError(InputError):
    """An array has the wrong shape for the others it goes with."""


class ControllabilityError(InputError):
    """(A, B) is not controllable, so poles cannot be placed nor a Riccati equation solved."""


class ObservabilityError(InputError):
    """(A, C) is not observable, so an observer cannot be designed."""
