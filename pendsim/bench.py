"""``pendsim bench``: the speed figures that keep pendsim fast, as ratios measured in one run.

This machine is shared and noisy, so every figure is a ratio of two timings taken back to
back in this process, alternated (A B A B …) over at least five repeats and reported as min /
median / max, the target judged on the median; or a time against a stated target, likewise.
No test asserts any of them. The figures and their targets:

- ``single_closed_loop``: bare ``mj_step`` loop ÷ :func:`pendsim.simulate.simulate` on the UNAM
  ``balance`` scenario (observer, 0.3° encoders, 5 ms control, 1 ms RK4), the same number of
  physics steps; target ≥ 0.85.
- ``batch_closed_loop``: open-loop ``mujoco.rollout`` of the same steps on the same threads ÷
  the batched runner, 500 runs × 2 s of that scenario; target ≥ 0.9.
- ``sweep``: runs per second of a ``roa`` sweep, here and on a 2-worker Dask ``LocalCluster``.
- ``linearize``: milliseconds per call of the continuous and the 5 ms sampled linearisation of
  a compiled model; target ≤ 2 ms (the slower of the two).
- ``cli``: ``pendsim --help`` as a whole process, seconds; target ≤ 0.5 s (and its ratio to a
  bare ``python -c pass``).
- ``plan_cold``: every shipped plan as ``pendsim plan`` makes it from nothing — a whole
  process, its problems built (and compiled) afresh, the MuJoCo check and the files included —
  seconds, and its solve alone; target ≤ 10 s (the slowest command).
- ``plan_warm``: per rig, warm starts from the shipped plan for the plants of a perturbed
  study, on an empty cache of compiled problems: ``pendsim plan --params-file`` as a lone
  process building the cache, the median of lone processes loading it, and the median of a
  study's plants in one process; target ≤ 1 s (the slowest of the medians; a rig with no
  plant solved has none, NaN: not met).
- ``law_step``, ``mpc_step``, ``sampling_step``: each rig's swing-up law (the planned one;
  the re-planning MPC; the sampling MPPI, where a rig has one), the wall time of every sample
  of its nominal run
  (the run's readings replayed through a fresh law, one run, as the runner steps it): median,
  99th percentile and worst, in µs and as a share of the rig's control period — the figure a
  law computed on the rig's own computer must keep under 1 (no target here: today's laws are
  table look-ups and a few matrix products).
"""

from __future__ import annotations

import math
import statistics
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

REPEATS = 5  # alternated repeats of every figure, at least
TARGETS = {
    "single_closed_loop": (">=", 0.85),
    "batch_closed_loop": (">=", 0.9),
    "linearize": ("<=", 2.0),
    "cli": ("<=", 0.5),
}


def _clock(function: Callable[[], object]) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def spread(values: list[float]) -> dict:
    """``{"min", "median", "max", "values"}`` of a figure's repeats."""
    return {
        "min": float(min(values)),
        "median": float(statistics.median(values)),
        "max": float(max(values)),
        "values": [float(v) for v in values],
    }


def alternated(
    first: Callable[[], object], second: Callable[[], object], repeats: int
) -> list[float]:
    """``time(first) / time(second)`` for each of ``repeats`` pairs, run A B A B …"""
    ratios = []
    for _ in range(repeats):
        a = _clock(first)
        ratios.append(a / _clock(second))
    return ratios


def _unam_balance():
    from pendsim import rigs
    from pendsim.scenarios import scenario_law

    rig = rigs.get("unam_double_pendulum")
    scenario = rig.scenario("balance")
    return rig, scenario_law(rig, scenario), rig.from_report(scenario.start)


def single_closed_loop(*, seconds: float, repeats: int) -> dict:
    """The single run against a bare mj_step loop of as many physics steps."""
    import mujoco

    from pendsim.simulate import simulate

    rig, law, x0 = _unam_balance()
    model = rig.build_model()
    data = mujoco.MjData(model)
    steps = round(seconds / model.opt.timestep)

    def bare() -> None:
        for _ in range(steps):
            mujoco.mj_step(model, data)

    ratios = alternated(bare, lambda: simulate(model, law, x0, duration=seconds), repeats)
    return {"ratio": spread(ratios), "seconds": seconds}


def batch_closed_loop(
    *, runs: int, seconds: float, repeats: int, threads: int | None = None
) -> dict:
    """The batched runner against an open-loop rollout of the same steps and threads."""
    import mujoco
    from mujoco import rollout

    from pendsim.mjstate import StateMap
    from pendsim.physics import threads as threads_for
    from pendsim.simulate import Runs, simulate_batch

    rig, law, x0 = _unam_balance()
    model = rig.build_model()
    threads = threads_for(threads)
    rng = np.random.default_rng(0)
    starts = x0 + np.concatenate([rng.uniform(-0.02, 0.02, (runs, 2)), np.zeros((runs, 2))], 1)
    batch = Runs.of(model, starts)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty((runs, mujoco.mj_stateSize(model, spec)))
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    for i, x in enumerate(starts):
        names.set(data, x, np.zeros(model.nu))
        mujoco.mj_getState(model, data, state[i], spec)
    n_steps = round(seconds / model.opt.timestep)
    control = np.zeros((runs, n_steps, model.nu))
    datas = [mujoco.MjData(model) for _ in range(threads)]
    out = np.empty((runs, n_steps, state.shape[1]))
    sensors = np.empty((runs, n_steps, model.nsensordata))
    with rollout.Rollout(nthread=threads) as pool:

        def open_loop() -> None:
            pool.rollout(
                [model] * runs, datas, state, control, nstep=n_steps, state=out, sensordata=sensors
            )

        def closed() -> None:
            simulate_batch(batch, law, duration=seconds, threads=threads)

        ratios = alternated(open_loop, closed, repeats)
    return {"ratio": spread(ratios), "runs": runs, "seconds": seconds, "threads": threads}


def sweep(*, n: int, workers: int = 2) -> dict:
    """Runs per second of a roa sweep here, and on a LocalCluster of ``workers`` processes."""
    from distributed import Client, LocalCluster

    from pendsim.studies import plan_study, run_study

    plan = plan_study("unam_double_pendulum", "pole_placement_digital", "roa", n=n)
    local = run_study(plan, progress=False)
    # the scheduler's HTTP server (served even with no dashboard) on a free port: on 8787 a
    # second cluster at once (a parallel test run) collides, and its retry leaks a socket
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as client,
    ):
        chunk = max(1, len(plan.runs) // 8)
        run_study(plan, client=client, progress=False, chunk_size=chunk)  # the workers warm up
        distributed = run_study(plan, client=client, progress=False, chunk_size=chunk)
    same = [o["success"] for o in local.outcomes] == [o["success"] for o in distributed.outcomes]
    return {
        "runs": len(plan.runs),
        "local_runs_per_s": len(plan.runs) / local.seconds,
        "dask_runs_per_s": len(plan.runs) / distributed.seconds,
        "dask_workers": workers,
        "same_outcomes": same,
    }


def linearize(*, calls: int, repeats: int) -> dict:
    """Milliseconds per call, continuous and sampled at 5 ms, about up-up."""
    from pendsim import rigs
    from pendsim.linearization import linearize as linearise

    rig = rigs.get("unam_double_pendulum")
    model = rig.build_model()
    x0 = rig.equilibrium_state()
    continuous, sampled = [], []
    for _ in range(repeats):
        continuous.append(
            1e3 * _clock(lambda: [linearise(model, x0) for _ in range(calls)]) / calls
        )
        sampled.append(
            1e3 * _clock(lambda: [linearise(model, x0, dt=0.005) for _ in range(calls)]) / calls
        )
    return {"continuous_ms": spread(continuous), "sampled_ms": spread(sampled)}


def cli(*, repeats: int) -> dict:
    """``pendsim --help`` as a whole process, seconds, alternated with a bare interpreter."""
    command = [sys.executable, "-m", "pendsim.cli", "--help"]
    bare = [sys.executable, "-c", "pass"]
    helps, ratios = [], []
    for _ in range(repeats):
        seconds = _clock(lambda: subprocess.run(command, capture_output=True, check=True))
        baseline = _clock(lambda: subprocess.run(bare, capture_output=True, check=True))
        helps.append(seconds)
        ratios.append(seconds / baseline)
    return {"seconds": spread(helps), "ratio_to_bare_python": spread(ratios)}


PLAN_COLD_S, PLAN_WARM_S = 10.0, 1.0  # the plans' targets, seconds


def plan_cold(*, quick: bool = False) -> dict:
    """Per shipped plan (``quick``: the UNAM rig's first): ``pendsim plan`` as a whole
    process, seconds, and the solve's own seconds from its ``stats.json``."""
    import json
    import tempfile

    from pendsim import rigs

    found: dict[str, dict] = {}
    for name, rig in rigs.RIGS.items():
        if quick and name != "unam_double_pendulum":
            continue
        for spec in rig.plans[:1] if quick else rig.plans:
            with tempfile.TemporaryDirectory() as out:
                command = [sys.executable, "-m", "pendsim.cli", "plan", name]
                command += ["--from", spec.start, "--to", spec.goal, "--out", out]
                command += ["--label", spec.label] if spec.label else []
                began = time.perf_counter()
                subprocess.run(command, capture_output=True, check=True)
                seconds = time.perf_counter() - began
                with open(f"{out}/stats.json", encoding="utf-8") as handle:
                    solve = json.load(handle)["solve"]["solve_seconds"]
            found[f"{name} {spec.name}"] = {"command_s": seconds, "solve_s": float(solve)}
    worst = max(found.values(), key=lambda f: f["command_s"])
    return {
        "plans": found,
        "worst_command_s": worst["command_s"],
        "target": f"<= {PLAN_COLD_S:g}",
        "meets_target": worst["command_s"] <= PLAN_COLD_S,
    }


def plan_warm(*, plants: int = 6, lone: int = 3, quick: bool = False) -> dict:
    """Per rig (``quick``: the UNAM rig), its first swing-up's plan solved warm from the
    shipped one for the first ``plants`` plants of a perturbed study (seed 0), on an empty
    cache of compiled problems (:mod:`pendsim.problem_cache`) of the bench's own. As lone
    processes (``pendsim plan --params-file``, its solve's seconds from ``stats.json``): the
    first plant's (it builds the problem: the cache's first use on a machine), then the median
    of the next ``lone`` (later processes: they load it). Then in this process (a study's
    plants) the median over the plants with a plan; those without one (IPOPT finds none near
    the shipped plan within the limits) are counted."""
    import json
    import os
    import tempfile
    from unittest import mock

    from pendsim import planning, problem_cache, rigs
    from pendsim.declarations import PlannedSwingup
    from pendsim.errors import InputError
    from pendsim.studies import plan_study

    found: dict[str, dict] = {}
    for name, rig in rigs.RIGS.items():
        if quick and name != "unam_double_pendulum":
            continue
        spec = next(d for d in rig.designs if type(d) is PlannedSwingup)
        shipped = planning.read_plan(rig, spec.plan)
        study = plan_study(rig, spec.name, "perturbed", n=max(plants, lone + 1), seed=0)
        sets = [rig.Params().replace(**dict(run.params)) for run in study.runs]
        with tempfile.TemporaryDirectory() as cache:
            environment = os.environ | {problem_cache.CACHE_ENV: cache}
            alone = []
            for number, params in enumerate(sets[: lone + 1]):
                out, given = f"{cache}/out-{number}", f"{cache}/plant-{number}.json"
                params.write(given, rig=name)
                command = [sys.executable, "-m", "pendsim.cli", "plan", name, "--out", out]
                command += ["--from", spec.start, "--to", spec.goal, "--params-file", given]
                command += ["--label", shipped.spec.label] if shipped.spec.label else []
                ran = subprocess.run(command, capture_output=True, text=True, env=environment)
                if ran.returncode == 0:
                    with open(f"{out}/stats.json", encoding="utf-8") as handle:
                        alone.append(float(json.load(handle)["solve"]["solve_seconds"]))
                elif "no plan from" in ran.stderr:  # none for this plant near the shipped one
                    alone.append(math.nan)
                else:
                    raise RuntimeError(f"{' '.join(command)} failed:\n{ran.stderr}")
            seconds, failed = [], 0
            with mock.patch.dict(os.environ, {problem_cache.CACHE_ENV: cache}):
                for params in sets[:plants]:
                    start = time.perf_counter()
                    try:
                        planning.plan(rig, spec.start, spec.goal, params=params, warm=shipped)
                        seconds.append(time.perf_counter() - start)
                    except InputError:
                        failed += 1
        solved = [a for a in alone[1:] if not math.isnan(a)]
        found[name] = {
            "plan": spec.plan,
            "lone_building_s": alone[0],
            "lone_s": float(np.median(solved)) if solved else math.nan,
            "median_s": float(np.median(seconds)) if seconds else math.nan,
            "plants": plants,
            "failed": failed,
        }
    # (a rig with no plant solved has no median: NaN, and the target is not met)
    medians = [f[key] for f in found.values() for key in ("lone_s", "median_s")]
    worst = math.nan if any(math.isnan(m) for m in medians) else max(medians)
    return {
        "rigs": found,
        "worst_s": worst,
        "target": f"<= {PLAN_WARM_S:g}",
        "meets_target": worst <= PLAN_WARM_S,
    }


def law_step(*, seconds: float | None = None, kind: str = "planned_swingup") -> dict:
    """Per rig with one: the swing-up law's (the first design of ``kind``:
    ``planned_swingup``, the re-planning ``mpc_swingup`` or the sampling ``sampled_swingup``)
    wall time per sample over its nominal run (the first ``seconds`` of it; None: the whole
    run), median / p99 / worst, µs and share of the period, and an MPC's solves alone."""
    from controllers.age import AgeState
    from pendsim import rigs
    from pendsim.declarations import MPCSwingup, SampledSwingup
    from pendsim.designs import runnable_law
    from pendsim.simulate import simulate
    from pendsim.studies import design_start

    found = {}
    for name, rig in rigs.RIGS.items():
        spec = next((d for d in rig.designs if d.kind == kind), None)
        if spec is None:
            continue
        # an MPC's step, s (None: a law that solves nothing)
        step = spec.step if isinstance(spec, MPCSwingup | SampledSwingup) else None
        law = runnable_law(rig, spec.name)
        duration = float(seconds if seconds is not None else spec.duration or 10.0)
        run = simulate(
            rig.physics_model(), law, rig.from_report(design_start(rig, spec)), duration=duration
        )
        readings = np.column_stack([run[s] for s in law.signals.outputs])
        state, times, solving = law.initial_state(), [], []
        every = round(step / rig.control_period) if step is not None else 0
        for y in readings:
            if every:  # a solve: an MPC step's first sample while the MPC has the run
                switch = state.law if isinstance(state, AgeState) else state  # (age found)
                phase = int(np.asarray(switch.first.phase))
                solving.append(int(np.asarray(switch.mode)) == 0 and phase == 0)
            start = time.perf_counter()
            state, _, _ = law.step(state, y)
            times.append(time.perf_counter() - start)
        micro = 1e6 * np.array(times)
        period = 1e6 * rig.control_period
        median, p99, worst = (float(v) for v in np.percentile(micro, [50, 99, 100]))
        found[name] = {
            "design": spec.name,
            "samples": len(micro),
            "period_us": period,
            "median_us": median,
            "p99_us": p99,
            "worst_us": worst,
            "median_share": median / period,
            "p99_share": p99 / period,
        }
        if step is not None:  # the samples that solved
            solves = micro[np.array(solving, dtype=bool)]
            median, p99, worst = (float(v) for v in np.percentile(solves, [50, 99, 100]))
            found[name] |= {
                "step_us": 1e6 * step,
                "solve_median_us": median,
                "solve_p99_us": p99,
                "solve_worst_us": worst,
                "solve_median_share": median / (1e6 * step),
                "solves": len(solves),
            }
    return found


def run(*, quick: bool = False) -> dict:
    """Every figure, with its target (``--quick``: tiny sizes, only to see that it works)."""
    repeats = REPEATS
    figures: dict = {
        "single_closed_loop": single_closed_loop(seconds=0.5 if quick else 5.0, repeats=repeats),
        "batch_closed_loop": batch_closed_loop(
            runs=20 if quick else 500, seconds=0.5 if quick else 2.0, repeats=repeats
        ),
        "sweep": sweep(n=9 if quick else 441),
        "linearize": linearize(calls=3 if quick else 50, repeats=repeats),
        "cli": cli(repeats=repeats),
        "law_step": law_step(seconds=0.2 if quick else None),
        "mpc_step": law_step(seconds=0.2 if quick else None, kind="mpc_swingup"),
        "sampling_step": law_step(seconds=0.2 if quick else None, kind="sampled_swingup"),
        "plan_cold": plan_cold(quick=quick),
        "plan_warm": plan_warm(plants=3 if quick else 6, lone=1 if quick else 3, quick=quick),
        "quick": quick,
    }
    for name, (sense, target) in TARGETS.items():
        value = headline(figures, name)["median"]
        figures[name]["target"] = f"{sense} {target:g}"
        figures[name]["meets_target"] = bool(value >= target if sense == ">=" else value <= target)
    return figures


def headline(figures: dict, name: str) -> dict:
    """The spread a figure's target is judged on (its median)."""
    if name == "linearize":
        lin = figures[name]
        return max(lin["continuous_ms"], lin["sampled_ms"], key=lambda s: s["median"])
    if name == "cli":
        return figures[name]["seconds"]
    return figures[name]["ratio"]


def _spread_text(values: dict, digits: int = 2) -> str:
    return (
        f"{values['median']:.{digits}f} (min {values['min']:.{digits}f}, max "
        f"{values['max']:.{digits}f})"
    )


def report(figures: dict) -> str:
    """The figures as a few lines of text, each with its target: the median of the alternated
    repeats, with their min and max."""

    def verdict(name: str) -> str:
        return "meets" if figures[name]["meets_target"] else "misses"

    single, batch = figures["single_closed_loop"], figures["batch_closed_loop"]
    sweep_, lin, cli_ = figures["sweep"], figures["linearize"], figures["cli"]
    n = len(single["ratio"]["values"])
    lines = [
        "pendsim bench"
        + (" (quick: sizes too small for the figures to mean much)" if figures["quick"] else "")
        + f"; medians of {n} alternated repeats (min, max)",
        f"  single closed loop   {_spread_text(single['ratio'])} × bare mj_step speed "
        f"(UNAM balance, {single['seconds']:g} s; target {single['target']}: "
        f"{verdict('single_closed_loop')})",
        f"  batch closed loop    {_spread_text(batch['ratio'])} × open-loop rollout speed "
        f"({batch['runs']} runs × {batch['seconds']:g} s, {batch['threads']} threads; "
        f"target {batch['target']}: {verdict('batch_closed_loop')})",
        f"  roa sweep            {sweep_['local_runs_per_s']:.0f} runs/s here, "
        f"{sweep_['dask_runs_per_s']:.0f} runs/s on {sweep_['dask_workers']} Dask workers "
        f"({sweep_['runs']} runs; same outcomes: {'yes' if sweep_['same_outcomes'] else 'NO'})",
        f"  linearize            {_spread_text(lin['continuous_ms'])} ms continuous, "
        f"{_spread_text(lin['sampled_ms'])} ms sampled at 5 ms (target {lin['target']} ms: "
        f"{verdict('linearize')})",
        f"  pendsim --help       {_spread_text(cli_['seconds'], 3)} s as a whole process, "
        f"{_spread_text(cli_['ratio_to_bare_python'], 1)} × a bare python "
        f"(target {cli_['target']} s: {verdict('cli')})",
    ]
    cold, warm = figures["plan_cold"], figures["plan_warm"]
    lines.append(
        f"  plan, cold           slowest `pendsim plan` {cold['worst_command_s']:.1f} s as a "
        f"whole process (target {cold['target']} s: "
        f"{'meets' if cold['meets_target'] else 'misses'})"
    )
    for name, plan in cold["plans"].items():
        lines.append(
            f"    {name:<38} {plan['command_s']:5.1f} s, its solve {plan['solve_s']:.1f} s"
        )
    lines.append(
        f"  plan, warm           slowest median {warm['worst_s']:.2f} s from the shipped plan, "
        f"lone processes' or a study's (target {warm['target']} s: "
        f"{'meets' if warm['meets_target'] else 'misses'})"
    )
    for name, plan in warm["rigs"].items():
        lines.append(
            f"    {name:<38} lone {plan['lone_s']:.2f} s (building the cache "
            f"{plan['lone_building_s']:.1f} s), in a study median {plan['median_s']:.2f} s "
            f"({plan['plants']} plants, {plan['failed']} without a plan)"
        )
    steps = ("law_step", "mpc_step", "sampling_step")
    for name, step in [item for figure in steps for item in figures[figure].items()]:
        lines.append(
            f"  law per sample       {name} {step['design']}: median {step['median_us']:.0f} µs, "
            f"p99 {step['p99_us']:.0f}, worst {step['worst_us']:.0f} of its "
            f"{step['period_us'] / 1e3:g} ms period (median {step['median_share']:.1%}, p99 "
            f"{step['p99_share']:.1%}; {step['samples']} samples)"
        )
        if "step_us" in step:
            lines.append(
                f"    its solves         median {step['solve_median_us']:.0f} µs, p99 "
                f"{step['solve_p99_us']:.0f}, worst {step['solve_worst_us']:.0f} of its "
                f"{step['step_us'] / 1e3:g} ms MPC step (median {step['solve_median_share']:.1%})"
            )
    return "\n".join(lines)
