"""``pendsim run``: one documented experiment in closed loop, its trajectory, plot and video."""

from __future__ import annotations

import argparse

from pendsim import render, systems
from pendsim.cli.common import add_params, add_system, params_from, positive
from pendsim.errors import InputError

NAME = "run"
HELP = "run a documented experiment and write its trajectory"
DESCRIPTION = (
    "Run a named scenario in closed loop on the MuJoCo rig; write DIR/trajectory.csv and "
    "print a summary. --list shows the scenarios."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_system(parser, optional=True)
    parser.add_argument("--scenario", metavar="NAME", help="scenario name (see --list)")
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (default out/SYSTEM/SCENARIO)"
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
    parser.add_argument("--no-video", action="store_true", help="do not write video.mp4")
    parser.add_argument("--no-plot", action="store_true", help="do not write plot.png")
    parser.add_argument(
        "--fps",
        type=int,
        default=render.DEFAULT_FPS,
        help=f"video frame rate (default {render.DEFAULT_FPS})",
    )
    parser.add_argument(
        "--size",
        default="{}x{}".format(*render.DEFAULT_SIZE),
        metavar="WxH",
        help="video size in pixels (default 640x480)",
    )
    parser.add_argument(
        "--camera",
        default=render.DEFAULT_CAMERA,
        metavar="NAME",
        help="camera: track (default) or fixed",
    )


def run(args: argparse.Namespace) -> None:
    from pendsim import output, scenarios
    from pendsim.files import output_directory

    if args.list:
        for system, known in scenarios.all_scenarios().items():
            for name, scenario in known.items():
                print(f"{system:<22}{name:<22}{scenario.summary}")
        return
    if args.system is None or args.scenario is None:
        raise InputError("run needs SYSTEM and --scenario NAME (or --list)")
    scenario = scenarios.get(args.system, args.scenario)  # bad names fail before any work
    positive(args.duration, "--duration")
    size = render.parse_size(args.size, name="--size")
    module = systems.get(scenario.system)
    params = params_from(module, args)
    render.check_camera(module.build_model(params), args.camera, name="--camera")
    if args.fps <= 0:
        raise InputError(f"--fps must be a positive integer; got {args.fps}")
    out = args.out or f"out/{scenario.system}/{scenario.name}"
    with output_directory(out, name="--out") as directory:  # refused before simulating
        result = scenarios.run_scenario(
            scenario.system,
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
    trajectory = result.trajectory
    settling = "—" if result.settling_time is None else f"{result.settling_time:.3f} s"
    print(f"{scenario.system} / {scenario.name}: {scenario.summary}")
    print(f"  simulated     {trajectory['time'][-1]:.3f} s, {len(trajectory['time'])} samples")
    print(f"  settling time {settling} (joints within {scenario.band:g} of target)")
    unit = module.RIG.input_unit
    print(f"  peak input    {result.peak_input:.4g} {unit}")
    at_limit = result.saturated_samples * module.RIG.control_period
    print(f"  at the limit  {result.saturated_samples} samples ({at_limit:.3g} s)")
    print(f"  final error   {result.final_error:.4g} (largest position deviation)")
    for path in written.values():
        print(f"  wrote         {path}")
