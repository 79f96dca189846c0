"""dm_control domain ``double_cartpole``: the double inverted pendulum on a cart.

Tasks: ``balance``, ``balance_sparse`` (start near upright), ``swingup``, ``swingup_sparse``
(start hanging). Action: force on the cart in N, bounded by ``ctrlrange`` (±20 N). Control
timestep: 1 ms unless ``environment_kwargs={"control_timestep": …}``. An episode ends at its
time limit, or with discount 0 when the cart reaches an end stop.

Observations, by default what the encoders give (quantised to whole counts):

| name | unit | range | meaning |
|---|---|---|---|
| slider_encoder | m | [-1, 1] | cart position, 0.1 mm linear scale |
| hinge_1_encoder | rad | (-inf, inf) | lower pole from upright, 1.5 mrad counts |
| hinge_2_encoder | rad | (-inf, inf) | upper pole relative to the lower, 1.5 mrad counts |

With ``observe_state=True`` the true velocities are added:

| name | unit | range | meaning |
|---|---|---|---|
| slider_velocity | m/s | [-100, 100] | cart velocity |
| hinge_1_velocity | rad/s | [-100, 100] | lower pole angular velocity |
| hinge_2_velocity | rad/s | [-100, 100] | upper pole angular velocity, relative |

Rewards: ``(1 + cos e)/2`` per absolute-angle error ``e`` from upright × cart centring × small
force; the sparse tasks pay 1 with both poles inside ±0.2 rad and the cart in the middle half
of the rail, 0 elsewhere.
"""

from __future__ import annotations

from dm_control.utils import containers

from pendsim.suite._base import RigPhysics, make_environment
from pendsim.systems.double_cartpole import RIG

SUITE = containers.TaggedTasks()


class Physics(RigPhysics):
    """The double cart-pole's named accessors."""

    rig = RIG

    def cart_position(self) -> float:
        """Cart position x (m)."""
        return self.joint_position("slider")

    def pole_angles(self) -> tuple[float, float]:
        """Absolute pole angles (θ1, θ2) from upright (rad)."""
        theta1 = self.joint_position("hinge_1")
        return theta1, theta1 + self.joint_position("hinge_2")


def _make_env(task: str, **kwargs):
    return make_environment(Physics, RIG.task(task), **kwargs)


@SUITE.add(*RIG.task("balance").tags)
def balance(**kwargs):
    """Keep both poles upright from near upright; smooth reward, 10 s."""
    return _make_env("balance", **kwargs)


@SUITE.add(*RIG.task("balance_sparse").tags)
def balance_sparse(**kwargs):
    """Keep both poles upright from near upright; sparse reward, 10 s."""
    return _make_env("balance_sparse", **kwargs)


@SUITE.add(*RIG.task("swingup").tags)
def swingup(**kwargs):
    """Swing both poles up from hanging and hold them; smooth reward, 20 s."""
    return _make_env("swingup", **kwargs)


@SUITE.add(*RIG.task("swingup_sparse").tags)
def swingup_sparse(**kwargs):
    """Swing both poles up from hanging and hold them; sparse reward, 20 s."""
    return _make_env("swingup_sparse", **kwargs)
