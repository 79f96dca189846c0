"""Run one documented scenario and render it: CSV, plot and MP4 in one directory.

python scripts/render_run.py unam_double_pendulum balance --out out/unam --duration 5
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pendsim import output, scenarios
from pendsim.files import prepare_directory


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rig")
    parser.add_argument("scenario")
    parser.add_argument("--out", default="out/render_run")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--camera", default="track")
    args = parser.parse_args(argv)
    result = scenarios.run_scenario(args.rig, args.scenario, duration=args.duration)
    written = output.write_run(result, prepare_directory(args.out), camera=args.camera)
    for kind, path in written.items():
        print(f"{kind:<6}{path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
