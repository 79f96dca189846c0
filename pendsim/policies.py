"""The documented designs as dm_control policies: ``policy(time_step) -> action``.

A policy works from the observation alone (the quantised encoders), running the design's own
observer; it resets its state at the first step of every episode. Use it with
``dm_control.viewer.launch(env, policy=...)`` or any loop over ``env.step``.
"""

from __future__ import annotations

import numpy as np

from pendsim import systems
from pendsim.designs import designs_for

# The design each task's policy runs by default.
DEFAULT_DESIGNS = {
    ("cartpole", "balance"): "lqg",
    ("cartpole", "balance_sparse"): "lqg",
    ("cartpole", "swingup"): "swingup",
    ("cartpole", "swingup_sparse"): "swingup",
    ("double_cartpole", "balance"): "lqr",
    ("double_cartpole", "balance_sparse"): "lqr",
    ("unam_double_pendulum", "balance"): "pole_placement_digital",
    ("unam_double_pendulum", "balance_sparse"): "pole_placement_digital",
}


class DesignPolicy:
    """A design's discrete law fed by the encoder observations of a ``pendsim.suite`` task."""

    def __init__(self, law, sensors: tuple[str, ...], *, reference: float = 0.0) -> None:
        self.law = law
        self.sensors = tuple(sensors)
        self.reference = reference
        self._state = law.initial_state()

    @property
    def dt(self) -> float:
        """The period the law was designed for; the environment's control timestep must match."""
        return self.law.dt

    def reset(self) -> None:
        """Forget the estimate (done automatically at each episode's first step)."""
        self._state = self.law.initial_state()

    def __call__(self, time_step) -> np.ndarray:
        """The action (shape ``(1,)``, the rig's unit) for this time step."""
        if time_step.first():
            self.reset()
        y = np.array([float(np.ravel(time_step.observation[s])[0]) for s in self.sensors])
        self._state, u, _ = self.law.step(self._state, y, self.reference)
        return np.asarray(u, dtype=float).reshape(1)


def policy(domain: str, task: str, *, design: str | None = None, params=None) -> DesignPolicy:
    """The policy for ``domain/task``: its default design, or ``design`` by name."""
    rig = systems.get(domain)
    if design is None:
        try:
            design = DEFAULT_DESIGNS[(domain, task)]
        except KeyError:
            known = ", ".join(f"{d}/{t}" for d, t in DEFAULT_DESIGNS)
            raise ValueError(
                f"no documented design for {domain}/{task}; policies exist for: {known}"
            ) from None
    found = designs_for(rig.NAME, params)
    if design not in found or found[design].law is None:
        runnable = ", ".join(n for n, d in found.items() if d.law is not None)
        raise ValueError(f"unknown design {design!r} for {domain}; expected one of: {runnable}")
    return DesignPolicy(found[design].law, rig.SENSORS)


def check_timestep(env, policy_: DesignPolicy) -> None:
    """``ValueError`` unless ``env``'s control timestep is the one the policy was designed at."""
    if abs(env.control_timestep() - policy_.dt) > 1e-12:
        raise ValueError(
            f"the environment steps every {env.control_timestep()} s; the policy "
            f"was designed for {policy_.dt} s"
        )
