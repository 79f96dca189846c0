"""The sampled-data closed loop, for one run or thousands: MuJoCo every physics step, the law
(any :class:`controllers.laws.Law`) every ``dt``.

Each sample the law sees what the rig's encoders give at that instant: each joint position
rounded to a whole count (the resolution in the model's ``<sensor>_resolution`` numerics),
optional Gaussian noise, and a delay of whole samples. Its output, plus any input noise, is
clipped to the actuator's ``ctrlrange`` and held (ZOH) over the physics steps until the next
sample (a law that declares its input late, :class:`controllers.laws.LateInput`, has the
previous one held until then). Disturbances add a generalised force on a named joint over a
time window.

:func:`simulate_batch` advances ``N`` runs together — different starts, models (parameter
draws), noise seeds, sensing, disturbances — with the law stepped on all of them at once in
numpy and the physics of one control period advanced for all of them by ``mujoco.rollout``
(:class:`pendsim.physics.RolloutPhysics`). Runs that diverge, reach an end stop or leave a
stated band stop there, marked with why and when, and cost nothing after. :func:`simulate`
is the batch of one.

There is one loop (:func:`_loop`) for both. It carries every per-run value in *lanes*: one
entry per state, sensor or input, each a Python float for one run and a numpy column ``(N,)``
for a batch. The loop's arithmetic is written once with operators and a few functions bound
to the lanes' kind (``round``/``np.rint``, ``min``/``np.minimum``, …), which perform the same
IEEE operations in the same order on both, so a run gives the same trajectory, bit for bit,
alone or as a member of any batch (``tests/test_batch.py``); one run just pays for floats
instead of numpy calls. A linear law's one run steps its sample on floats (``law.linear()``);
at end stops, where MuJoCo's constraint solver starts from a warm start that ``rollout`` does
not return, every control period starts from a zero warm start on both back-ends.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from controllers.laws import LateInput, Law, take_runs
from pendsim.declarations import Disturbance, Sensing
from pendsim.encoders import resolutions
from pendsim.errors import InputError
from pendsim.lanes import Lanes
from pendsim.loads import actuated_dof, atan_friction, input_gain, period_forces
from pendsim.mjstate import StateMap, steps_per_sample
from pendsim.physics import RolloutPhysics, StepPhysics, advance_late
from pendsim.physics import threads as physics_threads
from pendsim.runs import (
    AT_LIMIT,
    STATUSES,
    BatchResult,
    Criteria,
    Delay,
    Judge,
    Noise,
    Runs,
    Trajectory,
    saturated_samples,
)

READABLE = (int(mujoco.mjtSensor.mjSENS_JOINTPOS), int(mujoco.mjtSensor.mjSENS_JOINTVEL))


def _state_index(model: mujoco.MjModel, sensor: str, joints: Sequence[str]) -> int:
    # where a sensor's joint position (jointpos) or velocity (jointvel) sits in [qpos; qvel]
    found = model.sensor(sensor)
    at = joints.index(model.joint(found.objid[0]).name)
    return at + len(joints) if int(found.type[0]) == int(mujoco.mjtSensor.mjSENS_JOINTVEL) else at


def _clip_float(u: float, low: float, high: float) -> float:
    return min(max(u, low), high)


def _clip_columns(u: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    return np.minimum(np.maximum(u, low), high)


def _stepper(law: Law, one: bool) -> Callable:
    # the law's sample on lanes: (state, y lanes, r) → (state, u lanes, estimate)
    if one:
        linear = law.linear()
        if linear is not None:  # its sample on Python floats: the same numbers
            return linear.sample().step_floats

        def step_one(state, y, r):
            state, u, estimate = law.step(state, np.array(y), r)
            return state, u.tolist(), estimate.tolist()

        return step_one

    def step_batch(state, y, r):
        state, u, estimate = law.step(state, np.column_stack(y), r)
        return state, list(u.T), estimate

    return step_batch


def _loop(
    law: Law,
    physics: StepPhysics | RolloutPhysics,
    lanes: Lanes,
    judge: Judge | None,
    out: dict,
    *,
    one: bool,
    read: list[int],
    quantize: bool,
    n_samples: int,
    n_steps: int,
    h: float,
    nv: int,
    actuated: int,
    rows,
    every: int,
    reference: Callable[[float], float] | None,
    input_offset: Callable[[float], float] | None,
) -> None:
    # The closed loop, written once for lanes of floats (one run) and of columns (a batch);
    # the per-run values are locals here, read from ``lanes`` again after runs stop. A lane
    # value is a float or a column: typed Any, checked by the tests bit for bit.
    rint: Any
    clip: Any
    size: Any
    larger: Any
    rint, clip, size, larger = (
        (round, _clip_float, abs, max) if one else (np.rint, _clip_columns, np.abs, np.maximum)
    )
    step = _stepper(law, one)
    state = law.initial_state(None if one else len(lanes.alive))
    if one and law.linear() is not None:
        state = np.asarray(state, dtype=float).tolist()
    lanes_of = _as_floats if one else _as_columns
    states: Callable[[], list[Any]] = (
        physics.state if isinstance(physics, StepPhysics) else physics.state_columns
    )
    record = _record_one if one else _record_batch
    noise, jitter, delay = lanes.noise, lanes.jitter, lanes.delay
    alive, encoders, low, high, refs, pushes, peak, saturated = lanes.values(read)
    response, applied, gain, friction = lanes.response, lanes.applied, lanes.gain, lanes.friction
    pushing = any(pushes)
    rates = nv  # one dof per joint: x[rates + j] is joint j's velocity
    x: list[Any] = []
    u: Any = 0.0
    delay_of = law.input_delay if isinstance(law, LateInput) else None  # one run only
    held: Any = 0.0  # what the plant had before this sample's input took effect
    for k in range(n_samples + 1):
        t = physics.time
        x = states()
        # encoder counts (round() like np.rint rounds half to even)
        y = (
            [x[i] if c is None else c * rint(x[i] / c) for i, c in encoders]
            if quantize
            else [x[i] for i, _ in encoders]
        )
        if noise is not None:
            y = [v + e for v, e in zip(y, lanes_of(noise.draw()), strict=True)]
        if delay is not None:
            y = lanes_of(delay.push(np.column_stack([np.atleast_1d(v) for v in y])))
        r = refs if reference is None else _lane(float(reference(t)), alive, one)
        state, u_all, estimate = step(state, y, r)
        u_law = u_all[0]  # the one actuator
        u = u_law if input_offset is None else u_law + float(input_offset(t))
        if jitter is not None:
            u = u + lanes_of(jitter.draw())[0]
        u = clip(u, low, high)
        beyond: Any = None  # the applied input past the range, applied as a force
        if response is not None:  # τ_k = τ_(k−1) + k·(τ_cmd − τ_(k−1)), from 0, written
            u = (1.0 - response) * applied + response * u  # so that k = 1 gives τ_cmd exactly
            applied = u
            beyond = u - clip(u, low, high)
        peak = larger(peak, size(u))
        saturated = saturated + (size(u_law) >= high * AT_LIMIT)
        if rows is not None and k % every == 0:
            record(rows, k // every, alive, t, x, y, estimate, r, u_law, u)
        if judge is not None:
            reasons = judge.update(t, np.array([x]) if one else np.column_stack(x))
            out["settling"][alive], out["error"][alive] = judge.settled, judge.error
            stopped = reasons != ""
            if stopped.any():
                gone = alive[stopped]
                out["status"][gone], out["stop_time"][gone] = reasons[stopped], t
                out["final"][gone] = (np.array([x]) if one else np.column_stack(x))[stopped]
                lanes.peak, lanes.saturated = peak, saturated
                lanes.applied = applied
                _collect(out, lanes)  # the stopped runs' peaks and counts
                if one:
                    return
                keep = np.flatnonzero(~stopped)
                lanes.keep(keep)
                state = take_runs(state, keep)
                physics.keep(keep)  # type: ignore[union-attr]
                judge.keep(keep)
                if not lanes.alive.size:
                    return
                alive, encoders, low, high, refs, pushes, peak, saturated = lanes.values(read)
                response, applied, gain = lanes.response, lanes.applied, lanes.gain
                friction = lanes.friction
                pushing = any(pushes)
                x = [c[keep] for c in x]
                u = u[keep]
                if beyond is not None:
                    beyond = beyond[keep]
        if k == n_samples:
            break
        forces = None
        if pushing or friction is not None or beyond is not None:
            forces = period_forces(
                pushes if pushing else None,
                len(alive),
                t,
                h,
                n_steps,
                nv,
                rates=x[rates:],
                friction=friction,
                beyond=None if beyond is None else (actuated, gain * beyond),
            )
            if beyond is not None:
                u = u - beyond  # what the actuator takes; the rest is in the forces
            forces = forces[0] if one else forces
        if delay_of is None:
            physics.advance(u, n_steps, forces)
        else:  # the previous input until this one arrives (from a physics step's start)
            late = math.ceil(delay_of(state) / h - 1e-9)
            advance_late(physics, held, u, min(n_steps, late), n_steps, forces)
            held = u
    out["final"][alive] = np.array([x]) if one else np.column_stack(x)
    lanes.peak, lanes.saturated = peak, saturated
    lanes.applied = applied
    _collect(out, lanes)


def _as_floats(block: np.ndarray) -> list:
    return block[0].tolist()


def _as_columns(block: np.ndarray) -> list:
    return list(block.T)


def _lane(value: float, alive: np.ndarray, one: bool) -> float | np.ndarray:
    # one value for every running run
    return value if one else np.full(len(alive), value)


def _record_one(rows, at, alive, t, x, y, estimate, r, u_law, u) -> None:
    rows.append([t, *x, *y, *estimate, r, u_law, u])


def _record_batch(rows, at, alive, t, x, y, estimate, r, u_law, u) -> None:
    n = len(alive)
    rows[alive, at] = np.column_stack(
        [np.full(n, t), *x, *y, estimate, np.broadcast_to(r, n), u_law, u]
    )


def _collect(out: dict, lanes: Lanes) -> None:
    # the running runs' peaks and saturated counts into the outcomes
    out["peak"][lanes.alive] = lanes.peak
    out["saturated"][lanes.alive] = lanes.saturated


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
        if int(first.sensor(sensor).type[0]) not in READABLE:
            raise InputError(
                f"sensor {sensor!r} is neither an encoder (jointpos) nor a joint velocity "
                "sensor (jointvel); the runner reads only those"
            )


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
            is stepped with ``mj_step`` on floats instead, which gives the same numbers.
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
    if isinstance(law, LateInput) and len(models) > 1:
        raise InputError(f"a law whose input arrives late runs one run; got {len(models)}")
    n_steps = steps_per_sample(models[0], law.dt, name="the law's dt")
    joints = names.state_names[: len(names.state_names) // 2]
    unknown = sorted({d.joint for ds in runs.disturbances for d in ds} - set(joints))
    if unknown:
        raise InputError(
            f"disturbances name unknown joints {unknown}; the model has {', '.join(joints)}"
        )
    n, one = runs.n, runs.n == 1
    outputs = law.signals.outputs
    read = [_state_index(models[0], s, joints) for s in outputs]
    steps = np.array([resolutions(m, outputs) for m in models])
    exact = (steps == 0).all(axis=0)
    if ((steps == 0) != exact).any():
        raise InputError("a sensor is read exactly (step 0) in some runs' models and not others")
    ranges = np.array([m.actuator_ctrlrange[0] for m in models])  # one actuator
    dof = {j: int(models[0].joint(j).dofadr[0]) for j in joints}
    judge = Judge(criteria, models, names) if criteria is not None else None
    physics: StepPhysics | RolloutPhysics
    if one:  # floats: each value as a Python float
        lanes = Lanes(
            alive=np.zeros(1, dtype=int),
            steps=[None if e else c for c, e in zip(steps[0].tolist(), exact, strict=True)],
            low=float(ranges[0, 0]),
            high=float(ranges[0, 1]),
            reference=float(runs.reference[0]),
            pushes=[[(dof[d.joint], d) for d in runs.disturbances[0]]],
            noise=None,
            jitter=None,
            delay=None,
        )
        physics = StepPhysics(models[0], runs.x0[0], names)
    else:  # columns: each value a column (N,)
        lanes = Lanes(
            alive=np.arange(n),
            steps=[None if e else c for c, e in zip(steps.T, exact, strict=True)],
            low=ranges[:, 0].copy(),
            high=ranges[:, 1].copy(),
            reference=runs.reference.copy(),
            pushes=[[(dof[d.joint], d) for d in ds] for ds in runs.disturbances],
            noise=None,
            jitter=None,
            delay=None,
            peak=np.zeros(n),
            saturated=np.zeros(n, dtype=int),
        )
        physics = RolloutPhysics(models, runs.x0, names, physics_threads(threads))
    if runs.noise_std.any():
        lanes.noise = Noise(runs.seeds, 0, len(outputs), runs.noise_std)
    if runs.input_noise_std.any():
        lanes.jitter = Noise(runs.seeds, 1, 1, runs.input_noise_std[:, None])
    if runs.delay_samples.any():
        lanes.delay = Delay(runs.delay_samples.copy(), len(outputs))
    if np.any(runs.input_response != 1.0):
        gains = np.array([input_gain(m) for m in models])
        if one:
            lanes.response, lanes.gain = float(runs.input_response[0]), float(gains[0])
        else:
            lanes.response, lanes.gain = runs.input_response.copy(), gains
            lanes.applied = np.zeros(n)
    friction = np.array([atan_friction(m, joints) for m in models])  # (N, joints, 2)
    if friction[:, :, 0].any():
        if one:
            lanes.friction = [(float(cf), float(s)) for cf, s in friction[0]]
        else:
            lanes.friction = [
                (friction[:, j, 0].copy(), friction[:, j, 1].copy()) for j in range(len(joints))
            ]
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
    rows: Any = None  # one run's rows as a list; a batch's (N, recorded, columns) array
    if record is not None:
        rows = [] if one else np.full((n, n_samples // record + 1, len(columns)), np.nan)
    out = {
        "status": np.full(n, "ran", dtype=object),
        "stop_time": np.full(n, np.nan),
        "final": np.full((n, len(names.state_names)), np.nan),
        "settling": np.full(n, np.nan),
        "error": np.full(n, np.nan),
        "peak": np.zeros(n),
        "saturated": np.zeros(n, dtype=int),
    }
    try:
        _loop(
            law,
            physics,
            lanes,
            judge,
            out,
            one=one,
            read=read,
            quantize=runs.quantize,
            n_samples=n_samples,
            n_steps=n_steps,
            h=models[0].opt.timestep,
            nv=models[0].nv,
            actuated=actuated_dof(models[0]),
            rows=rows,
            every=record or 1,
            reference=reference,
            input_offset=input_offset,
        )
    finally:
        physics.close()
    if one and rows is not None:
        rows = np.array(rows)[None]
    return BatchResult(
        status=out["status"].astype(str),
        stop_time=out["stop_time"],
        final_state=out["final"],
        settling_time=out["settling"],
        final_error=out["error"],
        peak_input=out["peak"],
        saturated=out["saturated"],
        state_names=names.state_names,
        columns=columns if rows is not None else (),
        trajectories=rows,
    )


def simulate(
    model: mujoco.MjModel,
    law: Law,
    x0: ArrayLike,
    *,
    duration: float,
    sensing: Sensing | None = None,
    disturbances: Sequence[Disturbance] = (),
    reference: Callable[[float], float] | float = 0.0,
    input_disturbance: Callable[[float], float] | None = None,
    seed: int = 0,
) -> Trajectory:
    """Run ``law`` in closed loop on ``model`` from ``x0 = [qpos; qvel]`` for ``duration`` s;
    every sample recorded (the batch of one of :func:`simulate_batch`).

    ``reference`` is a constant or a function of time; ``input_disturbance(t)`` is added to the
    law's output before clipping (an input step, say). The same ``seed`` gives the same
    trajectory, bit for bit, and so does the same run inside any batch."""
    constant = 0.0 if callable(reference) else float(reference)
    runs = Runs.of(
        model,
        np.asarray(x0, dtype=float)[None],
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


__all__ = [
    "STATUSES",
    "BatchResult",
    "Criteria",
    "Disturbance",
    "Runs",
    "Sensing",
    "Trajectory",
    "saturated_samples",
    "simulate",
    "simulate_batch",
]
