"""``pendsim bench``: the speed figures that keep pendsim fast, as ratios measured in one run.

This machine is shared and noisy, so every figure is a ratio of two timings taken back to
back in this process (alternated, the median kept), or a time against a stated target; no
test asserts any of them. The figures and their targets:

- ``single_closed_loop``: bare ``mj_step`` loop ÷ :func:`pendsim.simulate.simulate` on the UNAM
  ``balance`` scenario (observer, 0.3° encoders, 5 ms control, 1 ms RK4), the same number of
  physics steps; target ≥ 0.85.
- ``batch_closed_loop``: open-loop ``mujoco.rollout`` of the same steps on the same threads ÷
  the batched runner, 1000 runs × 5 s of that scenario; target ≥ 0.9.
- ``sweep``: runs per second of a ``roa`` sweep, here and on a 2-worker Dask ``LocalCluster``.
- ``linearize``: milliseconds per call of the continuous and the 5 ms sampled linearisation of
  a compiled model; target ≤ 2 ms.
- ``cli``: ``pendsim --help`` as a whole process, seconds; target ≤ 0.5 s.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

import numpy as np

TARGETS = {
    "single_closed_loop": (">=", 0.85),
    "batch_closed_loop": (">=", 0.9),
    "linearize": ("<=", 2.0),
    "cli": ("<=", 0.5),
}


def _clock(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def _unam_balance():
    from pendsim import systems
    from pendsim.designs import runnable_law
    from pendsim.scenarios import get

    module = systems.unam_double_pendulum
    scenario = get("unam_double_pendulum", "balance")
    return module, runnable_law(module.NAME, scenario.design), module.from_report(scenario.start)


def single_closed_loop(*, seconds: float, repeats: int) -> dict:
    """The single run against a bare mj_step loop of as many physics steps."""
    import mujoco

    from pendsim.simulate import simulate

    module, law, x0 = _unam_balance()
    model = module.build_model()
    data = mujoco.MjData(model)
    steps = round(seconds / model.opt.timestep)

    def bare() -> None:
        for _ in range(steps):
            mujoco.mj_step(model, data)

    ratios = []
    for _ in range(repeats):
        closed = _clock(lambda: simulate(model, law, x0, duration=seconds))
        ratios.append(_clock(bare) / closed)
    return {"ratio": statistics.median(ratios), "ratios": ratios, "seconds": seconds}


def batch_closed_loop(*, runs: int, seconds: float, threads: int | None = None) -> dict:
    """The batched runner against an open-loop rollout of the same steps and threads."""
    import mujoco
    from mujoco import rollout

    from pendsim.mjstate import StateMap
    from pendsim.simulate import Runs, _threads, simulate_batch

    module, law, x0 = _unam_balance()
    model = module.build_model()
    threads = _threads(threads)
    rng = np.random.default_rng(0)
    starts = x0 + np.concatenate([rng.uniform(-0.02, 0.02, (runs, 2)), np.zeros((runs, 2))], 1)
    batch = Runs.of(model, starts)
    closed = _clock(lambda: simulate_batch(batch, law, duration=seconds, threads=threads))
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
        open_loop = _clock(
            lambda: pool.rollout(
                [model] * runs, datas, state, control, nstep=n_steps, state=out, sensordata=sensors
            )
        )
    return {
        "ratio": open_loop / closed,
        "runs": runs,
        "seconds": seconds,
        "threads": threads,
        "closed_loop_s": closed,
        "open_loop_s": open_loop,
    }


def sweep(*, n: int, workers: int = 2) -> dict:
    """Runs per second of a roa sweep here, and on a LocalCluster of ``workers`` processes."""
    from distributed import Client, LocalCluster

    from pendsim.studies import plan_study, run_study

    plan = plan_study("unam_double_pendulum", "pole_placement_digital", "roa", n=n)
    local = run_study(plan, progress=False)
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        run_study(plan, client=client, progress=False, chunk_size=max(1, len(plan.runs) // 8))
        distributed = run_study(
            plan, client=client, progress=False, chunk_size=max(1, len(plan.runs) // 8)
        )
    same = [o["success"] for o in local.outcomes] == [o["success"] for o in distributed.outcomes]
    return {
        "runs": len(plan.runs),
        "local_runs_per_s": len(plan.runs) / local.seconds,
        "dask_runs_per_s": len(plan.runs) / distributed.seconds,
        "dask_workers": workers,
        "same_outcomes": same,
    }


def linearize(*, calls: int) -> dict:
    """Milliseconds per call, continuous and sampled at 5 ms, about up-up."""
    from pendsim import systems
    from pendsim.linearization import linearize as linearise

    module = systems.unam_double_pendulum
    model = module.build_model()
    x0 = systems.equilibrium_state(module, model=model)
    continuous = _clock(lambda: [linearise(model, x0) for _ in range(calls)]) / calls
    sampled = _clock(lambda: [linearise(model, x0, dt=0.005) for _ in range(calls)]) / calls
    return {"continuous_ms": 1e3 * continuous, "sampled_ms": 1e3 * sampled}


def cli(*, repeats: int) -> dict:
    """``pendsim --help`` as a whole process, seconds (median)."""
    command = [sys.executable, "-m", "pendsim.cli", "--help"]
    times = [
        _clock(lambda: subprocess.run(command, capture_output=True, check=True))
        for _ in range(repeats)
    ]
    return {"seconds": statistics.median(times), "times": times}


def run(*, quick: bool = False) -> dict:
    """Every figure, with its target (``--quick``: tiny sizes, only to see that it works)."""
    figures = {
        "single_closed_loop": single_closed_loop(
            seconds=0.5 if quick else 5.0, repeats=2 if quick else 7
        ),
        "batch_closed_loop": batch_closed_loop(
            runs=20 if quick else 1000, seconds=0.5 if quick else 5.0
        ),
        "sweep": sweep(n=9 if quick else 441),
        "linearize": linearize(calls=3 if quick else 50),
        "cli": cli(repeats=2 if quick else 7),
        "quick": quick,
    }
    for name, (sense, target) in TARGETS.items():
        value = _headline(figures, name)
        figures[name]["target"] = f"{sense} {target:g}"
        figures[name]["meets_target"] = bool(value >= target if sense == ">=" else value <= target)
    return figures


def _headline(figures: dict, name: str) -> float:
    if name == "linearize":
        return max(figures[name]["continuous_ms"], figures[name]["sampled_ms"])
    if name == "cli":
        return figures[name]["seconds"]
    return figures[name]["ratio"]


def report(figures: dict) -> str:
    """The figures as a few lines of text, each with its target."""

    def verdict(name: str) -> str:
        return "meets" if figures[name]["meets_target"] else "misses"

    single, batch = figures["single_closed_loop"], figures["batch_closed_loop"]
    sweep_, lin, cli_ = figures["sweep"], figures["linearize"], figures["cli"]
    lines = [
        "pendsim bench"
        + (" (quick: sizes too small for the figures to mean much)" if figures["quick"] else ""),
        f"  single closed loop   {single['ratio']:.2f} × bare mj_step speed "
        f"(UNAM balance, median of {len(single['ratios'])}; target {single['target']}: "
        f"{verdict('single_closed_loop')})",
        f"  batch closed loop    {batch['ratio']:.2f} × open-loop rollout speed "
        f"({batch['runs']} runs × {batch['seconds']:g} s, {batch['threads']} threads; "
        f"target {batch['target']}: {verdict('batch_closed_loop')})",
        f"  roa sweep            {sweep_['local_runs_per_s']:.0f} runs/s here, "
        f"{sweep_['dask_runs_per_s']:.0f} runs/s on {sweep_['dask_workers']} Dask workers "
        f"({sweep_['runs']} runs; same outcomes: {'yes' if sweep_['same_outcomes'] else 'NO'})",
        f"  linearize            {lin['continuous_ms']:.2f} ms continuous, "
        f"{lin['sampled_ms']:.2f} ms sampled at 5 ms (target {lin['target']} ms: "
        f"{verdict('linearize')})",
        f"  pendsim --help       {cli_['seconds']:.3f} s as a whole process "
        f"(target {cli_['target']} s: {verdict('cli')})",
    ]
    return "\n".join(lines)
