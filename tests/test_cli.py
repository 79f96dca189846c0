"""The ``pendsim`` command line: JSON contract, human output, and one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from pendsim import linearize_rig, rigs
from pendsim.cli import main
from tests.conftest import SYSTEM_NAMES, cli_error

JSON_KEYS = {
    "rig",
    "equilibrium",
    "dt",
    "state_names",
    "input_names",
    "output_names",
    "A",
    "B",
    "C",
    "D",
    "eigenvalues",
    "controllable",
    "controllability_condition",
    "observable",
    "observability_condition",
}


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_linearize_json_contract(capsys, system):
    status, out, _ = _run(capsys, "linearize", system, "--json")
    assert status == 0
    result = json.loads(out)
    assert result.keys() >= JSON_KEYS
    module = rigs.get(system)
    joints = list(module.joint_names)
    assert result["state_names"] == joints + [f"{j}_dot" for j in joints]
    assert result["rig"] == system
    assert result["equilibrium"] == module.default_equilibrium
    assert result["dt"] is None
    assert result["input_names"] == [module.actuator]
    assert result["output_names"] == list(module.sensors)
    n = len(result["state_names"])
    assert np.shape(result["A"]) == (n, n)
    assert np.shape(result["B"]) == (n, 1)
    assert np.shape(result["C"]) == (len(module.sensors), n)
    reference = linearize_rig(rigs.get(system))
    np.testing.assert_array_equal(result["A"], reference.A)  # same arithmetic, same numbers
    eig = np.array([complex(re, im) for re, im in result["eigenvalues"]])
    assert len(eig) == n
    assert result["controllable"]
    assert result["observable"]


def test_cartpole_state_names_are_the_documented_ones(capsys):
    _, out, _ = _run(capsys, "linearize", "cartpole", "--json")
    assert json.loads(out)["state_names"] == ["slider", "hinge", "slider_dot", "hinge_dot"]


def test_linearize_discrete_with_params(capsys):
    status, out, _ = _run(
        capsys,
        "linearize",
        "unam_double_pendulum",
        "--dt",
        "0.005",
        "--param",
        "m1=0.07",
        "--param",
        "damping_convention=absolute",
        "--json",
    )
    assert status == 0
    result = json.loads(out)
    assert result["dt"] == 0.005
    params = rigs.get("unam_double_pendulum").Params(m1=0.07, damping_convention="absolute")
    expected = linearize_rig(rigs.get("unam_double_pendulum"), params=params, dt=0.005)
    np.testing.assert_array_equal(result["A"], expected.A)
    # discrete: eigenvalues are z-plane, the up-up equilibrium has two outside the unit circle
    assert sum(np.hypot(re, im) > 1 for re, im in result["eigenvalues"]) == 2


def test_linearize_down_is_stable(capsys):
    _, out, _ = _run(capsys, "linearize", "cartpole", "--at", "down", "--json")
    assert all(re <= 1e-9 for re, _ in json.loads(out)["eigenvalues"])


def test_linearize_human_output(capsys):
    status, out, _ = _run(capsys, "linearize", "cartpole")
    assert status == 0
    for text in (
        "A =",
        "B =",
        "C =",
        "D =",
        "eigenvalues:",
        "controllable: yes",
        "observable:   yes",
        "motor -> hinge_encoder: poles",
    ):
        assert text in out


def test_analyze_lists_every_rig_and_equilibrium(capsys):
    status, out, _ = _run(capsys, "analyze")
    assert status == 0
    for name, module in rigs.RIGS.items():
        for equilibrium in module.equilibria:
            assert any(line.split()[:2] == [name, equilibrium] for line in out.splitlines())


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["linearize", "pendulum"], r"invalid choice: 'pendulum' \(choose from 'cartpole'"),
        (
            ["linearize", "cartpole", "--at", "sideways"],
            r"unknown equilibrium 'sideways' for cartpole; expected one of: up, down",
        ),
        (
            ["linearize", "cartpole", "--param", "mass=3"],
            r"unknown parameter 'mass'; expected one of: M, m, l",
        ),
        (["linearize", "cartpole", "--param", "m=-1"], r"parameter m must be > 0"),
        (["linearize", "cartpole", "--param", "m"], r"--param expects NAME=VALUE"),
        (["linearize", "cartpole", "--dt", "0.0015"], r"not a whole number of physics steps"),
        (["linearize", "cartpole", "--dt", "soon"], r"argument --dt: invalid float value"),
        (
            ["params", "unam_double_pendulum", "--param", "damping_convention=both"],
            r"damping_convention must be one of relative, absolute",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    line = cli_error(capsys, argv)
    assert re.search(message, line), line


def test_every_command_has_a_module_and_help_that_names_its_flags(capsys):
    # Each command's flags are declared beside its handler; its --help lists every one of
    # them (a flag added to the parser but left out of the help, or the reverse, shows here).
    from pendsim.cli import COMMANDS, build_parser

    commands = build_parser()._subparsers._group_actions[0].choices
    assert list(commands) == [c.NAME for c in COMMANDS]
    for command in COMMANDS:
        assert command.__name__ == f"pendsim.cli.{command.NAME}"
        with pytest.raises(SystemExit) as exited:
            main([command.NAME, "--help"])
        assert exited.value.code == 0
        text = capsys.readouterr().out
        assert text.startswith(f"usage: pendsim {command.NAME}")
        assert command.DESCRIPTION.split()[0] in text
        for flag in commands[command.NAME]._option_string_actions:
            assert flag in text, (command.NAME, flag)


def test_help_as_a_whole_process():
    result = subprocess.run(
        [sys.executable, "-m", "pendsim.cli", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0
    assert "usage: pendsim" in result.stdout
    from pendsim.cli import COMMANDS

    for command in COMMANDS:
        assert command.NAME in result.stdout


def test_console_script_bad_system_has_no_traceback():
    result = subprocess.run(
        [sys.executable, "-m", "pendsim.cli", "linearize", "nope"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert ", ".join(rigs.RIGS) in result.stderr.replace("'", "")


DESIGN_NAMES = {
    "cartpole": {
        "pid",
        "pole_placement",
        "lqr",
        "servo",
        "observer",
        "kalman",
        "lqg",
        "swingup",
        "swingup_energy",
    },
    "unam_double_pendulum": {
        "pole_placement",
        "observer",
        "pole_placement_digital",
        "observer_digital",
        "lqr_down_up",
        "lqr_up_down",
        "swingup",
        "swingup_down_up",
        "swingup_up_down",
    },
    "double_cartpole": {"lqr", "observer", "swingup"},
}


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_gains_json_contract(capsys, system):
    status, out, _ = _run(capsys, "gains", system, "--json")
    assert status == 0
    result = json.loads(out)
    assert result["rig"] == system
    # every design the rig declares, and the documented ones by name where a report has them
    declared = {d.name for d in rigs.get(system).designs}
    assert declared | DESIGN_NAMES.get(system, set()) == result["designs"].keys()
    module = rigs.get(system)
    joints = list(module.joint_names)
    for name, design in result["designs"].items():
        assert {"kind", "state_names", "dt", "discretization", "closed_loop_poles"} <= design.keys()
        assert "K" in design or "L" in design or "gains" in design, name
        if design["kind"] == "pid":  # a PID on θ alone
            assert design["state_names"] == ["hinge"]
            assert design["gains"]["kp"] == -571.1
            continue
        expected_names = joints + [f"{j}_dot" for j in joints]
        if design["kind"] in ("integral_servo", "lqg_servo", "energy_swingup"):
            expected_names += ["integral"]
        assert design["state_names"] == expected_names, name
        if "K" in design:
            assert np.shape(design["K"]) == (1, len(expected_names))
        if design["dt"] is not None:  # discrete designs are stable inside the unit circle
            assert all(np.hypot(re, im) < 1 for re, im in design["closed_loop_poles"]), name
        else:
            assert all(re < 0 for re, _ in design["closed_loop_poles"]), name
    if system == "cartpole":
        assert "L_filter" in result["designs"]["kalman"]


def test_gains_human_output(capsys):
    status, out, _ = _run(capsys, "gains", "unam_double_pendulum")
    assert status == 0
    assert "[pole_placement_digital] state_feedback, dt = 0.005 s (zoh)" in out


def test_a_bug_is_not_reported_as_bad_input(monkeypatch):
    # Only InputError is a usage error; anything else raised inside a command is a bug and
    # must keep its traceback (here: propagate out of main).
    from pendsim import cli
    from pendsim.cli import params

    def broken(_args):
        raise ValueError("an internal inconsistency")

    monkeypatch.setattr(params, "run", broken)
    with pytest.raises(ValueError, match="an internal inconsistency"):
        cli.main(["params", "cartpole"])


def test_library_errors_name_arguments_and_the_cli_names_flags(tmp_path, capsys):
    from pendsim.errors import InputError
    from pendsim.files import prepare_directory
    from pendsim.validation import read_measured

    assert issubclass(InputError, ValueError)
    with pytest.raises(InputError, match=r"^directory '/proc/pendsim' cannot be written"):
        prepare_directory("/proc/pendsim")
    with pytest.raises(InputError, match=r"^measured '/no/such.csv' cannot be read"):
        read_measured("unam_double_pendulum", "/no/such.csv")
    line = cli_error(capsys, ["validate", "unam_double_pendulum", "--out", "/proc/pendsim"])
    assert "--out '/proc/pendsim' cannot be written" in line


def test_params_table_columns_line_up(capsys):
    status, out, _ = _run(capsys, "params", "cartpole")
    assert status == 0
    rows = out.splitlines()
    assert len(rows) == len(rigs.get("cartpole").Params().table())
    # the meaning column starts at the same place on every row (the longest unit fits)
    starts = {
        row.index(doc)
        for row, (_, _, _, doc) in zip(rows, rigs.get("cartpole").Params().table(), strict=True)
    }
    assert len(starts) == 1
