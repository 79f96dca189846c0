"""The generalised forces the sampled-data runner applies on top of MuJoCo's own, one control
period at a time: the disturbances (a step or a Gaussian pulse on a joint), a smooth dry
friction ``−cf·atan(slope·q̇)`` a model declares in its numerics (DFKI's, which MuJoCo has no
element for), and an input beyond the actuator's range (a torque response that overshoots),
applied through the actuator's gain. The per-run values are lanes: a float for one run, a
column for a batch (:mod:`pendsim.simulate`)."""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np

from pendsim.mjstate import StateMap


def disturbance_forces(pushes, t: float, h: float, n_steps: int, nv: int) -> np.ndarray:
    # the generalised forces on each running run during each physics step of this period
    forces = np.zeros((len(pushes), n_steps, nv))
    for row, run in enumerate(pushes):
        for j in range(n_steps):
            now = t + j * h
            for dof, d in run:
                forces[row, j, dof] += d.force(now)
    return forces


def atan_friction(model: mujoco.MjModel, joints: Sequence[str]) -> np.ndarray:
    """Each joint's ``(cf, slope)`` of a smooth dry friction ``−cf·atan(slope·q̇)``, from the
    model's ``<joint>_atan_friction`` numerics (zeros where there is none), ``(n_joints, 2)``.
    MuJoCo has no such element; the runner applies it (see :func:`simulate_batch`)."""
    found = np.zeros((len(joints), 2))
    for i, joint in enumerate(joints):
        with contextlib.suppress(KeyError):  # none on this joint
            found[i] = model.numeric(f"{joint}_atan_friction").data[:2]
    return found


def input_gain(model: mujoco.MjModel) -> float:
    """The generalised force on the actuated joint per unit of input (the actuator's gain
    and gear, N·m or N per V or per N·m), at rest: what an input beyond ``ctrlrange``
    adds, applied as a force."""
    data = mujoco.MjData(model)
    names = StateMap.of(model)
    dof = actuated_dof(model)
    forces = []
    for u in (0.0, 1.0):
        names.set_input(data, [u])
        mujoco.mj_forward(model, data)
        forces.append(float(data.qfrc_actuator[dof]))
    return forces[1] - forces[0]


def actuated_dof(model: mujoco.MjModel) -> int:
    """The degree of freedom of the joint the rig's one actuator drives, by name."""
    actuator = model.actuator(StateMap.of(model).input_names[0])
    return int(model.joint(int(actuator.trnid[0])).dofadr[0])


def period_forces(
    pushes,
    runs: int,
    t: float,
    h: float,
    n_steps: int,
    nv: int,
    *,
    rates: Sequence[Any],
    friction: list[tuple[Any, Any]] | None,
    beyond: tuple[int, Any] | None,
) -> np.ndarray:
    """The forces ``(runs, n_steps, nv)`` over one period from ``t``: the disturbances of each
    run's ``pushes`` (None: none) at each physics step, each joint's smooth dry friction
    ``(cf, slope)`` on its velocity lane ``rates[j]`` at the period's start, held over it (one
    physics step on the rig that declares it), and ``beyond = (dof, force)``: the force of
    the input past its range on the driven dof."""
    forces = (
        disturbance_forces(pushes, t, h, n_steps, nv)
        if pushes is not None
        else np.zeros((runs, n_steps, nv))
    )
    if friction is not None:  # −cf·atan(slope·q̇); np.arctan on one run and a batch alike
        for j, (cf, slope) in enumerate(friction):
            forces[:, :, j] -= np.reshape(cf * np.arctan(slope * rates[j]), (-1, 1))
    if beyond is not None:
        dof, force = beyond
        forces[:, :, dof] += np.reshape(force, (-1, 1))
    return forces


__all__ = ["actuated_dof", "atan_friction", "disturbance_forces", "input_gain", "period_forces"]
