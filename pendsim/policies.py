"""The documented designs as dm_control policies: ``policy(time_step) -> action``.

A policy works from the observation alone (the quantised encoders), running the design's own
observer; it resets its state at the first step of every episode. Use it with
``dm_control.viewer.launch(env, policy=...)`` or any loop over ``env.step``. Which design a
task's policy runs by default is part of the task's declaration (``TaskSpec.policy``).
"""

from __future__ import annotations

import numpy as np

from controllers.laws import Law
from pendsim import rigs
from pendsim.designs import runnable_law
from pendsim.errors import InputError
from pendsim.params import RigParams
from pendsim.rig import Rig


class DesignPolicy:
    """A design's discrete law fed by the encoder observations of a ``pendsim.suite`` task."""

    def __init__(self, law: Law, *, reference: float = 0.0) -> None:
        self.law = law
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
        y = np.array(
            [float(np.ravel(time_step.observation[s])[0]) for s in self.law.signals.outputs]
        )
        self._state, u, _ = self.law.step(self._state, y, self.reference)
        return np.asarray(u, dtype=float).reshape(1)


def policy(
    rig: str | Rig,
    task: str,
    *,
    design: str | None = None,
    params: RigParams | None = None,
) -> DesignPolicy:
    """The policy for ``rig/task``: its task's default design, or ``design`` by name."""
    rig = rigs.get(rig)
    spec = rig.task(task)
    if design is None:
        if spec.policy is None:
            known = ", ".join(
                f"{name}/{t.name}"
                for name, other in rigs.RIGS.items()
                for t in other.tasks
                if t.policy is not None
            )
            raise InputError(
                f"no documented design for {rig.name}/{task}; policies exist for: {known}"
            )
        design = spec.policy
    return DesignPolicy(runnable_law(rig, design, params))


def check_timestep(env, policy_: DesignPolicy) -> None:
    """``InputError`` unless ``env``'s control timestep is the one the policy was designed at."""
    if abs(env.control_timestep() - policy_.dt) > 1e-12:
        raise InputError(
            f"the environment steps every {env.control_timestep()} s; the policy "
            f"was designed for {policy_.dt} s"
        )
