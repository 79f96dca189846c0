"""``pendsim record``: the rig's firmware log read from its serial port into a recording."""

from __future__ import annotations

import argparse

from pendsim.cli.common import add_params, add_rig, params_from, positive, rig_from
from pendsim.errors import InputError

NAME = "record"
HELP = "read the rig's firmware log from its serial port into a recording (CSV)"
DESCRIPTION = (
    "Read the firmware's log (one line per sample: sequence, clock, encoder counts, input, "
    "checksum; docs/identification.md) from a serial port for --duration seconds, check every "
    "sample's sequence and period, and write FILE.csv as pendsim identify reads it. A "
    "dropped, garbled or mistimed sample is reported by line and sample and nothing is "
    "written: no sample is filled in."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--port", metavar="PORT", required=True, help="the serial port")
    parser.add_argument("--out", metavar="FILE.csv", required=True, help="the recording to write")
    parser.add_argument(
        "--duration", metavar="S", type=float, default=10.0, help="seconds to record (10)"
    )
    parser.add_argument(
        "--baud", metavar="N", type=int, default=None, help="baud rate (the firmware's: 1000000)"
    )
    add_params(parser, "the rig's parameters (its encoders' resolutions, its input limit)")


def run(args: argparse.Namespace) -> None:
    from pathlib import Path

    from pendsim import serial_log
    from pendsim.files import prepare_directory
    from pendsim.recordings import write_recording

    rig = rig_from(args)
    params = params_from(rig, args)
    positive(args.duration, "--duration")
    baud = serial_log.BAUD if args.baud is None else args.baud
    if baud <= 0:
        raise InputError(f"--baud must be a positive integer; got {baud}")
    out = Path(args.out)
    prepare_directory(out.parent if str(out.parent) else ".", name="--out")
    samples = round(args.duration / rig.control_period)
    lines = serial_log.read_port(args.port, samples, baud=baud, period=rig.control_period)
    for number, text in serial_log.read_log(
        lines, len(rig.sensors), period=rig.control_period
    ).messages:
        print(f"  the firmware, line {number}: {text}")
    recording = serial_log.parse(rig, lines, params=params, name="--port")
    written = write_recording(
        recording, out, comment=f"recorded by pendsim record from {args.port} at {baud} baud"
    )
    print(f"{rig.name}: {len(recording.time)} samples from {args.port} → {written}")
