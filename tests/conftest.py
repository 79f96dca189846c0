"""Shared fixtures: the rigs, parameter draws, tolerances used by more than one file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pendsim import rigs


def _cache_of_its_own() -> None:
    # The suite keeps its compiled problems (pendsim.problem_cache) in a directory of its own
    # (each xdist worker its own), removed at exit: never the user's cache, never shared.
    import atexit
    import os
    import shutil
    import tempfile

    from pendsim import problem_cache

    directory, owner = tempfile.mkdtemp(prefix="pendsim-test-cache-"), os.getpid()
    os.environ[problem_cache.CACHE_ENV] = directory

    def remove() -> None:  # by the process that made it (a forked child may exit first)
        if os.getpid() == owner:
            shutil.rmtree(directory, ignore_errors=True)

    atexit.register(remove)


_cache_of_its_own()
SYSTEM_NAMES = tuple(rigs.RIGS)
EQUILIBRIA = tuple((name, eq) for name, module in rigs.RIGS.items() for eq in module.equilibria)
# Seeded draws of every real parameter within ±30 % of its default, per rig.
DRAW_SEEDS = (0, 1, 2)
DRAW_SPREAD = 0.3


def require_tool(name: str) -> str:
    """The path of the command ``name``; a test needing it skips where it is missing, except
    in CI (``CI`` set), where a missing tool is a failure: CI installs every tool the suite
    uses."""
    import os
    import shutil

    found = shutil.which(name)
    if found is None:
        message = f"{name} is not on PATH"
        if os.environ.get("CI"):
            pytest.fail(f"{message}; CI must install it")
        pytest.skip(message)
    return found


@pytest.fixture(scope="session")
def toolchain() -> None:
    """The AVR toolchain and simavr's headers (``pendsim.avr.PACKAGES``): a test needing them
    skips where they are missing, except in CI, where that is a failure."""
    import os

    from pendsim import avr

    for tool in ("avr-gcc", "avr-size", "cc"):
        require_tool(tool)
    try:
        avr.require_toolchain()
    except ValueError as error:
        if os.environ.get("CI"):
            pytest.fail(f"{error}; CI must install it")
        pytest.skip(str(error))


def load_script(name: str):
    """``scripts/<name>.py`` as a module (its ``__main__`` guard keeps it from running)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def coloured_fraction(path) -> float:
    """The share of a PNG's pixels in colour (channels more than 0.2 apart): a figure's frame,
    ticks and text are grey, so a figure with nothing drawn in it has none."""
    import matplotlib.image

    rgb = matplotlib.image.imread(path)[..., :3]
    return float(np.mean(np.ptp(rgb, axis=-1) > 0.2))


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
    if module is rigs.get("unam_double_pendulum"):
        cases.append(("absolute", module.Params(damping_convention="absolute")))
    return cases


ALL_PARAM_CASES = tuple(
    pytest.param(name, params, id=f"{name}-{label}")
    for name, module in rigs.RIGS.items()
    for label, params in param_cases(module)
)


def random_state(module, model, rng: np.random.Generator) -> np.ndarray:
    """A MuJoCo state ``[qpos; qvel]`` inside the joint ranges (limits inactive)."""
    qpos, qvel = [], []
    for joint in module.joint_names:
        jnt = model.joint(joint)
        if bool(jnt.limited[0]):
            low, high = jnt.range
            qpos.append(rng.uniform(0.8 * low, 0.8 * high))  # clear of the end stops
            qvel.append(rng.uniform(-1.0, 1.0))
        else:
            qpos.append(rng.uniform(-np.pi, np.pi))
            qvel.append(rng.uniform(-4.0, 4.0))
    return np.array(qpos + qvel)


def sampled_plant(system: str, dt: float, at: str | None = None):
    """The MuJoCo rig's own sampled linear model at ``dt`` about equilibrium ``at`` (default:
    the rig's default; the truth a design's Tustin or ZOH model approximates)."""
    from controllers.laws import LinearPlant
    from pendsim.linearization import linearize_rig

    lin = linearize_rig(rigs.get(system), at=at, dt=dt)
    return LinearPlant(
        A=lin.A, B=lin.B, C=lin.C, dt=dt, x_op=lin.x0, y_op=lin.C @ lin.x0, u_op=lin.u0
    )


def _loop_with_reading_error(system: str, law, at: str | None = None):
    # The MuJoCo rig's own sampled model at the law's period in feedback with the law's
    # linear model, driven by an error w on the readings (y = C·x + w); the loop state is
    # [x − x_op; law state].
    from controllers.laws import closed_loop_matrix
    from pendsim.linearization import linearize_rig

    module = rigs.get(system)
    lin = linearize_rig(module, at=at, dt=law.dt)
    plant = sampled_plant(system, law.dt, at)
    ctrl = law.linear_controller()
    loop = closed_loop_matrix(plant, ctrl)
    p = lin.C.shape[0]
    b_w = np.vstack([lin.B @ ctrl.D[:, :p], ctrl.B[:, :p]])
    steps = np.array([module.encoder_resolutions(module.Params())[s] for s in lin.output_names])
    return loop, b_w, lin.A.shape[0], steps


def quantisation_bound(
    system: str, law, noise_std=0.0, at: str | None = None, steps: np.ndarray | None = None
) -> np.ndarray:
    """The most each state can deviate from the operating point, in steady state, when the
    only thing disturbing the design's linearised loop is what is wrong with the readings:
    each is off by at most half a count (plus, with Gaussian noise, four of its standard
    deviations, exceeded once in ~16 000 samples), so
    ``|x_j| ≤ Σ_i w_i·Σ_k |h_ji(k)|`` with ``w_i`` that error and ``h_ji`` the loop's response
    from reading i to state j (its ℓ1 norm: a guaranteed bound for the linear loop, limit
    cycles included). Shape ``(n,)``, MuJoCo's state order; about equilibrium ``at``; ``steps``
    (one per reading) in place of the encoders' counts."""
    loop, b_w, n, counts = _loop_with_reading_error(system, law, at)
    steps = counts if steps is None else np.asarray(steps, dtype=float)
    amplitude = steps / 2 + 4 * np.broadcast_to(np.asarray(noise_std, dtype=float), steps.shape)
    return _l1_bound(loop, b_w, n, amplitude)


def _l1_bound(loop: np.ndarray, b: np.ndarray, n: int, amplitude: np.ndarray) -> np.ndarray:
    # |x_j| ≤ Σ_i amplitude_i·Σ_k |h_ji(k)|, h the loop's response from input i (column i of b)
    # to the plant's state j
    if np.max(np.abs(np.linalg.eigvals(loop))) >= 1:
        raise AssertionError("the design's linearised loop is not stable")
    total, response = np.zeros((n, b.shape[1])), b
    while np.max(np.abs(response)) > 1e-13 * np.max(np.abs(b)):
        total += np.abs(response[:n])
        response = loop @ response
    return total @ amplitude


def rounding_spread(system: str, law) -> np.ndarray:
    """Standard deviation of the estimation error ``x̂ − x`` of each state when the readings'
    rounding errors are white and uniform (variance step²/12) — the usual model of a
    quantiser driven by a moving signal — from the loop's discrete Lyapunov equation."""
    import scipy.linalg

    loop, b_w, n, steps = _loop_with_reading_error(system, law)
    covariance = scipy.linalg.solve_discrete_lyapunov(loop, b_w @ np.diag(steps**2 / 12) @ b_w.T)
    error = np.hstack([-np.eye(n), np.eye(n), np.zeros((n, loop.shape[0] - 2 * n))])
    return np.sqrt(np.diag(error @ covariance @ error.T))


def assert_poles_match(actual, expected, tol: float) -> None:
    """Every expected pole has its own nearest actual pole within ``tol`` (relative above 1):
    eigenvalues matched by nearest neighbour, not by sorting."""
    actual = list(np.asarray(actual, dtype=complex))
    for value in np.asarray(expected, dtype=complex):
        i = int(np.argmin([abs(a - value) for a in actual]))
        assert abs(actual[i] - value) <= tol * max(1.0, abs(value)), (actual, expected)
        actual.pop(i)


def state_row(state, i: int):
    """Member ``i`` of a batched law state (an array, or a NamedTuple of them)."""
    if isinstance(state, tuple):
        return type(state)(*(state_row(part, i) for part in state))
    return np.asarray(state)[i]


def step_batch_and_each(law, batch, singles: list, y, r):
    """One step of ``law`` on the batch state and on each member's own state (``singles``,
    updated in place), asserting each member's input and estimate are the batch's row bit
    for bit. Returns the batch's ``(state, u, estimate)``."""
    batch, u, estimate = law.step(batch, y, r)
    for i in range(len(singles)):
        singles[i], u_i, e_i = law.step(singles[i], y[i], r[i])
        np.testing.assert_array_equal(u[i], u_i)
        np.testing.assert_array_equal(estimate[i], e_i)
    return batch, u, estimate


def assert_same_state(got, want) -> None:
    """Two law states equal bit for bit, part by part."""
    if isinstance(want, tuple):
        for g, w in zip(got, want, strict=True):
            assert_same_state(g, w)
    else:
        np.testing.assert_array_equal(got, want)
