"""dm_control domain ``cartpole``: the belt-driven cart-pole (``pendsim.systems.cartpole``).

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
"""

from __future__ import annotations

from pendsim.suite._base import RigPhysics, task_suite
from pendsim.systems import cartpole as rig


class Physics(RigPhysics):
    """The cart-pole's named accessors."""

    rig = rig

    def cart_position(self) -> float:
        """Cart position x (m)."""
        return self.joint_position("slider")

    def pole_angle(self) -> float:
        """Pole angle θ from upright (rad)."""
        return self.joint_position("hinge")


def get_model_and_assets() -> tuple[str, dict]:
    """The shipped MJCF and its (empty) assets, as dm_control's domains return them."""
    return rig.build_spec().to_xml(), {}


SUITE = task_suite(Physics)
