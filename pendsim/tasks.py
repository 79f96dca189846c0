"""What a rig declares of its dm_control tasks (:mod:`pendsim.suite`): each task's goal,
start, time limit and tags, and the default policy it runs."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class TaskSpec:
    """One dm_control task of a rig: ``goal`` and ``start`` are the pendulum's absolute angles
    (the report's, from the rig's ``angle_zero``) that the reward asks for and that an episode
    starts near; ``policy`` is the documented design its default policy runs (None: none)."""

    name: str
    goal: tuple[float, ...]
    start: tuple[float, ...]
    sparse: bool
    time_limit: float
    tags: tuple[str, ...]
    summary: str
    policy: str | None = None


def task_pair(
    name: str,
    *,
    goal: tuple[float, ...],
    start: tuple[float, ...],
    time_limit: float,
    tags: tuple[str, ...],
    summary: str,
    policy: str | None = None,
) -> tuple[TaskSpec, TaskSpec]:
    """A task and its sparse-reward twin ``<name>_sparse``: same goal, start, limit and tags."""
    return tuple(  # type: ignore[return-value]  # two, the smooth then the sparse one
        TaskSpec(
            name=f"{name}_sparse" if sparse else name,
            sparse=sparse,
            policy=policy,
            summary=f"{summary}; {'sparse' if sparse else 'smooth'} reward",
            goal=goal,
            start=start,
            time_limit=time_limit,
            tags=tags,
        )
        for sparse in (False, True)
    )


__all__ = ["TaskSpec", "task_pair"]
