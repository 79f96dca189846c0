"""``pendsim linearize``: the linear model of a rig about an equilibrium, with its analysis."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING

from pendsim import rigs
from pendsim.cli.common import (
    add_params,
    add_rig,
    complex_list,
    format_matrix,
    params_from,
    rig_from,
)

if TYPE_CHECKING:
    from controllers.analysis import Analysis
    from pendsim.linearization import Linearization

NAME = "linearize"
HELP = "linear model of a rig about an equilibrium"
DESCRIPTION = (
    "Linearise the MuJoCo model about a named equilibrium and print A, B, C, D with their analysis."
)


def _default_first(rig) -> list[str]:
    return [rig.default_equilibrium, *(e for e in rig.equilibria if e != rig.default_equilibrium)]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument(
        "--at",
        metavar="EQUILIBRIUM",
        default=None,
        help="named equilibrium (default first): "
        + "; ".join(f"{name}: {', '.join(_default_first(rig))}" for name, rig in rigs.RIGS.items()),
    )
    parser.add_argument(
        "--dt",
        metavar="SECONDS",
        type=float,
        default=None,
        help="sample period for a discrete (ZOH) model; a whole number of 1 ms steps",
    )
    add_params(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def analysis(lin: Linearization) -> Analysis:
    """Modes, controllability, observability and channels of ``lin``."""
    from controllers import analyze

    return analyze(
        lin.A,
        lin.B,
        lin.C,
        lin.D,
        dt=lin.dt,
        input_names=lin.input_names,
        output_names=lin.output_names,
    )


def as_json(lin: Linearization) -> dict:
    """The ``--json`` object: the matrices, their names and the analysis."""
    result = analysis(lin)
    return {
        "rig": lin.rig,
        "equilibrium": lin.equilibrium,
        "dt": lin.dt,
        "state_names": list(lin.state_names),
        "input_names": list(lin.input_names),
        "output_names": list(lin.output_names),
        "A": lin.A.tolist(),
        "B": lin.B.tolist(),
        "C": lin.C.tolist(),
        "D": lin.D.tolist(),
        "eigenvalues": [[float(v.real), float(v.imag)] for v in result.eigenvalues],
        "controllable": result.controllable,
        "controllability_rank": result.controllability_rank,
        "controllability_condition": result.controllability_condition,
        "observable": result.observable,
        "observability_rank": result.observability_rank,
        "observability_condition": result.observability_condition,
        "transfer": [
            {
                "input": ch.input_name,
                "output": ch.output_name,
                "poles": [[float(v.real), float(v.imag)] for v in ch.poles],
                "zeros": [[float(v.real), float(v.imag)] for v in ch.zeros],
            }
            for ch in result.channels
        ],
    }


def run(args: argparse.Namespace) -> None:
    from pendsim.linearization import linearize_rig

    rig = rig_from(args)
    lin = linearize_rig(rig, at=args.at, params=params_from(rig, args), dt=args.dt)
    if args.json:
        print(json.dumps(as_json(lin)))
        return
    result = analysis(lin)
    domain = "continuous time" if lin.dt is None else f"discrete, dt = {lin.dt:g} s (ZOH)"
    print(f"{lin.rig} about {lin.equilibrium}, {domain}; MuJoCo linearised by central differences")
    print(format_matrix("A", lin.A, lin.state_names, lin.state_names))
    print(format_matrix("B", lin.B, lin.state_names, lin.input_names))
    print(format_matrix("C", lin.C, lin.output_names, lin.state_names))
    print(format_matrix("D", lin.D, lin.output_names, lin.input_names))
    n = result.n_states
    print(f"eigenvalues: {complex_list(result.eigenvalues)}")
    print(
        f"controllable: {'yes' if result.controllable else 'no'} (rank "
        f"{result.controllability_rank} of {n}, condition {result.controllability_condition:.3g})"
    )
    print(
        f"observable:   {'yes' if result.observable else 'no'} (rank "
        f"{result.observability_rank} of {n}, condition {result.observability_condition:.3g})"
    )
    for ch in result.channels:
        print(
            f"{ch.input_name} -> {ch.output_name}: poles [{complex_list(ch.poles)}], "
            f"zeros [{complex_list(ch.zeros)}]"
        )
