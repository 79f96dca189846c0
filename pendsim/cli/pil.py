"""``pendsim pil``: a scenario with the design's exported law on a simulated AVR (simavr) and
the plant in MuJoCo: processor in the loop."""

from __future__ import annotations

import argparse

from pendsim.cli.common import (
    add_params,
    add_rig,
    add_run_output,
    params_from,
    positive,
    rig_from,
    run_output_from,
)

NAME = "pil"
HELP = "processor in the loop: the exported law on a simulated AVR, the rig in MuJoCo"
DESCRIPTION = (
    "Run a scenario with the design's exported law (--form fixed or float32) on the AVR of "
    "--target in simavr: each sample the readings go to the firmware over its UART at 1 Mbaud "
    "and the plant gets the input when the AVR has computed and sent it (a step past the "
    "period is a missed deadline). Writes what pendsim run writes (trajectory.csv, plot.png, "
    "video.mp4) and samples.csv: each sample's cycles, input latency and deadline."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--design", metavar="NAME", required=True, help="an exportable design")
    parser.add_argument("--scenario", metavar="NAME", required=True, help="the scenario run")
    parser.add_argument(
        "--target", metavar="CHIP", default="atmega2560", help="atmega2560 (default), atmega328p"
    )
    parser.add_argument(
        "--form", metavar="FORM", default="fixed", help="fixed (default) or float32"
    )
    parser.add_argument(
        "--duration", metavar="S", type=float, default=None, help="simulated seconds"
    )
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/pil-SCENARIO)"
    )
    add_params(parser, "change a parameter of the rig, for design and plant (repeatable)")
    add_run_output(parser)


def run(args: argparse.Namespace) -> None:
    import numpy as np

    from pendsim import avr, export, onboard, output, pil
    from pendsim.cli.run import print_run
    from pendsim.files import output_directory

    rig = rig_from(args)
    rig.scenario(args.scenario)  # bad names fail before any work
    positive(args.duration, "--duration")
    params = params_from(rig, args)
    size = run_output_from(args, rig, params)
    chip = avr.target(args.target, argument="--target")
    export.check_exportable(rig, args.design, params, form=args.form, argument="--form")
    avr.require_toolchain()
    out = args.out or f"out/{rig.name}/pil-{args.scenario}"
    with output_directory(out, name="--out") as directory:
        firmware, _ = onboard.firmware(rig, args.design, args.form, chip)
        result = pil.run_pil(
            rig,
            args.design,
            args.scenario,
            args.target,
            form=args.form,
            duration=args.duration,
            params=params,
            firmware=firmware,
        )
        written = output.write_run(
            result.run,
            directory,
            video=not args.no_video,
            plot=not args.no_plot,
            fps=args.fps,
            size=size,
            camera=args.camera,
        )
        written["samples"] = pil.write_samples(result, directory)
    print_run(result.run, written.values())
    latency = result.latencies()
    worst = max(s.cycles for s in result.samples)
    timing = (
        f"input latency {1e3 * np.median(latency):.3f} ms median, {1e3 * np.max(latency):.3f} "
        f"ms worst of the {1e3 * rig.control_period:g} ms period"
        if latency.size
        else "no reply came in"
    )
    print(
        f"  on the {args.target} ({args.form}): {worst} cycles worst; {timing}; "
        f"{result.missed} missed deadlines"
    )
