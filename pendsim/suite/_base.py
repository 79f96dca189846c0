"""What the three domains share: the Physics accessors, the Task, and the factory.

Each domain module (``cartpole.py`` …) holds its observation table, its ``Physics`` with the
rig's named accessors, ``get_model_and_assets`` and its ``SUITE``; the tasks themselves are
data (``_tasks.TASKS``) and the Task, the factories and the shared accessors live here, so the
three domains keep dm_control's shape without three copies of the same code.
"""

from __future__ import annotations

import collections
import os
from types import ModuleType

os.environ.setdefault("MUJOCO_GL", "egl")  # no display here: dm_control must not try GLFW

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base
from dm_control.utils import (
    containers,
    rewards,
)
from dm_env import specs

from controllers.swingup import wrap_angle
from pendsim.linearize import steps_per_sample
from pendsim.simulate import quantize
from pendsim.suite._tasks import TASKS, Goal

_VELOCITY_RANGE = 100.0  # rad/s or m/s: the bound stated for the true velocities


class RigPhysics(dm_mujoco.Physics):
    """Named accessors on a pendsim rig (never positional indexing)."""

    rig: ModuleType  # set by each domain's subclass

    def joint_position(self, joint: str) -> float:
        """True position of ``joint`` (m or rad, MuJoCo's relative hinge angle)."""
        return float(np.ravel(self.named.data.qpos[joint])[0])

    def joint_velocity(self, joint: str) -> float:
        """True velocity of ``joint`` (m/s or rad/s)."""
        return float(np.ravel(self.named.data.qvel[joint])[0])

    def encoder(self, sensor: str) -> float:
        """What the encoder reads: the joint position rounded to whole counts."""
        step = float(self.named.model.numeric_data[f"{sensor}_resolution"][0])
        return float(quantize(self.named.data.sensordata[sensor][0], step))

    def control_input(self) -> float:
        """The actuator's input (V or N)."""
        return float(np.ravel(self.named.data.ctrl[self.rig.ACTUATOR])[0])

    def absolute_angles(self) -> np.ndarray:
        """The report's absolute angles, from upright for the cart rigs (θ1, θ2 …)."""
        qpos = [self.joint_position(j) for j in self.rig.JOINTS]
        report = self.rig.to_report(np.concatenate([qpos, np.zeros(len(qpos))]))
        names = self.rig.REPORT_MAP.state_names
        return np.array(
            [
                report[names.index(n)]
                for n in names
                if n.startswith("theta") and not n.endswith("_dot")
            ]
        )

    def cart_at_stop(self) -> bool:
        """Whether the cart has reached an end stop (cart rigs only)."""
        slider = self.named.model.jnt_range["slider"]
        return abs(self.joint_position("slider")) >= slider[1] - 1e-3


class RigTask(base.Task):
    """Balance or swing up a rig; rewards in [0, 1] from ``rewards.tolerance``."""

    def __init__(
        self,
        rig: ModuleType,
        goal: Goal,
        *,
        observe_state: bool = False,
        reset_noise_scale: float = 0.02,
        random=None,
    ) -> None:
        if reset_noise_scale < 0:
            raise ValueError(f"reset_noise_scale must be >= 0; got {reset_noise_scale}")
        self._rig = rig
        self._goal = goal
        self._observe_state = observe_state
        self._noise = reset_noise_scale
        super().__init__(random=random)

    def initialize_episode(self, physics: RigPhysics) -> None:
        """Start at the goal's nominal configuration plus noise of ``reset_noise_scale``
        (rad on the angles, ×0.5 m/rad on the cart, rad/s on the rates); 0 is exact."""
        rig = self._rig
        n = len(rig.JOINTS)
        report = np.zeros(2 * n)
        names = rig.REPORT_MAP.state_names
        angles = [i for i, s in enumerate(names) if s.startswith("theta") and "_dot" not in s]
        for index, value in zip(angles, self._goal.start, strict=True):
            report[index] = value
        noise = self._noise * self.random.standard_normal(2 * n)
        if "x" in names:
            noise[names.index("x")] *= 0.5
        x = rig.from_report(report + noise)
        for i, joint in enumerate(rig.JOINTS):
            physics.named.data.qpos[joint] = x[i]
            physics.named.data.qvel[joint] = x[n + i]
        super().initialize_episode(physics)

    def get_observation(self, physics: RigPhysics) -> collections.OrderedDict:
        """Encoder readings (quantised), and the true velocities with ``observe_state``."""
        obs = collections.OrderedDict()
        for sensor in self._rig.SENSORS:
            obs[sensor] = np.array([physics.encoder(sensor)])
        if self._observe_state:
            for joint in self._rig.JOINTS:
                obs[f"{joint}_velocity"] = np.array([physics.joint_velocity(joint)])
        return obs

    def observation_spec(self, physics: RigPhysics) -> collections.OrderedDict:
        """Bounded specs: the cart inside its travel, angles unbounded (incremental encoders)."""
        out = collections.OrderedDict()
        for sensor in self._rig.SENSORS:
            joint = sensor.removesuffix("_encoder")
            if joint == "slider":
                low, high = physics.named.model.jnt_range["slider"]
            else:
                low, high = -np.inf, np.inf
            out[sensor] = specs.BoundedArray((1,), np.float64, low, high, name=sensor)
        if self._observe_state:
            for joint in self._rig.JOINTS:
                name = f"{joint}_velocity"
                out[name] = specs.BoundedArray(
                    (1,), np.float64, -_VELOCITY_RANGE, _VELOCITY_RANGE, name=name
                )
        return out

    def get_reward(self, physics: RigPhysics) -> float:
        """Smooth: uprightness × centring × small control; sparse: 1 inside the target box."""
        error = wrap_angle(physics.absolute_angles() - np.array(self._goal.angles))
        limit = float(np.max(physics.named.model.actuator_ctrlrange[self._rig.ACTUATOR]))
        if "slider" in self._rig.JOINTS:
            half = float(physics.named.model.jnt_range["slider"][1])
            x = physics.joint_position("slider")
        else:
            half, x = 1.0, 0.0
        if self._goal.sparse:
            inside = rewards.tolerance(error, bounds=(-0.2, 0.2), margin=0)
            centred = rewards.tolerance(x, bounds=(-0.5 * half, 0.5 * half), margin=0)
            return float(np.prod(inside) * centred)
        upright = np.prod((np.cos(error) + 1) / 2)
        centred = (1 + rewards.tolerance(x, margin=half)) / 2
        small_control = (
            4
            + rewards.tolerance(
                physics.control_input() / limit, margin=1, value_at_margin=0, sigmoid="quadratic"
            )
        ) / 5
        return float(upright * centred * small_control)

    def get_termination(self, physics: RigPhysics) -> float | None:
        """Discount 0 when a cart reaches its end stop; otherwise the time limit ends it."""
        if "slider" in self._rig.JOINTS and physics.cart_at_stop():
            return 0.0
        return None


def make_environment(
    physics_type: type[RigPhysics],
    goal: Goal,
    *,
    time_limit: float,
    params=None,
    observe_state: bool = False,
    reset_noise_scale: float = 0.02,
    random=None,
    environment_kwargs: dict | None = None,
) -> control.Environment:
    """The shared ``_make_env`` of the domains."""
    rig = physics_type.rig
    physics = physics_type.from_xml_string(rig.build_spec(params).to_xml())
    model = physics.model
    kwargs = dict(environment_kwargs or {})
    control_timestep = kwargs.pop("control_timestep", rig.CONTROL_PERIOD)
    steps_per_sample(model, control_timestep, name="control_timestep")
    task = RigTask(
        rig, goal, observe_state=observe_state, reset_noise_scale=reset_noise_scale, random=random
    )
    return control.Environment(
        physics, task, time_limit=time_limit, control_timestep=control_timestep, **kwargs
    )


def task_suite(physics_type: type[RigPhysics]) -> containers.TaggedTasks:
    """The domain's ``SUITE``: one registered factory per task of ``_tasks.TASKS``."""
    suite = containers.TaggedTasks()
    domain = physics_type.rig.NAME
    for name, spec in TASKS[domain].items():

        def factory(
            time_limit=spec.time_limit,
            random=None,
            environment_kwargs=None,
            _goal=spec.goal,
            **task_kwargs,
        ):
            return make_environment(
                physics_type,
                _goal,
                time_limit=time_limit,
                random=random,
                environment_kwargs=environment_kwargs,
                **task_kwargs,
            )

        factory.__name__ = name
        kind = "sparse" if spec.goal.sparse else "smooth"
        factory.__doc__ = f"``{domain}/{name}``: {kind} reward, {spec.time_limit:g} s episodes."
        suite.add(*spec.tags)(factory)
    return suite


__all__ = ["Goal", "RigPhysics", "RigTask", "make_environment", "task_suite"]
