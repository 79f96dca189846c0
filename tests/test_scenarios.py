"""The documented experiments as scenarios, and ``pendsim run``."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

from controllers.angles import wrap_angle
from controllers.laws import simulate_linear
from controllers.switch import HysteresisSwitch
from pendsim import rigs, scenarios
from pendsim.cli import main
from pendsim.designs import runnable_law
from tests.conftest import cli_error, quantisation_bound, sampled_plant

ALL = [(s, n) for s, known in scenarios.all_scenarios().items() for n in known]
LONG_RUN = 3000  # samples: a scenario longer than this takes over a second to simulate
EXPECTED = {
    "cartpole": {
        "disturbance",
        "step_input",
        "servo_step",
        "observer",
        "kalman",
        "swingup",
        "swingup_energy",
    },
    "unam_double_pendulum": {
        "linear_vs_nonlinear",
        "free_response",
        "balance",
        "balance_down_up",
        "balance_up_down",
        "swingup",
        "swingup_down_up",
        "swingup_up_down",
    },
    "double_cartpole": {"balance", "pulse", "swingup"},
}
# The experiments that end balanced: those that judge their joints' settling, but the one
# that is meant not to (the cart-pole's unknown 7 V drives the cart to its stop); the others
# (open loop, the falling observer test) do not claim to settle.
DRIVEN_TO_THE_STOP = {("cartpole", "step_input")}
BALANCED = {
    (s, n)
    for s, known in scenarios.all_scenarios().items()
    for n in known
    if rigs.get(s).scenario(n).settle_joints
} - DRIVEN_TO_THE_STOP
# Nonlinearity and the differencing of the sampled model on top of the linear bounds: the
# runs measure at 0.1–0.7 of them.
BOUND_SLACK = 1.5
FINAL_WINDOW = 2.0  # s: the end of the run the bounds are held over


def test_every_documented_scenario_is_there():
    # the reports' experiments by name (every rig's are in its docs/rigs.md table too)
    found = {s: set(k) for s, k in scenarios.all_scenarios().items()}
    assert {s: found[s] for s in EXPECTED} == EXPECTED
    assert {("cartpole", "swingup"), ("unam_double_pendulum", "balance")} <= BALANCED


def _cases(pairs):
    # slow where the scenario simulates more than LONG_RUN samples
    cases = []
    for system, name in sorted(pairs):
        scenario = rigs.get(system).scenario(name)
        samples = scenario.duration / rigs.get(system).control_period
        marks = [pytest.mark.slow] if samples > LONG_RUN else []
        cases.append(pytest.param(system, name, marks=marks, id=f"{system}-{name}"))
    return cases


@pytest.mark.parametrize(("system", "name"), _cases(BALANCED))
def test_balanced_scenarios_end_inside_their_derived_bounds(system, name):
    # Over the last 2 s every state stays within what the readings' errors alone allow the
    # design's linearised loop (rounding to counts, the scenario's noise), plus what is left
    # of the start's transient on that loop (the linear run from the same start).
    result = scenarios.run_scenario(system, name)
    scenario, run = result.scenario, result.trajectory
    module = rigs.get(system)
    law = runnable_law(module, scenario.design)
    balance = law.second if isinstance(law, HysteresisSwitch) else law
    noise = 0.0 if not scenario.sensing.quantize else scenario.sensing.noise_std
    bound = quantisation_bound(system, balance, noise, at=scenario.equilibrium)
    if not scenario.sensing.quantize:
        bound = np.zeros_like(bound)
    target = module.equilibrium_state(scenario.equilibrium).copy()
    if scenario.reference:
        target[0] = scenario.reference  # the cart's set point
    late = run["time"] >= run["time"][-1] - FINAL_WINDOW
    if isinstance(law, HysteresisSwitch):  # a swing from hanging has no linear transient
        transient = np.zeros_like(bound)
    else:
        plant = sampled_plant(system, law.dt, scenario.equilibrium)
        linear = simulate_linear(
            law, plant, module.from_report(scenario.start), len(run["time"]), r=scenario.reference
        )
        transient = np.max(np.abs(linear[late] - target), axis=0)
    deviation = run.states[late] - target
    n = len(module.joints)
    for i, joint in enumerate(module.joints):  # hinge angles modulo whole turns
        if joint.kind == "hinge":
            deviation[:, i] = wrap_angle(deviation[:, i])
    worst = np.max(np.abs(deviation), axis=0)
    allowed = BOUND_SLACK * bound + transient + 1e-6 * np.ones(2 * n)  # 1e-6: the RK4 floor
    assert np.all(worst <= allowed), dict(
        zip(run.state_names, zip(worst, allowed, strict=True), strict=True)
    )
    assert result.settling_time is not None
    assert result.settling_time < scenario.duration


@pytest.mark.parametrize(("system", "name"), _cases(set(ALL) - BALANCED))
def test_the_other_scenarios_run_and_do_not_claim_to_settle(system, name):
    result = scenarios.run_scenario(system, name)
    assert result.trajectory["time"][-1] == pytest.approx(result.scenario.duration)
    assert result.settling_time is None


def test_the_unknown_input_step_drives_the_cart_to_its_stop():
    # The servo does not know the 7 V: with 5 V of authority left it cannot hold the cart.
    result = scenarios.run_scenario("cartpole", "step_input")
    half = rigs.get("cartpole").Params().travel / 2
    # (MuJoCo's joint limit is a soft constraint: pushed at 12 V the cart sinks about 1 cm
    # into it)
    assert np.max(np.abs(result.trajectory["slider"])) >= half
    applied = result.trajectory["u"] - result.trajectory["u_cmd"]
    late = result.trajectory["time"] >= 1.0
    # the applied input carries the 7 V wherever the motor is not at its ±12 V limit
    unclipped = late & (np.abs(result.trajectory["u"]) < 12.0)
    np.testing.assert_allclose(applied[unclipped], 7.0, rtol=1e-12)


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


def test_observer_scenario_runs_the_estimate_with_no_feedback():
    result = scenarios.run_scenario("cartpole", "observer")
    run = result.trajectory
    np.testing.assert_array_equal(run["u"], 0.0)  # u_op of the upright linearisation
    # the pendulum falls (it leaves the linear range), while the observer follows it: the
    # angle estimate is within 0.05 rad at the end (poles −6.6…−500 /s)
    assert abs(run["hinge"][-1]) > 0.5
    assert abs(run["hinge_hat"][-1] - run["hinge"][-1]) < 0.05


def test_unknown_scenario_lists_the_valid_ones():
    with pytest.raises(
        ValueError,
        match=r"unknown scenario 'spin' for cartpole; expected one of: disturbance, step_input",
    ):
        rigs.get("cartpole").scenario("spin")


def _csv(path):
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def test_run_writes_a_named_csv_and_a_summary(tmp_path, capsys):
    argv = ["run", "cartpole", "--scenario", "kalman", "--out", str(tmp_path)]
    assert main([*argv, "--duration", "0.5", "--no-video", "--no-plot"]) == 0
    out = capsys.readouterr().out
    for text in ("settling time", "peak input", "at the limit", "final error", "trajectory.csv"):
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
        argv = ["run", "cartpole", "--scenario", "kalman", "--out", str(out), "--duration", "0.3"]
        assert main([*argv, "--seed", str(seed), "--no-video", "--no-plot"]) == 0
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
        (["run", "cartpole"], r"run needs RIG and --scenario NAME"),
        (
            ["run", "cartpole", "--scenario", "kalman", "--out", "/proc/pendsim"],
            r"--out '/proc/pendsim' cannot be written",
        ),
    ],
)
def test_run_bad_input(capsys, argv, message):
    line = cli_error(capsys, argv)
    assert re.search(message, line), line
