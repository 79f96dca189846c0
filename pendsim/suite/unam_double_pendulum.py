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
"""

from __future__ import annotations

from pendsim.suite._base import RigPhysics, task_suite
from pendsim.systems import unam_double_pendulum as rig


class Physics(RigPhysics):
    """The UNAM pendulum's named accessors."""

    rig = rig

    def link_angles(self) -> tuple[float, float]:
        """Absolute link angles (θ1, θ2) from hanging (rad)."""
        theta1 = self.joint_position("shoulder")
        return theta1, theta1 + self.joint_position("elbow")


def get_model_and_assets() -> tuple[str, dict]:
    """The shipped MJCF and its (empty) assets, as dm_control's domains return them."""
    return rig.build_spec().to_xml(), {}


SUITE = task_suite(Physics)
