"""pendsim.suite: dm_control contract, observation tables, rewards, Gymnasium, policies."""

from __future__ import annotations

import dataclasses
import re
import unittest
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from dm_env import test_utils

import pendsim
from controllers.angles import wrap_angle
from pendsim import rigs, suite
from pendsim.policies import check_timestep, policy
from pendsim.suite import environment

ROOT = Path(__file__).resolve().parent.parent
# every rig's balance and swing-up, smooth and sparse, as dm_control's own domains have
BASIC_TASKS = {"balance", "balance_sparse", "swingup", "swingup_sparse"}
EXTRA_TASKS = {"unam_double_pendulum": {"balance_down_up", "balance_up_down"}}


def test_task_registry_is_shaped_like_dm_control_suite():
    expected = {r: BASIC_TASKS | EXTRA_TASKS.get(r, set()) for r in rigs.RIGS}
    assert {d: set(t) for d, t in suite.TASKS_BY_DOMAIN.items()} == expected
    assert set(suite.ALL_TASKS) == {(d, t) for d, ts in expected.items() for t in ts}
    assert set(suite.BENCHMARKING) <= set(suite.ALL_TASKS)
    assert ("cartpole", "balance") in suite.BENCHMARKING


# dm_env's contract tests, one TestCase per task (pytest collects unittest classes).
for _domain, _task in suite.ALL_TASKS:
    _name = f"TestContract_{_domain}_{_task}"
    globals()[_name] = type(
        _name,
        (test_utils.EnvironmentTestMixin, unittest.TestCase),
        {
            "make_object_under_test": (
                lambda self, d=_domain, t=_task: suite.load(d, t, task_kwargs={"random": 0})
            ),
        },
    )


def _table(rig: str) -> dict[str, tuple[str, float, float]]:
    # the rig's observation table in docs/rigs.md
    text = (ROOT / "docs" / "rigs.md").read_text(encoding="utf-8")
    section = text.split(f"\n## {rig}\n", 1)[1].split("\n## ", 1)[0]
    table = section.split("**Observations", 1)[1].split("\n\n", 2)[1]
    rows = {}
    for line in table.splitlines():
        match = re.match(r"\| (\w+) \| ([^|]+) \| ([^|]+) \| [^|]+ \|$", line.strip())
        if not match or match.group(1) == "name":
            continue
        name, unit, span = match.group(1), match.group(2).strip(), match.group(3).strip()
        low, high = (float(v) for v in span.strip("[]()").split(","))
        rows[name] = (unit, low, high)
    return rows


@pytest.mark.parametrize("domain", list(suite.TASKS_BY_DOMAIN))
def test_the_docs_observation_table_is_the_observation_spec(domain):
    table = _table(domain)
    for observe_state in (False, True):
        env = suite.load(domain, "balance", task_kwargs={"observe_state": observe_state})
        spec = env.observation_spec()
        expected = [n for n in table if observe_state or not n.endswith("_velocity")]
        assert list(spec) == expected
        for name, array in spec.items():
            unit, low, high = table[name]
            assert array.shape == (1,)
            bounds = [float(np.ravel(array.minimum)[0]), float(np.ravel(array.maximum)[0])]
            np.testing.assert_allclose(bounds, [low, high])
            assert unit in {"m", "rad", "m/s", "rad/s"}


@pytest.mark.parametrize(("domain", "task"), suite.ALL_TASKS)
def test_observations_rewards_and_memory(domain, task):
    env = suite.load(domain, task, task_kwargs={"random": 1, "observe_state": True})
    time_step = env.reset()
    previous = time_step.observation
    rng = np.random.default_rng(0)
    spec = env.action_spec()
    for _ in range(30):
        time_step = env.step(rng.uniform(spec.minimum, spec.maximum))
        assert 0.0 <= time_step.reward <= 1.0
        for name, value in time_step.observation.items():
            assert np.all(np.isfinite(value)), name
            assert not np.shares_memory(value, previous[name]), name
        previous = time_step.observation


@pytest.mark.parametrize(("domain", "task"), suite.ALL_TASKS)
def test_seeds_fix_the_start_and_different_seeds_differ(domain, task):
    def start(seed):
        env = suite.load(domain, task, task_kwargs={"random": seed, "observe_state": True})
        return np.concatenate(list(env.reset().observation.values()))

    np.testing.assert_array_equal(start(3), start(3))
    assert not np.array_equal(start(3), start(4))


@pytest.mark.parametrize("domain", list(suite.TASKS_BY_DOMAIN))
def test_zero_reset_noise_starts_exactly_at_the_goal(domain):
    env = suite.load(domain, "balance", task_kwargs={"reset_noise_scale": 0.0})
    physics = env.physics
    env.reset()
    x_goal = rigs.get(domain).equilibrium_state()
    for i, joint in enumerate(physics.rig.joint_names):
        assert physics.joint_position(joint) == pytest.approx(x_goal[i], abs=1e-15)
        assert physics.joint_velocity(joint) == 0.0


@pytest.mark.parametrize(("domain", "task"), [t for t in suite.ALL_TASKS if "swingup" in t[1]])
def test_swingup_tasks_start_hanging(domain, task):
    env = suite.load(domain, task, task_kwargs={"reset_noise_scale": 0.0})
    env.reset()
    rig = env.physics.rig
    np.testing.assert_allclose(
        wrap_angle(env.physics.absolute_angles() - rig.hanging), 0.0, atol=1e-15
    )


def _place(env, angles, cart: float = 0.0, control: float = 0.0) -> float:
    # put the rig at absolute angles (and the cart at ``cart``), at rest, and read the reward
    physics, rig = env.physics, env.physics.rig
    qpos = rig.joint_positions(angles, cart=cart)
    with physics.reset_context():
        for joint, value in zip(rig.joint_names, qpos, strict=True):
            physics.named.data.qpos[joint] = value
            physics.named.data.qvel[joint] = 0.0
        physics.named.data.ctrl[rig.actuator] = control
    return env.task.get_reward(physics)


@pytest.mark.parametrize(("domain", "task"), suite.ALL_TASKS)
def test_smooth_and_sparse_rewards_at_and_around_the_goal(domain, task):
    env = suite.load(domain, task)
    env.reset()
    rig, spec = env.physics.rig, rig_task(domain, task)
    goal = np.array(spec.goal)
    assert _place(env, goal) == 1.0  # exactly: at the goal, at rest, no input
    if spec.sparse:
        # 1 inside the ±0.2 rad box (every angle), 0 outside it; the cart counts too
        assert _place(env, goal + 0.19) == 1.0
        assert _place(env, goal + np.r_[0.21, np.zeros(len(goal) - 1)]) == 0.0
        if rig.cart is not None:
            half = float(env.physics.named.model.jnt_range[rig.cart.name][1])
            assert _place(env, goal, cart=0.49 * half) == 1.0
            assert _place(env, goal, cart=0.51 * half) == 0.0
    else:
        # each angle's error e costs (1 + cos e)/2; the whole input costs a fifth
        e = 0.7
        angles = goal + np.r_[e, np.zeros(len(goal) - 1)]
        assert _place(env, angles) == pytest.approx((1 + np.cos(e)) / 2, rel=1e-12)
        limit = float(env.physics.named.model.actuator_ctrlrange[rig.actuator][1])
        assert _place(env, goal, control=limit) == pytest.approx(0.8, rel=1e-12)


def rig_task(domain, task):
    return rigs.get(domain).task(task)


def test_cart_at_end_stop_ends_the_episode_with_discount_zero():
    env = suite.load("cartpole", "balance", task_kwargs={"random": 0})
    env.reset()
    for _ in range(2000):
        time_step = env.step(np.array([12.0]))
        if time_step.last():
            break
    assert time_step.last()
    assert time_step.discount == 0.0
    assert env.physics.cart_at_stop()


def test_control_timestep_defaults_and_is_checked():
    assert suite.load("unam_double_pendulum", "balance").control_timestep() == pytest.approx(0.005)
    assert suite.load("cartpole", "balance").control_timestep() == pytest.approx(0.001)
    env = suite.load("cartpole", "balance", environment_kwargs={"control_timestep": 0.002})
    assert env.control_timestep() == pytest.approx(0.002)
    with pytest.raises(ValueError, match=r"control_timestep = 0.0015 s is not a whole number"):
        suite.load("cartpole", "balance", environment_kwargs={"control_timestep": 0.0015})


def test_bad_names_list_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown rig 'pendulum'; expected one of: cartpole"):
        suite.load("pendulum", "balance")
    with pytest.raises(ValueError, match=r"unknown task 'walk' for cartpole; expected one of: "):
        suite.load("cartpole", "walk")
    with pytest.raises(ValueError, match=r"unknown task_kwargs \['colour'\]"):
        suite.load("cartpole", "balance", task_kwargs={"colour": "red"})
    with pytest.raises(ValueError, match=r"reset_noise_scale must be >= 0"):
        suite.load("cartpole", "balance", task_kwargs={"reset_noise_scale": -1.0})


def test_params_reach_the_physics():
    params = pendsim.rigs.get("cartpole").Params(m=0.6)
    env = suite.load("cartpole", "balance", task_kwargs={"params": params})
    assert env.physics.named.model.body_mass["pole"] == pytest.approx(0.6)


def _episode_rewards(env, act) -> tuple[list[float], object]:
    time_step = env.reset()
    rewards = []
    while not time_step.last():
        time_step = env.step(act(time_step))
        rewards.append(time_step.reward)
    return rewards, time_step


LONG_EPISODE = 3000  # steps: an episode longer than this takes over a second
BALANCE_POLICIES = [
    pytest.param(
        name,
        t.name,
        marks=[pytest.mark.slow] if t.time_limit / module.control_period > LONG_EPISODE else [],
        id=f"{name}-{t.name}",
    )
    for name, module in rigs.RIGS.items()
    for t in module.tasks
    if t.policy is not None and t.name.startswith("balance")
]


@pytest.mark.parametrize(("domain", "task"), BALANCE_POLICIES)
def test_documented_balance_policies_earn_at_least_0_9_per_step(domain, task):
    env = suite.load(domain, task, task_kwargs={"random": 0})
    act = policy(domain, task)
    check_timestep(env, act)
    rewards, last = _episode_rewards(env, act)
    assert last.discount == 1.0  # the time limit ended it, not an end stop
    assert np.mean(rewards) >= 0.9


@pytest.mark.slow
@pytest.mark.parametrize("domain", list(rigs.RIGS))
def test_swingup_policies_solve_the_task_and_hand_over(domain):
    env = suite.load(domain, "swingup", task_kwargs={"random": 0})
    act = policy(domain, "swingup")
    rewards, last = _episode_rewards(env, act)
    assert last.discount == 1.0  # never touched an end stop
    held = round(3.0 / act.dt)
    assert np.mean(rewards[-held:]) >= 0.9  # balanced over the last 3 s
    assert int(act._state.mode) == 1  # by the balance design, caught and kept
    # still upright at the end: within the sparse reward's box (0.2 rad) with margin
    angles = [env.physics.named.data.qpos[j.name] for j in rigs.get(domain).pendulum_joints]
    goal = rigs.get(domain).equilibrium_state()
    for joint, angle in zip(rigs.get(domain).pendulum_joints, angles, strict=True):
        index = rigs.get(domain).joint_names.index(joint.name)
        assert abs(wrap_angle(angle - goal[index])) < 0.05


def test_every_task_has_a_default_policy():
    missing = [
        f"{name}/{t.name}"
        for name, module in rigs.RIGS.items()
        for t in module.tasks
        if t.policy is None
    ]
    assert missing == []


def test_policy_errors_name_the_choices():
    rig = rigs.get("double_cartpole")
    bare = [dataclasses.replace(t, policy=None) if t.name == "swingup" else t for t in rig.tasks]
    with pytest.raises(ValueError, match=r"no documented design for double_cartpole/swingup"):
        policy(dataclasses.replace(rig, tasks=tuple(bare)), "swingup")
    with pytest.raises(ValueError, match=r"unknown design 'mpc' for cartpole; expected one of"):
        policy("cartpole", "balance", design="mpc")
    env = suite.load("cartpole", "balance", environment_kwargs={"control_timestep": 0.002})
    with pytest.raises(ValueError, match=r"steps every 0.002 s; the policy was designed for"):
        check_timestep(env, policy("cartpole", "balance"))


# Gymnasium's checker warns that angle observations are unbounded (they are: incremental
# encoders count without limit) and that actions are not normalised to [-1, 1] (they are
# volts and newtons, on purpose); those are the only warnings tolerated.
TOLERATED = (
    r".*observation space (minimum|maximum) value is (-)?infinity",
    r".*we recommend using a symmetric and normalized space",
)


@pytest.mark.parametrize("env_id", pendsim.GYMNASIUM_IDS)
def test_gymnasium_make_and_checker(env_id):
    from gymnasium.utils.env_checker import check_env

    assert env_id.startswith("pendsim/")
    assert env_id.endswith("-v0")
    env = gymnasium.make(env_id)
    with warnings.catch_warnings():
        for message in TOLERATED:
            warnings.filterwarnings("ignore", message=message, category=UserWarning)
        check_env(env.unwrapped)
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    env.close()


def test_every_task_has_a_gymnasium_id():
    expected = {f"pendsim/{d}-{t}-v0" for d, t in suite.ALL_TASKS}
    assert set(pendsim.GYMNASIUM_IDS) == expected
    assert expected <= set(gymnasium.registry)


def test_physics_accessors_are_named():
    env = suite.load("double_cartpole", "balance", task_kwargs={"reset_noise_scale": 0.0})
    env.reset()
    assert tuple(env.physics.absolute_angles()) == (0.0, 0.0)
    assert env.physics.cart_position() == 0.0
    assert env.physics.rig is rigs.get("double_cartpole")
    assert isinstance(env.physics, environment.RigPhysics)
    copy = env.physics.copy()  # a copy keeps its rig
    assert copy.rig is env.physics.rig


@pytest.mark.slow
def test_gymnasium_make_with_the_module_prefix_needs_no_import_of_pendsim():
    # Gymnasium 1.x loads no plugins: "pendsim:<id>" makes it import pendsim, which registers.
    import subprocess
    import sys

    code = (
        "import gymnasium\n"
        "env = gymnasium.make('pendsim:pendsim/cartpole-balance-v0')\n"
        "observation, _ = env.reset(seed=0)\n"
        "print(sorted(observation))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['hinge_encoder', 'slider_encoder']"


def test_registering_imports_neither_dm_control_nor_shimmy():
    import subprocess
    import sys

    code = "import sys, pendsim; print([m for m in ('dm_control', 'shimmy') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
