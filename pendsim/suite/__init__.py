"""pendsim's rigs as dm_control tasks, shaped like ``dm_control.suite``.

Every rig's tasks are the ones its ``RIG.tasks`` declares (goal and start angles, reward kind,
time limit, tags, default policy), built by one factory (:func:`load`); nothing else lists
them. Observations, by default what the encoders give, quantised to whole counts:

| name | unit | range | meaning |
|---|---|---|---|
| ``<sensor>`` | m or rad | a cart's travel; an angle (−inf, inf) | each encoder, whole counts |
| ``<joint>_velocity`` | m/s or rad/s | [−100, 100] | the true velocities (``observe_state``) |

Each rig's own table is in ``docs/rigs.md``. Action: the actuator's input in the rig's unit,
bounded by ``ctrlrange``. Control timestep: the rig's control period unless
``environment_kwargs={"control_timestep": …}``. An episode ends at its time limit, or with
discount 0 when a cart reaches an end stop. Rewards: ``(1 + cos e)/2`` per absolute-angle
error ``e`` from the goal × cart centring × small input (1 at the goal at rest with no input);
the sparse tasks pay 1 inside ±0.2 rad of the goal with the cart in the middle half of its
rail, 0 elsewhere.

>>> from pendsim import suite
>>> env = suite.load("cartpole", "balance")
>>> time_step = env.reset()
"""

from __future__ import annotations

from pendsim import rigs
from pendsim.errors import InputError
from pendsim.rig import Rig

TASK_KWARGS = ("params", "observe_state", "reset_noise_scale", "random", "time_limit")

ALL_TASKS = tuple((name, t.name) for name, rig in rigs.RIGS.items() for t in rig.tasks)
BENCHMARKING = tuple(
    (name, t.name) for name, rig in rigs.RIGS.items() for t in rig.tasks if "benchmarking" in t.tags
)
TASKS_BY_DOMAIN = {name: tuple(t.name for t in rig.tasks) for name, rig in rigs.RIGS.items()}


def load(
    domain_name: str | Rig,
    task_name: str,
    task_kwargs: dict | None = None,
    environment_kwargs: dict | None = None,
    visualize_reward: bool = False,
):
    """A ``dm_control.rl.control.Environment`` for the rig ``domain_name``'s task
    ``task_name``.

    ``task_kwargs``: ``params`` (the rig's ``Params``), ``observe_state``,
    ``reset_noise_scale``, ``random``, ``time_limit``. ``environment_kwargs`` go to
    ``control.Environment`` (``control_timestep`` among them).
    """
    from pendsim.suite.environment import make_environment

    rig = rigs.get(domain_name)
    spec = rig.task(task_name)
    kwargs = dict(task_kwargs or {})
    unknown = set(kwargs) - set(TASK_KWARGS)
    if unknown:
        raise InputError(
            f"unknown task_kwargs {sorted(unknown)}; expected some of: {', '.join(TASK_KWARGS)}"
        )
    env = make_environment(rig, spec, environment_kwargs=environment_kwargs, **kwargs)
    env.task.visualize_reward = visualize_reward
    return env


__all__ = ["ALL_TASKS", "BENCHMARKING", "TASKS_BY_DOMAIN", "TASK_KWARGS", "load"]
