"""The shared machinery of the rigs' frozen parameter sets: units, checks, replacement.

Each rig declares ``@dataclass(frozen=True) class Params(RigParams)`` with its fields made by
:func:`param`; validation runs in ``__post_init__``, so an unphysical set can never exist and
nothing is compiled from one.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Self

from controllers.exceptions import InputError

# What a field may hold. "positive": finite and > 0 (masses, lengths, resistances...);
# "nonnegative": finite and >= 0 (friction, gravity); "count": an integer >= 1; "finite":
# any finite real (a coefficient a study may make negative); "whole": an integer >= 0.
CHECKS = ("positive", "nonnegative", "count", "finite", "whole")


def param(default: Any, unit: str, doc: str, *, check: str | tuple[str, ...] = "positive") -> Any:
    """A parameter field: its default, its unit, one line of meaning and its check.

    ``check`` is one of :data:`CHECKS` or a tuple of allowed strings (a choice).
    """
    if isinstance(check, str) and check not in CHECKS:
        raise InputError(f"check must be one of {CHECKS} or a tuple of choices, got {check!r}")
    return dataclasses.field(default=default, metadata={"unit": unit, "doc": doc, "check": check})


def _check_value(name: str, value: Any, check: str | tuple[str, ...]) -> None:
    if isinstance(check, tuple):
        if value not in check:
            raise InputError(f"parameter {name} must be one of {', '.join(check)}; got {value!r}")
        return
    if check in ("count", "whole"):
        least = 1 if check == "count" else 0
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise InputError(f"parameter {name} must be an integer >= {least}; got {value!r}")
        return
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"parameter {name} must be a real number; got {value!r}")
    if not math.isfinite(value):
        raise InputError(f"parameter {name} must be finite; got {value!r}")
    if check == "positive" and value <= 0:
        raise InputError(f"parameter {name} must be > 0; got {value!r}")
    if check == "nonnegative" and value < 0:
        raise InputError(f"parameter {name} must be >= 0; got {value!r}")


@dataclasses.dataclass(frozen=True)
class RigParams:
    """Base of the rigs' frozen parameter dataclasses (validation and named replacement).
    Every rig's set has an input limit ``u_max`` (the actuator's ``ctrlrange``)."""

    if TYPE_CHECKING:  # every rig declares it (a field, with its default, of its own set)
        u_max: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check_value(f.name, getattr(self, f.name), f.metadata["check"])

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The parameter names, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def values(self) -> dict[str, Any]:
        """Every parameter by name, in declaration order."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def fields(cls) -> tuple[dataclasses.Field, ...]:
        """The parameter fields (name, default, ``metadata``: unit, doc, check)."""
        return dataclasses.fields(cls)

    @classmethod
    def unit(cls, name: str) -> str:
        """The unit of parameter ``name``."""
        return cls._field(name).metadata["unit"]

    @classmethod
    def _field(cls, name: str) -> dataclasses.Field:
        for f in dataclasses.fields(cls):
            if f.name == name:
                return f
        raise InputError(f"unknown parameter {name!r}; expected one of: {', '.join(cls.names())}")

    def replace(self, **changes: Any) -> Self:
        """A copy with some values changed; an unknown name raises ``InputError``."""
        for name in changes:
            self._field(name)
        return dataclasses.replace(self, **changes)

    def replace_from_strings(self, changes: Mapping[str, str]) -> Self:
        """Like :meth:`replace` with values given as text (``{"m1": "0.07"}``), as on a CLI."""
        parsed: dict[str, Any] = {}
        for name, text in changes.items():
            f = self._field(name)
            check = f.metadata["check"]
            if isinstance(check, tuple):
                parsed[name] = text
                continue
            try:
                parsed[name] = int(text) if check == "count" else float(text)
            except ValueError:
                kind = "an integer" if check == "count" else "a number"
                raise InputError(f"parameter {name} must be {kind}; got {text!r}") from None
        return self.replace(**parsed)

    def table(self) -> list[tuple[str, Any, str, str]]:
        """Rows ``(name, value, unit, meaning)`` for printing."""
        return [
            (f.name, getattr(self, f.name), f.metadata["unit"], f.metadata["doc"])
            for f in dataclasses.fields(self)
        ]

    def write(self, path: str | os.PathLike, *, rig: str, note: Mapping | None = None) -> Path:
        """The whole set as JSON ``{"rig", "params", ...note}``, written atomically: the file
        ``--params-file`` reads back."""
        from pendsim.files import write_text

        values = self.values()
        payload = {"rig": rig, "params": values, **(note or {})}
        return write_text(path, json.dumps(payload, indent=1, ensure_ascii=False) + "\n")

    @classmethod
    def read(cls, path: str | os.PathLike, *, rig: str, name: str = "--params-file") -> Self:
        """A set written by :meth:`write` (or any JSON object with a ``params`` object naming
        some of the parameters; the rest keep their documented values).

        Raises:
            InputError: one line naming ``name``: unreadable, not that shape, another rig's,
                an unknown parameter or a value its check refuses.
        """
        try:
            payload = json.loads(Path(path).read_text(encoding="utf-8"))
        except OSError as error:
            raise InputError(f"{name} {str(path)!r} cannot be read: {error.strerror}") from None
        except ValueError as error:
            raise InputError(f"{name} {str(path)!r} is not JSON: {error}") from None
        if not isinstance(payload, dict) or not isinstance(payload.get("params"), dict):
            raise InputError(f"{name} {str(path)!r} needs a JSON object with a 'params' object")
        of = payload.get("rig", payload.get("system", rig))  # "system": an older file's key
        if of != rig:
            raise InputError(f"{name} {str(path)!r} holds parameters of {of}, not {rig}")
        try:
            return cls().replace(**payload["params"])
        except InputError as error:
            raise InputError(f"{name} {str(path)!r}: {error}") from None
