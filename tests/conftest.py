"""Shared fixtures: the rigs, parameter draws, tolerances used by more than one file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pendsim import systems

SYSTEM_NAMES = tuple(systems.SYSTEMS)
EQUILIBRIA = tuple(
    (name, eq) for name, module in systems.SYSTEMS.items() for eq in module.RIG.equilibria
)
# Seeded draws of every real parameter within ±30 % of its default, per rig.
DRAW_SEEDS = (0, 1, 2)
DRAW_SPREAD = 0.3


def cli_error(capsys, argv) -> str:
    """Run ``pendsim argv`` expecting bad input: exit status 2, nothing on stdout, exactly one
    line on stderr and no traceback. Returns that line."""
    from pendsim.cli import main

    try:
        status = main(argv)
    except SystemExit as exit_info:  # argparse's own errors exit rather than return
        status = exit_info.code
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def draw_params(module, seed: int):
    """The rig's defaults with every real-valued parameter scaled by U(1 − 0.3, 1 + 0.3)."""
    rng = np.random.default_rng(seed)
    defaults = module.Params()
    changes = {}
    for f in dataclasses.fields(defaults):
        value = getattr(defaults, f.name)
        if isinstance(value, float) and f.metadata["check"] in ("positive", "nonnegative"):
            changes[f.name] = value * rng.uniform(1 - DRAW_SPREAD, 1 + DRAW_SPREAD)
    return defaults.replace(**changes)


def param_cases(module):
    """``(label, Params)`` pairs: the documented set and the seeded draws."""
    cases = [("default", module.Params())]
    cases += [(f"draw{seed}", draw_params(module, seed)) for seed in DRAW_SEEDS]
    if module is systems.unam_double_pendulum:
        cases.append(("absolute", module.Params(damping_convention="absolute")))
    return cases


ALL_PARAM_CASES = tuple(
    pytest.param(name, params, id=f"{name}-{label}")
    for name, module in systems.SYSTEMS.items()
    for label, params in param_cases(module)
)


def random_state(module, model, rng: np.random.Generator) -> np.ndarray:
    """A MuJoCo state ``[qpos; qvel]`` inside the joint ranges (limits inactive)."""
    qpos, qvel = [], []
    for joint in module.RIG.joint_names:
        jnt = model.joint(joint)
        if bool(jnt.limited[0]):
            low, high = jnt.range
            qpos.append(rng.uniform(0.8 * low, 0.8 * high))  # clear of the end stops
            qvel.append(rng.uniform(-1.0, 1.0))
        else:
            qpos.append(rng.uniform(-np.pi, np.pi))
            qvel.append(rng.uniform(-4.0, 4.0))
    return np.array(qpos + qvel)
