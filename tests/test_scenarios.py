"""The documented experiments as scenarios, and ``pendsim run``."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

from pendsim import scenarios, systems
from pendsim.cli import main
from tests.conftest import cli_error

ALL = [(system, name) for system, known in scenarios.SCENARIOS.items() for name in known]
EXPECTED = {
    "cartpole": {"disturbance", "step_input", "servo_step", "observer", "kalman", "swingup"},
    "unam_double_pendulum": {"linear_vs_nonlinear", "free_response", "balance"},
    "double_cartpole": {"balance", "pulse"},
}


def test_every_documented_scenario_is_there():
    assert {s: set(k) for s, k in scenarios.SCENARIOS.items()} == EXPECTED


@pytest.mark.slow
@pytest.mark.parametrize(("system", "name"), ALL)
def test_scenario_runs_and_reports(system, name):
    result = scenarios.run_scenario(system, name)
    run = result.trajectory
    scenario = result.scenario
    assert run["time"][-1] == pytest.approx(scenario.duration)
    limit = np.max(np.abs(systems.get(system).build_model().actuator(0).ctrlrange))
    assert result.peak_input <= limit
    assert np.all(np.abs(run["u"]) <= limit)
    # the balance experiments settle; the open-loop and falling ones do not claim to
    balanced = {
        ("cartpole", "disturbance"),
        ("cartpole", "servo_step"),
        ("cartpole", "kalman"),
        ("cartpole", "swingup"),
        ("unam_double_pendulum", "balance"),
        ("unam_double_pendulum", "linear_vs_nonlinear"),
        ("double_cartpole", "balance"),
    }
    if (system, name) in balanced:
        assert result.settling_time is not None
        assert result.settling_time < scenario.duration
        # within a few encoder counts of the target (the loose one: 0.3° UNAM counts)
        assert result.final_error < 0.02
    else:
        assert result.settling_time is None


def test_free_response_swings_about_hanging():
    result = scenarios.run_scenario("unam_double_pendulum", "free_response", duration=3.0)
    shoulder = result.trajectory["shoulder"]
    assert shoulder[0] == pytest.approx(np.radians(30.0))
    assert np.min(shoulder) < -np.radians(5.0)  # it swings through the bottom and beyond
    assert np.all(result.trajectory["u"] == 0.0)


def test_linear_twin_columns_agree_with_mujoco_for_the_first_second():
    result = scenarios.run_scenario("unam_double_pendulum", "linear_vs_nonlinear", duration=1.0)
    run = result.trajectory
    for joint in ("shoulder", "elbow"):
        # a 5° start: second-order terms are ~9 % of the deviation; they stay well inside 20 %
        deviation = np.max(np.abs(run[f"{joint}_linear"] - run[f"{joint}_linear"][-1]))
        assert np.max(np.abs(run[joint] - run[f"{joint}_linear"])) < 0.2 * deviation


def test_design_and_plant_can_differ():
    plant = systems.double_cartpole.Params().replace(m2=0.24)  # +20 % on the upper pole
    nominal = scenarios.run_scenario("double_cartpole", "balance", duration=2.0)
    perturbed = scenarios.run_scenario(
        "double_cartpole", "balance", duration=2.0, plant_params=plant
    )
    assert not np.array_equal(nominal.trajectory.data, perturbed.trajectory.data)
    assert np.max(np.abs(perturbed.trajectory["hinge_1"][-100:])) < 0.05  # still held


def test_unknown_scenario_lists_the_valid_ones():
    with pytest.raises(
        ValueError,
        match=r"unknown scenario 'spin' for cartpole; expected one "
        r"of: disturbance, step_input",
    ):
        scenarios.get("cartpole", "spin")


def _csv(path):
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def test_run_writes_a_named_csv_and_a_summary(tmp_path, capsys):
    status = main(
        [
            "run",
            "cartpole",
            "--scenario",
            "kalman",
            "--out",
            str(tmp_path),
            "--duration",
            "0.5",
            "--no-video",
            "--no-plot",
        ]
    )
    assert status == 0
    out = capsys.readouterr().out
    for text in ("settling time", "peak input", "final error", "trajectory.csv"):
        assert text in out
    header, data = _csv(tmp_path / "trajectory.csv")
    assert header[:5] == ["time", "slider", "hinge", "slider_dot", "hinge_dot"]
    assert {
        "slider_encoder",
        "hinge_encoder",
        "slider_hat",
        "hinge_dot_hat",
        "r",
        "u_cmd",
        "u",
    } <= set(header)
    assert data.shape == (501, len(header))
    assert sorted(os.listdir(tmp_path)) == ["trajectory.csv"]  # no temporary left behind


def test_same_seed_same_csv_bit_for_bit(tmp_path):
    paths = []
    for label, seed in (("a", 3), ("b", 3), ("c", 4)):
        out = tmp_path / label
        assert (
            main(
                [
                    "run",
                    "cartpole",
                    "--scenario",
                    "kalman",
                    "--out",
                    str(out),
                    "--duration",
                    "0.3",
                    "--seed",
                    str(seed),
                ]
            )
            == 0
        )
        paths.append((out / "trajectory.csv").read_bytes())
    assert paths[0] == paths[1]
    assert paths[0] != paths[2]


def test_run_list(capsys):
    assert main(["run", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(ALL)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "cartpole", "--scenario", "spin"], r"unknown scenario 'spin' for cartpole"),
        (
            ["run", "cartpole", "--scenario", "kalman", "--duration", "-1"],
            r"--duration must be a positive number of seconds",
        ),
        (["run", "cartpole"], r"run needs SYSTEM and --scenario NAME"),
        (
            ["run", "cartpole", "--scenario", "kalman", "--out", "/proc/pendsim"],
            r"--out '/proc/pendsim' cannot be written",
        ),
    ],
)
def test_run_bad_input(capsys, argv, message):
    line = cli_error(capsys, argv)
    assert re.search(message, line), line
