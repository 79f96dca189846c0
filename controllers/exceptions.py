"""Errors raised by :mod:`controllers`; each subclasses the built-in a caller would catch."""


class DimensionError(ValueError):
    """An array has the wrong shape for the others it goes with."""


class ControllabilityError(ValueError):
    """(A, B) is not controllable, so poles cannot be placed nor a Riccati equation solved."""


class ObservabilityError(ValueError):
    """(A, C) is not observable, so an observer cannot be designed."""
