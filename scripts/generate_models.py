"""Write models/<rig>.xml for every rig from its documented parameters (each file atomically).

The MJCF text comes from each rig's ``RIG.mjcf()`` (its ``model.py``, on the documented
``Params``); run this after changing a rig's ``Params`` defaults or its ``model.py``.
``--check`` writes nothing and exits 1 if a shipped file differs from what would be written.

python scripts/generate_models.py
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pendsim import rigs
from pendsim.assets import models_dir
from pendsim.files import write_text


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on a change")
    args = parser.parse_args(argv)
    stale = []
    for name, rig in rigs.RIGS.items():
        target = models_dir() / f"{name}.xml"
        text = rig.mjcf()
        current = target.read_text(encoding="utf-8") if target.is_file() else None
        if current == text:
            print(f"{target}: up to date")
        elif args.check:
            stale.append(target)
            print(f"{target}: differs from the {name} rig's MJCF for its documented Params")
        else:
            write_text(target, text)
            print(f"{target}: written")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
