"""pendsim's rigs as dm_control tasks, shaped like ``dm_control.suite``.

Each rig's domain is the ``task.py`` of its package (``pendsim.systems.<rig>.task``).

>>> from pendsim import suite
>>> env = suite.load("cartpole", "balance")
>>> time_step = env.reset()
"""

from __future__ import annotations

import importlib
from types import ModuleType

from pendsim import systems
from pendsim.errors import InputError

TASK_KWARGS = ("params", "observe_state", "reset_noise_scale", "random", "time_limit")


def domain(name: str) -> ModuleType:
    """The dm_control domain module of rig ``name``."""
    if name not in systems.SYSTEMS:
        raise InputError(f"unknown domain {name!r}; expected one of: {', '.join(systems.SYSTEMS)}")
    return importlib.import_module(f"{systems.get(name).__name__}.task")


ALL_TASKS = tuple((d, t.name) for d, m in systems.SYSTEMS.items() for t in m.RIG.tasks)
BENCHMARKING = tuple(
    (d, t.name) for d, m in systems.SYSTEMS.items() for t in m.RIG.tasks if "benchmarking" in t.tags
)
TASKS_BY_DOMAIN = {d: tuple(t.name for t in m.RIG.tasks) for d, m in systems.SYSTEMS.items()}


def load(
    domain_name: str,
    task_name: str,
    task_kwargs: dict | None = None,
    environment_kwargs: dict | None = None,
    visualize_reward: bool = False,
):
    """A ``dm_control.rl.control.Environment`` for ``domain_name/task_name``.

    ``task_kwargs``: ``params`` (the rig's ``Params``), ``observe_state``,
    ``reset_noise_scale``, ``random``, ``time_limit``. ``environment_kwargs`` go to
    ``control.Environment`` (``control_timestep`` among them).
    """
    module = domain(domain_name)
    if task_name not in module.SUITE:
        raise InputError(
            f"unknown task {task_name!r} for {domain_name}; expected one of: "
            f"{', '.join(module.SUITE)}"
        )
    kwargs = dict(task_kwargs or {})
    unknown = set(kwargs) - set(TASK_KWARGS)
    if unknown:
        raise InputError(
            f"unknown task_kwargs {sorted(unknown)}; expected some of: {', '.join(TASK_KWARGS)}"
        )
    env = module.SUITE[task_name](environment_kwargs=environment_kwargs, **kwargs)
    env.task.visualize_reward = visualize_reward
    return env


__all__ = ["ALL_TASKS", "BENCHMARKING", "TASKS_BY_DOMAIN", "domain", "load"]
