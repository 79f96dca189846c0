"""The RealAIGym leaderboard's criteria, held by facts that do not come from the code: the
published levels and repeats, a plant with no change is the nominal run bit for bit, each
criterion moves the plant exactly as stated, the pass rule, the performance score's terms on a
trajectory worked by hand, the global-policy test's resets, and bad input in one line."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from controllers.laws import Signals
from controllers.openloop import OpenLoop
from controllers.pid import PID, OutputPID
from controllers.reset import ResetSchedule
from pendsim import rigs, studies
from pendsim.declarations import Disturbance
from pendsim.designs import runnable_law
from pendsim.simulate import Runs, simulate, simulate_batch
from pendsim.studies import realaigym
from tests.conftest import cli_error

RIG = rigs.get("dfki_pendubot")
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def plan():
    return studies.plan_study(RIG, "swingup", "realaigym", seed=3)


def _rows(plan, criterion):
    return [
        (dict(run.label), run) for run in plan.runs if dict(run.label)["criterion"] == criterion
    ]


def test_the_criteria_have_the_leaderboards_levels_and_repeats(plan):
    counts = {c: len(_rows(plan, c)) for c in realaigym.CRITERIA}
    # 10 parameters × 21, 21 × 10, 21 × 10, 21, 21, 50: the leaderboard's 722 runs
    assert counts == {
        "model": 210,
        "velocity_noise": 210,
        "torque_noise": 210,
        "torque_response": 21,
        "time_delay": 21,
        "perturbations": 50,
    }
    model = _rows(plan, "model")
    names = [label["parameter"] for label, _ in model[::21]]
    assert names == ["Ir", "m1·r1", "I1", "m2·r2", "m2", "I2", "b1", "b2", "cf1", "cf2"]
    nominal = RIG.Params()
    by = {name: [run for label, run in model if label["parameter"] == name] for name in names}
    assert [dict(r.params)["Ir"] for r in by["Ir"]] == pytest.approx(np.linspace(0, 1e-4, 21))
    # m1·r1 varied through r1, m1 and I1 kept
    assert dict(by["m1·r1"][0].params) == {"r1": pytest.approx(0.75 * nominal.r1)}
    assert [dict(r.params)["cf2"] for r in by["cf2"]][-1] == pytest.approx(0.2)
    assert dict(by["b1"][0].params)["b1"] == pytest.approx(-0.1)
    sigmas = sorted({label["level"] for label, _ in _rows(plan, "velocity_noise")})
    assert sigmas == pytest.approx(np.linspace(0, 0.5, 21).tolist())
    ks = [run.input_response for _, run in _rows(plan, "torque_response")]
    assert ks == pytest.approx(np.linspace(0.1, 2.0, 21).tolist())
    torque = sorted({run.input_noise for _, run in _rows(plan, "torque_noise")})
    assert torque[-1] == pytest.approx(1.1)  # N·m: the pendubot's input is its torque
    # a 0.04 s delay is 20 samples of 2 ms, and every level a whole number of them
    delays = [run.delay for _, run in _rows(plan, "time_delay")]
    assert delays == list(range(21))


def test_a_plant_with_no_change_reproduces_the_nominal_run_bit_for_bit(plan):
    # the levels that change nothing: the model at ×1 exactly, σ = 0, no delay, in one batch
    same = [
        run
        for label, run in [(dict(r.label), r) for r in plan.runs]
        if (label["criterion"] == "model" and label["parameter"] == "I1" and label["level"] == 1)
        or (label["criterion"] in ("velocity_noise", "torque_noise") and label["level"] == 0)
        or (label["criterion"] == "time_delay" and label["level"] == 0)
    ]
    assert len(same) == 22  # 1 + 10 + 10 + 1
    chunk = dataclasses.replace(plan.chunks(len(plan.runs))[0], runs=tuple(same))
    outcomes = studies.run_chunk(chunk)
    law = runnable_law(RIG, "swingup")
    alone = simulate(RIG.physics_model(), law, RIG.from_report(same[0].start), duration=10.0)
    final = alone.states[-1]
    for outcome in outcomes:
        found = np.array([outcome[f"final_{s}"] for s in alone.state_names])
        np.testing.assert_array_equal(found, final)
        assert outcome["success"]


def _lqr_runs(**options):
    law = runnable_law(RIG, "lqr")
    x0 = RIG.from_report((math.pi - 0.05, 0.05, 0.0, 0.0))
    result = simulate_batch(
        Runs.of(RIG.physics_model(), np.array([x0, x0]), **options), law, duration=1.0, record=1
    )
    return result.trajectory(0), result.trajectory(1)


def test_a_delay_of_0_04_s_gives_readings_exactly_20_samples_late():
    delay = realaigym.delay_samples()[-1]
    assert delay == 20
    late, _ = _lqr_runs(delay_samples=[delay, 0])
    for sensor, state in (("shoulder_encoder", "shoulder"), ("elbow_rate", "elbow_dot")):
        read, true = late[sensor], late[state]
        np.testing.assert_array_equal(read[20:], true[:-20])
        np.testing.assert_array_equal(read[:20], true[0])  # the start state until then


def test_torque_response_one_is_the_nominal_and_k_lags_as_stated():
    nominal, _ = _lqr_runs()
    one, half = _lqr_runs(input_response=[1.0, 0.5])  # the response path runs for both
    np.testing.assert_array_equal(one.states, nominal.states)
    # applied τ_k = τ_(k−1) + k·(clip(τ_cmd,k) − τ_(k−1)), from 0
    command = np.clip(half["u_cmd"], -6.0, 6.0)
    applied, before = half["u"], 0.0
    for k in range(len(applied)):
        expected = before + 0.5 * (command[k] - before)
        assert applied[k] == pytest.approx(expected, rel=1e-12, abs=1e-12)
        before = applied[k]


def test_an_overshooting_response_is_applied_past_the_limit():
    # k = 2 (the criterion's last level): τ_k = 2·τ_cmd − τ_(k−1) may leave ±6 N·m; the
    # applied torque is not clipped again, as in the leaderboard's simulator
    _, fast = _lqr_runs(input_response=[1.0, 2.0])
    assert np.max(np.abs(fast["u"])) > 6.0


def test_a_pulse_profile_has_three_pulses_per_joint_apart_and_in_range():
    rng = np.random.default_rng(0)
    for _ in range(200):
        pulses = realaigym.pulse_profile(rng)
        assert sorted(j for j, *_ in pulses) == [0, 0, 0, 1, 1, 1]
        centres = sorted(c for _, c, _, _ in pulses)
        assert np.all(np.diff(centres) >= 1.0 - 1e-12)
        assert centres[0] >= 1.0
        assert centres[-1] <= 10.0
        assert all(0.05 <= w <= 0.1 for *_, w in pulses)
        assert all(0.5 <= abs(a) <= 5.0 for _, _, a, _ in pulses)


def test_the_pulses_act_on_the_shoulder_as_gaussians(plan):
    for _, run in _rows(plan, "perturbations"):
        assert len(run.kicks) == 3  # joint 1's; joint 2's land on no input, as theirs do
        assert {k[0] for k in run.kicks} == {"shoulder"}
        assert {k[4] for k in run.kicks} == {"gaussian"}
    pulse = Disturbance("shoulder", 2.0, 3.0, 0.08, "gaussian")
    assert pulse.force(2.0) == 3.0
    assert pulse.force(2.08) == pytest.approx(3.0 * math.exp(-0.5), rel=1e-12)


def test_a_law_that_never_reads_velocities_is_untouched_by_velocity_noise(plan):
    noise = dict(_rows(plan, "velocity_noise")[-1][1].reading_noise)
    assert set(noise) == {"shoulder_rate", "elbow_rate"}
    assert set(noise.values()) == {0.5}
    sigma = [noise.get(s, 0.0) for s in RIG.sensors]
    x0 = RIG.from_report((math.pi - 0.05, 0.05, 0.0, 0.0))  # the LQR unsaturated
    pid = OutputPID(
        pid=PID(kp=2.0, ki=0.0, kd=0.0, tf=0.01, dt=RIG.control_period, u_max=6.0),
        output="shoulder_encoder",
        signals=RIG.signals,
        y_op=math.pi,
    )
    for law, untouched in ((pid, True), (runnable_law(RIG, "lqr"), False)):
        quiet, noisy = (
            simulate_batch(
                Runs.of(RIG.physics_model(), x0[None], noise_std=[s], seeds=[4]),
                law,
                duration=1.0,
                record=1,
            ).trajectory(0)
            for s in ([0.0] * 4, sigma)
        )
        assert np.array_equal(quiet.states, noisy.states) == untouched


def test_a_level_passes_on_more_than_half_of_its_runs():
    assert realaigym.passes(6, 10)
    assert not realaigym.passes(5, 10)
    assert realaigym.passes(1, 1)
    assert not realaigym.passes(0, 1)
    labels = [
        {"criterion": "velocity_noise", "parameter": "σ", "level": level, "repeat": r}
        for level in (0.0, 0.1)
        for r in range(10)
    ]
    success = [r < 6 for r in range(10)] + [r < 5 for r in range(10)]
    found = realaigym.scores(labels, success)["criteria"]["velocity_noise"]
    assert [row["passed"] for row in found["levels"]] == [True, False]
    assert found["score"] == 0.5


def test_the_performance_score_of_a_trajectory_worked_by_hand():
    time = np.array([0.0, 0.5, 1.0])
    positions = np.array([[0.0, 0.0], [1.0, 0.5], [3.0, 0.5]])
    velocities = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    torques = np.array([[2.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    heights = np.array([0.1, 0.5, 0.6])  # above 0.45 m from 0.5 s to the end
    found = realaigym.performance(time, positions, velocities, torques, heights, 0.45)
    # energy |1·2| + |2·2| (joint 2 carries no torque); torque cost (4 + 4 + 16)·0.5;
    # smoothness std(0, 2) + std(0, 0) = 1; velocity cost (1 + 4 + 9)·0.5
    assert found["costs"] == pytest.approx(
        {
            "swingup_time": 0.5,
            "energy": 6.0,
            "torque_cost": 12.0,
            "torque_smoothness": 1.0,
            "velocity_cost": 7.0,
        }
    )
    terms = [
        math.tanh(math.pi * 0.5 / 20),
        math.tanh(math.pi * 6 / 60),
        math.tanh(math.pi * 12 / 20),
        math.tanh(math.pi * 1 / 0.1),
        math.tanh(math.pi * 7 / 400),
    ]
    assert found["score"] == pytest.approx(1 - sum(terms) / 5, rel=1e-12)
    heights[-1] = 0.4  # down at the end: no swing-up, score 0
    assert (
        realaigym.performance(time, positions, velocities, torques, heights, 0.45)["score"] == 0.0
    )


def test_the_pendubots_height_threshold_is_its_benchmarks():
    # 0.9·(l1 + l2) = 0.45 m above the shoulder, the end of link 2 upright
    model = RIG.physics_model()
    assert realaigym.height_threshold(RIG, model, "upright") == pytest.approx(0.45, abs=1e-12)


def test_a_study_summary_scores_the_runs_as_the_rule_says(plan, tmp_path):
    # outcomes made up by level, so the expected scores follow from the rule by hand: every
    # model level passes but cf2's; velocity-noise levels succeed on 6 of 10 below σ = 0.25
    # rad/s and on 5 of 10 above; every torque-noise and response level, no delay level, the
    # even profiles
    outcomes = []
    for run in plan.runs:
        label = dict(run.label)
        c = label["criterion"]
        if c == "model":
            ok = label["parameter"] != "cf2"
        elif c == "velocity_noise":
            ok = label["repeat"] < (6 if label["level"] < 0.24 else 5)
        elif c in ("torque_noise", "torque_response"):
            ok = True
        elif c == "time_delay":
            ok = False
        else:
            ok = label["level"] % 2 == 0
        outcomes.append(dict.fromkeys(studies.OUTCOMES, 0) | {"success": ok, "status": "ran"})
    result = studies.StudyResult(plan, tuple(outcomes), seconds=1.0, where="local")
    written = studies.write_study(result, tmp_path)
    categories = written["summary"]["categories"]
    assert categories["model"] == pytest.approx(0.9)
    assert categories["torque_response"] == categories["torque_noise"] == 1.0
    assert categories["time_delay"] == 0.0
    assert categories["perturbations"] == 0.5
    assert categories["velocity_noise"] == pytest.approx(10 / 21)  # σ = 0 … 0.225
    assert written["summary"]["score"] == pytest.approx(np.mean(list(categories.values())))
    assert len((tmp_path / "runs.csv").read_text().splitlines()) == 722 + 1
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["leaderboard"]["entries"]["TVLQR"]["overall"] == 0.767
    assert (tmp_path / "study.png").stat().st_size > 10_000


def test_the_global_test_resets_as_the_competition_did():
    plan = studies.plan_study(RIG, "swingup", "global", n=3, seed=1)
    assert plan.duration == 60.0
    assert plan.height == pytest.approx(0.45)
    for run in plan.runs:
        starts = np.array([s for s, _, _ in run.resets])
        centres = (np.arange(15) + 0.5) * 4.0  # 15 spread evenly over 60 s
        assert np.all(np.abs(starts - centres) <= 1.0)
        assert all(0.2 <= length <= 0.5 for _, length, _ in run.resets)
        assert all(-math.pi <= t <= math.pi for *_, t in run.resets)
    assert plan.axes["pid"] == [10.0, 0.1, 1.0]  # N·m: the pendubot's own input


def test_a_reset_drives_the_joint_and_then_the_law_starts_afresh():
    dt = RIG.control_period
    signals = Signals(outputs=RIG.sensors, inputs=(RIG.actuator,))
    inner = OpenLoop(dt=dt, signals=signals, level=1.0)
    law = ResetSchedule(
        inner=inner,
        output="shoulder_encoder",
        rate_output="shoulder_rate",
        gains=(10.0, 0.1, 1.0),
        schedule=np.array([[[0.01, 0.02, 1.0]]]),
    )
    state = law.initial_state()
    y = np.array([0.25, 0.0, 0.5, 0.0])
    inputs = []
    for _ in range(8):
        state, u, _ = law.step(state, y)
        inputs.append(float(u[0]))
    # samples 5–14 ms inside the window: kp·(1 − 0.25) + ki·∫ − kd·0.5
    assert inputs[0] == inputs[4] == 1.0  # the law's own input before
    assert inputs[5] == pytest.approx(10 * 0.75 + 0.1 * 0.75 * dt - 0.5)


def test_realaigym_refuses_a_count_and_an_unknown_design(capsys):
    base = ["sweep", "dfki_pendubot", "--study", "realaigym"]
    message = cli_error(capsys, [*base, "--design", "lqr", "--n", "5"])
    assert "fixed size" in message
    assert "n is for" in message
    message = cli_error(capsys, [*base, "--design", "nope"])
    assert "unknown design 'nope'" in message
    assert "expected one of: lqr, lqg, swingup, nmpc" in message


def test_the_docs_tables_are_the_shipped_summaries():
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "realaigym_table.py"), "--check"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    shipped = sorted((ROOT / "docs" / "realaigym").glob("*.json"))
    studied = {json.loads(p.read_text())["rig"] for p in shipped}
    assert studied == set(rigs.RIGS)  # every rig, scored


@pytest.mark.parametrize(
    "path",
    sorted((ROOT / "docs" / "realaigym").glob("*-realaigym.json")),
    ids=lambda p: p.stem,
)
def test_each_shipped_summary_scores_its_own_levels_by_the_rule(path):
    summary = json.loads(path.read_text())
    for name, criterion in summary["criteria"].items():
        rows = criterion["levels"]
        assert all(r["passed"] == realaigym.passes(r["successes"], r["runs"]) for r in rows)
        assert criterion["score"] == pytest.approx(np.mean([r["passed"] for r in rows]))
        assert summary["categories"][name] == criterion["score"]
    assert summary["runs"] == sum(
        r["runs"] for c in summary["criteria"].values() for r in c["levels"]
    )
    assert summary["score"] == pytest.approx(np.mean(list(summary["categories"].values())))
