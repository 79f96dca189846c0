"""``pendsim export``: a design's discrete law as C99 (float32 or fixed point) or JSON; built
for an AVR and measured in simavr with ``--target``."""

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
    "(export the balance design). --form fixed writes the law in integers (int16 × int16 → "
    "int32, saturating) for a processor without floating point. --target atmega2560|atmega328p "
    "also builds it for that AVR (avr-gcc -Os), runs it in simavr on a recorded closed loop's "
    "readings and writes export.json: cycles per step (mean, worst), time at 16 MHz, the share "
    "of the period, flash and RAM; --require-fit exits with status 2 if the worst step takes "
    "more than half the period."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--design", metavar="NAME", required=True, help="a runnable design")
    parser.add_argument("--lang", metavar="LANG", default="c", help="c (default) or json")
    parser.add_argument(
        "--form", metavar="FORM", default="float32", help="float32 (default) or fixed (C only)"
    )
    parser.add_argument(
        "--target",
        metavar="CHIP",
        default="host",
        help="host (default: write the files), atmega2560 or atmega328p (also build and "
        "measure in simavr)",
    )
    parser.add_argument(
        "--require-fit",
        action="store_true",
        help="with a --target chip: exit status 2 if the worst step exceeds half the period",
    )
    add_params(parser)
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/export-DESIGN)"
    )
    parser.add_argument(
        "--time", action="store_true", help="also compile the C and time one step (needs cc)"
    )


def run(args: argparse.Namespace) -> int:
    import json

    from pendsim import avr, export, onboard
    from pendsim.files import output_directory, write_text

    rig = rig_from(args)
    params = params_from(rig, args)
    if args.lang not in export.LANGUAGES:
        raise InputError(f"--lang must be one of: {', '.join(export.LANGUAGES)}; got {args.lang!r}")
    if args.target not in onboard.TARGETS:
        raise InputError(
            f"--target must be one of: {', '.join(onboard.TARGETS)}; got {args.target!r}"
        )
    on_chip = args.target != onboard.HOST
    if on_chip and args.lang != "c":
        raise InputError(f"--target {args.target} builds C; got --lang {args.lang!r}")
    if args.require_fit and not on_chip:
        raise InputError("--require-fit needs a --target chip (atmega2560 or atmega328p)")
    export.check_exportable(rig, args.design, params, form=args.form, argument="--form")
    if args.form == "fixed" and args.lang != "c":
        raise InputError(f"--form fixed is written as C only; got --lang {args.lang!r}")
    if args.time and args.form != "float32":
        raise InputError("--time times the float32 C on this machine; --target counts cycles")
    if args.time:
        export.compiler()  # no compiler: refused before any file is made
    if on_chip:
        avr.require_toolchain()  # no toolchain: refused before any file is made
    out = args.out or f"out/{rig.name}/export-{args.design}"
    with output_directory(out, name="--out") as directory:
        written = export.export(
            rig, args.design, args.lang, directory, form=args.form, params=params
        )
        measured = None
        if on_chip:
            measured = onboard.measure(rig, args.design, args.target, form=args.form, params=params)
            text = json.dumps(measured.as_dict(), indent=1) + "\n"
            written.append(write_text(directory / "export.json", text))
    for path in written:
        print(f"wrote {path}")
    if args.time:
        nanoseconds = export.time_step(rig, args.design)
        print(f"C step: {nanoseconds:.1f} ns per call on this machine (cc -O2, float32)")
    if measured is None:
        return 0
    print(measured.line())
    return 2 if args.require_fit and not measured.fits else 0
