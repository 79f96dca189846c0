"""The rigs, one folder each, and the registry that turns a name into the rig.

A rig is a folder ``pendsim/rigs/<rig>/`` holding its whole story (see any rig's
``__init__.py``): ``params.py`` (``Params``), ``model.py`` (the MJCF written from ``Params``
and its encoder resolutions), ``analytic.py`` (the Euler–Lagrange twin), ``designs.py`` (what
each design is for, its weights and poles, the plans and their tracking), ``scenarios.py``
(the experiments, the studies' setup, the free response), ``plans/`` and ``recordings/``.
Its ``__init__.py`` builds ``RIG``, a :class:`pendsim.rig.Rig`. Every folder here that does
not start with ``_`` is a rig; nothing else needs to be told about a new one.

>>> from pendsim import rigs
>>> rig = rigs.get("cartpole")       # the one Rig of that name
>>> model = rig.build_model()
"""

from __future__ import annotations

import importlib
import pkgutil

from pendsim.errors import InputError
from pendsim.rig import Rig


def _discover() -> dict[str, Rig]:
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.ispkg and not info.name.startswith("_"):
            rig = importlib.import_module(f"{__name__}.{info.name}").RIG
            if rig.name != info.name:
                raise ImportError(f"rig folder {info.name!r} declares RIG.name {rig.name!r}")
            found[info.name] = rig
    return found


RIGS: dict[str, Rig] = _discover()


def get(rig: str | Rig) -> Rig:
    """The rig called ``rig`` (a rig is returned as it is); ``InputError`` listing the names
    otherwise."""
    if isinstance(rig, Rig):
        return rig
    try:
        return RIGS[rig]
    except KeyError:
        raise InputError(f"unknown rig {rig!r}; expected one of: {', '.join(RIGS)}") from None


__all__ = ["RIGS", "get"]
