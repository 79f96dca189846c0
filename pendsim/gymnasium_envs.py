"""Every ``pendsim.suite`` task as a Gymnasium environment, through shimmy's dm_control wrapper.

IDs are ``pendsim/<domain>-<task>-v0`` (e.g. ``pendsim/cartpole-balance-v0``), registered when
``pendsim`` is imported. Keyword arguments of ``gymnasium.make`` go to :func:`make`.
"""

from __future__ import annotations

import gymnasium

NAMESPACE = "pendsim"


def env_id(domain: str, task: str) -> str:
    """The Gymnasium ID of a task."""
    return f"{NAMESPACE}/{domain}-{task}-v0"


def make(
    domain_name: str,
    task_name: str,
    *,
    render_mode: str | None = None,
    task_kwargs: dict | None = None,
    environment_kwargs: dict | None = None,
):
    """``shimmy.DmControlCompatibilityV0`` around ``pendsim.suite.load(...)``."""
    from shimmy.dm_control_compatibility import DmControlCompatibilityV0

    from pendsim import suite

    env = suite.load(
        domain_name, task_name, task_kwargs=task_kwargs, environment_kwargs=environment_kwargs
    )
    return DmControlCompatibilityV0(env, render_mode=render_mode)


def register_all(tasks) -> tuple[str, ...]:
    """Register ``tasks`` (``(domain, task)`` pairs); already registered IDs are left alone."""
    ids = []
    for domain, task in tasks:
        name = env_id(domain, task)
        if name not in gymnasium.registry:
            gymnasium.register(
                id=name,
                entry_point=f"{__name__}:make",
                kwargs={"domain_name": domain, "task_name": task},
            )
        ids.append(name)
    return tuple(ids)
