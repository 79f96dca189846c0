"""A rig's dm_control task: the Physics with named accessors, the Task, and the one factory
that builds any declared task of any rig. Everything reads the rig's declaration (kind,
joints, sensors, angle zero, tasks), never names."""

from __future__ import annotations

import collections
import functools

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base
from dm_control.utils import rewards
from dm_env import specs

from controllers.angles import wrap_angle
from pendsim.assets import common_includes
from pendsim.encoders import quantize
from pendsim.errors import InputError
from pendsim.mjstate import steps_per_sample
from pendsim.rig import Rig
from pendsim.tasks import TaskSpec

VELOCITY_RANGE = 100.0  # rad/s or m/s: the bound stated for the true velocities
CART_NOISE_SCALE = 0.5  # m per rad: the cart's share of the reset noise
SPARSE_ANGLE_BAND = 0.2  # rad: the sparse reward's box about the goal angles
SPARSE_CART_BAND = 0.5  # of the half-travel: the sparse reward's box about the rail centre
STOP_MARGIN = 1e-3  # m: a cart this close to its end stop has hit it


class RigPhysics(dm_mujoco.Physics):
    """Named accessors on a pendsim rig (never positional indexing); ``rig`` is set when the
    environment is made."""

    rig: Rig

    def joint_position(self, joint: str) -> float:
        """True position of ``joint`` (m or rad, MuJoCo's relative hinge angle)."""
        return float(np.ravel(self.named.data.qpos[joint])[0])

    def joint_velocity(self, joint: str) -> float:
        """True velocity of ``joint`` (m/s or rad/s)."""
        return float(np.ravel(self.named.data.qvel[joint])[0])

    def encoder(self, sensor: str) -> float:
        """What the sensor reads: an encoder's joint position rounded to whole counts (a
        sensor of step 0, a velocity sensor say, as it is)."""
        step = float(self.named.model.numeric_data[f"{sensor}_resolution"][0])
        value = float(self.named.data.sensordata[sensor][0])
        return value if step == 0 else float(quantize(value, step))

    def control_input(self) -> float:
        """The actuator's input (V or N)."""
        return float(np.ravel(self.named.data.ctrl[self.rig.actuator])[0])

    def absolute_angles(self) -> np.ndarray:
        """The report's absolute pendulum angles (θ, or θ1, θ2), from the rig's angle zero."""
        return self.rig.absolute_angles([self.joint_position(j) for j in self.rig.joint_names])

    def cart_position(self) -> float:
        """A cart rig's cart position (m); ``InputError`` on an arm."""
        cart = self.rig.cart
        if cart is None:
            raise InputError(f"{self.rig.name} has no cart")
        return self.joint_position(cart.name)

    def cart_at_stop(self) -> bool:
        """Whether the cart has reached an end stop (always False for an arm)."""
        cart = self.rig.cart
        if cart is None:
            return False
        high = float(self.named.model.jnt_range[cart.name][1])
        return abs(self.joint_position(cart.name)) >= high - STOP_MARGIN


@functools.cache
def physics_type(rig: Rig) -> type[RigPhysics]:
    """The rig's ``Physics`` class: :class:`RigPhysics` with ``rig`` set (a class of its own,
    so a copied physics keeps it)."""
    return type(f"{rig.name.title().replace('_', '')}Physics", (RigPhysics,), {"rig": rig})


class RigTask(base.Task):
    """Balance or swing up a rig; rewards in [0, 1] from ``rewards.tolerance``."""

    def __init__(
        self,
        rig: Rig,
        spec: TaskSpec,
        *,
        observe_state: bool = False,
        reset_noise_scale: float = 0.02,
        random=None,
    ) -> None:
        if reset_noise_scale < 0:
            raise InputError(f"reset_noise_scale must be >= 0; got {reset_noise_scale}")
        self._rig = rig
        self._spec = spec
        self._observe_state = observe_state
        self._noise = reset_noise_scale
        super().__init__(random=random)

    def initialize_episode(self, physics: RigPhysics) -> None:
        """Start at the task's absolute angles plus Gaussian noise of ``reset_noise_scale``
        (rad on each angle and rad/s on each rate, ×0.5 m/rad on the cart); 0 is exact."""
        rig = self._rig
        n = len(rig.joints)
        noise = self._noise * self.random.standard_normal(2 * n)
        hinges = [i for i, j in enumerate(rig.joints) if j.kind == "hinge"]
        cart = CART_NOISE_SCALE * noise[0] if rig.cart is not None else 0.0
        qpos = rig.joint_positions(np.array(self._spec.start) + noise[hinges], cart=cart)
        rates = noise[n:].copy()
        if rig.cart is not None:
            rates[0] *= CART_NOISE_SCALE
        qvel = np.linalg.solve(np.asarray(rig.report_map.absolute, dtype=float), rates)
        for i, joint in enumerate(rig.joint_names):
            physics.named.data.qpos[joint] = qpos[i]
            physics.named.data.qvel[joint] = qvel[i]
        super().initialize_episode(physics)

    def get_observation(self, physics: RigPhysics) -> collections.OrderedDict:
        """Encoder readings (quantised), and the true velocities with ``observe_state``."""
        obs = collections.OrderedDict()
        for sensor in self._rig.sensors:
            obs[sensor] = np.array([physics.encoder(sensor)])
        if self._observe_state:
            for joint in self._rig.joint_names:
                obs[f"{joint}_velocity"] = np.array([physics.joint_velocity(joint)])
        return obs

    def observation_spec(self, physics: RigPhysics) -> collections.OrderedDict:
        """Bounded specs: the cart inside its travel, angles unbounded (incremental encoders)."""
        out = collections.OrderedDict()
        for joint in self._rig.joints:
            if joint.kind == "slide":
                low, high = physics.named.model.jnt_range[joint.name]
            else:
                low, high = -np.inf, np.inf
            out[joint.sensor] = specs.BoundedArray((1,), np.float64, low, high, name=joint.sensor)
        for joint in self._rig.joints:
            if joint.rate_sensor:  # a measured velocity
                out[joint.rate_sensor] = specs.BoundedArray(
                    (1,), np.float64, -VELOCITY_RANGE, VELOCITY_RANGE, name=joint.rate_sensor
                )
        if self._observe_state:
            for joint_name in self._rig.joint_names:
                name = f"{joint_name}_velocity"
                out[name] = specs.BoundedArray(
                    (1,), np.float64, -VELOCITY_RANGE, VELOCITY_RANGE, name=name
                )
        return out

    def get_reward(self, physics: RigPhysics) -> float:
        """Smooth: uprightness × centring × small control, 1 exactly at the goal at rest with
        zero input; sparse: 1 inside the goal's box (every angle within 0.2 rad, the cart in
        the middle half of its rail), 0 outside."""
        error = wrap_angle(physics.absolute_angles() - np.array(self._spec.goal))
        limit = float(np.max(physics.named.model.actuator_ctrlrange[self._rig.actuator]))
        cart = self._rig.cart
        if cart is not None:
            half = float(physics.named.model.jnt_range[cart.name][1])
            x = physics.joint_position(cart.name)
        else:
            half, x = 1.0, 0.0
        if self._spec.sparse:
            band = (-SPARSE_ANGLE_BAND, SPARSE_ANGLE_BAND)
            inside = rewards.tolerance(error, bounds=band, margin=0)
            box = SPARSE_CART_BAND * half
            centred = rewards.tolerance(x, bounds=(-box, box), margin=0)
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
        if physics.cart_at_stop():
            return 0.0
        return None


def make_environment(
    rig: Rig,
    spec: TaskSpec,
    *,
    time_limit: float | None = None,
    params=None,
    observe_state: bool = False,
    reset_noise_scale: float = 0.02,
    random=None,
    environment_kwargs: dict | None = None,
) -> control.Environment:
    """The environment of ``rig``'s task ``spec``: the rig's model built from ``params``
    (default documented), episodes of ``time_limit`` s (default the task's), stepped at the
    rig's control period unless ``environment_kwargs`` gives ``control_timestep``."""
    physics = physics_type(rig).from_xml_string(rig.mjcf(params), assets=common_includes())
    kwargs = dict(environment_kwargs or {})
    control_timestep = kwargs.pop("control_timestep", rig.control_period)
    steps_per_sample(physics.model, control_timestep, name="control_timestep")
    task = RigTask(
        rig, spec, observe_state=observe_state, reset_noise_scale=reset_noise_scale, random=random
    )
    return control.Environment(
        physics,
        task,
        time_limit=spec.time_limit if time_limit is None else time_limit,
        control_timestep=control_timestep,
        **kwargs,
    )


__all__ = ["RigPhysics", "RigTask", "make_environment", "physics_type"]
