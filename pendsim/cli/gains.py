"""``pendsim gains``: every documented design of a rig, its gains and closed-loop poles."""

from __future__ import annotations

import argparse
import json

from pendsim.cli.common import add_params, add_rig, complex_list, params_from, rig_from

NAME = "gains"
HELP = "every documented controller design of a rig"
DESCRIPTION = (
    "Compute the documented designs from the MuJoCo linearisation and print their gains and "
    "closed-loop poles."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    add_params(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> None:
    import numpy as np

    from pendsim.designs import designs_for

    rig = rig_from(args)
    found = designs_for(rig, params_from(rig, args))
    if args.json:
        payload = {
            "rig": rig.name,
            "designs": {name: d.to_json() for name, d in found.items()},
        }
        print(json.dumps(payload))
        return
    print(
        f"{rig.name}: gains for u = −K·(x − x_op) in MuJoCo's state order (a PID: u = C(z)·(r − y))"
    )
    for name, design in found.items():
        domain = (
            "continuous" if design.dt is None else f"dt = {design.dt:g} s ({design.discretization})"
        )
        print(f"\n[{name}] {design.kind}, {domain}")
        print("  states: " + ", ".join(design.state_names))
        for key in ("K", "L", "L_filter"):
            value = getattr(design, key)
            if value is not None:
                rows = np.atleast_2d(value)
                text = "; ".join(" ".join(f"{v:.6g}" for v in row) for row in rows)
                print(f"  {key} = [{text}]")
        if design.gains:
            print("  gains: " + ", ".join(f"{k} = {v:g}" for k, v in design.gains.items()))
        print(f"  closed-loop poles: {complex_list(design.closed_loop_poles)}")
