"""``pendsim firmware``: the cart-pole rig's firmware built around a design's fixed-point law,
and, with ``--simulate``, run in simavr with the MuJoCo rig on its pins."""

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
from pendsim.errors import InputError

NAME = "firmware"
HELP = "build the cart-pole's firmware around a design's law; run it in simavr on the rig"
DESCRIPTION = (
    "Build the rig's firmware (firmware/cartpole/: quadrature decoding in interrupts, a 1 kHz "
    "timer, PWM + direction, safety stops, the serial log pendsim record reads) for the "
    "Arduino Mega 2560 around --design's fixed-point law (--mode balance), or as an "
    "excitation for identification (--mode excite, no law), into --out: its sources, "
    "firmware.elf, firmware.hex and firmware.json (flash, RAM). With --simulate, run it in "
    "simavr with the MuJoCo rig on its pins (balance: a hand lifts the rig to --scenario's "
    "start and lets go once armed; excite: from power-up) and also write trajectory.csv, "
    "plot.png, video.mp4, serial.log (the firmware's stream), recording.csv and bench.json."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--design", metavar="NAME", default=None, help="the law (balance)")
    parser.add_argument(
        "--mode", metavar="MODE", default="balance", help="balance (default) or excite"
    )
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/firmware-…)"
    )
    add_params(parser, "change a parameter of the rig the law is designed for (repeatable)")
    parser.add_argument(
        "--simulate", action="store_true", help="run the firmware in simavr on the MuJoCo rig"
    )
    parser.add_argument(
        "--scenario", metavar="NAME", default=None, help="with --simulate --mode balance"
    )
    parser.add_argument(
        "--duration", metavar="S", type=float, default=None, help="simulated seconds"
    )
    parser.add_argument(
        "--plant-param",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help="the simulated rig's parameter, if not the design's (repeatable)",
    )
    parser.add_argument(
        "--plant-params-file", metavar="FILE", default=None, help="the simulated rig's set"
    )
    parser.add_argument(
        "--pty", action="store_true", help="the firmware's UART on a pseudo-terminal"
    )
    add_run_output(parser)


def run(args: argparse.Namespace) -> None:
    import json

    from pendsim import firmware, output
    from pendsim.files import output_directory, write_bytes, write_text
    from pendsim.recordings import write_recording

    rig = rig_from(args)
    firmware.check_rig(rig)
    firmware.check_mode(args.mode, args.design)
    params = params_from(rig, args)
    plant = params  # the simulated rig: the design's, unless told otherwise
    if args.plant_param or args.plant_params_file:
        given = argparse.Namespace(param=args.plant_param, params_file=args.plant_params_file)
        plant = params_from(rig, given)
    positive(args.duration, "--duration")
    scenario = None
    if args.simulate:
        size = run_output_from(args, rig, plant)
        if args.mode == "balance":
            if args.scenario is None:
                raise InputError("--simulate --mode balance needs --scenario (its start, kicks)")
            scenario = rig.scenario(args.scenario)
        elif args.scenario is not None:
            raise InputError("--scenario is not used with --mode excite (it starts at power-up)")
    elif args.scenario is not None or args.pty:
        raise InputError("--scenario and --pty need --simulate")
    name = args.design if args.mode == "balance" else "excite"
    out = args.out or f"out/{rig.name}/firmware-{name}"
    with output_directory(out, name="--out") as directory:
        built = firmware.build(
            rig, design=args.design, mode=args.mode, params=params, directory=directory
        )
        summary = built.summary()
        print(
            f"{rig.name} firmware ({args.mode}{'' if args.design is None else ', ' + args.design})"
            f" for the {summary['target']}: flash {summary['flash_bytes']} B "
            f"({100 * summary['flash_share']:.1f} %), RAM {summary['ram_bytes']} B "
            f"({100 * summary['ram_share']:.1f} %) → {directory}"
        )
        print(f"  upload: avrdude -p m2560 -c wiring -P PORT -b 115200 -D -U flash:w:{built.hex}")
        if not args.simulate:
            return
        if scenario is not None:
            duration = scenario.duration if args.duration is None else args.duration
            start, kicks = rig.from_report(scenario.start), scenario.disturbances
        else:
            duration = args.duration or firmware.excitation_duration(rig)
            start, kicks = None, ()

        def announce(port: str | None) -> None:
            if port is not None:
                print(f"  the firmware's UART is on {port} (pendsim record --port {port})")

        bench = firmware.run_bench(
            rig,
            built,
            duration=duration,
            start=start,
            disturbances=kicks,
            plant_params=plant,
            pty=args.pty,
            on_port=announce,
        )
        title = f"{rig.name} / firmware {name}" + (f" / {scenario.name}" if scenario else "")
        written = output.write_trajectory(
            bench.trajectory(rig, plant),
            directory,
            rig=rig,
            params=plant,
            title=title,
            video=not args.no_video,
            plot=not args.no_plot,
            fps=args.fps,
            size=size,
            camera=args.camera,
        )
        written["log"] = write_bytes(directory / "serial.log", bench.stream)
        if not args.pty:
            from pendsim import serial_log

            recording = serial_log.parse(rig, bench.lines(), params=plant, name="the stream")
            written["recording"] = write_recording(
                recording, directory / "recording.csv", comment="the firmware's log in simavr"
            )
        figures = bench.figures()
        written["bench"] = write_text(
            directory / "bench.json", json.dumps(figures, indent=2) + "\n"
        )
    for path in written.values():
        print(f"  wrote {path}")
    print(f"  {bench.summary_line()}")
