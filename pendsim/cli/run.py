"""``pendsim run``: one documented experiment in closed loop, its trajectory, plot and video."""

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

NAME = "run"
HELP = "run a documented experiment and write its trajectory"
DESCRIPTION = (
    "Run a named scenario in closed loop on the MuJoCo rig; write DIR/trajectory.csv and "
    "print a summary. --list shows the scenarios."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser, optional=True)
    parser.add_argument("--scenario", metavar="NAME", help="scenario name (see --list)")
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (default out/RIG/SCENARIO)"
    )
    parser.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="simulated seconds (default: the scenario's)",
    )
    parser.add_argument("--seed", metavar="N", type=int, default=0, help="noise seed (default 0)")
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")
    add_params(parser, "change a parameter of the rig, for design and plant (repeatable)")
    add_run_output(parser)


def run(args: argparse.Namespace) -> None:
    from pendsim import output, scenarios
    from pendsim.files import output_directory

    if args.list:
        for name, known in scenarios.all_scenarios().items():
            for scenario_name, scenario in known.items():
                print(f"{name:<22}{scenario_name:<22}{scenario.summary}")
        return
    if args.rig is None or args.scenario is None:
        raise InputError("run needs RIG and --scenario NAME (or --list)")
    rig = rig_from(args)
    scenario = rig.scenario(args.scenario)  # bad names fail before any work
    positive(args.duration, "--duration")
    params = params_from(rig, args)
    size = run_output_from(args, rig, params)
    out = args.out or f"out/{rig.name}/{scenario.name}"
    with output_directory(out, name="--out") as directory:  # refused before simulating
        result = scenarios.run_scenario(
            rig,
            scenario.name,
            duration=args.duration,
            seed=args.seed,
            design_params=params,
            plant_params=params,
        )
        written = output.write_run(
            result,
            directory,
            video=not args.no_video,
            plot=not args.no_plot,
            fps=args.fps,
            size=size,
            camera=args.camera,
        )
    print_run(result, written.values())


def print_run(result, written) -> None:
    """A scenario result's summary and the files written."""
    rig, scenario, trajectory = result.rig, result.scenario, result.trajectory
    settling = "—" if result.settling_time is None else f"{result.settling_time:.3f} s"
    print(f"{rig.name} / {scenario.name}: {scenario.summary}")
    print(f"  simulated     {trajectory['time'][-1]:.3f} s, {len(trajectory['time'])} samples")
    print(f"  settling time {settling} (joints within {scenario.band:g} of target)")
    unit = rig.input_unit
    print(f"  peak input    {result.peak_input:.4g} {unit}")
    at_limit = result.saturated_samples * rig.control_period
    print(f"  at the limit  {result.saturated_samples} samples ({at_limit:.3g} s)")
    print(f"  final error   {result.final_error:.4g} (largest position deviation)")
    for path in written:
        print(f"  wrote         {path}")
