"""What the commands share: the one-line-error parser, the rig and parameter flags, checks of
numbers given as flags, and the tables they print."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from pendsim import rigs
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.rig import Rig

if TYPE_CHECKING:
    import numpy as np


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``pendsim <cmd>: error: ...``."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_rig(
    parser: argparse.ArgumentParser, *, optional: bool = False, help_text: str | None = None
) -> None:
    """The positional RIG: the name of a registered rig (the handler resolves it once,
    :func:`rig_from`)."""
    choices = list(rigs.RIGS)
    parser.add_argument(
        "rig",
        nargs="?" if optional else None,
        choices=choices,
        metavar="RIG",
        help=help_text or f"one of: {', '.join(choices)}",
    )


def rig_from(args: argparse.Namespace) -> Rig:
    """The rig the command was given: its name turned into the rig, here and only here."""
    return rigs.get(args.rig)


def add_params(
    parser: argparse.ArgumentParser, help_text: str = "change a parameter of the rig (repeatable)"
) -> None:
    """``--param NAME=VALUE`` (repeatable) and ``--params-file FILE``."""
    parser.add_argument(
        "--param", metavar="NAME=VALUE", action="append", default=[], help=help_text
    )
    parser.add_argument(
        "--params-file",
        metavar="FILE",
        default=None,
        help="start from this parameter set (JSON, as pendsim identify writes) instead of "
        "the documented one; --param changes apply on top",
    )


def params_from(rig: Rig, args: argparse.Namespace, *, from_file: bool = True) -> RigParams:
    """The documented set, or ``--params-file``'s (unless ``from_file`` is False), then each
    ``--param`` on top."""
    changes: dict[str, str] = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            raise InputError(f"--param expects NAME=VALUE; got {item!r}")
        changes[name] = value
    base = rig.Params()
    if from_file and args.params_file:
        base = rig.Params.read(args.params_file, rig=rig.name, name="--params-file")
    return base.replace_from_strings(changes)


def add_run_output(parser: argparse.ArgumentParser) -> None:
    """The flags of what a run writes beside its trajectory: its video and plot."""
    from pendsim import render

    parser.add_argument("--no-video", action="store_true", help="do not write video.mp4")
    parser.add_argument("--no-plot", action="store_true", help="do not write plot.png")
    parser.add_argument(
        "--fps",
        type=int,
        default=render.DEFAULT_FPS,
        help=f"video frame rate (default {render.DEFAULT_FPS})",
    )
    parser.add_argument(
        "--size",
        default="{}x{}".format(*render.DEFAULT_SIZE),
        metavar="WxH",
        help="video size in pixels (default 640x480)",
    )
    parser.add_argument(
        "--camera",
        default=render.DEFAULT_CAMERA,
        metavar="NAME",
        help="camera: track (default) or fixed",
    )


def run_output_from(args: argparse.Namespace, rig: Rig, params: RigParams) -> tuple[int, int]:
    """The video's size, once :func:`add_run_output`'s flags are checked (one line each)."""
    from pendsim import render

    size = render.parse_size(args.size, name="--size")
    render.check_camera(rig.build_model(params), args.camera, name="--camera")
    if args.fps <= 0:
        raise InputError(f"--fps must be a positive integer; got {args.fps}")
    return size


def positive(value: float | None, flag: str, *, unit: str = "seconds") -> None:
    """``InputError`` naming ``flag`` unless ``value`` is None or a finite number > 0."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise InputError(f"{flag} must be a positive number of {unit}; got {value}")


def format_matrix(name: str, matrix: np.ndarray, rows: Sequence[str], cols: Sequence[str]) -> str:
    """``matrix`` as a table with named rows and columns."""
    width = max(12, *(len(c) + 2 for c in cols))
    label = max(len(r) for r in rows) + 2
    lines = [f"{name} =", " " * label + "".join(f"{c:>{width}}" for c in cols)]
    for r, row in zip(rows, matrix, strict=True):
        lines.append(f"{r:<{label}}" + "".join(f"{v:>{width}.6g}" for v in row))
    return "\n".join(lines)


def complex_list(values: np.ndarray) -> str:
    """Complex numbers as ``a+bj`` (real ones plain), comma-separated."""
    return ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" if v.imag else f"{v.real:.6g}" for v in values)
