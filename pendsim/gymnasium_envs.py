"""Every ``pendsim.suite`` task as a Gymnasium environment, through shimmy's dm_control wrapper.

IDs are ``pendsim/<domain>-<task>-v0`` (e.g. ``pendsim/cartpole-balance-v0``), registered when
``pendsim`` is imported; the entry point is a string, so dm_control and shimmy are imported
only when an environment is made. Gymnasium 1.x does not load plugins by itself: either
``import pendsim`` first, or name the module in the ID,
``gymnasium.make("pendsim:pendsim/cartpole-balance-v0")``, which imports it. Keyword
arguments of ``gymnasium.make`` go to :func:`make`.
"""

from __future__ import annotations

import gymnasium

from pendsim import rigs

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


def register_all() -> tuple[str, ...]:
    """Register every rig's tasks (from the rigs' declarations); IDs already registered are
    left alone. Returns the IDs."""
    ids = []
    for name, rig in rigs.RIGS.items():
        for task in rig.tasks:
            identifier = env_id(name, task.name)
            if identifier not in gymnasium.registry:
                gymnasium.register(
                    id=identifier,
                    entry_point=f"{__name__}:make",
                    kwargs={"domain_name": name, "task_name": task.name},
                )
            ids.append(identifier)
    return tuple(ids)
