"""The RealAIGym leaderboard's yardsticks, on any rig: its robustness criteria (simulation,
version 2), its performance score and the ICRA 2025 "global policy" test.

DFKI's leaderboard scores a pendubot swing-up controller by six criteria, each varying one
thing in the simulated plant only (the controller keeps its nominal model), 21 evenly spaced
levels each: the model (one parameter at a time), Gaussian noise on the measured velocities,
Gaussian noise on the applied torque, a first-order torque response, a measurement delay, and
50 random profiles of Gaussian torque pulses. A run succeeds when its final state lies within
0.35 rad of the goal on each angle and 1.0 rad/s on each rate (angles wrapped); a level passes
when its run succeeds (more than half of its 10 runs, for the two noise criteria); a
criterion's score is the fraction of its levels that pass, and the overall score is the plain
mean of the six. On ``dfki_pendubot`` every level is the leaderboard's own; every other rig
gets the same criteria scaled to it (:func:`scaling`, ``docs/realaigym.md``).

The order of operations within a sample is the runner's (:mod:`pendsim.simulate`): the
readings (rounded, noisy, delayed) → the law → input noise → the clip to the input range →
the torque response → the physics, with the pulses added as a generalised force on the
driven joint after the clip (the leaderboard adds them to the clipped torque; its joint-2
pulses land on an input the pendubot's input matrix discards, and are discarded here too).
The leaderboard delays before it adds noise, the runner the other way round; no criterion
combines the two, so no level differs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pendsim.declarations import DesignSpec, ModelLevel
from pendsim.errors import InputError
from pendsim.rig import Rig

CRITERIA = (
    "model",
    "velocity_noise",
    "torque_noise",
    "torque_response",
    "time_delay",
    "perturbations",
)
LEVELS = 21  # evenly spaced, both ends included
NOISE_REPEATS = 10  # runs per level of the two noise criteria; a level passes on more than half
PROFILES = 50  # random pulse profiles
DURATION = 10.0  # s: every run, from the design's start (the leaderboard's T)
MODEL_SPREAD = 0.25  # ×0.75 … ×1.25 where a rig has no leaderboard levels of its own
VELOCITY_NOISE = 0.5  # rad/s: the largest σ on the measured velocities
BENCHMARK_LIMIT = 6.0  # N·m: the pendubot's torque limit, what the torque levels are fractions of
TORQUE_NOISE = 1.1  # N·m: the largest σ on the applied torque
RESPONSE = (0.1, 2.0)  # the torque response's k
DELAY = 0.04  # s: the longest measurement delay
BENCHMARK_PERIOD = 0.002  # s: the leaderboard's sample, what its delays count
PULSES_PER_JOINT = 3
PULSE_GAP = 1.0  # s: at least between consecutive pulse centres
PULSE_WIDTH = (0.05, 0.1)  # s: σ of each Gaussian pulse
PULSE_SIZE = (0.5, 5.0)  # N·m
ANGLE_TOLERANCE = 0.35  # rad
RATE_TOLERANCE = 1.0  # rad/s (m/s on a cart)

# The leaderboard's figures for the pendubot (DFKI's RealAIGym double-pendulum leaderboard,
# simulation robustness v2 and performance v2, as published): theirs, not pendsim's.
LEADERBOARD_SOURCE = (
    "DFKI RealAIGym double-pendulum leaderboard (pendubot, simulation robustness v2)"
)
LEADERBOARD: dict[str, dict] = {
    "AR-EAPO": {
        "overall": 0.913,
        "categories": (0.876, 0.810, 1.0, 1.0, 0.810, 0.98),
        "what": "average-reward PPO policy",
    },
    "evolsac": {"overall": 0.786, "categories": None, "what": "evolutionary SAC policy"},
    "History SAC": {"overall": 0.770, "categories": None, "what": "SAC policy with history"},
    "TVLQR": {
        "overall": 0.767,
        "categories": (0.629, 0.905, 1.0, 1.0, 0.429, 0.64),
        "what": "iLQR trajectory + time-varying LQR, LQR near the goal",
    },
    "iLQR MPC": {"overall": 0.674, "categories": None, "what": "iLQR model-predictive control"},
    "MC-PILCO": {"overall": 0.614, "categories": None, "what": "model-based policy search"},
    "iLQR-Riccati": {"overall": 0.255, "categories": None, "what": "iLQR with Riccati gains"},
}
PERFORMANCE_LEADERBOARD: dict[str, dict] = {  # the pendubot's performance score v2, theirs
    "History SAC": {"score": 0.682, "swingup_time": None},
    "AR-EAPO": {"score": 0.659, "swingup_time": None},
    "evolsac": {"score": 0.596, "swingup_time": None},
    "iLQR-Riccati": {"score": 0.536, "swingup_time": None},
    "TVLQR": {"score": 0.526, "swingup_time": 4.13},
}
GLOBAL_LEADERBOARD: dict[str, dict] = {  # the ICRA 2025 competition's global-policy uptime, theirs
    "VIMPPI": {"simulation": 0.799, "hardware": None},
    "AR-EAPO": {"simulation": 0.759, "hardware": 0.696},
    "acados NMPC": {"simulation": 0.726, "hardware": 0.716},
    "MC-PILCO": {"simulation": 0.509, "hardware": 0.542},
}
# The performance score's normalisers (§ performance score v2): swing-up time s, energy J,
# torque cost N²·m²·s, torque smoothness N·m, velocity cost rad²/s
PERFORMANCE_NORMS = {
    "swingup_time": 20.0,
    "energy": 60.0,
    "torque_cost": 20.0,
    "torque_smoothness": 0.1,
    "velocity_cost": 400.0,
}
HEIGHT_FRACTION = 0.9  # the tip counts as up above 0.9 of its height at the goal
# The global-policy test (ICRA 2025): 60 s, 15 resets at instants spread evenly and jittered
# by up to ±1 s, each a PID (kp 10 N·m/rad, ki 0.1, kd 1.0 on the driven joint, scaled to the
# rig's input limit as the other torque levels are) driving towards a random position for
# 0.2–0.5 s; the score is the share of the run with the tip above the height threshold.
GLOBAL_DURATION = 60.0
RESETS = 15
RESET_JITTER = 1.0
RESET_LENGTH = (0.2, 0.5)
RESET_PID = (10.0, 0.1, 1.0)


def reset_schedule(
    rng: np.random.Generator, *, spread: float | None = None, duration: float = GLOBAL_DURATION
) -> tuple[tuple[float, float, float], ...]:
    """One run's resets ``(start s, length s, target)``: :data:`RESETS` instants spread
    evenly over ``duration`` and jittered by up to ±:data:`RESET_JITTER` s, each
    :data:`RESET_LENGTH` long, towards a target uniform over a whole turn (or, for a cart,
    uniform within ±``spread`` m)."""
    centres = (np.arange(RESETS) + 0.5) * duration / RESETS
    starts = centres + rng.uniform(-RESET_JITTER, RESET_JITTER, RESETS)
    lengths = rng.uniform(*RESET_LENGTH, RESETS)
    if spread is None:
        targets = rng.uniform(-math.pi, math.pi, RESETS)
    else:
        targets = rng.uniform(-spread, spread, RESETS)
    return tuple(
        (float(s), float(n), float(t)) for s, n, t in zip(starts, lengths, targets, strict=True)
    )


def reset_gains(params) -> tuple[float, float, float]:
    """The reset PID's ``(kp, ki, kd)`` in the rig's input unit: the pendubot's, scaled by
    its input limit over 6 N·m."""
    scale = input_fraction(params)
    return tuple(g * scale for g in RESET_PID)  # type: ignore[return-value]


def uptime(heights: np.ndarray, threshold: float, samples: int) -> float:
    """The share of ``samples`` (the run's whole length) with the tip above ``threshold``;
    samples after a run stopped (NaN heights) count as down."""
    return float(np.sum(heights > threshold) / samples)


def levels(low: float, high: float) -> np.ndarray:
    """The criteria's 21 evenly spaced levels, ends included."""
    return np.linspace(low, high, LEVELS)


def delay_samples(period: float = BENCHMARK_PERIOD) -> list[int]:
    """The delay levels in whole samples, as the leaderboard counts them
    (``int(d / 0.002)`` for ``d`` in 0 … 0.04 s): 0, 1, …, 20 on every rig."""
    return [int(d / BENCHMARK_PERIOD) for d in levels(0.0, DELAY)]


def pulse_profile(rng: np.random.Generator, duration: float = DURATION) -> list[tuple]:
    """One random profile of the leaderboard's perturbation criterion: six pulse centres laid
    one after another, each :data:`PULSE_GAP` s after the previous plus a random share of the
    spare time, shuffled over the two joints (three each); each pulse ``(joint index, centre
    s, signed amplitude N·m, width σ s)``."""
    count = 2 * PULSES_PER_JOINT
    spare = duration - count * PULSE_GAP
    if spare < 0:
        raise InputError(f"duration must leave {count} pulses {PULSE_GAP:g} s apart")
    shares = rng.dirichlet(np.ones(count + 1))[:count] * spare
    centres = np.cumsum(PULSE_GAP + shares)
    joints = rng.permutation([0] * PULSES_PER_JOINT + [1] * PULSES_PER_JOINT)
    widths = rng.uniform(*PULSE_WIDTH, count)
    sizes = rng.uniform(*PULSE_SIZE, count) * rng.choice([-1.0, 1.0], count)
    return [
        (int(j), float(c), float(a), float(w))
        for j, c, a, w in zip(joints, centres, sizes, widths, strict=True)
    ]


def model_levels(rig: Rig) -> tuple[ModelLevel, ...]:
    """The model criterion's parameters: the rig's leaderboard levels, or each of its study's
    model factors ×0.75 … ×1.25."""
    declared = rig.study.benchmark_model
    if declared:
        return declared
    return tuple(
        ModelLevel(name, 1 - MODEL_SPREAD, 1 + MODEL_SPREAD) for name in rig.study.model_factors
    )


def input_fraction(params) -> float:
    """The rig's input limit over the pendubot's 6 N·m, in the rig's input unit per N·m: what
    the torque noise and pulses are scaled by."""
    return float(params.u_max) / BENCHMARK_LIMIT


def noisy_sensors(rig: Rig) -> tuple[tuple[str, float], ...]:
    """Which readings the velocity-noise criterion perturbs, each with the σ per rad/s of
    velocity noise: a measured velocity by 1; where the rig measures positions only, each
    hinge encoder by ``dt/√2`` (the reading noise that gives a one-sample difference
    estimate of the velocity that σ)."""
    rates = tuple((s, 1.0) for s in rig.rate_sensors)
    if rates:
        return rates
    return tuple((j.sensor, rig.control_period / math.sqrt(2)) for j in rig.pendulum_joints)


def tolerance(rig: Rig, params=None) -> np.ndarray:
    """The final-state tolerance on MuJoCo's state ``[qpos; qvel]``: 0.35 rad on each
    hinge, 1.0 rad/s on each hinge rate; a cart within the middle half of its rail and
    1.0 m/s."""
    positions = [
        ANGLE_TOLERANCE if j.kind == "hinge" else rig.rail_half_length(params) / 2
        for j in rig.joints
    ]
    return np.array([*positions, *([RATE_TOLERANCE] * len(rig.joints))])


def runs(
    rig: Rig, spec: DesignSpec, nominal, start: Sequence[float], seed: int, duration: float
) -> tuple[list[dict], dict]:
    """The runs of the six criteria as keyword sets of :class:`pendsim.studies.plan.RunSpec`
    (every one from ``start``, labelled with its criterion, level and repeat), and the
    study's axes."""
    from pendsim.loads import input_gain

    fraction = input_fraction(nominal)
    gain = input_gain(rig.physics_model(nominal))  # N·m (or N) per unit of input
    seeds = np.random.SeedSequence(seed)
    found: list[dict] = []

    def add(criterion: str, name: str, value: float, repeat: int = 0, **run) -> None:
        child = int(seeds.spawn(1)[0].generate_state(1)[0])
        label = (
            ("criterion", criterion),
            ("parameter", name),
            ("level", float(value)),
            ("repeat", repeat),
        )
        found.append({"start": tuple(start), "seed": child, "label": label, **run})

    for level in model_levels(rig):
        base = float(getattr(nominal, level.param))
        for value in levels(level.low, level.high):
            changed = base * float(value) if level.relative else float(value)
            add("model", level.name, value, params=((level.param, changed),))
    sensors = noisy_sensors(rig)
    for sigma in levels(0.0, VELOCITY_NOISE):
        for repeat in range(NOISE_REPEATS):
            noise = tuple((s, float(sigma) * per) for s, per in sensors)
            add("velocity_noise", "σ", sigma, repeat, reading_noise=noise)
    for sigma in levels(0.0, TORQUE_NOISE):
        for repeat in range(NOISE_REPEATS):
            add("torque_noise", "σ", sigma, repeat, input_noise=float(sigma) * fraction)
    for k in levels(*RESPONSE):
        add("torque_response", "k", k, input_response=float(k))
    for d, samples in zip(levels(0.0, DELAY), delay_samples(), strict=True):
        add("time_delay", "d", d, delay=samples)
    rng = np.random.default_rng(seed)
    actuated = rig.actuated
    for profile in range(PROFILES):
        pulses = pulse_profile(rng, duration)
        # the pulses on joint 1's input act; joint 2's land on the input the rig does not have
        kicks = tuple(
            (actuated, centre, amplitude * fraction * gain, width, "gaussian")
            for joint, centre, amplitude, width in pulses
            if joint == 0
        )
        add("perturbations", "profile", profile, kicks=kicks)
    axes = {
        "criteria": list(CRITERIA),
        "model": [level.name for level in model_levels(rig)],
        "velocity_noise_sensors": [s for s, _ in sensors],
        "input_fraction": fraction,
        "force_per_input": gain,
        "tolerance": tolerance(rig, nominal).tolist(),
    }
    return found, axes


def scores(labels: Sequence[dict], success: Sequence[bool]) -> dict:
    """Each criterion's levels (how many runs, how many succeeded, whether it passed) and its
    score, and the overall score (the plain mean of the six)."""
    table: dict[str, dict] = {}
    for criterion in CRITERIA:
        groups: dict[tuple, list[bool]] = {}
        for label, ok in zip(labels, success, strict=True):
            if label["criterion"] == criterion:
                key = (label["parameter"], label["level"])
                groups.setdefault(key, []).append(bool(ok))
        rows = [
            {
                "parameter": name,
                "level": level,
                "runs": len(oks),
                "successes": int(sum(oks)),
                "passed": passes(sum(oks), len(oks)),
            }
            for (name, level), oks in groups.items()
        ]
        table[criterion] = {
            "levels": rows,
            "score": float(np.mean([row["passed"] for row in rows])) if rows else math.nan,
        }
    overall = float(np.mean([table[c]["score"] for c in CRITERIA]))
    return {"criteria": table, "score": overall}


def passes(successes: int, runs: int) -> bool:
    """A level passes when more than half of its runs succeed (its one run, for the criteria
    run once)."""
    return 2 * int(successes) > int(runs)


def tip_height(rig: Rig, model, states: np.ndarray) -> np.ndarray:
    """The end of the last link's height above the first hinge's axis, m, at each MuJoCo
    state ``(T, nx)``."""
    import mujoco

    from pendsim.mjstate import StateMap

    data = mujoco.MjData(model)
    names = StateMap.of(model)
    hinge = model.joint(rig.pendulum_joints[0].name).id
    site = model.site(rig.tips[-1]).id
    heights = np.empty(len(states))
    for i, x in enumerate(states):
        names.set(data, x)
        mujoco.mj_kinematics(model, data)
        heights[i] = data.site_xpos[site, 2] - data.xanchor[hinge, 2]
    return heights


def height_threshold(rig: Rig, model, goal: str) -> float:
    """0.9 of the tip's height at the equilibrium ``goal`` (0.45 m on the pendubot)."""
    return HEIGHT_FRACTION * float(tip_height(rig, model, rig.equilibrium_state(goal)[None])[0])


def performance(
    time: np.ndarray,
    positions: np.ndarray,
    velocities: np.ndarray,
    torques: np.ndarray,
    heights: np.ndarray,
    threshold: float,
    *,
    scale: float = 1.0,
) -> dict:
    """The leaderboard's performance score of one run: ``success·(1 − (1/5)·Σ
    tanh(π·c_i/n_i))`` over the swing-up time (the first time after which the tip stays
    above ``threshold`` to the end), the energy ``Σ|Δq_j·τ_j|``, the torque cost
    ``Σ τᵀτ·Δt``, the torque smoothness (the standard deviation of ``Δτ``, summed over the
    joints) and the velocity cost ``Σ q̇ᵀq̇·Δt``; ``torques (T, joints)`` are the generalised
    forces the input puts on each joint. ``scale`` is the rig's torque authority over the
    pendubot's 6 N·m: the energy, torque and smoothness normalisers scale with it (and its
    square, for the torque cost)."""
    dt = float(time[1] - time[0])
    above = heights > threshold
    success = bool(above[-1])
    below = np.flatnonzero(~above)
    swingup = math.nan  # never up to the end
    if success:
        swingup = float(time[below[-1] + 1]) if below.size else float(time[0])
    delta_q = np.diff(positions, axis=0)
    costs = {
        "swingup_time": swingup,
        "energy": float(np.sum(np.abs(delta_q * torques[:-1]))),
        "torque_cost": float(np.sum(torques**2) * dt),
        "torque_smoothness": float(np.sum(np.std(np.diff(torques, axis=0), axis=0))),
        "velocity_cost": float(np.sum(velocities**2) * dt),
    }
    powers = {
        "swingup_time": 0,
        "energy": 1,
        "torque_cost": 2,
        "torque_smoothness": 1,
        "velocity_cost": 0,
    }
    norms = {k: n * scale ** powers[k] for k, n in PERFORMANCE_NORMS.items()}
    if success:
        terms = {k: math.tanh(math.pi * costs[k] / norms[k]) for k in costs}
        score = 1 - sum(terms.values()) / len(terms)
    else:
        terms = dict.fromkeys(costs, math.nan)
        score = 0.0
    return {
        "score": score,
        "success": success,
        "threshold": threshold,
        "costs": costs,
        "normalisers": norms,
        "terms": terms,
    }


__all__ = [
    "CRITERIA",
    "GLOBAL_LEADERBOARD",
    "LEADERBOARD",
    "LEADERBOARD_SOURCE",
    "PERFORMANCE_LEADERBOARD",
    "PERFORMANCE_NORMS",
    "delay_samples",
    "height_threshold",
    "input_fraction",
    "levels",
    "model_levels",
    "noisy_sensors",
    "passes",
    "performance",
    "pulse_profile",
    "reset_gains",
    "reset_schedule",
    "runs",
    "scores",
    "tip_height",
    "tolerance",
    "uptime",
]


def nominal_performance(rig: Rig, design: str, params, start, duration: float) -> dict:
    """:func:`performance` of ``design``'s nominal run on ``rig`` (``params``) from
    ``start`` (report coordinates) for ``duration`` s, the readings as the rig declares them
    (exact on the pendubot)."""
    from pendsim.designs import runnable_law
    from pendsim.loads import input_gain
    from pendsim.simulate import simulate

    law = runnable_law(rig, design, params)
    model = rig.physics_model(params)
    run = simulate(model, law, rig.from_report(start), duration=duration)
    joints = rig.joint_names
    positions = np.column_stack([run[j] for j in joints])
    velocities = np.column_stack([run[f"{j}_dot"] for j in joints])
    gain = input_gain(model)
    torques = np.zeros_like(positions)
    torques[:, joints.index(rig.actuated)] = gain * run["u"]
    goal = rig.design(design).goal
    threshold = height_threshold(rig, model, goal)
    heights = tip_height(rig, model, run.states)
    scale = gain * float(params.u_max) / BENCHMARK_LIMIT
    found = performance(
        run["time"], positions, velocities, torques, heights, threshold, scale=scale
    )
    found["torque_scale"] = scale
    return found
