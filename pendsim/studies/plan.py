"""A study before it runs: its runs as plain data, its success criterion, its chunks.

Each rig declares how its studies are set up (``RIG.study``: which plane the region of
attraction spans, what the trials perturb, which parameters the robustness study varies), and
each design what it is for (``RIG.design(name)``: the equilibrium it holds or reaches, where
its runs start, how long a swing-up needs). A design is judged at its goal; a swing-up starts
from its own equilibrium, so no joint of it is judged against ``fail_band`` and a run lasts
as long as the design declares.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

import pendsim.studies.realaigym as realaigym
from pendsim import rigs
from pendsim.declarations import DesignSpec, StudySetup
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.rig import Rig

STUDIES = ("roa", "robustness", "trials", "perturbed", "realaigym", "global")
FIXED_SIZE = ("realaigym",)  # studies whose runs are fixed by their definition: no --n
PERTURBED_SPREAD = 0.1  # ±10 % on every model factor at once
PERTURBED_NOISE_COUNTS = 0.5  # σ of the reading noise, encoder counts
PERTURBED_DELAY = 1  # samples of input delay
CHUNK = 64  # runs per chunk: enough to keep the runner's threads busy
ROBUSTNESS_VALUES = 21  # values per factor, as the RealAIGym leaderboard's criteria
MODEL_SPREAD = 0.3  # ±30 % on masses, lengths, friction and motor constants
KICK_DURATION = 0.01  # s, every random impulse of the robustness study
KICKS_PER_RUN = 3
TRIAL_SIZES = 11  # perturbation sizes the trials study tries
START_OFFSET = 0.05  # rad on every pendulum angle: where a design with no declared start starts
FACTOR_UNITS = {  # what the robustness factors' values count (model factors: × documented)
    "measurement_noise": "σ, encoder counts",
    "input_noise": "σ, × input limit",
    "input_delay": "samples",
    "encoder_resolution": "counts ÷",
    "impulses": "N·m (or N) for 10 ms, 3 kicks",
}

Changes = tuple[tuple[str, float | int | str], ...]  # Params changes, as plain data


@dataclass(frozen=True)
class RunSpec:
    """One run as plain data. ``start``: the report's state; ``params``: ``Params`` changes;
    ``noise_counts``: reading noise σ in counts of each encoder; ``reading_noise``:
    ``(sensor, σ)`` pairs in the sensors' units, on top; ``input_noise``: σ in the input's
    unit; ``input_response``: the applied input's first-order response k (1: none);
    ``delay``: samples; ``kicks``: ``(joint, time, value, duration[, shape])``, as
    :class:`pendsim.declarations.Disturbance` takes them; ``seed``; ``label``: what the
    study varied, for the table of runs."""

    start: tuple[float, ...]
    params: Changes = ()
    noise_counts: float = 0.0
    input_noise: float = 0.0
    delay: int = 0
    kicks: tuple[tuple, ...] = ()
    seed: int = 0
    label: Changes = ()
    reading_noise: tuple[tuple[str, float], ...] = ()
    input_response: float = 1.0
    resets: tuple[tuple[float, float, float], ...] = ()  # (start s, duration s, target)


@dataclass(frozen=True)
class Chunk:
    """A piece of a study: runs of one design on one rig (by name: a chunk is data a Dask
    worker receives), judged the same way."""

    rig: str
    design: str
    duration: float
    settle_band: float
    hold: float
    fail_band: float | None
    runs: tuple[RunSpec, ...]
    equilibrium: str
    base: Changes = ()  # the rig: Params changes
    # "settle": within settle_band of the target over the last hold s; "final": the final
    # state within ``tolerance`` of it (per MuJoCo state, hinge angles wrapped)
    # "uptime": the share of the run with the tip above ``height`` m over the first hinge,
    # the law interrupted by each run's ``resets``
    judge: str = "settle"
    tolerance: tuple[float, ...] = ()
    height: float = math.nan


@dataclass(frozen=True, kw_only=True)
class StudyPlan:
    """A study before it runs: its runs, its criterion and what it is about."""

    rig: str
    design: str
    study: str
    seed: int
    duration: float
    settle_band: float
    hold: float
    fail_band: float | None
    runs: tuple[RunSpec, ...]
    axes: dict  # what the runs span (the map's axes, the factors' values, the sizes)
    equilibrium: str  # the target: the design's goal
    # The rig the study is about, as changes to its documented Params (a fitted set): the
    # design is computed for it and every run's changes apply on top of it.
    base: Changes = ()
    judge: str = "settle"  # how a run succeeds (see Chunk)
    tolerance: tuple[float, ...] = ()
    height: float = math.nan

    def chunks(self, size: int = CHUNK) -> list[Chunk]:
        """The runs cut into chunks of ``size``, in order."""
        if int(size) != size or size < 1:
            raise InputError(f"chunk size must be a whole number of runs >= 1; got {size}")
        return [
            Chunk(
                rig=self.rig,
                design=self.design,
                duration=self.duration,
                settle_band=self.settle_band,
                hold=self.hold,
                fail_band=self.fail_band,
                equilibrium=self.equilibrium,
                base=self.base,
                judge=self.judge,
                tolerance=self.tolerance,
                height=self.height,
                runs=self.runs[i : i + int(size)],
            )
            for i in range(0, len(self.runs), int(size))
        ]


def design_start(rig: Rig, spec: DesignSpec) -> tuple[float, ...]:
    """Where a study's runs of ``spec`` start (report coordinates): a swing-up at its start
    equilibrium, a balance where it declares, else :data:`START_OFFSET` off its goal on every
    pendulum angle."""
    if isinstance(spec.start, str):
        return tuple(rig.to_report(rig.equilibrium_state(spec.start)))
    if spec.start is not None:
        return tuple(spec.start)
    start = rig.to_report(rig.equilibrium_state(spec.goal))
    names = rig.report_map.state_names
    for joint in rig.pendulum_joints:
        start[names.index(rig.report_angle(joint.name))] += START_OFFSET
    return tuple(start)


def plan_study(
    rig: str | Rig,
    design: str,
    study: str,
    *,
    n: int | None = None,
    seed: int = 0,
    duration: float | None = None,
    settle_band: float | None = None,
    span: tuple[float, float] | None = None,
    params: RigParams | None = None,
) -> StudyPlan:
    """The runs of ``study`` on ``rig``'s ``design``.

    ``n``: the map's points (``roa``: rounded up to an odd square, so the map is centred on
    the target; default 441), repeats per factor value (``robustness``, default 1), or runs
    per perturbation size (``trials``, default 100), or runs (``perturbed``, default 100).
    ``duration``, ``settle_band`` and the map's half-widths ``span`` change the rig's
    defaults. ``params``: the rig the study is about (default: documented), e.g. a fitted
    set; the design is computed for it.
    """
    rig = rigs.get(rig)
    if study not in STUDIES:
        raise InputError(f"unknown study {study!r}; expected one of: {', '.join(STUDIES)}")
    spec = rig.runnable(design)  # an unknown design fails here, naming the runnable ones
    base = changes(rig, params)
    nominal = rig.Params().replace(**dict(base))
    setup = rig.study
    swingup = spec.purpose == "swingup"
    if swingup and study in ("roa", "trials"):
        raise InputError(
            f"{design} swings up from {spec.start}: {study} perturbs starts about the target; "
            "use robustness or perturbed"
        )
    if swingup:  # from its start equilibrium: no joint starts inside the fail band
        setup = dataclasses.replace(
            setup, fail_band=None, duration=max(setup.duration, spec.duration or 0.0)
        )
    if n is not None and (int(n) != n or n < 1):
        raise InputError(f"n must be a whole number of runs >= 1; got {n}")
    if n is not None and study in FIXED_SIZE:
        raise InputError(
            f"the {study} study has a fixed size (its criteria's levels and repeats); "
            f"n is for {', '.join(s for s in STUDIES if s not in FIXED_SIZE)}"
        )
    if study in ("realaigym", "global"):  # the leaderboard's run: its length, from the start
        setup = dataclasses.replace(setup, fail_band=None)
        if duration is None and study == "global":
            duration = realaigym.GLOBAL_DURATION
        if duration is None:
            duration = max(realaigym.DURATION, spec.duration or 0.0)
    duration = setup.duration if duration is None else float(duration)
    band = setup.settle_band if settle_band is None else float(settle_band)
    if not (math.isfinite(duration) and duration > setup.hold):
        raise InputError(
            f"duration must be a finite number of seconds longer than the {setup.hold:g} s "
            f"hold; got {duration}"
        )
    if not (math.isfinite(band) and band > 0):
        raise InputError(f"settle_band must be a finite number > 0; got {band}")
    target = rig.to_report(rig.equilibrium_state(spec.goal))
    names = rig.report_map.state_names
    if span is not None:
        if len(span) != 2 or not all(h > 0 for h in span):
            raise InputError(f"span must be two half-widths > 0; got {span}")
        setup = dataclasses.replace(setup, span=(float(span[0]), float(span[1])))
    if study == "roa":
        runs, axes = _roa_runs(setup, names, target, 441 if n is None else int(n))
    elif study == "robustness":
        start = design_start(rig, spec)
        repeats = 1 if n is None else int(n)
        runs, axes = _robustness_runs(rig, nominal, setup, start, repeats, seed, duration)
    elif study == "trials":
        runs, axes = _trial_runs(setup, names, target, 100 if n is None else int(n), seed)
    elif study == "realaigym":
        start = design_start(rig, spec)
        found, axes = realaigym.runs(rig, spec, nominal, start, seed, duration)
        runs = [RunSpec(**run) for run in found]
    elif study == "global":
        start = design_start(rig, spec)
        runs, axes = _global_runs(rig, nominal, start, 10 if n is None else int(n), seed, duration)
    else:
        start = design_start(rig, spec)
        runs, axes = _perturbed_runs(nominal, setup, start, 100 if n is None else int(n), seed)
    judged = study == "realaigym"
    height = math.nan
    if study == "global":
        height = realaigym.height_threshold(rig, rig.physics_model(nominal), spec.goal)
    return StudyPlan(
        rig=rig.name,
        design=design,
        study=study,
        seed=seed,
        duration=duration,
        settle_band=band,
        hold=setup.hold,
        fail_band=setup.fail_band,
        runs=tuple(runs),
        axes=axes,
        equilibrium=spec.goal,
        base=base,
        judge="final" if judged else ("uptime" if study == "global" else "settle"),
        tolerance=tuple(realaigym.tolerance(rig, nominal)) if judged else (),
        height=height,
    )


def changes(rig: Rig, params: RigParams | None) -> Changes:
    """A parameter set as its changes from the documented one (hashable, plain data)."""
    if params is None:
        return ()
    documented = rig.Params()
    return tuple(
        (f.name, getattr(params, f.name))
        for f in params.fields()
        if getattr(params, f.name) != getattr(documented, f.name)
    )


def _roa_runs(setup: StudySetup, names, target, n: int):
    side = max(3, math.isqrt(n - 1) + 1)
    side += 1 - side % 2  # odd: the target itself is a grid point
    first, second = (names.index(s) for s in setup.plane)
    along = [np.linspace(-h, h, side) for h in setup.span]
    runs = []
    for b in along[1]:
        for a in along[0]:
            start = np.array(target, dtype=float)
            start[first] += a
            start[second] += b
            label = ((setup.plane[0], float(a)), (setup.plane[1], float(b)))
            runs.append(RunSpec(start=tuple(start), label=label))
    axes = {setup.plane[0]: along[0].tolist(), setup.plane[1]: along[1].tolist()}
    return runs, axes


def robustness_factors(setup: StudySetup) -> dict[str, np.ndarray]:
    """Each factor of the robustness study and its 21 values: model parameters as scales
    (0.7 … 1.3), ``measurement_noise`` in encoder counts, ``input_noise`` as a fraction of
    the input limit, ``input_delay`` in samples, ``encoder_resolution`` as the factor the
    counts are divided by (1 … 16), ``impulses`` in N·m or N."""
    k = ROBUSTNESS_VALUES
    factors = {
        name: np.linspace(1 - MODEL_SPREAD, 1 + MODEL_SPREAD, k) for name in setup.model_factors
    }
    factors["measurement_noise"] = np.linspace(0.0, setup.noise_counts, k)
    factors["input_noise"] = np.linspace(0.0, 0.2, k)
    factors["input_delay"] = np.round(np.linspace(0, setup.delay, k)).astype(int)
    factors["encoder_resolution"] = 2.0 ** np.linspace(0.0, 4.0, k)
    factors["impulses"] = np.linspace(0.0, setup.impulse, k)
    return factors


def _robustness_runs(
    rig: Rig, nominal, setup: StudySetup, start, repeats: int, seed: int, duration: float
):
    u_max = nominal.u_max
    rng_seeds = np.random.SeedSequence(seed)
    factors = robustness_factors(setup)
    hinges = [j.name for j in rig.pendulum_joints]
    runs = []
    for factor, values in factors.items():
        for value in values:
            for repeat in range(repeats):
                child = int(rng_seeds.spawn(1)[0].generate_state(1)[0])
                run: dict = {"start": tuple(start), "seed": child}
                if factor in setup.model_factors:
                    run["params"] = ((factor, float(getattr(nominal, factor)) * float(value)),)
                elif factor == "measurement_noise":
                    run["noise_counts"] = float(value)
                elif factor == "input_noise":
                    run["input_noise"] = float(value) * u_max
                elif factor == "input_delay":
                    run["delay"] = int(value)
                elif factor == "encoder_resolution":
                    run["params"] = _coarser(nominal, setup.encoder_factors, float(value))
                else:  # random kicks on the pendulum joints at random times
                    rng = np.random.default_rng(child)
                    run["kicks"] = tuple(
                        (
                            str(rng.choice(hinges)),
                            float(rng.uniform(0.5, duration - setup.hold - 0.5)),
                            float(value * rng.choice([-1.0, 1.0])),
                            KICK_DURATION,
                        )
                        for _ in range(KICKS_PER_RUN)
                    )
                label = (("factor", factor), ("value", float(value)), ("repeat", repeat))
                runs.append(RunSpec(**run, label=label))
    return runs, {name: values.tolist() for name, values in factors.items()}


def _perturbed_runs(nominal, setup: StudySetup, start, n: int, seed: int):
    # every model factor scaled at once, uniformly in ±PERTURBED_SPREAD; noisy readings, a
    # late input
    rng = np.random.default_rng(seed)
    seeds = np.random.SeedSequence(seed).generate_state(n)
    runs = []
    for trial in range(n):
        scales = rng.uniform(1 - PERTURBED_SPREAD, 1 + PERTURBED_SPREAD, len(setup.model_factors))
        params = tuple(
            (name, float(getattr(nominal, name)) * float(scale))
            for name, scale in zip(setup.model_factors, scales, strict=True)
        )
        label = (
            ("trial", trial),
            *((name, float(v)) for name, v in zip(setup.model_factors, scales, strict=True)),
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
        "factors": list(setup.model_factors),
        "spread": PERTURBED_SPREAD,
        "noise_counts": PERTURBED_NOISE_COUNTS,
        "delay": PERTURBED_DELAY,
    }
    return runs, axes


def _global_runs(rig: Rig, nominal, start, n: int, seed: int, duration: float):
    # the ICRA 2025 test: each run its own random resets (instants spread evenly, jittered,
    # each a short PID drive of the driven joint to a random position)
    rng = np.random.default_rng(seed)
    seeds = np.random.SeedSequence(seed).generate_state(n)
    spread = None if rig.joint(rig.actuated).kind == "hinge" else rig.rail_half_length(nominal) / 2
    runs = []
    for trial in range(n):
        resets = realaigym.reset_schedule(rng, spread=spread, duration=duration)
        label = (("trial", trial),)
        runs.append(RunSpec(start=tuple(start), seed=int(seeds[trial]), label=label, resets=resets))
    axes = {
        "resets": realaigym.RESETS,
        "duration": duration,
        "pid": list(realaigym.reset_gains(nominal)),
    }
    return runs, axes


def _coarser(nominal, names: Sequence[str], factor: float) -> Changes:
    # encoder counts divided by ``factor`` (at least one), steps multiplied by it
    found: list[tuple[str, float | int | str]] = []
    for name in names:
        value = getattr(nominal, name)
        if isinstance(value, int):
            found.append((name, max(1, round(value / factor))))
        else:
            found.append((name, float(value) * factor))
    return tuple(found)


def _trial_runs(setup: StudySetup, names, target, per_size: int, seed: int):
    sizes = np.linspace(*setup.sizes, TRIAL_SIZES)
    columns = [names.index(s) for s in setup.perturbed]
    rng = np.random.default_rng(seed)
    runs = []
    for size in sizes:
        for trial in range(per_size):
            start = np.array(target, dtype=float)
            start[columns] += rng.uniform(-size, size, len(columns))
            label = (("size", float(size)), ("trial", trial))
            runs.append(RunSpec(start=tuple(start), label=label))
    return runs, {"size": sizes.tolist(), "perturbed": list(setup.perturbed)}


__all__ = [
    "CHUNK",
    "FACTOR_UNITS",
    "PERTURBED_SPREAD",
    "STUDIES",
    "TRIAL_SIZES",
    "Chunk",
    "RunSpec",
    "StudyPlan",
    "changes",
    "design_start",
    "plan_study",
    "robustness_factors",
]
