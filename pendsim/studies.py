"""Monte Carlo studies of a design: region of attraction, robustness, success over trials.

A study is a list of runs (plain data, :class:`RunSpec`), cut into chunks; a chunk is a pure
function of its inputs (:func:`run_chunk`: the design rebuilt from its name, every run's
model from its parameter changes, every random number from its seed), so chunks can run here
one after another (each on the batched runner's threads) or on Dask workers, and give the
same outcomes either way, chunk for chunk. Each rig's ``scenarios.py`` says how its studies
are set up (:class:`StudySetup`): which plane the region of attraction spans, what the trials
perturb, which parameters the robustness study varies.

A run succeeds when it runs to the end without diverging, reaching an end stop or a judged
joint leaving ``fail_band``, and its pendulum joints have stayed within ``settle_band`` of the
target for the last ``hold`` seconds. A design's target is the equilibrium of its documented
scenario (a swing-up's is its goal; such a design starts from hanging, so no joint is judged
against ``fail_band`` and a run lasts as long as its scenario).

``perturbed`` is the study of a design as it would meet a real rig: every model factor
scaled at once, each uniformly within ±10 %, the encoders quantised and noisy (0.5 count),
the input one sample late.
"""

from __future__ import annotations

import dataclasses
import importlib
import itertools
import math
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pendsim import systems
from pendsim.errors import InputError

STUDIES = ("roa", "robustness", "trials", "perturbed")
PERTURBED_SPREAD = 0.1  # ±10 % on every model factor at once
PERTURBED_NOISE_COUNTS = 0.5  # σ of the reading noise, encoder counts
PERTURBED_DELAY = 1  # samples of input delay
CHUNK = 64  # runs per chunk: enough to keep the runner's threads busy
ROBUSTNESS_VALUES = 21  # values per factor, as the RealAIGym leaderboard's criteria
MODEL_SPREAD = 0.3  # ±30 % on masses, lengths, friction and motor constants
KICK_DURATION = 0.01  # s, every random impulse of the robustness study
KICKS_PER_RUN = 3
TRIAL_SIZES = 11  # perturbation sizes the trials study tries
Z95 = 1.959963984540054  # the standard normal's 97.5 % point
FACTOR_UNITS = {  # what the robustness factors' values count (model factors: × documented)
    "measurement_noise": "σ, encoder counts",
    "input_noise": "σ, × input limit",
    "input_delay": "samples",
    "encoder_resolution": "counts ÷",
    "impulses": "N·m (or N) for 10 ms, 3 kicks",
}


@dataclass(frozen=True, kw_only=True)
class StudySetup:
    """How a rig's studies are set up (each rig's ``scenarios.STUDY``).

    ``plane``/``span``: the two report states the region-of-attraction map spans and its half
    width along each (report units); ``perturbed``/``sizes``: the report states the trials
    perturb (each uniformly in ±size) and the smallest and largest size tried;
    ``model_factors``: the ``Params`` the robustness study scales by ±30 %;
    ``encoder_factors``: the ``Params`` setting encoder resolution (counts are divided, steps
    multiplied, by up to 16); ``impulse``: the largest kick (N·m or N for 10 ms) it tries;
    ``noise_counts``: the largest reading noise, in encoder counts; ``delay``: the largest
    input delay, in samples; the rest is the success criterion and run length.
    """

    plane: tuple[str, str]
    span: tuple[float, float]
    perturbed: tuple[str, ...]
    sizes: tuple[float, float]
    model_factors: tuple[str, ...]
    encoder_factors: tuple[str, ...]
    impulse: float
    noise_counts: float = 4.0
    delay: int = 20
    duration: float = 5.0  # s
    settle_band: float = 0.05  # rad
    hold: float = 1.0  # s
    fail_band: float = math.pi / 2  # rad


@dataclass(frozen=True)
class RunSpec:
    """One run as plain data. ``start``: the report's state; ``params``: ``Params`` changes;
    ``noise_counts``: reading noise σ in counts of each encoder; ``input_noise``: σ in the
    input's unit; ``delay``: samples; ``kicks``: ``(joint, time, value, duration)``;
    ``seed``; ``label``: what the study varied, for the table of runs."""

    start: tuple[float, ...]
    params: tuple[tuple[str, float | int | str], ...] = ()
    noise_counts: float = 0.0
    input_noise: float = 0.0
    delay: int = 0
    kicks: tuple[tuple[str, float, float, float], ...] = ()
    seed: int = 0
    label: tuple[tuple[str, float | int | str], ...] = ()


@dataclass(frozen=True)
class Chunk:
    """A piece of a study: runs of one design on one rig, judged the same way."""

    system: str
    design: str
    duration: float
    settle_band: float
    hold: float
    fail_band: float | None
    runs: tuple[RunSpec, ...]
    equilibrium: str | None = None  # the target (None: the rig's default)
    base: tuple[tuple[str, float | int | str], ...] = ()  # the rig: Params changes


@dataclass(frozen=True, kw_only=True)
class StudyPlan:
    """A study before it runs: its runs, its criterion and what it is about."""

    system: str
    design: str
    study: str
    seed: int
    duration: float
    settle_band: float
    hold: float
    fail_band: float | None
    runs: tuple[RunSpec, ...]
    axes: dict  # what the runs span (the map's axes, the factors' values, the sizes)
    equilibrium: str | None = None  # the target (None: the rig's default)
    # The rig the study is about, as changes to its documented Params (a fitted set): the
    # design is computed for it and every run's changes apply on top of it.
    base: tuple[tuple[str, float | int | str], ...] = ()

    def chunks(self, size: int = CHUNK) -> list[Chunk]:
        """The runs cut into chunks of ``size``, in order."""
        if int(size) != size or size < 1:
            raise InputError(f"chunk size must be a whole number of runs >= 1; got {size}")
        keys = (
            "system", "design", "duration", "settle_band", "hold", "fail_band", "equilibrium",
            "base",
        )  # fmt: skip
        common = {k: getattr(self, k) for k in keys}
        return [
            Chunk(**common, runs=self.runs[i : i + int(size)])
            for i in range(0, len(self.runs), int(size))
        ]


def setup(system: str) -> StudySetup:
    """The rig's :class:`StudySetup`."""
    module = systems.get(system)
    return importlib.import_module(f"{module.__name__}.scenarios").STUDY


def _design_scenario(system: str, design: str):
    # the documented experiment of this design that starts nearest its own target, if any
    from pendsim.scenarios import scenarios_of

    module = systems.get(system)
    near = [
        s
        for s in scenarios_of(system).values()
        if s.design == design and s.feedback and not s.disturbances and s.input_step is None
    ]

    def distance(s) -> float:
        target = module.to_report(systems.equilibrium_state(module, s.equilibrium))
        return float(np.max(np.abs(np.subtract(s.start, target))))

    return min(near, key=distance) if near else None


def _design_start(system: str, design: str) -> tuple[float, ...]:
    # that experiment's start; otherwise 0.05 rad off on every pendulum angle
    module = systems.get(system)
    scenario = _design_scenario(system, design)
    if scenario is not None:
        return tuple(scenario.start)
    start = module.to_report(systems.equilibrium_state(module))
    names = module.RIG.report_map.state_names
    for joint in module.RIG.pendulum_joints:
        start[names.index(_report_angle(module, joint.name))] += 0.05
    return tuple(start)


def _is_swingup(system: str, design: str, fail_band: float) -> bool:
    # whether the design's experiment starts beyond the fail band of its target
    module = systems.get(system)
    scenario = _design_scenario(system, design)
    if scenario is None:
        return False
    target = module.to_report(systems.equilibrium_state(module, scenario.equilibrium))
    names = module.RIG.report_map.state_names
    angles = [names.index(_report_angle(module, j.name)) for j in module.RIG.pendulum_joints]
    gap = np.abs(np.subtract(scenario.start, target))[angles]
    return bool(np.max(gap) > fail_band)


def _report_angle(module, joint: str) -> str:
    # the report state holding the absolute angle of a hinge (the generalised coordinate)
    index = module.RIG.joint_names.index(joint)
    position = module.RIG.report_map.order.index(index)
    return module.RIG.report_map.state_names[position]


def _check_study(system: str, design: str, study: str) -> None:
    if study not in STUDIES:
        raise InputError(f"unknown study {study!r}; expected one of: {', '.join(STUDIES)}")
    from pendsim.designs import runnable_law

    runnable_law(system, design)  # an unknown design fails here, naming the runnable ones


def plan_study(
    system: str,
    design: str,
    study: str,
    *,
    n: int | None = None,
    seed: int = 0,
    duration: float | None = None,
    settle_band: float | None = None,
    span: tuple[float, float] | None = None,
    params=None,
) -> StudyPlan:
    """The runs of ``study`` on ``system``'s ``design``.

    ``n``: the map's points (``roa``: rounded up to an odd square, so the map is centred on
    the target; default 441), repeats per factor value (``robustness``, default 1), or runs
    per perturbation size (``trials``, default 100). ``duration``, ``settle_band`` and the
    map's half-widths ``span`` change the rig's defaults. ``params``: the rig the study is
    about (default: documented), e.g. a fitted set; the design is computed for it.
    """
    module = systems.get(system)
    base = _base(module, params)
    nominal = module.Params().replace(**dict(base))
    _check_study(system, design, study)
    rig_setup = setup(system)
    scenario = _design_scenario(system, design)
    equilibrium = None if scenario is None else scenario.equilibrium
    swingup = _is_swingup(system, design, rig_setup.fail_band)
    if swingup and study in ("roa", "trials"):
        raise InputError(
            f"{design} swings up from {scenario.start} (its scenario {scenario.name!r}): "
            f"{study} perturbs starts about the target; use robustness or perturbed"
        )
    if swingup:  # from hanging: no joint starts inside the fail band; the scenario's length
        rig_setup = dataclasses.replace(
            rig_setup, fail_band=None, duration=max(rig_setup.duration, scenario.duration)
        )
    if n is not None and (int(n) != n or n < 1):
        raise InputError(f"n must be a whole number of runs >= 1; got {n}")
    duration = rig_setup.duration if duration is None else float(duration)
    band = rig_setup.settle_band if settle_band is None else float(settle_band)
    if not (math.isfinite(duration) and duration > rig_setup.hold):
        raise InputError(
            f"duration must be a finite number of seconds longer than the {rig_setup.hold:g} s "
            f"hold; got {duration}"
        )
    if not (math.isfinite(band) and band > 0):
        raise InputError(f"settle_band must be a finite number > 0; got {band}")
    target = module.to_report(systems.equilibrium_state(module, equilibrium))
    names = module.RIG.report_map.state_names
    if span is not None:
        if len(span) != 2 or not all(h > 0 for h in span):
            raise InputError(f"span must be two half-widths > 0; got {span}")
        rig_setup = dataclasses.replace(rig_setup, span=tuple(float(h) for h in span))
    if study == "roa":
        runs, axes = _roa_runs(rig_setup, names, target, 441 if n is None else int(n))
    elif study == "robustness":
        start = _design_start(system, design)
        repeats = 1 if n is None else int(n)
        runs, axes = _robustness_runs(module, nominal, rig_setup, start, repeats, seed)
    elif study == "trials":
        runs, axes = _trial_runs(rig_setup, names, target, 100 if n is None else int(n), seed)
    else:
        start = _design_start(system, design)
        count = 100 if n is None else int(n)
        runs, axes = _perturbed_runs(module, nominal, rig_setup, start, count, seed)
    return StudyPlan(
        system=system,
        design=design,
        study=study,
        seed=seed,
        duration=duration,
        settle_band=band,
        hold=rig_setup.hold,
        fail_band=rig_setup.fail_band,
        runs=tuple(runs),
        axes=axes,
        equilibrium=equilibrium,
        base=base,
    )


def _base(module, params) -> tuple:
    # a parameter set as its changes from the documented one (hashable, plain data)
    if params is None:
        return ()
    documented = module.Params()
    return tuple(
        (f.name, getattr(params, f.name))
        for f in dataclasses.fields(params)
        if getattr(params, f.name) != getattr(documented, f.name)
    )


def _roa_runs(rig_setup: StudySetup, names, target, n: int):
    side = max(3, math.isqrt(n - 1) + 1)
    side += 1 - side % 2  # odd: the target itself is a grid point
    first, second = (names.index(s) for s in rig_setup.plane)
    along = [np.linspace(-h, h, side) for h in rig_setup.span]
    runs = []
    for b in along[1]:
        for a in along[0]:
            start = np.array(target, dtype=float)
            start[first] += a
            start[second] += b
            label = ((rig_setup.plane[0], float(a)), (rig_setup.plane[1], float(b)))
            runs.append(RunSpec(start=tuple(start), label=label))
    axes = {rig_setup.plane[0]: along[0].tolist(), rig_setup.plane[1]: along[1].tolist()}
    return runs, axes


def robustness_factors(module, rig_setup: StudySetup) -> dict[str, np.ndarray]:
    """Each factor of the robustness study and its 21 values: model parameters as scales
    (0.7 … 1.3), ``measurement_noise`` in encoder counts, ``input_noise`` as a fraction of
    the input limit, ``input_delay`` in samples, ``encoder_resolution`` as the factor the
    counts are divided by (1 … 16), ``impulses`` in N·m or N."""
    k = ROBUSTNESS_VALUES
    factors = {
        name: np.linspace(1 - MODEL_SPREAD, 1 + MODEL_SPREAD, k) for name in rig_setup.model_factors
    }
    factors["measurement_noise"] = np.linspace(0.0, rig_setup.noise_counts, k)
    factors["input_noise"] = np.linspace(0.0, 0.2, k)
    factors["input_delay"] = np.round(np.linspace(0, rig_setup.delay, k)).astype(int)
    factors["encoder_resolution"] = 2.0 ** np.linspace(0.0, 4.0, k)
    factors["impulses"] = np.linspace(0.0, rig_setup.impulse, k)
    return factors


def _robustness_runs(module, nominal, rig_setup: StudySetup, start, repeats: int, seed: int):
    u_max = nominal.u_max
    rng_seeds = np.random.SeedSequence(seed)
    factors = robustness_factors(module, rig_setup)
    duration = rig_setup.duration
    hinges = [j.name for j in module.RIG.pendulum_joints]
    runs = []
    for factor, values in factors.items():
        for value in values:
            for repeat in range(repeats):
                child = int(rng_seeds.spawn(1)[0].generate_state(1)[0])
                run = {"start": tuple(start), "seed": child}
                if factor in rig_setup.model_factors:
                    run["params"] = ((factor, float(getattr(nominal, factor)) * float(value)),)
                elif factor == "measurement_noise":
                    run["noise_counts"] = float(value)
                elif factor == "input_noise":
                    run["input_noise"] = float(value) * u_max
                elif factor == "input_delay":
                    run["delay"] = int(value)
                elif factor == "encoder_resolution":
                    run["params"] = _coarser(nominal, rig_setup.encoder_factors, float(value))
                else:  # random kicks on the pendulum joints at random times
                    rng = np.random.default_rng(child)
                    run["kicks"] = tuple(
                        (
                            str(rng.choice(hinges)),
                            float(rng.uniform(0.5, duration - rig_setup.hold - 0.5)),
                            float(value * rng.choice([-1.0, 1.0])),
                            KICK_DURATION,
                        )
                        for _ in range(KICKS_PER_RUN)
                    )
                label = (("factor", factor), ("value", float(value)), ("repeat", repeat))
                runs.append(RunSpec(**run, label=label))
    return runs, {name: values.tolist() for name, values in factors.items()}


def _perturbed_runs(module, nominal, rig_setup: StudySetup, start, n: int, seed: int):
    # every model factor scaled at once, uniformly in ±PERTURBED_SPREAD; noisy readings, a
    # late input
    rng = np.random.default_rng(seed)
    seeds = np.random.SeedSequence(seed).generate_state(n)
    runs = []
    for trial in range(n):
        scales = rng.uniform(
            1 - PERTURBED_SPREAD, 1 + PERTURBED_SPREAD, len(rig_setup.model_factors)
        )
        params = tuple(
            (name, float(getattr(nominal, name)) * float(scale))
            for name, scale in zip(rig_setup.model_factors, scales, strict=True)
        )
        label = (
            ("trial", trial),
            *((name, float(v)) for name, v in zip(rig_setup.model_factors, scales, strict=True)),
        )
        runs.append(
            RunSpec(
                start=tuple(start),
                params=params,
                noise_counts=PERTURBED_NOISE_COUNTS,
                delay=PERTURBED_DELAY,
                seed=int(seeds[trial]),
                label=label,
            )
        )
    axes = {
        "factors": list(rig_setup.model_factors),
        "spread": PERTURBED_SPREAD,
        "noise_counts": PERTURBED_NOISE_COUNTS,
        "delay": PERTURBED_DELAY,
    }
    return runs, axes


def _coarser(nominal, names: Sequence[str], factor: float):
    # encoder counts divided by ``factor`` (at least one), steps multiplied by it
    changes = []
    for name in names:
        value = getattr(nominal, name)
        if isinstance(value, int):
            changes.append((name, max(1, round(value / factor))))
        else:
            changes.append((name, float(value) * factor))
    return tuple(changes)


def _trial_runs(rig_setup: StudySetup, names, target, per_size: int, seed: int):
    sizes = np.linspace(*rig_setup.sizes, TRIAL_SIZES)
    columns = [names.index(s) for s in rig_setup.perturbed]
    rng = np.random.default_rng(seed)
    runs = []
    for size in sizes:
        for trial in range(per_size):
            start = np.array(target, dtype=float)
            start[columns] += rng.uniform(-size, size, len(columns))
            label = (("size", float(size)), ("trial", trial))
            runs.append(RunSpec(start=tuple(start), label=label))
    return runs, {"size": sizes.tolist(), "perturbed": list(rig_setup.perturbed)}


@lru_cache(maxsize=16)
def _law(system: str, design: str, base: tuple = ()):
    from pendsim.designs import runnable_law

    params = systems.get(system).Params().replace(**dict(base)) if base else None
    return runnable_law(system, design, params)


@lru_cache(maxsize=256)
def _model(system: str, base: tuple, params: tuple):
    module = systems.get(system)
    return systems.physics_model(
        module, module.Params().replace(**dict(base)).replace(**dict(params))
    )


def run_chunk(chunk: Chunk, *, threads: int | None = None) -> list[dict]:
    """The outcomes of one chunk's runs, in order: a pure function of ``chunk`` (what any
    Dask worker computes, and what this process computes alone)."""
    from pendsim.simulate import Criteria, Disturbance, Runs, simulate_batch

    module = systems.get(chunk.system)
    law = _law(chunk.system, chunk.design, chunk.base)
    models = [_model(chunk.system, chunk.base, run.params) for run in chunk.runs]
    steps = np.array(
        [[m.numeric(f"{s}_resolution").data[0] for s in law.signals.outputs] for m in models]
    )
    runs = Runs.of(
        models,
        [module.from_report(run.start) for run in chunk.runs],
        noise_std=np.array([run.noise_counts for run in chunk.runs])[:, None] * steps,
        delay_samples=[run.delay for run in chunk.runs],
        input_noise_std=[run.input_noise for run in chunk.runs],
        seeds=[run.seed for run in chunk.runs],
        disturbances=[tuple(Disturbance(*kick) for kick in run.kicks) for run in chunk.runs],
    )
    criteria = Criteria(
        target=systems.equilibrium_state(module, chunk.equilibrium, model=models[0]),
        joints=tuple(j.name for j in module.RIG.pendulum_joints),
        settle_band=chunk.settle_band,
        fail_band=chunk.fail_band,
    )
    result = simulate_batch(runs, law, duration=chunk.duration, criteria=criteria, threads=threads)
    deadline = chunk.duration - chunk.hold
    outcomes = []
    for i in range(runs.n):
        settled = result.settling_time[i]
        success = bool(result.status[i] == "ran" and np.isfinite(settled) and settled <= deadline)
        outcomes.append(
            {
                "status": str(result.status[i]),
                "stop_time": float(result.stop_time[i]),
                "settling_time": float(settled),
                "final_error": float(result.final_error[i]),
                "peak_input": float(result.peak_input[i]),
                "saturated_samples": int(result.saturated[i]),
                "success": success,
            }
        )
    return outcomes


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
        return np.array([o["success"] for o in self.outcomes])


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
                client = own = connect(scheduler)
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


def wilson_interval(successes: int, trials: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of a success fraction (good at 0 and at 1 too)."""
    if trials == 0:
        return (math.nan, math.nan)
    p = successes / trials
    z2 = Z95**2
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = Z95 * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials**2)) / (1 + z2 / trials)
    return (max(0.0, centre - half), min(1.0, centre + half))


def linear_estimate(
    plan: StudyPlan, *, observer: bool = True
) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """The design's linear estimate of its region of attraction in the map's plane, as
    ``V(a, b) / c`` (inside where ≤ 1): the largest level set ``xᵀPx ≤ c`` of the linear loop
    (on the plant model the law was designed on, P from ``AᵀPA − P = −I``) inside which the
    input stays unsaturated.

    ``observer=True``: the law as it runs, its observer starting at the operating point
    (what the map simulates; a guaranteed under-estimate for the linear model).
    ``observer=False``: the textbook estimate of the state feedback alone, ``u = −K·x`` on
    the true state. None for a law with no linear model (a swing-up switch), or no state
    feedback (a PID) when ``observer=False``.
    """
    import scipy.linalg

    from controllers.laws import closed_loop_matrix

    module = systems.get(plan.system)
    linear = _law(plan.system, plan.design, plan.base).linear()
    plant = linear.design_model() if linear is not None else None
    if linear is None or plant is None:
        return None  # not linear (a swing-up), or no plant model to close the loop on (a PID)
    n, p = plant.A.shape[0], plant.C.shape[0]
    feedback = linear.state_feedback()
    if observer:
        ctrl = linear.linear_controller()
        loop = closed_loop_matrix(plant, ctrl)
        gain = np.hstack([ctrl.D[:, :p] @ plant.C, ctrl.C])[0]  # u − u_op on [x − x_op; z]
    elif feedback is not None:
        loop = feedback.loop(plant)
        gain = -feedback.K[0]
    else:
        return None
    if np.max(np.abs(np.linalg.eigvals(loop))) >= 1:
        return None
    p_matrix = scipy.linalg.solve_discrete_lyapunov(loop.T, np.eye(len(loop)))
    limit = float(linear.u_max) - float(plant.u_op[0])
    level = limit**2 / float(gain @ np.linalg.solve(p_matrix, gain))
    inverse = np.linalg.inv(module.RIG.report_map.matrix)
    names = module.RIG.report_map.state_names
    first, second = (names.index(s) for s in plan.axes if s in names)

    def value(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        report = np.zeros((*np.shape(a), len(names)))
        report[..., first], report[..., second] = a, b
        x = report @ inverse.T
        full = np.concatenate([x, np.zeros((*x.shape[:-1], len(loop) - n))], axis=-1)
        return np.einsum("...i,ij,...j->...", full, p_matrix, full) / level

    return value


def summarize(result: StudyResult) -> dict:
    """The study's figures as plain data (what ``summary.json`` holds)."""
    plan = result.plan
    success = result.success
    summary = {
        "system": plan.system,
        "design": plan.design,
        "study": plan.study,
        "seed": plan.seed,
        "params_changed": dict(plan.base),  # from the documented rig (a fitted set, --param)
        "runs": len(plan.runs),
        "where": result.where,
        "recomputed_chunks": result.recomputed,
        "seconds": round(result.seconds, 3),
        "runs_per_second": round(len(plan.runs) / result.seconds, 2) if result.seconds else None,
        "criterion": {
            "duration": plan.duration,
            "settle_band": plan.settle_band,
            "hold": plan.hold,
            "fail_band": plan.fail_band,
            "text": (
                "no divergence or end stop"
                + ("" if plan.fail_band is None else f" or joint beyond {plan.fail_band:.3g} rad")
                + f"; every pendulum joint within {plan.settle_band:g} rad of the target "
                f"({plan.equilibrium or systems.get(plan.system).RIG.default_equilibrium}) "
                f"over the last "
                f"{plan.hold:g} s of {plan.duration:g} s"
            ),
        },
        "success_fraction": float(success.mean()),
        "statuses": {
            s: int(sum(o["status"] == s for o in result.outcomes)) for s in _statuses(result)
        },
    }
    labels = [dict(run.label) for run in plan.runs]
    if plan.study == "roa":
        names = list(plan.axes)
        side = (len(plan.axes[names[0]]), len(plan.axes[names[1]]))
        summary["map"] = {
            "axes": plan.axes,
            "success": success.reshape(side[1], side[0]).astype(int).tolist(),
        }
        estimate = linear_estimate(plan)
        if estimate is not None:
            a, b = np.meshgrid(plan.axes[names[0]], plan.axes[names[1]])
            inside = estimate(a, b) <= 1
            summary["map"]["linear_estimate_inside"] = inside.astype(int).tolist()
            summary["map"]["linear_estimate_caught"] = (
                float(success.reshape(inside.shape)[inside].mean()) if inside.any() else None
            )
    elif plan.study == "robustness":
        per_factor = {}
        for factor, values in plan.axes.items():
            fractions = []
            for value in values:
                mine = [
                    o["success"]
                    for o, label in zip(result.outcomes, labels, strict=True)
                    if label["factor"] == factor and label["value"] == float(value)
                ]
                fractions.append(float(np.mean(mine)))
            per_factor[factor] = {
                "values": values,
                "unit": FACTOR_UNITS.get(factor, "× documented value"),
                "success_fraction": fractions,
            }
        summary["factors"] = per_factor
        summary["score"] = float(
            np.mean([f for v in per_factor.values() for f in v["success_fraction"]])
        )
    elif plan.study == "perturbed":
        wins = int(success.sum())
        low, high = wilson_interval(wins, len(success))
        summary["ci95"] = [low, high]
        summary["perturbation"] = (
            f"every one of {', '.join(plan.axes['factors'])} scaled at once, uniform in "
            f"±{plan.axes['spread']:.0%}; quantised encoders with {plan.axes['noise_counts']:g}"
            f" count of noise (σ); the input {plan.axes['delay']} sample late"
        )
        summary["runs_by_factor"] = {
            name: {
                "scales": [label[name] for label in labels],
                "success": [bool(o["success"]) for o in result.outcomes],
            }
            for name in plan.axes["factors"]
        }
    else:
        curve = []
        for size in plan.axes["size"]:
            mine = [
                o["success"]
                for o, label in zip(result.outcomes, labels, strict=True)
                if label["size"] == size
            ]
            low, high = wilson_interval(int(sum(mine)), len(mine))
            curve.append(
                {
                    "size": size,
                    "success_fraction": float(np.mean(mine)),
                    "ci95": [low, high],
                    "trials": len(mine),
                }
            )
        summary["curve"] = curve
        summary["perturbation"] = (
            f"each of {', '.join(plan.axes['perturbed'])} uniform in ±size about the target, "
            "the rest at the target, the observer at the operating point"
        )
        summary["curve_states"] = list(plan.axes["perturbed"])
        summary["size_at_70_percent"] = crossing(curve, 0.7)
    return summary


def _statuses(result: StudyResult) -> list[str]:
    from pendsim.simulate import STATUSES

    return list(STATUSES)


def crossing(curve: Sequence[dict], level: float) -> float | None:
    """The perturbation size at which the success curve first falls through ``level``
    (linear between the sizes tried); None if it never does."""
    for before, after in itertools.pairwise(curve):
        f0, f1 = before["success_fraction"], after["success_fraction"]
        if f0 >= level > f1:
            return before["size"] + (f0 - level) / (f0 - f1) * (after["size"] - before["size"])
    return None


def write_study(result: StudyResult, directory) -> dict[str, object]:
    """Write ``runs.csv`` (one row per run: what it varied, its outcome), ``summary.json`` and
    ``study.png`` into ``directory``, each atomically; returns the summary and the paths."""
    import csv
    import io
    import json
    from pathlib import Path

    from pendsim import plots
    from pendsim.files import write_text

    directory = Path(directory)
    summary = summarize(result)
    keys = list(dict(result.plan.runs[0].label)) if result.plan.runs else []
    outcome_keys = list(result.outcomes[0]) if result.outcomes else []
    table = io.StringIO()
    writer = csv.writer(table, lineterminator="\n")
    writer.writerow(["run", *keys, *outcome_keys])
    for index, (run, outcome) in enumerate(zip(result.plan.runs, result.outcomes, strict=True)):
        label = dict(run.label)
        writer.writerow([index, *(label[k] for k in keys), *(outcome[k] for k in outcome_keys)])
    paths = {
        "csv": write_text(directory / "runs.csv", table.getvalue()),
        "json": write_text(directory / "summary.json", json.dumps(summary, indent=1) + "\n"),
    }
    estimates = {}
    if result.plan.study == "roa":
        estimates = {
            "linear estimate, the law as it runs": linear_estimate(result.plan),
            "linear estimate, state feedback alone": linear_estimate(result.plan, observer=False),
        }
    paths["png"] = plots.plot_study(summary, directory / "study.png", estimates=estimates)
    return {"summary": summary, **paths}
