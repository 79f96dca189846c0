"""``pendsim bench``: the speed figures and their targets, as ratios measured in one run."""

from __future__ import annotations

import argparse
import json

NAME = "bench"
HELP = "the speed figures and their targets, as ratios measured in one run"
DESCRIPTION = (
    "Time, in this process and in one run, the single and batched closed loops against bare "
    "MuJoCo, a roa sweep here and on a 2-worker Dask cluster, linearisation, and `pendsim "
    "--help` as a whole process; print each with its target."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true", help="tiny sizes: to see it works")


def run(args: argparse.Namespace) -> None:
    from pendsim import bench

    figures = bench.run(quick=args.quick)
    if args.json:
        print(json.dumps(figures))
        return
    print(bench.report(figures))
