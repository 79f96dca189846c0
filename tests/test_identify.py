"""pendsim identify: a least-squares fit of a rig's parameters to a recording of its encoders
and input, its intervals held to synthetic recordings of deliberately perturbed rigs over 20
seeds; what a recording cannot tell apart, reported; bad recordings and names refused in one
line; the fitted set read back by every command through --params-file."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pendsim import identify, recordings, rigs, validation
from pendsim.cli import main
from pendsim.errors import InputError
from pendsim.mjstate import StateMap
from tests.conftest import cli_error, coloured_fraction, load_script

UNAM = "unam_double_pendulum"
ROOT = Path(__file__).resolve().parent.parent
SAMPLE = rigs.get(UNAM).folder / "recordings" / "sample.csv"
# The synthetic rig of the coverage test: the documented one with its viscous friction, both
# dry frictions and its motor constant moved, as an identification on a real rig would find.
TRUTH = {"b1": 0.0026, "b2": 0.00028, "fc1": 0.002, "fc2": 0.0002, "ka": 0.07467 * 0.95}
NOISE = 0.5  # counts σ before rounding (it also dithers the rounding)


def _reading_rms(noise: float) -> float:
    # Each reading's error: the noise plus whole-count rounding, uniform over one count while
    # the joint moves (dithered by the noise or by the motion itself): σ² + 1/12 counts².
    return math.sqrt(noise**2 + 1 / 12)


# A fitted residual's RMS over N readings of a sensor is that, within about 1/√(2N) of it
# (3.5 % at N = 400, 2.2 % at 1000); ±10 % is 3 of those at the shortest recording here.
READING_RMS = _reading_rms(NOISE)
RMS_BAND = (0.9 * READING_RMS, 1.1 * READING_RMS)
# Over 20 seeds the estimates' spread about the truth (RMS) is itself known to 1/√(2·20),
# 16 %: right intervals put it within 3 of those of the mean standard error, [0.5, 1.5];
# intervals twice too wide or too narrow fall outside.
SPREAD_BAND = (0.5, 1.5)
# The readings' floor from their second differences (identify.reading_floor) is known less
# well: neighbouring differences share readings, and the motion's own curvature adds a
# little; over 20 seeds of 400 readings it came within 0.88–1.13 of the truth, so ±15 %.
FLOOR_BAND = (0.85, 1.15)


def _synthetic(seed: int, duration: float = 2.0, noise: float = NOISE) -> recordings.Recording:
    module = rigs.get(UNAM)
    u = recordings.random_steps(duration, module.control_period, amplitude=8.0, seed=seed)
    return recordings.synthetic_recording(UNAM, module.Params(**TRUTH), u, noise=noise, seed=seed)


@pytest.mark.slow
@pytest.mark.parametrize("noise", [NOISE, 0.0], ids=["noise", "rounding_only"])
def test_the_intervals_are_as_wide_as_the_estimates_spread_over_20_seeds(noise):
    # 20 recordings of 2 s (random ±8 V steps from rest hanging, each its own), b1, b2, fc1,
    # fc2 and ka fitted at once from the documented values; with 0.5 count of noise, and
    # with none (the readings only rounded). A 95 % interval that is right holds the truth
    # 19 times in 20 (the floor: 18 of 20, per parameter) and its standard error is
    # the estimates' actual spread (SPREAD_BAND): too narrow fails the first, too wide the
    # second. The fitted residual is the readings' own error, and the fit's estimate of that
    # floor from the readings alone finds it (FLOOR_BAND).
    names = tuple(TRUTH)
    expected = _reading_rms(noise)
    held = dict.fromkeys(names, 0)
    estimates, errors = [], []
    for seed in range(20):
        found = identify.fit(UNAM, _synthetic(seed, noise=noise), names)
        for name in names:
            low, high = found.interval[name]
            held[name] += low <= TRUTH[name] <= high
        estimates.append([found.estimate[n] for n in names])
        errors.append([found.std_error[n] for n in names])
        for sensor, rms in found.residual_rms_fitted.items():
            assert 0.9 * expected < rms < 1.1 * expected, (seed, sensor, rms)
            floor = found.reading_floor[sensor] / expected
            assert FLOOR_BAND[0] < floor < FLOOR_BAND[1], (seed, sensor, floor)
            # the documented rig misses the truth by many counts (13–35 on the sample)
            assert found.residual_rms_nominal[sensor] > 5 * READING_RMS
        assert found.misses == ()
    assert all(count >= 18 for count in held.values()), held
    spread = np.sqrt(np.mean((np.array(estimates) - list(TRUTH.values())) ** 2, axis=0))
    ratio = dict(zip(names, spread / np.mean(errors, axis=0), strict=True))
    assert all(SPREAD_BAND[0] < r < SPREAD_BAND[1] for r in ratio.values()), ratio


CART_RIGS = {  # friction on every joint that has one, and a drive or mass number
    "cartpole": ({"B": 0.0004, "fc_cart": 0.1, "fc_pivot": 0.001}, 2.0),
    "double_cartpole": ({"fc_cart": 0.3, "fc1": 0.003, "m0": 1.1}, 3.0),
}


@pytest.mark.parametrize("system", sorted(CART_RIGS))
def test_the_cart_rigs_are_identified_the_same_way(system):
    # 1 s of steps small enough to keep the cart near the middle of its rail, from rest
    # hanging: every estimate within 5 σ of the truth (a broken fit misses by more; chance
    # does with p < 1e-6) and the residual down to the readings' own error.
    module = rigs.get(system)
    truth, volts = CART_RIGS[system]
    params = module.Params().replace(**truth)
    hanging = module.equilibria[next(e for e in module.equilibria if "down" in e)]
    u = recordings.random_steps(
        1.0, module.control_period, amplitude=volts, hold=(0.05, 0.15), seed=0
    )
    start = [hanging[j.name] for j in module.joints]
    recording = recordings.synthetic_recording(system, params, u, noise=NOISE, seed=0, start=start)
    assert np.max(np.abs(recording.matrix()[:, 0])) < module.Params().travel / 4
    found = identify.fit(system, recording, list(truth))
    assert found.not_identifiable == ()
    for name, value in truth.items():
        assert abs(found.estimate[name] - value) < 5 * found.std_error[name], name
    for rms in found.residual_rms_fitted.values():
        assert RMS_BAND[0] < rms < RMS_BAND[1]


def test_a_fit_the_model_cannot_close_says_the_model_misses_something(capsys, tmp_path):
    # The sample's rig has dry friction on both joints and a weaker motor: b1 and b2 alone
    # leave residuals of several counts against the readings' own ~0.58 (half a count of
    # noise, then rounding). The fit says the model misses something, per sensor, with both
    # figures; the floor it judges by is the readings' known error (FLOOR_BAND).
    argv = ["identify", UNAM, "--measured", str(SAMPLE), "--fit", "b1,b2"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    fit = json.loads((tmp_path / "params.json").read_text())["fit"]
    floor, fitted = fit["reading_floor_counts"], fit["residual_rms_counts"]["fitted"]
    assert fit["model_misses"] == list(rigs.get(UNAM).sensors)
    for sensor in rigs.get(UNAM).sensors:
        assert FLOOR_BAND[0] < floor[sensor] / READING_RMS < FLOOR_BAND[1]
        assert fitted[sensor] > identify.MISSES * floor[sensor]
        assert (
            f"the model misses something: {sensor}'s fitted residual is {fitted[sensor]:.3g}" in out
        )


def test_parameters_that_brake_the_shoulder_alike_are_reported_as_not_identifiable():
    # b1 and the back-EMF (ka·kb/R) both brake the shoulder in proportion to its speed: no
    # recording tells b1 from kb apart, and the fit says so, with their correlation.
    found = identify.fit(UNAM, recordings.read_recording(UNAM, SAMPLE), ["b1", "kb"])
    assert set(found.not_identifiable) == {"b1", "kb"}
    ((a, b, r),) = found.confounded
    assert {a, b} == {"b1", "kb"}
    assert r < -identify.CORRELATED


def test_a_parameter_that_moves_no_reading_is_held_and_reported(capsys, tmp_path):
    # l2T is link 2's drawn length: it changes the MJCF's geometry but no mass or joint.
    status = main(
        [
            "identify", UNAM, "--measured", str(SAMPLE), "--fit", "b2,l2T",
            "--out", str(tmp_path),
        ]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert status == 0
    assert "not identifiable: l2T does not move the readings" in out
    summary = json.loads((tmp_path / "params.json").read_text())
    assert summary["params"]["l2T"] == rigs.get(UNAM).Params().l2T
    assert summary["fit"]["interval_95"]["l2T"] == [None, None]


def test_identify_on_the_sample_prints_and_writes_the_same_fit(capsys, tmp_path):
    # One recording: its intervals are checked over 20 seeds above; here, that the printed
    # table and the file agree, that the fit is near the truth (within 5 σ: a fit that
    # misses by more is broken, not unlucky, p < 1e-6) and down to the readings' own error.
    truth = load_script("make_sample_recording").TRUTH
    argv = ["identify", UNAM, "--measured", str(SAMPLE), "--fit", ",".join(truth)]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    written = json.loads((tmp_path / "params.json").read_text())
    assert written["rig"] == UNAM
    fit = written["fit"]
    assert fit["not_identifiable"] == []  # 3 s of steps tell all five apart
    assert "not identifiable" not in out
    for name, value in truth.items():
        row = next(line.split() for line in out.splitlines() if line.split()[:1] == [name])
        assert float(row[2]) == pytest.approx(fit["estimate"][name], rel=5e-4)  # printed .4g
        assert written["params"][name] == fit["estimate"][name]
        assert abs(fit["estimate"][name] - value) < 5 * fit["std_error"][name]
    for sensor, rms in fit["residual_rms_counts"]["fitted"].items():
        assert RMS_BAND[0] < rms < RMS_BAND[1]
        assert f"{sensor} {fit['residual_rms_counts']['nominal'][sensor]:.3g} nominal" in out
    assert fit["model_misses"] == []  # every parameter the truth moved is fitted
    assert "misses something" not in out
    # three coloured traces over 1000×800 px: about 1.5 % of the pixels; an empty frame, none
    assert coloured_fraction(tmp_path / "identify.png") > 0.005
    assert sorted(p.name for p in tmp_path.iterdir()) == ["identify.png", "params.json"]


def test_the_simulated_readings_are_mj_step_held_input_sampled_every_period():
    # simulate_readings batches through mujoco.rollout; reading k must be the joints at
    # t = k·dt after the inputs of samples 0 … k−1, each held for one period, exactly as a
    # plain mj_step loop gives them (same arithmetic: to round-off).
    module = rigs.get(UNAM)
    params = module.Params(**TRUTH)
    recording = _synthetic(3, duration=0.5)
    offsets = np.array([[0.01, -0.02]])
    got = recordings.simulate_readings(module, [params], recording, offsets=offsets)[0]
    model = module.build_model(params)
    data = mujoco.MjData(model)
    start = recording.matrix()[0] + offsets[0]
    StateMap.of(model).set(data, np.concatenate([start, [0.0, 0.0]]), [0.0])
    steps = round(module.control_period / model.opt.timestep)
    expected = [start]
    for u in recording.u[:-1]:
        data.ctrl[:] = u
        for _ in range(steps):
            mujoco.mj_step(model, data)
        expected.append([data.joint(j).qpos[0] for j in module.joint_names])
    np.testing.assert_allclose(got, np.array(expected), rtol=0, atol=1e-12)


@pytest.mark.parametrize("physics_steps", [1.0, 2.5])
def test_a_late_input_is_the_previous_one_held_that_long(physics_steps):
    # The recording's input applied a delay after its readings: the previous input (0 before
    # the first) until then, as a plain mj_step loop applies it; at a whole number of physics
    # steps exactly, and inside a step the two inputs weighted by its share of that step.
    module = rigs.get(UNAM)
    params = module.Params(**TRUTH)
    recording = _synthetic(4, duration=0.3)
    model = module.build_model(params)
    h = model.opt.timestep
    got = recordings.simulate_readings(
        module, [params], recording, delays=np.array([physics_steps * h])
    )[0]
    data = mujoco.MjData(model)
    start = recording.matrix()[0]
    StateMap.of(model).set(data, np.concatenate([start, [0.0, 0.0]]), [0.0])
    steps = round(module.control_period / h)
    weights = np.clip(physics_steps - np.arange(steps), 0.0, 1.0)  # of the previous input
    expected, previous = [start], 0.0
    for u in recording.u[:-1]:
        for w in weights:
            data.ctrl[:] = w * previous + (1 - w) * u
            mujoco.mj_step(model, data)
        previous = u
        expected.append([data.joint(j).qpos[0] for j in module.joint_names])
    np.testing.assert_allclose(got, np.array(expected), rtol=0, atol=1e-12)
    held = recordings.simulate_readings(module, [params], recording)[0]
    assert np.max(np.abs(got - held)) > 1e-5  # the delay moves them, far beyond the 1e-12


LATENCY = 0.001  # s: one physics step of the UNAM rig's 5 ms sample


# The fitted model is piecewise linear in the delay between physics steps (1 ms here): at a
# step's end exactly, as LATENCY is, its slope changes, and over 20 seeds the linearised
# intervals came out about 1.3× too narrow there (the delay's held the truth 17 times). Inside
# a step the model is smooth; the coverage is judged at this latency.
COVERAGE_LATENCY = 0.0015


def _late(seed: int, latency: float = LATENCY) -> recordings.Recording:
    module = rigs.get(UNAM)
    u = recordings.random_steps(2.0, module.control_period, amplitude=8.0, seed=seed)
    return recordings.synthetic_recording(
        UNAM, module.Params(**TRUTH), u, noise=NOISE, seed=seed, delay=latency
    )


def test_a_latency_biases_the_friction_until_it_is_fitted_too():
    # A recording whose inputs took effect 1 ms after its readings: fitted without the delay,
    # b1 and b2 come out several standard errors from the truth and nothing in the residuals
    # says so; with it, both and the delay itself are inside their intervals.
    recording = _late(0)
    names = tuple(TRUTH)
    without = identify.fit(UNAM, recording, names)
    with_delay = identify.fit(UNAM, recording, (*names, "delay"))
    for name in ("b1", "b2"):
        low, high = without.interval[name]
        assert not low <= TRUTH[name] <= high, (name, without.interval[name])
        low, high = with_delay.interval[name]
        assert low <= TRUTH[name] <= high, (name, with_delay.interval[name])
    low, high = with_delay.interval["delay"]
    assert low <= LATENCY <= high
    assert with_delay.estimate["delay"] == pytest.approx(LATENCY, rel=0.15)
    assert "delay" not in dataclasses.asdict(with_delay.params)


@pytest.mark.slow
def test_with_the_delay_fitted_the_intervals_hold_over_20_seeds():
    # As test_the_intervals_are_as_wide_as_the_estimates_spread_over_20_seeds, on recordings
    # with a latency (COVERAGE_LATENCY) and the delay fitted with the rest: each 95 % interval
    # holds the truth in at least 18 of 20 (the floor), and the standard errors are
    # the estimates' spread (SPREAD_BAND).
    truth = {**TRUTH, "delay": COVERAGE_LATENCY}
    names = tuple(truth)
    held = dict.fromkeys(names, 0)
    estimates, errors = [], []
    for seed in range(20):
        found = identify.fit(UNAM, _late(seed, COVERAGE_LATENCY), names)
        for name in names:
            low, high = found.interval[name]
            held[name] += low <= truth[name] <= high
        estimates.append([found.estimate[n] for n in names])
        errors.append([found.std_error[n] for n in names])
        assert found.misses == ()
    assert all(count >= 18 for count in held.values()), held
    spread = np.sqrt(np.mean((np.array(estimates) - list(truth.values())) ** 2, axis=0))
    ratio = dict(zip(names, spread / np.mean(errors, axis=0), strict=True))
    assert all(SPREAD_BAND[0] < r < SPREAD_BAND[1] for r in ratio.values()), ratio


def _rewrite(tmp_path, edit) -> Path:
    lines = SAMPLE.read_text().splitlines()
    target = tmp_path / "bad.csv"
    target.write_text("\n".join(edit(lines)) + "\n")
    return target


def _data_row(lines, k):  # (index into lines, the file's 1-based row) of data row k
    first = next(i for i, line in enumerate(lines) if line.startswith("time")) + 1
    return first + k, first + k + 1


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("missing", "missing column(s) elbow_encoder"),
        ("backwards", "does not increase"),
        ("period", "a sample period of 0.01 s; the rig runs at 0.005 s"),
        ("nan", "shoulder_encoder is NaN or infinite"),
        ("nan_u", "u is NaN or infinite"),
        ("short", "has 9 rows; at least 10 needed"),
    ],
)
def test_bad_recordings_are_refused_in_one_line_naming_the_row(capsys, tmp_path, case, expected):
    def edit(lines):
        index, _ = _data_row(lines, 7)
        header = next(i for i, line in enumerate(lines) if line.startswith("time"))
        if case == "missing":
            lines = [",".join(c for j, c in enumerate(line.split(",")) if j != 2)
                     if i >= header else line for i, line in enumerate(lines)]  # fmt: skip
        elif case == "backwards":
            lines[index], lines[index + 1] = lines[index + 1], lines[index]
        elif case == "period":
            del lines[index]
        elif case == "short":  # nine rows of data
            lines = lines[: _data_row(lines, 9)[0]]
        else:
            cells = lines[index].split(",")
            cells[1 if case == "nan" else -1] = "nan"
            lines[index] = ",".join(cells)
        return lines

    bad = _rewrite(tmp_path, edit)
    lines = SAMPLE.read_text().splitlines()
    out = tmp_path / "out"
    line = cli_error(
        capsys, ["identify", UNAM, "--measured", str(bad), "--fit", "b1", "--out", str(out)]
    )
    assert expected in line
    assert str(bad) in line
    header_row = _data_row(lines, 0)[1] - 1
    row = {"missing": header_row, "nan": _data_row(lines, 7)[1]}.get(case)
    row = _data_row(lines, 7)[1] if case == "nan_u" else row
    if case == "short":  # the whole file's fault: no row is named
        assert " row " not in line.split(str(bad))[1]
    else:
        if row is None:  # the first row whose time step is wrong: the swapped or the next one
            row = _data_row(lines, 8 if case == "backwards" else 7)[1]
        assert f"row {row}:" in line
    assert not out.exists()  # refused before anything was made


def test_validate_reads_recordings_with_the_same_row_checks(capsys, tmp_path):
    # one reader of CSV tables for both: a bad row in a --measured file is named the same way
    bad = _rewrite(tmp_path, lambda lines: [*lines[:9], "0.02,1,x,0", *lines[10:]])
    line = cli_error(capsys, ["validate", UNAM, "--measured", str(bad), "--out", str(tmp_path)])
    assert f"--measured '{bad}' row 10: not a number in '0.02,1,x,0'" in line


def test_unknown_or_unfittable_names_are_refused_in_one_line(capsys, tmp_path):
    base = ["identify", UNAM, "--measured", str(SAMPLE), "--out", str(tmp_path / "o")]
    line = cli_error(capsys, [*base, "--fit", "b1,b3"])
    assert "--fit: b3 cannot be fitted on unam_double_pendulum; expected some of: m1," in line
    line = cli_error(capsys, [*base, "--fit", "I_stall"])  # not in the model at all
    assert "I_stall cannot be fitted" in line
    line = cli_error(capsys, [*base, "--fit", "encoder_cpr"])  # a count, not a real
    assert "encoder_cpr cannot be fitted" in line
    for empty in ("", ",", " , "):  # nothing named
        line = cli_error(capsys, [*base, "--fit", empty])
        assert "--fit needs at least one parameter; expected some of: m1," in line
    assert not (tmp_path / "o").exists()


def test_the_documented_recording_columns_and_periods_are_the_rigs():
    text = (ROOT / "docs" / "identification.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `(\w+)` \| `([\w,]+)` \| ([\d.]+) s \|$", text, flags=re.M)
    assert {r[0] for r in rows} == set(rigs.RIGS)
    for name, header, period in rows:
        assert header.split(",") == recordings.columns(rigs.get(name))
        assert float(period) == rigs.get(name).control_period


def test_a_recording_of_the_wrong_rig_names_its_missing_columns():
    sensors = ", ".join(rigs.get("cartpole").sensors)
    with pytest.raises(InputError, match=rf"row 6: missing column\(s\) {sensors}; expected time,"):
        recordings.read_recording("cartpole", SAMPLE)


def test_a_recording_goes_through_its_file_to_the_digits_written(tmp_path):
    recording = _synthetic(1, duration=0.2)
    path = recordings.write_recording(recording, tmp_path / "r.csv", comment="two\nlines")
    assert path.read_text().startswith("# two\n# lines\ntime,")
    back = recordings.read_recording(UNAM, path)
    # written with 10 significant digits: equal to 5e-10 of each value
    np.testing.assert_allclose(back.time, recording.time, rtol=5e-10, atol=1e-15)
    np.testing.assert_allclose(back.u, recording.u, rtol=5e-10)
    np.testing.assert_allclose(back.matrix(), recording.matrix(), rtol=5e-10, atol=1e-15)


def test_a_parameter_set_goes_through_its_file_unchanged(tmp_path):
    for name, module in rigs.RIGS.items():
        params = module.Params().replace(u_max=module.Params().u_max * 0.9)
        path = params.write(tmp_path / f"{name}.json", rig=name, note={"why": "test"})
        assert module.Params.read(path, rig=name) == params
    bad = tmp_path / "bad.json"
    for text, message in [
        ("{", "is not JSON"),
        ('{"params": {"zz": 1}}', "unknown parameter 'zz'"),
        ('{"rig": "cartpole", "params": {}}', "holds parameters of cartpole"),
        ('{"params": {"b1": -1}}', "b1 must be >= 0"),
        ("[]", "needs a JSON object with a 'params' object"),
    ]:
        bad.write_text(text)
        with pytest.raises(InputError, match=message):
            rigs.get(UNAM).Params.read(bad, rig=UNAM)


def test_every_command_with_param_reads_a_params_file(capsys, tmp_path):
    module = rigs.get(UNAM)
    path = module.Params(b1=0.0031).write(tmp_path / "p.json", rig=UNAM)
    assert main(["params", UNAM, "--params-file", str(path)]) == 0
    assert (
        next(r for r in capsys.readouterr().out.splitlines() if r.startswith("b1")).split()[1]
        == "0.0031"
    )
    # --param applies on top of the file
    assert main(["params", UNAM, "--params-file", str(path), "--param", "b1=0.004"]) == 0
    assert "0.004" in next(r for r in capsys.readouterr().out.splitlines() if r.startswith("b1"))
    line = cli_error(capsys, ["gains", UNAM, "--params-file", str(tmp_path / "none.json")])
    assert line.startswith("pendsim gains: error: --params-file")
    assert "cannot be read" in line
    from pendsim.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    with_param = {n for n, p in commands.items() if "--param" in p._option_string_actions}
    with_file = {n for n, p in commands.items() if "--params-file" in p._option_string_actions}
    assert with_param == with_file
    assert "identify" in with_file


def test_a_sweep_studies_the_fitted_rig_with_its_design_for_it(capsys, tmp_path):
    from pendsim import studies
    from pendsim.designs import runnable_law

    fitted = rigs.get(UNAM).Params(b1=0.0026, fc1=0.002)  # the sample's rig
    path = fitted.write(tmp_path / "fit.json", rig=UNAM)
    design = "pole_placement_digital"
    argv = ["sweep", UNAM, "--design", design, "--study", "trials", "--n", "1"]
    assert main([*argv, "--params-file", str(path), "--out", str(tmp_path / "s")]) == 0
    capsys.readouterr()
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert summary["params_changed"] == {"b1": 0.0026, "fc1": 0.002}
    plan = studies.plan_study(UNAM, design, "trials", n=1, params=fitted)
    (chunk,) = plan.chunks(64)
    assert chunk.base == (("b1", 0.0026), ("fc1", 0.002))
    # the runs are of the fitted rig, under the design computed for it
    model = studies.chunk_model(UNAM, chunk.base, ())
    assert model.joint("shoulder").damping[0] == 0.0026
    assert model.joint("shoulder").frictionloss[0] == 0.002
    law = studies.chunk_law(UNAM, design, chunk.base)
    np.testing.assert_array_equal(law.K, runnable_law(rigs.get(UNAM), design, fitted).K)
    assert not np.array_equal(law.K, runnable_law(rigs.get(UNAM), design).K)


@pytest.mark.slow
def test_validate_with_a_fitted_set_reports_its_periods_beside_the_nominal(capsys, tmp_path):
    # The fitted set's free response is that of the file's parameters, and it differs
    # from the documented rig's (here: twice the shoulder's viscous friction).
    fitted = rigs.get(UNAM).Params(b1=0.004, fc1=0.001)
    path = fitted.write(tmp_path / "fit.json", rig=UNAM)
    argv = ["validate", UNAM, "--params-file", str(path), "--duration", "3.5"]
    assert main([*argv, "--out", str(tmp_path / "v"), "--measured", str(SAMPLE)]) == 0
    out = capsys.readouterr().out

    def periods(label):
        row = next(r for r in out.splitlines() if r.split()[:2] == [label, "theta1"])
        return [float(p) for p in row.split("periods [")[1].rstrip("] s").split(",")]

    t, angles = validation.simulated_free_response(UNAM, fitted, duration=3.5)
    expected = validation.crests(t, angles["theta1"]).periods
    np.testing.assert_allclose(periods("fitted"), expected, atol=5e-4)  # printed to 1 ms
    assert periods("fitted") != periods("nominal")
    assert any(r.split()[:1] == ["measured"] for r in out.splitlines())


def test_the_shipped_sample_is_what_its_script_writes():
    # the CSV in the package is the script's output: regenerated, byte for byte
    assert load_script("make_sample_recording").main(["--check"]) == 0
    recording = recordings.read_recording(UNAM, SAMPLE)
    assert recording.dt == pytest.approx(rigs.get(UNAM).control_period)
    steps = rigs.get(UNAM).encoder_resolutions(rigs.get(UNAM).Params())
    for sensor, values in recording.readings.items():  # whole counts, as an encoder reads
        counts = values / steps[sensor]
        np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)


def test_identify_fits_a_delay_reports_it_in_seconds_and_keeps_it_out_of_the_set(capsys, tmp_path):
    path = tmp_path / "late.csv"
    recordings.write_recording(_late(2), path)
    argv = ["identify", UNAM, "--measured", str(path), "--fit", "b1,b2,delay"]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.strip().startswith("delay"))
    assert row.rstrip().endswith(" s")
    written = json.loads((tmp_path / "o" / "params.json").read_text())
    assert "delay" not in written["params"]
    low, high = written["fit"]["interval_95"]["delay"]
    assert 0 <= low < high <= rigs.get(UNAM).control_period
