"""Learn double_cartpole/balance from reward alone with ARS, next to the LQR policy's score.

A benchmark, not a test: it prints the learning curve (mean reward per step of the perturbed
rollouts, and of the current policy) beside the documented LQR policy's on the same task.
The learner sees the encoders and the true velocities (``observe_state=True``) at 10 ms and
only the task's reward. Seen here with the defaults (seed 0): the ARS policy passes 0.99 per
step within about 10 iterations and settles near 0.997, against the LQR policy's 0.999.
With ``--running-stats`` (V2) the same budget learns far less (about 0.5).

    python scripts/learn_double_cartpole.py --iterations 30
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from controllers.ars import ARSConfig, LinearPolicy, RunningStats, ars_iteration
from pendsim import suite
from pendsim.policies import policy

DOMAIN, TASK = "double_cartpole", "balance"


def _flat(observation) -> np.ndarray:
    return np.concatenate([np.ravel(v) for v in observation.values()])


def mean_reward(env, act) -> tuple[float, list[np.ndarray]]:
    """Mean reward per step of one episode under ``act(time_step)``, and what was observed."""
    time_step = env.reset()
    rewards, seen = [], []
    while not time_step.last():
        seen.append(_flat(time_step.observation))
        time_step = env.step(act(time_step))
        rewards.append(time_step.reward)
    return float(np.mean(rewards)), seen


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episode-seconds", type=float, default=3.0)
    parser.add_argument(
        "--control-timestep",
        type=float,
        default=0.01,
        help="the learner's period, s (the LQR policy runs at its own 1 ms)",
    )
    parser.add_argument("--step-size", type=float, default=0.05)
    parser.add_argument("--noise", type=float, default=0.05)
    parser.add_argument("--directions", type=int, default=16)
    parser.add_argument("--top", type=int, default=4)
    parser.add_argument(
        "--running-stats",
        action="store_true",
        help="normalise observations by running statistics (ARS V2) instead of "
        "fixed nominal sizes (0.1 m or rad, 1 m/s or rad/s: V1)",
    )
    args = parser.parse_args(argv)

    task = {"observe_state": True, "time_limit": args.episode_seconds}
    lqr_env = suite.load(DOMAIN, TASK, task_kwargs={**task, "random": args.seed})
    lqr_score, _ = mean_reward(lqr_env, policy(DOMAIN, TASK))

    rng = np.random.default_rng(args.seed)
    env = suite.load(
        DOMAIN,
        TASK,
        task_kwargs={**task, "random": args.seed},
        environment_kwargs={"control_timestep": args.control_timestep},
    )
    limit = float(env.action_spec().maximum[0])
    n_obs = sum(int(np.prod(s.shape)) for s in env.observation_spec().values())

    starts = iter(range(10**9))

    def rollout(linear: LinearPolicy, start: int | None = None):
        # The + and − perturbations of one direction start from the same state (common
        # random numbers), so their difference measures the direction, not the start.
        env.task.random.seed(args.seed * 7919 + (next(starts) // 2 if start is None else start))
        # the policy's output is in units of the force limit, so its gains are O(1)
        score, seen = mean_reward(
            env, lambda ts: limit * np.clip(linear(scale(_flat(ts.observation))), -1.0, 1.0)
        )
        return score, np.array(seen)

    m, stats = np.zeros((1, n_obs)), RunningStats.empty(n_obs)
    config = ARSConfig(
        step_size=args.step_size,
        noise=args.noise,
        n_directions=args.directions,
        top_directions=args.top,
    )
    nominal = np.array(
        [1.0 if name.endswith("_velocity") else 0.1 for name in env.observation_spec()]
    )

    def scale(observation: np.ndarray) -> np.ndarray:
        return observation if args.running_stats else observation / nominal

    print(f"{DOMAIN}/{TASK}, {args.episode_seconds:g} s episodes; mean reward per step")
    print(f"LQR policy (1 ms, encoders + its observer): {lqr_score:.3f}")
    print(f"{'iteration':>9} {'ARS explore':>12} {'ARS policy':>11}")
    for iteration in range(1, args.iterations + 1):
        m, stats, explore = ars_iteration(m, stats, rollout, rng, config)
        if not args.running_stats:  # V1: the statistics are not used
            stats = RunningStats(0.0, np.zeros(n_obs), np.zeros(n_obs))
        current, _ = rollout(LinearPolicy(m, stats.mean, stats.std), start=10**6)
        print(f"{iteration:>9} {explore:>12.3f} {current:>11.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
