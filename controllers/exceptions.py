"""Errors raised by :mod:`controllers`; each subclasses the built-in a caller would catch."""


class DimensionError(ValueError):
    """An array has the wrong shape for the others it goes with."""
