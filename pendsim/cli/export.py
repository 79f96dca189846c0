"""``pendsim export``: a design's discrete law as C99 (float32) or JSON."""

from __future__ import annotations

import argparse

from pendsim.cli.common import add_params, add_rig, params_from, rig_from
from pendsim.errors import InputError

NAME = "export"
HELP = "a design's discrete law as C99 (float32) or JSON, for the rig's own computer"
DESCRIPTION = (
    "Write the design's law: --lang c gives pendsim_<rig>_<design>.h and .c (the matrices as "
    "const float arrays, a state struct, init() and step(state, y, r) returning the saturated "
    "input; float32, no dependencies); --lang json the same law as plain data. Observer "
    "feedback and PID laws export; a swing-up's plan tracker and the energy pump do not "
    "(export the balance design)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--design", metavar="NAME", required=True, help="a runnable design")
    parser.add_argument("--lang", metavar="LANG", default="c", help="c (default) or json")
    add_params(parser)
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/export-DESIGN)"
    )
    parser.add_argument(
        "--time", action="store_true", help="also compile the C and time one step (needs cc)"
    )


def run(args: argparse.Namespace) -> None:
    from pendsim import export
    from pendsim.files import output_directory

    rig = rig_from(args)
    params = params_from(rig, args)
    if args.lang not in export.LANGUAGES:
        raise InputError(f"--lang must be one of: {', '.join(export.LANGUAGES)}; got {args.lang!r}")
    export.check_exportable(rig, args.design, params)  # before any file is made
    if args.time:
        export.compiler()  # no compiler: refused before any file is made
    out = args.out or f"out/{rig.name}/export-{args.design}"
    with output_directory(out, name="--out") as directory:
        written = export.export(rig, args.design, args.lang, directory, params=params)
    for path in written:
        print(f"wrote {path}")
    if args.time:
        nanoseconds = export.time_step(rig, args.design)
        print(f"C step: {nanoseconds:.1f} ns per call on this machine (cc -O2, float32)")
