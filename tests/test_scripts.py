"""The example scripts import cleanly and run through their main(argv)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from pendsim import scenarios

SCRIPTS = Path(__file__).resolve().parent.parent / "scripts"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # the __main__ guard keeps this from running anything
    return module


@pytest.mark.parametrize("name", sorted(p.stem for p in SCRIPTS.glob("*.py")))
def test_every_script_has_main_and_a_guard(name):
    text = (SCRIPTS / f"{name}.py").read_text(encoding="utf-8")
    assert 'if __name__ == "__main__":' in text
    assert callable(_load(name).main)


def test_print_gains(capsys):
    assert _load("print_gains").main(["unam_double_pendulum"]) == 0
    assert "pole_placement_digital: state_feedback, dt = 0.005" in capsys.readouterr().out


@pytest.mark.render
def test_render_run_and_stills(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        _load("render_run").main(
            ["double_cartpole", "balance", "--out", str(out), "--duration", "0.2"]
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == ["plot.png", "trajectory.csv", "video.mp4"]
    capsys.readouterr()


@pytest.mark.slow
def test_render_all_without_video(tmp_path, capsys):
    assert (
        _load("render_all").main(["--out", str(tmp_path), "--duration", "0.05", "--no-video"]) == 0
    )
    every = sum(len(known) for known in scenarios.all_scenarios().values())
    assert len(list(tmp_path.rglob("trajectory.csv"))) == every


def test_learning_script_prints_a_curve_beside_the_lqr(capsys):
    script = _load("learn_double_cartpole")
    assert script.main(["--iterations", "1", "--episode-seconds", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "LQR policy" in out
    assert len([line for line in out.splitlines() if line.strip().startswith("1 ")]) == 1
