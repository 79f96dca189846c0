"""``pendsim validate``: a rig's free response (as it declares it), against a recording if
given."""

from __future__ import annotations

import argparse

from pendsim import rigs
from pendsim.cli.common import add_params, add_rig, params_from, positive, rig_from

NAME = "validate"
HELP = "a rig's free response, periods crest to crest, against a recording if given"
DESCRIPTION = (
    "Release the rig at rest as it declares ("
    + "; ".join(
        f"{name}: {rig.free_response.summary}"
        for name, rig in rigs.RIGS.items()
        if rig.free_response is not None
    )
    + "), plot its angles and print each oscillation's period crest to crest for the first "
    "3 s; --measured overlays a recording (CSV: time and the rig's absolute angles, or its "
    "pendulum encoders)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--measured", metavar="FILE.csv", default=None, help="a recording")
    add_params(parser)
    parser.add_argument("--out", metavar="DIR", default="out/validate", help="where the plot goes")
    parser.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="simulated seconds (default: the rig's free response's)",
    )


def run(args: argparse.Namespace) -> None:
    from pendsim import plots, validation
    from pendsim.files import output_directory

    rig = rig_from(args)
    spec = validation.free_response(rig)  # a rig with none is refused, naming those with one
    positive(args.duration, "--duration")
    params = params_from(rig, args)
    # with a fitted set, the documented one (with any --param) runs beside it
    nominal = params_from(rig, args, from_file=False)
    measured = (
        validation.read_measured(rig, args.measured, name="--measured") if args.measured else None
    )
    with output_directory(args.out, name="--out") as directory:
        t, angles = validation.simulated_free_response(rig, nominal, duration=args.duration)
        runs = [("MuJoCo", t, angles)]
        fitted = None
        if args.params_file:
            fitted = validation.simulated_free_response(rig, params, duration=args.duration)
            runs = [("nominal", t, angles), ("fitted", *fitted)]
        plot = plots.plot_free_response(
            t,
            angles,
            directory / "free_response.png",
            measured=measured,
            fitted=fitted,
            title=f"{rig.name}: free response, {spec.summary}",
        )
    runs += [("measured", *measured)] if measured else []
    window = validation.PERIOD_WINDOW
    print(f"{rig.name}: {spec.summary}; periods crest to crest, first {window:g} s")
    if args.params_file:
        print(f"  fitted: the parameter set in {args.params_file}")
    for label, times, series in runs:
        for name in spec.angles:
            found = validation.crests(times, series[name])
            periods = ", ".join(f"{p:.3f}" for p in found.periods) or "—"
            crest_times = ", ".join(f"{c:.3f}" for c in found.times) or "—"
            print(f"  {label:<9}{name:<8}crests at [{crest_times}] s; periods [{periods}] s")
    print(f"  wrote {plot}")
