"""pendsim's exceptions. ``InputError`` (a ``ValueError``) is bad input from the caller; the
command line prints it as one line and exits 2. Anything else raised is a bug."""

from controllers.exceptions import InputError


class NotAnEquilibriumError(InputError):
    """Linearising about a point where the model is not at rest."""


__all__ = ["InputError", "NotAnEquilibriumError"]
