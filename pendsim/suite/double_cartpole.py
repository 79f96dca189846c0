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
"""

from __future__ import annotations

from pendsim.suite._base import RigPhysics, task_suite
from pendsim.systems import double_cartpole as rig


class Physics(RigPhysics):
    """The double cart-pole's named accessors."""

    rig = rig

    def cart_position(self) -> float:
        """Cart position x (m)."""
        return self.joint_position("slider")

    def pole_angles(self) -> tuple[float, float]:
        """Absolute pole angles (θ1, θ2) from upright (rad)."""
        theta1 = self.joint_position("hinge_1")
        return theta1, theta1 + self.joint_position("hinge_2")


def get_model_and_assets() -> tuple[str, dict]:
    """The shipped MJCF and its (empty) assets, as dm_control's domains return them."""
    return rig.build_spec().to_xml(), {}


SUITE = task_suite(Physics)
