"""Compute every documented design of a rig from its MuJoCo linearisation and print the gains.

python scripts/print_gains.py cartpole
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from pendsim.designs import designs_for


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rig", nargs="?", default="unam_double_pendulum")
    args = parser.parse_args(argv)
    np.set_printoptions(precision=5, suppress=False, linewidth=100)
    for name, design in designs_for(args.rig).items():
        print(f"{name}: {design.kind}, dt = {design.dt}, states {', '.join(design.state_names)}")
        for key in ("K", "L", "L_filter"):
            value = getattr(design, key)
            if value is not None:
                print(f"  {key} =\n{np.atleast_2d(value)}")
        if design.gains:
            print(f"  gains = {design.gains}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
