"""Render every documented scenario of every rig into out/<rig>/<scenario>/.

python scripts/render_all.py --out out/all
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from pendsim import output, scenarios
from pendsim.files import prepare_directory


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/all")
    parser.add_argument(
        "--duration",
        type=float,
        default=None,
        help="seconds per scenario (default: each scenario's own)",
    )
    parser.add_argument("--no-video", action="store_true")
    args = parser.parse_args(argv)
    root = Path(args.out)
    for rig, known in scenarios.all_scenarios().items():
        for name in known:
            result = scenarios.run_scenario(rig, name, duration=args.duration)
            directory = prepare_directory(root / rig / name)
            output.write_run(result, directory, video=not args.no_video)
            print(f"{rig:<22}{name:<22}{directory}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
