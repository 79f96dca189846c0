"""Solve every rig's shipped plans again (``RIG.plans``) and write them into
``pendsim/rigs/<rig>/plans/`` (each file atomically). Takes about half a minute: the scenarios
and the demo use the shipped files and never wait for a solver.

``--check`` writes nothing and exits 1 if a solved plan differs from the shipped one by more
than ``PLAN_TOLERANCE`` (states in rad, m, rad/s, m/s; the input in its unit).

python scripts/generate_plans.py [--rig cartpole] [--check]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from pendsim import rigs
from pendsim.planning import PLAN_TOLERANCE, plan, read_plan, write_plan


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rig", choices=list(rigs.RIGS), default=None)
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on a change")
    args = parser.parse_args(argv)
    stale = 0
    for rig in [rigs.get(args.rig)] if args.rig else list(rigs.RIGS.values()):
        name = rig.name
        for spec in rig.plans:
            solved = plan(rig, spec.start, spec.goal, label=spec.label)
            figures = ", ".join(
                f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                for k, v in solved.stats.items()
            )
            if args.check:
                shipped = read_plan(rig, spec.name)
                gap = max(
                    float(np.max(np.abs(solved.states - shipped.states))),
                    float(np.max(np.abs(solved.inputs - shipped.inputs))),
                )
                verdict = "matches" if gap <= PLAN_TOLERANCE else "DIFFERS"
                stale += gap > PLAN_TOLERANCE
                print(
                    f"{name} {spec.name}: {verdict} the shipped plan "
                    f"(largest gap {gap:.2g}); {figures}"
                )
            else:
                path = write_plan(solved, rig.plans_dir)
                print(f"{path}: {figures}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
