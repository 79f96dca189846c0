"""The suite's tasks as data: target, start, time limit, tags. Imports nothing heavy, so
``import pendsim`` can register the Gymnasium IDs without loading dm_control."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Goal:
    """A task's target and start, as the report's absolute angles (cart rigs from upright,
    the UNAM pendulum from hanging), and whether its reward is sparse."""

    angles: tuple[float, ...]
    start: tuple[float, ...]
    sparse: bool


@dataclass(frozen=True)
class TaskSpec:
    """One task: its goal, its time limit (s) and its dm_control tags."""

    goal: Goal
    time_limit: float
    tags: tuple[str, ...]


def _pair(target, start, time_limit, tag, sparse_tag=None):
    return {
        "": TaskSpec(Goal(target, start, False), time_limit, (tag,)),
        "_sparse": TaskSpec(Goal(target, start, True), time_limit, (sparse_tag or tag,)),
    }


def _tasks(balance_at, hanging, balance_limit, swingup_limit, swingup_tag):
    out = {}
    for suffix, spec in _pair(balance_at, balance_at, balance_limit, "benchmarking").items():
        out[f"balance{suffix}"] = spec
    for suffix, spec in _pair(balance_at, hanging, swingup_limit, swingup_tag).items():
        out[f"swingup{suffix}"] = spec
    return out


_UP, _DOWN = np.pi, 0.0
TASKS: dict[str, dict[str, TaskSpec]] = {
    # the energy pump needs about 23 s on the cart-pole's rail
    "cartpole": _tasks((0.0,), (np.pi,), 10.0, 30.0, "benchmarking"),
    "double_cartpole": _tasks((0.0, 0.0), (np.pi, np.pi), 10.0, 20.0, "hard"),
    "unam_double_pendulum": _tasks((_UP, _UP), (_DOWN, _DOWN), 10.0, 20.0, "hard")
    | {
        "balance_down_up": TaskSpec(
            Goal((_DOWN, _UP), (_DOWN, _UP), False), 10.0, ("benchmarking",)
        ),
        "balance_up_down": TaskSpec(
            Goal((_UP, _DOWN), (_UP, _DOWN), False), 10.0, ("benchmarking",)
        ),
    },
}
TASK_NAMES = tuple((domain, task) for domain, tasks in TASKS.items() for task in tasks)
