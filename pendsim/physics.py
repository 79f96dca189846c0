"""The physics of the sampled-data runner, as a public back-end: runs advanced one control
period at a time with their input held, by ``mj_step`` on one ``MjData`` (:class:`StepPhysics`,
one run, its state as Python floats) or by ``mujoco.rollout`` on a thread pool
(:class:`RolloutPhysics`, a batch, its state as one numpy column per state), from a zero
constraint warm start every period on both (rollout does not return the warm start), so both
give the same numbers. The runner (:mod:`pendsim.simulate`), identification (an open-loop
replay of a recorded input, :meth:`RolloutPhysics.run_held`) and the bench use it through this
API.

Both give the state ``x = [qpos; qvel]`` in joint order as a list, one entry per state: a
float for the one run, a column ``(N,)`` for a batch (what the runner's lanes are).
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout
from numpy.typing import ArrayLike

from pendsim.errors import InputError
from pendsim.mjstate import StateMap

FULL_PHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROLS = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED


def can_constrain(model: mujoco.MjModel) -> bool:
    """Whether MuJoCo's constraint solver (the only user of the warm start) can ever run: a
    limited joint or tendon, contacts, equality constraints or dry friction."""
    contact_off = bool(model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return bool(
        model.jnt_limited.any()
        or (model.ntendon and model.tendon_limited.any())
        or not contact_off
        or model.neq
        or model.dof_frictionloss.any()
        or (model.ntendon and model.tendon_frictionloss.any())
    )


class StepPhysics:
    """One run on one ``MjData``, stepped with ``mj_step``; its state as Python floats."""

    def __init__(self, model: mujoco.MjModel, x0: ArrayLike, names: StateMap) -> None:
        """The run of ``model`` from ``x0 = [qpos; qvel]``, states by ``names``."""
        self.model = model
        self.data = mujoco.MjData(model)
        names.set(self.data, x0, np.zeros(len(names.input_names)))
        mujoco.mj_forward(model, self.data)
        q_at, v_at = names.addresses()
        self._in_order = list(q_at) == list(range(model.nq)) and list(v_at) == list(range(model.nv))
        self._at = [int(a) for a in q_at], [int(a) for a in v_at]
        self._constrained = can_constrain(model)

    @property
    def time(self) -> float:
        """The run's time, s."""
        return self.data.time

    def state(self) -> list[float]:
        """``[qpos; qvel]`` in joint order, as floats."""
        q, v = self.data.qpos.tolist(), self.data.qvel.tolist()
        if self._in_order:
            return q + v
        q_at, v_at = self._at
        return [q[a] for a in q_at] + [v[a] for a in v_at]

    def advance(self, u: float, n_steps: int, forces: np.ndarray | None = None) -> None:
        """``n_steps`` physics steps with the input ``u`` held and, if given, the generalised
        forces ``forces (n_steps, nv)`` of each step."""
        data = self.data
        data.ctrl[0] = u
        if self._constrained:
            data.qacc_warmstart.fill(0.0)  # as every rollout period starts
        if forces is None:
            mujoco.mj_step(self.model, data, n_steps)
            return
        for j in range(n_steps):
            data.qfrc_applied[:] = forces[j]
            mujoco.mj_step(self.model, data)
        data.qfrc_applied[:] = 0.0

    def close(self) -> None:
        """Nothing to release."""


class RolloutPhysics:
    """Every run's full-physics state, advanced by ``mujoco.rollout`` (multithreaded C) with
    its controls held; the states carried between calls, each call from a zero warm start."""

    def __init__(
        self, models: Sequence[mujoco.MjModel], x0: np.ndarray, names: StateMap, threads: int
    ) -> None:
        """Runs of ``models`` (one per run) from ``x0 (N, nx)`` on ``threads`` threads."""
        self.models = list(models)
        model = self.models[0]
        self.nstate = mujoco.mj_stateSize(model, FULL_PHYSICS)
        self.columns = names.state_columns(model)
        self.nu, self.nv = model.nu, model.nv
        self.state = np.empty((len(x0), self.nstate))
        for i, x in enumerate(x0):
            data = mujoco.MjData(self.models[i])
            names.set(data, x, np.zeros(self.nu))
            mujoco.mj_getState(self.models[i], data, self.state[i], FULL_PHYSICS)
        self.pool = mj_rollout.Rollout(nthread=threads)
        self.datas = [mujoco.MjData(model) for _ in range(max(threads, 1))]

    @property
    def time(self) -> float:
        """The runs' common time, s."""
        return float(self.state[0, 0])

    def states(self) -> np.ndarray:
        """Every run's ``[qpos; qvel]``, ``(N, nx)``."""
        return self.state[:, self.columns]

    def state_columns(self) -> list[np.ndarray]:
        """``[qpos; qvel]`` in joint order, one column ``(N,)`` per state."""
        return [self.state[:, c] for c in self.columns]

    def advance(self, u: np.ndarray, n_steps: int, forces: np.ndarray | None = None) -> None:
        """``n_steps`` physics steps of every run with its input ``u (N,)`` held and, if
        given, the generalised forces ``forces (N, n_steps, nv)`` of each step."""
        n = len(self.state)
        control = np.zeros((n, n_steps, self.nu + self.nv))
        control[:, :, 0] = np.asarray(u, dtype=float).reshape(n)[:, None]
        if forces is not None:
            control[:, :, self.nu :] = forces
        self._rollout(control)

    def run_held(self, u: np.ndarray, n_steps: int) -> np.ndarray:
        """Open loop in one rollout call: the input ``u[:, k]`` (``(runs, periods, nu)``) held
        over period k of ``n_steps``; the states ``[qpos; qvel]`` at the end of each period,
        ``(runs, periods, 2·nv)``."""
        control = np.zeros((len(self.state), u.shape[1] * n_steps, self.nu + self.nv))
        control[:, :, : self.nu] = np.repeat(u, n_steps, axis=1)
        out = self._rollout(control)
        return out[:, n_steps - 1 :: n_steps][:, :, self.columns]

    def run_steps(self, u: np.ndarray, n_steps: int) -> np.ndarray:
        """Open loop in one rollout call: the input ``u[:, i]`` (``(runs, steps, nu)``) over
        physics step i; the states ``[qpos; qvel]`` at the end of every ``n_steps``,
        ``(runs, steps // n_steps, 2·nv)``."""
        control = np.zeros((len(self.state), u.shape[1], self.nu + self.nv))
        control[:, :, : self.nu] = u
        out = self._rollout(control)
        return out[:, n_steps - 1 :: n_steps][:, :, self.columns]

    def _rollout(self, control: np.ndarray) -> np.ndarray:
        # every run from its state through ``control`` (inputs, then generalised forces per
        # physics step), from a zero warm start; the full-physics state after each step
        n, n_steps = control.shape[:2]
        out = np.empty((n, n_steps, self.nstate))
        self.pool.rollout(
            self.models,
            self.datas,
            self.state,
            control,
            control_spec=CONTROLS,
            nstep=n_steps,
            initial_warmstart=np.zeros((n, self.nv)),
            state=out,
            sensordata=np.empty((n, n_steps, self.models[0].nsensordata)),
            skip_checks=True,
        )
        self.state = out[:, -1].copy()
        return out

    def keep(self, rows: np.ndarray) -> None:
        """Go on with the runs ``rows`` only."""
        self.models = [self.models[i] for i in rows]
        self.state = self.state[rows]

    def close(self) -> None:
        """Release the rollout threads."""
        self.pool.close()


def threads(threads: int | None = None) -> int:
    """How many threads a rollout uses: ``threads``, checked, or the cores this process may
    use."""
    if threads is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1
    if int(threads) != threads or threads < 1:
        raise InputError(f"threads must be a whole number >= 1; got {threads}")
    return int(threads)


def advance_late(
    physics: StepPhysics | RolloutPhysics,
    held,
    u,
    late: int,
    n_steps: int,
    forces: np.ndarray | None,
) -> None:
    """One control period whose input arrives late: ``held`` for the first ``late`` physics
    steps, ``u`` for the rest (``forces`` split with them)."""
    if late:
        physics.advance(held, late, None if forces is None else forces[:late])
    if late < n_steps:
        physics.advance(u, n_steps - late, None if forces is None else forces[late:])


__all__ = [
    "CONTROLS",
    "FULL_PHYSICS",
    "RolloutPhysics",
    "StepPhysics",
    "advance_late",
    "can_constrain",
    "threads",
]
