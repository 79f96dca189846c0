"""``pendsim demo``: every rig's headline scenario, with video, plot and trajectory."""

from __future__ import annotations

import argparse

from pendsim import rigs
from pendsim.cli.common import positive

NAME = "demo"
HELP = "every rig's headline scenario with video, plot and CSV"
DESCRIPTION = (
    "Every rig's headline scenario ("
    + ", ".join(f"{name} {rig.demo}" for name, rig in rigs.RIGS.items())
    + "): writes DIR/<rig>/<scenario>/ and prints what it ran."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", default="out", help="output directory (out/)")
    parser.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="simulated seconds per scenario (default: each scenario's)",
    )
    parser.add_argument("--no-video", action="store_true", help="skip the videos")


def run(args: argparse.Namespace) -> None:
    from pendsim import output, scenarios
    from pendsim.files import output_directory

    positive(args.duration, "--duration")
    rows = []
    with output_directory(args.out, name="--out") as root:
        for name, rig in rigs.RIGS.items():
            with output_directory(root / name / rig.demo, name="--out") as directory:
                result = scenarios.run_scenario(rig, rig.demo, duration=args.duration)
                output.write_run(result, directory, video=not args.no_video)
            settling = "—" if result.settling_time is None else f"{result.settling_time:.2f} s"
            rows.append((name, rig.demo, settling, directory))
    print(f"{'rig':<22}{'scenario':<10}{'settled':>9}  output")
    for name, scenario, settling, directory in rows:
        print(f"{name:<22}{scenario:<10}{settling:>9}  {directory}/")
    print(
        "each directory holds trajectory.csv, plot.png"
        + ("" if args.no_video else " and video.mp4")
    )
