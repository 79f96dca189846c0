"""dm_control domain ``cartpole``: the belt-driven cart-pole.

Tasks: ``balance``, ``balance_sparse`` (start near upright), ``swingup``, ``swingup_sparse``
(start hanging). Action: motor voltage in V, bounded by ``ctrlrange`` (±12 V). Control
timestep: 1 ms (the Arduino's loop) unless ``environment_kwargs={"control_timestep": …}``.
An episode ends at its time limit, or with discount 0 when the cart reaches an end stop.

Observations, by default what the encoders give (quantised to whole counts):

| name | unit | range | meaning |
|---|---|---|---|
| slider_encoder | m | [-0.16, 0.16] | cart position, linear encoder, 43 µm counts |
| hinge_encoder | rad | (-inf, inf) | pole angle from upright, incremental, 2.6 mrad counts |

With ``observe_state=True`` the true velocities are added:

| name | unit | range | meaning |
|---|---|---|---|
| slider_velocity | m/s | [-100, 100] | cart velocity |
| hinge_velocity | rad/s | [-100, 100] | pole angular velocity |

Rewards: ``(1 + cos e)/2`` per angle error ``e`` from upright × cart centring × small
voltage (1 at the goal at rest with 0 V); the sparse tasks pay 1 inside ±0.2 rad with the
cart in the middle half of the rail, 0 elsewhere.
"""

from __future__ import annotations

from dm_control.utils import containers

from pendsim.suite._base import RigPhysics, make_environment
from pendsim.systems.cartpole import RIG

SUITE = containers.TaggedTasks()


class Physics(RigPhysics):
    """The cart-pole's named accessors."""

    rig = RIG

    def cart_position(self) -> float:
        """Cart position x (m)."""
        return self.joint_position("slider")

    def pole_angle(self) -> float:
        """Pole angle θ from upright (rad)."""
        return self.joint_position("hinge")


def _make_env(task: str, **kwargs):
    return make_environment(Physics, RIG.task(task), **kwargs)


@SUITE.add(*RIG.task("balance").tags)
def balance(**kwargs):
    """Keep the pole upright from near upright; smooth reward, 10 s."""
    return _make_env("balance", **kwargs)


@SUITE.add(*RIG.task("balance_sparse").tags)
def balance_sparse(**kwargs):
    """Keep the pole upright from near upright; sparse reward, 10 s."""
    return _make_env("balance_sparse", **kwargs)


@SUITE.add(*RIG.task("swingup").tags)
def swingup(**kwargs):
    """Swing the pole up from hanging and hold it; smooth reward, 30 s."""
    return _make_env("swingup", **kwargs)


@SUITE.add(*RIG.task("swingup_sparse").tags)
def swingup_sparse(**kwargs):
    """Swing the pole up from hanging and hold it; sparse reward, 30 s."""
    return _make_env("swingup_sparse", **kwargs)
