"""``pendsim`` on the command line: one module per command, its flags beside its handler.

Each command module (``pendsim/cli/<command>.py``) holds ``NAME``, ``HELP``, ``DESCRIPTION``,
``add_arguments(parser)`` and ``run(args)``; this package only collects them into one parser
and maps errors to exit statuses: 0 on success; 2 with one line on stderr for bad input (an
unknown rig, equilibrium, scenario or parameter, an unphysical value, a bad period, an
unwritable directory: anything raised as :class:`pendsim.errors.InputError`); 1 with one line
when no offscreen OpenGL can be had. Any other exception is a bug and shows its traceback.

The commands import what they need when they run, so ``pendsim --help`` and
``pendsim params`` answer without loading MuJoCo, python-control or dm_control.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pendsim import render
from pendsim.cli import (
    analyze,
    bench,
    demo,
    export,
    firmware,
    gains,
    identify,
    linearize,
    params,
    pil,
    plan,
    record,
    run,
    sweep,
    validate,
)
from pendsim.cli.common import Parser
from pendsim.errors import InputError

# In the order `pendsim --help` lists them.
COMMANDS = (
    linearize,
    analyze,
    gains,
    run,
    demo,
    validate,
    sweep,
    plan,
    record,
    identify,
    export,
    pil,
    firmware,
    bench,
    params,
)


def build_parser() -> argparse.ArgumentParser:
    """The ``pendsim`` argument parser: every command's own flags, collected."""
    parser = Parser(prog="pendsim", description="Real pendulum rigs in MuJoCo.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in COMMANDS:
        own = sub.add_parser(command.NAME, help=command.HELP, description=command.DESCRIPTION)
        command.add_arguments(own)
        own.set_defaults(handler=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``pendsim`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        status = args.handler(args)
    except InputError as error:  # bad input: one line, no traceback
        print(f"pendsim {args.command}: error: {error}", file=sys.stderr)
        return 2
    except render.RenderingError as error:  # no OpenGL to be had: one line too
        print(f"pendsim {args.command}: error: {error}", file=sys.stderr)
        return 1
    return int(status or 0)  # a command may return its own status (export --require-fit)


__all__ = ["COMMANDS", "build_parser", "main"]
