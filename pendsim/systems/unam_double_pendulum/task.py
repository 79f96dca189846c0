"""dm_control domain ``unam_double_pendulum``: UNAM's arm-driven double pendulum.

Tasks: ``balance``, ``balance_sparse`` (up–up, the thesis's operating point), ``swingup``,
``swingup_sparse`` (from hanging to up–up), ``balance_down_up`` and ``balance_up_down`` (the
two other unstable equilibria). Action: motor voltage in V, bounded by ``ctrlrange`` (±24 V).
Control timestep: 5 ms (the DAQ card's) unless ``environment_kwargs={"control_timestep": …}``.
Episodes end at the time limit.

Observations, by default what the encoders give (quantised to whole counts):

| name | unit | range | meaning |
|---|---|---|---|
| shoulder_encoder | rad | (-inf, inf) | link 1 from hanging, 0.3° counts |
| elbow_encoder | rad | (-inf, inf) | link 2 relative to link 1, 0.3° counts |

With ``observe_state=True`` the true velocities are added:

| name | unit | range | meaning |
|---|---|---|---|
| shoulder_velocity | rad/s | [-100, 100] | link 1 angular velocity |
| elbow_velocity | rad/s | [-100, 100] | link 2 angular velocity relative to link 1 |

Rewards: ``(1 + cos e)/2`` per absolute-angle error ``e`` from the goal × small voltage; the
sparse tasks pay 1 with both links inside ±0.2 rad of the goal, 0 elsewhere.
"""

from __future__ import annotations

from dm_control.utils import containers

from pendsim.suite._base import RigPhysics, make_environment
from pendsim.systems.unam_double_pendulum import RIG

SUITE = containers.TaggedTasks()


class Physics(RigPhysics):
    """The UNAM pendulum's named accessors."""

    rig = RIG

    def link_angles(self) -> tuple[float, float]:
        """Absolute link angles (θ1, θ2) from hanging (rad)."""
        theta1 = self.joint_position("shoulder")
        return theta1, theta1 + self.joint_position("elbow")


def _make_env(task: str, **kwargs):
    return make_environment(Physics, RIG.task(task), **kwargs)


@SUITE.add(*RIG.task("balance").tags)
def balance(**kwargs):
    """Keep both links upright (up–up); smooth reward, 10 s."""
    return _make_env("balance", **kwargs)


@SUITE.add(*RIG.task("balance_sparse").tags)
def balance_sparse(**kwargs):
    """Keep both links upright (up–up); sparse reward, 10 s."""
    return _make_env("balance_sparse", **kwargs)


@SUITE.add(*RIG.task("swingup").tags)
def swingup(**kwargs):
    """Swing both links up from hanging and hold them; smooth reward, 20 s."""
    return _make_env("swingup", **kwargs)


@SUITE.add(*RIG.task("swingup_sparse").tags)
def swingup_sparse(**kwargs):
    """Swing both links up from hanging and hold them; sparse reward, 20 s."""
    return _make_env("swingup_sparse", **kwargs)


@SUITE.add(*RIG.task("balance_down_up").tags)
def balance_down_up(**kwargs):
    """Keep link 1 hanging and link 2 upright; smooth reward, 10 s."""
    return _make_env("balance_down_up", **kwargs)


@SUITE.add(*RIG.task("balance_up_down").tags)
def balance_up_down(**kwargs):
    """Keep link 1 upright and link 2 hanging; smooth reward, 10 s."""
    return _make_env("balance_up_down", **kwargs)
