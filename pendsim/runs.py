"""What the sampled-data runner is given and what it gives back: the runs of a batch
(:class:`Runs`: starts, models, noise, delays, input noise, references, seeds, kicks), how they
are judged (:class:`Criteria`, :class:`Judge`), what corrupts their readings from sample to
sample (:class:`Noise`, :class:`Delay`), a run's recorded samples (:class:`Trajectory`) and
what each run did (:class:`BatchResult`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from controllers.angles import wrap_angle
from pendsim.declarations import Disturbance, Sensing
from pendsim.errors import InputError
from pendsim.mjstate import StateMap

# Why a run stopped: it ran to the end, its state became non-finite or faster than
# Criteria.max_speed, a cart reached an end stop, or a judged joint left Criteria.fail_band.
STATUSES = ("ran", "diverged", "end_stop", "left_band")
NOISE_BLOCK = 64  # samples of noise drawn at once per run (the same numbers as one at a time)
AT_LIMIT = 1 - 1e-12  # the law asked for its whole authority, to rounding


@dataclass(frozen=True)
class Trajectory:
    """One row per controller sample; ``columns`` names the columns of ``data``.

    Columns: ``time``; the true state by ``state_names`` (MuJoCo order); each sensor's
    measurement as ``<sensor>`` (what the law was given); the law's estimate as ``<state>_hat``
    for each state it estimates; ``r`` the reference; ``u_cmd`` the input the law asked for
    (within its own limit); ``u`` the input applied (after any input disturbance and noise,
    clipped to the actuator's range).
    """

    columns: tuple[str, ...]
    data: np.ndarray
    state_names: tuple[str, ...] = ()

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    @property
    def states(self) -> np.ndarray:
        """The true state, shape ``(nsample, nstate)``."""
        return np.column_stack([self[s] for s in self.state_names])


def saturated_samples(trajectory: Trajectory, limit: float) -> np.ndarray:
    """The samples at which the law asked for its whole authority: ``|u_cmd| ≥ limit``
    (to rounding; a law clips its own output at its limit)."""
    return np.flatnonzero(np.abs(trajectory["u_cmd"]) >= limit * AT_LIMIT)


def _per_run(value, n: int, tail: tuple[int, ...], name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    try:
        return np.array(np.broadcast_to(array, (n, *tail)))
    except ValueError:
        raise InputError(f"{name} has shape {array.shape}; expected {(n, *tail)} or less") from None


@dataclass(frozen=True, kw_only=True)
class Runs:
    """What differs between the ``N`` runs of a batch, one entry (or row) per run.

    ``models``: each run's compiled model (the same object may repeat; all share joints,
    sensors, actuators and timestep); ``x0 (N, nx)``: starts ``[qpos; qvel]``;
    ``noise_std (N, p)``; ``delay_samples (N,)``; ``input_noise_std (N,)`` (the input's unit);
    ``reference (N,)``; ``seeds (N,)``: each run's noise comes from its own seed only;
    ``disturbances``: a tuple of :class:`Disturbance` per run; ``input_response (N,)``: the
    first-order response ``k`` of the applied input to the clipped command,
    ``u_k = u_(k−1) + k·(u_cmd − u_(k−1))`` from 0 (1: none; above 1 it overshoots, past
    the range if need be); ``quantize`` for all.
    """

    models: tuple[mujoco.MjModel, ...]
    x0: np.ndarray
    noise_std: np.ndarray
    delay_samples: np.ndarray
    input_noise_std: np.ndarray
    reference: np.ndarray
    seeds: np.ndarray
    disturbances: tuple[tuple[Disturbance, ...], ...]
    input_response: np.ndarray = field(default_factory=lambda: np.ones(0))  # none: all 1
    quantize: bool = True

    def __post_init__(self) -> None:
        if self.input_response.size == 0:
            object.__setattr__(self, "input_response", np.ones(self.x0.shape[0]))

    @classmethod
    def of(
        cls,
        models: mujoco.MjModel | Sequence[mujoco.MjModel],
        x0: ArrayLike,
        *,
        sensing: Sensing | None = None,
        noise_std=None,
        delay_samples=None,
        input_noise_std=0.0,
        reference=0.0,
        seeds=0,
        disturbances: Sequence[Disturbance] | Sequence[Sequence[Disturbance]] = (),
        input_response=1.0,
    ) -> Runs:
        """Runs from ``x0 (N, nx)``, everything else broadcast to them: ``models`` one or one
        per run, ``noise_std`` and ``delay_samples`` default to ``sensing``'s, ``seeds`` one
        (each run then gets ``seed + i``) or one per run, ``disturbances`` the same list for
        every run or a list per run."""
        sensing = Sensing() if sensing is None else sensing
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        n = x0.shape[0]
        models = (models,) * n if isinstance(models, mujoco.MjModel) else tuple(models)
        if len(models) != n:
            raise InputError(f"models has {len(models)} entries; x0 gives {n} runs")
        p = models[0].nsensor
        noise = sensing.noise_std if noise_std is None else noise_std
        delay = sensing.delay_samples if delay_samples is None else delay_samples
        seeds = np.asarray(seeds, dtype=np.int64)
        seeds = seeds + np.arange(n) if seeds.ndim == 0 else seeds
        per_run: tuple[tuple[Disturbance, ...], ...]
        if all(isinstance(d, Disturbance) for d in disturbances):  # one list for every run
            per_run = (tuple(d for d in disturbances if isinstance(d, Disturbance)),) * n
        else:  # a list per run
            per_run = tuple(tuple(d) for d in disturbances if not isinstance(d, Disturbance))
        delays = _per_run(delay, n, (), "delay_samples")
        if np.any(delays < 0) or np.any(delays != np.round(delays)):
            raise InputError(f"delay_samples must be whole numbers >= 0; got {delay}")
        runs = cls(
            models=models,
            x0=x0,
            noise_std=_per_run(noise, n, (p,), "noise_std"),
            delay_samples=delays.astype(int),
            input_noise_std=_per_run(input_noise_std, n, (), "input_noise_std"),
            reference=_per_run(reference, n, (), "reference"),
            seeds=_per_run(seeds, n, (), "seeds").astype(np.int64),
            disturbances=per_run,
            input_response=_per_run(input_response, n, (), "input_response"),
            quantize=sensing.quantize,
        )
        if len(runs.disturbances) != n:
            raise InputError(f"disturbances has {len(runs.disturbances)} lists; x0 gives {n} runs")
        if np.any(runs.noise_std < 0) or np.any(runs.input_noise_std < 0):
            raise InputError("noise_std and input_noise_std must be >= 0")
        if not np.all(np.isfinite(runs.input_response) & (runs.input_response > 0)):
            raise InputError(f"input_response must be > 0 (1: none); got {input_response}")
        return runs

    @property
    def n(self) -> int:
        """How many runs."""
        return self.x0.shape[0]

    def take(self, rows: Sequence[int] | np.ndarray) -> Runs:
        """The runs ``rows`` (a chunk), in that order."""
        rows = np.asarray(rows, dtype=int)
        return Runs(
            models=tuple(self.models[i] for i in rows),
            x0=self.x0[rows],
            noise_std=self.noise_std[rows],
            delay_samples=self.delay_samples[rows],
            input_noise_std=self.input_noise_std[rows],
            reference=self.reference[rows],
            seeds=self.seeds[rows],
            disturbances=tuple(self.disturbances[i] for i in rows),
            input_response=self.input_response[rows],
            quantize=self.quantize,
        )


@dataclass(frozen=True, kw_only=True)
class Criteria:
    """How the runs are judged, and when one stops early.

    ``target``: the absolute MuJoCo state the runs aim for (``(nx,)``, or ``(N, nx)``);
    ``joints``: the joints whose positions judge a run (hinge deviations are taken modulo whole
    turns). A run has settled once all of them stay within ``settle_band`` (m or rad) of the
    target; it stops as ``left_band`` once any is farther than ``fail_band`` (None: never),
    as ``end_stop`` when a cart comes within ``end_stop_margin`` of the end of its joint's
    range, and as ``diverged`` when its state is not finite or a speed exceeds ``max_speed``.
    """

    target: np.ndarray
    joints: tuple[str, ...]
    settle_band: float
    fail_band: float | None = None
    end_stop_margin: float | None = 1e-3  # m; None: never stop at an end stop
    max_speed: float = 100.0  # rad/s or m/s


@dataclass(frozen=True)
class BatchResult:
    """What each run did, one entry (or row) per run, in the order of the :class:`Runs`.

    ``status``: one of :data:`STATUSES`; ``stop_time``: when it stopped (NaN if it ran to the
    end); ``final_state (N, nx)``: its last state; ``settling_time``: when the judged joints
    entered ``settle_band`` for good (NaN: not settled at its end; needs criteria);
    ``final_error``: the largest judged deviation at its end; ``peak_input``: the largest
    ``|u|`` applied; ``saturated``: samples at which the law asked for its whole authority.
    With recording, ``trajectories (N, nrecord, ncolumn)`` holds every ``record``-th sample
    (NaN after a run stopped) named by ``columns`` as in :class:`Trajectory`.
    """

    status: np.ndarray
    stop_time: np.ndarray
    final_state: np.ndarray
    settling_time: np.ndarray
    final_error: np.ndarray
    peak_input: np.ndarray
    saturated: np.ndarray
    state_names: tuple[str, ...]
    columns: tuple[str, ...] = ()
    trajectories: np.ndarray | None = None

    @property
    def succeeded(self) -> np.ndarray:
        """Ran to the end and settled (boolean per run)."""
        return (self.status == "ran") & np.isfinite(self.settling_time)

    def trajectory(self, i: int) -> Trajectory:
        """Run ``i``'s recorded samples as a :class:`Trajectory` (up to where it stopped)."""
        if self.trajectories is None:
            raise InputError("nothing was recorded; pass record=1 (or a decimation) to record")
        rows = self.trajectories[i]
        keep = np.isfinite(rows[:, 0])
        return Trajectory(columns=self.columns, data=rows[keep], state_names=self.state_names)


class Noise:
    """Each run's own Gaussian stream, drawn in blocks (the same numbers as one draw a
    sample): run i's stream is ``default_rng([seed_i, stream])``, scaled by its ``scale``."""

    def __init__(self, seeds: np.ndarray, stream: int, width: int, scale: np.ndarray) -> None:
        self.generators = [np.random.default_rng([int(s), stream]) for s in seeds]
        self.width, self.scale = width, scale
        self.block, self.used = np.empty((len(seeds), 0, width)), 0

    def draw(self) -> np.ndarray:
        """The next sample of every running run, ``(N, width)``."""
        if self.used == self.block.shape[1]:
            self.block = np.stack(
                [g.standard_normal((NOISE_BLOCK, self.width)) for g in self.generators]
            )
            self.used = 0
        row = self.block[:, self.used]
        self.used += 1
        return self.scale * row

    def keep(self, rows: np.ndarray) -> None:
        """Go on with the runs ``rows`` only."""
        self.generators = [self.generators[i] for i in rows]
        self.block, self.scale = self.block[rows], self.scale[rows]


class Judge:
    """Settling, final error and the early stops of :class:`Criteria`, judged each sample on
    the running runs' states ``x (N, nx)`` (its rows follow the running runs, compacted as
    runs stop)."""

    def __init__(self, criteria: Criteria, models, names: StateMap) -> None:
        """The criteria on runs of ``models`` (one per run), states by ``names``."""
        self.criteria = criteria
        n = len(models)
        joints = names.state_names[: len(names.state_names) // 2]
        unknown = sorted(set(criteria.joints) - set(joints))
        if unknown:
            raise InputError(f"criteria name unknown joints {unknown}; the model has {joints}")
        model = models[0]
        hinge = int(mujoco.mjtJoint.mjJNT_HINGE)
        self.columns = np.array([joints.index(j) for j in criteria.joints], dtype=int)
        self.hinge = np.array([model.joint(j).type[0] == hinge for j in criteria.joints])
        target = np.asarray(criteria.target, dtype=float)
        target = np.broadcast_to(target, (n, len(names.state_names)))
        self.target = target[:, self.columns].copy()
        slides = [
            i
            for i, j in enumerate(joints)
            if model.joint(j).type[0] != hinge and bool(model.joint(j).limited[0])
        ]
        self.slides = np.array(slides, dtype=int)
        self.ends = np.array([[m.joint(joints[i]).range[1] for i in slides] for m in models])
        self.settled = np.full(n, np.nan)  # time the judged joints last entered the band
        self.error = np.full(n, np.nan)

    def update(self, t: float, x: np.ndarray) -> np.ndarray:
        """Judge the running runs at time ``t``; returns each one's stop reason ('' to go on)."""
        c = self.criteria
        raw = x[:, self.columns] - self.target
        deviation = np.abs(np.where(self.hinge, wrap_angle(raw), raw))
        worst = deviation.max(axis=1) if deviation.shape[1] else np.zeros(len(x))
        self.error = worst
        inside = worst <= c.settle_band
        self.settled = np.where(inside, np.where(np.isnan(self.settled), t, self.settled), np.nan)
        reasons = np.full(len(x), "", dtype=object)
        if c.fail_band is not None:
            reasons[worst > c.fail_band] = "left_band"
        if c.end_stop_margin is not None and self.slides.size:
            at_end = np.abs(x[:, self.slides]) >= self.ends - c.end_stop_margin
            reasons[at_end.any(axis=1)] = "end_stop"
        half = x.shape[1] // 2
        wild = ~np.all(np.isfinite(x), axis=1) | np.any(np.abs(x[:, half:]) > c.max_speed, axis=1)
        reasons[wild] = "diverged"
        return reasons

    def keep(self, rows: np.ndarray) -> None:
        """Go on with the runs ``rows`` only."""
        self.target, self.ends = self.target[rows], self.ends[rows]
        self.settled, self.error = self.settled[rows], self.error[rows]


class Delay:
    """Readings held back a whole number of samples per run, keeping ``(N, d+1, p)`` of the
    last ones; before the first reading arrives a run sees it, held."""

    def __init__(self, delays: np.ndarray, p: int) -> None:
        self.delays = delays
        self.history = np.zeros((len(delays), int(delays.max()) + 1, p))
        self.started = False

    def push(self, y: np.ndarray) -> np.ndarray:
        """This sample's readings ``(N, p)`` in; each run's delayed ones out."""
        if not self.started:
            self.history[:] = y[:, None]
            self.started = True
        self.history = np.roll(self.history, 1, axis=1)
        self.history[:, 0] = y
        return self.history[np.arange(len(y)), self.delays]

    def keep(self, rows: np.ndarray) -> None:
        """Go on with the runs ``rows`` only."""
        self.delays, self.history = self.delays[rows], self.history[rows]


__all__ = [
    "AT_LIMIT",
    "STATUSES",
    "BatchResult",
    "Criteria",
    "Delay",
    "Judge",
    "Noise",
    "Runs",
    "Trajectory",
    "saturated_samples",
]
