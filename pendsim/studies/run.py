"""A study run: each chunk a pure function of its inputs (:func:`run_chunk`: the design rebuilt
from its name, every run's model from its parameter changes, every random number from its
seed), run here one after another (each on the batched runner's threads) or on Dask workers,
with the same outcomes either way; a chunk whose worker is lost is computed again, and
counted.

A run succeeds when it runs to the end without diverging, reaching an end stop or a judged
joint leaving ``fail_band``, and its pendulum joints have stayed within ``settle_band`` of the
target for the last ``hold`` seconds.
"""

from __future__ import annotations

import time
import uuid
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

import pendsim.studies.realaigym as realaigym
from controllers.angles import wrap_angle
from controllers.laws import Law
from controllers.reset import ResetSchedule
from pendsim import rigs
from pendsim.declarations import Disturbance
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.simulate import Criteria, Runs, simulate_batch
from pendsim.studies.plan import CHUNK, Changes, Chunk, StudyPlan

OUTCOMES = (
    "status",
    "stop_time",
    "settling_time",
    "final_error",
    "peak_input",
    "saturated_samples",
    "success",
)


@lru_cache(maxsize=16)
def chunk_law(rig_name: str, design: str, base: Changes = ()) -> Law:
    """The law a chunk runs: the design computed for the rig its changes describe."""
    rig = rigs.get(rig_name)
    params = rig.Params().replace(**dict(base)) if base else None
    return runnable_law(rig, design, params)


@lru_cache(maxsize=256)
def chunk_model(rig_name: str, base: Changes, params: Changes):
    """A run's model: the rig's documented set with the chunk's and the run's changes."""
    rig = rigs.get(rig_name)
    return rig.physics_model(rig.Params().replace(**dict(base)).replace(**dict(params)))


def run_chunk(chunk: Chunk, *, threads: int | None = None, law: Law | None = None) -> list[dict]:
    """The outcomes of one chunk's runs, in order (each a dict of :data:`OUTCOMES`, and with
    a final-state criterion each state's last value as ``final_<state>``): a pure
    function of ``chunk`` (what any Dask worker computes, and what this process computes
    alone). ``law``: run this law instead of the chunk's design (the ceiling's own plans)."""
    rig = rigs.get(chunk.rig)
    law = chunk_law(chunk.rig, chunk.design, chunk.base) if law is None else law
    models = [chunk_model(chunk.rig, chunk.base, run.params) for run in chunk.runs]
    outputs = law.signals.outputs
    steps = np.array([[m.numeric(f"{s}_resolution").data[0] for s in outputs] for m in models])
    extra = np.zeros((len(chunk.runs), len(outputs)))
    for i, run in enumerate(chunk.runs):
        for sensor, sigma in run.reading_noise:
            if sensor not in outputs:
                raise InputError(f"reading noise on {sensor!r}; the law reads {outputs}")
            extra[i, outputs.index(sensor)] += sigma
    runs = Runs.of(
        models,
        [rig.from_report(run.start) for run in chunk.runs],
        noise_std=np.array([run.noise_counts for run in chunk.runs])[:, None] * steps + extra,
        delay_samples=[run.delay for run in chunk.runs],
        input_noise_std=[run.input_noise for run in chunk.runs],
        seeds=[run.seed for run in chunk.runs],
        disturbances=[tuple(Disturbance(*kick) for kick in run.kicks) for run in chunk.runs],
        input_response=[run.input_response for run in chunk.runs],
    )
    criteria = Criteria(
        target=rig.equilibrium_state(chunk.equilibrium),
        joints=tuple(j.name for j in rig.pendulum_joints),
        settle_band=chunk.settle_band,
        fail_band=chunk.fail_band,
    )
    every, heights = None, None
    if chunk.judge == "uptime":  # the law interrupted by each run's resets; the tip recorded
        law = _interrupted(rig, law, chunk)
        every = max(1, round(realaigym.BENCHMARK_PERIOD / law.dt))
    result = simulate_batch(
        runs, law, duration=chunk.duration, criteria=criteria, threads=threads, record=every
    )
    if every is not None:
        model = models[0]
        samples = round(chunk.duration / law.dt) // every + 1
        heights = [
            realaigym.tip_height(rig, model, result.trajectory(i).states) for i in range(runs.n)
        ]
    deadline = chunk.duration - chunk.hold
    target = rig.equilibrium_state(chunk.equilibrium)
    hinges = np.array([j.kind == "hinge" for j in rig.joints] + [False] * len(rig.joints))
    outcomes = []
    for i in range(runs.n):
        settled = result.settling_time[i]
        if heights is not None:  # judged by its uptime; a success ran to the end
            success = bool(result.status[i] == "ran")
        elif chunk.judge == "final":  # the final state inside the tolerance, angles wrapped
            gap = result.final_state[i] - target
            gap = np.abs(np.where(hinges, wrap_angle(gap), gap))
            success = bool(result.status[i] == "ran" and np.all(gap <= chunk.tolerance))
        else:
            success = bool(
                result.status[i] == "ran" and np.isfinite(settled) and settled <= deadline
            )
        outcomes.append(
            {
                "status": str(result.status[i]),
                "stop_time": float(result.stop_time[i]),
                "settling_time": float(settled),
                "final_error": float(result.final_error[i]),
                "peak_input": float(result.peak_input[i]),
                "saturated_samples": int(result.saturated[i]),
                "success": success,
                # what a final-state criterion judged: the last state, MuJoCo's order
                **(
                    {
                        f"final_{name}": float(value)
                        for name, value in zip(
                            result.state_names, result.final_state[i], strict=True
                        )
                    }
                    if chunk.judge == "final"
                    else {}
                ),
                **(
                    {"uptime": realaigym.uptime(heights[i], chunk.height, samples)}
                    if heights is not None
                    else {}
                ),
            }
        )
    return outcomes


def _interrupted(rig, law: Law, chunk: Chunk) -> ResetSchedule:
    # the chunk's law with each run's resets: a PID on the driven joint's reading (and its
    # measured rate, where the rig has one)
    joint = rig.joint(rig.actuated)
    nominal = rig.Params().replace(**dict(chunk.base))
    return ResetSchedule(
        inner=law,
        output=joint.sensor,
        rate_output=joint.rate_sensor,
        gains=realaigym.reset_gains(nominal),
        schedule=np.array([run.resets for run in chunk.runs], dtype=float),
        angle=joint.kind == "hinge",
    )


@dataclass(frozen=True)
class StudyResult:
    """A study's plan, its outcomes (one per run, in order) and what it cost."""

    plan: StudyPlan
    outcomes: tuple[dict, ...]
    seconds: float
    where: str  # "local" or the Dask scheduler's address
    recomputed: int = 0  # chunks Dask computed again after losing the worker that had them

    @property
    def success(self) -> np.ndarray:
        """Whether each run succeeded."""
        return np.array([o["success"] for o in self.outcomes], dtype=bool)


def run_study(
    plan: StudyPlan,
    *,
    client=None,
    scheduler: str | None = None,
    chunk_size: int = CHUNK,
    progress: bool = True,
    threads: int | None = None,
) -> StudyResult:
    """Run every chunk of ``plan``: here, one after another, or on Dask (a
    ``dask.distributed.Client``, or the scheduler at ``scheduler``), where a chunk whose
    worker is lost is computed again. The outcomes are the same either way."""
    from tqdm import tqdm

    if client is not None and scheduler is not None:
        raise InputError("give client or scheduler, not both")
    chunks = plan.chunks(chunk_size)
    bar = tqdm(
        total=len(plan.runs), unit="run", desc=plan.study, disable=None if progress else True
    )
    start = time.perf_counter()
    where, recomputed = "local", 0
    try:
        if client is None and scheduler is None:
            results = []
            for chunk in chunks:
                results.append(run_chunk(chunk, threads=threads))
                bar.update(len(chunk.runs))
        else:
            own = None
            if client is None:
                client = own = connect(str(scheduler))
            where = str(client.scheduler.address)
            try:
                results, recomputed = _run_on_dask(client, chunks, bar)
            finally:
                if own is not None:
                    own.close()
    finally:
        bar.close()
    outcomes = tuple(o for chunk in results for o in chunk)
    return StudyResult(plan, outcomes, time.perf_counter() - start, where, recomputed)


def check_address(address: str) -> str:
    """``address`` if it names a scheduler (``tcp://HOST:PORT``, or ``HOST:PORT``); otherwise
    ``InputError`` saying what is missing."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except ValueError as error:
        raise InputError(
            f"scheduler {address!r} is not an address ({error}); expected tcp://HOST:PORT"
        ) from None
    return address


def connect(address: str, *, timeout: float = 5.0):
    """A Dask client on the scheduler at ``address``; ``InputError`` if it is not an address
    or cannot be reached within ``timeout`` seconds."""
    from distributed import Client

    check_address(address)
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as error:
        raise InputError(f"scheduler {address!r} cannot be reached: {error}") from None


def _run_on_dask(client, chunks: list[Chunk], bar) -> tuple[list[list[dict]], int]:
    # Each chunk a task of its own key (unique to this study run); a chunk whose worker is
    # lost is computed again by the scheduler (retries cover a chunk that fails outright).
    # Returns the outcomes and how many computations were repeats.
    from distributed import as_completed

    run = uuid.uuid4().hex
    keys = [f"pendsim-chunk-{run}-{i}" for i in range(len(chunks))]
    futures = client.map(run_chunk, chunks, key=keys, retries=3)
    order = {future.key: i for i, future in enumerate(futures)}
    results: list = [None] * len(futures)
    # the client is not the default one (a caller's own may be): name its loop
    for future in as_completed(futures, loop=client.loop):
        results[order[future.key]] = future.result()
        bar.update(len(chunks[order[future.key]].runs))
    started = client.run_on_scheduler(_times_started, keys=keys)
    return results, int(sum(max(0, count - 1) for count in started))


def _times_started(dask_scheduler, keys: list[str]) -> list[int]:
    # on the scheduler: how often each task went to a worker (its transition log)
    return [
        sum(1 for event in dask_scheduler.story(key) if event[2] == "processing") for key in keys
    ]


__all__ = [
    "OUTCOMES",
    "StudyResult",
    "check_address",
    "chunk_law",
    "chunk_model",
    "connect",
    "run_chunk",
    "run_study",
]
