"""``pendsim validate``: the thesis's free-response check, against a recording if given."""

from __future__ import annotations

import argparse

from pendsim import systems
from pendsim.cli.common import add_params, add_system, params_from, positive
from pendsim.errors import InputError

NAME = "validate"
HELP = "the thesis's free-response check, against a recording if given"
DESCRIPTION = (
    "Release the UNAM pendulum at θ1 = 30°, θ2 = 0; plot θ1 and θ2 and print the period of "
    "each oscillation crest to crest for the first 3 s; --measured overlays a recording "
    "(CSV: time and theta1, theta2 or shoulder, elbow)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_system(parser, help_text="unam_double_pendulum")
    parser.add_argument("--measured", metavar="FILE.csv", default=None, help="a recording")
    add_params(parser)
    parser.add_argument("--out", metavar="DIR", default="out/validate", help="where the plot goes")
    parser.add_argument(
        "--duration", metavar="S", type=float, default=15.0, help="simulated seconds (default 15)"
    )


def run(args: argparse.Namespace) -> None:
    from pendsim import plots, validation
    from pendsim.files import output_directory

    if args.system != "unam_double_pendulum":
        raise InputError(f"validate supports unam_double_pendulum only; got {args.system!r}")
    positive(args.duration, "--duration")
    module = systems.get(args.system)
    params = params_from(module, args)
    # with a fitted set, the documented one (with any --param) runs beside it
    nominal = params_from(module, args, from_file=False)
    measured = validation.read_measured(args.measured, name="--measured") if args.measured else None
    with output_directory(args.out, name="--out") as directory:
        t, angles = validation.simulated_free_response(nominal, duration=args.duration)
        runs = [("MuJoCo", t, angles)]
        fitted = None
        if args.params_file:
            fitted = validation.simulated_free_response(params, duration=args.duration)
            runs = [("nominal", t, angles), ("fitted", *fitted)]
        plot = plots.plot_free_response(
            t,
            angles,
            directory / "free_response.png",
            measured=measured,
            fitted=fitted,
            title="unam_double_pendulum: free response from θ1 = 30°",
        )
    runs += [("measured", *measured)] if measured else []
    window = validation.PERIOD_WINDOW
    print(f"free response released at θ1 = 30°, θ2 = 0; periods crest to crest, first {window:g} s")
    if args.params_file:
        print(f"  fitted: the parameter set in {args.params_file}")
    for label, times, series in runs:
        for name in ("theta1", "theta2"):
            found = validation.crests(times, series[name])
            periods = ", ".join(f"{p:.3f}" for p in found.periods) or "—"
            crest_times = ", ".join(f"{c:.3f}" for c in found.times) or "—"
            print(f"  {label:<9}{name:<8}crests at [{crest_times}] s; periods [{periods}] s")
    print(f"  wrote {plot}")
