"""``pendsim sweep``: a Monte Carlo study of a design, here or on a Dask scheduler."""

from __future__ import annotations

import argparse

from pendsim.cli.common import add_params, add_rig, params_from, rig_from

NAME = "sweep"
HELP = "a Monte Carlo study of a design: roa, robustness, trials, perturbed, realaigym, global"
DESCRIPTION = (
    "Run many closed loops of one design, batched (here, or on a Dask scheduler): roa maps "
    "success over a grid of initial deviations beside the design's linear estimate; "
    "robustness perturbs the plant one factor at a time, 21 values each, and scores the mean "
    "success; trials gives success with a 95 % interval against the size of random initial "
    "perturbations; perturbed draws every model factor at once within ±10 %, with noisy "
    "encoders and the input a sample late; realaigym scores the design by the RealAIGym "
    "leaderboard's six robustness criteria (722 runs of 10 s) and its performance score; "
    "global is the ICRA 2025 global-policy test (60 s, 15 random resets, the share of time "
    "with the tip up). Writes DIR/runs.csv, summary.json, study.png."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rig(parser)
    parser.add_argument("--design", metavar="NAME", required=True, help="a runnable design")
    parser.add_argument(
        "--study",
        metavar="STUDY",
        required=True,
        help="roa, robustness, trials, perturbed, realaigym or global",
    )
    parser.add_argument(
        "--n",
        type=int,
        default=None,
        metavar="N",
        help="roa: map points (441); robustness: repeats per value (1); trials: runs per "
        "size (100); perturbed: runs (100); global: runs (10); realaigym: fixed, none",
    )
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="output directory (out/RIG/sweep-DESIGN-STUDY)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", default=None, help="a Dask scheduler (tcp://host:port)"
    )
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="seconds per run")
    parser.add_argument(
        "--band",
        type=float,
        default=None,
        metavar="RAD",
        help="success: every pendulum joint within this of the target over the last second",
    )
    parser.add_argument(
        "--chunk", type=int, default=64, metavar="RUNS", help="runs per chunk of work (64)"
    )
    parser.add_argument(
        "--ceiling",
        action="store_true",
        help="perturbed: also plan each plant on its own model and track it (the swing-ups "
        "that exist at all), printed beside the success; writes DIR/ceiling.json",
    )
    add_params(parser, "study a changed rig: the design is computed for it (repeatable)")


def run(args: argparse.Namespace) -> None:
    import json

    from pendsim import studies
    from pendsim.errors import InputError
    from pendsim.files import output_directory, write_text

    rig = rig_from(args)
    changed = args.param or args.params_file
    plan = studies.plan_study(  # every bad name or number fails here, before any work
        rig,
        args.design,
        args.study,
        n=args.n,
        seed=args.seed,
        duration=args.duration,
        settle_band=args.band,
        params=params_from(rig, args) if changed else None,
    )
    plan.chunks(args.chunk)  # a bad --chunk fails here too
    if args.ceiling and plan.study != "perturbed":
        raise InputError(f"--ceiling applies to --study perturbed; got {plan.study!r}")
    out = args.out or f"out/{rig.name}/sweep-{args.design}-{args.study}"
    # an unreachable scheduler fails before anything is written
    client = studies.connect(args.scheduler) if args.scheduler else None
    try:
        with output_directory(out, name="--out") as directory:
            result = studies.run_study(plan, client=client, chunk_size=args.chunk)
            written = studies.write_study(result, directory)
            if args.ceiling:
                from pendsim.studies.ceiling import ceiling

                top = ceiling(plan)
                written["ceiling"] = write_text(
                    directory / "ceiling.json", json.dumps(top, indent=2) + "\n"
                )
    finally:
        if client is not None:
            client.close()
    summary = written["summary"]
    print(f"{plan.rig} / {plan.design}: {plan.study}, {len(plan.runs)} runs on {result.where}")
    print(f"  success       {summary['success_fraction']:.1%} ({summary['criterion']['text']})")
    print(f"  runs          {summary['runs_per_second']:.1f} per second ({result.seconds:.1f} s)")
    if result.recomputed:
        print(f"  recomputed    {result.recomputed} chunk(s) whose worker was lost")
    if plan.study == "robustness":
        print(f"  score         {summary['score']:.3f} (mean success over every factor's values)")
    if plan.study == "realaigym":
        for name, score in summary["categories"].items():
            print(f"  {name:<16}{score:.3f}")
        print(f"  robustness    {summary['score']:.3f} (the plain mean of the six)")
        perf = summary["performance"]
        up = perf["costs"]["swingup_time"]
        print(
            f"  performance   {perf['score']:.3f} (swing-up "
            + ("never" if up != up else f"{up:.2f} s")
            + ", "
            + ", ".join(f"{k} {v:.3g}" for k, v in perf["costs"].items() if k != "swingup_time")
            + ")"
        )
    if plan.study == "global":
        low, high = summary["uptime_range"]
        print(
            f"  uptime        {summary['uptime']:.3f} of {plan.duration:g} s with the tip "
            f"above {plan.height:.3g} m (runs {low:.3f}–{high:.3f})"
        )
    if plan.study == "perturbed":
        low, high = summary["ci95"]
        print(f"  95 % interval {low:.1%}–{high:.1%}; {summary['perturbation']}")
        if args.ceiling:
            c_low, c_high = top["ci95"]
            print(
                f"  ceiling       {top['fraction']:.1%} (95 % {c_low:.1%}–{c_high:.1%}; "
                f"{top['planned']} of {top['runs']} plants planned on their own model, the "
                f"median in {top['plan_seconds'] or 0:.1f} s, and tracked)"
            )
    if plan.study == "trials":
        for point in summary["curve"]:
            low, high = point["ci95"]
            print(
                f"  size {point['size']:<8.4g}{point['success_fraction']:>6.1%} "
                f"(95 % {low:.1%}–{high:.1%}, {point['trials']} trials)"
            )
        crossing = summary["size_at_70_percent"]
        print("  70 % at size  " + ("never crossed" if crossing is None else f"{crossing:.4g}"))
    for kind in ("csv", "json", "png", *(("ceiling",) if args.ceiling else ())):
        print(f"  wrote         {written[kind]}")
