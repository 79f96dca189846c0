"""``pendsim`` on the command line: argument parsing and printing only.

Exit status 0 on success; 2 with one line on stderr for bad input (an unknown system,
equilibrium, scenario or parameter, an unphysical value, a bad period, an unwritable
directory: anything raised as :class:`pendsim.errors.InputError`); 1 with one line when no
offscreen OpenGL can be had. Any other exception is a bug and shows its traceback.

The subcommands import what they need when they run, so ``pendsim --help`` and
``pendsim params`` answer without loading MuJoCo, python-control or dm_control.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import TYPE_CHECKING

from pendsim import render, systems
from pendsim.errors import InputError

if TYPE_CHECKING:
    import numpy as np

    from pendsim.linearization import Linearization


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``pendsim <cmd>: error: ...``."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _params(module: ModuleType, args: argparse.Namespace, *, from_file: bool = True) -> object:
    # the documented set, or --params-file's (unless from_file is False), then each --param
    changes: dict[str, str] = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            raise InputError(f"--param expects NAME=VALUE; got {item!r}")
        changes[name] = value
    base = module.Params()
    if from_file and args.params_file:
        base = module.Params.read(args.params_file, system=module.NAME, name="--params-file")
    return base.replace_from_strings(changes)


def _positive(value: float | None, flag: str) -> None:
    if value is not None and not value > 0:
        raise InputError(f"{flag} must be a positive number of seconds; got {value}")


def _linearize(args: argparse.Namespace) -> Linearization:
    from pendsim.linearization import linearize_system

    module = systems.get(args.system)
    params = _params(module, args)
    return linearize_system(module, at=args.at, params=params, dt=args.dt)


def _format_matrix(name: str, matrix: np.ndarray, rows: Sequence[str], cols: Sequence[str]) -> str:
    width = max(12, *(len(c) + 2 for c in cols))
    label = max(len(r) for r in rows) + 2
    lines = [f"{name} =", " " * label + "".join(f"{c:>{width}}" for c in cols)]
    for r, row in zip(rows, matrix, strict=True):
        lines.append(f"{r:<{label}}" + "".join(f"{v:>{width}.6g}" for v in row))
    return "\n".join(lines)


def _complex(values: np.ndarray) -> str:
    return ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" if v.imag else f"{v.real:.6g}" for v in values)


def _analysis(lin: Linearization):
    from controllers import analyze

    return analyze(
        lin.A,
        lin.B,
        lin.C,
        lin.D,
        dt=lin.dt,
        input_names=lin.input_names,
        output_names=lin.output_names,
    )


def _linearize_json(lin: Linearization) -> dict:
    result = _analysis(lin)
    return {
        "system": lin.system,
        "equilibrium": lin.equilibrium,
        "dt": lin.dt,
        "state_names": list(lin.state_names),
        "input_names": list(lin.input_names),
        "output_names": list(lin.output_names),
        "A": lin.A.tolist(),
        "B": lin.B.tolist(),
        "C": lin.C.tolist(),
        "D": lin.D.tolist(),
        "eigenvalues": [[float(v.real), float(v.imag)] for v in result.eigenvalues],
        "controllable": result.controllable,
        "controllability_rank": result.controllability_rank,
        "controllability_condition": result.controllability_condition,
        "observable": result.observable,
        "observability_rank": result.observability_rank,
        "observability_condition": result.observability_condition,
        "transfer": [
            {
                "input": ch.input_name,
                "output": ch.output_name,
                "poles": [[float(v.real), float(v.imag)] for v in ch.poles],
                "zeros": [[float(v.real), float(v.imag)] for v in ch.zeros],
            }
            for ch in result.channels
        ],
    }


def _cmd_linearize(args: argparse.Namespace) -> None:
    lin = _linearize(args)
    if args.json:
        print(json.dumps(_linearize_json(lin)))
        return
    result = _analysis(lin)
    domain = "continuous time" if lin.dt is None else f"discrete, dt = {lin.dt:g} s (ZOH)"
    print(
        f"{lin.system} about {lin.equilibrium}, {domain}; MuJoCo linearised by central differences"
    )
    print(_format_matrix("A", lin.A, lin.state_names, lin.state_names))
    print(_format_matrix("B", lin.B, lin.state_names, lin.input_names))
    print(_format_matrix("C", lin.C, lin.output_names, lin.state_names))
    print(_format_matrix("D", lin.D, lin.output_names, lin.input_names))
    n = result.n_states
    print(f"eigenvalues: {_complex(result.eigenvalues)}")
    print(
        f"controllable: {'yes' if result.controllable else 'no'} (rank "
        f"{result.controllability_rank} of {n}, condition {result.controllability_condition:.3g})"
    )
    print(
        f"observable:   {'yes' if result.observable else 'no'} (rank "
        f"{result.observability_rank} of {n}, condition {result.observability_condition:.3g})"
    )
    for ch in result.channels:
        print(
            f"{ch.input_name} -> {ch.output_name}: poles [{_complex(ch.poles)}], "
            f"zeros [{_complex(ch.zeros)}]"
        )


def _cmd_analyze(args: argparse.Namespace) -> None:
    import numpy as np

    from controllers import analyze
    from pendsim.linearization import linearize_system

    names = [args.system] if args.system else list(systems.SYSTEMS)
    print(
        f"{'system':<22}{'equilibrium':<12}{'unstable modes':>15}{'ctrb cond':>12}"
        f"{'obsv cond':>12}{'|ΔA|/|A| vs analytic':>24}"
    )
    for name in names:
        module = systems.get(name)
        for equilibrium in module.RIG.equilibria:
            lin = linearize_system(module, at=equilibrium)
            result = analyze(lin.A, lin.B, lin.C, lin.D)
            a_ref, _ = systems.analytic_linearization(module, lin.x0, 0.0)
            error = np.max(np.abs(lin.A - a_ref)) / np.max(np.abs(a_ref))
            ctrb = f"{result.controllability_condition:.3g}" if result.controllable else "uncontr."
            obsv = f"{result.observability_condition:.3g}" if result.observable else "unobs."
            print(
                f"{name:<22}{equilibrium:<12}{len(result.unstable_eigenvalues):>15d}"
                f"{ctrb:>12}{obsv:>12}{error:>24.2e}"
            )


def _cmd_gains(args: argparse.Namespace) -> None:
    import numpy as np

    from pendsim.designs import designs_for

    module = systems.get(args.system)
    found = designs_for(module.NAME, _params(module, args))
    if args.json:
        payload = {
            "system": module.NAME,
            "designs": {name: d.to_json() for name, d in found.items()},
        }
        print(json.dumps(payload))
        return
    print(
        f"{module.NAME}: gains for u = −K·(x − x_op) in MuJoCo's state order "
        "(a PID: u = C(z)·(r − y))"
    )
    for name, design in found.items():
        domain = (
            "continuous" if design.dt is None else f"dt = {design.dt:g} s ({design.discretization})"
        )
        print(f"\n[{name}] {design.kind}, {domain}")
        print("  states: " + ", ".join(design.state_names))
        for key in ("K", "L", "L_filter"):
            value = getattr(design, key)
            if value is not None:
                rows = np.atleast_2d(value)
                text = "; ".join(" ".join(f"{v:.6g}" for v in row) for row in rows)
                print(f"  {key} = [{text}]")
        if design.gains:
            print("  gains: " + ", ".join(f"{k} = {v:g}" for k, v in design.gains.items()))
        print(f"  closed-loop poles: {_complex(design.closed_loop_poles)}")


def _cmd_run(args: argparse.Namespace) -> None:
    from pendsim import output, scenarios
    from pendsim.files import prepare_directory

    if args.list:
        for system, known in scenarios.all_scenarios().items():
            for name, scenario in known.items():
                print(f"{system:<22}{name:<22}{scenario.summary}")
        return
    if args.system is None or args.scenario is None:
        raise InputError("run needs SYSTEM and --scenario NAME (or --list)")
    scenario = scenarios.get(args.system, args.scenario)  # bad names fail before any work
    _positive(args.duration, "--duration")
    size = render.parse_size(args.size, name="--size")
    module = systems.get(scenario.system)
    params = _params(module, args)
    render.check_camera(module.build_model(params), args.camera, name="--camera")
    if args.fps <= 0:
        raise InputError(f"--fps must be a positive integer; got {args.fps}")
    out = args.out or f"out/{scenario.system}/{scenario.name}"
    directory = prepare_directory(out, name="--out")  # refuse it before simulating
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
    run = result.trajectory
    settling = "—" if result.settling_time is None else f"{result.settling_time:.3f} s"
    print(f"{scenario.system} / {scenario.name}: {scenario.summary}")
    print(f"  simulated     {run['time'][-1]:.3f} s, {len(run['time'])} samples")
    print(f"  settling time {settling} (joints within {scenario.band:g} of target)")
    unit = module.RIG.input_unit
    print(f"  peak input    {result.peak_input:.4g} {unit}")
    at_limit = result.saturated_samples * module.RIG.control_period
    print(f"  at the limit  {result.saturated_samples} samples ({at_limit:.3g} s)")
    print(f"  final error   {result.final_error:.4g} (largest position deviation)")
    for path in written.values():
        print(f"  wrote         {path}")


def _cmd_demo(args: argparse.Namespace) -> None:
    from pendsim import output, scenarios
    from pendsim.files import prepare_directory

    _positive(args.duration, "--duration")
    root = prepare_directory(args.out, name="--out")
    rows = []
    for system, module in systems.SYSTEMS.items():
        name = module.RIG.demo
        directory = prepare_directory(root / system / name, name="--out")
        result = scenarios.run_scenario(system, name, duration=args.duration)
        output.write_run(result, directory, video=not args.no_video)
        settling = "—" if result.settling_time is None else f"{result.settling_time:.2f} s"
        rows.append((system, name, result.scenario.summary, settling, directory))
    print(f"{'system':<22}{'scenario':<10}{'settled':>9}  output")
    for system, name, _summary, settling, directory in rows:
        print(f"{system:<22}{name:<10}{settling:>9}  {directory}/")
    print(
        "each directory holds trajectory.csv, plot.png"
        + ("" if args.no_video else " and video.mp4")
    )


def _cmd_validate(args: argparse.Namespace) -> None:
    from pendsim import plots, validation
    from pendsim.files import prepare_directory

    if args.system != "unam_double_pendulum":
        raise InputError(f"validate supports unam_double_pendulum only; got {args.system!r}")
    _positive(args.duration, "--duration")
    module = systems.get(args.system)
    params = _params(module, args)
    # with a fitted set, the documented one (with any --param) runs beside it
    nominal = _params(module, args, from_file=False)
    measured = validation.read_measured(args.measured, name="--measured") if args.measured else None
    directory = prepare_directory(args.out, name="--out")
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


def _cmd_sweep(args: argparse.Namespace) -> None:
    from pendsim import studies
    from pendsim.files import prepare_directory

    module = systems.get(args.system)
    changed = args.param or args.params_file
    plan = studies.plan_study(  # every bad name or number fails here, before any work
        args.system,
        args.design,
        args.study,
        n=args.n,
        seed=args.seed,
        duration=args.duration,
        settle_band=args.band,
        params=_params(module, args) if changed else None,
    )
    plan.chunks(args.chunk)  # a bad --chunk fails here too
    out = args.out or f"out/{args.system}/sweep-{args.design}-{args.study}"
    # an unreachable scheduler fails before anything is written
    client = studies.connect(args.scheduler) if args.scheduler else None
    try:
        directory = prepare_directory(out, name="--out")
        result = studies.run_study(plan, client=client, chunk_size=args.chunk)
    finally:
        if client is not None:
            client.close()
    written = studies.write_study(result, directory)
    summary = written["summary"]
    print(f"{plan.system} / {plan.design}: {plan.study}, {len(plan.runs)} runs on {result.where}")
    print(f"  success       {summary['success_fraction']:.1%} ({summary['criterion']['text']})")
    print(f"  runs          {summary['runs_per_second']:.1f} per second ({result.seconds:.1f} s)")
    if result.recomputed:
        print(f"  recomputed    {result.recomputed} chunk(s) whose worker was lost")
    if plan.study == "robustness":
        print(f"  score         {summary['score']:.3f} (mean success over every factor's values)")
    if plan.study == "perturbed":
        low, high = summary["ci95"]
        print(f"  95 % interval {low:.1%}–{high:.1%}; {summary['perturbation']}")
    if plan.study == "trials":
        for point in summary["curve"]:
            low, high = point["ci95"]
            print(
                f"  size {point['size']:<8.4g}{point['success_fraction']:>6.1%} "
                f"(95 % {low:.1%}–{high:.1%}, {point['trials']} trials)"
            )
        crossing = summary["size_at_70_percent"]
        print("  70 % at size  " + ("never crossed" if crossing is None else f"{crossing:.4g}"))
    for kind in ("csv", "json", "png"):
        print(f"  wrote         {written[kind]}")


def _cmd_plan(args: argparse.Namespace) -> None:
    from pendsim import planning, plots, tracking
    from pendsim.files import prepare_directory, write_text

    module = systems.get(args.system)
    params = _params(module, args)
    spec = planning.plan_spec(  # bad names and numbers fail here, before any work
        module.NAME,
        args.start,
        args.goal,
        horizon=args.horizon,
        interval=args.interval,
        x_max=args.x_max,
    )
    out = args.out or f"out/{module.NAME}/plan-{spec.name}"
    directory = prepare_directory(out, name="--out")
    solved = planning.plan(
        module.NAME,
        spec.start,
        spec.goal,
        horizon=spec.horizon,
        interval=spec.interval,
        x_max=spec.x_max,
        params=params,
    )
    check = tracking.check_on_mujoco(solved, params=params)
    rig = module.RIG
    csv = planning.write_plan(solved, directory)
    figure = plots.plan_figure(
        solved,
        directory / "plan.png",
        title=f"{module.NAME}: {spec.start} → {spec.goal} in {spec.horizon:g} s, "
        f"minimum ∫u² dt (analytic twin, Radau collocation)",
        units={j.name: j.unit for j in rig.joints},
        input_unit=rig.input_unit,
        input_limit=float(params.u_max),
    )
    stats = {"system": module.NAME, "spec": spec.__dict__, "solve": solved.stats}
    stats["mujoco"] = check
    summary = write_text(directory / "stats.json", json.dumps(stats, indent=2) + "\n")
    figures = solved.stats
    unit = rig.input_unit
    print(f"{module.NAME}: {spec.start} → {spec.goal} in {spec.horizon:g} s")
    print(
        f"  solve         {figures['status']}, {figures['iterations']} iterations, "
        f"{figures['solve_seconds']:.1f} s, constraint violation "
        f"{figures['constraint_violation']:.1e}"
    )
    print(f"  re-simulated  largest knot gap {figures['defect']:.1e} (stiff Radau, input held)")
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


def _cmd_identify(args: argparse.Namespace) -> None:
    from pathlib import Path

    import numpy as np

    from pendsim import identify, plots
    from pendsim.files import prepare_directory

    module = systems.get(args.system)
    params = _params(module, args)
    names = identify.check_names(module.NAME, args.fit.split(","), params)
    recording = identify.read_recording(module.NAME, args.measured, name="--measured")
    out = args.out or f"out/{module.NAME}/identify"
    directory = prepare_directory(out, name="--out")  # every bad input has failed by now
    found = identify.fit(module.NAME, recording, names, params=params)
    rig = module.RIG
    first = recording.matrix()[0]
    start = np.array([found.start[s] for s in rig.sensors])
    nominal, fitted = identify.simulate_readings(
        module.NAME, [params, found.params], recording, offsets=[0 * first, start - first]
    )
    duration = recording.time[-1] + recording.dt
    print(
        f"{module.NAME}: {', '.join(names)} fitted to {args.measured} "
        f"({found.samples} samples, {duration:g} s; {found.evaluations} simulations)"
    )
    print(f"  {'parameter':<11}{'nominal':>12}{'estimate':>12}   {'95 % interval':<26}unit")
    for n in names:
        low, high = found.interval[n]
        interval = "—" if n in found.no_effect else f"[{low:.5g}, {high:.5g}]"
        print(
            f"  {n:<11}{found.nominal[n]:>12.4g}{found.estimate[n]:>12.4g}   {interval:<26}"
            f"{module.Params.unit(n)}"
        )
    rms = "; ".join(
        f"{s} {found.residual_rms_nominal[s]:.3g} nominal → "
        f"{found.residual_rms_fitted[s]:.3g} fitted"
        for s in rig.sensors
    )
    print(f"  residual RMS in counts: {rms} (rounding alone gives 0.289)")
    for a, b, r in found.confounded:
        print(
            f"  not identifiable from this recording: {a} and {b} (correlation {r:+.3f}); "
            f"hold one with --param and fit the other, or record a richer input"
        )
    for n in found.no_effect:
        print(
            f"  not identifiable: {n} does not move the readings of this recording "
            f"(held at {found.nominal[n]:g})"
        )
    units = {j.sensor: "m" if j.kind == "slide" else "rad" for j in rig.joints}
    plot = plots.plot_identification(
        recording.time,
        recording.readings,
        dict(zip(rig.sensors, nominal.T, strict=True)),
        dict(zip(rig.sensors, fitted.T, strict=True)),
        recording.u,
        directory / "identify.png",
        units=units,
        input_unit=rig.input_unit,
        title=f"{module.NAME}: {Path(args.measured).name}, nominal and fitted model",
    )
    note = {"fit": {"recording": str(args.measured), **found.summary()}}
    written = found.params.write(directory / "params.json", system=module.NAME, note=note)
    print(f"  wrote {plot}")
    print(f"  wrote {written} (read it back with --params-file)")


def _cmd_export(args: argparse.Namespace) -> None:
    from pendsim import export
    from pendsim.files import prepare_directory

    module = systems.get(args.system)
    params = _params(module, args)
    if args.lang not in export.LANGUAGES:
        raise InputError(f"--lang must be one of: {', '.join(export.LANGUAGES)}; got {args.lang!r}")
    export.check_exportable(module.NAME, args.design, params)  # before any file is made
    out = args.out or f"out/{module.NAME}/export-{args.design}"
    directory = prepare_directory(out, name="--out")
    written = export.export(module.NAME, args.design, args.lang, directory, params=params)
    for path in written:
        print(f"wrote {path}")
    if args.time:
        nanoseconds = export.time_step(module.NAME, args.design)
        print(f"C step: {nanoseconds:.1f} ns per call on this machine (cc -O2, float32)")


def _cmd_bench(args: argparse.Namespace) -> None:
    from pendsim import bench

    figures = bench.run(quick=args.quick)
    if args.json:
        print(json.dumps(figures))
        return
    print(bench.report(figures))


def _cmd_params(args: argparse.Namespace) -> None:
    module = systems.get(args.system)
    rows = _params(module, args).table()
    width = max(len(unit) for _, _, unit, _ in rows) + 2
    for name, value, unit, doc in rows:
        print(f"{name:<22}{value!s:>12} {unit:<{width}}{doc}")


def _add_system(
    parser: argparse.ArgumentParser, *, optional: bool = False, help_text: str | None = None
) -> None:
    choices = list(systems.SYSTEMS)
    parser.add_argument(
        "system",
        nargs="?" if optional else None,
        choices=choices,
        metavar="SYSTEM",
        help=help_text or f"one of: {', '.join(choices)}",
    )


def _add_params(
    parser: argparse.ArgumentParser, help_text: str = "change a parameter of the rig (repeatable)"
) -> None:
    parser.add_argument(
        "--param", metavar="NAME=VALUE", action="append", default=[], help=help_text
    )
    parser.add_argument(
        "--params-file",
        metavar="FILE",
        default=None,
        help="start from this parameter set (JSON, as pendsim identify writes) instead of "
        "the documented one; --param changes apply on top",
    )


def _default_first(rig) -> list[str]:
    return [rig.default_equilibrium, *(e for e in rig.equilibria if e != rig.default_equilibrium)]


def build_parser() -> argparse.ArgumentParser:
    """The ``pendsim`` argument parser (one subcommand per job)."""
    parser = _Parser(prog="pendsim", description="Real pendulum rigs in MuJoCo.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    lin = sub.add_parser(
        "linearize",
        help="linear model of a rig about an equilibrium",
        description="Linearise the MuJoCo model about a named equilibrium and "
        "print A, B, C, D with their analysis.",
    )
    _add_system(lin)
    lin.add_argument(
        "--at",
        metavar="EQUILIBRIUM",
        default=None,
        help="named equilibrium (default first): "
        + "; ".join(
            f"{name}: {', '.join(_default_first(m.RIG))}" for name, m in systems.SYSTEMS.items()
        ),
    )
    lin.add_argument(
        "--dt",
        metavar="SECONDS",
        type=float,
        default=None,
        help="sample period for a discrete (ZOH) model; a whole number of 1 ms steps",
    )
    _add_params(lin)
    lin.add_argument("--json", action="store_true", help="print one JSON object")
    lin.set_defaults(handler=_cmd_linearize)

    ana = sub.add_parser(
        "analyze",
        help="modes and structure of every rig at every equilibrium",
        description="For each rig and equilibrium: unstable modes, Kalman "
        "condition numbers, and MuJoCo's A against the analytic one.",
    )
    _add_system(ana, optional=True, help_text="only this rig (default: all)")
    ana.set_defaults(handler=_cmd_analyze)

    gai = sub.add_parser(
        "gains",
        help="every documented controller design of a rig",
        description="Compute the documented designs from the MuJoCo linearisation and print "
        "their gains and closed-loop poles.",
    )
    _add_system(gai)
    _add_params(gai)
    gai.add_argument("--json", action="store_true", help="print one JSON object")
    gai.set_defaults(handler=_cmd_gains)

    run = sub.add_parser(
        "run",
        help="run a documented experiment and write its trajectory",
        description="Run a named scenario in closed loop on the MuJoCo rig; write "
        "DIR/trajectory.csv and print a summary. --list shows the scenarios.",
    )
    _add_system(run, optional=True)
    run.add_argument("--scenario", metavar="NAME", help="scenario name (see --list)")
    run.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (default out/SYSTEM/SCENARIO)"
    )
    run.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="simulated seconds (default: the scenario's)",
    )
    run.add_argument("--seed", metavar="N", type=int, default=0, help="noise seed (default 0)")
    run.add_argument("--list", action="store_true", help="list the scenarios and exit")
    _add_params(run, "change a parameter of the rig, for design and plant (repeatable)")
    run.add_argument("--no-video", action="store_true", help="do not write video.mp4")
    run.add_argument("--no-plot", action="store_true", help="do not write plot.png")
    run.add_argument(
        "--fps",
        type=int,
        default=render.DEFAULT_FPS,
        help=f"video frame rate (default {render.DEFAULT_FPS})",
    )
    run.add_argument(
        "--size",
        default="{}x{}".format(*render.DEFAULT_SIZE),
        metavar="WxH",
        help="video size in pixels (default 640x480)",
    )
    run.add_argument(
        "--camera",
        default=render.DEFAULT_CAMERA,
        metavar="NAME",
        help="camera: track (default) or fixed",
    )
    run.set_defaults(handler=_cmd_run)

    demo = sub.add_parser(
        "demo",
        help="every rig's headline scenario with video, plot and CSV",
        description="Every rig's headline scenario ("
        + ", ".join(f"{name} {m.RIG.demo}" for name, m in systems.SYSTEMS.items())
        + "): writes DIR/<system>/<scenario>/ and prints what it ran.",
    )
    demo.add_argument("--out", metavar="DIR", default="out", help="output directory (out/)")
    demo.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="simulated seconds per scenario (default: each scenario's)",
    )
    demo.add_argument("--no-video", action="store_true", help="skip the videos")
    demo.set_defaults(handler=_cmd_demo)

    val = sub.add_parser(
        "validate",
        help="the thesis's free-response check, against a recording if given",
        description="Release the UNAM pendulum at θ1 = 30°, θ2 = 0; plot θ1 and θ2 and print "
        "the period of each oscillation crest to crest for the first 3 s; --measured overlays "
        "a recording (CSV: time and theta1, theta2 or shoulder, elbow).",
    )
    _add_system(val, help_text="unam_double_pendulum")
    val.add_argument("--measured", metavar="FILE.csv", default=None, help="a recording")
    _add_params(val)
    val.add_argument("--out", metavar="DIR", default="out/validate", help="where the plot goes")
    val.add_argument(
        "--duration", metavar="S", type=float, default=15.0, help="simulated seconds (default 15)"
    )
    val.set_defaults(handler=_cmd_validate)

    swe = sub.add_parser(
        "sweep",
        help="a Monte Carlo study of a design: roa, robustness, trials or perturbed",
        description="Run many closed loops of one design, batched (here, or on a Dask "
        "scheduler): roa maps success over a grid of initial deviations beside the design's "
        "linear estimate; robustness perturbs the plant one factor at a time, 21 values each, "
        "and scores the mean success; trials gives success with a 95 % interval against the "
        "size of random initial perturbations; perturbed draws every model factor at once "
        "within ±10 %, with noisy encoders and the input a sample late. Writes "
        "DIR/runs.csv, summary.json, study.png.",
    )
    _add_system(swe)
    swe.add_argument("--design", metavar="NAME", required=True, help="a runnable design")
    swe.add_argument(
        "--study", metavar="STUDY", required=True, help="roa, robustness, trials or perturbed"
    )
    swe.add_argument(
        "--n",
        type=int,
        default=None,
        metavar="N",
        help="roa: map points (441); robustness: repeats per value (1); trials: runs per "
        "size (100); perturbed: runs (100)",
    )
    swe.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    swe.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="output directory (out/SYSTEM/sweep-DESIGN-STUDY)",
    )
    swe.add_argument(
        "--scheduler", metavar="ADDRESS", default=None, help="a Dask scheduler (tcp://host:port)"
    )
    swe.add_argument("--duration", type=float, default=None, metavar="S", help="seconds per run")
    swe.add_argument(
        "--band",
        type=float,
        default=None,
        metavar="RAD",
        help="success: every pendulum joint within this of the target over the last second",
    )
    swe.add_argument(
        "--chunk", type=int, default=64, metavar="RUNS", help="runs per chunk of work (64)"
    )
    _add_params(swe, "study a changed rig: the design is computed for it (repeatable)")
    swe.set_defaults(handler=_cmd_sweep)

    pla = sub.add_parser(
        "plan",
        help="a minimum-effort trajectory from one equilibrium to another",
        description="Solve for the input (held over each collocation interval) that takes "
        "the rig from one named equilibrium to another with the least ∫u² dt, within its "
        "input limit and, on a cart rig, its rail less a margin: direct Radau collocation on "
        "the analytic twin (IPOPT). Then run it on MuJoCo with time-varying LQR and a Kalman "
        "filter on the encoders. Writes DIR/START-GOAL.csv, plan.png and stats.json.",
    )
    _add_system(pla)
    pla.add_argument("--from", dest="start", metavar="EQ", required=True, help="an equilibrium")
    pla.add_argument("--to", dest="goal", metavar="EQ", required=True, help="an equilibrium")
    pla.add_argument("--horizon", type=float, default=None, metavar="S", help="seconds")
    pla.add_argument(
        "--interval", type=float, default=None, metavar="S", help="input held this long"
    )
    pla.add_argument(
        "--x-max", type=float, default=None, metavar="M", help="cart rigs: largest |x|"
    )
    _add_params(pla)
    pla.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/SYSTEM/plan-START-GOAL)"
    )
    pla.set_defaults(handler=_cmd_plan)

    ide = sub.add_parser(
        "identify",
        help="fit a rig's parameters to a recording of its encoders and input",
        description="Least squares of the named parameters: the MJCF simulated with the "
        "recorded input from rest at the first readings, its encoder readings against the "
        "recorded ones in counts. Prints each estimate with its 95 % interval, which the "
        "recording cannot tell apart, and the residual RMS in counts; writes "
        "DIR/identify.png (recorded, nominal, fitted) and DIR/params.json for --params-file. "
        "Recording format: docs/identification.md.",
    )
    _add_system(ide)
    ide.add_argument(
        "--measured", metavar="FILE.csv", required=True, help="time, each encoder, u (CSV)"
    )
    ide.add_argument(
        "--fit", metavar="NAME[,NAME…]", required=True, help="the parameters to estimate"
    )
    _add_params(ide, "hold a parameter at this value, fitted or not (repeatable)")
    ide.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/SYSTEM/identify)"
    )
    ide.set_defaults(handler=_cmd_identify)

    exp = sub.add_parser(
        "export",
        help="a design's discrete law as C99 (float32) or JSON, for the rig's own computer",
        description="Write the design's law: --lang c gives pendsim_<rig>_<design>.h and .c "
        "(the matrices as const float arrays, a state struct, init() and step(state, y, r) "
        "returning the saturated input; float32, no dependencies); --lang json the same "
        "law as plain data. Observer feedback and PID laws export; a swing-up's plan tracker "
        "and the energy pump do not (export the balance design).",
    )
    _add_system(exp)
    exp.add_argument("--design", metavar="NAME", required=True, help="a runnable design")
    exp.add_argument("--lang", metavar="LANG", default="c", help="c (default) or json")
    _add_params(exp)
    exp.add_argument(
        "--out", metavar="DIR", default=None, help="output directory (out/SYSTEM/export-DESIGN)"
    )
    exp.add_argument(
        "--time", action="store_true", help="also compile the C and time one step (needs cc)"
    )
    exp.set_defaults(handler=_cmd_export)

    ben = sub.add_parser(
        "bench",
        help="the speed figures and their targets, as ratios measured in one run",
        description="Time, in this process and in one run, the single and batched closed "
        "loops against bare MuJoCo, a roa sweep here and on a 2-worker Dask cluster, "
        "linearisation, and `pendsim --help` as a whole process; print each with its target.",
    )
    ben.add_argument("--json", action="store_true", help="print one JSON object")
    ben.add_argument("--quick", action="store_true", help="tiny sizes: to see it works")
    ben.set_defaults(handler=_cmd_bench)

    par = sub.add_parser(
        "params",
        help="a rig's parameter set with units",
        description="Print a rig's parameters (after any --param changes).",
    )
    _add_system(par)
    _add_params(par)
    par.set_defaults(handler=_cmd_params)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``pendsim`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.handler(args)
    except InputError as error:  # bad input: one line, no traceback
        print(f"pendsim {args.command}: error: {error}", file=sys.stderr)
        return 2
    except render.RenderingError as error:  # no OpenGL to be had: one line too
        print(f"pendsim {args.command}: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
