"""``pendsim plan``: a minimum-effort trajectory from one equilibrium to another, checked on
MuJoCo."""

from __future__ import annotations

import argparse
import json

from pendsim.cli.common import add_params, add_rig, params_from, rig_from

NAME = "plan"
HELP = "a minimum-effort trajectory from one equilibrium to another"
DESCRIPTION = (
    "Solve for the input (held over each collocation interval) that takes the rig from one "
    "named equilibrium to another with the least ∫u² dt, within its input limit and, on a "
    "cart rig, its rail less a margin: direct Radau collocation on the analytic twin (IPOPT). "
    "Then run it on MuJoCo with time-varying LQR and a Kalman filter on the encoders. For a "
    "changed rig (--param, --params-file) the solve starts from the shipped plan of the "
    "same transition, horizon and interval (--cold: from a straight line, as the shipped "
    "plans were solved). Writes DIR/START-GOAL.csv (START-GOAL-L.csv with --label), plan.png "
    "and stats.json."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--from", dest="start", metavar="EQ", required=True, help="an equilibrium")
    parser.add_argument("--to", dest="goal", metavar="EQ", required=True, help="an equilibrium")
    parser.add_argument("--horizon", type=float, default=None, metavar="S", help="seconds")
    parser.add_argument(
        "--interval", type=float, default=None, metavar="S", help="input held this long"
    )
    parser.add_argument(
        "--x-max", type=float, default=None, metavar="M", help="cart rigs: largest |x|"
    )
    parser.add_argument(
        "--label",
        default="",
        metavar="L",
        help="the transition's shipped plan labelled L (its horizon and interval the "
        "defaults; written as START-GOAL-L.csv)",
    )
    add_params(parser)
    parser.add_argument(
        "--cold",
        action="store_true",
        help="solve from a straight line even for a changed rig (no warm start)",
    )
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/RIG/plan-START-GOAL)"
    )


def run(args: argparse.Namespace) -> None:
    from pendsim import planning, plots, tracking
    from pendsim.files import output_directory, write_text

    rig = rig_from(args)
    params = params_from(rig, args)
    spec = planning.plan_spec(  # bad names and numbers fail here, before any work
        rig,
        args.start,
        args.goal,
        horizon=args.horizon,
        interval=args.interval,
        x_max=args.x_max,
        label=args.label,
    )
    out = args.out or f"out/{rig.name}/plan-{spec.name}"
    warm = None
    changed = bool(args.param or args.params_file)
    if changed and not args.cold:  # the shipped plan of this very problem, if there is one
        shipped = rig.plan_spec(spec.start, spec.goal, spec.label)
        if shipped is not None and (shipped.horizon, shipped.interval, shipped.x_max) == (
            spec.horizon,
            spec.interval,
            spec.x_max,
        ):
            warm = planning.read_plan(rig, shipped.name)
    # a plan that cannot be found leaves no directory behind
    with output_directory(out, name="--out") as directory:
        solved = planning.plan(
            rig,
            spec.start,
            spec.goal,
            horizon=spec.horizon,
            interval=spec.interval,
            x_max=spec.x_max,
            params=params,
            warm=warm,
            label=spec.label,
        )
        check = tracking.check_on_mujoco(rig, solved, params=params)
        csv = planning.write_plan(solved, directory)
        figure = plots.plan_figure(
            solved,
            directory / "plan.png",
            title=f"{rig.name}: {spec.start} → {spec.goal} in {spec.horizon:g} s, "
            f"minimum ∫u² dt (analytic twin, Radau collocation)",
            units={j.name: j.unit for j in rig.joints},
            input_unit=rig.input_unit,
            input_limit=float(params.u_max),
        )
        stats = {"rig": rig.name, "spec": spec.__dict__, "solve": solved.stats}
        stats["mujoco"] = check
        summary = write_text(directory / "stats.json", json.dumps(stats, indent=2) + "\n")
    figures = solved.stats
    unit = rig.input_unit
    print(f"{rig.name}: {spec.start} → {spec.goal} in {spec.horizon:g} s")
    print(
        f"  solve         {figures['status']}, {figures['iterations']} iterations, "
        f"{figures['solve_seconds']:.1f} s ({figures['problem']}), constraint violation "
        f"{figures['constraint_violation']:.1e}"
        + (", warm-started from the shipped plan" if warm is not None else "")
    )
    print(f"  re-simulated  largest knot gap {figures['defect']:.1e} (stiff BDF, input held)")
    print(f"  peak input    {figures['peak_input']:.4g} {unit} (limit {params.u_max:g})")
    if figures["largest_cart"] is not None:
        print(f"  largest |x|   {figures['largest_cart']:.4g} m (allowed {spec.x_max})")
    verdict = (
        f"reached the goal at {check['arrived']:.3f} s and stayed"
        if check["reached"]
        else f"did not hold the goal (final error {check['final_error']:.3g} rad)"
    )
    print(f"  on MuJoCo     tracked with time-varying LQR on the encoders: {verdict}")
    for path in (csv, figure, summary):
        print(f"  wrote         {path}")
