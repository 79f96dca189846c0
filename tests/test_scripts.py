"""The example scripts import cleanly and run through their main(argv)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pendsim import scenarios
from tests.conftest import load_script

SCRIPTS = Path(__file__).resolve().parent.parent / "scripts"


@pytest.mark.parametrize("name", sorted(p.stem for p in SCRIPTS.glob("*.py")))
def test_every_script_has_main_and_a_guard(name):
    text = (SCRIPTS / f"{name}.py").read_text(encoding="utf-8")
    assert 'if __name__ == "__main__":' in text
    assert callable(load_script(name).main)


def test_print_gains(capsys):
    assert load_script("print_gains").main(["unam_double_pendulum"]) == 0
    assert "pole_placement_digital: state_feedback, dt = 0.005" in capsys.readouterr().out


@pytest.mark.render
def test_render_run_and_stills(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        load_script("render_run").main(
            ["double_cartpole", "balance", "--out", str(out), "--duration", "0.2"]
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == ["plot.png", "trajectory.csv", "video.mp4"]
    capsys.readouterr()


@pytest.mark.slow
def test_render_all_without_video(tmp_path, capsys):
    assert (
        load_script("render_all").main(["--out", str(tmp_path), "--duration", "0.05", "--no-video"])
        == 0
    )
    every = sum(len(known) for known in scenarios.all_scenarios().values())
    assert len(list(tmp_path.rglob("trajectory.csv"))) == every


def test_learning_script_prints_a_curve_beside_the_lqr(capsys):
    script = load_script("learn_double_cartpole")
    assert script.main(["--iterations", "1", "--episode-seconds", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "LQR policy" in out
    assert len([line for line in out.splitlines() if line.strip().startswith("1 ")]) == 1
