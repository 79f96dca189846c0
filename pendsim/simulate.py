"""The sampled-data closed loop, for one run or thousands: MuJoCo every physics step, the law
(any :class:`controllers.laws.Law`) every ``dt``.

Each sample the law sees what the rig's encoders give at that instant: each joint position
rounded to a whole count (the resolution in the model's ``<sensor>_resolution`` numerics),
optional Gaussian noise, and a delay of whole samples. Its output, plus any input noise, is
clipped to the actuator's ``ctrlrange`` and held (ZOH) over the physics steps until the next
sample. Disturbances add a generalised force on a named joint over a time window.

:func:`simulate_batch` advances ``N`` runs together — different starts, models (parameter
draws), noise seeds, sensing, disturbances — with the law stepped on all of them at once in
numpy and the physics of one control period advanced for all of them by ``mujoco.rollout``
(multithreaded C) with the input held and the state carried between calls. Runs that diverge,
reach an end stop or leave a stated band stop there, marked with why and when, and cost
nothing after. :func:`simulate` is the batch of one, stepped with ``mj_step`` on one
``MjData``; both do the same arithmetic, so a run gives the same trajectory, bit for bit,
alone or as a member of any batch (``tests/test_batch.py``). To keep that true at end stops,
where MuJoCo's constraint solver starts from a warm start that ``rollout`` does not return,
every control period starts from a zero warm start on both paths.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from controllers.angles import wrap_angle
from controllers.laws import Law, take_runs
from pendsim.encoders import resolutions
from pendsim.errors import InputError
from pendsim.mjstate import StateMap, steps_per_sample

# Why a run stopped: it ran to the end, its state became non-finite or faster than
# Criteria.max_speed, a cart reached an end stop, or a judged joint left Criteria.fail_band.
STATUSES = ("ran", "diverged", "end_stop", "left_band")
NOISE_BLOCK = 64  # samples of noise drawn at once per run (the same numbers as one at a time)
_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS
_CONTROL = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED


@dataclass(frozen=True)
class Disturbance:
    """A generalised force ``value`` (N or N·m) on ``joint`` from ``time`` for ``duration`` s."""

    joint: str
    time: float
    value: float
    duration: float = 0.01


@dataclass(frozen=True, kw_only=True)
class Sensing:
    """How the controller sees the rig: readings rounded to encoder counts (``quantize``),
    Gaussian noise of standard deviation ``noise_std`` (per sensor, in the sensor's unit) added
    after rounding, and a delay of ``delay_samples`` whole samples."""

    quantize: bool = True
    noise_std: float | Sequence[float] = 0.0
    delay_samples: int = 0

    def __post_init__(self) -> None:
        if self.delay_samples < 0 or int(self.delay_samples) != self.delay_samples:
            raise InputError(f"delay_samples must be a whole number >= 0; got {self.delay_samples}")
        if np.any(np.asarray(self.noise_std) < 0):
            raise InputError(f"noise_std must be >= 0; got {self.noise_std}")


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
    ``disturbances``: a tuple of :class:`Disturbance` per run; ``quantize`` for all.
    """

    models: tuple[mujoco.MjModel, ...]
    x0: np.ndarray
    noise_std: np.ndarray
    delay_samples: np.ndarray
    input_noise_std: np.ndarray
    reference: np.ndarray
    seeds: np.ndarray
    disturbances: tuple[tuple[Disturbance, ...], ...]
    quantize: bool = True

    @classmethod
    def of(
        cls,
        models: mujoco.MjModel | Sequence[mujoco.MjModel],
        x0: Sequence[Sequence[float]] | np.ndarray,
        *,
        sensing: Sensing = Sensing(),
        noise_std=None,
        delay_samples=None,
        input_noise_std=0.0,
        reference=0.0,
        seeds=0,
        disturbances: Sequence[Disturbance] | Sequence[Sequence[Disturbance]] = (),
    ) -> Runs:
        """Runs from ``x0 (N, nx)``, everything else broadcast to them: ``models`` one or one
        per run, ``noise_std`` and ``delay_samples`` default to ``sensing``'s, ``seeds`` one
        (each run then gets ``seed + i``) or one per run, ``disturbances`` the same list for
        every run or a list per run."""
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
        if disturbances and isinstance(disturbances[0], Disturbance):
            per_run = (tuple(disturbances),) * n
        else:
            per_run = tuple(tuple(d) for d in disturbances) or ((),) * n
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
            quantize=sensing.quantize,
        )
        if len(runs.disturbances) != n:
            raise InputError(f"disturbances has {len(runs.disturbances)} lists; x0 gives {n} runs")
        if np.any(runs.noise_std < 0) or np.any(runs.input_noise_std < 0):
            raise InputError("noise_std and input_noise_std must be >= 0")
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


class _Noise:
    # Each run's own Gaussian stream, drawn in blocks (the same numbers as one draw a sample):
    # run i's stream is default_rng([seed_i, stream]).
    def __init__(self, seeds: np.ndarray, stream: int, width: int, scale: np.ndarray) -> None:
        self.generators = [np.random.default_rng([int(s), stream]) for s in seeds]
        self.width, self.scale = width, scale
        self.block, self.used = np.empty((len(seeds), 0, width)), 0

    def draw(self) -> np.ndarray:
        if self.used == self.block.shape[1]:
            self.block = np.stack(
                [g.standard_normal((NOISE_BLOCK, self.width)) for g in self.generators]
            )
            self.used = 0
        row = self.block[:, self.used]
        self.used += 1
        return self.scale * row

    def keep(self, rows: np.ndarray) -> None:
        self.generators = [self.generators[i] for i in rows]
        self.block, self.scale = self.block[rows], self.scale[rows]


class _StepPhysics:
    # One MjData per run, stepped with mj_step: the batch of one's physics.
    def __init__(self, models, x0: np.ndarray, names: StateMap) -> None:
        self.models = list(models)
        self.datas = [mujoco.MjData(m) for m in self.models]
        self.names = names
        for model, data, x in zip(self.models, self.datas, x0, strict=True):
            names.set(data, x, np.zeros(len(names.input_names)))
            mujoco.mj_forward(model, data)

    @property
    def time(self) -> float:
        return float(self.datas[0].time)

    def states(self) -> np.ndarray:
        if len(self.datas) == 1:
            return self.names.get(self.datas[0])[None]
        return np.array([self.names.get(d) for d in self.datas])

    def advance(self, u: np.ndarray, n_steps: int, forces: np.ndarray | None) -> None:
        for i, (model, data) in enumerate(zip(self.models, self.datas, strict=True)):
            self.names.set_input(data, u[i])
            data.qacc_warmstart[:] = 0.0  # as every rollout period starts (module docstring)
            if forces is None:
                mujoco.mj_step(model, data, n_steps)
            else:
                for j in range(n_steps):
                    data.qfrc_applied[:] = forces[i, j]
                    mujoco.mj_step(model, data)

    def keep(self, rows: np.ndarray) -> None:
        self.models = [self.models[i] for i in rows]
        self.datas = [self.datas[i] for i in rows]

    def close(self) -> None:
        pass


class _RolloutPhysics:
    # Full-physics states of every run, advanced one control period per rollout call.
    def __init__(self, models, x0: np.ndarray, names: StateMap, threads: int) -> None:
        self.models = list(models)
        model = self.models[0]
        self.nstate = mujoco.mj_stateSize(model, _FULL)
        self.columns = names.state_columns(model)
        self.nu, self.nv = model.nu, model.nv
        self.state = np.empty((len(x0), self.nstate))
        for i, x in enumerate(x0):
            data = mujoco.MjData(self.models[i])
            names.set(data, x, np.zeros(self.nu))
            mujoco.mj_getState(self.models[i], data, self.state[i], _FULL)
        self.pool = mj_rollout.Rollout(nthread=threads)
        self.datas = [mujoco.MjData(model) for _ in range(max(threads, 1))]

    @property
    def time(self) -> float:
        return float(self.state[0, 0])

    def states(self) -> np.ndarray:
        return self.state[:, self.columns]

    def advance(self, u: np.ndarray, n_steps: int, forces: np.ndarray | None) -> None:
        n = len(self.state)
        control = np.zeros((n, n_steps, self.nu + self.nv))
        control[:, :, : self.nu] = u[:, None, :]
        if forces is not None:
            control[:, :, self.nu :] = forces
        self._rollout(control)

    def run_held(self, u: np.ndarray, n_steps: int) -> np.ndarray:
        """Open loop in one rollout call: the input ``u[:, k]`` (``(runs, periods, nu)``) held
        over period k of ``n_steps``; the states ``[qpos; qvel]`` at the end of each period,
        ``(runs, periods, 2·nv)``."""
        control = np.zeros((len(self.state), u.shape[1] * n_steps, self.nu + self.nv))
        control[:, :, : self.nu] = np.repeat(u, n_steps, axis=1)
        out = self._rollout(control)
        return out[:, n_steps - 1 :: n_steps][:, :, self.columns]

    def _rollout(self, control: np.ndarray) -> np.ndarray:
        # every run from its state through ``control`` (inputs, then generalised forces per
        # physics step), from a zero warm start; the full-physics state after each step
        n, n_steps = control.shape[:2]
        out = np.empty((n, n_steps, self.nstate))
        self.pool.rollout(
            self.models,
            self.datas,
            self.state,
            control,
            control_spec=_CONTROL,
            nstep=n_steps,
            initial_warmstart=np.zeros((n, self.nv)),
            state=out,
            sensordata=np.empty((n, n_steps, self.models[0].nsensordata)),
            skip_checks=True,
        )
        self.state = out[:, -1].copy()
        return out

    def keep(self, rows: np.ndarray) -> None:
        self.models = [self.models[i] for i in rows]
        self.state = self.state[rows]

    def close(self) -> None:
        self.pool.close()


def _check(models, law: Law, names: StateMap) -> None:
    signals = law.signals
    missing = sorted(set(signals.outputs) - set(names.output_names))
    if missing or tuple(signals.inputs) != names.input_names:
        raise InputError(
            f"the law reads {signals.outputs} and drives {signals.inputs}; the model has "
            f"sensors {names.output_names} and actuators {names.input_names}"
        )
    first = models[0]
    for model in set(models) - {first}:
        if StateMap.of(model).state_names != names.state_names or (
            model.opt.timestep != first.opt.timestep
        ):
            raise InputError("every run's model must have the same joints and timestep")
    for sensor in signals.outputs:
        if first.sensor(sensor).type[0] != mujoco.mjtSensor.mjSENS_JOINTPOS:
            raise InputError(
                f"sensor {sensor!r} is not an encoder (jointpos); the runner reads only those"
            )


def _threads(threads: int | None) -> int:
    if threads is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1
    if int(threads) != threads or threads < 1:
        raise InputError(f"threads must be a whole number >= 1; got {threads}")
    return int(threads)


def _forces(pushes, t: float, h: float, n_steps: int, nv: int) -> np.ndarray:
    # the generalised forces on each running run during each physics step of this period
    forces = np.zeros((len(pushes), n_steps, nv))
    for row, run in enumerate(pushes):
        for j in range(n_steps):
            now = t + j * h
            for dof, d in run:
                if d.time <= now < d.time + d.duration:
                    forces[row, j, dof] += d.value
    return forces


class _Judge:
    # Settling, final error and the early stops, updated each sample on the running runs
    # (rows of the arrays below follow the running runs, compacted as runs stop).
    def __init__(self, criteria: Criteria, models, names: StateMap) -> None:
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
        self.target, self.ends = self.target[rows], self.ends[rows]
        self.settled, self.error = self.settled[rows], self.error[rows]


def _can_constrain(model: mujoco.MjModel) -> bool:
    # Whether MuJoCo's constraint solver (the only user of the warm start) can ever run: a
    # limited joint or tendon, contacts, equality constraints or dry friction.
    contact_off = bool(model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return bool(
        model.jnt_limited.any()
        or (model.ntendon and model.tendon_limited.any())
        or not contact_off
        or model.neq
        or model.dof_frictionloss.any()
        or (model.ntendon and model.tendon_frictionloss.any())
    )


def _run_one(
    runs: Runs,
    law: Law,
    *,
    names: StateMap,
    read: np.ndarray,
    steps: np.ndarray,
    n_samples: int,
    n_steps: int,
    record: int | None,
    reference: Callable[[float], float] | None,
    input_offset: Callable[[float], float] | None,
):
    # The batch of one, in Python floats between mj_step calls: the same IEEE operations, in
    # the same order, as the batched loop performs on its columns (np.rint and round() both
    # round half to even), so the numbers are the same; only the overhead is smaller.
    model = runs.models[0]
    data = mujoco.MjData(model)
    names.set(data, runs.x0[0], np.zeros(len(names.input_names)))
    mujoco.mj_forward(model, data)
    qpos, qvel, ctrl = data.qpos, data.qvel, data.ctrl
    warm, applied = data.qacc_warmstart, data.qfrc_applied
    q_at, v_at = names.addresses()
    sensor_at = [int(q_at[i]) for i in read]
    q_at, v_at = [int(a) for a in q_at], [int(a) for a in v_at]
    count = [float(v) for v in steps[0]]
    encoders = list(zip(sensor_at, count, strict=True))
    low, high = (float(v) for v in model.actuator_ctrlrange[0])
    h = model.opt.timestep
    noise = _Noise(runs.seeds, 0, len(read), runs.noise_std) if runs.noise_std.any() else None
    jitter = (
        _Noise(runs.seeds, 1, 1, runs.input_noise_std[:, None])
        if runs.input_noise_std.any()
        else None
    )
    delay = int(runs.delay_samples[0])
    pending: deque = deque()
    pushes = [(int(model.joint(d.joint).dofadr[0]), d) for d in runs.disturbances[0]]
    r_const = float(runs.reference[0])
    state = law.initial_state()
    linear = law.linear()  # a linear law's sample runs on Python floats
    floats = linear.sample().step_floats if linear is not None else None
    if floats is not None:
        state = np.asarray(state, dtype=float).tolist()
    rows, peak, saturated = [], 0.0, 0
    in_order = q_at == list(range(model.nq)) and v_at == list(range(model.nv))
    constrained = _can_constrain(model)
    step = mujoco.mj_step
    at_limit = high * (1 - 1e-12)  # asked for the whole authority (to rounding)
    quantize, timed = runs.quantize, reference is not None or input_offset is not None
    u = r = 0.0
    for k in range(n_samples + 1):
        t = data.time
        q = qpos.tolist()
        # encoder counts (round() like np.rint rounds half to even)
        y = [c * round(q[a] / c) for a, c in encoders] if quantize else [q[a] for a in sensor_at]
        if noise is not None:
            y = [v + e for v, e in zip(y, noise.draw()[0].tolist(), strict=True)]
        if delay:
            pending.append(y)
            y = pending.popleft() if len(pending) > delay else pending[0]
        r = r_const if reference is None else float(reference(t))
        if floats is not None:
            state, u_list, estimate = floats(state, y, r)
            u_law = u_list[0]
        else:
            state, u_cmd, estimate = law.step(state, np.array(y), r)
            u_law, estimate = float(u_cmd[0]), estimate.tolist()
        u = u_law if not timed or input_offset is None else u_law + float(input_offset(t))
        if jitter is not None:
            u = u + float(jitter.draw()[0, 0])
        u = min(max(u, low), high)
        peak = max(peak, abs(u))
        saturated += abs(u_law) >= at_limit
        if record is not None and k % record == 0:
            x = q + qvel.tolist() if in_order else [q[a] for a in q_at] + [qvel[a] for a in v_at]
            rows.append([t, *x, *y, *estimate, r, u_law, u])
        if k == n_samples:
            break
        ctrl[0] = u
        if constrained:
            warm.fill(0.0)  # as every rollout period starts (module docstring)
        if pushes:
            for j in range(n_steps):
                now = t + j * h
                applied[:] = 0.0
                for dof, d in pushes:
                    if d.time <= now < d.time + d.duration:
                        applied[dof] += d.value
                mujoco.mj_step(model, data)
            applied[:] = 0.0
        else:
            step(model, data, n_steps)
    final = names.get(data)
    return rows, peak, saturated, final


def simulate_batch(
    runs: Runs,
    law: Law,
    *,
    duration: float,
    criteria: Criteria | None = None,
    record: int | None = None,
    threads: int | None = None,
    reference: Callable[[float], float] | None = None,
    input_offset: Callable[[float], float] | None = None,
) -> BatchResult:
    """Run ``law`` in closed loop on every run of ``runs`` for ``duration`` s.

    Args:
        criteria: how the runs are judged and when they stop early (None: no stops, no
            settling times).
        record: keep every ``record``-th sample of every run (None: outcomes only, memory
            O(N) however long the runs).
        threads: rollout threads (default: the cores this process may use); a batch of one
            is stepped with ``mj_step`` instead, which gives the same numbers.
        reference, input_offset: functions of time, overriding ``runs.reference`` and added
            to every run's input before clipping (an input step, say).

    Raises:
        InputError: a non-positive duration or record, a law period that is not a whole
            number of physics steps, a law reading sensors or driving actuators the models
            lack, or a disturbance or criterion on a joint they lack.
    """
    if not np.isfinite(duration) or duration <= 0:
        raise InputError(f"duration must be a positive number of seconds; got {duration}")
    if record is not None and (int(record) != record or record < 1):
        raise InputError(f"record must be a whole number of samples >= 1; got {record}")
    models = runs.models
    names = StateMap.of(models[0])
    _check(models, law, names)
    n_steps = steps_per_sample(models[0], law.dt, name="the law's dt")
    h = models[0].opt.timestep
    joints = names.state_names[: len(names.state_names) // 2]
    unknown = sorted({d.joint for ds in runs.disturbances for d in ds} - set(joints))
    if unknown:
        raise InputError(
            f"disturbances name unknown joints {unknown}; the model has {', '.join(joints)}"
        )
    n = runs.n
    outputs = law.signals.outputs
    read = np.array(
        [joints.index(models[0].joint(models[0].sensor(s).objid[0]).name) for s in outputs]
    )
    steps = np.array([resolutions(m, outputs) for m in models])
    high = np.array([m.actuator_ctrlrange[0, 1] for m in models])[:, None]  # one actuator
    low = np.array([m.actuator_ctrlrange[0, 0] for m in models])[:, None]
    judge = _Judge(criteria, models, names) if criteria is not None else None
    reading_noise = (
        _Noise(runs.seeds, 0, len(outputs), runs.noise_std) if runs.noise_std.any() else None
    )
    input_noise = (
        _Noise(runs.seeds, 1, 1, runs.input_noise_std[:, None])
        if runs.input_noise_std.any()
        else None
    )
    delay = runs.delay_samples.copy()
    history = np.zeros((n, int(delay.max()) + 1, len(outputs))) if delay.any() else None
    refs = runs.reference.copy()
    dof = {j: models[0].joint(j).dofadr[0] for j in joints}
    pushes = [[(dof[d.joint], d) for d in ds] for ds in runs.disturbances]
    columns = (
        "time",
        *names.state_names,
        *outputs,
        *(f"{s}_hat" for s in law.signals.estimates),
        "r",
        "u_cmd",
        "u",
    )
    n_samples = round(duration / law.dt)
    rows = None
    if record is not None:
        rows = np.full((n, n_samples // record + 1, len(columns)), np.nan)
    if n == 1 and judge is None:
        one, peak_one, saturated_one, final_one = _run_one(
            runs,
            law,
            names=names,
            read=read,
            steps=steps,
            n_samples=n_samples,
            n_steps=n_steps,
            record=record,
            reference=reference,
            input_offset=input_offset,
        )
        return BatchResult(
            status=np.array(["ran"]),
            stop_time=np.array([np.nan]),
            final_state=final_one[None],
            settling_time=np.array([np.nan]),
            final_error=np.array([np.nan]),
            peak_input=np.array([peak_one]),
            saturated=np.array([int(saturated_one)]),
            state_names=names.state_names,
            columns=columns if record is not None else (),
            trajectories=np.array(one)[None] if record is not None else None,
        )
    alive = np.arange(n)  # the original index of each running run
    status = np.full(n, "ran", dtype=object)
    stop_time = np.full(n, np.nan)
    final = np.full((n, len(names.state_names)), np.nan)
    settling = np.full(n, np.nan)
    error = np.full(n, np.nan)
    peak = np.zeros(n)
    saturated = np.zeros(n, dtype=int)
    state = law.initial_state(n)
    physics = (
        _StepPhysics(models, runs.x0, names)
        if n == 1
        else _RolloutPhysics(models, runs.x0, names, _threads(threads))
    )
    try:
        for k in range(n_samples + 1):
            t = physics.time
            x = physics.states()
            y = x[:, read]
            if runs.quantize:
                y = steps * np.rint(y / steps)
            if reading_noise is not None:
                y = y + reading_noise.draw()
            if history is not None:
                if k == 0:  # before the first reading arrives the law sees it, held
                    history[:] = y[:, None]
                history = np.roll(history, 1, axis=1)
                history[:, 0] = y
                y = history[np.arange(len(alive)), delay]
            r = refs if reference is None else np.full(len(alive), float(reference(t)))
            state, u_cmd, estimate = law.step(state, y, r)
            u = u_cmd if input_offset is None else u_cmd + float(input_offset(t))
            if input_noise is not None:
                u = u + input_noise.draw()
            u = np.minimum(np.maximum(u, low), high)
            peak[alive] = np.maximum(peak[alive], np.abs(u[:, 0]))
            saturated[alive] += np.abs(u_cmd[:, 0]) >= high[:, 0] * (1 - 1e-12)
            if rows is not None and k % record == 0:
                rows[alive, k // record] = np.concatenate(
                    [np.full((len(alive), 1), t), x, y, estimate, r[:, None], u_cmd, u], axis=1
                )
            if judge is not None:
                reasons = judge.update(t, x)
                settling[alive], error[alive] = judge.settled, judge.error
                stopped = reasons != ""
                if stopped.any():
                    gone = alive[stopped]
                    status[gone], stop_time[gone] = reasons[stopped], t
                    final[gone] = x[stopped]
                    keep = np.flatnonzero(~stopped)
                    alive, x, u = alive[keep], x[keep], u[keep]
                    state = take_runs(state, keep)
                    steps, low, high = steps[keep], low[keep], high[keep]
                    refs, delay = refs[keep], delay[keep]
                    pushes = [pushes[i] for i in keep]
                    physics.keep(keep)
                    judge.keep(keep)
                    history = history[keep] if history is not None else None
                    for noise in (reading_noise, input_noise):
                        if noise is not None:
                            noise.keep(keep)
                    if not alive.size:
                        break
            if k == n_samples:
                final[alive] = x
                break
            forces = _forces(pushes, t, h, n_steps, len(dof)) if any(pushes) else None
            physics.advance(u, n_steps, forces)
    finally:
        physics.close()
    return BatchResult(
        status=status.astype(str),
        stop_time=stop_time,
        final_state=final,
        settling_time=settling,
        final_error=error,
        peak_input=peak,
        saturated=saturated,
        state_names=names.state_names,
        columns=columns if rows is not None else (),
        trajectories=rows,
    )


def simulate(
    model: mujoco.MjModel,
    law: Law,
    x0: Sequence[float],
    *,
    duration: float,
    sensing: Sensing = Sensing(),
    disturbances: Sequence[Disturbance] = (),
    reference: Callable[[float], float] | float = 0.0,
    input_disturbance: Callable[[float], float] | None = None,
    seed: int = 0,
) -> Trajectory:
    """Run ``law`` in closed loop on ``model`` from ``x0 = [qpos; qvel]`` for ``duration`` s;
    every sample recorded (the batch of one of :func:`simulate_batch`).

    ``reference`` is a constant or a function of time; ``input_disturbance(t)`` is added to the
    law's output before clipping (an input step, say). The same ``seed`` gives the same
    trajectory, bit for bit, and so does the same run inside any batch.
    """
    constant = 0.0 if callable(reference) else float(reference)
    runs = Runs.of(
        model,
        [np.asarray(x0, dtype=float)],
        sensing=sensing,
        reference=constant,
        seeds=[seed],
        disturbances=[tuple(disturbances)],
    )
    result = simulate_batch(
        runs,
        law,
        duration=duration,
        record=1,
        reference=reference if callable(reference) else None,
        input_offset=input_disturbance,
    )
    return result.trajectory(0)


def saturated_samples(trajectory: Trajectory, limit: float) -> np.ndarray:
    """The samples at which the law asked for its whole authority: ``|u_cmd| ≥ limit``
    (to rounding; a law clips its own output at its limit)."""
    return np.flatnonzero(np.abs(trajectory["u_cmd"]) >= limit * (1 - 1e-12))
