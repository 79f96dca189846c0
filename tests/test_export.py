"""pendsim export: every exportable design's C, compiled with the machine's cc, against the
Python law at every sample of a recorded closed-loop run (within a float32 bound derived
from the law's coefficients and the signals' sizes), and closing the loop on MuJoCo itself;
the JSON's arithmetic; the designs that do not export, refused in one line."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from controllers.affine import AffineSample
from controllers.angles import wrap_angle
from controllers.export import affine_step
from pendsim import export, rigs
from pendsim.cli import main
from pendsim.designs import designs_for
from pendsim.simulate import simulate
from tests.conftest import cli_error, quantisation_bound, require_tool

# The reports' linear designs, by name; any other rig's linear designs are its balance
# designs (a swing-up switches between laws and is not linear).
DOCUMENTED = {
    "cartpole": {"pid", "pole_placement", "lqr", "servo", "observer", "kalman", "lqg"},
    "double_cartpole": {"lqr", "observer"},
    "unam_double_pendulum": {
        "pole_placement_digital",
        "observer_digital",
        "lqr_down_up",
        "lqr_up_down",
    },
}
EXPORTABLE = {
    system: DOCUMENTED.get(
        system, {d.name for d in rigs.get(system).designs if d.runs and d.purpose == "balance"}
    )
    for system in rigs.RIGS
}
CASES = [(s, d) for s, names in EXPORTABLE.items() for d in sorted(names)]
IDS = [f"{s}-{d}" for s, d in CASES]
EPS = 2.0**-24  # float32's unit roundoff
START_OFFSET = 0.03  # rad on the first pendulum joint: a small start the designs catch


@pytest.fixture(scope="module")
def cc():
    """The C compiler the C tests build with (a missing one fails in CI)."""
    return require_tool("cc")


def _gamma(k: int) -> float:
    return k * EPS / (1 - k * EPS)


def test_exactly_the_linear_designs_export_and_the_rest_are_refused():
    for system in rigs.RIGS:
        runnable = {n for n, d in designs_for(system).items() if d.law is not None}
        assert EXPORTABLE[system] <= runnable
        for design in sorted(runnable - EXPORTABLE[system]):  # the swing-ups
            with pytest.raises(ValueError, match=r"does not export"):
                export.check_exportable(rigs.get(system), design)


@pytest.fixture(scope="module")
def compiled(tmp_path_factory, cc):
    # every exportable design written and built once (cc -std=c99 -Wall -Wextra -Werror
    # -pedantic): {(system, design): CompiledLaw}
    folder = tmp_path_factory.mktemp("c")
    laws = {}
    for system, design in CASES:
        _, source = export.export(system, design, "c", folder)
        library = export.compile_library(source, folder)
        law = designs_for(system)[design].law
        laws[(system, design)] = export.CompiledLaw.load(
            library, export.prefix(rigs.get(system), design), law
        )
    return laws


def _start(system: str, law) -> np.ndarray:
    module = rigs.get(system)
    x0 = _operating_state(system, law).copy()
    first = module.joint_names.index(module.pendulum_joints[0].name)
    x0[first] += START_OFFSET
    return x0


def _operating_state(system: str, law) -> np.ndarray:
    module = rigs.get(system)
    plant = law.linear().design_model()
    if plant is not None:
        return np.asarray(plant.x_op, dtype=float)
    return module.equilibrium_state()


def _equilibrium_name(system: str, law) -> str:
    module = rigs.get(system)
    x_op = _operating_state(system, law)
    for name in module.equilibria:
        if np.allclose(module.equilibrium_state(name), x_op, atol=1e-9):
            return name
    raise AssertionError(f"no equilibrium at {x_op}")


def _worst(module, states: np.ndarray, target: np.ndarray) -> np.ndarray:
    # the largest deviation of each state from target, hinge angles modulo whole turns
    deviation = states - target
    for i, joint in enumerate(module.joints):
        if joint.kind == "hinge":
            deviation[:, i] = wrap_angle(deviation[:, i])
    return np.max(np.abs(deviation), axis=0)


def _observer_bound(step, z, y, r) -> tuple[float, np.ndarray]:
    # First-order float32 error of one C step from the same state, term by term: each
    # coefficient and input rounded once (ε), each product and sum rounded (γ_k for a sum of
    # k terms), the deviations y − y_op formed in float32.
    dy = y - step.y_op
    v = np.concatenate([z, dy, [r]])
    dv = np.concatenate([EPS * np.abs(z), EPS * (np.abs(y) + np.abs(step.y_op) + np.abs(dy)),
                         [EPS * abs(r)]])  # fmt: skip
    k = len(v) + 3
    raw = step.offset_u + step.matrix_u @ v
    d_raw = _gamma(k) * (abs(step.offset_u) + np.abs(step.matrix_u) @ np.abs(v))
    d_raw += np.abs(step.matrix_u) @ dv
    u = np.clip(raw, -step.u_max, step.u_max)
    du = u - raw
    d_du = 2 * d_raw + EPS * abs(du)
    acc = step.offset_z + step.matrix_z @ v
    d_z = _gamma(k) * (np.abs(step.offset_z) + np.abs(step.matrix_z) @ np.abs(v))
    d_z += np.abs(step.matrix_z) @ dv + np.abs(step.correction) * d_du
    d_z += _gamma(3) * (np.abs(step.correction * du) + np.abs(acc + step.correction * du))
    return float(d_raw), d_z


def _pid_bound(sample, state, y, r) -> tuple[float, np.ndarray, bool]:
    # The same reasoning for the PID's own realisation; also whether the conditional
    # integration could be decided either way within that error.
    pid, index = sample.pid, sample.index
    i_, w = state
    dev = y[index] - sample.y_op
    e = r - dev
    d_e = EPS * (abs(y[index]) + abs(sample.y_op) + 2 * abs(dev) + abs(r) + abs(e))
    d = (e - w) / pid.tf
    d_d = (d_e + EPS * (abs(w) + abs(e - w))) / pid.tf + 2 * EPS * abs(d)
    terms = abs(pid.kp * e) + abs(pid.ki * i_) + abs(pid.kd * d)
    d_raw = abs(pid.kp) * d_e + abs(pid.kd) * d_d + abs(pid.ki) * EPS * abs(i_)
    d_raw += _gamma(6) * terms
    raw = pid.kp * e + pid.ki * i_ + pid.kd * d
    ambiguous = abs(abs(raw) - pid.u_max) <= 2 * d_raw
    ratio = pid.dt / pid.tf
    d_i = EPS * abs(i_) + pid.dt * d_e + _gamma(3) * (abs(i_) + abs(pid.dt * e))
    d_w = EPS * abs(w) + ratio * (d_e + EPS * abs(w)) + _gamma(4) * (abs(w) + ratio * abs(e - w))
    return d_raw, np.array([d_i, d_w]), ambiguous


@pytest.mark.parametrize(("system", "design"), CASES, ids=IDS)
def test_the_c_step_is_the_python_step_to_float32_at_every_sample(compiled, system, design):
    # A closed-loop MuJoCo run of the Python law (quantised encoders) gives the readings; at
    # every sample the C starts from the Python law's state (as float32) and both take the
    # same reading. Each sample is judged alone: replayed open loop, an unstable controller
    # (the cart-pole's have poles up to 1.08 per millisecond) would amplify any difference.
    module = rigs.get(system)
    law = designs_for(system)[design].law
    c_law = compiled[(system, design)]
    run = simulate(module.build_model(), law, _start(system, law), duration=2.0)
    readings = np.column_stack([run[s] for s in law.signals.outputs])
    state = law.initial_state()
    worst_u, worst_z = 0.0, 0.0
    for k in range(len(readings)):
        y, r = readings[k], float(run["r"][k])
        c_state, c_u, _ = c_law.step(np.float32(state), np.float32(y), np.float32(r))
        sample = law.linear().sample()
        if isinstance(sample, AffineSample):
            step = affine_step(sample, law.linear().linear_controller().y_op)
            bound_u, bound_z = _observer_bound(step, state, y, r)
            ambiguous = False
        else:
            bound_u, bound_z, ambiguous = _pid_bound(sample, state, y, r)
        state, u, _ = law.step(state, y, r)
        assert u[0] == pytest.approx(run["u_cmd"][k], abs=1e-12)  # the recording's own law
        gap_u = abs(float(c_u[0]) - float(u[0]))
        assert gap_u <= bound_u + 1e-30, (k, gap_u, bound_u)
        if not ambiguous:
            gap_z = np.abs(c_state.astype(float) - state)
            assert np.all(gap_z <= bound_z + 1e-30), (k, gap_z, bound_z)
        worst_u = max(worst_u, gap_u)
        worst_z = max(worst_z, float(np.max(np.abs(c_state.astype(float) - state))))
    assert worst_u > 0  # float32 does differ: the comparison is not of a thing with itself


@pytest.mark.parametrize(("system", "design"), CASES, ids=IDS)
def test_the_compiled_c_closes_the_loop_on_mujoco_where_python_does(compiled, system, design):
    module = rigs.get(system)
    law = designs_for(system)[design].law
    model = module.build_model()
    x0 = _start(system, law)
    c_run = simulate(model, compiled[(system, design)], x0, duration=5.0)
    py_run = simulate(model, law, x0, duration=5.0)
    target = _operating_state(system, law)
    late = c_run["time"] >= 3.0
    c_worst = _worst(module, c_run.states[late], target)
    if law.linear().design_model() is not None:
        # inside what the readings' rounding alone allows the linear loop (1.5× as the
        # balanced scenarios), or the Python run's own excursion over the same window; plus
        # what float32 adds: each reading off by up to 4 ulps of itself (its conversion, the
        # offset's subtraction, the sums), through the same loop (the ℓ1 bound is linear in
        # the reading errors: the difference of the two bounds is that part alone)
        at = _equilibrium_name(system, law)
        bound = 1.5 * quantisation_bound(system, law, at=at)
        y_op = np.abs(law.linear().design_model().y_op)
        ulps = EPS * np.maximum(y_op, 1.0)  # 4σ of this "noise" is 4 ulps
        float32 = 1.5 * (quantisation_bound(system, law, noise_std=ulps, at=at) - bound / 1.5)
        python = _worst(module, py_run.states[late], target)
        assert np.all(c_worst <= np.maximum(bound, python) + float32 + 1e-9), (
            c_worst,
            bound,
            python,
            float32,
        )
    else:  # the PID holds θ only: within 4 counts, as in Python
        step = module.encoder_resolutions(module.Params())["hinge_encoder"]
        assert np.max(np.abs(c_run["hinge"][c_run["time"] >= 0.5])) < 4 * step


def _replay_described_step(data: dict, law, *, seed: int) -> np.ndarray:
    # Run a JSON description's affine step beside the law on 20 noisy readings near y_op and
    # hold them equal; returns the law's last state. Float64 both ways, summed in another
    # order: a few ulps of the largest term.
    step, y_op = data["affine_step"], np.array(data["y_op"])
    z, state = np.zeros(len(step["offset_z"])), law.initial_state()
    rng = np.random.default_rng(seed)
    for _ in range(20):
        y = y_op + 0.02 * rng.standard_normal(len(y_op))
        v = np.concatenate([z, y - y_op, [0.0]])
        raw = step["offset_u"] + np.dot(step["matrix_u"], v)
        u = np.clip(raw, -data["u_max"], data["u_max"])
        z = np.array(step["offset_z"]) + np.array(step["matrix_z"]) @ v
        z += np.array(step["correction"]) * (u - raw)
        state, u_law, _ = law.step(state, y)
        assert u == pytest.approx(u_law[0], rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(z, state, rtol=1e-12, atol=1e-12)
    return state


def test_json_describes_the_arithmetic_the_law_runs(tmp_path):
    (path,) = export.export("unam_double_pendulum", "lqr_down_up", "json", tmp_path)
    data = json.loads(path.read_text())
    law = designs_for("unam_double_pendulum")["lqr_down_up"].law
    _replay_described_step(data, law, seed=0)
    assert data["outputs"] == ["shoulder_encoder", "elbow_encoder"]
    np.testing.assert_array_equal(data["K"], np.atleast_2d(law.K))
    (pid_path,) = export.export("cartpole", "pid", "json", tmp_path)
    pid = json.loads(pid_path.read_text())
    assert pid["gains"] == {"kp": -571.1, "ki": -9031.0, "kd": -8.698, "tf": 0.001082}


def test_pendsim_export_writes_c_and_times_it(tmp_path, capsys, cc):
    out = tmp_path / "c"
    argv = ["export", "cartpole", "--design", "lqg", "--out", str(out), "--time"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    header = (out / "pendsim_cartpole_lqg.h").read_text()
    assert "y[0] = slider_encoder (m)" in header
    assert "y[1] = hinge_encoder (rad)" in header
    assert "Sample period 0.001 s" in header
    assert "saturated at ±12 V" in header
    assert "float pendsim_cartpole_lqg_step(" in header
    assert sorted(p.name for p in out.iterdir()) == [
        "pendsim_cartpole_lqg.c",
        "pendsim_cartpole_lqg.h",
    ]
    nanoseconds = float(printed.split("C step: ")[1].split(" ns")[0])
    assert 0 < nanoseconds < 1e5


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--design", "swingup"], r"a HysteresisSwitch is not a linear law .* does not export"),
        (["--design", "swingup_energy"], r"a HysteresisSwitch is not a linear law"),
        (["--design", "mpc"], r"unknown design 'mpc' for cartpole; expected one of"),
        (["--design", "lqg", "--lang", "rust"], r"--lang must be one of: c, json; got 'rust'"),
    ],
)
def test_what_does_not_export_is_one_line_and_writes_nothing(tmp_path, capsys, argv, message):
    import re

    out = tmp_path / "out"
    line = cli_error(capsys, ["export", "cartpole", *argv, "--out", str(out)])
    assert re.search(message, line), line
    assert not out.exists()


def test_export_time_without_a_compiler_is_one_line_and_writes_nothing(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))  # no cc on it
    out = tmp_path / "out"
    argv = ["export", "cartpole", "--design", "lqg", "--time", "--out", str(out)]
    line = cli_error(capsys, argv)
    assert line == "pendsim export: error: no C compiler: cc is not on PATH"
    assert not out.exists()


def test_a_delayed_law_exports_its_kept_inputs_by_name():
    # A law predicting across readings two samples old keeps the two inputs since in its
    # state: the description names every entry in the law's own order, and its affine step
    # runs the law.
    from controllers.export import json_description, state_lines

    base = designs_for("unam_double_pendulum")["lqr_down_up"].law
    law = dataclasses.replace(base, delay=2)
    data = json_description(law)
    (u,) = law.signals.inputs
    estimates = [f"{e} 2 samples back − x_op" for e in law.signals.estimates]
    assert data["state"] == [*estimates, f"{u}[k − 2] − u_op", f"{u}[k − 1] − u_op"]
    assert state_lines(law)[0] == f"State z: {', '.join(data['state'])}."
    state = _replay_described_step(data, law, seed=1)
    assert np.any(state[-2:] != 0)  # the inputs kept are in the state the step ran
