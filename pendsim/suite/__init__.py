"""pendsim's rigs as dm_control tasks, shaped like ``dm_control.suite``.

>>> from pendsim import suite
>>> env = suite.load("cartpole", "balance")
>>> time_step = env.reset()
"""

from __future__ import annotations

import inspect

from pendsim.suite import (
    _base,
    cartpole,
    double_cartpole,
    unam_double_pendulum,
)

_DOMAINS = {m.Physics.rig.NAME: m for m in (cartpole, double_cartpole, unam_double_pendulum)}

ALL_TASKS = tuple((domain, task) for domain, module in _DOMAINS.items() for task in module.SUITE)
BENCHMARKING = tuple(
    (domain, task)
    for domain, module in _DOMAINS.items()
    for task in module.SUITE.tagged("benchmarking")
)
TASKS_BY_DOMAIN = {domain: tuple(module.SUITE) for domain, module in _DOMAINS.items()}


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
    if domain_name not in _DOMAINS:
        raise ValueError(f"unknown domain {domain_name!r}; expected one of: {', '.join(_DOMAINS)}")
    module = _DOMAINS[domain_name]
    if task_name not in module.SUITE:
        raise ValueError(
            f"unknown task {task_name!r} for {domain_name}; expected one of: "
            f"{', '.join(module.SUITE)}"
        )
    kwargs = dict(task_kwargs or {})
    if environment_kwargs is not None:
        kwargs["environment_kwargs"] = environment_kwargs
    factory = module.SUITE[task_name]
    accepted = set(inspect.signature(_base.make_environment).parameters) | {"time_limit"}
    unknown = set(kwargs) - accepted
    if unknown:
        raise ValueError(
            f"unknown task_kwargs {sorted(unknown)}; expected some of: "
            f"params, observe_state, reset_noise_scale, random, time_limit"
        )
    env = factory(**kwargs)
    env.task.visualize_reward = visualize_reward
    return env


__all__ = ["ALL_TASKS", "BENCHMARKING", "TASKS_BY_DOMAIN", "load"]
