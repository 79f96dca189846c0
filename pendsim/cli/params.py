"""``pendsim params``: a rig's parameter set, with units and meanings."""

from __future__ import annotations

import argparse

from pendsim.cli.common import add_params, add_rig, params_from, rig_from

NAME = "params"
HELP = "a rig's parameter set with units"
DESCRIPTION = "Print a rig's parameters (after any --param changes)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    add_params(parser)


def run(args: argparse.Namespace) -> None:
    rows = params_from(rig_from(args), args).table()
    width = max(len(unit) for _, _, unit, _ in rows) + 2
    for name, value, unit, doc in rows:
        print(f"{name:<22}{value!s:>12} {unit:<{width}}{doc}")
